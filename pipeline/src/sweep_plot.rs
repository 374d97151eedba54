//! The sweep's plot: mean FLIP against triangle count (log scale), one curve per map size and one for
//! the simplified mesh without a map, drawn with `plotters` into an RGB buffer and encoded as PNG by the
//! `image` crate (plotters' own encoder would pull in a second `image` version).
//!
//! Text needs a TrueType font: plotters' `ab_glyph` backend is given the first of [`FONT_PATHS`] that
//! exists (or `$LODBAKE_PLOT_FONT`); without one the plot cannot be labelled and is not drawn.

use super::sweep_table::SweepRow;
use plotters::prelude::*;
use std::sync::OnceLock;

/// Where a sans-serif TrueType font is looked for, in order (Debian/Ubuntu, Fedora, Arch, macOS).
pub const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
];

const WIDTH: u32 = 960;
const HEIGHT: u32 = 640;

/// Registers the font with plotters once per process. Err names the paths tried.
fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let override_path = std::env::var("LODBAKE_PLOT_FONT").ok();
            let candidates = override_path.iter().map(String::as_str).chain(FONT_PATHS.iter().copied());
            for path in candidates {
                if let Ok(bytes) = std::fs::read(path) {
                    // plotters keeps fonts for the whole process: leaking the one font we load is what it asks.
                    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                    return plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                        .map_err(|_| format!("{path}: not a usable TrueType font"));
                }
            }
            Err(format!(
                "no TrueType font for the plot's labels (tried $LODBAKE_PLOT_FONT and {}); install e.g. \
                 fonts-dejavu-core",
                FONT_PATHS.join(", ")
            ))
        })
        .clone()
}

/// The plot of `rows` as an RGB image, WIDTH x HEIGHT.
pub fn plot_flip_against_triangles(rows: &[SweepRow]) -> Result<image::RgbImage, String> {
    register_font()?;
    let mut sizes: Vec<u32> = rows.iter().map(|r| r.map_size_px).collect();
    sizes.sort_unstable();
    sizes.dedup();
    // The no-map score of each triangle count (the same on every map size's row).
    let mut plain: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| Some(&r.map_size_px) == sizes.first())
        .map(|r| (r.triangles as f64, r.flip_without_map))
        .collect();
    plain.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x_min, x_max) = rows
        .iter()
        .map(|r| r.triangles as f64)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), t| (lo.min(t), hi.max(t)));
    if rows.is_empty() || x_min <= 0.0 {
        return Err("nothing to plot".into());
    }
    let y_max = rows.iter().map(|r| r.flip_without_map.max(r.flip_with_map)).fold(0.0, f64::max) * 1.1;

    let mut buffer = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (WIDTH, HEIGHT)).into_drawing_area();
        let fail = |e: &dyn std::fmt::Display| format!("plot: {e}");
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption("FLIP (original vs LOD) against triangle count", ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d((x_min * 0.8..x_max * 1.25).log_scale(), 0.0..y_max.max(1e-3))
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("triangles (log scale)")
            .x_label_formatter(&one_two_five)
            .y_label_formatter(&|y| format!("{y:.2}"))
            .y_desc("mean FLIP (lower is better)")
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(|e| fail(&e))?;
        let mut draw_curve = |points: Vec<(f64, f64)>, colour: RGBColor, label: String| {
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                .map_err(|e| fail(&e))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2)));
            chart
                .draw_series(points.into_iter().map(|p| Circle::new(p, 4, colour.filled())))
                .map_err(|e| fail(&e))?;
            Ok::<(), String>(())
        };
        draw_curve(plain, BLACK, "no normal map".into())?;
        let palette =
            [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];
        for (k, &size) in sizes.iter().enumerate() {
            let mut points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.map_size_px == size)
                .map(|r| (r.triangles as f64, r.flip_with_map))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            draw_curve(points, palette[k % palette.len()], format!("normal map {size}x{size}"))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    image::RgbImage::from_raw(WIDTH, HEIGHT, buffer).ok_or_else(|| "plot: buffer size".to_string())
}

/// Labels the log axis at 1, 2 and 5 times powers of ten only: plotters' own log ticks crowd together.
fn one_two_five(x: &f64) -> String {
    let mantissa = x / 10f64.powf(x.log10().floor());
    if [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
        format!("{x:.0}")
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(triangles: usize, size: u32, plain: f64, mapped: f64) -> SweepRow {
        SweepRow {
            target_triangles: triangles,
            triangles,
            map_size_px: size,
            flip_without_map: plain,
            flip_with_map: mapped,
            ssim_without_map: 0.0,
            ssim_with_map: 0.0,
            psnr_db_without_map: 0.0,
            psnr_db_with_map: 0.0,
            bake_seconds: 0.0,
        }
    }

    #[test]
    fn the_plot_draws_one_coloured_curve_per_map_size_and_a_black_one() {
        // The plot needs a system font (CI installs fonts-dejavu-core): without one this test fails.
        register_font().unwrap();
        let rows = [
            row(100, 512, 0.4, 0.2),
            row(1000, 512, 0.2, 0.08),
            row(100, 1024, 0.4, 0.15),
            row(1000, 1024, 0.2, 0.05),
        ];
        let plot = plot_flip_against_triangles(&rows).unwrap();
        assert_eq!(plot.dimensions(), (WIDTH, HEIGHT));
        let count = |c: [u8; 3]| plot.pixels().filter(|p| p.0 == c).count();
        assert!(count([31, 119, 180]) > 100, "512 curve (blue)");
        assert!(count([255, 127, 14]) > 100, "1024 curve (orange)");
        assert_eq!(count([44, 160, 44]), 0, "no third map size");
        assert!(count([255, 255, 255]) > (WIDTH * HEIGHT / 2) as usize, "white background");
        assert!(plot_flip_against_triangles(&[]).is_err());
        assert_eq!([100.0, 200.0, 300.0, 5000.0].map(|x| one_two_five(&x)), ["100", "200", "", "5000"]);
    }
}
