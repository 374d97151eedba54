//! The wgpu device: one adapter and queue per [`Renderer`], reused for every upload and render.

use crate::pipelines::{COLOUR_FORMAT, DEPTH_FORMAT, Pipelines};

/// Why a render could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter found ({0}); install a Vulkan driver, e.g. `apt-get install mesa-vulkan-drivers \
         libvulkan1` for Mesa's lavapipe software renderer, or pick a backend with WGPU_BACKEND=vulkan|gl"
    )]
    NoAdapter(String),
    #[error("cannot open the GPU device of adapter {adapter}: {problem}")]
    Device { adapter: String, problem: String },
    /// The mesh or material lacks what the shading mode needs, or the options are out of range.
    #[error("{0}")]
    BadInput(String),
    /// The adapter rejected the work (out of memory, validation).
    #[error("GPU error: {0}")]
    Gpu(String),
}

/// A headless renderer: a wgpu device and the pipelines compiled so far.
pub struct Renderer {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    pub(crate) adapter_info: wgpu::AdapterInfo,
    pub(crate) pipelines: Pipelines,
    /// MSAA sample counts both render-target formats support on this adapter.
    pub(crate) sample_counts: Vec<u32>,
}

impl Renderer {
    /// Opens the best adapter (a discrete GPU over an integrated one over a software renderer) of the
    /// backends `WGPU_BACKEND` allows (Vulkan, Metal and DX12 by default; `WGPU_BACKEND=gl` for GL), with
    /// the adapter's full buffer and texture size limits so that multi-million-triangle meshes fit.
    pub fn new() -> Result<Renderer, RenderError> {
        let adapter = Renderer::request_adapter(&Renderer::instance(), None)?;
        Renderer::from_adapter(&adapter)
    }

    /// The wgpu instance [`Renderer::new`] uses: the backends `WGPU_BACKEND` allows. A window creates its
    /// surface from it, then opens the renderer with [`Renderer::request_adapter`] and
    /// [`Renderer::from_adapter`].
    pub fn instance() -> wgpu::Instance {
        // Vulkan, Metal or DX12 unless WGPU_BACKEND says otherwise: probing GL as well would only find the
        // same drivers again (and Mesa's EGL complains on stderr when there is no display).
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        descriptor.backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
        wgpu::Instance::new(descriptor)
    }

    /// The best adapter of `instance` (high-performance preference), one that can present to
    /// `compatible_surface` when given.
    pub fn request_adapter(
        instance: &wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<wgpu::Adapter, RenderError> {
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface,
            ..Default::default()
        };
        pollster::block_on(instance.request_adapter(&options))
            .map_err(|e| RenderError::NoAdapter(e.to_string()))
    }

    /// Opens `adapter`'s device with its full buffer and texture size limits.
    pub fn from_adapter(adapter: &wgpu::Adapter) -> Result<Renderer, RenderError> {
        let adapter_info = adapter.get_info();
        let available = adapter.limits();
        let required_limits = wgpu::Limits {
            max_buffer_size: available.max_buffer_size,
            max_texture_dimension_2d: available.max_texture_dimension_2d,
            ..wgpu::Limits::default()
        };
        let device_descriptor =
            wgpu::DeviceDescriptor { label: Some("lodbake-render"), required_limits, ..Default::default() };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&device_descriptor)).map_err(|e| {
                RenderError::Device { adapter: adapter_info.name.clone(), problem: e.to_string() }
            })?;
        let pipelines = Pipelines::new(&device);
        let sample_counts = [1, 2, 4, 8, 16]
            .into_iter()
            .filter(|&n| {
                [COLOUR_FORMAT, DEPTH_FORMAT].iter().all(|&f| {
                    n == 1 || adapter.get_texture_format_features(f).flags.sample_count_supported(n)
                })
            })
            .collect();
        Ok(Renderer { device, queue, adapter_info, pipelines, sample_counts })
    }

    /// The adapter's name and backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    pub fn adapter_name(&self) -> String {
        format!("{} ({:?})", self.adapter_info.name, self.adapter_info.backend)
    }

    /// The device, for a caller that draws its own passes (a window's presentation) with it.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The device's queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Whether the adapter is a software renderer (lavapipe, llvmpipe, WARP).
    pub fn is_software(&self) -> bool {
        self.adapter_info.device_type == wgpu::DeviceType::Cpu
    }

    /// How the adapter converts sRGB, for traced renders that must match its rasterised ones
    /// ([`crate::trace_phong`]): llvmpipe's approximations on lavapipe (its GL and Vulkan drivers name
    /// it), the standard elsewhere.
    pub fn srgb_arithmetic(&self) -> crate::SrgbArithmetic {
        let info = &self.adapter_info;
        if info.name.starts_with("llvmpipe") || info.driver == "llvmpipe" {
            crate::SrgbArithmetic::Llvmpipe
        } else {
            crate::SrgbArithmetic::Exact
        }
    }

    /// Runs `work` with the device's validation and out-of-memory errors turned into [`RenderError::Gpu`]
    /// instead of wgpu's default panic.
    pub(crate) fn checked<T>(&self, work: impl FnOnce() -> T) -> Result<T, RenderError> {
        let out_of_memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = work();
        let validation = pollster::block_on(validation.pop());
        let out_of_memory = pollster::block_on(out_of_memory.pop());
        match validation.or(out_of_memory) {
            // wgpu's message spans several lines (the error and its causes): one line for the user.
            Some(error) => Err(RenderError::Gpu(one_line(&error.to_string()))),
            None => Ok(value),
        }
    }
}

/// `text` with its lines joined by "; ", blank lines and indentation dropped.
fn one_line(text: &str) -> String {
    text.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ")
}

#[cfg(test)]
mod tests {
    #[test]
    fn gpu_errors_become_one_line() {
        let wgpu_style = "Validation Error\n\nCaused by:\n  In Device::create_buffer\n    size 4294967296 > max 268435456\n";
        assert_eq!(
            super::one_line(wgpu_style),
            "Validation Error; Caused by:; In Device::create_buffer; size 4294967296 > max 268435456"
        );
    }
}
