//! Render pipelines, one per shading mode (and normal-map space) and sample count, compiled on first use.
//! Each mode's WGSL file is appended to `common.wgsl` and declares the vertex attributes it reads at fixed
//! locations: 0 position, 1 normal, 2 uv, 3 tangent.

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
}

impl Attribute {
    fn format(self) -> wgpu::VertexFormat {
        match self {
            Attribute::Position | Attribute::Normal => wgpu::VertexFormat::Float32x3,
            Attribute::Uv => wgpu::VertexFormat::Float32x2,
            Attribute::Tangent => wgpu::VertexFormat::Float32x4,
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
    }
}

/// Bind group layouts (group 0: the `Frame` uniforms; group 1: a texture and its sampler) and the cache.
pub(crate) struct Pipelines {
    pub(crate) frame_layout: wgpu::BindGroupLayout,
    pub(crate) texture_layout: wgpu::BindGroupLayout,
    compiled: Mutex<HashMap<(Shading, NormalMapSpace, u32), Arc<wgpu::RenderPipeline>>>,
}

impl Pipelines {
    pub(crate) fn new(device: &wgpu::Device) -> Pipelines {
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        Pipelines { frame_layout, texture_layout, compiled: Mutex::new(HashMap::new()) }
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

    fn compile(
        &self,
        device: &wgpu::Device,
        shading: Shading,
        space: NormalMapSpace,
        samples: u32,
    ) -> wgpu::RenderPipeline {
        let program = program(shading, space);
        let source = format!("{}\n{}", include_str!("shaders/common.wgsl"), program.source);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&format!("{shading:?}")),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layouts: Vec<Option<&wgpu::BindGroupLayout>> = if program.textured {
            vec![Some(&self.frame_layout), Some(&self.texture_layout)]
        } else {
            vec![Some(&self.frame_layout)]
        };
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(&format!("{shading:?}")),
            bind_group_layouts: &layouts,
            immediate_size: 0,
        });
        // One vertex buffer per attribute, bound in the order of `program.attributes`.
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
            label: Some(&format!("{shading:?}")),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                // Open meshes show their back: the shaders light back faces as seen (two-sided).
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState { count: samples, ..Default::default() },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOUR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}
