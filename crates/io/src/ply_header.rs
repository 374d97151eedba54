//! The PLY header: format line, elements with their counts and properties, `end_header`.

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Size in a binary file, in bytes.
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum PropertyType {
    Scalar(Scalar),
    /// A count of type `count` followed by that many `item`s.
    List {
        count: Scalar,
        item: Scalar,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Property {
    pub name: String,
    pub ty: PropertyType,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Element {
    pub name: String,
    pub count: usize,
    pub properties: Vec<Property>,
}

impl Element {
    /// The fewest bytes one item can take in a binary file (lists empty), or in an ASCII file (one
    /// digit and one separator per value): the bound that header counts are checked against.
    pub fn min_item_bytes(&self, binary: bool) -> usize {
        let sizes = self.properties.iter().map(|p| match (&p.ty, binary) {
            (PropertyType::Scalar(s), true) | (PropertyType::List { count: s, .. }, true) => s.size(),
            (_, false) => 2,
        });
        sizes.sum::<usize>().max(1)
    }

    pub fn property(&self, name: &str) -> Option<usize> {
        self.properties.iter().position(|p| p.name == name)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Encoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Header {
    pub encoding: Encoding,
    pub elements: Vec<Element>,
    /// Where the data starts, just after `end_header` and its line break.
    pub body_offset: usize,
}

/// The longest header read: headers are short, and this bound keeps a file without `end_header` from
/// being scanned line by line (a loader reads only this much before deciding to read the body).
pub(crate) const MAX_HEADER_BYTES: usize = 1 << 16;

/// Parses the header. Errors are one-line problems, with the header line number.
pub(crate) fn parse(bytes: &[u8]) -> Result<Header, String> {
    if !bytes.starts_with(b"ply\n") && !bytes.starts_with(b"ply\r\n") {
        return Err("not a PLY file: it does not start with \"ply\"".to_string());
    }
    let mut offset = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for number in 1.. {
        let rest = &bytes[offset..];
        let end = rest.iter().position(|&b| b == b'\n').ok_or("truncated header: no end_header line")?;
        offset += end + 1;
        if offset > MAX_HEADER_BYTES {
            return Err(format!("no end_header in the first {MAX_HEADER_BYTES} bytes"));
        }
        let line =
            std::str::from_utf8(&rest[..end]).map_err(|_| format!("header line {number} is not text"))?;
        let at = |problem: String| format!("header line {number}: {problem}");
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        match words.as_slice() {
            ["ply"] if number == 1 => {}
            ["format", kind, version] => {
                if *version != "1.0" {
                    return Err(at(format!("format version {version} is not 1.0")));
                }
                encoding = Some(match *kind {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::BinaryLittleEndian,
                    "binary_big_endian" => Encoding::BinaryBigEndian,
                    other => return Err(at(format!("unknown format {other:?}"))),
                });
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, count] => {
                let count =
                    count.parse().map_err(|_| at(format!("element count {count:?} is not a number")))?;
                elements.push(Element { name: name.to_string(), count, properties: Vec::new() });
            }
            ["property", "list", count, item, name] => {
                let element = elements.last_mut().ok_or_else(|| at("property before any element".into()))?;
                let scalar = |t: &str| Scalar::parse(t).ok_or_else(|| at(format!("unknown type {t:?}")));
                let (count, item) = (scalar(count)?, scalar(item)?);
                if !count.is_integer() {
                    return Err(at(format!("list count type {count:?} is not an integer")));
                }
                element
                    .properties
                    .push(Property { name: name.to_string(), ty: PropertyType::List { count, item } });
            }
            ["property", ty, name] => {
                let element = elements.last_mut().ok_or_else(|| at("property before any element".into()))?;
                let ty = Scalar::parse(ty).ok_or_else(|| at(format!("unknown type {ty:?}")))?;
                element.properties.push(Property { name: name.to_string(), ty: PropertyType::Scalar(ty) });
            }
            ["end_header"] => {
                let encoding = encoding.ok_or("header has no format line")?;
                return Ok(Header { encoding, elements, body_offset: offset });
            }
            _ => return Err(at(format!("cannot parse {line:?}"))),
        }
    }
    unreachable!("the header loop returns")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_with_lists_and_comments() {
        let text = b"ply\r\nformat binary_big_endian 1.0\ncomment hi\nelement vertex 8\nproperty float x\n\
            property double y\nelement face 6\nproperty list uchar int vertex_indices\nend_header\nDATA";
        let h = parse(text).unwrap();
        assert_eq!(h.encoding, Encoding::BinaryBigEndian);
        assert_eq!((h.elements[0].count, h.elements[1].count), (8, 6));
        assert_eq!(h.elements[0].min_item_bytes(true), 12);
        assert_eq!(
            h.elements[1].properties[0].ty,
            PropertyType::List { count: Scalar::U8, item: Scalar::I32 }
        );
        assert_eq!(&text[h.body_offset..], b"DATA");
    }

    #[test]
    fn bad_headers_say_why() {
        assert!(parse(b"plx\n").unwrap_err().contains("not a PLY"));
        assert!(parse(b"ply\nformat ascii 1.0\nelement vertex 3\n").unwrap_err().contains("end_header"));
        assert!(
            parse(b"ply\nformat ascii 1.0\nelement vertex -3\nend_header\n").unwrap_err().contains("line 3")
        );
        assert!(
            parse(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n").unwrap_err().contains("before")
        );
        assert!(parse(b"ply\nformat ascii 1.0\nelement v 1\nproperty quad x\nend_header\n").is_err());
        assert!(parse(b"ply\nend_header\n").unwrap_err().contains("format"));
    }
}
