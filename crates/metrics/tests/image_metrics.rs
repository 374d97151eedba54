//! Image metrics against values known in closed form, and their masking rules.

use image::{Rgba, RgbaImage};
use lodbake_metrics::{ImageMetricsOptions, MetricsError, compare_images};

const SIZE: u32 = 96;

/// A smooth colour pattern in a disc of radius 30 centred at (cx, cy); alpha 0 (and a loud magenta
/// that must never count) elsewhere.
fn disc_render(cx: f32, cy: f32) -> RgbaImage {
    RgbaImage::from_fn(SIZE, SIZE, |x, y| {
        let (dx, dy) = (x as f32 - cx, y as f32 - cy);
        if dx * dx + dy * dy <= 30.0 * 30.0 {
            let r = 60 + (x * 2) as u8;
            let g = 40 + (y * 2) as u8;
            let b = 120 + ((x + y) % 64) as u8;
            Rgba([r, g, b, 255])
        } else {
            Rgba([255, 0, 255, 0])
        }
    })
}

fn centred_disc() -> RgbaImage {
    disc_render(48.0, 48.0)
}

/// Deterministic noise in [-amplitude, amplitude] added to the foreground colours.
fn with_noise(image: &RgbaImage, amplitude: i32) -> RgbaImage {
    let mut state = 12345u32;
    let mut noisy = image.clone();
    for p in noisy.pixels_mut() {
        for c in 0..3 {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let n = (state >> 8) as i32 % (2 * amplitude + 1) - amplitude;
            p.0[c] = (i32::from(p.0[c]) + n).clamp(0, 255) as u8;
        }
    }
    noisy
}

fn foreground_count(image: &RgbaImage) -> u64 {
    image.pixels().filter(|p| p.0[3] > 0).count() as u64
}

#[test]
fn identical_images_are_perfect() {
    let a = centred_disc();
    let c = compare_images(&a, &a, &ImageMetricsOptions::default()).unwrap();
    let m = c.metrics;
    assert_eq!(m.psnr_db, f64::INFINITY);
    assert_eq!(m.ssim, 1.0);
    assert_eq!((m.flip_mean, m.flip_p95, m.flip_max), (0.0, 0.0, 0.0));
    assert_eq!(m.foreground_pixels, foreground_count(&a));
    // JSON has no infinity: an identical pair reports PSNR as null.
    let json = serde_json::to_value(m).unwrap();
    assert!(json["psnr_db"].is_null(), "{json}");
    assert_eq!(json["ssim"], 1.0);
}

#[test]
fn constant_offset_has_the_closed_form_psnr() {
    let a = centred_disc();
    let mut b = a.clone();
    for p in b.pixels_mut().filter(|p| p.0[3] > 0) {
        for c in 0..3 {
            p.0[c] += 10;
        }
    }
    let m = compare_images(&a, &b, &ImageMetricsOptions::default()).unwrap().metrics;
    // MSE = 10² on every channel: PSNR = 20 log10(255 / 10) = 28.1308... dB.
    let expected = 20.0 * (255.0f64 / 10.0).log10();
    assert!((m.psnr_db - expected).abs() < 1e-9, "{} vs {expected}", m.psnr_db);
    // A uniform shift keeps the structure: SSIM stays near 1 but below it, through the luminance term.
    assert!(m.ssim < 1.0 && m.ssim > 0.95, "{}", m.ssim);
    assert!(m.flip_mean > 0.0);
}

#[test]
fn more_noise_means_lower_ssim_and_psnr_and_higher_flip() {
    let a = centred_disc();
    let options = ImageMetricsOptions::default();
    let metrics: Vec<_> = [4, 16, 48]
        .iter()
        .map(|&n| compare_images(&a, &with_noise(&a, n), &options).unwrap().metrics)
        .collect();
    for pair in metrics.windows(2) {
        assert!(pair[1].ssim < pair[0].ssim, "{:?}", metrics);
        assert!(pair[1].psnr_db < pair[0].psnr_db, "{:?}", metrics);
        assert!(pair[1].flip_mean > pair[0].flip_mean, "{:?}", metrics);
        assert!(pair[1].flip_p95 >= pair[1].flip_mean, "{:?}", metrics);
    }
    assert!(metrics[0].ssim < 1.0 && metrics[2].ssim > 0.0, "{:?}", metrics);
}

#[test]
fn background_is_ignored_and_the_mask_is_the_union() {
    let a = centred_disc();
    // Same foreground, different colours under alpha = 0.
    let mut b = a.clone();
    for p in b.pixels_mut().filter(|p| p.0[3] == 0) {
        *p = Rgba([0, 200, 10, 0]);
    }
    let m = compare_images(&a, &b, &ImageMetricsOptions::default()).unwrap().metrics;
    assert_eq!((m.psnr_db, m.ssim, m.flip_mean), (f64::INFINITY, 1.0, 0.0));

    // A shifted disc: counted pixels are those of either disc.
    let shifted = disc_render(58.0, 48.0);
    let union = a.pixels().zip(shifted.pixels()).filter(|(p, q)| p.0[3] > 0 || q.0[3] > 0).count() as u64;
    let m = compare_images(&a, &shifted, &ImageMetricsOptions::default()).unwrap().metrics;
    assert_eq!(m.foreground_pixels, union);
    assert!(union > foreground_count(&a) && m.flip_max > 0.5, "{m:?}");
}

#[test]
fn heatmap_has_the_image_size_and_shows_where_the_difference_is() {
    let a = centred_disc();
    let mut b = a.clone();
    // One bright square in the disc.
    for y in 40..50 {
        for x in 40..50 {
            b.put_pixel(x, y, Rgba([255, 255, 255, 255]));
        }
    }
    let comparison = compare_images(&a, &b, &ImageMetricsOptions::default()).unwrap();
    let heatmap = comparison.heatmap();
    assert_eq!(heatmap.dimensions(), (SIZE, SIZE));
    let brightness = |x, y| heatmap.get_pixel(x, y).0.iter().map(|&c| u32::from(c)).sum::<u32>();
    assert!(brightness(45, 45) > 300, "{:?}", heatmap.get_pixel(45, 45));
    assert_eq!(heatmap.get_pixel(5, 5).0, [0, 0, 4], "magma's darkest entry away from the change");
    assert_eq!(comparison.flip_errors.len(), (SIZE * SIZE) as usize);
}

#[test]
fn bad_pairs_are_errors() {
    let a = centred_disc();
    let small = RgbaImage::new(10, 12);
    let err = compare_images(&a, &small, &ImageMetricsOptions::default()).unwrap_err();
    assert_eq!(err.to_string(), "image sizes differ: 96x96 vs 10x12");
    let empty = RgbaImage::new(SIZE, SIZE);
    assert_eq!(
        compare_images(&empty, &empty, &ImageMetricsOptions::default()).unwrap_err(),
        MetricsError::NoForeground
    );
}

#[test]
fn same_metrics_on_one_and_two_threads() {
    let a = centred_disc();
    let b = with_noise(&disc_render(50.0, 47.0), 10);
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| compare_images(&a, &b, &ImageMetricsOptions::default()).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.metrics, two.metrics);
    assert_eq!(one.heatmap(), two.heatmap());
}
