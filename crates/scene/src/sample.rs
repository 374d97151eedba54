//! Texture lookups as a renderer makes them: KHR_texture_transform on the UV, the sampler's wrap modes,
//! bilinear filtering between texel centres (UV origin top-left, texel (i, j) centred at
//! ((i + 0.5) / W, (j + 0.5) / H), docs/CONVENTIONS.md), sRGB images decoded to linear.
//!
//! What a CPU consumer (the material baker) needs to read a material at a surface point; the GPU
//! renderer does the same in its shaders.

use crate::{Sampler, Scene, TextureRef, Wrap};
use glam::{Vec2, Vec4};
use image::GenericImageView;

/// One texture ready for lookups: its decoded pixels, sampler and colour space.
#[derive(Clone, Debug)]
pub struct TextureLookup<'a> {
    pixels: &'a image::DynamicImage,
    sampler: Sampler,
    /// Whether the texel values are sRGB-encoded (base colour and emissive) and are decoded to linear.
    srgb: bool,
    reference: TextureRef,
}

impl<'a> TextureLookup<'a> {
    /// The lookup of `reference` in `scene`, `None` when its image was not decoded. `srgb` for colour
    /// textures (base colour, emissive).
    pub fn new(scene: &'a Scene, reference: TextureRef, srgb: bool) -> Option<TextureLookup<'a>> {
        let texture = scene.textures.get(reference.texture)?;
        let pixels = scene.images.get(texture.image)?.pixels.as_ref()?;
        Some(TextureLookup { pixels, sampler: texture.sampler, srgb, reference })
    }

    /// The UV set this lookup reads: the transform's override, else the reference's `texCoord`.
    pub fn tex_coord(&self) -> u32 {
        self.reference.transform.and_then(|t| t.tex_coord).unwrap_or(self.reference.tex_coord)
    }

    /// The filtered value at `uv` (before the texture transform), linear RGBA in [0, 1].
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        let uv = self.reference.transform.map_or(uv, |t| t.apply(uv));
        let (w, h) = self.pixels.dimensions();
        // Continuous texel coordinates, texel centres at integers.
        let x = uv.x * w as f32 - 0.5;
        let y = uv.y * h as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let fetch = |i: f32, j: f32| {
            let i = wrap(i as i64, w, self.sampler.wrap_s);
            let j = wrap(j as i64, h, self.sampler.wrap_t);
            let p = self.pixels.get_pixel(i, j).0;
            let decode = |c: u8| if self.srgb { SRGB_TO_LINEAR[c as usize] } else { c as f32 / 255.0 };
            Vec4::new(decode(p[0]), decode(p[1]), decode(p[2]), p[3] as f32 / 255.0)
        };
        let top = fetch(x0, y0).lerp(fetch(x0 + 1.0, y0), fx);
        let bottom = fetch(x0, y0 + 1.0).lerp(fetch(x0 + 1.0, y0 + 1.0), fx);
        top.lerp(bottom, fy)
    }
}

/// Texel index `i` of a `size`-texel axis under `mode`.
fn wrap(i: i64, size: u32, mode: Wrap) -> u32 {
    let n = size as i64;
    (match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let period = i.rem_euclid(2 * n);
            if period < n { period } else { 2 * n - 1 - period }
        }
    }) as u32
}

/// The sRGB transfer function's inverse (IEC 61966-2-1) for each 8-bit code.
static SRGB_TO_LINEAR: std::sync::LazyLock<[f32; 256]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|c| {
        let v = c as f32 / 255.0;
        if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
    })
});

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Texture, TextureTransform};

    /// A 2 x 2 texture: red, green / blue, white; as a scene with one texture.
    fn scene(sampler: Sampler) -> Scene {
        let mut pixels = image::RgbaImage::new(2, 2);
        for (i, c) in
            [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 128]].iter().enumerate()
        {
            pixels.put_pixel(i as u32 % 2, i as u32 / 2, image::Rgba(*c));
        }
        let image = crate::Image::from_pixels(None, image::DynamicImage::ImageRgba8(pixels)).unwrap();
        Scene {
            images: vec![image],
            textures: vec![Texture { image: 0, sampler, ..Texture::default() }],
            ..Scene::default()
        }
    }

    #[test]
    fn texel_centres_read_their_texel_and_wrap_modes_fold_the_outside() {
        let repeat = scene(Sampler::default());
        let lookup = TextureLookup::new(&repeat, TextureRef::default(), false).unwrap();
        // Texel (1, 0) is centred at (0.75, 0.25): top-right, green.
        assert_eq!(lookup.sample(Vec2::new(0.75, 0.25)), Vec4::new(0.0, 1.0, 0.0, 1.0));
        // Half-way between the two top texels: an even blend.
        assert_eq!(lookup.sample(Vec2::new(0.5, 0.25)), Vec4::new(0.5, 0.5, 0.0, 1.0));
        // Repeat: u = 1.25 is u = 0.25 (red); clamp keeps the edge texel (green).
        assert_eq!(lookup.sample(Vec2::new(1.25, 0.25)), Vec4::new(1.0, 0.0, 0.0, 1.0));
        let clamp = scene(Sampler { wrap_s: Wrap::ClampToEdge, ..Sampler::default() });
        let lookup = TextureLookup::new(&clamp, TextureRef::default(), false).unwrap();
        assert_eq!(lookup.sample(Vec2::new(1.25, 0.25)), Vec4::new(0.0, 1.0, 0.0, 1.0));
        // Mirrored repeat: u = 1.25 mirrors to u = 0.75 (green).
        let mirror = scene(Sampler { wrap_s: Wrap::MirroredRepeat, ..Sampler::default() });
        let lookup = TextureLookup::new(&mirror, TextureRef::default(), false).unwrap();
        assert_eq!(lookup.sample(Vec2::new(1.25, 0.25)), Vec4::new(0.0, 1.0, 0.0, 1.0));
    }

    #[test]
    fn srgb_is_decoded_and_the_texture_transform_moves_the_lookup() {
        let s = scene(Sampler::default());
        // sRGB white stays 1; alpha is never decoded (128 / 255).
        let srgb = TextureLookup::new(&s, TextureRef::default(), true).unwrap();
        let white = srgb.sample(Vec2::new(0.75, 0.75));
        assert_eq!(white.truncate(), glam::Vec3::ONE);
        assert!((white.w - 128.0 / 255.0).abs() < 1e-6);
        // An offset of half the texture moves the green texel's lookup onto blue (bottom-left).
        let reference = TextureRef {
            transform: Some(TextureTransform { offset: Vec2::new(0.5, 0.5), ..TextureTransform::default() }),
            ..TextureRef::default()
        };
        let moved = TextureLookup::new(&s, reference, false).unwrap();
        assert_eq!(moved.sample(Vec2::new(0.75, 0.25)), Vec4::new(0.0, 0.0, 1.0, 1.0));
        // The transform's texCoord overrides the reference's.
        let override_set = TextureRef {
            tex_coord: 0,
            transform: Some(TextureTransform { tex_coord: Some(1), ..TextureTransform::default() }),
            ..TextureRef::default()
        };
        assert_eq!(TextureLookup::new(&s, override_set, false).unwrap().tex_coord(), 1);
    }
}
