//! What [`Shading::Pbr`](crate::Shading::Pbr) draws: glTF 2.0 metallic-roughness materials and the
//! primitives that use them, as plain borrowed data, so that the renderer needs no scene or file crate.
//! Field for field these are glTF's `material`, `textureInfo` + `sampler` + `KHR_texture_transform`, and a
//! primitive's attributes; every default is glTF's.

use image::DynamicImage;
use lodbake_mesh::{Mesh, Vec2, Vec3, Vec4};

/// A glTF metallic-roughness material. Colours are linear RGB(A); a texture, when present, multiplies its
/// factor. `PbrMaterial::default()` is glTF's default material (white, fully metallic, fully rough).
#[derive(Clone, Copy, Debug)]
pub struct PbrMaterial<'a> {
    /// `baseColorFactor`: linear RGBA in [0, 1]; alpha is the coverage [`AlphaMode`] reads. Default 1.
    pub base_colour_factor: Vec4,
    /// `baseColorTexture`: sRGB-encoded RGB, linear alpha.
    pub base_colour_texture: Option<TextureRef<'a>>,
    /// `metallicFactor` in [0, 1]: 0 dielectric, 1 metal. Default 1.
    pub metallic_factor: f32,
    /// `roughnessFactor` in [0, 1] (perceptual roughness; the BRDF's alpha is its square): 0 mirror,
    /// 1 fully rough. Default 1.
    pub roughness_factor: f32,
    /// `metallicRoughnessTexture`: linear, blue = metalness, green = roughness (multiplying the factors).
    pub metallic_roughness_texture: Option<TextureRef<'a>>,
    /// `normalTexture`: a tangent-space normal map (linear, rgb = n * 0.5 + 0.5, frame of
    /// shared/CONVENTIONS.md). A mesh without TANGENT gets MikkTSpace tangents at upload.
    pub normal_texture: Option<TextureRef<'a>>,
    /// `normalTexture.scale`: multiplies the map's x and y before renormalising; 0 flattens it. Default 1.
    pub normal_scale: f32,
    /// `occlusionTexture`: linear, red = how much ambient light reaches the point (0 none, 1 all).
    pub occlusion_texture: Option<TextureRef<'a>>,
    /// `occlusionTexture.strength` in [0, 1]: occlusion = 1 + strength * (red - 1); 0 ignores the map.
    /// Default 1.
    pub occlusion_strength: f32,
    /// `emissiveFactor`: linear RGB radiance added to the lit colour, in units of the light's (1 = as
    /// bright as a white Lambertian surface facing the light). Default 0 (no emission).
    pub emissive_factor: Vec3,
    /// `emissiveTexture`: sRGB-encoded RGB, multiplying `emissive_factor`.
    pub emissive_texture: Option<TextureRef<'a>>,
    /// `alphaMode` and `alphaCutoff`. Default opaque.
    pub alpha_mode: AlphaMode,
    /// `doubleSided`: draw back faces too, lit with the normal reversed. Default false: back faces are culled.
    pub double_sided: bool,
}

impl Default for PbrMaterial<'_> {
    fn default() -> Self {
        PbrMaterial {
            base_colour_factor: Vec4::ONE,
            base_colour_texture: None,
            metallic_factor: 1.0,
            roughness_factor: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_factor: Vec3::ZERO,
            emissive_texture: None,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
        }
    }
}

/// How the base colour's alpha (factor x texture x COLOR_0) is used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored: fully opaque.
    #[default]
    Opaque,
    /// Fragments with alpha below the cutoff are discarded, the others are opaque (glTF's default cutoff
    /// is 0.5).
    Mask { cutoff: f32 },
    /// Blended over what is behind with alpha (drawn after the opaque draws, farthest first, without
    /// writing depth).
    Blend,
}

/// A material's use of one texture: glTF's `textureInfo` with its image, sampler and transform.
#[derive(Clone, Copy, Debug)]
pub struct TextureRef<'a> {
    /// The decoded image, row 0 at the top (UV (0, 0) is its top-left corner). Colour textures are read as
    /// sRGB-encoded, the others as linear; 16-bit images are reduced to 8 bits.
    pub image: &'a DynamicImage,
    pub sampler: Sampler,
    /// `texCoord`: which UV set, 0 (TEXCOORD_0, `Mesh::uvs`) or 1 (TEXCOORD_1, [`PbrMesh::uvs1`]).
    /// `KHR_texture_transform.texCoord`, when given, is what goes here.
    pub tex_coord: u32,
    /// `KHR_texture_transform`, if the file has it.
    pub transform: Option<TextureTransform>,
}

/// `KHR_texture_transform`: the UVs are scaled, then rotated, then offset before sampling.
///
/// The matrix is the one of the extension's JSON examples, of Khronos' glTF Sample Viewer, three.js and
/// the TextureTransformTest sample model: `u' = ox + cos(r) sx u + sin(r) sy v`,
/// `v' = oy - sin(r) sx u + cos(r) sy v` (the GLSL listing in the extension's README has the transposed
/// rotation, which would turn its own example the wrong way).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    /// `offset`, in UV units (1 = the texture's width or height). Default 0.
    pub offset: Vec2,
    /// `rotation`, radians, counter-clockwise for the UVs (the image appears turned clockwise). Default 0.
    pub rotation: f32,
    /// `scale` of u and v. Default 1.
    pub scale: Vec2,
}

impl Default for TextureTransform {
    fn default() -> Self {
        TextureTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::ONE }
    }
}

impl TextureTransform {
    /// The transformed UV.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [row0, row1] = self.rows();
        Vec2::new(row0.dot(uv.extend(1.0)), row1.dot(uv.extend(1.0)))
    }

    /// The two rows of the 2x3 affine matrix: `u' = row0 . (u, v, 1)`, `v' = row1 . (u, v, 1)`.
    pub(crate) fn rows(&self) -> [Vec3; 2] {
        let (sin, cos) = self.rotation.sin_cos();
        let (s, o) = (self.scale, self.offset);
        [Vec3::new(cos * s.x, sin * s.y, o.x), Vec3::new(-sin * s.x, cos * s.y, o.y)]
    }
}

/// glTF's `sampler`. Defaults: repeat, linear magnification, trilinear minification.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Sampler {
    /// `wrapS`: along u.
    pub wrap_u: Wrap,
    /// `wrapT`: along v.
    pub wrap_v: Wrap,
    pub mag_filter: MagFilter,
    pub min_filter: MinFilter,
}

/// Texture wrapping outside [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    /// 10497 REPEAT.
    #[default]
    Repeat,
    /// 33648 MIRRORED_REPEAT.
    MirroredRepeat,
    /// 33071 CLAMP_TO_EDGE.
    ClampToEdge,
}

/// Magnification filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MagFilter {
    /// 9728 NEAREST.
    Nearest,
    /// 9729 LINEAR.
    #[default]
    Linear,
}

/// Minification filter: within a mip level, and between levels (`None`: level 0 only).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MinFilter {
    /// 9728 NEAREST.
    Nearest,
    /// 9729 LINEAR.
    Linear,
    /// 9984 NEAREST_MIPMAP_NEAREST.
    NearestMipmapNearest,
    /// 9985 LINEAR_MIPMAP_NEAREST.
    LinearMipmapNearest,
    /// 9986 NEAREST_MIPMAP_LINEAR.
    NearestMipmapLinear,
    /// 9987 LINEAR_MIPMAP_LINEAR.
    #[default]
    LinearMipmapLinear,
}

/// One glTF primitive's vertex data (triangles; its world transform is given per [`crate::Draw`]).
#[derive(Clone, Copy, Debug)]
pub struct PbrMesh<'a> {
    /// POSITION, NORMAL (flat normals are used where absent, as glTF requires), TEXCOORD_0 (`uvs`),
    /// TANGENT, and the indices.
    pub mesh: &'a Mesh,
    /// TEXCOORD_1, one per position, glTF UVs (v down).
    pub uvs1: Option<&'a [Vec2]>,
    /// COLOR_0 as linear RGBA, one per position (RGB sets alpha 1); it multiplies the base colour.
    pub colours: Option<&'a [Vec4]>,
}

impl<'a> PbrMesh<'a> {
    /// A mesh without TEXCOORD_1 and COLOR_0.
    pub fn new(mesh: &'a Mesh) -> PbrMesh<'a> {
        PbrMesh { mesh, uvs1: None, colours: None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texture_transform_follows_the_extensions_example() {
        // KHR_texture_transform's README: offset (0, 1), rotation 90 degrees, scale 0.5 uses "only the lower
        // left quadrant of the source image, rotated clockwise 90 degrees": the UV square's top-left corner
        // reads the image's bottom-left, its top-right the quadrant's top-left (0, 0.5).
        let t = TextureTransform {
            offset: Vec2::new(0.0, 1.0),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::splat(0.5),
        };
        for (uv, expected) in [
            (Vec2::ZERO, Vec2::new(0.0, 1.0)),
            (Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.5)),
            (Vec2::new(1.0, 1.0), Vec2::new(0.5, 0.5)),
            (Vec2::new(0.0, 1.0), Vec2::new(0.5, 1.0)),
        ] {
            assert!(t.apply(uv).abs_diff_eq(expected, 1e-6), "{uv} -> {}", t.apply(uv));
        }
        // The second example flips v: offset (0, 1), scale (1, -1).
        let flip =
            TextureTransform { offset: Vec2::new(0.0, 1.0), rotation: 0.0, scale: Vec2::new(1.0, -1.0) };
        assert!(flip.apply(Vec2::new(0.25, 0.1)).abs_diff_eq(Vec2::new(0.25, 0.9), 1e-6));
        assert_eq!(TextureTransform::default().apply(Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7));
    }
}
