//! `lodbake compare REFERENCE.png TEST.png [--heatmap OUT.png]`: PSNR, SSIM and FLIP between two renders
//! of the same view, over the pixels where either has alpha > 0, and optionally the FLIP heat map.
//! `lodbake compare --meshes REFERENCE TEST [--samples N]`: Metro-style geometric error between two
//! meshes (.glb, .gltf, .obj, .ply). Unreadable files and mismatched images are one-line errors naming
//! the files, exit status 2.

use crate::cli::{CliError, Output};
use crate::{limits, stages};
use lodbake_metrics::{
    DEFAULT_PIXELS_PER_DEGREE, GeometricError, GeometricErrorOptions, ImageMetrics, ImageMetricsOptions,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The reference: a render (PNG, RGBA; alpha 0 = background), or with --meshes the original mesh.
    pub reference: PathBuf,
    /// What is compared with it: a render of the same view and size, or with --meshes the LOD.
    pub test: PathBuf,
    /// Write the FLIP error of every pixel here as a PNG in the magma colour map (black = none).
    #[arg(long, value_name = "OUT.png", conflicts_with = "meshes")]
    pub heatmap: Option<PathBuf>,
    /// FLIP's viewing condition in pixels per degree of visual angle, 1 to 1000 (67: a 0.7 m wide 4K
    /// screen seen from 0.7 m).
    #[arg(long, default_value_t = DEFAULT_PIXELS_PER_DEGREE, conflicts_with = "meshes")]
    pub pixels_per_degree: f32,
    /// Compare two meshes (geometric error) instead of two images.
    #[arg(long)]
    pub meshes: bool,
    /// With --meshes: points sampled on each surface, 1 to 10,000,000 (fixed seed: same inputs, same
    /// figures).
    #[arg(long, default_value_t = GeometricErrorOptions::default().samples_per_side)]
    pub samples: usize,
}

#[derive(serde::Serialize)]
struct ImageReport {
    reference: PathBuf,
    test: PathBuf,
    pixels_per_degree: f32,
    #[serde(flatten)]
    metrics: ImageMetrics,
    heatmap: Option<PathBuf>,
    seconds: f64,
}

#[derive(serde::Serialize)]
struct MeshReport {
    reference: PathBuf,
    test: PathBuf,
    reference_triangles: usize,
    test_triangles: usize,
    samples_per_side: usize,
    #[serde(flatten)]
    error: GeometricError,
    load_seconds: f64,
    seconds: f64,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    if args.meshes { compare_meshes(args, out) } else { compare_renders(args, out) }
}

fn compare_renders(args: &Args, out: &Output) -> Result<(), CliError> {
    if let Some(path) = &args.heatmap {
        stages::check_png_output(path)?;
    }
    limits::PIXELS_PER_DEGREE
        .check("--pixels-per-degree", args.pixels_per_degree)
        .map_err(CliError::bad_input)?;
    let start = Instant::now();
    let reference = load_render(&args.reference)?;
    let test = load_render(&args.test)?;
    let options = ImageMetricsOptions { pixels_per_degree: args.pixels_per_degree };
    let comparison = stages::compare(&reference, &test, &options)
        .map_err(|e| e.about(format!("{} vs {}", args.reference.display(), args.test.display())))?;
    if let Some(path) = &args.heatmap {
        stages::write_png(path, &comparison.heatmap())?;
    }
    let report = ImageReport {
        reference: args.reference.clone(),
        test: args.test.clone(),
        pixels_per_degree: args.pixels_per_degree,
        metrics: comparison.metrics,
        heatmap: args.heatmap.clone(),
        seconds: start.elapsed().as_secs_f64(),
    };
    out.report(&report, || {
        let m = &report.metrics;
        let psnr = if m.psnr_db.is_finite() { format!("{:.2} dB", m.psnr_db) } else { "inf (identical)".into() };
        let mut text = format!(
            "{} vs {} ({}x{}, {} foreground pixels)\n  PSNR {psnr}\n  SSIM {:.4}\n  FLIP mean {:.4}, p95 {:.4}, max {:.4}",
            report.reference.display(),
            report.test.display(),
            m.width,
            m.height,
            m.foreground_pixels,
            m.ssim,
            m.flip_mean,
            m.flip_p95,
            m.flip_max
        );
        if let Some(path) = &report.heatmap {
            text += &format!("\n  heat map: {}", path.display());
        }
        text
    })
}

/// An RGBA render; the error names the file.
fn load_render(path: &Path) -> Result<image::RgbaImage, CliError> {
    let image = image::open(path)
        .map_err(|e| CliError::bad_input(format!("{}: cannot read image: {e}", path.display())))?;
    Ok(image.into_rgba8())
}

fn compare_meshes(args: &Args, out: &Output) -> Result<(), CliError> {
    limits::MESH_SAMPLES.check("--samples", args.samples).map_err(CliError::bad_input)?;
    let start = Instant::now();
    let reference = stages::load(&args.reference, &out.limits.load())?.mesh;
    let test = stages::load(&args.test, &out.limits.load())?.mesh;
    let load_seconds = start.elapsed().as_secs_f64();
    let options =
        GeometricErrorOptions { samples_per_side: args.samples, ..GeometricErrorOptions::default() };
    let error = stages::geometric_error(&reference, None, &test, &options)
        .map_err(|e| e.about(format!("{} vs {}", args.reference.display(), args.test.display())))?;
    let report = MeshReport {
        reference: args.reference.clone(),
        test: args.test.clone(),
        reference_triangles: reference.triangle_count(),
        test_triangles: test.triangle_count(),
        samples_per_side: args.samples,
        error,
        load_seconds,
        seconds: start.elapsed().as_secs_f64(),
    };
    out.report(&report, || {
        let e = &report.error;
        let side = |name: &str, s: &lodbake_metrics::OneSidedError| {
            format!(
                "  {name}: Hausdorff {:.4}%, mean {:.4}%, RMS {:.4}% of the diagonal, normals {:.2} deg",
                100.0 * s.hausdorff_rel,
                100.0 * s.mean_rel,
                100.0 * s.rms_rel,
                s.normal_angle_mean_deg
            )
        };
        format!(
            "{} ({} triangles) vs {} ({} triangles), {} samples per side, diagonal {:.4}\n{}\n{}\n  symmetric: Hausdorff {:.6} ({:.4}%), mean {:.6} ({:.4}%), RMS {:.6} ({:.4}%), normals {:.2} deg",
            report.reference.display(),
            report.reference_triangles,
            report.test.display(),
            report.test_triangles,
            report.samples_per_side,
            e.reference_diagonal,
            side("reference -> test", &e.reference_to_test),
            side("test -> reference", &e.test_to_reference),
            e.hausdorff,
            100.0 * e.hausdorff_rel,
            e.mean,
            100.0 * e.mean_rel,
            e.rms,
            100.0 * e.rms_rel,
            e.normal_angle_mean_deg
        )
    })
}
