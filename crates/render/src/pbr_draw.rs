//! A PBR frame: a draw list (primitive, material, world transform), opaque and masked draws first in the
//! list's order, then blended ones from the farthest to the nearest, each draw's transform at its own
//! offset of one uniform buffer.

use crate::device::{RenderError, Renderer};
use crate::pbr_upload::{GpuPbrMaterial, GpuPbrMesh};
use crate::pipelines::PbrKey;
use crate::{RenderOptions, Shading};
use glam::Mat4;
use image::RgbaImage;
use lodbake_scene::AlphaMode;
use wgpu::util::DeviceExt;

/// One primitive drawn with one material at one place: a glTF node's mesh primitive, with the node's
/// world matrix. A mesh used by several nodes is several draws of the same [`GpuPbrMesh`].
#[derive(Clone, Copy)]
pub struct Draw<'a> {
    pub mesh: &'a GpuPbrMesh,
    pub material: &'a GpuPbrMaterial,
    /// Object to world (a node's global transform). A mirroring one (negative determinant) keeps the
    /// front faces front, as glTF requires; one of determinant 0 (a node scaled to nothing) draws nothing.
    pub transform: Mat4,
}

/// `pbr.wgsl`'s `Draw` block, field for field.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct DrawUniforms {
    model: [[f32; 4]; 4],
    normal_matrix: [[f32; 4]; 4],
    flags: [f32; 4],
}

impl Renderer {
    /// Renders `draws` with the glTF metallic-roughness BRDF (`options.shading` must be [`Shading::Pbr`]),
    /// lit by `options.light_dir` (white, irradiance pi: a white Lambertian surface facing it is 1) and a
    /// uniform ambient `options.colours.ambient`; `colours.albedo`, `colours.specular` and `shininess` are
    /// the Blinn-Phong modes' and unused here. The image is as [`Renderer::render`]'s: sRGB, background
    /// alpha 0, blended surfaces with their alpha.
    pub fn render_scene(&self, draws: &[Draw], options: &RenderOptions) -> Result<RgbaImage, RenderError> {
        self.check_target(options)?;
        if options.shading != Shading::Pbr {
            return Err(RenderError::BadInput(format!(
                "render_scene draws glTF materials with Pbr shading, not {:?}: use Renderer::render",
                options.shading
            )));
        }
        if let Some(k) = draws.iter().position(|d| !d.transform.is_finite()) {
            return Err(RenderError::BadInput(format!("draw {k}: its transform is not finite")));
        }
        let eye = options.view.eye;
        let depth = |d: &Draw| d.transform.transform_point3(d.mesh.bounds.center()).distance_squared(eye);
        let visible = draws.iter().filter(|d| d.transform.determinant() != 0.0);
        let blended = |d: &&Draw| d.material.alpha_mode == AlphaMode::Blend;
        let mut order: Vec<&Draw> = visible.clone().filter(|d| !blended(d)).collect();
        let mut back_to_front: Vec<&Draw> = visible.filter(blended).collect();
        back_to_front.sort_by(|a, b| depth(b).total_cmp(&depth(a)));
        order.extend(back_to_front);

        let stride = (std::mem::size_of::<DrawUniforms>() as u32)
            .next_multiple_of(self.device.limits().min_uniform_buffer_offset_alignment)
            as usize;
        let mut bytes = vec![0u8; stride * order.len().max(1)];
        for (k, draw) in order.iter().enumerate() {
            let m = draw.transform;
            let uniforms = DrawUniforms {
                model: m.to_cols_array_2d(),
                normal_matrix: m.inverse().transpose().to_cols_array_2d(),
                flags: [if draw.mesh.flat_normals { 0.0 } else { 1.0 }, m.determinant().signum(), 0.0, 0.0],
            };
            bytes[k * stride..][..std::mem::size_of::<DrawUniforms>()]
                .copy_from_slice(bytemuck::bytes_of(&uniforms));
        }
        let (pipelines, draw_group) = self.checked(|| {
            let pipelines: Vec<_> = order
                .iter()
                .map(|d| {
                    let key = PbrKey {
                        cull_back: !d.material.double_sided,
                        mirrored: d.transform.determinant() < 0.0,
                        blend: d.material.alpha_mode == AlphaMode::Blend,
                        samples: options.msaa,
                    };
                    self.pipelines.pbr(&self.device, key)
                })
                .collect();
            let buffer = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("pbr draws"),
                contents: &bytes,
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let binding = wgpu::BufferBinding {
                buffer: &buffer,
                offset: 0,
                size: wgpu::BufferSize::new(std::mem::size_of::<DrawUniforms>() as u64),
            };
            let draw_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("pbr draws"),
                layout: &self.pipelines.draw_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(binding),
                }],
            });
            (pipelines, draw_group)
        })?;
        self.draw_frame(options, |pass| {
            for (k, (draw, pipeline)) in order.iter().zip(&pipelines).enumerate() {
                let mesh = draw.mesh;
                pass.set_pipeline(pipeline);
                pass.set_bind_group(1, &draw.material.bind_group, &[]);
                pass.set_bind_group(2, &draw_group, &[(k * stride) as u32]);
                let buffers = [
                    &mesh.mesh.positions,
                    &mesh.mesh.normals,
                    &mesh.uvs,
                    &mesh.tangents,
                    &mesh.uvs1,
                    &mesh.colours,
                ];
                for (slot, buffer) in buffers.into_iter().enumerate() {
                    pass.set_vertex_buffer(slot as u32, buffer.slice(..));
                }
                mesh.mesh.draw_indexed(pass);
            }
        })
    }
}
