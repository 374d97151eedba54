//! Comparing two renders of the same view: masking, then PSNR, SSIM and FLIP over the foreground.

use crate::{MetricsError, flip, psnr, ssim};
use image::{RgbImage, RgbaImage};
use serde::{Serialize, Serializer};

/// Options of [`compare_images`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageMetricsOptions {
    /// FLIP's viewing condition: pixels per degree of visual angle. Default
    /// [`crate::DEFAULT_PIXELS_PER_DEGREE`] (67, a 0.7 m wide 4K monitor seen from 0.7 m, FLIP's default).
    /// Larger values hide finer differences.
    pub pixels_per_degree: f32,
}

impl Default for ImageMetricsOptions {
    fn default() -> Self {
        ImageMetricsOptions { pixels_per_degree: nv_flip::DEFAULT_PIXELS_PER_DEGREE }
    }
}

/// Differences between a reference render and a test render, over the union of their foregrounds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImageMetrics {
    /// Peak signal-to-noise ratio of the RGB values in dB (higher is better). `f64::INFINITY` for
    /// identical foregrounds, which JSON cannot hold: it is serialised as `null`.
    #[serde(serialize_with = "finite_or_null")]
    pub psnr_db: f64,
    /// Mean SSIM of luma, in [-1, 1] (1 = identical).
    pub ssim: f64,
    /// Mean FLIP error, in [0, 1] (0 = identical): the single figure FLIP's authors recommend.
    pub flip_mean: f64,
    /// 95th percentile (nearest rank) of the FLIP error: how bad the worst 5% of the pixels are.
    pub flip_p95: f64,
    /// Largest FLIP error.
    pub flip_max: f64,
    /// Pixels counted: those with alpha > 0 in either image.
    pub foreground_pixels: u64,
    pub width: u32,
    pub height: u32,
}

/// The metrics and the per-pixel FLIP error they came from, for a heat map.
#[derive(Clone, Debug)]
pub struct ImageComparison {
    pub metrics: ImageMetrics,
    /// FLIP error of every pixel in [0, 1], row-major from the top-left, background included.
    pub flip_errors: Vec<f32>,
}

impl ImageComparison {
    /// The FLIP error as an image in the magma colour map (black = no visible difference, pale yellow =
    /// the largest), the same size as the compared images. Background pixels that are background in
    /// both images are compared too (black on black), so they come out black.
    pub fn heatmap(&self) -> RgbImage {
        flip::magma_heatmap(&self.flip_errors, self.metrics.width, self.metrics.height)
    }
}

/// Compares `test` with `reference` (renders of the same view, same size). Both are first composited
/// over black by their alpha, so the colour stored under alpha = 0 never matters; then every metric
/// counts only the pixels with alpha > 0 in either image. FLIP itself filters the whole composited image,
/// so a silhouette that moved is seen with its surroundings, as a viewer would see it.
pub fn compare_images(
    reference: &RgbaImage,
    test: &RgbaImage,
    options: &ImageMetricsOptions,
) -> Result<ImageComparison, MetricsError> {
    if reference.dimensions() != test.dimensions() {
        return Err(MetricsError::SizeMismatch {
            reference_width: reference.width(),
            reference_height: reference.height(),
            test_width: test.width(),
            test_height: test.height(),
        });
    }
    let mask: Vec<bool> =
        reference.pixels().zip(test.pixels()).map(|(a, b)| a.0[3] > 0 || b.0[3] > 0).collect();
    let foreground_pixels = mask.iter().filter(|&&m| m).count() as u64;
    if foreground_pixels == 0 {
        return Err(MetricsError::NoForeground);
    }
    let (reference, test) = (over_black(reference), over_black(test));
    let flip_errors = flip::flip_error_map(&reference, &test, options.pixels_per_degree);
    let (flip_mean, flip_p95, flip_max) = flip::masked_statistics(&flip_errors, &mask);
    let metrics = ImageMetrics {
        psnr_db: psnr::psnr_db(&reference, &test, &mask),
        ssim: ssim::mean_ssim(&reference, &test, &mask),
        flip_mean,
        flip_p95,
        flip_max,
        foreground_pixels,
        width: reference.width(),
        height: reference.height(),
    };
    Ok(ImageComparison { metrics, flip_errors })
}

/// `rgb * alpha`, rounded: what the image shows on a black background.
fn over_black(image: &RgbaImage) -> RgbImage {
    RgbImage::from_fn(image.width(), image.height(), |x, y| {
        let [r, g, b, a] = image.get_pixel(x, y).0;
        let scale = |c: u8| ((u16::from(c) * u16::from(a) + 127) / 255) as u8;
        image::Rgb([scale(r), scale(g), scale(b)])
    })
}

fn finite_or_null<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    if value.is_finite() { serializer.serialize_some(value) } else { serializer.serialize_none() }
}
