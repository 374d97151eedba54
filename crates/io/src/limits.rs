//! Resource limits a loader enforces from a file's declared counts, before it allocates from them:
//! a build farm feeding thousands of assets wants a clear refusal of a 2-billion-triangle file, not an
//! out-of-memory kill minutes later.

/// Default [`LoadLimits::max_triangles`]: 50 million triangles (about 1.2 GB as a welded mesh with
/// positions and normals), 12x the 4M-triangle scans lodbake is measured on.
pub const DEFAULT_MAX_TRIANGLES: u64 = 50_000_000;
/// Default [`LoadLimits::max_texture_size`]: 16384 texels a side (1 GiB as RGBA8), the largest
/// texture size GPUs guarantee.
pub const DEFAULT_MAX_TEXTURE_SIZE: u32 = 16_384;

/// What a loader refuses to read. [`crate::load`] uses [`LoadLimits::default`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct LoadLimits {
    /// The most triangles a file may hold, counted from its header before anything is read (PLY's
    /// face count, glTF's index accessor counts / 3) and again after polygons are triangulated (OBJ
    /// has no header: it is refused as soon as it exceeds the limit). Default [`DEFAULT_MAX_TRIANGLES`].
    pub max_triangles: u64,
    /// The largest width or height, in texels, of a texture to decode (glTF normal and height maps);
    /// checked from the PNG header before decoding. Default [`DEFAULT_MAX_TEXTURE_SIZE`].
    pub max_texture_size: u32,
}

impl Default for LoadLimits {
    fn default() -> LoadLimits {
        LoadLimits { max_triangles: DEFAULT_MAX_TRIANGLES, max_texture_size: DEFAULT_MAX_TEXTURE_SIZE }
    }
}

impl LoadLimits {
    /// An error when `triangles` (as `what` declares or holds them) exceed the limit.
    pub(crate) fn check_triangles(&self, triangles: u64, what: &str) -> Result<(), String> {
        if triangles > self.max_triangles {
            return Err(format!(
                "{what} {triangles} triangles, over the limit of {} (max_triangles)",
                self.max_triangles
            ));
        }
        Ok(())
    }

    /// An error when a `width` x `height` texture exceeds the limit.
    pub(crate) fn check_texture(&self, width: u32, height: u32) -> Result<(), String> {
        if width.max(height) > self.max_texture_size {
            return Err(format!(
                "texture of {width}x{height} texels, over the limit of {} a side (max_texture_size)",
                self.max_texture_size
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::test_util::{temp_dir, tetrahedron};
    use crate::{Format, GlbMaterial, GlbMesh, GltfOptions, LoadLimits, SceneLayout};
    use crate::{load_asset_with_limits, load_from_bytes, load_with_limits, save, save_glb_scene};
    use std::path::Path;

    fn limit(max_triangles: u64) -> LoadLimits {
        LoadLimits { max_triangles, ..LoadLimits::default() }
    }

    #[test]
    fn a_ply_header_over_the_limit_is_refused_before_its_body_is_read() {
        // The header claims 2000 faces and the body is absent: the limit, not the truncation, refuses it.
        let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float z\nelement face 2000\nproperty list uchar int vertex_indices\nend_header\n";
        let e =
            load_from_bytes(ply, Format::Ply, Path::new("big.ply"), &limit(1999)).unwrap_err().to_string();
        assert_eq!(
            e,
            "big.ply: the face element declares at least 2000 triangles, over the limit of 1999 (max_triangles)"
        );
        let e =
            load_from_bytes(ply, Format::Ply, Path::new("big.ply"), &limit(2000)).unwrap_err().to_string();
        assert!(!e.contains("max_triangles"), "{e}");
    }

    #[test]
    fn obj_is_refused_at_the_face_that_passes_the_limit() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n";
        let e = load_from_bytes(obj, Format::Obj, Path::new("m.obj"), &limit(1)).unwrap_err().to_string();
        assert_eq!(e, "m.obj: line 6: the faces reach 2 triangles, over the limit of 1 (max_triangles)");
        let loaded = load_from_bytes(obj, Format::Obj, Path::new("m.obj"), &limit(2)).unwrap();
        assert_eq!(loaded.mesh.triangle_count(), 2);
    }

    #[test]
    fn glb_and_ply_files_at_the_limit_load_and_over_it_do_not() {
        let dir = temp_dir("limits");
        for name in ["t.glb", "t.ply", "t.obj"] {
            let path = dir.join(name);
            save(&path, &tetrahedron()).unwrap();
            assert_eq!(load_with_limits(&path, &limit(4)).unwrap().mesh.triangle_count(), 4, "{name}");
            let e = load_with_limits(&path, &limit(3)).unwrap_err().to_string();
            assert!(e.starts_with(&path.display().to_string()) && e.contains("limit of 3"), "{e}");
            // The same bytes from memory load the same mesh.
            let bytes = std::fs::read(&path).unwrap();
            let format = Format::from_path(&path).unwrap();
            let from_bytes = load_from_bytes(&bytes, format, &path, &LoadLimits::default()).unwrap();
            assert_eq!(from_bytes.mesh, load_with_limits(&path, &limit(4)).unwrap().mesh, "{name}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn textures_larger_than_the_limit_are_refused_before_decoding() {
        let dir = temp_dir("texture-limit");
        let mut png = Vec::new();
        image::RgbImage::new(64, 32)
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        let path = dir.join("mapped.glb");
        let material = GlbMaterial { name: "m", normal_png: Some(&png), ..GlbMaterial::default() };
        let mesh = tetrahedron();
        save_glb_scene(
            &path,
            &[GlbMesh { name: "t", mesh: &mesh, material: Some(material) }],
            SceneLayout::OneScene,
        )
        .unwrap();
        let options = GltfOptions { scene: None, textures: true };
        let at = |max_texture_size| LoadLimits { max_texture_size, ..LoadLimits::default() };
        let asset = load_asset_with_limits(&path, &options, &at(64)).unwrap();
        assert_eq!(asset.normal_map.unwrap().width(), 64);
        let e = load_asset_with_limits(&path, &options, &at(63)).unwrap_err().to_string();
        assert!(e.ends_with("normalTexture: image 0: texture of 64x32 texels, over the limit of 63 a side (max_texture_size)"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
