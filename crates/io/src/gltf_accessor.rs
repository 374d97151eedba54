//! glTF accessor data and resources, shared by the mesh reader ([`crate::gltf_read`]) and the scene
//! reader ([`crate::gltf_scene_read`]): buffers (BIN chunk, `data:` and file URIs), accessors with
//! every byte range checked against their buffer view and buffer (sparse accessors included), index
//! lists checked against the vertex count, and images decoded (PNG, JPEG) with their size checked
//! before decoding.

use crate::LoadLimits;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use std::borrow::Cow;
use std::path::Path;

/// The triangles the primitives of `document`'s meshes declare (index counts, or vertex counts without
/// indices, over 3), each mesh counted once whatever its instances: what a reader checks against
/// [`LoadLimits::max_triangles`] before it reads a buffer.
pub(crate) fn declared_triangles(document: &gltf::Document) -> u64 {
    let corners: u64 = document
        .meshes()
        .flat_map(|m| m.primitives())
        .map(|p| p.indices().or(p.get(&gltf::Semantic::Positions)).map_or(0, |a| a.count() as u64))
        .sum();
    corners / 3
}

/// gltf-json 1.4.1's validation reads the accessor of every POSITION attribute without a bounds check
/// (`mesh.rs:151`), so a file naming a missing accessor panics inside `Document::from_json` (found by
/// the `glb` fuzz target): those indices are checked here first.
pub(crate) fn check_position_accessors(root: &gltf::json::Root) -> Result<(), String> {
    let positions = gltf::json::validation::Checked::Valid(gltf::json::mesh::Semantic::Positions);
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive.attributes.get(&positions)
                && index.value() >= root.accessors.len()
            {
                return Err(format!(
                    "mesh {m} primitive {p}: POSITION names accessor {}, the file has {} accessors",
                    index.value(),
                    root.accessors.len()
                ));
            }
        }
    }
    Ok(())
}

/// The bytes of every buffer: the BIN chunk, a `data:` URI or a file next to the glTF file.
pub(crate) fn resolve_buffers<'a>(
    path: &Path,
    document: &gltf::Document,
    bin: Option<&'a [u8]>,
) -> Result<Vec<Cow<'a, [u8]>>, String> {
    document
        .buffers()
        .map(|buffer| {
            let data: Cow<[u8]> = match buffer.source() {
                gltf::buffer::Source::Bin => Cow::Borrowed(
                    bin.ok_or(format!("buffer {} refers to a BIN chunk the file lacks", buffer.index()))?,
                ),
                gltf::buffer::Source::Uri(uri) => Cow::Owned(read_uri(path, uri)?),
            };
            if data.len() < buffer.length() {
                return Err(format!(
                    "buffer {} declares {} bytes but has {} (truncated file?)",
                    buffer.index(),
                    buffer.length(),
                    data.len()
                ));
            }
            Ok(data)
        })
        .collect()
}

/// The bytes a buffer or image URI names: base64 `data:` URIs, or a relative file path.
pub(crate) fn read_uri(path: &Path, uri: &str) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest.split_once(";base64,").ok_or("data: URI is not base64")?;
        return base64::decode(payload).map_err(|e| format!("data: URI: {e}"));
    }
    let file = uri_file(path, uri)?;
    std::fs::read(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))
}

/// The file a buffer or image URI that is not a `data:` URI names: a relative, percent-encoded path
/// from the folder of the glTF file `path`.
pub(crate) fn uri_file(path: &Path, uri: &str) -> Result<std::path::PathBuf, String> {
    if uri.contains("://") {
        return Err(format!("URI {uri:?}: only relative file paths and data: URIs are supported"));
    }
    let decoded = urlencoding::decode(uri).map_err(|e| format!("URI {uri:?}: {e}"))?;
    Ok(path.parent().unwrap_or(Path::new(".")).join(decoded.as_ref()))
}

/// Triangle-list indices of a TRIANGLE_STRIP or TRIANGLE_FAN, following glTF 2.0 section 3.7.2.1
/// (which keeps every triangle's winding).
pub(crate) fn strip_or_fan_triangles(local: &[u32], mode: Mode) -> Vec<u32> {
    let n = local.len().saturating_sub(2);
    let mut out = Vec::with_capacity(3 * n);
    for i in 0..n {
        out.extend_from_slice(&if mode == Mode::TriangleStrip {
            [local[i], local[i + 1 + i % 2], local[i + 2 - i % 2]]
        } else {
            [local[i + 1], local[i + 2], local[0]]
        });
    }
    out
}

/// The checked bytes of an accessor's buffer view: (data starting at its first element, stride,
/// element size). Sparse substitutions are not applied here ([`read_floats_into`] does).
pub(crate) fn accessor_bytes<'b>(
    accessor: &gltf::Accessor,
    buffers: &'b [Cow<[u8]>],
) -> Result<(&'b [u8], usize, usize), String> {
    let index = accessor.index();
    let view = accessor.view().ok_or(format!("accessor {index} has no buffer view"))?;
    let element = accessor.size();
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!(
            "accessor {index}: byteStride {stride} is smaller than its element ({element} bytes)"
        ));
    }
    let needed = match accessor.count() {
        0 => 0,
        n => (n - 1).checked_mul(stride).and_then(|b| b.checked_add(element)).unwrap_or(usize::MAX),
    };
    let bytes = view_bytes(&view, buffers)?;
    if accessor.offset().checked_add(needed).is_none_or(|end| end > view.length()) {
        return Err(format!(
            "accessor {index} ({} elements of {element} bytes, stride {stride}) runs past buffer view {} ({} bytes)",
            accessor.count(),
            view.index(),
            view.length()
        ));
    }
    Ok((&bytes[accessor.offset()..], stride, element))
}

/// The bytes of a buffer view, checked against its buffer.
pub(crate) fn view_bytes<'b>(
    view: &gltf::buffer::View,
    buffers: &'b [Cow<[u8]>],
) -> Result<&'b [u8], String> {
    let buffer = &buffers[view.buffer().index()];
    view.offset().checked_add(view.length()).and_then(|end| buffer.get(view.offset()..end)).ok_or(format!(
        "buffer view {} ({} bytes at {}) runs past its buffer ({} bytes)",
        view.index(),
        view.length(),
        view.offset(),
        buffer.len()
    ))
}

/// The most elements of a sparse accessor without a buffer view (all zeros but the substitutions):
/// its count is not backed by any bytes, so it is bounded here before allocating (16M elements).
const MAX_VIEWLESS_SPARSE_ELEMENTS: usize = 1 << 24;

/// The reader of one component of `data_type`, converting normalized integers by glTF's rules
/// (KHR_mesh_quantization, normalized UVs and colours); `None` for UNSIGNED_INT, which no float
/// attribute uses.
fn component_reader(data_type: DataType, normalized: bool) -> Option<fn(&[u8]) -> f32> {
    Some(match (data_type, normalized) {
        (DataType::F32, _) => |b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (DataType::U16, true) => |b| u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        (DataType::I16, true) => |b| (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
        (DataType::U8, true) => |b| b[0] as f32 / 255.0,
        (DataType::I8, true) => |b| (b[0] as i8 as f32 / 127.0).max(-1.0),
        (DataType::U16, false) => |b| u16::from_le_bytes([b[0], b[1]]) as f32,
        (DataType::I16, false) => |b| i16::from_le_bytes([b[0], b[1]]) as f32,
        (DataType::U8, false) => |b| b[0] as f32,
        (DataType::I8, false) => |b| b[0] as i8 as f32,
        (DataType::U32, _) => return None,
    })
}

/// A JOINTS_n accessor's values: four joint indices per vertex, of the component types glTF allows
/// (unsigned bytes and shorts).
pub(crate) fn read_joints(accessor: &gltf::Accessor, buffers: &[Cow<[u8]>]) -> Result<Vec<[u16; 4]>, String> {
    if !matches!(accessor.data_type(), gltf::accessor::DataType::U8 | gltf::accessor::DataType::U16) {
        return Err(format!(
            "JOINTS accessor {} has component type {:?} (glTF allows u8 and u16)",
            accessor.index(),
            accessor.data_type()
        ));
    }
    let mut out = Vec::with_capacity(accessor.count());
    read_floats_into::<4, _>(accessor, buffers, &mut out, |j| j.map(|x| x as u16))?;
    Ok(out)
}

/// Appends an accessor of `N` components (1: SCALAR, 2-4: VECn, 16: MAT4) to `out`, through `map`,
/// converting normalized integers by glTF's rules and applying sparse substitutions.
pub(crate) fn read_floats_into<const N: usize, T>(
    accessor: &gltf::Accessor,
    buffers: &[Cow<[u8]>],
    out: &mut Vec<T>,
    map: impl Fn([f32; N]) -> T,
) -> Result<(), String> {
    let expected = match N {
        1 => Dimensions::Scalar,
        2 => Dimensions::Vec2,
        3 => Dimensions::Vec3,
        4 => Dimensions::Vec4,
        _ => Dimensions::Mat4,
    };
    if accessor.dimensions() != expected {
        return Err(format!(
            "accessor {} is {:?}, expected {expected:?}",
            accessor.index(),
            accessor.dimensions()
        ));
    }
    let component = component_reader(accessor.data_type(), accessor.normalized())
        .ok_or(format!("accessor {}: UNSIGNED_INT is not a vertex attribute type", accessor.index()))?;
    let Some(sparse) = accessor.sparse() else {
        return read_dense_into(accessor, buffers, component, out, map);
    };
    let count = accessor.count();
    let mut values: Vec<[f32; N]> = Vec::new();
    if accessor.view().is_some() {
        read_dense_into(accessor, buffers, component, &mut values, |v| v)?;
    } else if count > MAX_VIEWLESS_SPARSE_ELEMENTS {
        return Err(format!(
            "sparse accessor {} declares {count} elements without a buffer view (at most {MAX_VIEWLESS_SPARSE_ELEMENTS})",
            accessor.index()
        ));
    } else {
        values = vec![[0.0; N]; count];
    }
    let at = |what: &str| format!("accessor {} sparse {what}", accessor.index());
    let n = sparse.count();
    let indices = sparse.indices();
    let index_size = match indices.index_type() {
        gltf::accessor::sparse::IndexType::U8 => 1,
        gltf::accessor::sparse::IndexType::U16 => 2,
        gltf::accessor::sparse::IndexType::U32 => 4,
    };
    let index_bytes = view_bytes(&indices.view(), buffers)?
        .get(indices.offset()..)
        .filter(|b| n.checked_mul(index_size).is_some_and(|need| need <= b.len()))
        .ok_or_else(|| format!("{}: {n} indices run past their buffer view", at("indices")))?;
    let element = accessor.size();
    let cs = accessor.data_type().size();
    let value_bytes = view_bytes(&sparse.values().view(), buffers)?
        .get(sparse.values().offset()..)
        .filter(|b| n.checked_mul(element).is_some_and(|need| need <= b.len()))
        .ok_or_else(|| format!("{}: {n} values run past their buffer view", at("values")))?;
    for k in 0..n {
        let b = &index_bytes[k * index_size..];
        let i = match index_size {
            1 => b[0] as usize,
            2 => u16::from_le_bytes([b[0], b[1]]) as usize,
            _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
        };
        let slot = values
            .get_mut(i)
            .ok_or_else(|| format!("{}: index {i} is out of range ({count} elements)", at("indices")))?;
        let value = &value_bytes[k * element..];
        *slot = std::array::from_fn(|c| component(&value[c * cs..]));
    }
    out.extend(values.into_iter().map(map));
    Ok(())
}

/// The dense part of [`read_floats_into`]: the accessor's buffer view.
fn read_dense_into<const N: usize, T>(
    accessor: &gltf::Accessor,
    buffers: &[Cow<[u8]>],
    component: fn(&[u8]) -> f32,
    out: &mut Vec<T>,
    map: impl Fn([f32; N]) -> T,
) -> Result<(), String> {
    let (bytes, stride, _) = accessor_bytes(accessor, buffers)?;
    let count = accessor.count();
    if accessor.data_type() == DataType::F32 {
        // The common case, monomorphised rather than through the component reader.
        out.extend((0..count).map(|i| {
            let element = &bytes[i * stride..i * stride + 4 * N];
            map(std::array::from_fn(|c| {
                f32::from_le_bytes(element[4 * c..4 * c + 4].try_into().expect("4 bytes"))
            }))
        }));
    } else {
        let cs = accessor.data_type().size();
        out.extend((0..count).map(|i| {
            let element = &bytes[i * stride..];
            map(std::array::from_fn(|c| component(&element[c * cs..])))
        }));
    }
    Ok(())
}

/// Appends an index accessor to `out`, each index checked against `vertex_count` and offset by `offset`.
pub(crate) fn read_indices_into(
    accessor: &gltf::Accessor,
    buffers: &[Cow<[u8]>],
    vertex_count: usize,
    offset: u32,
    out: &mut Vec<u32>,
) -> Result<(), String> {
    if accessor.dimensions() != Dimensions::Scalar {
        return Err(format!("index accessor {} is not SCALAR", accessor.index()));
    }
    if accessor.sparse().is_some() {
        return Err(format!("index accessor {} is sparse, which lodbake does not read", accessor.index()));
    }
    let (bytes, stride, _) = accessor_bytes(accessor, buffers)?;
    let count = accessor.count();
    let at = |i: usize| &bytes[i * stride..];
    let start = out.len();
    match accessor.data_type() {
        DataType::U32 => {
            out.extend((0..count).map(|i| u32::from_le_bytes(at(i)[..4].try_into().expect("4 bytes"))))
        }
        DataType::U16 => out.extend((0..count).map(|i| u16::from_le_bytes([at(i)[0], at(i)[1]]) as u32)),
        DataType::U8 => out.extend((0..count).map(|i| at(i)[0] as u32)),
        other => return Err(format!("index accessor {} has component type {other:?}", accessor.index())),
    }
    let appended = &mut out[start..];
    if let Some((corner, &i)) = appended.iter().enumerate().find(|&(_, &i)| i as usize >= vertex_count) {
        return Err(format!("index {i} at corner {corner} is out of range ({vertex_count} vertices)"));
    }
    if offset > 0 {
        appended.iter_mut().for_each(|i| *i += offset);
    }
    Ok(())
}

/// The encoded bytes of an image (from its buffer view or URI) and its MIME type: the declared one,
/// else sniffed from the bytes (PNG or JPEG signature), else `application/octet-stream`.
pub(crate) fn image_bytes<'b>(
    path: &Path,
    image: &gltf::Image,
    buffers: &'b [Cow<[u8]>],
) -> Result<(Cow<'b, [u8]>, String), String> {
    let (bytes, declared): (Cow<[u8]>, Option<&str>) = match image.source() {
        gltf::image::Source::View { view, mime_type } => {
            (Cow::Borrowed(view_bytes(&view, buffers)?), Some(mime_type))
        }
        gltf::image::Source::Uri { uri, mime_type } => {
            (Cow::Owned(read_uri(path, uri).map_err(|e| format!("image {}: {e}", image.index()))?), mime_type)
        }
    };
    let sniffed = if bytes.starts_with(b"\x89PNG") {
        "image/png"
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        "image/jpeg"
    } else {
        "application/octet-stream"
    };
    Ok((bytes, declared.unwrap_or(sniffed).to_string()))
}

/// Decodes a PNG or JPEG image, its size checked against `limits` from the header before decoding
/// allocates for it. A JPEG without its end-of-image marker is refused: the decoder would otherwise
/// fill the missing rows with grey, and a truncated download would pass unnoticed.
pub(crate) fn decode_image(
    bytes: &[u8],
    mime: &str,
    limits: &LoadLimits,
) -> Result<image::DynamicImage, String> {
    let (format, name) = match mime {
        "image/png" if bytes.starts_with(b"\x89PNG") => (image::ImageFormat::Png, "PNG"),
        "image/jpeg" if bytes.starts_with(&[0xFF, 0xD8]) => (image::ImageFormat::Jpeg, "JPEG"),
        "image/png" | "image/jpeg" => {
            return Err(format!("the bytes are not the {mime} they are declared as"));
        }
        other => return Err(format!("{other} images cannot be decoded (lodbake reads PNG and JPEG)")),
    };
    // Decoder messages may end with or hold line breaks: errors are one line.
    let invalid = |e: image::ImageError| {
        format!("invalid {name}: {}", e.to_string().split_whitespace().collect::<Vec<_>>().join(" "))
    };
    let reader = image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
    let (width, height) = reader.into_dimensions().map_err(invalid)?;
    limits.check_texture(width, height)?;
    if format == image::ImageFormat::Jpeg && !jpeg_has_end_marker(bytes) {
        return Err(format!("invalid JPEG: truncated ({} bytes, no end-of-image marker)", bytes.len()));
    }
    image::load_from_memory_with_format(bytes, format).map_err(invalid)
}

/// Whether a JPEG ends with its EOI marker (FF D9), allowing the zero padding some writers append.
fn jpeg_has_end_marker(bytes: &[u8]) -> bool {
    let end = bytes.iter().rposition(|&b| b != 0).map_or(0, |i| i + 1);
    bytes[..end].ends_with(&[0xFF, 0xD9])
}
