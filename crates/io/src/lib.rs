//! lodbake-io: mesh files in and out.
//!
//! In: a path to a `.glb`/`.gltf`, `.obj` or `.ply` file (ASCII or binary PLY, either byte order).
//! Out: one merged, validated [`lodbake_mesh::Mesh`] in glTF's conventions (UV origin top-left, node
//! transforms applied, polygons triangulated) with a [`LoadReport`] of everything that was converted or
//! dropped; for a `.glb`, also the material's normal and height maps and its `extras` ([`load_asset`]).
//!
//! The other way: [`save`] writes a mesh as `.glb`, binary little-endian `.ply` or `.obj`, and
//! [`save_glb_scene`] writes several named meshes (a LOD chain) with materials whose `normalTexture`
//! and height map are embedded PNGs. Every file is written through [`write_atomically`] (a temporary
//! name renamed into place) so that no reader ever sees half a file.
//!
//! Whole assets: [`load_scene`] reads any of the formats into a [`Scene`] (glTF: every scene, node,
//! mesh, primitive, material, texture, JPEG or PNG image, skin, animation and camera, sparse accessors
//! and KHR_texture_transform included; OBJ: one primitive per `usemtl` material, `mtllib` materials,
//! vertex colours; PLY: vertex colours, triangle strips), and [`save_scene`] writes one back as `.glb`
//! or `.gltf` + `.bin` + images (or, flattened, as `.obj`/`.ply`), LOD chains as `MSFT_lod`
//! ([`Scene::add_lod_chain`]). What a reader cannot carry is listed in [`Scene::dropped`].
//!
//! Outputs that are several files a reader must see together go through an [`OutputSet`]: staged in a
//! hidden folder, hashed into a [`Manifest`], put in place all at once by [`OutputSet::commit`].
//! Only regular files are read or replaced: a FIFO, a device or a folder given as an input or an output
//! is refused (a symlink to a regular file is followed).
//!
//! Every failure is a [`FileError`] that displays as one line, `PATH: PROBLEM`, with a
//! [`FileErrorKind`] telling a bad input or path (exit 2) from a failure of the system (exit 1); no
//! input makes a loader panic. A loader reads a bounded prefix first (the PLY header, the GLB header;
//! OBJ is streamed line by line) and checks what it declares against the file's real length, the
//! user's [`LoadLimits`] (triangles, texture size; [`load_with_limits`]) and the memory available,
//! before the body is read into a buffer allocated fallibly.
//! [`load_from_bytes`] reads a file already in memory (and is what the fuzz targets call).
//!
//! Round trips through our own writers are bit-exact: positions, normals and tangents are stored as
//! float32; OBJ text uses Rust's shortest round-trip formatting; the OBJ/PLY `v = 1 - v` flip is done in
//! float64 (PLY stores texture coordinates as `double`) so that flipping back restores the same float32.

mod alloc;
mod atomic;
mod error;
mod glb_container;
mod glb_write;
mod gltf_accessor;
mod gltf_read;
mod gltf_scene_read;
mod gltf_scene_write;
mod height_range;
mod input;
mod limits;
mod mtl_read;
mod obj_read;
mod obj_write;
mod output_set;
mod ply_header;
mod ply_read;
mod ply_write;
mod png;
mod probe;
mod report;
mod temporary;
mod triangulate;

pub use atomic::{check_output_file, write_atomically, write_file_atomically};
pub use error::{FileError, FileErrorKind};
pub use glb_write::{GlbMaterial, GlbMesh, OrmSlots, SceneLayout, add_glb_scene, save_glb_scene};
pub use gltf_read::GltfOptions;
pub use gltf_scene_read::SceneOptions;
pub use height_range::HeightRange;
pub use input::{STDIN_NAME, is_stdin, read_stdin};
pub use limits::{DEFAULT_MAX_TEXTURE_SIZE, DEFAULT_MAX_TRIANGLES, LoadLimits};
pub use lodbake_scene::Scene;
pub use output_set::{MANIFEST_NAME, Manifest, ManifestEntry, OutputSet, verify_folder};
pub use png::{PngImage, encode_png, write_png};
pub use probe::{Probe, probe};
pub use report::{LoadReport, SaveReport, SkippedPrimitive};

use image::DynamicImage;
use lodbake_mesh::Mesh;
use std::path::Path;

/// The file formats lodbake reads and writes, decided by the file name's extension (case-insensitive).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Format {
    /// Binary glTF 2.0 (`.glb`).
    Glb,
    /// glTF 2.0 JSON with external or `data:` buffers (`.gltf`); read only.
    Gltf,
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY (ASCII, binary little- or big-endian on read; binary little-endian on write).
    Ply,
}

impl Format {
    /// The format of `path` from its extension.
    pub fn from_path(path: &Path) -> Result<Format, FileError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("glb") => Ok(Format::Glb),
            Some("gltf") => Ok(Format::Gltf),
            Some("obj") => Ok(Format::Obj),
            Some("ply") => Ok(Format::Ply),
            Some(other) => Err(FileError::new(
                path,
                format!("unsupported extension .{other} (expected .glb, .gltf, .obj or .ply)"),
            )),
            None => Err(FileError::new(path, "no file extension (expected .glb, .gltf, .obj or .ply)")),
        }
    }
}

/// A mesh read from a file, with what the reader converted or dropped to produce it.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub mesh: Mesh,
    pub report: LoadReport,
}

/// A mesh with the textures and material data a baked `.glb` carries.
#[derive(Clone, Debug)]
pub struct Asset {
    pub mesh: Mesh,
    /// The material's `normalTexture`, decoded (linear data: no sRGB conversion is applied).
    pub normal_map: Option<DynamicImage>,
    /// The height map that [`save_glb_scene`] references from the material's `extras`
    /// (`extras.height_texture.index`), decoded; 16-bit grey as written by the bake.
    pub height_map: Option<DynamicImage>,
    /// The material's `extras` JSON (`Null` when absent), e.g. the height range in object units.
    pub extras: serde_json::Value,
    pub report: LoadReport,
}

/// Reads the mesh in `path`, by extension, and validates it ([`Mesh::validate`]): NaN values, indices
/// out of range and meshes with no usable triangle are errors. For glTF, all triangle primitives of the
/// default scene are merged with their node transforms applied.
/// Uses the default [`LoadLimits`].
pub fn load(path: &Path) -> Result<Loaded, FileError> {
    load_with_limits(path, &LoadLimits::default())
}

/// [`load`], refusing a file that declares more than `limits` allow before reading its data. `-` reads
/// standard input ([`is_stdin`]), its format told by its first bytes, errors naming it `<stdin>`.
pub fn load_with_limits(path: &Path, limits: &LoadLimits) -> Result<Loaded, FileError> {
    if is_stdin(path) {
        let (bytes, format) = read_stdin()?;
        return load_from_bytes(&bytes, format, Path::new(STDIN_NAME), limits);
    }
    let (mesh, report) = match Format::from_path(path)? {
        Format::Glb | Format::Gltf => {
            let asset = gltf_read::load(path, &MESH_ONLY, limits)?;
            (asset.mesh, asset.report)
        }
        Format::Obj => obj_read::load(path, limits)?,
        Format::Ply => ply_read::load(path, limits)?,
    };
    Ok(Loaded { mesh, report })
}

/// The glTF options of [`load`]: the default scene, no textures.
const MESH_ONLY: GltfOptions = GltfOptions { scene: None, textures: false };

/// [`load_with_limits`] of a file already in memory: `bytes` in `format`. `path` only names the file in
/// errors and, for `.gltf`, is where relative buffer URIs are looked up. Loads exactly as from a file.
pub fn load_from_bytes(
    bytes: &[u8],
    format: Format,
    path: &Path,
    limits: &LoadLimits,
) -> Result<Loaded, FileError> {
    if bytes.is_empty() {
        return Err(FileError::new(path, "empty file"));
    }
    let (mesh, report) = match format {
        Format::Glb | Format::Gltf => {
            let asset = gltf_read::parse(path, bytes, &MESH_ONLY, limits)?;
            (asset.mesh, asset.report)
        }
        Format::Obj => obj_read::parse_bytes(path, bytes, limits)?,
        Format::Ply => ply_read::parse(path, bytes, limits)?,
    };
    let (mesh, report) = validated(path, mesh, report)?;
    Ok(Loaded { mesh, report })
}

impl Asset {
    /// The asset of a mesh file without materials (OBJ, PLY).
    fn without_material(Loaded { mesh, report }: Loaded) -> Asset {
        Asset { mesh, normal_map: None, height_map: None, extras: serde_json::Value::Null, report }
    }
}

/// [`load`] plus, for glTF, the first triangle primitive's material: normal map, height map and
/// `extras`. OBJ and PLY files give an asset without textures.
pub fn load_asset(path: &Path) -> Result<Asset, FileError> {
    load_asset_with(path, &GltfOptions { scene: None, textures: true })
}

/// [`load_asset`] with glTF options (which scene to read, whether to decode textures).
pub fn load_asset_with(path: &Path, options: &GltfOptions) -> Result<Asset, FileError> {
    load_asset_with_limits(path, options, &LoadLimits::default())
}

/// [`load_asset_with`] under `limits` (triangles, and the size of the textures it decodes).
pub fn load_asset_with_limits(
    path: &Path,
    options: &GltfOptions,
    limits: &LoadLimits,
) -> Result<Asset, FileError> {
    if is_stdin(path) {
        let (bytes, format) = read_stdin()?;
        let path = Path::new(STDIN_NAME);
        return match format {
            Format::Glb | Format::Gltf => {
                let asset = gltf_read::parse(path, &bytes, options, limits)?;
                let (mesh, report) = validated(path, asset.mesh, asset.report)?;
                Ok(Asset { mesh, report, ..asset })
            }
            Format::Obj | Format::Ply => {
                Ok(Asset::without_material(load_from_bytes(&bytes, format, path, limits)?))
            }
        };
    }
    match Format::from_path(path)? {
        Format::Glb | Format::Gltf => gltf_read::load(path, options, limits),
        Format::Obj | Format::Ply => Ok(Asset::without_material(load_with_limits(path, limits)?)),
    }
}

/// Reads the whole asset in `path`, by extension, into a [`Scene`], decoding images, under the
/// default [`LoadLimits`]. glTF keeps its lists and indices; an OBJ or PLY file becomes one node
/// placing one mesh (OBJ: one primitive per `usemtl` material, in order of first use).
pub fn load_scene(path: &Path) -> Result<Scene, FileError> {
    load_scene_with(path, &SceneOptions::default())
}

/// [`load_scene`] with options (whether to decode images, limits).
pub fn load_scene_with(path: &Path, options: &SceneOptions) -> Result<Scene, FileError> {
    if is_stdin(path) {
        let (bytes, format) = read_stdin()?;
        return load_scene_from_bytes(&bytes, format, Path::new(STDIN_NAME), options);
    }
    match Format::from_path(path)? {
        Format::Glb | Format::Gltf => gltf_scene_read::load(path, options),
        Format::Obj => obj_read::load_scene(path, options),
        Format::Ply => ply_read::load_scene(path, &options.limits),
    }
}

/// [`load_scene_with`] of a file already in memory (`path` names it in errors and is where relative
/// URIs, `mtllib` files and textures are looked up).
pub fn load_scene_from_bytes(
    bytes: &[u8],
    format: Format,
    path: &Path,
    options: &SceneOptions,
) -> Result<Scene, FileError> {
    if bytes.is_empty() {
        return Err(FileError::new(path, "empty file"));
    }
    match format {
        Format::Glb | Format::Gltf => gltf_scene_read::parse(path, bytes, options),
        Format::Obj => obj_read::parse_scene(path, bytes, options),
        Format::Ply => ply_read::parse_scene(path, bytes, &options.limits),
    }
}

/// Writes `scene` to `path`, by extension: `.glb` (one file), `.gltf` (with `STEM.bin` and the image
/// files beside it, each image written as its original bytes), or, flattened to one world-space mesh
/// of the default scene ([`Scene::flatten`]), `.obj` or `.ply`, what they cannot hold listed in the
/// report's `dropped`. Fails without writing if the scene does not validate.
pub fn save_scene(path: &Path, scene: &Scene) -> Result<SaveReport, FileError> {
    match Format::from_path(path)? {
        Format::Glb => gltf_scene_write::save(path, scene, true),
        Format::Gltf => gltf_scene_write::save(path, scene, false),
        Format::Obj | Format::Ply => {
            let flat = scene.flatten(None).map_err(|e| FileError::new(path, e))?;
            let mut report = save(path, &flat.mesh)?;
            report.dropped = flat.dropped;
            Ok(report)
        }
    }
}

/// Writes `mesh` to `path`, by extension: `.glb` (one mesh, no material), `.gltf` (+ `.bin`), binary
/// little-endian `.ply` or `.obj`. Attributes the format cannot hold are listed in the report (OBJ has no tangents; glTF
/// forbids TANGENT without NORMAL). Fails without touching `path` if the mesh does not validate.
pub fn save(path: &Path, mesh: &Mesh) -> Result<SaveReport, FileError> {
    let format = Format::from_path(path)?;
    mesh.validate().map_err(|e| FileError::new(path, format!("refusing to write an invalid mesh: {e}")))?;
    match format {
        Format::Glb => {
            save_glb_scene(path, &[GlbMesh { name: "mesh", mesh, material: None }], SceneLayout::OneScene)
        }
        Format::Gltf => save_scene(
            path,
            &Scene::single_mesh("mesh", vec![lodbake_scene::Primitive::new(mesh.clone())], Vec::new()),
        ),
        Format::Obj => {
            write_atomically(path, |w| obj_write::write(w, mesh))?;
            SaveReport::of_file(path, obj_write::dropped_attributes(mesh))
        }
        Format::Ply => {
            write_atomically(path, |w| ply_write::write(w, mesh))?;
            SaveReport::of_file(path, Vec::new())
        }
    }
}

/// [`save`] into the output set `set` as its file `name` (format by its extension): `.glb`, `.obj` or
/// `.ply`; `.gltf` is refused, its `.bin` would be a second file.
pub fn add_mesh(set: &mut OutputSet, name: &str, mesh: &Mesh) -> Result<SaveReport, FileError> {
    let staged = set.staged_path(name);
    let format = Format::from_path(&staged)?;
    mesh.validate()
        .map_err(|e| FileError::new(&staged, format!("refusing to write an invalid mesh: {e}")))?;
    let (bytes_written, dropped_attributes) = match format {
        Format::Glb => {
            return add_glb_scene(
                set,
                name,
                &[GlbMesh { name: "mesh", mesh, material: None }],
                SceneLayout::OneScene,
            );
        }
        Format::Gltf => return Err(FileError::new(&staged, "a .gltf is several files: write a .glb")),
        Format::Obj => (set.write(name, |w| obj_write::write(w, mesh))?, obj_write::dropped_attributes(mesh)),
        Format::Ply => (set.write(name, |w| ply_write::write(w, mesh))?, Vec::new()),
    };
    Ok(SaveReport { bytes_written, dropped_attributes, ..SaveReport::default() })
}

/// The whole of the regular file at `path` (see [`input::open`]: FIFOs and devices refused), read into a
/// fallibly allocated buffer; a GLB's declared length is checked against the file's first.
fn read_input(path: &Path) -> Result<Vec<u8>, FileError> {
    let mut input = input::open(path)?;
    let prefix = input.prefix(12)?;
    if prefix.starts_with(b"glTF") {
        glb_container::check_header(&prefix, input.len()).map_err(|e| FileError::new(path, e))?;
    }
    input.read_all()
}

/// [`read_input`] for a glTF file under `limits`: a GLB's JSON chunk is read first (a bounded prefix)
/// and the triangles it declares checked, so that a file over `max_triangles` is refused before its BIN
/// chunk is read. A JSON chunk that does not parse is left for the reader to report.
fn read_gltf_input(path: &Path, limits: &LoadLimits) -> Result<Vec<u8>, FileError> {
    let mut input = input::open(path)?;
    let head = input.prefix(20)?;
    if head.starts_with(b"glTF") {
        let end = glb_container::json_chunk_end(&head, input.len()).map_err(|e| FileError::new(path, e))?;
        if let Some(end) = end {
            let prefix = input.prefix(end)?;
            let document = gltf::json::Root::from_slice(&prefix[20..])
                .ok()
                .filter(|root| gltf_accessor::check_position_accessors(root).is_ok())
                .and_then(|root| gltf::Document::from_json(root).ok());
            if let Some(document) = document {
                let triangles = gltf_accessor::declared_triangles(&document);
                limits
                    .check_triangles(triangles, "the primitives declare")
                    .map_err(|e| FileError::new(path, e))?;
            }
        }
    }
    input.read_all()
}

/// Validates a freshly parsed mesh, turning its problems into file errors, and records the counts.
fn validated(path: &Path, mesh: Mesh, mut report: LoadReport) -> Result<(Mesh, LoadReport), FileError> {
    report.validation = mesh.validate().map_err(|e| FileError::new(path, e))?;
    Ok((mesh, report))
}

#[cfg(test)]
pub(crate) mod test_util {
    use glam::{Vec2, Vec3, Vec4};
    use lodbake_mesh::Mesh;
    use std::path::PathBuf;

    /// A fresh empty folder for one test.
    pub fn temp_dir(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lodbake-io-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A tetrahedron with all attributes, their values chosen to have no short decimal form
    /// (0.1, 1/3, 0.7...), so that a writer printing too few digits or flipping v in f32 fails.
    pub fn tetrahedron() -> Mesh {
        let positions = vec![
            Vec3::new(0.1, -0.2, 1.0 / 3.0),
            Vec3::new(1.7, 1e-7, -2.5e5),
            Vec3::new(-0.3, 0.9, 0.7),
            Vec3::new(3.0e-3, -1.1, 0.25),
        ];
        let normals = positions.iter().map(|p| p.normalize()).collect();
        let uvs =
            vec![Vec2::new(0.1, 0.3), Vec2::new(0.7, 1e-3), Vec2::new(1.0 / 3.0, 0.9), Vec2::new(2.5, -0.6)];
        let tangents = vec![
            Vec4::new(1.0, 0.0, 0.0, 1.0),
            Vec4::new(0.0, 0.6, 0.8, -1.0),
            Vec4::Y.with_w(1.0),
            Vec4::new(0.0, 0.0, 1.0, -1.0),
        ];
        Mesh {
            positions,
            normals: Some(normals),
            uvs: Some(uvs),
            tangents: Some(tangents),
            indices: vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3],
        }
    }

    /// Every float of the mesh as bits, so that equality is bit-exact (and -0.0 differs from 0.0).
    pub fn bits(mesh: &Mesh) -> Vec<u32> {
        let mut out: Vec<u32> = mesh.positions.iter().flat_map(|p| p.to_array()).map(f32::to_bits).collect();
        out.extend(mesh.normals.iter().flatten().flat_map(|p| p.to_array()).map(f32::to_bits));
        out.extend(mesh.uvs.iter().flatten().flat_map(|p| p.to_array()).map(f32::to_bits));
        out.extend(mesh.tangents.iter().flatten().flat_map(|p| p.to_array()).map(f32::to_bits));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::test_util::{bits, temp_dir, tetrahedron};
    use super::*;

    #[test]
    fn round_trips_are_bit_exact_in_every_format() {
        let dir = temp_dir("round-trip");
        let mesh = tetrahedron();
        for name in ["t.glb", "t.ply", "t.obj"] {
            let path = dir.join(name);
            let saved = save(&path, &mesh).unwrap();
            assert_eq!(saved.bytes_written, std::fs::metadata(&path).unwrap().len());
            let loaded = load(&path).unwrap();
            let mut expected = mesh.clone();
            if name.ends_with(".obj") {
                // OBJ has no tangents: the writer says so.
                assert_eq!(saved.dropped_attributes, vec!["TANGENT"]);
                expected.tangents = None;
            } else {
                assert!(saved.dropped_attributes.is_empty(), "{name}: {:?}", saved.dropped_attributes);
            }
            assert_eq!(loaded.mesh.indices, expected.indices, "{name}");
            assert_eq!(loaded.mesh.attribute_names(), expected.attribute_names(), "{name}");
            assert_eq!(bits(&loaded.mesh), bits(&expected), "{name}");
            assert_eq!(loaded.report.validation.triangles, 4);
            // And once more through the format: the file is stable too.
            let again = dir.join(format!("again-{name}"));
            save(&again, &loaded.mesh).unwrap();
            assert_eq!(std::fs::read(&again).unwrap(), std::fs::read(&path).unwrap(), "{name}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn positions_only_round_trip_keeps_unused_vertices_in_ply_and_obj() {
        let dir = temp_dir("positions-only");
        let mut mesh = tetrahedron();
        (mesh.normals, mesh.uvs, mesh.tangents) = (None, None, None);
        mesh.positions.push(Vec3::new(9.0, 9.0, 9.0));
        for name in ["p.ply", "p.obj", "p.glb"] {
            let path = dir.join(name);
            save(&path, &mesh).unwrap();
            let loaded = load(&path).unwrap();
            assert_eq!(bits(&loaded.mesh), bits(&mesh), "{name}");
            assert_eq!(loaded.report.validation.unreferenced_vertices, 1, "{name}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    use glam::Vec3;

    #[test]
    fn extensions_decide_the_format_and_bad_ones_are_named() {
        assert_eq!(Format::from_path(Path::new("a/B.GLB")).unwrap(), Format::Glb);
        assert_eq!(Format::from_path(Path::new("x.ply")).unwrap(), Format::Ply);
        let e = Format::from_path(Path::new("mesh.stl")).unwrap_err().to_string();
        assert_eq!(e, "mesh.stl: unsupported extension .stl (expected .glb, .gltf, .obj or .ply)");
        assert!(Format::from_path(Path::new("mesh")).unwrap_err().to_string().contains("no file extension"));
    }

    #[test]
    fn missing_empty_and_directory_inputs_are_one_line_errors() {
        let dir = temp_dir("bad-inputs");
        let missing = load(&dir.join("none.ply")).unwrap_err().to_string();
        assert!(
            missing.starts_with(&format!("{}: cannot read", dir.join("none.ply").display())),
            "{missing}"
        );
        std::fs::write(dir.join("empty.obj"), b"").unwrap();
        assert!(load(&dir.join("empty.obj")).unwrap_err().to_string().ends_with(": empty file"));
        std::fs::create_dir(dir.join("folder.glb")).unwrap();
        assert!(
            load(&dir.join("folder.glb"))
                .unwrap_err()
                .to_string()
                .ends_with("is a directory, not a mesh file")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn invalid_meshes_are_not_written() {
        let dir = temp_dir("invalid-save");
        let mut mesh = tetrahedron();
        mesh.positions[1].x = f32::NAN;
        let e = save(&dir.join("nan.glb"), &mesh).unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
        assert!(!dir.join("nan.glb").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Cuts and corrupts saved files at many places: every load must return, never panic.
    #[test]
    fn truncated_and_corrupted_files_never_panic() {
        let dir = temp_dir("fuzz");
        let mesh = tetrahedron();
        for name in ["f.glb", "f.ply", "f.obj"] {
            let path = dir.join(name);
            save(&path, &mesh).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            let broken = dir.join(format!("broken-{name}"));
            for cut in (0..bytes.len()).step_by(7) {
                std::fs::write(&broken, &bytes[..cut]).unwrap();
                let result = load(&broken);
                assert!(result.is_err() || cut > bytes.len() / 2, "{name} cut at {cut} loaded");
            }
            for at in (0..bytes.len()).step_by(5) {
                let mut corrupt = bytes.clone();
                corrupt[at] ^= 0xA5;
                std::fs::write(&broken, &corrupt).unwrap();
                if let Err(e) = load(&broken) {
                    assert!(!e.to_string().contains('\n'), "{name} byte {at}: multi-line error {e}");
                }
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
