//! lodbake-render: headless previews of a mesh with wgpu, for eyes (figures) and for image metrics.
//!
//! In: a [`lodbake_mesh::Mesh`] (positions; normals, glTF UVs and tangents as the shading needs), an
//! optional normal map (tangent- or object-space) or height map, and [`RenderOptions`]: one of the seed's
//! five [`Shading`] modes, the image size, MSAA, a [`View`] framed from a bounding box, a light and colours.
//! Or, for [`Shading::Pbr`], a glTF scene as a draw list: [`PbrMesh`] primitives (with TEXCOORD_1 and
//! COLOR_0) and [`PbrMaterial`]s (glTF metallic-roughness with its textures, samplers and
//! KHR_texture_transform), each [`Draw`] with a world transform.
//! Out: an `image::RgbaImage`, sRGB-encoded, with alpha 0 on the background (the foreground mask).
//!
//! It runs on any Vulkan, Metal, DX12 or GL adapter, including Mesa's lavapipe on machines without a GPU
//! (`WGPU_BACKEND=vulkan|gl|...` selects the backend). Reading order: [`Renderer::new`] (device),
//! [`Renderer::upload_mesh`] / [`Renderer::upload_material`] (buffers, textures), [`Renderer::render`]
//! (pipeline, pass, readback); for glTF materials [`Renderer::upload_pbr_materials`] (textures, samplers,
//! one bind group each), [`Renderer::upload_pbr_mesh`] (MikkTSpace tangents where a normal map needs
//! them), [`Renderer::render_scene`] (the draw list). The shaders are under `src/shaders/`, one file per
//! shading mode plus `common.wgsl` (uniforms, Blinn-Phong), whose CPU twin is [`blinn_phong`]; `pbr.wgsl`
//! states the glTF BRDF it evaluates. [`trace_phong`] draws the Phong image without the GPU, by rays through
//! lodbake-bake's BVH, for meshes too large to rasterise quickly in software.

mod camera;
mod device;
mod draw;
mod label;
mod lighting;
mod pbr;
mod pbr_draw;
mod pbr_scene;
mod pbr_upload;
mod pipelines;
mod textures;
mod traced;
mod upload;

pub use camera::{FIELD_OF_VIEW_DEG, View};
pub use device::{RenderError, Renderer};
pub use label::{PANEL_LABEL_HEIGHT, draw_text, label_panels, three_panel_figure};
pub use lighting::{Colours, blinn_phong, linear_to_srgb, linear_to_srgb8, srgb_to_linear};
pub use pbr::{PbrMaterial, PbrMesh, TextureRef};
pub use traced::{SrgbArithmetic, trace_phong};
// The scene crate's types that [`PbrMaterial`] and [`TextureRef`] hold, so that a caller building them
// needs no other import.
pub use lodbake_scene::{AlphaMode, MagFilter, MinFilter, Sampler, TextureTransform, Wrap};
pub use pbr_draw::Draw;
pub use pbr_scene::GpuScene;
pub use pbr_upload::{GpuPbrMaterial, GpuPbrMesh};
pub use textures::{MipLevel, height_gradient_mips, normal_map_mips};
pub use upload::{GpuMaterial, GpuMesh};

use image::DynamicImage;
use lodbake_mesh::Vec3;

/// How surfaces are lit: the seed's five modes, which use Blinn-Phong ([`blinn_phong`]) with
/// [`RenderOptions::colours`], and the glTF materials' own BRDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shading {
    /// One normal per triangle: its geometric normal. Needs positions only.
    Flat,
    /// Lighting at the vertices, colours interpolated. Needs normals (computed if absent).
    Gouraud,
    /// Normals interpolated, lighting per fragment. Needs normals (computed if absent).
    Phong,
    /// The normal read from the material's normal map. Tangent space needs normals, UVs and tangents;
    /// object space needs UVs.
    NormalMap,
    /// The normal perturbed by the material's height map (Blinn 1978). Needs normals and UVs.
    Bump,
    /// glTF 2.0 metallic-roughness (the specification's appendix B) with each draw's [`PbrMaterial`]:
    /// drawn by [`Renderer::render_scene`], not [`Renderer::render`].
    Pbr,
}

/// The frame a normal map's normals are expressed in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NormalMapSpace {
    /// (T, B, N) per `docs/CONVENTIONS.md`: T along +u, B = w * cross(N, T) towards the image's top.
    #[default]
    Tangent,
    /// The object's own axes; no tangents needed.
    Object,
}

/// A height map: pixel values in [0, 1] mapped linearly to signed heights along the normal.
#[derive(Clone, Copy, Debug)]
pub struct HeightMap<'a> {
    /// Grey (or first-channel) image, preferably 16-bit.
    pub image: &'a DynamicImage,
    /// Height of pixel value 0, object units (positive outwards).
    pub min: f32,
    /// Height of pixel value 1, object units.
    pub max: f32,
}

/// The textures a mesh is rendered with. Only the one the shading mode uses needs to be present.
#[derive(Clone, Copy, Debug, Default)]
pub struct Material<'a> {
    /// Normal map, linear data encoded `rgb = n * 0.5 + 0.5`, for [`Shading::NormalMap`].
    pub normal_map: Option<&'a DynamicImage>,
    /// Which frame `normal_map` is in. Default tangent space.
    pub normal_map_space: NormalMapSpace,
    /// Height map for [`Shading::Bump`].
    pub height_map: Option<HeightMap<'a>>,
}

/// What to draw and how.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct RenderOptions {
    pub shading: Shading,
    /// Image width and height in pixels (default 1024 x 1024).
    pub width: u32,
    pub height: u32,
    /// Samples per pixel for antialiasing: 1 (off) or 4 (default; what every adapter supports).
    pub msaa: u32,
    pub view: View,
    /// Direction towards the directional light in CAMERA space (x right, y up, z towards the viewer), so
    /// every orbit view is lit alike. Need not be unit. Default (-0.4, 0.5, 1): from the upper left, in
    /// front. The light is white; in [`Shading::Pbr`] its irradiance is pi, so that a white Lambertian
    /// surface facing it reflects 1, as in the Blinn-Phong modes.
    pub light_dir: Vec3,
    /// Blinn-Phong specular exponent (default 32). Not used by [`Shading::Pbr`].
    pub shininess: f32,
    /// The Blinn-Phong modes' colours; [`Shading::Pbr`] uses only `ambient`, as the radiance of a uniform
    /// environment (lighting `c_diff + F0`, times the material's occlusion).
    pub colours: Colours,
}

impl RenderOptions {
    /// Defaults (1024^2, MSAA 4, Phong, shininess 32) looking at `view`.
    pub fn new(view: View) -> RenderOptions {
        RenderOptions {
            shading: Shading::Phong,
            width: 1024,
            height: 1024,
            msaa: 4,
            view,
            light_dir: Vec3::new(-0.4, 0.5, 1.0),
            shininess: 32.0,
            colours: Colours::default(),
        }
    }

    /// The light direction in world space, unit.
    pub fn world_light_dir(&self) -> Vec3 {
        self.view.camera_to_world_direction(self.light_dir).normalize()
    }
}
