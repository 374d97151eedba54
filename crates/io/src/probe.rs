//! What a build system must know about an input before it runs anything on it, from the file's header
//! and the small files it names, without reading its mesh body (a PLY's or GLB's data is never read).
//!
//! In: the path of a mesh file. Out: a [`Probe`]: the triangles its header declares (what the memory a
//! run takes grows with) and every file a load of it may read: the file itself; a glTF's buffer and
//! image files (`data:` URIs are inside the file); an OBJ's `mtllib` files and the textures they name.
//! The list is a superset of what each command reads (the merged loader of `lodbake run` skips images
//! and MTL files, the scene loader reads them): a cache key or a depfile over it is never missing a file
//! whose change could change an output. Referenced files that do not exist are listed too: a loader
//! reports them, and a build system must rebuild when they appear.

use crate::{FileError, Format, glb_container, gltf_accessor, input, mtl_read, ply_header};
use std::path::{Path, PathBuf};

/// An input's header facts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Probe {
    /// The triangles the header declares: a PLY's face count, a glTF's index counts over 3, an OBJ's
    /// faces fanned into triangles (OBJ has no header: its text is scanned, not parsed into a mesh).
    pub triangles: u64,
    /// The input first, then the files it references in the order the file names them, each once.
    pub files: Vec<PathBuf>,
}

/// Probes the mesh file at `path` (format by extension). A file whose header does not parse is an
/// error naming it, as a load would be.
pub fn probe(path: &Path) -> Result<Probe, FileError> {
    let err = |problem: String| FileError::new(path, problem);
    let mut probe = Probe { triangles: 0, files: vec![path.to_path_buf()] };
    let mut opened = input::open(path)?;
    match Format::from_path(path)? {
        Format::Ply => {
            let header = ply_header::parse(&opened.prefix(ply_header::MAX_HEADER_BYTES)?).map_err(err)?;
            let faces = header.elements.iter().find(|e| e.name == "face").map_or(0, |e| e.count);
            probe.triangles = faces as u64;
        }
        Format::Glb | Format::Gltf => {
            let head = opened.prefix(20)?;
            let json = if head.starts_with(b"glTF") {
                let end = glb_container::json_chunk_end(&head, opened.len()).map_err(err)?;
                let end = end.ok_or_else(|| err("GLB without a JSON chunk first".into()))?;
                opened.prefix(end)?.split_off(20)
            } else {
                opened.read_all()?
            };
            let root =
                gltf::json::Root::from_slice(&json).map_err(|e| err(format!("invalid glTF JSON: {e}")))?;
            gltf_accessor::check_position_accessors(&root).map_err(err)?;
            let uris: Vec<String> = (root.buffers.iter().filter_map(|b| b.uri.clone()))
                .chain(root.images.iter().filter_map(|i| i.uri.clone()))
                .filter(|uri| !uri.starts_with("data:"))
                .collect();
            let document = gltf::Document::from_json(root).map_err(|e| err(e.to_string()))?;
            probe.triangles = gltf_accessor::declared_triangles(&document);
            for uri in uris {
                probe.add(gltf_accessor::uri_file(path, &uri).map_err(err)?);
            }
        }
        Format::Obj => {
            let bytes = opened.read_all()?;
            let folder = path.parent().unwrap_or(Path::new("."));
            for line in bytes.split(|&b| b == b'\n') {
                let mut tokens = line.split(u8::is_ascii_whitespace).filter(|t| !t.is_empty());
                match tokens.next() {
                    Some(b"f") => probe.triangles += (tokens.count() as u64).saturating_sub(2),
                    Some(b"mtllib") => {
                        for name in tokens {
                            let mtl = folder.join(String::from_utf8_lossy(name).as_ref());
                            probe.add_mtl(&mtl);
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(probe)
}

impl Probe {
    fn add(&mut self, file: PathBuf) {
        if !self.files.contains(&file) {
            self.files.push(file);
        }
    }

    /// An MTL file and the textures it names, relative to it (as the OBJ scene loader resolves them).
    /// An MTL file that does not read or parse adds only itself: the loader reports it.
    fn add_mtl(&mut self, mtl: &Path) {
        self.add(mtl.to_path_buf());
        let Ok(text) = std::fs::read_to_string(mtl) else { return };
        let Ok(materials) = mtl_read::parse(&text, &mut Vec::new()) else { return };
        let folder = mtl.parent().unwrap_or(Path::new("."));
        for material in materials {
            for map in [material.base_color_map, material.normal_map].into_iter().flatten() {
                self.add(folder.join(map));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{temp_dir, tetrahedron};

    #[test]
    fn a_ply_declares_its_faces_and_references_nothing() {
        let dir = temp_dir("probe_ply");
        let path = dir.join("t.ply");
        crate::save(&path, &tetrahedron()).unwrap();
        assert_eq!(probe(&path).unwrap(), Probe { triangles: 4, files: vec![path] });
    }

    #[test]
    fn an_obj_lists_its_mtl_and_textures_and_fans_its_polygons() {
        let dir = temp_dir("probe_obj");
        std::fs::create_dir_all(dir.join("m")).unwrap();
        std::fs::write(dir.join("m/a.mtl"), "newmtl a\nmap_Kd tex/c.png\nbump -bm 2 n.png\n").unwrap();
        let obj = dir.join("q.obj");
        std::fs::write(&obj, "mtllib m/a.mtl gone.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
            .unwrap();
        let found = probe(&obj).unwrap();
        assert_eq!(found.triangles, 2);
        let expected = ["q.obj", "m/a.mtl", "m/tex/c.png", "m/n.png", "gone.mtl"].map(|f| dir.join(f));
        assert_eq!(found.files, expected);
    }

    #[test]
    fn a_gltf_lists_its_buffer_and_image_files_not_its_data_uris() {
        let dir = temp_dir("probe_gltf");
        let gltf = dir.join("s.gltf");
        let json = serde_json::json!({
            "asset": {"version": "2.0"},
            "buffers": [
                {"byteLength": 48, "uri": "my%20buffer.bin"},
                {"byteLength": 1, "uri": "data:application/octet-stream;base64,AA=="},
            ],
            "bufferViews": [{"buffer": 0, "byteLength": 48}],
            "images": [{"uri": "t.png"}],
            "accessors": [
                {"bufferView": 0, "count": 6, "componentType": 5123, "type": "SCALAR"},
                {"bufferView": 0, "byteOffset": 12, "count": 3, "componentType": 5126, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]},
            ],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 0}]}],
        });
        std::fs::write(&gltf, json.to_string()).unwrap();
        let found = probe(&gltf).unwrap();
        assert_eq!(found.triangles, 2);
        assert_eq!(found.files, vec![gltf.clone(), dir.join("my buffer.bin"), dir.join("t.png")]);
    }
}
