//! Structural similarity (Wang, Bovik, Sheikh & Simoncelli 2004) on luma, averaged over the foreground.
//!
//! The local statistics are Gaussian-weighted over an 11x11 window with sigma 1.5 and the constants are
//! the paper's: `C1 = (0.01 L)²`, `C2 = (0.03 L)²` with dynamic range `L = 255`. Luma is Rec. 709's
//! (sRGB's primaries) on the gamma-encoded values, as image codecs compute it. Windows are truncated at
//! the image border and their weights renormalised, so every pixel has a value; unlike Wang's reference
//! code the image is not downsampled first (renders are compared at their own resolution).

use image::RgbImage;
use rayon::prelude::*;

const WINDOW_RADIUS: usize = 5;
const SIGMA: f32 = 1.5;
const DYNAMIC_RANGE: f32 = 255.0;
const C1: f32 = (0.01 * DYNAMIC_RANGE) * (0.01 * DYNAMIC_RANGE);
const C2: f32 = (0.03 * DYNAMIC_RANGE) * (0.03 * DYNAMIC_RANGE);

/// Mean SSIM of the windows centred on the pixels where `mask` holds; 1 for identical images. `mask`
/// must select at least one pixel.
pub(crate) fn mean_ssim(reference: &RgbImage, test: &RgbImage, mask: &[bool]) -> f64 {
    let (width, height) = (reference.width() as usize, reference.height() as usize);
    let x = luma(reference);
    let y = luma(test);
    let xx: Vec<f32> = x.iter().map(|v| v * v).collect();
    let yy: Vec<f32> = y.iter().map(|v| v * v).collect();
    let xy: Vec<f32> = x.iter().zip(&y).map(|(a, b)| a * b).collect();
    let [mu_x, mu_y, mean_xx, mean_yy, mean_xy] =
        [&x, &y, &xx, &yy, &xy].map(|plane| gaussian_blur(plane, width, height));

    // Per-row sums, added in row order afterwards: the same total for any thread count.
    let row_sums: Vec<(f64, u64)> = (0..height)
        .into_par_iter()
        .map(|row| {
            let mut sum = 0.0f64;
            let mut count = 0u64;
            for i in row * width..(row + 1) * width {
                if !mask[i] {
                    continue;
                }
                let (mx, my) = (mu_x[i], mu_y[i]);
                // Clamped at 0: the blurred squares can fall a rounding error below the squared means.
                let var_x = (mean_xx[i] - mx * mx).max(0.0);
                let var_y = (mean_yy[i] - my * my).max(0.0);
                let cov = mean_xy[i] - mx * my;
                let ssim = ((2.0 * mx * my + C1) * (2.0 * cov + C2))
                    / ((mx * mx + my * my + C1) * (var_x + var_y + C2));
                sum += f64::from(ssim);
                count += 1;
            }
            (sum, count)
        })
        .collect();
    let (sum, count) = row_sums.iter().fold((0.0, 0), |(s, c), &(rs, rc)| (s + rs, c + rc));
    sum / count as f64
}

fn luma(image: &RgbImage) -> Vec<f32> {
    image
        .pixels()
        .map(|p| 0.2126 * f32::from(p.0[0]) + 0.7152 * f32::from(p.0[1]) + 0.0722 * f32::from(p.0[2]))
        .collect()
}

fn gaussian_weights() -> [f32; 2 * WINDOW_RADIUS + 1] {
    std::array::from_fn(|k| {
        let d = k as f32 - WINDOW_RADIUS as f32;
        (-d * d / (2.0 * SIGMA * SIGMA)).exp()
    })
}

/// Separable Gaussian blur of a `width` x `height` plane. Near the border the taps outside the image are
/// dropped and the remaining weights rescaled to sum to 1; since the 2D window is the product of two 1D
/// ones, renormalising each pass renormalises the truncated 2D window exactly.
fn gaussian_blur(plane: &[f32], width: usize, height: usize) -> Vec<f32> {
    let weights = gaussian_weights();
    // The taps of the window centred on `at` in a line of `len` samples, and the first tap's weight index.
    let window = |at: usize, len: usize| {
        let first = at.saturating_sub(WINDOW_RADIUS);
        (first..(at + WINDOW_RADIUS + 1).min(len), first + WINDOW_RADIUS - at)
    };
    let mut horizontal = vec![0.0f32; plane.len()];
    horizontal.par_chunks_mut(width).zip(plane.par_chunks(width)).for_each(|(out, line)| {
        for (i, o) in out.iter_mut().enumerate() {
            let (taps, first_weight) = window(i, width);
            let taps_weights = &weights[first_weight..first_weight + taps.len()];
            let sum: f32 = line[taps.clone()].iter().zip(taps_weights).map(|(v, w)| v * w).sum();
            *o = sum / taps_weights.iter().sum::<f32>();
        }
    });
    let mut both = vec![0.0f32; plane.len()];
    both.par_chunks_mut(width).enumerate().for_each(|(row, out)| {
        let (taps, first_weight) = window(row, height);
        let mut weight_sum = 0.0;
        for (j, w) in taps.zip(&weights[first_weight..]) {
            weight_sum += w;
            for (o, v) in out.iter_mut().zip(&horizontal[j * width..(j + 1) * width]) {
                *o += w * v;
            }
        }
        for o in out.iter_mut() {
            *o /= weight_sum;
        }
    });
    both
}
