//! The one PNG writer of the workspace: every map, render, heat map and figure lodbake writes is encoded
//! here, with the `image` crate's PNG encoder at its default compression and filter, so the same pixels
//! always give the same bytes (the determinism of every output set rests on it).

use crate::FileError;
use image::codecs::png::PngEncoder;
use image::{DynamicImage, EncodableLayout, ImageBuffer, PixelWithColorType};
use std::ops::Deref;
use std::path::Path;

/// An image the PNG writer takes: a [`DynamicImage`] or any `image` buffer (`RgbaImage`, `GrayImage`,
/// 16-bit buffers...), encoded without a copy.
pub trait PngImage {
    /// The PNG file of this image (8- or 16-bit per channel, as stored).
    fn png_bytes(&self) -> Result<Vec<u8>, image::ImageError>;
}

impl PngImage for DynamicImage {
    fn png_bytes(&self) -> Result<Vec<u8>, image::ImageError> {
        let mut bytes = Vec::new();
        self.write_with_encoder(PngEncoder::new(&mut bytes))?;
        Ok(bytes)
    }
}

impl<P, C> PngImage for ImageBuffer<P, C>
where
    P: PixelWithColorType,
    [P::Subpixel]: EncodableLayout,
    C: Deref<Target = [P::Subpixel]>,
{
    fn png_bytes(&self) -> Result<Vec<u8>, image::ImageError> {
        let mut bytes = Vec::new();
        self.write_with_encoder(PngEncoder::new(&mut bytes))?;
        Ok(bytes)
    }
}

/// The PNG encoding of `image`; `path` only names the file in the error.
pub fn encode_png(path: &Path, image: &impl PngImage) -> Result<Vec<u8>, FileError> {
    image.png_bytes().map_err(|e| FileError::new(path, format!("PNG encoding failed: {e}")))
}

/// Writes `image` to `path` as PNG, through [`crate::write_file_atomically`]: a reader sees the old file
/// or the whole new one.
pub fn write_png(path: &Path, image: &impl PngImage) -> Result<(), FileError> {
    crate::write_file_atomically(path, &encode_png(path, image)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_buffer_and_its_dynamic_image_encode_to_the_same_bytes_which_decode_back() {
        let rgba = image::RgbaImage::from_fn(7, 5, |x, y| image::Rgba([x as u8 * 30, y as u8 * 50, 7, 255]));
        let bytes = encode_png(Path::new("t.png"), &rgba).unwrap();
        assert_eq!(bytes, encode_png(Path::new("t.png"), &DynamicImage::ImageRgba8(rgba.clone())).unwrap());
        assert_eq!(image::load_from_memory(&bytes).unwrap().to_rgba8(), rgba);
        // 16-bit grey (the height map) keeps its 16 bits.
        let grey = image::ImageBuffer::<image::Luma<u16>, _>::from_fn(3, 2, |x, y| {
            image::Luma([(x * 20000 + y) as u16])
        });
        let back = image::load_from_memory(&encode_png(Path::new("h.png"), &grey).unwrap()).unwrap();
        assert_eq!(back.into_luma16(), grey);
    }
}
