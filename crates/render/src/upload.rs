//! Meshes and materials on the GPU. Vertex attributes go in one buffer each (a shading mode binds only
//! the ones it reads); u32 indices are split into several buffers when one would exceed the device's
//! `max_buffer_size`, and drawn one after the other.

use crate::device::{RenderError, Renderer};
use crate::textures::{MipLevel, height_gradient_mips, normal_map_mips};
use crate::{Material, NormalMapSpace};
use lodbake_mesh::{Aabb, Mesh, MeshRef, NormalWeighting};
use wgpu::util::DeviceExt;

/// A mesh uploaded once and rendered any number of times.
pub struct GpuMesh {
    pub(crate) positions: wgpu::Buffer,
    pub(crate) normals: wgpu::Buffer,
    pub(crate) uvs: Option<wgpu::Buffer>,
    pub(crate) tangents: Option<wgpu::Buffer>,
    /// Index buffers and the number of indices in each (a multiple of 3).
    pub(crate) index_chunks: Vec<(wgpu::Buffer, u32)>,
    /// Whether the normals were computed here because the mesh had none (area-weighted).
    pub normals_computed: bool,
    pub vertex_count: usize,
    pub triangle_count: usize,
    pub bounds: Aabb,
}

impl GpuMesh {
    /// Draws every triangle, with the vertex buffers already bound.
    pub(crate) fn draw_indexed(&self, pass: &mut wgpu::RenderPass<'_>) {
        for (indices, count) in &self.index_chunks {
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..*count, 0, 0..1);
        }
    }
}

/// A material's textures: the normal map or the height map's gradient, mipmapped, with their sampler.
pub struct GpuMaterial {
    pub(crate) normal_map: Option<(wgpu::BindGroup, NormalMapSpace)>,
    pub(crate) height_gradient: Option<wgpu::BindGroup>,
}

/// The most u32 indices one index buffer of at most `max_bytes` holds, in whole triangles (and within
/// the u32 count `draw_indexed` takes).
fn indices_per_chunk(max_bytes: u64) -> usize {
    (max_bytes / 4 / 3 * 3).min(u32::MAX as u64 / 3 * 3) as usize
}

impl Renderer {
    /// Uploads positions, normals (area-weighted ones are computed if the mesh has none), and the UVs and
    /// tangents when present. Takes a [`Mesh`] or a borrowed [`MeshRef`]: the arrays are read where
    /// they are.
    pub fn upload_mesh<'a>(&self, mesh: impl Into<MeshRef<'a>>) -> Result<GpuMesh, RenderError> {
        let mesh: MeshRef = mesh.into();
        if mesh.indices.is_empty() {
            return Err(RenderError::BadInput("the mesh has no triangles".into()));
        }
        if let Some(&bad) = mesh.indices.iter().find(|&&i| i as usize >= mesh.positions.len()) {
            return Err(RenderError::BadInput(format!(
                "index {bad} is past the mesh's {} vertices",
                mesh.positions.len()
            )));
        }
        let computed;
        let (normals, normals_computed) = match mesh.normals {
            Some(normals) => (normals, false),
            None => {
                let mut with_normals = Mesh::new(mesh.positions.to_vec(), mesh.indices.to_vec());
                with_normals.compute_normals(NormalWeighting::Area);
                computed = with_normals.normals.expect("just computed");
                (computed.as_slice(), true)
            }
        };
        let max_bytes = self.device.limits().max_buffer_size;
        self.checked(|| {
            let vertex = |label: &str, bytes: &[u8]| self.vertex_buffer(label, bytes);
            let positions = vertex("positions", bytemuck::cast_slice(mesh.positions))?;
            let normals = vertex("normals", bytemuck::cast_slice(normals))?;
            let uvs = mesh.uvs.map(|uvs| vertex("uvs", bytemuck::cast_slice(uvs))).transpose()?;
            let tangents = mesh.tangents.map(|t| vertex("tangents", bytemuck::cast_slice(t))).transpose()?;
            let index_chunks = mesh
                .indices
                .chunks(indices_per_chunk(max_bytes))
                .map(|chunk| {
                    let buffer = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("indices"),
                        contents: bytemuck::cast_slice(chunk),
                        usage: wgpu::BufferUsages::INDEX,
                    });
                    (buffer, chunk.len() as u32)
                })
                .collect();
            Ok(GpuMesh {
                positions,
                normals,
                uvs,
                tangents,
                index_chunks,
                normals_computed,
                vertex_count: mesh.vertex_count(),
                triangle_count: mesh.triangle_count(),
                bounds: mesh.bounds(),
            })
        })?
    }

    /// A vertex buffer holding `bytes`, or why the adapter cannot hold it.
    pub(crate) fn vertex_buffer(&self, label: &str, bytes: &[u8]) -> Result<wgpu::Buffer, RenderError> {
        let max_bytes = self.device.limits().max_buffer_size;
        if bytes.len() as u64 > max_bytes {
            return Err(RenderError::BadInput(format!(
                "{label}: {} bytes exceed the adapter's largest buffer ({max_bytes} bytes)",
                bytes.len()
            )));
        }
        Ok(self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage: wgpu::BufferUsages::VERTEX,
        }))
    }

    /// Builds the mip chains of the material's maps (see [`crate::normal_map_mips`] and
    /// [`crate::height_gradient_mips`]) and uploads them, linearly filtered, clamped to the edge.
    pub fn upload_material(&self, material: &Material) -> Result<GpuMaterial, RenderError> {
        self.checked(|| GpuMaterial {
            normal_map: material.normal_map.map(|image| {
                (self.texture_bind_group("normal map", &normal_map_mips(image)), material.normal_map_space)
            }),
            height_gradient: material.height_map.map(|h| {
                self.texture_bind_group("height gradient", &height_gradient_mips(h.image, h.min, h.max))
            }),
        })
    }

    fn texture_bind_group(&self, label: &str, mips: &[MipLevel]) -> wgpu::BindGroup {
        let texture = self.upload_float_mips(label, mips);
        let sampler = self.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some(label),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.pipelines.texture_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&sampler) },
            ],
        })
    }
}

impl Renderer {
    /// A texture of `format` with one level per entry of `levels` (width, height, bytes), level 0 first.
    pub(crate) fn upload_texture(
        &self,
        label: &str,
        format: wgpu::TextureFormat,
        levels: &[(u32, u32, &[u8])],
    ) -> wgpu::Texture {
        let (width, height, _) = levels[0];
        let texel_bytes = format.block_copy_size(None).expect("an uncompressed colour format");
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: levels.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        for (level, &(width, height, bytes)) in levels.iter().enumerate() {
            self.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: level as u32,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                bytes,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(width * texel_bytes),
                    rows_per_image: Some(height),
                },
                wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            );
        }
        texture
    }

    /// A mip chain of float texels as an `Rgba16Float` texture.
    pub(crate) fn upload_float_mips(&self, label: &str, mips: &[MipLevel]) -> wgpu::Texture {
        let halves: Vec<Vec<u16>> = mips
            .iter()
            .map(|mip| mip.texels.iter().flat_map(|t| t.map(|c| half::f16::from_f32(c).to_bits())).collect())
            .collect();
        let levels: Vec<(u32, u32, &[u8])> =
            mips.iter().zip(&halves).map(|(m, h)| (m.width, m.height, bytemuck::cast_slice(h))).collect();
        self.upload_texture(label, wgpu::TextureFormat::Rgba16Float, &levels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_chunks_hold_whole_triangles_within_the_limit() {
        // wgpu's default 256 MiB limit: 67108864 indices would fit, 67108863 are whole triangles.
        assert_eq!(indices_per_chunk(256 << 20), 67_108_863);
        // A 4M-triangle mesh (12M indices, 48 MB) is one chunk under that limit, four under a 12 MB one.
        assert_eq!(12_000_000usize.div_ceil(indices_per_chunk(256 << 20)), 1);
        assert_eq!(12_000_000usize.div_ceil(indices_per_chunk(12_000_000)), 4);
        assert_eq!(indices_per_chunk(u64::MAX) % 3, 0);
        assert!(indices_per_chunk(u64::MAX) <= u32::MAX as usize);
    }
}
