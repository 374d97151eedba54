//! The high asset's glTF materials as a [`HighMaterial`]: at a hit, the hit primitive's texture
//! coordinates, COLOR_0 and tangent are interpolated, and its material's factors and textures are read
//! there ([`lodbake_scene::TextureLookup`]: KHR_texture_transform, wrap modes, bilinear, sRGB decoded).

use crate::{HighHit, HighMaterial, MaterialSample, perturbed_normal};
use glam::{Vec2, Vec3, Vec4};
use lodbake_mesh::Mesh;
use lodbake_scene::{Material, Scene, SceneError, TextureLookup};

/// A scene's materials laid over its flattened mesh ([`Scene::flatten`]): vertex for vertex and
/// triangle for triangle in the same order, so that a bake hit on the flattened mesh finds its
/// primitive's attributes and material here.
pub struct SceneMaterial<'a> {
    high: &'a Mesh,
    /// TEXCOORD_0 and TEXCOORD_1 per flattened vertex ((0, 0) where a primitive lacks the set).
    uvs: [Vec<Vec2>; 2],
    /// COLOR_0 per flattened vertex (white where a primitive has none); `None` when no primitive has it.
    colors: Option<Vec<Vec4>>,
    /// The material of each flattened triangle, by index in `materials`.
    triangle_materials: Vec<u32>,
    /// The scene's materials, then glTF's default material (for primitives without one).
    materials: Vec<Lookups<'a>>,
}

/// One material with its textures ready for lookups.
struct Lookups<'a> {
    material: Material,
    base_color: Option<TextureLookup<'a>>,
    metallic_roughness: Option<TextureLookup<'a>>,
    normal: Option<TextureLookup<'a>>,
    occlusion: Option<TextureLookup<'a>>,
    emissive: Option<TextureLookup<'a>>,
}

impl<'a> Lookups<'a> {
    fn new(scene: &'a Scene, material: Material) -> Lookups<'a> {
        let lookup =
            |r: &Option<lodbake_scene::TextureRef>, srgb| r.and_then(|r| TextureLookup::new(scene, r, srgb));
        Lookups {
            base_color: lookup(&material.base_color_texture, true),
            metallic_roughness: lookup(&material.metallic_roughness_texture, false),
            normal: lookup(&material.normal_texture, false),
            occlusion: lookup(&material.occlusion_texture, false),
            emissive: lookup(&material.emissive_texture, true),
            material,
        }
    }
}

impl<'a> SceneMaterial<'a> {
    /// The materials of `scene` over `high`, which must be `scene.flatten(scene_index)`'s mesh.
    pub fn new(
        scene: &'a Scene,
        scene_index: Option<usize>,
        high: &'a Mesh,
    ) -> Result<SceneMaterial<'a>, SceneError> {
        let placed = scene.placed_primitives(scene_index)?;
        let vertices = high.vertex_count();
        let mut uvs = [Vec::with_capacity(vertices), Vec::with_capacity(vertices)];
        let mut colors = placed.iter().any(|(p, _)| p.colors.is_some()).then(|| Vec::with_capacity(vertices));
        let mut triangle_materials = Vec::with_capacity(high.triangle_count());
        let default_material = scene.materials.len() as u32;
        for (primitive, _) in &placed {
            let count = primitive.mesh.vertex_count();
            for (set, source) in uvs.iter_mut().zip([&primitive.mesh.uvs, &primitive.uvs1]) {
                match source {
                    Some(values) => set.extend_from_slice(values),
                    None => set.extend(std::iter::repeat_n(Vec2::ZERO, count)),
                }
            }
            if let Some(colors) = &mut colors {
                match &primitive.colors {
                    Some(values) => colors.extend_from_slice(values),
                    None => colors.extend(std::iter::repeat_n(Vec4::ONE, count)),
                }
            }
            let material = primitive.material.map_or(default_material, |m| m as u32);
            triangle_materials.extend(std::iter::repeat_n(material, primitive.mesh.triangle_count()));
        }
        assert!(
            uvs[0].len() == vertices && triangle_materials.len() == high.triangle_count(),
            "SceneMaterial::new: `high` is not this scene's flattened mesh"
        );
        let materials = scene
            .materials
            .iter()
            .cloned()
            .chain([Material::default()])
            .map(|m| Lookups::new(scene, m))
            .collect();
        Ok(SceneMaterial { high, uvs, colors, triangle_materials, materials })
    }
}

impl HighMaterial for SceneMaterial<'_> {
    fn sample(&self, hit: &HighHit) -> MaterialSample {
        let t = hit.triangle as usize;
        let corners = self.high.triangle(t).map(|i| i as usize);
        let b = hit.barycentrics;
        let lerp2 = |v: &[Vec2]| v[corners[0]] * b.x + v[corners[1]] * b.y + v[corners[2]] * b.z;
        let lerp4 = |v: &[Vec4]| v[corners[0]] * b.x + v[corners[1]] * b.y + v[corners[2]] * b.z;
        let uv = [lerp2(&self.uvs[0]), lerp2(&self.uvs[1])];
        let m = &self.materials[self.triangle_materials[t] as usize];
        let read = |l: &TextureLookup| l.sample(uv[l.tex_coord().min(1) as usize]);
        let mut base_color = m.material.base_color_factor * m.base_color.as_ref().map_or(Vec4::ONE, read);
        if let Some(colors) = &self.colors {
            base_color *= lerp4(colors);
        }
        let mr = m.metallic_roughness.as_ref().map_or(Vec4::ONE, read);
        let occlusion =
            m.occlusion.as_ref().map_or(1.0, |l| 1.0 + m.material.occlusion_strength * (read(l).x - 1.0));
        let emissive =
            m.material.emissive_factor * m.emissive.as_ref().map_or(Vec3::ONE, |l| read(l).truncate());
        let normal = match (&m.normal, &self.high.tangents) {
            (Some(l), Some(tangents)) => {
                let map = read(l).truncate() * 2.0 - 1.0;
                Some(perturbed_normal(hit.normal, lerp4(tangents), map, m.material.normal_scale))
            }
            _ => None,
        };
        MaterialSample {
            base_color,
            metallic: m.material.metallic_factor * mr.z,
            roughness: m.material.roughness_factor * mr.y,
            occlusion,
            emissive,
            normal,
        }
    }
}
