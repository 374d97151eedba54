//! One frame: uniforms, the multisampled colour and depth targets, the draw calls, the resolve, and the
//! readback into an `RgbaImage` (rows padded to `COPY_BYTES_PER_ROW_ALIGNMENT` on the GPU side).

use crate::device::{RenderError, Renderer};
use crate::lighting::{linear_to_srgb, srgb_to_linear};
use crate::pipelines::{Attribute, COLOUR_FORMAT, DEPTH_FORMAT, program};
use crate::upload::{GpuMaterial, GpuMesh};
use crate::{Material, RenderOptions, Shading};
use image::RgbaImage;
use lodbake_mesh::MeshRef;
use wgpu::util::DeviceExt;

/// The `Frame` uniform block of `common.wgsl`, field for field.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniforms {
    view_projection: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    albedo: [f32; 4],
    ambient: [f32; 4],
    specular: [f32; 4],
}

impl Renderer {
    /// Uploads `mesh` and `material`, renders one image. To render a mesh several times (views, modes),
    /// upload it once with [`Renderer::upload_mesh`] and call [`Renderer::render`].
    pub fn render_mesh<'a>(
        &self,
        mesh: impl Into<MeshRef<'a>>,
        material: &Material,
        options: &RenderOptions,
    ) -> Result<RgbaImage, RenderError> {
        let gpu_mesh = self.upload_mesh(mesh)?;
        let gpu_material = self.upload_material(material)?;
        self.render(&gpu_mesh, &gpu_material, options)
    }

    /// Renders `mesh` with `material` as `options` say. The image is sRGB-encoded; background pixels are
    /// (0, 0, 0, 0), silhouette pixels partly covered by MSAA samples have fractional alpha and straight
    /// (not premultiplied) colour, as PNG expects.
    pub fn render(
        &self,
        mesh: &GpuMesh,
        material: &GpuMaterial,
        options: &RenderOptions,
    ) -> Result<RgbaImage, RenderError> {
        self.check_target(options)?;
        if options.shading == Shading::Pbr {
            return Err(RenderError::BadInput(
                "PBR shading draws glTF materials: upload them with Renderer::upload_pbr_materials and \
                 draw with Renderer::render_scene"
                    .into(),
            ));
        }
        let space = material.normal_map.as_ref().map(|(_, space)| *space).unwrap_or_default();
        let program = program(options.shading, space);
        let texture =
            match options.shading {
                Shading::NormalMap => {
                    Some(material.normal_map.as_ref().map(|(group, _)| group).ok_or_else(|| {
                        RenderError::BadInput("normal-map shading needs a normal map".into())
                    })?)
                }
                Shading::Bump => Some(
                    material
                        .height_gradient
                        .as_ref()
                        .ok_or_else(|| RenderError::BadInput("bump shading needs a height map".into()))?,
                ),
                _ => None,
            };
        let mut vertex_buffers = Vec::new();
        for attribute in program.attributes {
            let buffer = match attribute {
                Attribute::Position => Some(&mesh.positions),
                Attribute::Normal => Some(&mesh.normals),
                Attribute::Uv => mesh.uvs.as_ref(),
                Attribute::Tangent => mesh.tangents.as_ref(),
                Attribute::Uv1 | Attribute::Colour => None,
            };
            vertex_buffers.push(buffer.ok_or_else(|| {
                RenderError::BadInput(format!(
                    "{:?} shading ({space:?} space) needs {attribute:?} vertex attributes, which the mesh lacks",
                    options.shading
                ))
            })?);
        }
        let pipeline =
            self.checked(|| self.pipelines.get(&self.device, options.shading, space, options.msaa))?;
        self.draw_frame(options, |pass| {
            pass.set_pipeline(&pipeline);
            if let Some(texture) = texture {
                pass.set_bind_group(1, texture, &[]);
            }
            for (slot, buffer) in vertex_buffers.iter().enumerate() {
                pass.set_vertex_buffer(slot as u32, buffer.slice(..));
            }
            mesh.draw_indexed(pass);
        })
    }

    /// The image size and sample count are ones this adapter renders.
    pub(crate) fn check_target(&self, options: &RenderOptions) -> Result<(), RenderError> {
        let (width, height) = (options.width, options.height);
        let max_size = self.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max_size || height > max_size {
            return Err(RenderError::BadInput(format!(
                "image size {width}x{height} is outside 1..={max_size} pixels on this adapter"
            )));
        }
        // The readback buffer too, before anything is created: wgpu would fail later with a multi-line
        // validation error.
        let (readback, max_buffer) =
            (padded_bytes_per_row(width) as u64 * height as u64, self.device.limits().max_buffer_size);
        if readback > max_buffer {
            return Err(RenderError::BadInput(format!(
                "image size {width}x{height} needs a {readback}-byte readback buffer, over this adapter's \
                 limit of {max_buffer} bytes (max_buffer_size)"
            )));
        }
        let samples = options.msaa;
        let supported = &self.sample_counts;
        if !supported.contains(&samples) {
            return Err(RenderError::BadInput(format!(
                "MSAA {samples} is not supported here (supported: {supported:?})"
            )));
        }
        Ok(())
    }

    /// One frame as `options` say: the targets, a render pass with the frame uniforms bound at group 0 in
    /// which `record` sets pipelines and draws, the resolve and the readback.
    pub(crate) fn draw_frame(
        &self,
        options: &RenderOptions,
        record: impl FnOnce(&mut wgpu::RenderPass<'_>),
    ) -> Result<RgbaImage, RenderError> {
        let (width, height, samples) = (options.width, options.height, options.msaa);
        self.checked(|| {
            let frame = self.frame_bind_group(options);
            let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
            let target = |label: &str, format, sample_count, usage| {
                self.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size,
                    mip_level_count: 1,
                    sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
            };
            let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
            // Without MSAA the colour target is the resolved image itself.
            let resolved = target("resolved", COLOUR_FORMAT, 1, attachment | wgpu::TextureUsages::COPY_SRC);
            let multisampled =
                (samples > 1).then(|| target("multisampled", COLOUR_FORMAT, samples, attachment));
            let depth = target("depth", DEPTH_FORMAT, samples, attachment);
            let resolved_view = resolved.create_view(&Default::default());
            let multisampled_view = multisampled.as_ref().map(|t| t.create_view(&Default::default()));
            let depth_view = depth.create_view(&Default::default());

            let mut encoder = self.device.create_command_encoder(&Default::default());
            {
                let (view, resolve_target) = match &multisampled_view {
                    Some(ms) => (ms, Some(&resolved_view)),
                    None => (&resolved_view, None),
                };
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("shade"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            // The samples are not needed after the resolve; without MSAA this target is
                            // the image itself and must be kept.
                            store: if resolve_target.is_some() {
                                wgpu::StoreOp::Discard
                            } else {
                                wgpu::StoreOp::Store
                            },
                        },
                    })],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &depth_view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_bind_group(0, &frame, &[]);
                record(&mut pass);
            }
            let readback = self.copy_to_buffer(&mut encoder, &resolved, width, height);
            self.queue.submit([encoder.finish()]);
            readback
        })
        .and_then(|readback| self.read_image(&readback, width, height))
    }

    fn frame_bind_group(&self, options: &RenderOptions) -> wgpu::BindGroup {
        let c = &options.colours;
        let uniforms = FrameUniforms {
            view_projection: options.view.view_projection(options.width, options.height).to_cols_array_2d(),
            eye: options.view.eye.extend(1.0).to_array(),
            light: options.world_light_dir().extend(0.0).to_array(),
            albedo: c.albedo.extend(1.0).to_array(),
            ambient: c.ambient.extend(1.0).to_array(),
            specular: c.specular.extend(options.shininess).to_array(),
        };
        let buffer = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame"),
            contents: bytemuck::bytes_of(&uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &self.pipelines.frame_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
        })
    }

    /// Copies an RGBA8 or BGRA8 image into a mappable buffer whose rows are padded to wgpu's alignment.
    fn copy_to_buffer(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        image: &wgpu::Texture,
        width: u32,
        height: u32,
    ) -> wgpu::Buffer {
        let padded_row = padded_bytes_per_row(width);
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            image.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        buffer
    }

    /// Waits for the GPU, strips the row padding and un-premultiplies silhouette pixels.
    fn read_image(&self, buffer: &wgpu::Buffer, width: u32, height: u32) -> Result<RgbaImage, RenderError> {
        let mut image = self.read_rows(buffer, width, height)?;
        for pixel in image.pixels_mut() {
            unpremultiply(&mut pixel.0);
        }
        Ok(image)
    }

    /// The pixels of an 8-bit RGBA or BGRA `texture` made with `COPY_SRC` usage, as RGBA and as
    /// stored (no colour conversion): a window surface's image, for screenshots of what it shows.
    pub fn read_texture(&self, texture: &wgpu::Texture) -> Result<RgbaImage, RenderError> {
        use wgpu::TextureFormat as F;
        let bgra = match texture.format() {
            F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
            F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
            other => return Err(RenderError::Gpu(format!("cannot read a {other:?} texture back"))),
        };
        let size = texture.size();
        let mut encoder = self.device.create_command_encoder(&Default::default());
        let buffer = self.copy_to_buffer(&mut encoder, texture, size.width, size.height);
        self.queue.submit([encoder.finish()]);
        let mut image = self.read_rows(&buffer, size.width, size.height)?;
        if bgra {
            for pixel in image.pixels_mut() {
                pixel.0.swap(0, 2);
            }
        }
        Ok(image)
    }

    /// Waits for the GPU and strips the row padding of a buffer that `copy_to_buffer` filled.
    fn read_rows(&self, buffer: &wgpu::Buffer, width: u32, height: u32) -> Result<RgbaImage, RenderError> {
        let (sender, receiver) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            let _ = sender.send(result);
        });
        self.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Gpu(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| RenderError::Gpu(e.to_string()))?
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        let padded_row = padded_bytes_per_row(width) as usize;
        let row = width as usize * 4;
        let mut pixels = Vec::with_capacity(row * height as usize);
        {
            let mapped = buffer.get_mapped_range(..).map_err(|e| RenderError::Gpu(e.to_string()))?;
            for padded in mapped.chunks_exact(padded_row) {
                pixels.extend_from_slice(&padded[..row]);
            }
        }
        buffer.unmap();
        Ok(RgbaImage::from_raw(width, height, pixels).expect("width * height * 4 bytes"))
    }
}

/// Bytes per row of an RGBA8 image of `width` pixels, rounded up to `COPY_BYTES_PER_ROW_ALIGNMENT` (256).
fn padded_bytes_per_row(width: u32) -> u32 {
    (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// The resolve averaged covered samples with the transparent-black background in linear light, which is a
/// premultiplied colour: divide it by the coverage (alpha), in linear, to get the surface's own colour.
pub(crate) fn unpremultiply(pixel: &mut [u8]) {
    let alpha = pixel[3];
    if alpha == 0 || alpha == 255 {
        return;
    }
    let a = alpha as f32 / 255.0;
    for c in &mut pixel[..3] {
        let linear = srgb_to_linear(*c as f32 / 255.0) / a;
        *c = (linear_to_srgb(linear) * 255.0).round() as u8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_256_bytes() {
        assert_eq!(padded_bytes_per_row(64), 256);
        assert_eq!(padded_bytes_per_row(65), 512);
        assert_eq!(padded_bytes_per_row(100), 512);
        assert_eq!(padded_bytes_per_row(1024), 4096);
    }

    #[test]
    fn half_covered_pixel_gets_its_surface_colour_back() {
        // Linear 0.5 grey at half coverage resolves to linear 0.25 = sRGB 137; alpha 128.
        let mut pixel = [137, 137, 137, 128];
        unpremultiply(&mut pixel);
        assert!(pixel[..3].iter().all(|&c| (c as i32 - 188).abs() <= 1), "{pixel:?}");
        let mut opaque = [10, 20, 30, 255];
        unpremultiply(&mut opaque);
        assert_eq!(opaque, [10, 20, 30, 255]);
    }
}
