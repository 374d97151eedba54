//! Material baking: what the high surface looks like where a bake ray meets it.
//!
//! The baker finds, for every sample of every covered texel, a point of the high surface (a triangle and
//! barycentrics). What the high *material* is there (base colour, metallic, roughness, occlusion,
//! emissive, and the shading normal its own normal map gives) is asked of a [`HighMaterial`], which the
//! caller implements over whatever holds the high asset's textures: the bake crate knows no file format
//! and no texture layout, and a test can answer with an analytic pattern.
//!
//! Samples are averaged per texel in linear space, dilated like the normal map and encoded as glTF
//! expects them: base colour and emissive sRGB, metallic-roughness and occlusion linear, packed as
//! glTF's ORM convention allows (R occlusion, G roughness, B metallic) so that one image serves both
//! `occlusionTexture` and `metallicRoughnessTexture`.

use glam::{Vec3, Vec4};

/// Where a bake ray met the high surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HighHit {
    /// The high triangle hit: its index in the high mesh's `indices` / 3, as the caller numbered it.
    pub triangle: u32,
    /// Weights of the triangle's corners 0, 1 and 2 at the hit (they sum to 1): interpolate the high
    /// vertex attributes (UVs, colours, tangents) with them.
    pub barycentrics: Vec3,
    /// The hit point, object units.
    pub position: Vec3,
    /// The interpolated high vertex normal at the hit, unit, outwards.
    pub normal: Vec3,
}

/// The high material at one hit. Linear values (sRGB textures decoded), glTF's meaning for each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialSample {
    /// Linear RGB and alpha in [0, 1]: base colour factor x texture x COLOR_0.
    pub base_color: Vec4,
    /// [0, 1]: factor x the texture's blue channel.
    pub metallic: f32,
    /// [0, 1], perceptual roughness: factor x the texture's green channel.
    pub roughness: f32,
    /// [0, 1], 1 = unoccluded: `1 + strength * (texture red - 1)`; 1 when the material has none.
    pub occlusion: f32,
    /// Linear RGB radiance factor x texture, may exceed 1 before encoding (clamped there).
    pub emissive: Vec3,
    /// The shading normal in object space (the high's tangent frame at the hit times its normal map's
    /// normal, see [`perturbed_normal`]), or `None` when the material has no normal map and the
    /// interpolated vertex normal is the shading normal.
    pub normal: Option<Vec3>,
}

impl Default for MaterialSample {
    /// glTF's default material: white, fully metallic and rough, no occlusion, no emission.
    fn default() -> MaterialSample {
        MaterialSample {
            base_color: Vec4::ONE,
            metallic: 1.0,
            roughness: 1.0,
            occlusion: 1.0,
            emissive: Vec3::ZERO,
            normal: None,
        }
    }
}

/// The high asset's material, looked up at bake hits. Called from every bake thread at once.
pub trait HighMaterial: Sync {
    fn sample(&self, hit: &HighHit) -> MaterialSample;
}

/// The object-space shading normal given by a tangent-space normal-map value at a surface point.
///
/// `normal` is the interpolated vertex normal (unit), `tangent` the interpolated TANGENT (xyz along +u,
/// w the handedness: B = w * cross(N, T), docs/CONVENTIONS.md), `map` the decoded map normal
/// (rgb * 2 - 1) and `scale` glTF's `normalTexture.scale` (x and y of `map` multiplied by it). The
/// tangent is orthogonalised against the normal first, as MikkTSpace-decoding renderers do.
pub fn perturbed_normal(normal: Vec3, tangent: Vec4, map: Vec3, scale: f32) -> Vec3 {
    let t = tangent.truncate();
    let t = (t - normal * normal.dot(t)).try_normalize().unwrap_or_else(|| normal.any_orthonormal_vector());
    let handedness = if tangent.w < 0.0 { -1.0 } else { 1.0 };
    let b = handedness * normal.cross(t);
    let m = Vec3::new(map.x * scale, map.y * scale, map.z);
    (t * m.x + b * m.y + normal * m.z).try_normalize().unwrap_or(normal)
}

/// A texel's material samples summed; [`MaterialSum::mean`] gives the texel's value.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MaterialSum {
    base_color: Vec4,
    /// (occlusion, roughness, metallic): the ORM channels.
    orm: Vec3,
    emissive: Vec3,
    count: u32,
}

/// One texel's material, averaged: what the encoders write.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TexelMaterial {
    pub base_color: Vec4,
    pub orm: Vec3,
    pub emissive: Vec3,
}

impl Default for TexelMaterial {
    fn default() -> TexelMaterial {
        let d = MaterialSample::default();
        TexelMaterial {
            base_color: d.base_color,
            orm: Vec3::new(d.occlusion, d.roughness, d.metallic),
            emissive: d.emissive,
        }
    }
}

impl MaterialSum {
    /// Adds one sample; `ambient` is the hit's ambient occlusion (1 when not baked), multiplied into the
    /// material's own occlusion.
    pub(crate) fn add(&mut self, sample: &MaterialSample, ambient: f32) {
        self.base_color += sample.base_color.clamp(Vec4::ZERO, Vec4::ONE);
        self.orm += Vec3::new(sample.occlusion * ambient, sample.roughness, sample.metallic)
            .clamp(Vec3::ZERO, Vec3::ONE);
        self.emissive += sample.emissive.max(Vec3::ZERO);
        self.count += 1;
    }

    /// The mean of the samples added; the default material when none was (every ray missed).
    pub(crate) fn mean(&self) -> TexelMaterial {
        if self.count == 0 {
            return TexelMaterial::default();
        }
        let n = self.count as f32;
        TexelMaterial { base_color: self.base_color / n, orm: self.orm / n, emissive: self.emissive / n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perturbed_normal_follows_the_frame_and_its_handedness() {
        let map = Vec3::new(0.6, 0.0, 0.8);
        let n = perturbed_normal(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, 1.0), map, 1.0);
        assert!((n - map).length() < 1e-6);
        // Tilted along +v in the map: B = w * cross(N, T) = +Y for w = 1, -Y for w = -1.
        let along_v = Vec3::new(0.0, 0.6, 0.8);
        assert!(
            (perturbed_normal(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, 1.0), along_v, 1.0).y - 0.6).abs() < 1e-6
        );
        assert!(
            (perturbed_normal(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, -1.0), along_v, 1.0).y + 0.6).abs() < 1e-6
        );
        // Scale 0 flattens the map.
        assert!((perturbed_normal(Vec3::Z, Vec4::X, map, 0.0) - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn sums_average_and_fold_ambient_occlusion_into_red() {
        let mut sum = MaterialSum::default();
        assert_eq!(sum.mean(), TexelMaterial::default());
        let red = MaterialSample { base_color: Vec4::new(1.0, 0.0, 0.0, 1.0), ..MaterialSample::default() };
        let blue = MaterialSample {
            base_color: Vec4::new(0.0, 0.0, 1.0, 1.0),
            occlusion: 0.5,
            roughness: 0.0,
            ..MaterialSample::default()
        };
        sum.add(&red, 1.0);
        sum.add(&blue, 0.5);
        let mean = sum.mean();
        assert_eq!(mean.base_color, Vec4::new(0.5, 0.0, 0.5, 1.0));
        assert_eq!(mean.orm, Vec3::new((1.0 + 0.25) / 2.0, 0.5, 1.0));
    }
}
