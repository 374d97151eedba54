//! Wavefront OBJ reading: `v`, `vt`, `vn` and `f` lines; polygons triangulated; 1-based and negative
//! (relative) indices; `vt` flipped to glTF's top-left origin (`v = 1 - v`, in float64 so that our
//! writer's flip is undone exactly).
//!
//! OBJ indexes positions, UVs and normals separately per face corner; a [`Mesh`] has one index per
//! vertex. Each distinct (v, vt, vn) triple becomes one vertex, numbered in the order of the sorted
//! triples: a file written by [`crate::save`] (`f i/i/i`) comes back in its original vertex order. A
//! file whose faces use `v` only keeps its positions exactly as listed, unused ones included.
//!
//! [`load_scene`] also reads vertex colours (`v x y z r g b`, as MeshLab and scanners write them) as
//! COLOR_0, and materials: each `usemtl` material becomes one primitive (in order of first use, faces
//! before any `usemtl` forming one with the default material), described by the `mtllib` files
//! ([`crate::mtl_read`]) with their textures.

use crate::triangulate::push_fan;
use crate::{FileError, LoadLimits, LoadReport, SceneOptions, gltf_accessor, mtl_read, read_input};
use glam::{Vec2, Vec3};
use lodbake_mesh::Mesh;
use lodbake_scene::{Image, Material, Primitive, Scene, Texture, TextureRef};
use std::io::{BufRead, Read};
use std::path::Path;

/// A corner reference that is absent (`f 1//3` has no vt).
const NONE: u32 = u32::MAX;

/// What the statements of the file hold, before corners are turned into vertices.
#[derive(Default)]
struct Parsed {
    positions: Vec<Vec3>,
    uvs: Vec<Vec2>,
    normals: Vec<Vec3>,
    /// (v, vt, vn) per triangle corner, 0-based, `NONE` where absent.
    corners: Vec<[u32; 3]>,
    /// `v` line colours (r, g, b), one per position from the first coloured `v` on (NaN for a `v`
    /// without one); empty when no `v` has a colour.
    colors: Vec<Vec3>,
    /// The `usemtl` names, in order of first use.
    material_names: Vec<String>,
    /// Per triangle, its `usemtl` material (index in `material_names`), `NONE` before any.
    triangle_material: Vec<u32>,
    /// The `mtllib` file names, in order.
    mtllibs: Vec<String>,
}

/// [`parse_bytes`] of the file at `path`, validated. The file is streamed line by line, never held
/// whole, so a file over the triangle limit is refused at the face that passes it, having read only that
/// far, and peak memory is parse + mesh.
pub(crate) fn load(path: &Path, limits: &LoadLimits) -> Result<(Mesh, LoadReport), FileError> {
    let reader = crate::input::open(path)?.reader()?;
    let mut report = LoadReport::new("obj");
    let parsed = parse(reader, limits, &mut report).map_err(|e| FileError::new(path, e))?;
    let mesh = build_mesh(parsed, &mut report).map_err(|e| FileError::new(path, e))?;
    crate::validated(path, mesh, report)
}

/// Reads the mesh in the bytes of an OBJ file (`path` names it in errors), not yet validated.
pub(crate) fn parse_bytes(
    path: &Path,
    bytes: &[u8],
    limits: &LoadLimits,
) -> Result<(Mesh, LoadReport), FileError> {
    let mut report = LoadReport::new("obj");
    let parsed = parse(bytes, limits, &mut report).map_err(|e| FileError::new(path, e))?;
    let mesh = build_mesh(parsed, &mut report).map_err(|e| FileError::new(path, e))?;
    Ok((mesh, report))
}

/// The longest line read, in bytes: far more than any real statement (a face of 40 000 corners), and a
/// bound on what a file without line breaks (`/dev/zero`'s content, a binary file) makes us hold.
const MAX_LINE_BYTES: u64 = 1 << 20;

fn parse(mut reader: impl BufRead, limits: &LoadLimits, report: &mut LoadReport) -> Result<Parsed, String> {
    let mut parsed = Parsed::default();
    let mut face: Vec<[u32; 3]> = Vec::with_capacity(8);
    let mut material = NONE;
    let mut buffer = Vec::new();
    for line_number in 1usize.. {
        let at = |problem: String| format!("line {line_number}: {problem}");
        buffer.clear();
        let read = (&mut reader).take(MAX_LINE_BYTES + 1).read_until(b'\n', &mut buffer);
        match read.map_err(|e| at(format!("cannot read: {e}")))? {
            0 => break,
            n if n as u64 > MAX_LINE_BYTES => {
                return Err(at(format!("longer than {MAX_LINE_BYTES} bytes (is this an OBJ file?)")));
            }
            _ => {}
        }
        let line = buffer.strip_suffix(b"\n").unwrap_or(&buffer);
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if line.first().is_none_or(|&b| b == b'#') {
            continue;
        }
        let Ok(line) = std::str::from_utf8(line) else {
            // Names (g, o, usemtl, mtllib) may be in a legacy 8-bit encoding and are not needed; data
            // statements are ASCII, so a non-UTF-8 one means this is not an OBJ file.
            let keyword = line.split(u8::is_ascii_whitespace).find(|t| !t.is_empty()).unwrap_or_default();
            if matches!(keyword, b"v" | b"vt" | b"vn" | b"f") || !keyword.is_ascii() {
                return Err(at("not UTF-8 text (is this an OBJ file?)".into()));
            }
            report.ignore("OBJ statements that are not UTF-8 (names in a legacy encoding)");
            continue;
        };
        let mut tokens = line.split_ascii_whitespace();
        let Some(keyword) = tokens.next() else { continue };
        match keyword {
            "v" => {
                let [x, y, z] = numbers::<f32, 3>(&mut tokens).map_err(at)?;
                parsed.positions.push(Vec3::new(x, y, z));
                let rest: Vec<&str> = tokens.collect();
                if rest.len() == 3 {
                    let [r, g, b] = numbers::<f32, 3>(&mut rest.into_iter()).map_err(at)?;
                    if parsed.colors.is_empty() {
                        parsed.colors.resize(parsed.positions.len() - 1, Vec3::NAN);
                    }
                    parsed.colors.push(Vec3::new(r, g, b));
                } else {
                    if !rest.is_empty() {
                        report.ignore("OBJ v: values after x y z that are not r g b (w)");
                    }
                    if !parsed.colors.is_empty() {
                        parsed.colors.push(Vec3::NAN);
                    }
                }
            }
            "vt" => {
                let u: f64 = number(tokens.next()).map_err(at)?;
                // A missing v is 0 (the OBJ default), i.e. the bottom of the image.
                let v: f64 = tokens.next().map_or(Ok(0.0), |t| number(Some(t))).map_err(at)?;
                parsed.uvs.push(Vec2::new(u as f32, (1.0 - v) as f32));
            }
            "vn" => {
                let [x, y, z] = numbers::<f32, 3>(&mut tokens).map_err(at)?;
                parsed.normals.push(Vec3::new(x, y, z));
            }
            "f" => {
                face.clear();
                for token in tokens {
                    face.push(corner(token, &parsed).map_err(at)?);
                }
                if face.len() < 3 {
                    report.degenerate_faces_dropped += 1;
                    continue;
                }
                if face.len() > 3 {
                    report.polygons_triangulated += 1;
                }
                let triangles = push_fan(&face, &mut parsed.corners);
                parsed.triangle_material.extend(std::iter::repeat_n(material, triangles));
                limits.check_triangles(parsed.corners.len() as u64 / 3, "the faces reach").map_err(at)?;
            }
            "usemtl" => {
                let name = line.trim_start()[keyword.len()..].trim().to_string();
                material = match parsed.material_names.iter().position(|n| *n == name) {
                    Some(i) => i as u32,
                    None => {
                        parsed.material_names.push(name);
                        parsed.material_names.len() as u32 - 1
                    }
                };
            }
            "mtllib" => parsed.mtllibs.extend(tokens.map(str::to_string)),
            other => report.ignore(format!("OBJ statement `{other}`")),
        }
    }
    Ok(parsed)
}

fn number<T: std::str::FromStr>(token: Option<&str>) -> Result<T, String> {
    let token = token.ok_or("missing number")?;
    token.parse().map_err(|_| format!("invalid number {token:?}"))
}

fn numbers<'a, T: std::str::FromStr + Default + Copy, const N: usize>(
    tokens: &mut impl Iterator<Item = &'a str>,
) -> Result<[T; N], String> {
    let mut out = [T::default(); N];
    for value in &mut out {
        *value = number(tokens.next())?;
    }
    Ok(out)
}

/// One face corner `v`, `v/vt`, `v//vn` or `v/vt/vn`, resolved to 0-based indices.
fn corner(token: &str, parsed: &Parsed) -> Result<[u32; 3], String> {
    let mut parts = token.split('/');
    let mut resolve = |count: usize, what: &str| -> Result<u32, String> {
        match parts.next() {
            None | Some("") => Ok(NONE),
            Some(text) => {
                let i: i64 =
                    text.parse().map_err(|_| format!("invalid {what} index {text:?} in {token:?}"))?;
                // Positive indices count from 1; negative ones back from the last element defined.
                let resolved = if i > 0 { i - 1 } else { count as i64 + i };
                if i == 0 || resolved < 0 {
                    return Err(format!(
                        "{what} index {i} in {token:?} refers to no {what} ({count} so far)"
                    ));
                }
                u32::try_from(resolved).map_err(|_| format!("{what} index {i} is too large"))
            }
        }
    };
    let v = resolve(parsed.positions.len(), "v")?;
    let vt = resolve(parsed.uvs.len(), "vt")?;
    let vn = resolve(parsed.normals.len(), "vn")?;
    if v == NONE {
        return Err(format!("face corner {token:?} has no vertex index"));
    }
    Ok([v, vt, vn])
}

/// The merged mesh of every face (what [`crate::load`] gives): materials and colours are reported as
/// ignored.
fn build_mesh(mut parsed: Parsed, report: &mut LoadReport) -> Result<Mesh, String> {
    check_corners(&parsed)?;
    for (present, what) in [
        (!parsed.material_names.is_empty(), "OBJ statement `usemtl`"),
        (!parsed.mtllibs.is_empty(), "OBJ statement `mtllib`"),
        (!parsed.colors.is_empty(), "OBJ v: vertex colours (COLOR_0: read by load_scene)"),
    ] {
        if present {
            report.ignore(what);
        }
    }
    let corners = std::mem::take(&mut parsed.corners);
    let (mesh, _) = build_group(&mut parsed, &corners, false, report)?;
    Ok(mesh)
}

/// Every face corner refers to a line the file has.
fn check_corners(parsed: &Parsed) -> Result<(), String> {
    let Parsed { positions, uvs, normals, corners, .. } = parsed;
    for (what, k, count) in [("v", 0, positions.len()), ("vt", 1, uvs.len()), ("vn", 2, normals.len())] {
        if let Some(c) = corners.iter().find(|c| c[k] != NONE && c[k] as usize >= count) {
            return Err(format!("a face uses {what} {} but the file has {count} `{what}` lines", c[k] + 1));
        }
    }
    Ok(())
}

/// The mesh of the triangles with `corners` (checked by [`check_corners`]), and for each of its
/// vertices the `v` line it comes from. Without `compact` and with positions only, the positions are
/// moved out of `parsed` as listed (unused ones included); with `compact`, only used ones are kept.
fn build_group(
    parsed: &mut Parsed,
    corners: &[[u32; 3]],
    compact: bool,
    report: &mut LoadReport,
) -> Result<(Mesh, Vec<u32>), String> {
    // An attribute that some corners lack cannot be a per-vertex attribute of the whole mesh.
    let mut keep_attribute = |k: usize, what: &str| {
        let with = corners.iter().filter(|c| c[k] != NONE).count();
        if with > 0 && with < corners.len() {
            report.ignore(format!(
                "{what}: {} of {} face corners have none, so all were dropped",
                corners.len() - with,
                corners.len()
            ));
        }
        with > 0 && with == corners.len()
    };
    let (has_uvs, has_normals) = (keep_attribute(1, "vt"), keep_attribute(2, "vn"));
    if !has_uvs && !has_normals && !compact {
        let indices = corners.iter().map(|c| c[0]).collect();
        let positions = std::mem::take(&mut parsed.positions);
        let sources = (0..positions.len() as u32).collect();
        return Ok((Mesh { positions, indices, ..Mesh::default() }, sources));
    }

    let key = |c: &[u32; 3]| [c[0], if has_uvs { c[1] } else { NONE }, if has_normals { c[2] } else { NONE }];
    let mut vertices: Vec<[u32; 3]> = corners.iter().map(key).collect();
    vertices.sort_unstable();
    vertices.dedup();
    let indices = corners
        .iter()
        .map(|c| vertices.binary_search(&key(c)).expect("every corner's key is in the sorted set") as u32)
        .collect();
    let distinct_positions = {
        let mut v: Vec<u32> = vertices.iter().map(|k| k[0]).collect();
        v.dedup();
        v.len()
    };
    report.vertices_split_for_attributes += vertices.len() - distinct_positions;
    if !compact && distinct_positions < parsed.positions.len() {
        report.ignore(format!("{} `v` lines that no face uses", parsed.positions.len() - distinct_positions));
    }
    let Parsed { positions, uvs, normals, .. } = parsed;
    let mesh = Mesh {
        positions: vertices.iter().map(|k| positions[k[0] as usize]).collect(),
        uvs: has_uvs.then(|| vertices.iter().map(|k| uvs[k[1] as usize]).collect()),
        normals: has_normals.then(|| vertices.iter().map(|k| normals[k[2] as usize]).collect()),
        tangents: None,
        indices,
    };
    Ok((mesh, vertices.iter().map(|k| k[0]).collect()))
}

/// The OBJ file at `path` as a scene (see the module's documentation).
pub(crate) fn load_scene(path: &Path, options: &SceneOptions) -> Result<Scene, FileError> {
    let bytes = read_input(path)?;
    parse_scene(path, &bytes, options)
}

/// [`load_scene`] of a file's bytes; `mtllib` files and textures are looked up beside `path`.
pub(crate) fn parse_scene(path: &Path, bytes: &[u8], options: &SceneOptions) -> Result<Scene, FileError> {
    let err = |e: String| FileError::new(path, e);
    let mut report = LoadReport::new("obj");
    let mut parsed = parse(bytes, &options.limits, &mut report).map_err(err)?;
    check_corners(&parsed).map_err(err)?;
    let mut scene = Scene::default();
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut library: Vec<(std::path::PathBuf, mtl_read::MtlMaterial)> = Vec::new();
    for name in &parsed.mtllibs {
        let file = folder.join(name);
        match std::fs::read_to_string(&file) {
            Ok(text) => {
                let mtl_folder = file.parent().unwrap_or(folder).to_path_buf();
                let materials =
                    mtl_read::parse(&text, &mut scene.dropped).map_err(|e| FileError::new(&file, e))?;
                library.extend(materials.into_iter().map(|m| (mtl_folder.clone(), m)));
            }
            Err(e) => scene.report_dropped(format!("mtllib {name}: cannot read {}: {e}", file.display())),
        }
    }
    // Materials, in order of first use, with their textures (one image per distinct file).
    let mut images: Vec<std::path::PathBuf> = Vec::new();
    for name in &parsed.material_names {
        let Some((mtl_folder, mtl)) = library.iter().find(|(_, m)| m.name == *name) else {
            scene.report_dropped(format!(
                "usemtl {name}: no such material in the mtllib files (default material)"
            ));
            scene.materials.push(Material { name: Some(name.clone()), ..Material::default() });
            continue;
        };
        let mut material = mtl.material.clone();
        for (file, slot) in [
            (&mtl.base_color_map, &mut material.base_color_texture),
            (&mtl.normal_map, &mut material.normal_texture),
        ] {
            let Some(file) = file else { continue };
            let image_path = mtl_folder.join(file);
            let texture = match images.iter().position(|p| *p == image_path) {
                Some(t) => t,
                None => {
                    let encoded = match std::fs::read(&image_path) {
                        Ok(bytes) => bytes,
                        Err(e) => {
                            scene.report_dropped(format!(
                                "material {name}: texture {}: cannot read: {e}",
                                image_path.display()
                            ));
                            continue;
                        }
                    };
                    let mime = if encoded.starts_with(b"\x89PNG") { "image/png" } else { "image/jpeg" };
                    let pixels = match options.decode_images {
                        true => Some(
                            gltf_accessor::decode_image(&encoded, mime, &options.limits)
                                .map_err(|e| FileError::new(&image_path, e))?,
                        ),
                        false => None,
                    };
                    scene.images.push(Image {
                        name: None,
                        mime: mime.into(),
                        encoded,
                        pixels,
                        uri: Some(file.clone()),
                    });
                    scene.textures.push(Texture { image: images.len(), ..Texture::default() });
                    images.push(image_path);
                    images.len() - 1
                }
            };
            *slot = Some(TextureRef { texture, ..TextureRef::default() });
        }
        scene.materials.push(material);
    }
    // One primitive per material, in order of first use.
    let mut groups: Vec<(u32, Vec<[u32; 3]>)> = Vec::new();
    for (t, &m) in parsed.triangle_material.iter().enumerate() {
        let group = match groups.iter().position(|(g, _)| *g == m) {
            Some(g) => g,
            None => {
                groups.push((m, Vec::new()));
                groups.len() - 1
            }
        };
        groups[group].1.extend_from_slice(&parsed.corners[3 * t..3 * t + 3]);
    }
    let compact = groups.len() > 1;
    let colors = std::mem::take(&mut parsed.colors);
    let mut primitives = Vec::new();
    for (material, corners) in groups {
        let (mesh, sources) = build_group(&mut parsed, &corners, compact, &mut report).map_err(err)?;
        let (mesh, _) = crate::validated(path, mesh, LoadReport::default())?;
        let mut primitive = Primitive::new(mesh);
        primitive.material = (material != NONE).then_some(material as usize);
        if !colors.is_empty() {
            let rgb: Vec<Vec3> = sources.iter().map(|&v| colors[v as usize]).collect();
            if rgb.iter().any(|c| c.is_nan()) {
                report.ignore("OBJ v: vertex colours (some `v` lines have none, so all were dropped)");
            } else {
                primitive.colors = Some(rgb.into_iter().map(|c| c.extend(1.0)).collect());
            }
        }
        primitives.push(primitive);
    }
    if primitives.is_empty() {
        return Err(err("the mesh has no triangles".into()));
    }
    let name = path.file_stem().map_or("mesh".into(), |s| s.to_string_lossy().into_owned());
    let materials = std::mem::take(&mut scene.materials);
    let single = Scene::single_mesh(&name, primitives, materials);
    scene.scenes = single.scenes;
    scene.default_scene = single.default_scene;
    scene.nodes = single.nodes;
    scene.meshes = single.meshes;
    scene.materials = single.materials;
    for line in report.ignored {
        scene.report_dropped(line);
    }
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use crate::load;
    use crate::test_util::temp_dir;
    use glam::{Vec2, Vec3};

    fn load_text(test: &str, text: &str) -> Result<crate::Loaded, crate::FileError> {
        let dir = temp_dir(test);
        let path = dir.join("m.obj");
        std::fs::write(&path, text).unwrap();
        let result = load(&path);
        std::fs::remove_dir_all(&dir).unwrap();
        result
    }

    #[test]
    fn quad_with_negative_indices_and_seam_splits_vertices() {
        // A quad (two UVs on vertex 3 through a second face) with relative indices and v flipped.
        let text = "# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.25\n\
                    g part\nf -4/1 -3/2 -2/3 -1/4\nf 1/5 3/3 4/4\r\n";
        let loaded = load_text("obj-quad", text).unwrap();
        let m = &loaded.mesh;
        assert_eq!(loaded.report.polygons_triangulated, 1);
        assert_eq!(m.triangle_count(), 3);
        // Vertex 1 is used with vt 1 and vt 5: one extra vertex.
        assert_eq!((m.vertex_count(), loaded.report.vertices_split_for_attributes), (5, 1));
        // Keys sorted by (v, vt): (1,1) (1,5) (2,2) (3,3) (4,4).
        assert_eq!(m.indices, vec![0, 2, 3, 0, 3, 4, 1, 3, 4]);
        let uvs = m.uvs.as_ref().unwrap();
        assert_eq!(uvs[0], Vec2::new(0.0, 1.0)); // vt 0 0 is the bottom-left: v = 1 in glTF
        assert_eq!(uvs[1], Vec2::new(0.5, 0.75));
        assert_eq!(m.positions[1], Vec3::ZERO);
        assert_eq!(loaded.report.ignored, vec!["OBJ statement `g`"]);
    }

    #[test]
    fn corners_without_normals_drop_the_normals_and_say_so() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\nf 1 2\n";
        let loaded = load_text("obj-partial", text).unwrap();
        assert!(loaded.mesh.normals.is_none());
        assert_eq!(loaded.mesh.indices, vec![0, 1, 2, 1, 3, 2]);
        assert_eq!(loaded.report.degenerate_faces_dropped, 1);
        assert!(
            loaded.report.ignored[0].starts_with("vn: 3 of 6 face corners have none"),
            "{:?}",
            loaded.report
        );
    }

    #[test]
    fn bad_indices_and_numbers_name_the_line() {
        let e = load_text("obj-zero", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").unwrap_err().to_string();
        assert!(e.ends_with("line 4: v index 0 in \"0\" refers to no v (3 so far)"), "{e}");
        let e = load_text("obj-range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap_err().to_string();
        assert!(e.ends_with("a face uses v 7 but the file has 3 `v` lines"), "{e}");
        let e = load_text("obj-number", "v 0 0 zero\n").unwrap_err().to_string();
        assert!(e.ends_with("line 1: invalid number \"zero\""), "{e}");
        let e = load_text("obj-nan", "v 0 0 0\nv 1 NaN 0\nv 0 1 0\nf 1 2 3\n").unwrap_err().to_string();
        assert!(e.contains("POSITION of vertex 1 is not finite"), "{e}");
    }
}
