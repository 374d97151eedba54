//! What [`Shading::Pbr`](crate::Shading::Pbr) draws: glTF 2.0 metallic-roughness materials and the
//! primitives that use them, as plain borrowed data: textures are images by reference rather than a
//! [`lodbake_scene::Scene`]'s indices, so that a caller without a whole scene (a mesh and its baked maps)
//! can draw too. Field for field these are glTF's `material`, `textureInfo`, and a primitive's attributes;
//! every default is glTF's. Samplers, `KHR_texture_transform` and the alpha mode are the scene crate's
//! own types.

use image::DynamicImage;
use lodbake_mesh::{Mesh, Vec2, Vec3, Vec4};
use lodbake_scene::{AlphaMode, Material, Sampler, TextureTransform};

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
    /// `alphaMode`: how the base colour's alpha (factor x texture x COLOR_0) is used. Default opaque.
    /// Blended draws go after the opaque ones, farthest first, without writing depth.
    pub alpha_mode: AlphaMode,
    /// `alphaCutoff`, with [`AlphaMode::Mask`]: fragments with alpha below it are discarded, the others
    /// are opaque. Default 0.5.
    pub alpha_cutoff: f32,
    /// `doubleSided`: draw back faces too, lit with the normal reversed. Default false: back faces are culled.
    pub double_sided: bool,
}

impl Default for PbrMaterial<'_> {
    /// The scene crate's default [`Material`], which is glTF's.
    fn default() -> Self {
        PbrMaterial::untextured(&Material::default())
    }
}

impl PbrMaterial<'_> {
    /// `material`'s factors, alpha mode and sidedness, without textures: a scene holds those by index,
    /// for the caller to resolve.
    pub(crate) fn untextured(material: &Material) -> Self {
        PbrMaterial {
            base_colour_factor: material.base_color_factor,
            base_colour_texture: None,
            metallic_factor: material.metallic_factor,
            roughness_factor: material.roughness_factor,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: material.normal_scale,
            occlusion_texture: None,
            occlusion_strength: material.occlusion_strength,
            emissive_factor: material.emissive_factor,
            emissive_texture: None,
            alpha_mode: material.alpha_mode,
            alpha_cutoff: material.alpha_cutoff,
            double_sided: material.double_sided,
        }
    }
}

/// A material's use of one texture: glTF's `textureInfo` with its image (resolved from the scene's
/// texture and image indices, which [`lodbake_scene::TextureRef`] holds instead), sampler and transform.
#[derive(Clone, Copy, Debug)]
pub struct TextureRef<'a> {
    /// The decoded image, row 0 at the top (UV (0, 0) is its top-left corner). Colour textures are read as
    /// sRGB-encoded, the others as linear; 16-bit images are reduced to 8 bits.
    pub image: &'a DynamicImage,
    /// Filters the sampler leaves open are read as glTF viewers usually do: linear magnification,
    /// trilinear minification.
    pub sampler: Sampler,
    /// `texCoord`: which UV set, 0 (TEXCOORD_0, `Mesh::uvs`) or 1 (TEXCOORD_1, [`PbrMesh::uvs1`]);
    /// the transform's `tex_coord` overrides it (see [`TextureRef::uv_set`]).
    pub tex_coord: u32,
    /// `KHR_texture_transform`, if the file has it.
    pub transform: Option<TextureTransform>,
}

impl TextureRef<'_> {
    /// The UV set read: `KHR_texture_transform.texCoord` when given, else `texCoord`.
    pub fn uv_set(&self) -> u32 {
        self.transform.and_then(|t| t.tex_coord).unwrap_or(self.tex_coord)
    }
}

/// The two rows of `transform`'s 2x3 affine matrix, `u' = row0 . (u, v, 1)`, `v' = row1 . (u, v, 1)`:
/// what the shader multiplies the UVs by.
///
/// The matrix is the one of the extension's JSON examples, of Khronos' glTF Sample Viewer, three.js and
/// the TextureTransformTest sample model: `u' = ox + cos(r) sx u + sin(r) sy v`,
/// `v' = oy - sin(r) sx u + cos(r) sy v` (the GLSL listing in the extension's README has the transposed
/// rotation, which would turn its own example the wrong way). It is [`TextureTransform::apply`]'s, with
/// the products grouped as the GPU groups them.
pub(crate) fn transform_rows(transform: &TextureTransform) -> [Vec3; 2] {
    let (sin, cos) = transform.rotation.sin_cos();
    let (s, o) = (transform.scale, transform.offset);
    [Vec3::new(cos * s.x, sin * s.y, o.x), Vec3::new(-sin * s.x, cos * s.y, o.y)]
}

/// The UV that `rows` ([`transform_rows`]) make of `uv`, rounded as on the GPU.
pub(crate) fn apply_rows([row0, row1]: [Vec3; 2], uv: Vec2) -> Vec2 {
    Vec2::new(row0.dot(uv.extend(1.0)), row1.dot(uv.extend(1.0)))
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
    fn texture_transform_rows_follow_the_extensions_example() {
        // KHR_texture_transform's README: offset (0, 1), rotation 90 degrees, scale 0.5 uses "only the lower
        // left quadrant of the source image, rotated clockwise 90 degrees": the UV square's top-left corner
        // reads the image's bottom-left, its top-right the quadrant's top-left (0, 0.5).
        let t = TextureTransform {
            offset: Vec2::new(0.0, 1.0),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::splat(0.5),
            tex_coord: None,
        };
        let gpu = |t: &TextureTransform, uv| apply_rows(transform_rows(t), uv);
        for (uv, expected) in [
            (Vec2::ZERO, Vec2::new(0.0, 1.0)),
            (Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.5)),
            (Vec2::new(1.0, 1.0), Vec2::new(0.5, 0.5)),
            (Vec2::new(0.0, 1.0), Vec2::new(0.5, 1.0)),
        ] {
            assert!(gpu(&t, uv).abs_diff_eq(expected, 1e-6), "{uv} -> {}", gpu(&t, uv));
            // The CPU reading of the same transform (texture lookups, the baker) agrees.
            assert!(t.apply(uv).abs_diff_eq(expected, 1e-6), "{uv} -> {}", t.apply(uv));
        }
        // The second example flips v: offset (0, 1), scale (1, -1).
        let flip = TextureTransform {
            offset: Vec2::new(0.0, 1.0),
            scale: Vec2::new(1.0, -1.0),
            ..TextureTransform::default()
        };
        assert!(gpu(&flip, Vec2::new(0.25, 0.1)).abs_diff_eq(Vec2::new(0.25, 0.9), 1e-6));
        assert_eq!(gpu(&TextureTransform::default(), Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7));
    }
}
