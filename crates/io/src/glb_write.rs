//! GLB writing: one or several named meshes (a LOD chain), each with an optional material whose
//! textures (normal, height, base colour, ORM, emissive: what the bake makes) are embedded PNGs, written so that the Khronos glTF validator reports
//! no errors: POSITION min/max computed from the data, every buffer view 4-byte aligned and tightly
//! packed (no byteStride), ARRAY_BUFFER/ELEMENT_ARRAY_BUFFER targets, u32 indices, images with their
//! mimeType, a sampler per texture, TANGENT only with NORMAL.
//!
//! The vertex data goes from the mesh's vectors to the file without an intermediate buffer.

use crate::{FileError, OutputSet, SaveReport, glb_container, write_atomically};
use lodbake_mesh::{Aabb, Mesh, Vec3, Vec4};
use serde_json::{Value, json};
use std::borrow::Cow;
use std::path::Path;

// The attribute vectors are written as their in-memory bytes; glTF is little-endian.
const _: () = assert!(cfg!(target_endian = "little"), "the GLB writer assumes a little-endian target");

/// A material for [`GlbMesh`]: textures as PNG bytes (the bake produces them), plus `extras`.
#[derive(Clone, Debug, Default)]
pub struct GlbMaterial<'a> {
    pub name: &'a str,
    /// PNG of the tangent-space normal map (encoding of CONVENTIONS.md), stored as `normalTexture`
    /// on TEXCOORD_0. Needs a mesh with UVs.
    pub normal_png: Option<&'a [u8]>,
    /// PNG of the height map (16-bit grey by convention). glTF has no height slot: the texture is
    /// referenced from the material's extras as `height_texture: {"index": N}`, which [`crate::load_asset`]
    /// reads back.
    pub height_png: Option<&'a [u8]>,
    /// PNG of the base colour (sRGB, alpha linear), stored as `baseColorTexture` on TEXCOORD_0 with a
    /// base colour factor of 1.
    pub base_color_png: Option<&'a [u8]>,
    /// PNG packed as glTF's ORM convention: R occlusion, G roughness, B metallic, linear. Which of its
    /// slots it fills is [`GlbMaterial::orm_slots`].
    pub orm_png: Option<&'a [u8]>,
    /// Which of `occlusionTexture` and `metallicRoughnessTexture` `orm_png` is stored as; a slot not
    /// named keeps the default factors (metallic 0, roughness 0.5) or no occlusion.
    pub orm_slots: OrmSlots,
    /// PNG of the emissive colour (sRGB), stored as `emissiveTexture` with an emissive factor of 1.
    pub emissive_png: Option<&'a [u8]>,
    /// glTF's `doubleSided`: both faces drawn and lit.
    pub double_sided: bool,
    /// A JSON object merged into the material's `extras`, e.g. the height range in object units
    /// ([`crate::HeightRange::to_extras`]); `Null` for none.
    pub extras: Value,
}

/// The glTF slots one ORM image fills (glTF lets `occlusionTexture` and `metallicRoughnessTexture` share
/// an image: R is occlusion, G roughness, B metallic).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OrmSlots {
    /// `occlusionTexture` (strength 1) reads the R channel.
    pub occlusion: bool,
    /// `metallicRoughnessTexture` reads G and B, with both factors 1.
    pub metallic_roughness: bool,
}

/// One mesh of a GLB file: a glTF mesh with one primitive, placed by a node of the same name.
#[derive(Clone, Debug)]
pub struct GlbMesh<'a> {
    /// Name of the glTF mesh and node, e.g. `"LOD0"`.
    pub name: &'a str,
    pub mesh: &'a Mesh,
    pub material: Option<GlbMaterial<'a>>,
}

/// Where the nodes of several meshes go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneLayout {
    /// All nodes in the one scene: viewers show them together, [`crate::load`] merges them.
    OneScene,
    /// Scene `i` holds mesh `i` and scene 0 is the default: viewers and [`crate::load`] show the first
    /// mesh (LOD0), `GltfOptions { scene: Some(i), .. }` reads level `i`.
    ScenePerMesh,
}

/// The BIN chunk (or `.bin` file) being laid out: sections with their offsets, and the JSON arrays
/// that point at them. Sections are borrowed where the data is already in the right form, owned where
/// it had to be converted.
pub(crate) struct Layout<'a> {
    pub sections: Vec<Cow<'a, [u8]>>,
    pub offset: usize,
    pub views: Vec<Value>,
    pub accessors: Vec<Value>,
}

/// The bytes of a slice of plain values, borrowed.
pub(crate) fn pod_bytes<T: bytemuck::Pod>(values: &[T]) -> Cow<'_, [u8]> {
    Cow::Borrowed(bytemuck::cast_slice(values))
}

pub(crate) const ARRAY_BUFFER: u32 = 34962;
pub(crate) const ELEMENT_ARRAY_BUFFER: u32 = 34963;
pub(crate) const FLOAT: u32 = 5126;

impl<'a> Layout<'a> {
    pub fn new() -> Layout<'a> {
        Layout { sections: Vec::new(), offset: 0, views: Vec::new(), accessors: Vec::new() }
    }

    /// Adds a buffer view over `bytes` (padded to 4 bytes in the file) and returns its index.
    pub fn view(&mut self, bytes: Cow<'a, [u8]>, target: Option<u32>) -> usize {
        let mut view = json!({ "buffer": 0, "byteOffset": self.offset, "byteLength": bytes.len() });
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.views.push(view);
        self.offset += bytes.len().next_multiple_of(4);
        self.sections.push(bytes);
        self.views.len() - 1
    }

    /// Adds an accessor of `component_type` and `kind` (`SCALAR`, `VEC2`, ..., `MAT4`) over `bytes`, in
    /// its own view with `target`, and returns its index.
    pub fn accessor(
        &mut self,
        bytes: Cow<'a, [u8]>,
        count: usize,
        component_type: u32,
        kind: &str,
        target: Option<u32>,
    ) -> usize {
        let view = self.view(bytes, target);
        self.accessors.push(
            json!({ "bufferView": view, "componentType": component_type, "count": count, "type": kind }),
        );
        self.accessors.len() - 1
    }

    /// Adds a float vertex attribute accessor of `kind` (`VEC2`, `VEC3`, `VEC4`) over `bytes`.
    pub fn float_accessor(&mut self, bytes: Cow<'a, [u8]>, count: usize, kind: &str) -> usize {
        self.accessor(bytes, count, FLOAT, kind, Some(ARRAY_BUFFER))
    }

    /// The sections as slices, for [`glb_container::write`].
    pub fn slices(&self) -> Vec<&[u8]> {
        self.sections.iter().map(|s| &s[..]).collect()
    }
}

/// Writes `meshes` as one GLB file. Each mesh must validate. What glTF forbids is corrected and
/// reported: a mesh with tangents but no normals is written without tangents (`dropped_attributes`);
/// normals and tangents further than 5e-4 from unit length, or tangent w not ±1, are normalized
/// (`adjusted`). Everything else is written bit for bit.
pub fn save_glb_scene<'a>(
    path: &Path,
    meshes: &'a [GlbMesh<'a>],
    layout: SceneLayout,
) -> Result<SaveReport, FileError> {
    let glb = EncodedGlb::new(path, meshes, layout)?;
    write_atomically(path, |w| glb_container::write(w, &glb.json, &glb.bin.slices()))?;
    let mut report = SaveReport::of_file(path, glb.dropped)?;
    report.adjusted = glb.adjusted;
    Ok(report)
}

/// [`save_glb_scene`] into the output set `set` as its file `name`: the GLB appears with the set's other
/// files (its maps) at the commit, or not at all.
pub fn add_glb_scene<'a>(
    set: &mut OutputSet,
    name: &str,
    meshes: &'a [GlbMesh<'a>],
    layout: SceneLayout,
) -> Result<SaveReport, FileError> {
    let glb = EncodedGlb::new(&set.staged_path(name), meshes, layout)?;
    let bytes_written = set.write(name, |w| glb_container::write(w, &glb.json, &glb.bin.slices()))?;
    Ok(SaveReport {
        bytes_written,
        dropped_attributes: glb.dropped,
        adjusted: glb.adjusted,
        ..SaveReport::default()
    })
}

/// A GLB laid out and ready to write: its JSON chunk, its BIN sections (borrowed from the meshes where
/// they need no conversion) and what was corrected on the way.
struct EncodedGlb<'a> {
    json: Vec<u8>,
    bin: Layout<'a>,
    dropped: Vec<String>,
    adjusted: Vec<String>,
}

impl<'a> EncodedGlb<'a> {
    /// Lays out `meshes`; errors name `path`.
    fn new(path: &Path, meshes: &'a [GlbMesh<'a>], layout: SceneLayout) -> Result<EncodedGlb<'a>, FileError> {
        let err = |problem: String| FileError::new(path, problem);
        if meshes.is_empty() {
            return Err(err("no mesh to write".to_string()));
        }
        let mut bin = Layout::new();
        let (mut gltf_meshes, mut nodes, mut materials) = (Vec::new(), Vec::new(), Vec::new());
        let (mut textures, mut images) = (Vec::new(), Vec::new());
        let mut dropped = Vec::new();
        let mut adjusted = Vec::new();
        let mut stored_pngs: Vec<(&[u8], usize)> = Vec::new();
        for entry in meshes {
            entry.mesh.validate().map_err(|e| err(format!("mesh {:?}: {e}", entry.name)))?;
        }
        // Corrected copies, made only for meshes whose normals or tangents glTF would reject.
        let corrected: Vec<Corrected> = meshes
            .iter()
            .map(|entry| {
                let normals = entry.mesh.normals.as_deref().and_then(unit_normals);
                let tangents = entry
                    .mesh
                    .tangents
                    .as_deref()
                    .and_then(|t| unit_tangents(t, entry.mesh.normals.as_deref()));
                for (what, count) in
                    [("NORMAL", normals.as_ref().map(|n| n.1)), ("TANGENT", tangents.as_ref().map(|t| t.1))]
                {
                    if let Some(count) = count {
                        adjusted.push(format!(
                            "{count} {what} values of mesh {:?} made unit length (glTF requires it)",
                            entry.name
                        ));
                    }
                }
                (normals.map(|n| n.0), tangents.map(|t| t.0))
            })
            .collect();
        for ((m, entry), (fixed_normals, fixed_tangents)) in meshes.iter().enumerate().zip(corrected) {
            let mesh = entry.mesh;
            let n = mesh.vertex_count();
            let bounds = Aabb::from_points(&mesh.positions);
            let position = bin.float_accessor(pod_bytes(&mesh.positions), n, "VEC3");
            bin.accessors[position]["min"] = json!(bounds.min.to_array());
            bin.accessors[position]["max"] = json!(bounds.max.to_array());
            let mut attributes = json!({ "POSITION": position });
            if let Some(normals) = corrected_or_original(fixed_normals, mesh.normals.as_deref()) {
                attributes["NORMAL"] = json!(bin.float_accessor(normals, n, "VEC3"));
            }
            if let Some(uvs) = &mesh.uvs {
                attributes["TEXCOORD_0"] = json!(bin.float_accessor(pod_bytes(uvs), n, "VEC2"));
            }
            match (corrected_or_original(fixed_tangents, mesh.tangents.as_deref()), &mesh.normals) {
                (Some(tangents), Some(_)) => {
                    attributes["TANGENT"] = json!(bin.float_accessor(tangents, n, "VEC4"));
                }
                (Some(_), None) => {
                    dropped.push(format!("TANGENT of mesh {:?} (it has no NORMAL)", entry.name))
                }
                _ => {}
            }
            const UNSIGNED_INT: u32 = 5125;
            let index_view = bin.view(pod_bytes(&mesh.indices), Some(ELEMENT_ARRAY_BUFFER));
            bin.accessors.push(json!({
            "bufferView": index_view, "componentType": UNSIGNED_INT, "count": mesh.indices.len(), "type": "SCALAR"
        }));
            let mut primitive =
                json!({ "attributes": attributes, "indices": bin.accessors.len() - 1, "mode": 4 });
            if let Some(material) = &entry.material {
                let textured =
                    [material.normal_png, material.base_color_png, material.orm_png, material.emissive_png];
                if textured.iter().any(Option::is_some) && mesh.uvs.is_none() {
                    return Err(err(format!(
                        "mesh {:?}: a texture needs TEXCOORD_0, the mesh has none",
                        entry.name
                    )));
                }
                let mut texture = |png: &'a [u8]| -> usize {
                    // The same PNG given to several meshes (one material over a LOD chain) is stored once.
                    if let Some(&(_, index)) = stored_pngs.iter().find(|(p, _)| std::ptr::eq(*p, png)) {
                        return index;
                    }
                    images.push(
                        json!({ "bufferView": bin.view(Cow::Borrowed(png), None), "mimeType": "image/png" }),
                    );
                    textures.push(json!({ "sampler": 0, "source": images.len() - 1 }));
                    stored_pngs.push((png, textures.len() - 1));
                    textures.len() - 1
                };
                let mut extras = match &material.extras {
                    Value::Null => json!({}),
                    Value::Object(_) => material.extras.clone(),
                    other => return Err(err(format!("material extras must be a JSON object, not {other}"))),
                };
                let mut gltf_material = json!({
                    "name": material.name,
                    "pbrMetallicRoughness": { "metallicFactor": 0.0, "roughnessFactor": 0.5 },
                });
                if let Some(png) = material.normal_png {
                    gltf_material["normalTexture"] = json!({ "index": texture(png), "texCoord": 0 });
                }
                if let Some(png) = material.base_color_png {
                    gltf_material["pbrMetallicRoughness"]["baseColorTexture"] =
                        json!({ "index": texture(png), "texCoord": 0 });
                }
                if let Some(png) = material.orm_png {
                    let index = texture(png);
                    if material.orm_slots.metallic_roughness {
                        let pbr = &mut gltf_material["pbrMetallicRoughness"];
                        pbr["metallicRoughnessTexture"] = json!({ "index": index, "texCoord": 0 });
                        pbr["metallicFactor"] = json!(1.0);
                        pbr["roughnessFactor"] = json!(1.0);
                    }
                    if material.orm_slots.occlusion {
                        gltf_material["occlusionTexture"] = json!({ "index": index, "texCoord": 0 });
                    }
                }
                if let Some(png) = material.emissive_png {
                    gltf_material["emissiveTexture"] = json!({ "index": texture(png), "texCoord": 0 });
                    gltf_material["emissiveFactor"] = json!([1.0, 1.0, 1.0]);
                }
                if let Some(png) = material.height_png {
                    extras["height_texture"] = json!({ "index": texture(png) });
                }
                if material.double_sided {
                    gltf_material["doubleSided"] = json!(true);
                }
                if extras.as_object().is_some_and(|o| !o.is_empty()) {
                    gltf_material["extras"] = extras;
                }
                materials.push(gltf_material);
                primitive["material"] = json!(materials.len() - 1);
            }
            gltf_meshes.push(json!({ "name": entry.name, "primitives": [primitive] }));
            nodes.push(json!({ "name": entry.name, "mesh": m }));
        }
        let scenes: Vec<Value> = match layout {
            SceneLayout::OneScene => vec![json!({ "nodes": (0..meshes.len()).collect::<Vec<_>>() })],
            SceneLayout::ScenePerMesh => {
                meshes.iter().enumerate().map(|(m, e)| json!({ "name": e.name, "nodes": [m] })).collect()
            }
        };
        let mut root = json!({
            "asset": { "version": "2.0", "generator": "lodbake" },
            "scene": 0,
            "scenes": scenes,
            "nodes": nodes,
            "meshes": gltf_meshes,
            "accessors": bin.accessors,
            "bufferViews": bin.views,
            "buffers": [{ "byteLength": bin.offset }],
        });
        if !materials.is_empty() {
            root["materials"] = json!(materials);
        }
        if !textures.is_empty() {
            // Linear, mipmapped: normal maps are data, and minification without mipmaps aliases.
            root["samplers"] = json!([{ "magFilter": 9729, "minFilter": 9987 }]);
            root["textures"] = json!(textures);
            root["images"] = json!(images);
        }
        let json = serde_json::to_vec(&root).map_err(|e| err(e.to_string()))?;
        Ok(EncodedGlb { json, bin, dropped, adjusted })
    }
}

/// Normalized copies of a mesh's normals and tangents, where the originals are not unit.
type Corrected = (Option<Vec<Vec3>>, Option<Vec<Vec4>>);

/// The bytes of the corrected copy (owned: the laid-out GLB outlives the copy) or else of the original.
fn corrected_or_original<'a, T: bytemuck::Pod>(
    corrected: Option<Vec<T>>,
    original: Option<&'a [T]>,
) -> Option<Cow<'a, [u8]>> {
    match corrected {
        Some(values) => Some(Cow::Owned(bytemuck::cast_slice(&values).to_vec())),
        None => original.map(pod_bytes),
    }
}

/// How far a length may be from 1 and still pass the glTF validator's unit-length check.
const UNIT_TOLERANCE: f32 = 5e-4;

/// Unit copies of `normals` when some are not (zero ones become +Z), with how many changed; `None` when
/// all are unit, so that good data is written bit for bit.
pub(crate) fn unit_normals(normals: &[Vec3]) -> Option<(Vec<Vec3>, usize)> {
    let bad = |n: &Vec3| (n.length() - 1.0).abs() > UNIT_TOLERANCE;
    let count = normals.iter().filter(|n| bad(n)).count();
    (count > 0)
        .then(|| (normals.iter().map(|n| if bad(n) { n.normalize_or(Vec3::Z) } else { *n }).collect(), count))
}

/// Like [`unit_normals`] for tangents: xyz unit (a zero one becomes any vector orthogonal to the
/// normal) and w exactly +1 or -1 (0 becomes +1).
pub(crate) fn unit_tangents(tangents: &[Vec4], normals: Option<&[Vec3]>) -> Option<(Vec<Vec4>, usize)> {
    let bad = |t: &Vec4| (t.truncate().length() - 1.0).abs() > UNIT_TOLERANCE || t.w.abs() != 1.0;
    let count = tangents.iter().filter(|t| bad(t)).count();
    let fix = |v: usize, t: &Vec4| {
        let normal = normals.map_or(Vec3::Z, |n| n[v]);
        let xyz = t.truncate().try_normalize().unwrap_or_else(|| normal.any_orthonormal_vector());
        xyz.extend(if t.w < 0.0 { -1.0 } else { 1.0 })
    };
    (count > 0).then(|| {
        (tangents.iter().enumerate().map(|(v, t)| if bad(t) { fix(v, t) } else { *t }).collect(), count)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{bits, temp_dir, tetrahedron};
    use crate::{GltfOptions, load, load_asset, load_asset_with};

    fn png(image: image::DynamicImage) -> Vec<u8> {
        let mut bytes = std::io::Cursor::new(Vec::new());
        image.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        bytes.into_inner()
    }

    #[test]
    fn lod_chain_with_textures_and_extras_loads_back() {
        let dir = temp_dir("glb-scene");
        let lod0 = tetrahedron();
        let mut lod1 = tetrahedron();
        lod1.indices.truncate(6);
        let normal =
            png(image::RgbImage::from_fn(4, 2, |x, y| image::Rgb([x as u8 * 60, y as u8 * 200, 255])).into());
        let height = png(image::ImageBuffer::<image::Luma<u16>, _>::from_fn(3, 3, |x, y| {
            image::Luma([(x * 1000 + y) as u16])
        })
        .into());
        let material = GlbMaterial {
            name: "baked",
            normal_png: Some(&normal),
            height_png: Some(&height),
            extras: crate::HeightRange { min: -0.25, max: 0.5 }.to_extras(),
            ..GlbMaterial::default()
        };
        let meshes = [
            GlbMesh { name: "LOD0", mesh: &lod0, material: Some(material.clone()) },
            GlbMesh { name: "LOD1", mesh: &lod1, material: Some(material) },
        ];
        let path = dir.join("lods.glb");
        save_glb_scene(&path, &meshes, SceneLayout::ScenePerMesh).unwrap();

        let asset = load_asset(&path).unwrap();
        assert_eq!(bits(&asset.mesh), bits(&lod0));
        assert_eq!(asset.mesh.indices, lod0.indices);
        let normal_map = asset.normal_map.unwrap().to_rgb8();
        assert_eq!((normal_map.width(), normal_map.height()), (4, 2));
        assert_eq!(normal_map.get_pixel(3, 1).0, [180, 200, 255]);
        let height_map = asset.height_map.unwrap().to_luma16();
        assert_eq!(height_map.get_pixel(2, 1).0, [2001]);
        assert_eq!(
            crate::HeightRange::from_extras(&asset.extras),
            Some(crate::HeightRange { min: -0.25, max: 0.5 })
        );

        let bytes = std::fs::read(&path).unwrap();
        let root: Value = serde_json::from_slice(glb_container::parse(&bytes).unwrap().json).unwrap();
        assert_eq!(root["images"].as_array().unwrap().len(), 2, "shared PNGs are stored once");
        let level1 = load_asset_with(&path, &GltfOptions { scene: Some(1), textures: false }).unwrap();
        assert_eq!(level1.mesh.triangle_count(), 2);
        assert!(level1.normal_map.is_none());
        // One scene: both levels merged.
        save_glb_scene(&path, &meshes, SceneLayout::OneScene).unwrap();
        assert_eq!(load(&path).unwrap().mesh.triangle_count(), 6);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn non_unit_normals_and_tangents_are_fixed_and_reported() {
        let dir = temp_dir("glb-unit");
        let mut mesh = tetrahedron();
        mesh.normals.as_mut().unwrap()[1] *= 2.0;
        mesh.tangents.as_mut().unwrap()[2] = Vec4::new(0.0, 0.0, 0.0, 0.0);
        let path = dir.join("u.glb");
        let report = crate::save(&path, &mesh).unwrap();
        assert_eq!(report.adjusted.len(), 2, "{:?}", report.adjusted);
        let back = load(&path).unwrap().mesh;
        let (n, t) = (back.normals.unwrap(), back.tangents.unwrap());
        assert_eq!(n[1], mesh.normals.as_ref().unwrap()[1].normalize());
        assert_eq!(n[0], mesh.normals.as_ref().unwrap()[0]);
        assert!((t[2].truncate().length() - 1.0).abs() < 1e-6 && t[2].truncate().dot(n[2]).abs() < 1e-6);
        assert_eq!(t[2].w, 1.0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn position_bounds_and_alignment_follow_the_spec() {
        let dir = temp_dir("glb-json");
        let mut mesh = tetrahedron();
        mesh.normals = None; // TANGENT without NORMAL must not be written
        let path = dir.join("t.glb");
        let report = crate::save(&path, &mesh).unwrap();
        assert_eq!(report.dropped_attributes, vec!["TANGENT of mesh \"mesh\" (it has no NORMAL)"]);
        let bytes = std::fs::read(&path).unwrap();
        let chunks = glb_container::parse(&bytes).unwrap();
        let root: Value = serde_json::from_slice(chunks.json).unwrap();
        let bounds = mesh.bounds();
        assert_eq!(root["accessors"][0]["min"], json!(bounds.min.to_array()));
        assert_eq!(root["accessors"][0]["max"], json!(bounds.max.to_array()));
        for view in root["bufferViews"].as_array().unwrap() {
            assert_eq!(view["byteOffset"].as_u64().unwrap() % 4, 0);
            assert!(view.get("byteStride").is_none());
        }
        assert!(root["meshes"][0]["primitives"][0]["attributes"].get("TANGENT").is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
