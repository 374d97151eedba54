//! Render pipelines, one per shading mode (and normal-map space) and sample count, compiled on first use.
//! Each mode's WGSL file is appended to `common.wgsl` and declares the vertex attributes it reads at fixed
//! locations: 0 position, 1 normal, 2 uv, 3 tangent, 4 uv1, 5 colour. The PBR pipelines (`pbr.wgsl`)
//! have their own cache, keyed by what a material and a draw's transform change in the fixed-function
//! state: culling, winding, blending.

use crate::{NormalMapSpace, Shading};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// The colour target: lighting is linear, the hardware encodes to sRGB (see `lighting.rs`).
pub(crate) const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A vertex attribute: its shader location, its format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Attribute {
    Position,
    Normal,
    Uv,
    Tangent,
    Uv1,
    Colour,
}

impl Attribute {
    fn format(self) -> wgpu::VertexFormat {
        match self {
            Attribute::Position | Attribute::Normal => wgpu::VertexFormat::Float32x3,
            Attribute::Uv | Attribute::Uv1 => wgpu::VertexFormat::Float32x2,
            Attribute::Tangent | Attribute::Colour => wgpu::VertexFormat::Float32x4,
        }
    }

    fn location(self) -> u32 {
        self as u32
    }
}

/// Which shader, which attributes and whether a texture is bound, for one mode.
pub(crate) struct Program {
    source: &'static str,
    pub(crate) attributes: &'static [Attribute],
    pub(crate) textured: bool,
}

pub(crate) fn program(shading: Shading, space: NormalMapSpace) -> Program {
    use Attribute::*;
    match (shading, space) {
        (Shading::Flat, _) => {
            Program { source: include_str!("shaders/flat.wgsl"), attributes: &[Position], textured: false }
        }
        (Shading::Gouraud, _) => Program {
            source: include_str!("shaders/gouraud.wgsl"),
            attributes: &[Position, Normal],
            textured: false,
        },
        (Shading::Phong, _) => Program {
            source: include_str!("shaders/phong.wgsl"),
            attributes: &[Position, Normal],
            textured: false,
        },
        (Shading::NormalMap, NormalMapSpace::Tangent) => Program {
            source: include_str!("shaders/normal_map_tangent.wgsl"),
            attributes: &[Position, Normal, Uv, Tangent],
            textured: true,
        },
        (Shading::NormalMap, NormalMapSpace::Object) => Program {
            source: include_str!("shaders/normal_map_object.wgsl"),
            attributes: &[Position, Uv],
            textured: true,
        },
        (Shading::Bump, _) => Program {
            source: include_str!("shaders/bump.wgsl"),
            attributes: &[Position, Normal, Uv],
            textured: true,
        },
        // Bound with the PBR layouts (`Pipelines::pbr`), not the single-texture one.
        (Shading::Pbr, _) => Program {
            source: include_str!("shaders/pbr.wgsl"),
            attributes: &[Position, Normal, Uv, Tangent, Uv1, Colour],
            textured: true,
        },
    }
}

/// The fixed-function state a PBR draw needs: one pipeline per combination.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct PbrKey {
    /// Single-sided material: back faces culled.
    pub(crate) cull_back: bool,
    /// The draw's transform mirrors (negative determinant): its front faces wind clockwise.
    pub(crate) mirrored: bool,
    /// Alpha-blended material: blending on, depth writes off.
    pub(crate) blend: bool,
    pub(crate) samples: u32,
}

/// The bindings of `pbr.wgsl`'s group 1: the material uniform, then its five textures, then their samplers.
pub(crate) const PBR_TEXTURES: u32 = 5;

/// Bind group layouts (group 0: the `Frame` uniforms; group 1: a texture and its sampler, or a PBR
/// material; group 2: a PBR draw's transform, at a dynamic offset) and the caches.
pub(crate) struct Pipelines {
    pub(crate) frame_layout: wgpu::BindGroupLayout,
    pub(crate) texture_layout: wgpu::BindGroupLayout,
    pub(crate) material_layout: wgpu::BindGroupLayout,
    pub(crate) draw_layout: wgpu::BindGroupLayout,
    compiled: Mutex<HashMap<(Shading, NormalMapSpace, u32), Arc<wgpu::RenderPipeline>>>,
    pbr: Mutex<HashMap<PbrKey, Arc<wgpu::RenderPipeline>>>,
}

fn uniform_entry(binding: u32, has_dynamic_offset: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset,
            min_binding_size: None,
        },
        count: None,
    }
}

fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

impl Pipelines {
    pub(crate) fn new(device: &wgpu::Device) -> Pipelines {
        let layout = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries })
        };
        let frame_layout = layout("frame", &[uniform_entry(0, false)]);
        let texture_layout = layout("material texture", &[texture_entry(0), sampler_entry(1)]);
        let mut material_entries = vec![uniform_entry(0, false)];
        material_entries.extend((1..=PBR_TEXTURES).map(texture_entry));
        material_entries.extend((1..=PBR_TEXTURES).map(|k| sampler_entry(PBR_TEXTURES + k)));
        let material_layout = layout("pbr material", &material_entries);
        let draw_layout = layout("pbr draw", &[uniform_entry(0, true)]);
        Pipelines {
            frame_layout,
            texture_layout,
            material_layout,
            draw_layout,
            compiled: Mutex::new(HashMap::new()),
            pbr: Mutex::new(HashMap::new()),
        }
    }

    /// The pipeline of `shading` (in `space` for normal maps) at `samples` per pixel.
    pub(crate) fn get(
        &self,
        device: &wgpu::Device,
        shading: Shading,
        space: NormalMapSpace,
        samples: u32,
    ) -> Arc<wgpu::RenderPipeline> {
        let space = if shading == Shading::NormalMap { space } else { NormalMapSpace::default() };
        let mut compiled = self.compiled.lock().expect("no panics while holding the cache");
        compiled
            .entry((shading, space, samples))
            .or_insert_with(|| Arc::new(self.compile(device, shading, space, samples)))
            .clone()
    }

    /// The PBR pipeline for `key`.
    pub(crate) fn pbr(&self, device: &wgpu::Device, key: PbrKey) -> Arc<wgpu::RenderPipeline> {
        let mut compiled = self.pbr.lock().expect("no panics while holding the cache");
        compiled
            .entry(key)
            .or_insert_with(|| {
                let program = program(Shading::Pbr, NormalMapSpace::default());
                let layouts = [&self.frame_layout, &self.material_layout, &self.draw_layout];
                let state = FixedState {
                    cull_mode: key.cull_back.then_some(wgpu::Face::Back),
                    front_face: if key.mirrored { wgpu::FrontFace::Cw } else { wgpu::FrontFace::Ccw },
                    // Straight alpha over what is behind; the target then holds premultiplied colour over
                    // the transparent background, which the readback un-premultiplies like MSAA edges.
                    blend: key.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                    depth_write: !key.blend,
                    samples: key.samples,
                };
                Arc::new(build(device, &format!("{key:?}"), &program, &layouts, state))
            })
            .clone()
    }

    fn compile(
        &self,
        device: &wgpu::Device,
        shading: Shading,
        space: NormalMapSpace,
        samples: u32,
    ) -> wgpu::RenderPipeline {
        let program = program(shading, space);
        let layouts: Vec<&wgpu::BindGroupLayout> = if program.textured {
            vec![&self.frame_layout, &self.texture_layout]
        } else {
            vec![&self.frame_layout]
        };
        let state = FixedState {
            // Open meshes show their back: the shaders light back faces as seen (two-sided).
            cull_mode: None,
            front_face: wgpu::FrontFace::Ccw,
            blend: None,
            depth_write: true,
            samples,
        };
        build(device, &format!("{shading:?}"), &program, &layouts, state)
    }
}

/// What differs between pipelines besides the shader.
struct FixedState {
    cull_mode: Option<wgpu::Face>,
    front_face: wgpu::FrontFace,
    blend: Option<wgpu::BlendState>,
    depth_write: bool,
    samples: u32,
}

/// Compiles `program` (appended to `common.wgsl`) with one vertex buffer per attribute, bound in the order
/// of `program.attributes`.
fn build(
    device: &wgpu::Device,
    label: &str,
    program: &Program,
    layouts: &[&wgpu::BindGroupLayout],
    state: FixedState,
) -> wgpu::RenderPipeline {
    let source = format!("{}\n{}", include_str!("shaders/common.wgsl"), program.source);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let layouts: Vec<Option<&wgpu::BindGroupLayout>> = layouts.iter().map(|&l| Some(l)).collect();
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &layouts,
        immediate_size: 0,
    });
    let attributes: Vec<[wgpu::VertexAttribute; 1]> = program
        .attributes
        .iter()
        .map(|a| [wgpu::VertexAttribute { format: a.format(), offset: 0, shader_location: a.location() }])
        .collect();
    let buffers: Vec<Option<wgpu::VertexBufferLayout>> = attributes
        .iter()
        .map(|a| {
            Some(wgpu::VertexBufferLayout {
                array_stride: a[0].format.size(),
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: a,
            })
        })
        .collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: state.front_face,
            cull_mode: state.cull_mode,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(state.depth_write),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState { count: state.samples, ..Default::default() },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOUR_FORMAT,
                blend: state.blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
