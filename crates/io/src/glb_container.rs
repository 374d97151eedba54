//! The GLB container (glTF 2.0 binary, section 4.4): a 12-byte header, a JSON chunk and an optional
//! BIN chunk, each 4-byte aligned.

use std::path::Path;

const MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The chunks of a GLB file, borrowed from its bytes.
#[derive(Debug)]
pub(crate) struct GlbChunks<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

fn u32_at(bytes: &[u8], offset: usize) -> Option<u32> {
    let b = bytes.get(offset..offset.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Checks the 12-byte header at the start of `prefix` against `file_len`, the file's real length, and
/// returns the length it declares: a loader calls this on a prefix before reading the whole file.
pub(crate) fn check_header(prefix: &[u8], file_len: u64) -> Result<usize, String> {
    if prefix.len() < 12 {
        return Err(format!("truncated GLB: {file_len} bytes, the header alone is 12"));
    }
    if &prefix[0..4] != MAGIC {
        return Err(format!(
            "not a GLB file: magic {:?} instead of \"glTF\"",
            String::from_utf8_lossy(&prefix[0..4])
        ));
    }
    let version = u32_at(prefix, 4).unwrap_or_default();
    if version != 2 {
        return Err(format!("GLB version {version} is not supported (only glTF 2.0)"));
    }
    let declared = u32_at(prefix, 8).unwrap_or_default() as usize;
    if declared as u64 > file_len {
        return Err(format!("truncated GLB: header declares {declared} bytes, the file has {file_len}"));
    }
    Ok(declared)
}

/// The JSON chunk of a GLB from a prefix of the file that holds it (the header, checked against
/// `file_len`, then the chunk): a loader reads `12 + 8` bytes, then [`json_chunk_end`] bytes, and looks
/// at the JSON before it reads the BIN chunk. `None` if the prefix does not hold a whole JSON chunk.
pub(crate) fn json_chunk_end(prefix: &[u8], file_len: u64) -> Result<Option<usize>, String> {
    let declared = check_header(prefix, file_len)?;
    let (Some(length), Some(CHUNK_JSON)) = (u32_at(prefix, 12), u32_at(prefix, 16)) else { return Ok(None) };
    Ok(Some(20 + length as usize).filter(|&end| end <= declared))
}

/// Whether the bytes of the glTF file at `path` are read as a GLB: they start with its magic, or the file
/// is named `.glb` (so that a damaged GLB is reported as one, not as invalid JSON).
pub(crate) fn is_glb(path: &Path, bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC) || path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"))
}

/// The JSON and BIN of the glTF file at `path`: a GLB's chunks ([`parse`]), or the whole of a `.gltf`,
/// without BIN (see [`is_glb`]).
pub(crate) fn json_and_bin<'a>(path: &Path, bytes: &'a [u8]) -> Result<GlbChunks<'a>, String> {
    if is_glb(path, bytes) { parse(bytes) } else { Ok(GlbChunks { json: bytes, bin: None }) }
}

/// Splits a GLB file into its chunks. Errors are one-line problems for the caller to prefix.
pub(crate) fn parse(bytes: &[u8]) -> Result<GlbChunks<'_>, String> {
    let declared = check_header(bytes, bytes.len() as u64)?;
    let mut offset = 12;
    let mut json = None;
    let mut bin = None;
    while offset < declared {
        let (Some(length), Some(kind)) = (u32_at(bytes, offset), u32_at(bytes, offset + 4)) else {
            return Err(format!("truncated GLB: chunk header at byte {offset} is incomplete"));
        };
        let start = offset + 8;
        let end = start.checked_add(length as usize).filter(|&e| e <= declared).ok_or_else(|| {
            format!("truncated GLB: chunk at byte {offset} declares {length} bytes past the end of the file")
        })?;
        match kind {
            CHUNK_JSON if json.is_none() && offset == 12 => json = Some(&bytes[start..end]),
            CHUNK_BIN if bin.is_none() && json.is_some() => bin = Some(&bytes[start..end]),
            CHUNK_JSON | CHUNK_BIN => return Err(format!("misplaced or repeated chunk at byte {offset}")),
            // Unknown chunk types must be ignored (glTF 2.0, 4.4.3.1).
            _ => {}
        }
        // Chunks are padded to 4 bytes.
        offset = end.next_multiple_of(4);
    }
    let json = json.ok_or("GLB has no JSON chunk")?;
    Ok(GlbChunks { json, bin })
}

/// Writes a GLB file: header, JSON chunk padded with spaces, then a BIN chunk (if any section) made of
/// `sections` in order, each padded with zeros to 4 bytes (the caller's buffer view offsets assume it).
pub(crate) fn write(out: &mut impl std::io::Write, json: &[u8], sections: &[&[u8]]) -> std::io::Result<()> {
    let json_padded = json.len().next_multiple_of(4);
    let bin_length: usize = sections.iter().map(|s| s.len().next_multiple_of(4)).sum();
    let mut total = 12 + 8 + json_padded;
    if bin_length > 0 {
        total += 8 + bin_length;
    }
    let too_large = || std::io::Error::other("GLB larger than 4 GiB");
    let total = u32::try_from(total).map_err(|_| too_large())?;
    out.write_all(MAGIC)?;
    out.write_all(&2u32.to_le_bytes())?;
    out.write_all(&total.to_le_bytes())?;
    out.write_all(&(json_padded as u32).to_le_bytes())?;
    out.write_all(&CHUNK_JSON.to_le_bytes())?;
    out.write_all(json)?;
    out.write_all(&b"   "[..json_padded - json.len()])?;
    if bin_length > 0 {
        out.write_all(&(bin_length as u32).to_le_bytes())?;
        out.write_all(&CHUNK_BIN.to_le_bytes())?;
        for section in sections {
            out.write_all(section)?;
            out.write_all(&[0u8; 3][..section.len().next_multiple_of(4) - section.len()])?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_container_parses_back_with_padding() {
        let mut bytes = Vec::new();
        write(&mut bytes, b"{\"a\":1}", &[&[1, 2, 3, 4, 5], &[6]]).unwrap();
        assert_eq!(bytes.len(), 12 + 8 + 8 + 8 + 12);
        assert_eq!(u32_at(&bytes, 8), Some(bytes.len() as u32));
        let chunks = parse(&bytes).unwrap();
        assert_eq!(chunks.json, b"{\"a\":1} ");
        assert_eq!(chunks.bin.unwrap(), &[1, 2, 3, 4, 5, 0, 0, 0, 6, 0, 0, 0]);
    }

    #[test]
    fn every_truncation_is_an_error_not_a_panic() {
        let mut bytes = Vec::new();
        write(&mut bytes, b"{}", &[&[7; 9]]).unwrap();
        for len in 0..bytes.len() {
            assert!(parse(&bytes[..len]).is_err(), "prefix of {len} bytes parsed");
        }
        let mut wrong = bytes.clone();
        wrong[0] = b'x';
        assert!(parse(&wrong).unwrap_err().contains("magic"));
    }
}
