//! The shader-ready forms of the material's maps, built on the CPU: a mip chain of a normal map
//! (renormalised at every level), and the gradient of a height map in object units (Blinn's bump mapping
//! needs the derivatives, and they are linear in the heights, so their mips are plain averages).
//!
//! Both are stored as `Rgba16Float` texels: filterable on every adapter, linear (never sRGB), and precise
//! where 8 bits are not (the straight-up normal 0.5 decodes to exactly 0, and height differences between
//! neighbouring texels of a 16-bit map survive).
//!
//! The other glTF textures (base colour, metallic-roughness, occlusion, emissive) stay 8-bit RGBA, their mip
//! levels averaged in linear light for the sRGB-encoded ones ([`rgba8_mips`]).

use crate::lighting::{linear_to_srgb, srgb_to_linear};
use glam::{Vec2, Vec3};
use image::DynamicImage;

/// One level of a mip chain: `width` x `height` texels, row 0 at the top, four channels each.
pub struct MipLevel {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 4]>,
}

/// The mip chain of a normal map (tangent- or object-space, encoded `rgb = n * 0.5 + 0.5`). Level 0 is the
/// image as given; each further level averages 2x2 decoded normals and renormalises them, so that a
/// minified bumpy region keeps unit normals (it does lose the bumps' shadowing, as every mipmapped normal
/// map does). Returned texels stay encoded: the shader decodes with `texture * 2 - 1`.
pub fn normal_map_mips(image: &DynamicImage) -> Vec<MipLevel> {
    let rgb = image.to_rgb32f();
    let level0 = MipLevel {
        width: rgb.width(),
        height: rgb.height(),
        texels: rgb.pixels().map(|p| [p[0], p[1], p[2], 1.0]).collect(),
    };
    mip_chain(level0, |block| {
        let sum: Vec3 = block.iter().map(|t| Vec3::new(t[0], t[1], t[2]) * 2.0 - 1.0).sum();
        let n = sum.normalize_or(Vec3::Z);
        let encoded = n * 0.5 + 0.5;
        [encoded.x, encoded.y, encoded.z, 1.0]
    })
}

/// The gradient of a height map, `(dh/du, dh/dv)` in object units per unit of glTF UV (v downwards) in
/// the red and green channels, with its mip chain. Heights are `min + value * (max - min)` for pixel values
/// in [0, 1] (the convention of `docs/CONVENTIONS.md`). Central differences inside, one-sided at the
/// border (clamp-to-edge, as sampled), so a linear ramp has the exact same slope everywhere.
pub fn height_gradient_mips(image: &DynamicImage, min: f32, max: f32) -> Vec<MipLevel> {
    let luma = image.to_luma32f();
    let (width, height) = (luma.width(), luma.height());
    let range = max - min;
    let h = |x: u32, y: u32| luma.get_pixel(x, y)[0] * range;
    let mut texels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let (x0, x1) = (x.saturating_sub(1), (x + 1).min(width - 1));
            let (y0, y1) = (y.saturating_sub(1), (y + 1).min(height - 1));
            // One texel is 1/width of u: a difference over (x1 - x0) texels spans (x1 - x0) / width.
            let du = if x1 > x0 { (h(x1, y) - h(x0, y)) * width as f32 / (x1 - x0) as f32 } else { 0.0 };
            let dv = if y1 > y0 { (h(x, y1) - h(x, y0)) * height as f32 / (y1 - y0) as f32 } else { 0.0 };
            texels.push([du, dv, 0.0, 1.0]);
        }
    }
    mip_chain(MipLevel { width, height, texels }, |block| {
        let sum: Vec2 = block.iter().map(|t| Vec2::new(t[0], t[1])).sum();
        let mean = sum / block.len() as f32;
        [mean.x, mean.y, 0.0, 1.0]
    })
}

/// The mip chain of an 8-bit RGBA texture, each level's texels as RGBA bytes. With `srgb`, RGB are
/// sRGB-encoded: they are decoded before averaging and encoded again (alpha is always linear), so that a
/// minified checkerboard keeps its brightness.
pub(crate) fn rgba8_mips(image: &DynamicImage, srgb: bool) -> Vec<(u32, u32, Vec<u8>)> {
    let rgba = image.to_rgba8();
    let decode: Vec<f32> =
        (0..=255u8).map(|e| if srgb { srgb_to_linear(e as f32 / 255.0) } else { e as f32 / 255.0 }).collect();
    let level0 = MipLevel {
        width: rgba.width(),
        height: rgba.height(),
        texels: rgba
            .pixels()
            .map(|p| {
                [decode[p[0] as usize], decode[p[1] as usize], decode[p[2] as usize], p[3] as f32 / 255.0]
            })
            .collect(),
    };
    let encode = |c: f32, colour: bool| {
        let e = if colour && srgb { linear_to_srgb(c) } else { c.clamp(0.0, 1.0) };
        (e * 255.0).round() as u8
    };
    let mut levels = vec![(level0.width, level0.height, rgba.into_raw())];
    let chain = mip_chain(level0, |block| {
        let sum = block.iter().fold([0.0f32; 4], |s, t| std::array::from_fn(|c| s[c] + t[c]));
        sum.map(|c| c / block.len() as f32)
    });
    for level in chain.into_iter().skip(1) {
        let bytes = level.texels.iter().flat_map(|t| [0, 1, 2, 3].map(|c| encode(t[c], c < 3))).collect();
        levels.push((level.width, level.height, bytes));
    }
    levels
}

/// Level 0 and every smaller level down to 1x1, each texel `reduce`d from the (up to) 2x2 texels it covers
/// in the level above (odd sizes: the last row or column is folded into the texel before it).
fn mip_chain(level0: MipLevel, reduce: impl Fn(&[[f32; 4]]) -> [f32; 4]) -> Vec<MipLevel> {
    let mut levels = vec![level0];
    loop {
        let above = levels.last().expect("level 0 exists");
        if above.width == 1 && above.height == 1 {
            return levels;
        }
        let (width, height) = ((above.width / 2).max(1), (above.height / 2).max(1));
        let mut texels = Vec::with_capacity((width * height) as usize);
        let mut block = Vec::with_capacity(9);
        for y in 0..height {
            for x in 0..width {
                block.clear();
                let ys = 2 * y..if y + 1 == height { above.height } else { 2 * y + 2 };
                for sy in ys {
                    let xs = 2 * x..if x + 1 == width { above.width } else { 2 * x + 2 };
                    for sx in xs {
                        block.push(above.texels[(sy * above.width + sx) as usize]);
                    }
                }
                texels.push(reduce(&block));
            }
        }
        levels.push(MipLevel { width, height, texels });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{ImageBuffer, Luma, Rgb};

    #[test]
    fn normal_mips_are_renormalised_down_to_one_texel() {
        // Left half tilted +45 degrees along u, right half -45: the average is straight up, unit length.
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let img = ImageBuffer::from_fn(6, 4, |x, _| {
            let n = if x < 3 { Vec3::new(s, 0.0, s) } else { Vec3::new(-s, 0.0, s) };
            let e = n * 0.5 + 0.5;
            Rgb([e.x, e.y, e.z])
        });
        let mips = normal_map_mips(&DynamicImage::ImageRgb32F(img));
        let sizes: Vec<_> = mips.iter().map(|m| (m.width, m.height)).collect();
        assert_eq!(sizes, vec![(6, 4), (3, 2), (1, 1)]);
        let top = mips[2].texels[0];
        let n = Vec3::new(top[0], top[1], top[2]) * 2.0 - 1.0;
        assert!((n - Vec3::Z).length() < 1e-5, "{n}");
        // Level 1's first texel averages two identical normals: unchanged and unit.
        let t = mips[1].texels[0];
        assert!((Vec3::new(t[0], t[1], t[2]) * 2.0 - 1.0 - Vec3::new(s, 0.0, s)).length() < 1e-5);
    }

    #[test]
    fn srgb_mips_average_in_linear_light() {
        // A black and white checkerboard: its 1x1 level is linear 0.5, sRGB 188, not 128; alpha and linear
        // textures average their bytes.
        let img = image::RgbaImage::from_fn(4, 2, |x, y| {
            let v = if (x + y) % 2 == 0 { 255 } else { 0 };
            image::Rgba([v, v, v, v])
        });
        let img = DynamicImage::ImageRgba8(img);
        let srgb = rgba8_mips(&img, true);
        assert_eq!(srgb.iter().map(|l| (l.0, l.1)).collect::<Vec<_>>(), vec![(4, 2), (2, 1), (1, 1)]);
        assert_eq!(srgb[2].2, vec![188, 188, 188, 128]);
        assert_eq!(rgba8_mips(&img, false)[2].2, vec![128; 4]);
        assert_eq!(srgb[0].2, img.to_rgba8().into_raw());
    }

    #[test]
    fn gradient_of_a_ramp_is_its_slope_in_object_units() {
        // Height rises 0 -> 1 (pixel values) over u on a 16-bit map with range [-0.1, 0.3]: slope 0.4 per
        // unit u at every texel, border included; 0 along v.
        let width = 17;
        let img =
            ImageBuffer::from_fn(width, 5, |x, _| Luma([(x as f32 / (width - 1) as f32 * 65535.0) as u16]));
        let expected = 0.4 * (width as f32 / (width - 1) as f32);
        let mips = height_gradient_mips(&DynamicImage::ImageLuma16(img), -0.1, 0.3);
        for t in &mips[0].texels {
            assert!((t[0] - expected).abs() < 1e-3, "{} vs {expected}", t[0]);
            assert!(t[1].abs() < 1e-6);
        }
        assert!((mips.last().unwrap().texels[0][0] - expected).abs() < 1e-3);
    }
}
