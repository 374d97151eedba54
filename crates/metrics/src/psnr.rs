//! Peak signal-to-noise ratio over the foreground pixels of two 8-bit RGB images.

use image::RgbImage;

/// PSNR in dB, `10 log10(255² / MSE)`, with the mean squared error taken over the three channels of the
/// pixels where `mask` holds. The sum of squared differences is an exact integer, so the result does not
/// depend on summation order. Identical pixels give `f64::INFINITY`. `mask` must select at least one pixel.
pub(crate) fn psnr_db(reference: &RgbImage, test: &RgbImage, mask: &[bool]) -> f64 {
    let mut squared_error_sum: u64 = 0;
    let mut channel_count: u64 = 0;
    for ((a, b), &counted) in reference.pixels().zip(test.pixels()).zip(mask) {
        if counted {
            for c in 0..3 {
                let d = i64::from(a.0[c]) - i64::from(b.0[c]);
                squared_error_sum += (d * d) as u64;
            }
            channel_count += 3;
        }
    }
    if squared_error_sum == 0 {
        return f64::INFINITY;
    }
    let mse = squared_error_sum as f64 / channel_count as f64;
    10.0 * (255.0f64 * 255.0 / mse).log10()
}
