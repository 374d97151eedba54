//! Phong renders cast as rays through the bake's BVH instead of rasterised: for meshes of millions of
//! triangles on a software rasteriser (lavapipe), which spends its time setting up triangles smaller
//! than a sample (7 s for the 4 views of the 4M-triangle demo original, 24 s at 16M) and keeps a copy of
//! the upload resident afterwards, while the bake builds that BVH anyway. A ray per MSAA sample gives
//! the raster's image:
//!
//! - the samples sit where the raster's do (Vulkan's standard positions for 4 samples; the pixel centre
//!   for 1), and only what lies between the near and far planes is seen;
//! - each triangle is shaded once per pixel, at the centroid of the samples it covers (the shaders'
//!   centroid interpolation), as `shaders/phong.wgsl` shades a fragment: the interpolated normal,
//!   turned towards the eye on back faces, lit by [`blinn_phong`];
//! - each sample is stored as the 8-bit sRGB target stores it, the samples are averaged in linear
//!   light with the transparent background as the resolve does, and un-premultiplied as the readback is;
//! - the sRGB arithmetic is the adapter's ([`SrgbArithmetic`]): llvmpipe approximates both directions
//!   (up to 0.42 of a level), enough to move FLIP by 0.015 on a 4M-triangle render, so its formulas are
//!   used where it draws the images these are compared with.
//!
//! On the 4M bumpy sphere's demo views the traced images are within FLIP 0.002 of lavapipe's (the
//! raster's own difference when the camera turns by 0.01 degree); a mesh without normals gets the
//! bake's angle-weighted ones rather than the upload's area-weighted ones.

use crate::draw::unpremultiply;
use crate::{RenderError, RenderOptions, Shading, blinn_phong, linear_to_srgb, srgb_to_linear};
use glam::{Vec2, Vec3};
use image::RgbaImage;
use lodbake_bake::{BakeTracer, TracedHit};
use rayon::prelude::*;

/// Vulkan's standard sample positions for 4 samples per pixel, in pixel units from the top-left corner
/// (what lavapipe and every desktop GPU use).
const STANDARD_4X: [Vec2; 4] =
    [Vec2::new(0.375, 0.125), Vec2::new(0.875, 0.375), Vec2::new(0.125, 0.625), Vec2::new(0.625, 0.875)];

/// How an adapter converts between linear light and 8-bit sRGB when it writes and resolves an sRGB
/// target: what a traced render must do to match that adapter's rasterised ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SrgbArithmetic {
    /// IEC 61966-2-1 exactly, rounded to the nearest level (GPUs: within the 0.6 level graphics APIs
    /// allow).
    Exact,
    /// Mesa llvmpipe's (lavapipe's) approximations, `lp_bld_format_srgb.c`: a rational polynomial in
    /// x^0.375 and x^0.5 for encoding, a cubic for decoding.
    Llvmpipe,
}

impl SrgbArithmetic {
    fn encode(self, linear: f32) -> u8 {
        let x = linear.clamp(0.0, 1.0);
        let level = match self {
            SrgbArithmetic::Exact => linear_to_srgb(x) * 255.0,
            SrgbArithmetic::Llvmpipe if x <= 0.003_130_8 => x * 12.92 * 255.0,
            SrgbArithmetic::Llvmpipe => {
                (0.675 * 1.0622 * 255.0) * x.powf(0.375) + (0.325 * 1.0622 * 255.0) * x.sqrt() - 0.062 * 255.0
            }
        };
        level.round().clamp(0.0, 255.0) as u8
    }

    fn decode(self, level: u8) -> f32 {
        let s = level as f32;
        match self {
            SrgbArithmetic::Exact => srgb_to_linear(s / 255.0),
            SrgbArithmetic::Llvmpipe if level <= 15 => s / (12.6 * 255.0),
            SrgbArithmetic::Llvmpipe => {
                let x = s / 255.0;
                0.0023 + x * (0.0030 + x * (0.6935 + x * 0.3012))
            }
        }
    }
}

/// Renders the mesh `tracer` was built from as [`crate::Renderer::render`] renders it with
/// [`Shading::Phong`] and `options` (MSAA 1 or 4) on an adapter whose sRGB arithmetic is `srgb`
/// ([`crate::Renderer::srgb_arithmetic`]), rows in parallel. The image is sRGB-encoded, the background
/// (0, 0, 0, 0), silhouette pixels with fractional alpha and straight colour; it does not depend on the
/// thread count.
pub fn trace_phong(
    tracer: &BakeTracer,
    options: &RenderOptions,
    srgb: SrgbArithmetic,
) -> Result<RgbaImage, RenderError> {
    if options.shading != Shading::Phong {
        return Err(RenderError::BadInput(format!(
            "traced renders shade with Phong only, not {:?}",
            options.shading
        )));
    }
    let samples: &[Vec2] = match options.msaa {
        1 => &[Vec2::splat(0.5)],
        4 => &STANDARD_4X,
        n => return Err(RenderError::BadInput(format!("traced renders take MSAA 1 or 4, not {n}"))),
    };
    let (width, height) = (options.width, options.height);
    if width == 0 || height == 0 {
        return Err(RenderError::BadInput(format!("an image of {width} x {height} pixels")));
    }
    let view = &options.view;
    let inverse = view.view_projection(width, height).inverse();
    let forward = (view.target - view.eye).normalize();
    let light = options.world_light_dir();
    // The unit ray from the eye through image point (x, y), in pixels from the top-left corner.
    let ray = |x: f32, y: f32| {
        let ndc = Vec2::new(x / width as f32 * 2.0 - 1.0, 1.0 - y / height as f32 * 2.0);
        (inverse.project_point3(ndc.extend(1.0)) - view.eye).normalize()
    };
    let mut image = RgbaImage::new(width, height);
    image.par_chunks_mut(4 * width as usize).enumerate().for_each(|(row, pixels)| {
        let mut hits: Vec<Option<TracedHit>> = vec![None; samples.len()];
        for (column, pixel) in pixels.chunks_mut(4).enumerate() {
            let corner = Vec2::new(column as f32, row as f32);
            for (hit, offset) in hits.iter_mut().zip(samples) {
                let direction = ray(corner.x + offset.x, corner.y + offset.y);
                // The depth planes are distances along the view axis: along this ray they are farther.
                let cosine = direction.dot(forward);
                let (near, far) = (view.near / cosine, view.far / cosine);
                *hit = tracer.hit(view.eye + near * direction, direction, far - near);
            }
            let mut linear_sum = Vec3::ZERO;
            let mut covered = 0u32;
            for (k, hit) in hits.iter().enumerate() {
                let Some(hit) = hit else { continue };
                covered += 1;
                let same_triangle =
                    |other: &Option<TracedHit>| other.is_some_and(|o| o.triangle == hit.triangle);
                let (mut centroid, mut count) = (Vec2::ZERO, 0.0);
                for (other, offset) in hits.iter().zip(samples) {
                    if same_triangle(other) {
                        centroid += *offset;
                        count += 1.0;
                    }
                }
                // One fragment per triangle and pixel, shaded at the centroid of its samples (the same
                // one for each of them); a triangle on one sample is shaded where that ray hit it.
                let (direction, normal) = if count == 1.0 {
                    (ray(corner.x + samples[k].x, corner.y + samples[k].y), hit.normal)
                } else {
                    let at = corner + centroid / count;
                    let direction = ray(at.x, at.y);
                    (direction, tracer.on_plane(hit, view.eye, direction).map_or(hit.normal, |(_, n)| n))
                };
                // Back faces are lit as seen (the raster draws both sides): the normal turns to the eye.
                let normal = if hit.face_normal.dot(direction) < 0.0 { normal } else { -normal };
                let colour = blinn_phong(normal, light, -direction, &options.colours, options.shininess);
                linear_sum += Vec3::from_array(colour.to_array().map(|c| srgb.decode(srgb.encode(c))));
            }
            let resolved = linear_sum / samples.len() as f32;
            for (channel, value) in pixel[..3].iter_mut().zip(resolved.to_array()) {
                *channel = srgb.encode(value);
            }
            pixel[3] = (covered as f32 / samples.len() as f32 * 255.0).round() as u8;
            unpremultiply(pixel);
        }
    });
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_srgb_arithmetics_round_trip_every_level_and_stay_within_half_a_level_of_the_standard() {
        for arithmetic in [SrgbArithmetic::Exact, SrgbArithmetic::Llvmpipe] {
            for level in 0..=255u8 {
                assert_eq!(arithmetic.encode(arithmetic.decode(level)), level, "{arithmetic:?} {level}");
                let standard = srgb_to_linear(level as f32 / 255.0);
                let decoded = arithmetic.decode(level);
                assert!(
                    (linear_to_srgb(decoded) * 255.0 - level as f32).abs() < 0.5,
                    "{arithmetic:?} decodes {level} to {decoded}, the standard to {standard}"
                );
            }
        }
        assert_eq!(SrgbArithmetic::Exact.encode(0.5), 188);
        // llvmpipe's approximation is a fraction of a level off, enough to round some values apart.
        assert_eq!(SrgbArithmetic::Llvmpipe.encode(0.5), 187);
    }
}
