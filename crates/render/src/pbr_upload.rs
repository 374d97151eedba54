//! PBR materials and primitives on the GPU. A material becomes one bind group (its uniform block, five
//! textures, five samplers; absent textures are 1x1 white, which leaves their factor alone); textures and
//! samplers used by several materials of one [`Renderer::upload_pbr_materials`] call are uploaded once.
//! A primitive becomes a [`GpuMesh`] plus TEXCOORD_1 and COLOR_0, with MikkTSpace tangents computed first
//! when its material has a normal map and the mesh no TANGENT (as glTF prescribes).

use crate::device::{RenderError, Renderer};
use crate::pbr::{PbrMaterial, PbrMesh, TextureRef, apply_rows, transform_rows};
use crate::pipelines::PBR_TEXTURES;
use crate::textures::{normal_map_mips, rgba8_mips};
use crate::upload::GpuMesh;
use image::DynamicImage;
use lodbake_mesh::{Aabb, Mesh, Vec2, Vec4};
use lodbake_scene::{AlphaMode, MagFilter, MinFilter, Sampler, Wrap};
use lodbake_tangent::{TangentMode, generate_tangents};
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// A primitive uploaded once and drawn any number of times (with any transform).
pub struct GpuPbrMesh {
    /// Positions, normals, TEXCOORD_0 and TANGENT (zeros and +X where the mesh has none).
    pub(crate) mesh: GpuMesh,
    pub(crate) uvs: wgpu::Buffer,
    pub(crate) tangents: wgpu::Buffer,
    pub(crate) uvs1: wgpu::Buffer,
    pub(crate) colours: wgpu::Buffer,
    /// The mesh has no NORMAL: lit with each triangle's own normal.
    pub(crate) flat_normals: bool,
    /// MikkTSpace tangents were computed here (the material has a normal map, the mesh had no TANGENT).
    pub tangents_generated: bool,
    pub triangle_count: usize,
    /// Of the mesh, before any transform.
    pub bounds: Aabb,
}

/// A material's bind group and what its draws' pipelines depend on.
pub struct GpuPbrMaterial {
    pub(crate) bind_group: wgpu::BindGroup,
    pub(crate) alpha_mode: AlphaMode,
    pub(crate) double_sided: bool,
}

/// `pbr.wgsl`'s `Material` block, field for field.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct MaterialUniforms {
    base_colour: [f32; 4],
    emissive: [f32; 4],
    factors: [f32; 4],
    alpha: [f32; 4],
    /// Per texture: the two rows of its UV transform, the UV set in the first row's w.
    slots: [[f32; 4]; 2 * PBR_TEXTURES as usize],
}

/// How a texture's texels are stored and read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum TexelKind {
    /// Base colour and emissive: sRGB-encoded RGB, decoded by the texture format.
    Colour,
    /// Metallic-roughness and occlusion: linear 8-bit.
    Data,
    /// Normal map: renormalised mips in `Rgba16Float` (see `textures.rs`).
    Normal,
}

/// The five textures in binding order, with how each is read.
fn slots<'m>(material: &PbrMaterial<'m>) -> [(&'static str, Option<TextureRef<'m>>, TexelKind); 5] {
    [
        ("base colour", material.base_colour_texture, TexelKind::Colour),
        ("metallic-roughness", material.metallic_roughness_texture, TexelKind::Data),
        ("normal", material.normal_texture, TexelKind::Normal),
        ("occlusion", material.occlusion_texture, TexelKind::Data),
        ("emissive", material.emissive_texture, TexelKind::Colour),
    ]
}

impl Renderer {
    /// Uploads `materials` (a scene's, in its order), sharing textures that are the same image read the
    /// same way, and samplers that are the same. Images must be at least 1x1 and within the adapter's
    /// texture size; `tex_coord` must be 0 or 1.
    pub fn upload_pbr_materials(
        &self,
        materials: &[PbrMaterial],
    ) -> Result<Vec<GpuPbrMaterial>, RenderError> {
        let max_size = self.device.limits().max_texture_dimension_2d;
        for (index, material) in materials.iter().enumerate() {
            for (name, texture, _) in slots(material) {
                let Some(texture) = texture else { continue };
                let (w, h) = (texture.image.width(), texture.image.height());
                if w == 0 || h == 0 || w > max_size || h > max_size {
                    return Err(RenderError::BadInput(format!(
                        "material {index}: the {name} texture is {w}x{h}, outside 1..={max_size} pixels on this adapter"
                    )));
                }
                if texture.uv_set() > 1 {
                    return Err(RenderError::BadInput(format!(
                        "material {index}: the {name} texture reads TEXCOORD_{}; only 0 and 1 are drawn",
                        texture.uv_set()
                    )));
                }
            }
        }
        self.checked(|| {
            let mut textures: HashMap<(*const DynamicImage, TexelKind), wgpu::TextureView> = HashMap::new();
            let mut samplers: HashMap<Sampler, wgpu::Sampler> = HashMap::new();
            let white = |kind| self.default_texture(kind);
            let defaults = [white(TexelKind::Colour), white(TexelKind::Data), white(TexelKind::Normal)];
            let default_sampler = self.pbr_sampler(Sampler::default());
            materials
                .iter()
                .map(|material| {
                    let mut uniforms = MaterialUniforms::new(material);
                    let mut views = Vec::new();
                    let mut bound_samplers = Vec::new();
                    for (k, (name, texture, kind)) in slots(material).into_iter().enumerate() {
                        let Some(texture) = texture else {
                            views.push(defaults[kind as usize].clone());
                            bound_samplers.push(default_sampler.clone());
                            continue;
                        };
                        let key = (texture.image as *const DynamicImage, kind);
                        let view = textures
                            .entry(key)
                            .or_insert_with(|| self.pbr_texture(name, texture.image, kind));
                        views.push(view.clone());
                        let sampler = samplers
                            .entry(texture.sampler)
                            .or_insert_with(|| self.pbr_sampler(texture.sampler));
                        bound_samplers.push(sampler.clone());
                        let [row0, row1] = transform_rows(&texture.transform.unwrap_or_default());
                        uniforms.slots[2 * k] = row0.extend(texture.uv_set() as f32).to_array();
                        uniforms.slots[2 * k + 1] = row1.extend(0.0).to_array();
                    }
                    let buffer = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("pbr material"),
                        contents: bytemuck::bytes_of(&uniforms),
                        usage: wgpu::BufferUsages::UNIFORM,
                    });
                    let mut entries =
                        vec![wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }];
                    for (k, view) in views.iter().enumerate() {
                        let resource = wgpu::BindingResource::TextureView(view);
                        entries.push(wgpu::BindGroupEntry { binding: 1 + k as u32, resource });
                    }
                    for (k, sampler) in bound_samplers.iter().enumerate() {
                        let resource = wgpu::BindingResource::Sampler(sampler);
                        entries.push(wgpu::BindGroupEntry { binding: 1 + PBR_TEXTURES + k as u32, resource });
                    }
                    let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("pbr material"),
                        layout: &self.pipelines.material_layout,
                        entries: &entries,
                    });
                    GpuPbrMaterial {
                        bind_group,
                        alpha_mode: material.alpha_mode,
                        double_sided: material.double_sided,
                    }
                })
                .collect()
        })
    }

    /// Uploads one primitive drawn with `material` (which says whether tangents are needed and from which
    /// UV set). Attribute arrays must have one entry per position; the UV sets the material's textures
    /// read must be present.
    pub fn upload_pbr_mesh(&self, mesh: &PbrMesh, material: &PbrMaterial) -> Result<GpuPbrMesh, RenderError> {
        let vertices = mesh.mesh.positions.len();
        let lengths = [
            ("NORMAL", mesh.mesh.normals.as_ref().map(Vec::len)),
            ("TEXCOORD_0", mesh.mesh.uvs.as_ref().map(Vec::len)),
            ("TANGENT", mesh.mesh.tangents.as_ref().map(Vec::len)),
            ("TEXCOORD_1", mesh.uvs1.map(<[_]>::len)),
            ("COLOR_0", mesh.colours.map(<[_]>::len)),
        ];
        for (name, len) in lengths {
            if let Some(len) = len.filter(|&len| len != vertices) {
                return Err(RenderError::BadInput(format!(
                    "{name} has {len} entries for {vertices} vertices"
                )));
            }
        }
        for (name, texture, _) in slots(material) {
            if let Some(texture) = texture
                && uv_set(mesh, texture.uv_set()).is_none()
            {
                return Err(RenderError::BadInput(format!(
                    "the {name} texture reads TEXCOORD_{}, which the mesh lacks",
                    texture.uv_set()
                )));
            }
        }
        let flat_normals = mesh.mesh.normals.is_none();
        let tangents_needed = material.normal_texture.filter(|_| mesh.mesh.tangents.is_none());
        let (mut gpu, uvs1, colours) = match tangents_needed {
            None => {
                (self.upload_mesh(mesh.mesh)?, mesh.uvs1.map(<[_]>::to_vec), mesh.colours.map(<[_]>::to_vec))
            }
            Some(normal_texture) => {
                let (with_tangents, source) = mikktspace_tangents(mesh, normal_texture)?;
                let uvs1 = mesh.uvs1.map(|uvs| gather(uvs, &source));
                (self.upload_mesh(&with_tangents)?, uvs1, mesh.colours.map(|c| gather(c, &source)))
            }
        };
        let vertices = gpu.vertex_count;
        let extra = self.checked(|| -> Result<_, RenderError> {
            let uvs = match gpu.uvs.take() {
                Some(uvs) => uvs,
                None => self.vertex_buffer("uvs", bytemuck::cast_slice(&vec![Vec2::ZERO; vertices]))?,
            };
            // Never read: without a normal map the shader uses no tangent frame.
            let tangents = match gpu.tangents.take() {
                Some(tangents) => tangents,
                None => {
                    self.vertex_buffer("tangents", bytemuck::cast_slice(&vec![Vec4::X + Vec4::W; vertices]))?
                }
            };
            let uvs1 = uvs1.unwrap_or_else(|| vec![Vec2::ZERO; vertices]);
            let colours = colours.unwrap_or_else(|| vec![Vec4::ONE; vertices]);
            let uvs1 = self.vertex_buffer("uvs1", bytemuck::cast_slice(&uvs1))?;
            let colours = self.vertex_buffer("colours", bytemuck::cast_slice(&colours))?;
            Ok((uvs, tangents, uvs1, colours))
        })?;
        let (uvs, tangents, uvs1, colours) = extra?;
        Ok(GpuPbrMesh {
            triangle_count: gpu.triangle_count,
            bounds: gpu.bounds,
            mesh: gpu,
            uvs,
            tangents,
            uvs1,
            colours,
            flat_normals,
            tangents_generated: tangents_needed.is_some(),
        })
    }

    /// A 1x1 texture that leaves its factor unchanged: white, or the straight-up normal.
    fn default_texture(&self, kind: TexelKind) -> wgpu::TextureView {
        let texture = match kind {
            TexelKind::Colour => {
                self.upload_texture("white", wgpu::TextureFormat::Rgba8UnormSrgb, &[(1, 1, &[255u8; 4][..])])
            }
            TexelKind::Data => {
                self.upload_texture("white", wgpu::TextureFormat::Rgba8Unorm, &[(1, 1, &[255u8; 4][..])])
            }
            TexelKind::Normal => {
                let flat =
                    DynamicImage::ImageRgb8(image::RgbImage::from_pixel(1, 1, image::Rgb([128, 128, 255])));
                self.upload_float_mips("flat normal", &normal_map_mips(&flat))
            }
        };
        texture.create_view(&Default::default())
    }

    fn pbr_texture(&self, name: &str, image: &DynamicImage, kind: TexelKind) -> wgpu::TextureView {
        let texture = match kind {
            TexelKind::Normal => self.upload_float_mips(name, &normal_map_mips(image)),
            TexelKind::Colour | TexelKind::Data => {
                let srgb = kind == TexelKind::Colour;
                let mips = rgba8_mips(image, srgb);
                let levels: Vec<(u32, u32, &[u8])> =
                    mips.iter().map(|(w, h, b)| (*w, *h, b.as_slice())).collect();
                let format =
                    if srgb { wgpu::TextureFormat::Rgba8UnormSrgb } else { wgpu::TextureFormat::Rgba8Unorm };
                self.upload_texture(name, format, &levels)
            }
        };
        texture.create_view(&Default::default())
    }

    fn pbr_sampler(&self, sampler: Sampler) -> wgpu::Sampler {
        let address = |wrap| match wrap {
            Wrap::Repeat => wgpu::AddressMode::Repeat,
            Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
            Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
        };
        let filter = |linear| if linear { wgpu::FilterMode::Linear } else { wgpu::FilterMode::Nearest };
        // Filters the file leaves open get glTF viewers' usual linear and trilinear.
        let mag_filter = sampler.mag_filter.unwrap_or(MagFilter::Linear);
        let min_filter = sampler.min_filter.unwrap_or(MinFilter::LinearMipmapLinear);
        use MinFilter::*;
        let min_linear = matches!(min_filter, Linear | LinearMipmapNearest | LinearMipmapLinear);
        let mip_linear = matches!(min_filter, NearestMipmapLinear | LinearMipmapLinear);
        // Filters without mipmaps read level 0 only.
        let mipmapped = !matches!(min_filter, Nearest | Linear);
        self.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("pbr sampler"),
            address_mode_u: address(sampler.wrap_s),
            address_mode_v: address(sampler.wrap_t),
            mag_filter: filter(mag_filter == MagFilter::Linear),
            min_filter: filter(min_linear),
            mipmap_filter: if mip_linear {
                wgpu::MipmapFilterMode::Linear
            } else {
                wgpu::MipmapFilterMode::Nearest
            },
            lod_max_clamp: if mipmapped { 32.0 } else { 0.0 },
            ..Default::default()
        })
    }
}

impl MaterialUniforms {
    /// The factors of `material`, every texture slot reading TEXCOORD_0 untransformed.
    fn new(material: &PbrMaterial) -> MaterialUniforms {
        let (mode, cutoff) = match material.alpha_mode {
            AlphaMode::Opaque => (0.0, 0.0),
            AlphaMode::Mask => (1.0, material.alpha_cutoff),
            AlphaMode::Blend => (2.0, 0.0),
        };
        let identity = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]];
        MaterialUniforms {
            base_colour: material.base_colour_factor.to_array(),
            emissive: material.emissive_factor.extend(0.0).to_array(),
            factors: [
                material.metallic_factor,
                material.roughness_factor,
                material.normal_scale,
                material.occlusion_strength,
            ],
            alpha: [mode, cutoff, if material.normal_texture.is_some() { 1.0 } else { 0.0 }, 0.0],
            slots: std::array::from_fn(|k| identity[k % 2]),
        }
    }
}

/// UV set 0 or 1 of `mesh`, if it has it.
fn uv_set<'a>(mesh: &PbrMesh<'a>, set: u32) -> Option<&'a [Vec2]> {
    match set {
        0 => mesh.mesh.uvs.as_deref(),
        1 => mesh.uvs1,
        _ => None,
    }
}

/// `mesh` with MikkTSpace tangents following the normal texture's UVs (its set, its transform: T must
/// point along the u the map is sampled with), TEXCOORD_0 restored, and for each output vertex the input
/// vertex it copies (MikkTSpace splits vertices whose corners need different frames).
fn mikktspace_tangents(mesh: &PbrMesh, normal_texture: TextureRef) -> Result<(Mesh, Vec<u32>), RenderError> {
    let source_uvs = uv_set(mesh, normal_texture.uv_set()).expect("checked by the caller");
    // The shader's rounding of the transform, so that T follows the u it samples with.
    let rows = transform_rows(&normal_texture.transform.unwrap_or_default());
    let mut with_tangents = Mesh {
        uvs: Some(source_uvs.iter().map(|&uv| apply_rows(rows, uv)).collect()),
        tangents: None,
        ..mesh.mesh.clone()
    };
    generate_tangents(&mut with_tangents, TangentMode::MikkTSpace)
        .map_err(|e| RenderError::BadInput(format!("tangents for the normal map: {e}")))?;
    let before = mesh.mesh.positions.len();
    let mut source: Vec<u32> = (0..with_tangents.positions.len() as u32).collect();
    for (&output, &input) in with_tangents.indices.iter().zip(&mesh.mesh.indices) {
        if output as usize >= before {
            source[output as usize] = input;
        }
    }
    with_tangents.uvs = mesh.mesh.uvs.as_ref().map(|uvs| gather(uvs, &source));
    Ok((with_tangents, source))
}

/// `values[source[k]]` for every k: an attribute of the input vertices for the output ones.
fn gather<T: Copy>(values: &[T], source: &[u32]) -> Vec<T> {
    source.iter().map(|&s| values[s as usize]).collect()
}
