//! PLY reading, ASCII and binary of either byte order: the `vertex` element's x, y, z, optional
//! nx, ny, nz, texture coordinates (s/t, u/v, texture_u/texture_v or texture_s/texture_t, flipped to
//! glTF's top-left origin), optional tx, ty, tz, tw tangents (as lodbake writes them), and the `face`
//! element's `vertex_indices` (or `vertex_index`) lists of any integer type, polygons triangulated,
//! or a `tristrips` element's strips (-1 restarts a strip; stitching triangles with a repeated vertex
//! are not triangles and are left out), as range scans such as igea.ply store them. Vertex colours
//! (`red`, `green`, `blue`, optional `alpha`, or `diffuse_red`...) are read by [`load_scene`] as
//! COLOR_0: integers divided by their type's maximum (255 for uchar), floats as they are.
//!
//! One reader serves the three encodings through [`Values`]; every element count of the header is
//! checked against the bytes that follow before anything is allocated from it, so a header that lies
//! is an error naming the element, not an out-of-memory abort.

use crate::ply_header::{self, Element, Encoding, PropertyType, Scalar};
use crate::triangulate::push_fan;
use crate::{FileError, LoadLimits, LoadReport, alloc, read_input};
use glam::{Vec2, Vec3, Vec4};
use lodbake_mesh::Mesh;
use lodbake_scene::{Primitive, Scene};
use std::path::Path;

pub(crate) fn load(path: &Path, limits: &LoadLimits) -> Result<(Mesh, LoadReport), FileError> {
    let mut input = crate::input::open(path)?;
    let header = ply_header::parse(&input.prefix(ply_header::MAX_HEADER_BYTES)?);
    let header = header.map_err(|e| FileError::new(path, e))?;
    check_declared(&header, input.len(), limits).map_err(|e| FileError::new(path, e))?;
    let bytes = input.read_all()?;
    let (mesh, report) = parse(path, &bytes, limits)?;
    drop(bytes);
    crate::validated(path, mesh, report)
}

/// Reads the mesh in the bytes of a PLY file (`path` names it in errors), not yet validated. Vertex
/// colours have no place in a [`Mesh`]: they are reported as ignored.
pub(crate) fn parse(path: &Path, bytes: &[u8], limits: &LoadLimits) -> Result<(Mesh, LoadReport), FileError> {
    let (mesh, colors, mut report) = parse_parts(path, bytes, limits)?;
    if colors.is_some() {
        report.ignore("PLY vertex colours (COLOR_0: read by load_scene)");
    }
    Ok((mesh, report))
}

/// The PLY file at `path` as a scene: one node, one mesh, one primitive with the vertex colours.
pub(crate) fn load_scene(path: &Path, limits: &LoadLimits) -> Result<Scene, FileError> {
    let bytes = read_input(path)?;
    parse_scene(path, &bytes, limits)
}

/// [`load_scene`] of a file's bytes. What the mesh reader reports as ignored is in `dropped`.
pub(crate) fn parse_scene(path: &Path, bytes: &[u8], limits: &LoadLimits) -> Result<Scene, FileError> {
    let (mesh, colors, report) = parse_parts(path, bytes, limits)?;
    let (mesh, report) = crate::validated(path, mesh, report)?;
    let name = path.file_stem().map_or("mesh".into(), |s| s.to_string_lossy().into_owned());
    let mut scene = Scene::single_mesh(&name, vec![Primitive { colors, ..Primitive::new(mesh) }], Vec::new());
    for line in report.ignored {
        scene.report_dropped(line);
    }
    Ok(scene)
}

/// The mesh and vertex colours (linear RGBA) of a PLY file, not yet validated.
fn parse_parts(
    path: &Path,
    bytes: &[u8],
    limits: &LoadLimits,
) -> Result<(Mesh, Option<Vec<Vec4>>, LoadReport), FileError> {
    let header = ply_header::parse(bytes).map_err(|e| FileError::new(path, e))?;
    let body = &bytes[header.body_offset..];
    let format = match header.encoding {
        Encoding::Ascii => "ply-ascii",
        Encoding::BinaryLittleEndian => "ply-binary-little-endian",
        Encoding::BinaryBigEndian => "ply-binary-big-endian",
    };
    let mut report = LoadReport::new(format);
    let result = match header.encoding {
        Encoding::Ascii => read_body(&header.elements, Ascii { bytes: body, pos: 0 }, limits, &mut report),
        encoding => read_body(
            &header.elements,
            Binary { bytes: body, pos: 0, big_endian: encoding == Encoding::BinaryBigEndian },
            limits,
            &mut report,
        ),
    };
    let (mesh, colors) = result.map_err(|e| FileError::new(path, e))?;
    Ok((mesh, colors, report))
}

/// What a header declares, checked from the header alone before the body is read, as [`read_body`]
/// will check it: the triangle limit and the least bytes of each element against the `file_len` bytes
/// there are; then the memory the file and its mesh will take (the file, plus at most 48 bytes per
/// vertex and 12 per face).
fn check_declared(header: &ply_header::Header, file_len: u64, limits: &LoadLimits) -> Result<(), String> {
    let count = |name: &str| header.elements.iter().find(|e| e.name == name).map_or(0, |e| e.count as u64);
    limits.check_triangles(count("face"), "the face element declares at least")?;
    let binary = header.encoding != Encoding::Ascii;
    let mut remaining = usize::try_from(file_len).unwrap_or(usize::MAX).saturating_sub(header.body_offset);
    let (mut vertices, mut faces) = (false, false);
    for element in &header.elements {
        if vertices && faces {
            break;
        }
        remaining -= check_count(element, binary, remaining)?;
        vertices |= element.name == "vertex";
        faces |= element.name == "face";
    }
    let mesh_bytes = count("vertex").saturating_mul(48).saturating_add(count("face").saturating_mul(12));
    alloc::check_available(file_len.saturating_add(mesh_bytes), "the file and the mesh it declares")
}

/// A stream of property values, whatever the encoding.
trait Values {
    /// The next value, of type `ty`, as f64 (exact for every PLY type but 64-bit integers, which PLY
    /// does not have).
    fn next(&mut self, ty: Scalar) -> Result<f64, String>;
    /// Bytes left, to check header counts against.
    fn remaining(&self) -> usize;
    fn is_binary(&self) -> bool;
}

struct Binary<'a> {
    bytes: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl Values for Binary<'_> {
    fn next(&mut self, ty: Scalar) -> Result<f64, String> {
        let end = self.pos + ty.size();
        let b = self.bytes.get(self.pos..end).ok_or("the data ends early (truncated file)")?;
        self.pos = end;
        macro_rules! read {
            ($t:ty, $n:literal) => {{
                let a: [u8; $n] = b.try_into().expect("slice of the type's size");
                (if self.big_endian { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
            }};
        }
        Ok(match ty {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => read!(i16, 2),
            Scalar::U16 => read!(u16, 2),
            Scalar::I32 => read!(i32, 4),
            Scalar::U32 => read!(u32, 4),
            Scalar::F32 => read!(f32, 4),
            Scalar::F64 => read!(f64, 8),
        })
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn is_binary(&self) -> bool {
        true
    }
}

struct Ascii<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Values for Ascii<'_> {
    fn next(&mut self, ty: Scalar) -> Result<f64, String> {
        let rest = &self.bytes[self.pos..];
        let start = rest
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .ok_or("the data ends early (truncated file)")?;
        let len = rest[start..].iter().position(|b| b.is_ascii_whitespace()).unwrap_or(rest.len() - start);
        self.pos += start + len;
        let token = std::str::from_utf8(&rest[start..start + len]).map_err(|_| "a value is not text")?;
        let invalid = || format!("invalid {ty:?} value {token:?}");
        match ty {
            // Parsed as f32 directly: going through f64 would round twice.
            Scalar::F32 => token.parse::<f32>().map(f64::from).map_err(|_| invalid()),
            Scalar::F64 => token.parse::<f64>().map_err(|_| invalid()),
            _ => token.parse::<i64>().map(|i| i as f64).map_err(|_| invalid()),
        }
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn is_binary(&self) -> bool {
        false
    }
}

/// Where a vertex property goes in the mesh.
#[derive(Clone, Copy, PartialEq)]
enum Slot {
    Position(usize),
    Normal(usize),
    Uv(usize),
    Tangent(usize),
    /// Red, green, blue, alpha.
    Color(usize),
    Ignored,
}

const UV_NAMES: [[&str; 2]; 4] =
    [["s", "t"], ["u", "v"], ["texture_u", "texture_v"], ["texture_s", "texture_t"]];

/// The slot of every property of the vertex element; attributes with a missing component are ignored.
fn vertex_slots(element: &Element, report: &mut LoadReport) -> Result<(Vec<Slot>, [bool; 4]), String> {
    let mut slots = vec![Slot::Ignored; element.properties.len()];
    let mut assign = |names: &[&str], slot: fn(usize) -> Slot| -> bool {
        let found: Vec<Option<usize>> = names.iter().map(|n| element.property(n)).collect();
        let all = found.iter().all(|f| f.is_some());
        if all {
            for (k, f) in found.into_iter().enumerate() {
                slots[f.expect("all found")] = slot(k);
            }
        }
        all
    };
    if !assign(&["x", "y", "z"], Slot::Position) {
        return Err("the vertex element lacks an x, y or z property".to_string());
    }
    let normals = assign(&["nx", "ny", "nz"], Slot::Normal);
    let uvs = UV_NAMES.iter().any(|names| assign(names, Slot::Uv));
    let tangents = assign(&["tx", "ty", "tz", "tw"], Slot::Tangent);
    let colors = [
        ["red", "green", "blue", "alpha"],
        ["diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"],
    ]
    .iter()
    .any(|names| assign(names, Slot::Color) || assign(&names[..3], Slot::Color));
    for (property, slot) in element.properties.iter().zip(&slots) {
        if *slot == Slot::Ignored {
            report.ignore(format!("PLY vertex property {}", property.name));
        }
    }
    Ok((slots, [normals, uvs, tangents, colors]))
}

/// Checks a header count against the `remaining` bytes, before anything is allocated from it; returns
/// the least bytes the element takes.
fn check_count(element: &Element, binary: bool, remaining: usize) -> Result<usize, String> {
    let min = element.min_item_bytes(binary);
    match element.count.checked_mul(min) {
        Some(need) if need <= remaining => Ok(need),
        _ => Err(format!(
            "the header declares {} {} elements (at least {min} bytes each) but only {remaining} bytes \
             follow (truncated file or wrong header)",
            element.count, element.name,
        )),
    }
}

fn read_body(
    elements: &[Element],
    mut values: impl Values,
    limits: &LoadLimits,
    report: &mut LoadReport,
) -> Result<(Mesh, Option<Vec<Vec4>>), String> {
    let vertex_element = elements.iter().find(|e| e.name == "vertex").ok_or("no vertex element")?;
    let face_element = elements
        .iter()
        .find(|e| e.name == "face" || e.name == "tristrips")
        .ok_or("no face or tristrips element (a point cloud?)")?;
    // Every face is at least one triangle (a strip may be none).
    if face_element.name == "face" {
        limits.check_triangles(face_element.count as u64, "the face element declares at least")?;
    }
    let vertex_count = vertex_element.count;
    if vertex_count > u32::MAX as usize {
        return Err(format!("{vertex_count} vertices do not fit 32-bit indices"));
    }
    let mut mesh = Mesh::default();
    let mut colors: Option<Vec<Vec4>> = None;
    let (mut read_vertices, mut read_faces) = (false, false);
    for element in elements {
        if read_vertices && read_faces {
            report.ignore(format!("PLY element {} ({} items)", element.name, element.count));
            continue;
        }
        check_count(element, values.is_binary(), values.remaining())?;
        let context = |i: usize, e: String| format!("{} {i} of {}: {e}", element.name, element.count);
        if element.name == "vertex" && !read_vertices {
            read_vertices = true;
            let (slots, [normals, uvs, tangents, has_colors]) = vertex_slots(element, report)?;
            colors = has_colors.then(|| Vec::with_capacity(element.count));
            mesh.positions.reserve_exact(element.count);
            mesh.normals = normals.then(|| Vec::with_capacity(element.count));
            mesh.uvs = uvs.then(|| Vec::with_capacity(element.count));
            mesh.tangents = tangents.then(|| Vec::with_capacity(element.count));
            for i in 0..element.count {
                let (mut p, mut n, mut uv, mut t) = ([0f64; 3], [0f64; 3], [0f64; 2], [0f64; 4]);
                let mut c = [0f64, 0.0, 0.0, 1.0];
                for (property, &slot) in element.properties.iter().zip(&slots) {
                    let PropertyType::Scalar(ty) = property.ty else {
                        skip_list(&property.ty, &mut values).map_err(|e| context(i, e))?;
                        continue;
                    };
                    let value = values.next(ty).map_err(|e| context(i, e))?;
                    match slot {
                        Slot::Position(k) => p[k] = value,
                        Slot::Normal(k) => n[k] = value,
                        Slot::Uv(k) => uv[k] = value,
                        Slot::Tangent(k) => t[k] = value,
                        Slot::Color(k) => c[k] = value / color_scale(ty),
                        Slot::Ignored => {}
                    }
                }
                mesh.positions.push(Vec3::from_array(p.map(|x| x as f32)));
                if let Some(normals) = &mut mesh.normals {
                    normals.push(Vec3::from_array(n.map(|x| x as f32)));
                }
                if let Some(uvs) = &mut mesh.uvs {
                    // PLY's v grows upwards; flipped in f64 so that our writer's flip is undone exactly.
                    uvs.push(Vec2::new(uv[0] as f32, (1.0 - uv[1]) as f32));
                }
                if let Some(tangents) = &mut mesh.tangents {
                    tangents.push(Vec4::from_array(t.map(|x| x as f32)));
                }
                if let Some(colors) = &mut colors {
                    colors.push(Vec4::from_array(c.map(|x| x as f32)));
                }
            }
        } else if element.name == face_element.name && !read_faces {
            read_faces = true;
            let strips = element.name == "tristrips";
            mesh.indices = read_faces_of(element, vertex_count, strips, &mut values, report)?;
            limits.check_triangles(mesh.indices.len() as u64 / 3, "the faces triangulate to")?;
        } else {
            report.ignore(format!("PLY element {} ({} items)", element.name, element.count));
            for i in 0..element.count {
                for property in &element.properties {
                    skip_value(&property.ty, &mut values).map_err(|e| context(i, e))?;
                }
            }
        }
    }
    Ok((mesh, colors))
}

/// What a colour component of type `ty` is divided by to give [0, 1]: the integer type's maximum.
fn color_scale(ty: Scalar) -> f64 {
    match ty {
        Scalar::U8 | Scalar::I8 => 255.0,
        Scalar::U16 | Scalar::I16 => 65535.0,
        Scalar::U32 | Scalar::I32 => u32::MAX as f64,
        Scalar::F32 | Scalar::F64 => 1.0,
    }
}

/// The triangles of a `face` element's polygons or, with `strips`, of a `tristrips` element's strips.
fn read_faces_of(
    element: &Element,
    vertex_count: usize,
    strips: bool,
    values: &mut impl Values,
    report: &mut LoadReport,
) -> Result<Vec<u32>, String> {
    let list = ["vertex_indices", "vertex_index"]
        .iter()
        .find_map(|n| element.property(n))
        .filter(|&k| matches!(element.properties[k].ty, PropertyType::List { .. }))
        .ok_or(format!("the {} element has no vertex_indices list", element.name))?;
    for (k, property) in element.properties.iter().enumerate() {
        if k != list {
            report.ignore(format!("PLY face property {}", property.name));
        }
    }
    // Reserve for triangles as far as the bytes left could hold them (a count byte and three indices,
    // or "3 a b c\n" in ASCII), not as far as the header claims.
    let triangle_bytes = match element.properties[list].ty {
        PropertyType::List { count, item } if values.is_binary() => count.size() + 3 * item.size(),
        _ => 8,
    };
    let mut indices = Vec::with_capacity(3 * element.count.min(values.remaining() / triangle_bytes));
    let mut polygon: Vec<u32> = Vec::with_capacity(8);
    for f in 0..element.count {
        let context = |e: String| format!("face {f} of {}: {e}", element.count);
        for (k, property) in element.properties.iter().enumerate() {
            match (&property.ty, k == list) {
                (PropertyType::List { count, item }, true) => {
                    let n = values.next(*count).map_err(context)?;
                    if n < 0.0 {
                        return Err(context(format!("negative corner count {n}")));
                    }
                    polygon.clear();
                    for _ in 0..n as usize {
                        let index = values.next(*item).map_err(context)?;
                        if strips && index == -1.0 {
                            polygon.push(STRIP_RESTART);
                            continue;
                        }
                        if index < 0.0 || index >= vertex_count as f64 {
                            return Err(context(format!(
                                "vertex index {index} is out of range ({vertex_count} vertices)"
                            )));
                        }
                        polygon.push(index as u32);
                    }
                }
                (ty, _) => skip_value(ty, values).map_err(context)?,
            }
        }
        if strips {
            for strip in polygon.split(|&i| i == STRIP_RESTART) {
                push_strip(strip, &mut indices);
            }
            continue;
        }
        match polygon.len() {
            0..3 => report.degenerate_faces_dropped += 1,
            3 => indices.extend_from_slice(&polygon),
            _ => {
                report.polygons_triangulated += 1;
                push_fan(&polygon, &mut indices);
            }
        }
    }
    Ok(indices)
}

/// The -1 of a `tristrips` list, which ends a strip and starts the next.
const STRIP_RESTART: u32 = u32::MAX;

/// Appends the triangles of one strip, every other one with two corners swapped so that all keep the
/// first one's winding (glTF 2.0's TRIANGLE_STRIP order); those with a repeated vertex, which strip
/// writers use to stitch strips together, have no area and are left out.
fn push_strip(strip: &[u32], indices: &mut Vec<u32>) {
    for i in 0..strip.len().saturating_sub(2) {
        let t = [strip[i], strip[i + 1 + i % 2], strip[i + 2 - i % 2]];
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            indices.extend_from_slice(&t);
        }
    }
}

fn skip_value(ty: &PropertyType, values: &mut impl Values) -> Result<(), String> {
    match ty {
        PropertyType::Scalar(s) => values.next(*s).map(|_| ()),
        list => skip_list(list, values),
    }
}

fn skip_list(ty: &PropertyType, values: &mut impl Values) -> Result<(), String> {
    if let PropertyType::List { count, item } = ty {
        let n = values.next(*count)?;
        for _ in 0..n.max(0.0) as usize {
            values.next(*item)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::load;
    use crate::test_util::temp_dir;
    use glam::{Vec2, Vec3};

    fn load_bytes(test: &str, bytes: &[u8]) -> Result<crate::Loaded, crate::FileError> {
        let dir = temp_dir(test);
        let path = dir.join("m.ply");
        std::fs::write(&path, bytes).unwrap();
        let result = load(&path);
        std::fs::remove_dir_all(&dir).unwrap();
        result
    }

    const ASCII_QUAD: &str = "ply\nformat ascii 1.0\ncomment a unit quad\nelement vertex 4\nproperty float x\n\
        property float y\nproperty float z\nproperty float texture_u\nproperty float texture_v\n\
        property uchar red\nelement face 1\nproperty list uchar int vertex_index\nend_header\n\
        0 0 0 0 0 255\n1 0 0 1 0 255\n1 1 0 1 1 255\n0 1 0 0 1 255\n4 0 1 2 3\n";

    #[test]
    fn ascii_quad_is_triangulated_with_flipped_uvs() {
        let loaded = load_bytes("ply-ascii", ASCII_QUAD.as_bytes()).unwrap();
        let m = &loaded.mesh;
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(m.positions[2], Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(m.uvs.as_ref().unwrap()[..2], [Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0)]);
        assert_eq!(loaded.report.polygons_triangulated, 1);
        assert_eq!(loaded.report.ignored, vec!["PLY vertex property red"]);
        assert_eq!(loaded.report.format, "ply-ascii");
    }

    /// The same quad as binary big-endian with double positions and ushort indices, plus an element
    /// after the faces.
    #[test]
    fn big_endian_with_other_types_gives_the_same_mesh() {
        let mut bytes = b"ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty double x\n\
            property double y\nproperty double z\nelement face 2\nproperty list uchar ushort vertex_indices\n\
            element edge 1\nproperty int vertex1\nend_header\n"
            .to_vec();
        for p in [[0f64, 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]] {
            p.iter().for_each(|x| bytes.extend_from_slice(&x.to_be_bytes()));
        }
        for face in [[0u16, 1, 2], [0, 2, 3]] {
            bytes.push(3);
            face.iter().for_each(|i| bytes.extend_from_slice(&i.to_be_bytes()));
        }
        bytes.extend_from_slice(&7i32.to_be_bytes());
        let loaded = load_bytes("ply-be", &bytes).unwrap();
        assert_eq!(loaded.mesh.indices, vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(loaded.mesh.positions[2], Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(loaded.report.ignored, vec!["PLY element edge (1 items)"]);
        // A header claiming more faces than the bytes can hold is caught before reading.
        let lying =
            String::from_utf8_lossy(&bytes).replace("element face 2", "element face 9000000").into_bytes();
        let e = load_bytes("ply-lie", &lying).unwrap_err().to_string();
        assert!(
            e.contains("the header declares 9000000 face elements (at least 1 bytes each) but only"),
            "{e}"
        );
    }

    #[test]
    fn bad_index_and_truncation_are_errors() {
        let e = load_bytes("ply-index", ASCII_QUAD.replace("4 0 1 2 3", "3 0 1 9").as_bytes()).unwrap_err();
        assert!(e.to_string().ends_with("face 0 of 1: vertex index 9 is out of range (4 vertices)"), "{e}");
        let e = load_bytes("ply-cut", &ASCII_QUAD.as_bytes()[..ASCII_QUAD.len() - 4]).unwrap_err();
        assert!(e.to_string().ends_with("face 0 of 1: the data ends early (truncated file)"), "{e}");
        let e = load_bytes("ply-points", ASCII_QUAD.replace("face", "point").as_bytes()).unwrap_err();
        assert!(e.to_string().ends_with("no face or tristrips element (a point cloud?)"), "{e}");
    }
}
