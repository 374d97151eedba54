//! FLIP (Andersson et al. 2020, NVIDIA's ꟻLIP, through `nv-flip`): a per-pixel perceptual difference in
//! [0, 1] between two sRGB images viewed at a given number of pixels per degree of visual angle, and its
//! visualisation with the magma colour map that the FLIP tool itself uses.

use image::RgbImage;
use rayon::prelude::*;

/// Rows of one band of the image that FLIP evaluates at a time (bands run in parallel, see below).
const BAND_ROWS: u32 = 256;

/// The FLIP error of every pixel, row-major from the top-left. Both images must have the same size.
///
/// nv-flip is single-threaded, so the image is cut into bands of [`BAND_ROWS`] rows, each evaluated with
/// [`band_margin`] extra rows above and below that are then dropped. FLIP's filters are the only thing
/// that looks at neighbours, and no filter reaches past the margin, so each kept pixel sees the same
/// inputs and gets the bit-identical value it gets in one whole-image call (checked by a test). The
/// bands are fixed by the image size, not the thread count.
pub(crate) fn flip_error_map(reference: &RgbImage, test: &RgbImage, pixels_per_degree: f32) -> Vec<f32> {
    let (width, height) = reference.dimensions();
    let margin = band_margin(pixels_per_degree);
    let row_bytes = 3 * width as usize;
    let bands: Vec<Vec<f32>> = (0..height.div_ceil(BAND_ROWS))
        .into_par_iter()
        .map(|band| {
            let first = band * BAND_ROWS;
            let last = (first + BAND_ROWS).min(height);
            let (top, bottom) = (first.saturating_sub(margin), (last + margin).min(height));
            let rows = |image: &RgbImage| {
                let bytes = &image.as_raw()[top as usize * row_bytes..bottom as usize * row_bytes];
                nv_flip::FlipImageRgb8::with_data(width, bottom - top, bytes)
            };
            let errors = nv_flip::flip(rows(reference), rows(test), pixels_per_degree).to_vec();
            let kept = (first - top) as usize * width as usize..(last - top) as usize * width as usize;
            errors[kept].to_vec()
        })
        .collect();
    bands.concat()
}

/// Rows that FLIP's filters can reach from a pixel, with room to spare. FLIP (sharedflip.h, image.h)
/// sizes its colour filter at `ceil(3 sqrt(0.04 / (2 pi^2)) ppd) = ceil(0.136 ppd)` pixels and its edge
/// and point filters at `ceil(3 * 0.5 * 0.082 ppd) = ceil(0.123 ppd)`; the two are applied side by side,
/// not one after the other, so the larger one bounds the reach.
fn band_margin(pixels_per_degree: f32) -> u32 {
    (0.25 * pixels_per_degree).ceil() as u32 + 2
}

/// Maps each error to the magma colour map (black = 0, pale yellow = 1), as `nv_flip`'s own LUT does:
/// entry `round(255 * error)`.
pub(crate) fn magma_heatmap(errors: &[f32], width: u32, height: u32) -> RgbImage {
    let lut = nv_flip::magma_lut().to_vec();
    let mut pixels = Vec::with_capacity(errors.len() * 3);
    for &e in errors {
        let entry = (e.clamp(0.0, 1.0) * 255.0).round() as usize;
        pixels.extend_from_slice(&lut[3 * entry..3 * entry + 3]);
    }
    RgbImage::from_raw(width, height, pixels).expect("one RGB triple per error")
}

/// Mean, 95th percentile and maximum of the errors where `mask` holds (at least one). The percentile is
/// the nearest-rank one: the smallest error that at least 95% of the counted pixels do not exceed.
pub(crate) fn masked_statistics(errors: &[f32], mask: &[bool]) -> (f64, f64, f64) {
    let mut counted: Vec<f32> = errors.iter().zip(mask).filter(|&(_, &m)| m).map(|(&e, _)| e).collect();
    let mean = counted.iter().map(|&e| f64::from(e)).sum::<f64>() / counted.len() as f64;
    let rank = (0.95 * counted.len() as f64).ceil() as usize - 1;
    let (_, p95, _) = counted.select_nth_unstable_by(rank, f32::total_cmp);
    let p95 = f64::from(*p95);
    let max = counted.iter().copied().fold(0.0f32, f32::max);
    (mean, p95, f64::from(max))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two 40 x 700 images (three bands, the last one short) with structure everywhere.
    fn pair() -> (RgbImage, RgbImage) {
        let a = RgbImage::from_fn(40, 700, |x, y| {
            image::Rgb([(x * 6) as u8, (y % 256) as u8, ((x * y) % 251) as u8])
        });
        let b = RgbImage::from_fn(40, 700, |x, y| {
            image::Rgb([(x * 6) as u8, ((y + x / 8) % 256) as u8, ((x * y + 40) % 251) as u8])
        });
        (a, b)
    }

    #[test]
    fn bands_give_the_whole_image_values_bit_for_bit() {
        let (a, b) = pair();
        for ppd in [nv_flip::DEFAULT_PIXELS_PER_DEGREE, 150.0] {
            let whole = nv_flip::flip(
                nv_flip::FlipImageRgb8::with_data(40, 700, &a),
                nv_flip::FlipImageRgb8::with_data(40, 700, &b),
                ppd,
            )
            .to_vec();
            let banded = flip_error_map(&a, &b, ppd);
            assert_eq!(banded.len(), whole.len());
            let differing = banded.iter().zip(&whole).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
            assert_eq!(differing, 0, "ppd {ppd}");
            assert!(whole.iter().any(|&e| e > 0.1));
        }
    }
}
