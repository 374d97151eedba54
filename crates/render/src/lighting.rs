//! The lighting model every shading mode shares (Blinn-Phong), its colours, and the sRGB transfer
//! function of the output: the CPU twin of `shaders/common.wgsl`, which tests use as ground truth.
//!
//! Colour pipeline: lighting is computed in linear RGB; the render target is `Rgba8UnormSrgb`, so the
//! hardware encodes to sRGB on write and MSAA resolves average in linear. The PNGs are therefore display
//! ready (what FLIP and SSIM expect) and a CPU reference is `linear_to_srgb(blinn_phong(...))`.

use lodbake_mesh::Vec3;

/// Surface and light colours, linear RGB in [0, 1]. The light is white with intensity 1.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Colours {
    /// Diffuse reflectance (albedo). Default 0.5 grey (sRGB 188 where fully lit, so that the object
    /// stands out from a white page).
    pub albedo: Vec3,
    /// Ambient light as a fraction of the albedo, so unlit sides still show their shape. Default 0.15.
    pub ambient: Vec3,
    /// Specular reflectance of the highlight. Default 0.3 grey.
    pub specular: Vec3,
}

impl Default for Colours {
    fn default() -> Colours {
        Colours { albedo: Vec3::splat(0.5), ambient: Vec3::splat(0.15), specular: Vec3::splat(0.3) }
    }
}

/// Blinn-Phong with unit vectors `n` (surface normal), `l` (towards the light), `v` (towards the eye):
/// `ambient * albedo + albedo * max(n.l, 0) + specular * max(n.h, 0)^shininess` with `h = normalize(l + v)`;
/// the highlight is dropped where `n.l <= 0` (no highlight on the unlit side). Linear RGB, not clamped
/// (the render target clamps to [0, 1]).
pub fn blinn_phong(n: Vec3, l: Vec3, v: Vec3, colours: &Colours, shininess: f32) -> Vec3 {
    let diffuse = n.dot(l).max(0.0);
    let specular = if diffuse > 0.0 { n.dot((l + v).normalize()).max(0.0).powf(shininess) } else { 0.0 };
    colours.ambient * colours.albedo + colours.albedo * diffuse + colours.specular * specular
}

/// The sRGB encoding of one linear channel in [0, 1] (IEC 61966-2-1), as the `*Srgb` target applies it.
pub fn linear_to_srgb(linear: f32) -> f32 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// The inverse of [`linear_to_srgb`].
pub fn srgb_to_linear(encoded: f32) -> f32 {
    let c = encoded.clamp(0.0, 1.0);
    if c <= 0.040_45 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// A linear colour as the 8-bit sRGB pixel values the renderer writes.
pub fn linear_to_srgb8(linear: Vec3) -> [u8; 3] {
    linear.to_array().map(|c| (linear_to_srgb(c) * 255.0).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_and_hits_known_values() {
        for i in 0..=255 {
            let e = i as f32 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(e)) - e).abs() < 1e-5);
        }
        // Linear 0.5 is sRGB 188/255 (0.7354); linear 0.2140 is sRGB 0.5.
        assert_eq!(linear_to_srgb8(Vec3::splat(0.5)), [188; 3]);
        assert!((srgb_to_linear(0.5) - 0.2140).abs() < 1e-4);
    }

    #[test]
    fn blinn_phong_terms() {
        let c = Colours::default();
        // Light, eye and normal aligned: ambient + full diffuse + full highlight.
        let full = blinn_phong(Vec3::Z, Vec3::Z, Vec3::Z, &c, 32.0);
        assert!((full - Vec3::splat(0.15 * 0.5 + 0.5 + 0.3)).abs().max_element() < 1e-6);
        // Light behind the surface: ambient only, no highlight even with the eye along the normal.
        let back = blinn_phong(Vec3::Z, -Vec3::Z, Vec3::Z, &c, 32.0);
        assert!((back - Vec3::splat(0.15 * 0.5)).abs().max_element() < 1e-6);
        // Light at 60 degrees, eye along the mirror direction: half diffuse, full highlight.
        let l = Vec3::new(60f32.to_radians().sin(), 0.0, 0.5);
        let v = Vec3::new(-l.x, 0.0, l.z);
        let mirror = blinn_phong(Vec3::Z, l, v, &c, 32.0);
        assert!((mirror - Vec3::splat(0.075 + 0.25 + 0.3)).abs().max_element() < 1e-5);
    }
}
