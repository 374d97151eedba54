//! A whole `lodbake-scene` asset on the GPU, drawn as its glTF file says: its materials become
//! [`PbrMaterial`]s (the scene's decoded images, samplers and KHR_texture_transform carried over), each
//! primitive a mesh uploaded once however many nodes place it, and each placement a [`Draw`] with its
//! node's world matrix. Primitives without a material get glTF's default one.

use crate::RenderOptions;
use crate::device::{RenderError, Renderer};
use crate::pbr::{PbrMaterial, PbrMesh, TextureRef};
use crate::pbr_draw::Draw;
use crate::pbr_upload::{GpuPbrMaterial, GpuPbrMesh};
use glam::Mat4;
use image::RgbaImage;
use lodbake_mesh::Aabb;
use lodbake_scene::{Primitive, Scene};
use std::collections::HashMap;

/// A scene uploaded for [`Renderer::render_uploaded_scene`].
pub struct GpuScene {
    materials: Vec<GpuPbrMaterial>,
    meshes: Vec<GpuPbrMesh>,
    /// (mesh, material, world transform) per placed primitive, in the scene's node order.
    placements: Vec<(usize, usize, Mat4)>,
    /// The world-space box of every placed primitive: what a camera frames.
    pub bounds: Aabb,
    /// Triangles drawn, instances counted.
    pub triangle_count: usize,
    /// Whether some primitive needed tangents and had none (computed with MikkTSpace).
    pub tangents_generated: bool,
}

impl Renderer {
    /// Uploads scene `which` (`None`: the default one) of `scene`, whose images must be decoded.
    pub fn upload_scene(&self, scene: &Scene, which: Option<usize>) -> Result<GpuScene, RenderError> {
        let mut materials = scene
            .materials
            .iter()
            .enumerate()
            .map(|(m, material)| {
                pbr_material(scene, material).map_err(|e| RenderError::BadInput(format!("material {m}: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        // glTF's default material, for primitives without one.
        materials.push(PbrMaterial::default());
        let default_material = materials.len() - 1;
        let gpu_materials = self.upload_pbr_materials(&materials)?;
        // Skinned primitives posed by their joints, as a glTF viewer shows them.
        let placed = scene.posed_primitives(which).map_err(|e| RenderError::BadInput(e.to_string()))?;
        let mut uploaded: HashMap<*const Primitive, usize> = HashMap::new();
        let (mut meshes, mut placements) = (Vec::new(), Vec::new());
        let mut bounds = Aabb::EMPTY;
        let mut triangle_count = 0;
        for (primitive, transform) in placed.iter().map(|(p, t)| (&**p, *t)) {
            let material = primitive.material.unwrap_or(default_material);
            let mesh = match uploaded.get(&std::ptr::from_ref(primitive)) {
                Some(&mesh) => mesh,
                None => {
                    let vertices = PbrMesh {
                        mesh: &primitive.mesh,
                        uvs1: primitive.uvs1.as_deref(),
                        colours: primitive.colors.as_deref(),
                    };
                    meshes.push(self.upload_pbr_mesh(&vertices, &materials[material])?);
                    uploaded.insert(std::ptr::from_ref(primitive), meshes.len() - 1);
                    meshes.len() - 1
                }
            };
            // The placed vertices' own box, not the placed box of the mesh's box (larger under a
            // rotation): views frame the scene exactly as they frame its flattened mesh.
            bounds = (primitive.mesh.positions.iter())
                .map(|&p| transform.transform_point3(p))
                .fold(bounds, |b, p| Aabb { min: b.min.min(p), max: b.max.max(p) });
            triangle_count += meshes[mesh].triangle_count;
            placements.push((mesh, material, transform));
        }
        let tangents_generated = meshes.iter().any(|m| m.tangents_generated);
        Ok(GpuScene {
            materials: gpu_materials,
            meshes,
            placements,
            bounds,
            triangle_count,
            tangents_generated,
        })
    }

    /// Draws an uploaded scene ([`Renderer::render_scene`] of its placements).
    pub fn render_uploaded_scene(
        &self,
        scene: &GpuScene,
        options: &RenderOptions,
    ) -> Result<RgbaImage, RenderError> {
        let draws: Vec<Draw> = scene
            .placements
            .iter()
            .map(|&(mesh, material, transform)| Draw {
                mesh: &scene.meshes[mesh],
                material: &scene.materials[material],
                transform,
            })
            .collect();
        self.render_scene(&draws, options)
    }
}

/// The renderer's view of a scene material: its texture indices resolved to the decoded images.
fn pbr_material<'a>(scene: &'a Scene, material: &lodbake_scene::Material) -> Result<PbrMaterial<'a>, String> {
    let texture = |slot: &Option<lodbake_scene::TextureRef>| -> Result<Option<TextureRef<'a>>, String> {
        let Some(reference) = slot else { return Ok(None) };
        let texture = scene.textures.get(reference.texture).ok_or("a texture index out of range")?;
        let image = scene.images.get(texture.image).ok_or("an image index out of range")?;
        let pixels = image.pixels.as_ref().ok_or("an image that was not decoded")?;
        Ok(Some(TextureRef {
            image: pixels,
            sampler: texture.sampler,
            tex_coord: reference.tex_coord,
            transform: reference.transform,
        }))
    };
    Ok(PbrMaterial {
        base_colour_texture: texture(&material.base_color_texture)?,
        metallic_roughness_texture: texture(&material.metallic_roughness_texture)?,
        normal_texture: texture(&material.normal_texture)?,
        occlusion_texture: texture(&material.occlusion_texture)?,
        emissive_texture: texture(&material.emissive_texture)?,
        ..PbrMaterial::untextured(material)
    })
}
