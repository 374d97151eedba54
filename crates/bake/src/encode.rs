//! Float maps to images: unit normals as rgb = n * 0.5 + 0.5 (green negated for DirectX), heights
//! mapped linearly from [min, max] to [0, 1], both rounded to the nearest code.

use crate::material::TexelMaterial;
use crate::{Bits, Green};
use glam::Vec3;
use image::{DynamicImage, ImageBuffer, Luma, Rgb, Rgba};
use rayon::prelude::*;

pub(crate) fn normal_map(normals: &[Vec3], size: u32, bits: Bits, green: Green) -> DynamicImage {
    let flip = if green == Green::Down { Vec3::new(1.0, -1.0, 1.0) } else { Vec3::ONE };
    let encode = |n: &Vec3| ((*n * flip) * 0.5 + 0.5).clamp(Vec3::ZERO, Vec3::ONE).to_array();
    match bits {
        Bits::Eight => {
            let data: Vec<u8> =
                normals.par_iter().flat_map_iter(|n| encode(n).map(|c| (c * 255.0).round() as u8)).collect();
            DynamicImage::ImageRgb8(
                ImageBuffer::<Rgb<u8>, _>::from_raw(size, size, data).expect("size^2 texels"),
            )
        }
        Bits::Sixteen => {
            let data: Vec<u16> = normals
                .par_iter()
                .flat_map_iter(|n| encode(n).map(|c| (c * 65535.0).round() as u16))
                .collect();
            DynamicImage::ImageRgb16(
                ImageBuffer::<Rgb<u16>, _>::from_raw(size, size, data).expect("size^2 texels"),
            )
        }
    }
}

/// 16-bit height map; `range` = (min, max) with max > min.
pub(crate) fn height_map(heights: &[f32], size: u32, range: (f32, f32)) -> DynamicImage {
    let scale = 1.0 / (range.1 - range.0);
    let data: Vec<u16> = heights
        .par_iter()
        .map(|&h| (((h - range.0) * scale).clamp(0.0, 1.0) * 65535.0).round() as u16)
        .collect();
    DynamicImage::ImageLuma16(ImageBuffer::<Luma<u16>, _>::from_raw(size, size, data).expect("size^2 texels"))
}

/// Base colour: sRGB-encoded RGB, linear alpha (glTF's `baseColorTexture`).
pub(crate) fn base_color_map(materials: &[TexelMaterial], size: u32) -> DynamicImage {
    let data: Vec<u8> = materials
        .par_iter()
        .flat_map_iter(|m| {
            let c = m.base_color;
            [srgb8(c.x), srgb8(c.y), srgb8(c.z), linear8(c.w)]
        })
        .collect();
    DynamicImage::ImageRgba8(ImageBuffer::<Rgba<u8>, _>::from_raw(size, size, data).expect("size^2 texels"))
}

/// Occlusion, roughness, metallic in R, G, B, linear (glTF's ORM packing).
pub(crate) fn orm_map(materials: &[TexelMaterial], size: u32) -> DynamicImage {
    let data: Vec<u8> = materials.par_iter().flat_map_iter(|m| m.orm.to_array().map(linear8)).collect();
    DynamicImage::ImageRgb8(ImageBuffer::<Rgb<u8>, _>::from_raw(size, size, data).expect("size^2 texels"))
}

/// Emissive colour, sRGB-encoded (glTF's `emissiveTexture`), clamped to [0, 1].
pub(crate) fn emissive_map(materials: &[TexelMaterial], size: u32) -> DynamicImage {
    let data: Vec<u8> = materials.par_iter().flat_map_iter(|m| m.emissive.to_array().map(srgb8)).collect();
    DynamicImage::ImageRgb8(ImageBuffer::<Rgb<u8>, _>::from_raw(size, size, data).expect("size^2 texels"))
}

fn linear8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value, as an 8-bit code.
fn srgb8(linear: f32) -> u8 {
    let v = linear.clamp(0.0, 1.0);
    let encoded = if v <= 0.003_130_8 { v * 12.92 } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
    linear8(encoded)
}

/// The normal a texel decodes to: rgb * 2 - 1 (green negated back for DirectX), not renormalised.
pub fn decode_normal(rgb: [f32; 3], green: Green) -> Vec3 {
    let n = Vec3::from_array(rgb) * 2.0 - 1.0;
    if green == Green::Down { n * Vec3::new(1.0, -1.0, 1.0) } else { n }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_normal_is_the_light_blue_and_green_flips() {
        let tilted = Vec3::new(0.0, 0.6, 0.8);
        let map = normal_map(&[Vec3::Z], 1, Bits::Eight, Green::Up);
        assert_eq!(map.as_rgb8().unwrap().as_raw()[..3], [128, 128, 255]);
        let up = normal_map(&[tilted], 1, Bits::Sixteen, Green::Up).to_rgb32f();
        let down = normal_map(&[tilted], 1, Bits::Sixteen, Green::Down).to_rgb32f();
        assert!(up.as_raw()[1] > 0.79 && down.as_raw()[1] < 0.21);
        for (map, green) in [(up, Green::Up), (down, Green::Down)] {
            let p = map.as_raw();
            assert!(decode_normal([p[0], p[1], p[2]], green).distance(tilted) < 1e-4);
        }
    }

    #[test]
    fn heights_span_the_full_range() {
        let map = height_map(&[-1.0, 0.0, 3.0, 1.0], 2, (-1.0, 3.0));
        assert_eq!(map.as_luma16().unwrap().as_raw(), &vec![0, 16384, 65535, 32768]);
    }
}
