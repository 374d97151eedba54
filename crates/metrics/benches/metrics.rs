//! Release benchmark of the metrics on demo-sized inputs: `cargo bench -p lodbake-metrics`.
//!
//! - Image metrics (PSNR + SSIM + FLIP, and the heat map) of two 1024² renders-like images.
//! - Geometric error of the demo's 4M-triangle bumpy sphere against its 500-triangle simplification,
//!   200 000 samples per side.
//!
//! Prints wall seconds, CPU seconds (user + system, all threads: on a shared machine the wall time
//! depends on the neighbours, the CPU time much less), peak memory (VmHWM) and the ratio to the goal:
//! the whole demo has 30 s on 2 cores, so the metrics should take a few seconds at most (goals below,
//! in wall seconds).

use image::{Rgba, RgbaImage};
use lodbake_mesh::Mesh;
use lodbake_metrics::{GeometricErrorOptions, ImageMetricsOptions, compare_images, geometric_error};
use lodbake_procedural::BumpySphere;
use std::time::Instant;

const IMAGE_GOAL_SECONDS: f64 = 1.0;
const GEOMETRY_GOAL_SECONDS: f64 = 3.0;

fn main() {
    let threads = rayon::current_num_threads();
    println!("lodbake-metrics bench ({threads} threads)");

    let (reference, test) = (render_like(1024, 0), render_like(1024, 3));
    let (start, cpu_start) = (Instant::now(), cpu_seconds());
    let comparison = compare_images(&reference, &test, &ImageMetricsOptions::default()).unwrap();
    let (compare_seconds, compare_cpu) = (start.elapsed().as_secs_f64(), cpu_seconds() - cpu_start);
    let start = Instant::now();
    let heatmap = comparison.heatmap();
    let heatmap_seconds = start.elapsed().as_secs_f64();
    let m = comparison.metrics;
    println!(
        "image 1024x1024, {} foreground px: PSNR {:.2} dB, SSIM {:.4}, FLIP mean {:.4} p95 {:.4}",
        m.foreground_pixels, m.psnr_db, m.ssim, m.flip_mean, m.flip_p95
    );
    println!(
        "  compare_images {compare_seconds:.3} s, CPU {compare_cpu:.2} s (goal {IMAGE_GOAL_SECONDS} s: {:.2}x), \
         heatmap {heatmap_seconds:.3} s ({}x{})",
        compare_seconds / IMAGE_GOAL_SECONDS,
        heatmap.width(),
        heatmap.height()
    );

    let start = Instant::now();
    let high = BumpySphere::default().mesh(4_000_000);
    let generate_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let low = simplified(&high, 500);
    let simplify_seconds = start.elapsed().as_secs_f64();
    println!(
        "mesh: {} -> {} triangles (generated in {generate_seconds:.2} s, simplified in {simplify_seconds:.2} s)",
        high.triangle_count(),
        low.triangle_count()
    );
    let options = GeometricErrorOptions::default();
    let (start, cpu_start) = (Instant::now(), cpu_seconds());
    let e = geometric_error(&high, &low, &options).unwrap();
    let (geometry_seconds, geometry_cpu) = (start.elapsed().as_secs_f64(), cpu_seconds() - cpu_start);
    println!(
        "geometric error, {} samples per side: Hausdorff {:.4}% of diagonal, mean {:.4}%, RMS {:.4}%, normals {:.2} deg",
        options.samples_per_side,
        100.0 * e.hausdorff_rel,
        100.0 * e.mean_rel,
        100.0 * e.rms_rel,
        e.normal_angle_mean_deg
    );
    println!(
        "  high->low: Hausdorff {:.4}% RMS {:.4}%; low->high: Hausdorff {:.4}% RMS {:.4}%",
        100.0 * e.reference_to_test.hausdorff_rel,
        100.0 * e.reference_to_test.rms_rel,
        100.0 * e.test_to_reference.hausdorff_rel,
        100.0 * e.test_to_reference.rms_rel
    );
    println!(
        "  geometric_error {geometry_seconds:.3} s, CPU {geometry_cpu:.2} s (goal {GEOMETRY_GOAL_SECONDS} s: {:.2}x)",
        geometry_seconds / GEOMETRY_GOAL_SECONDS
    );
    println!("peak memory (VmHWM): {}", peak_memory());
}

/// A 1024² stand-in for a render: a shaded, striped disc on a transparent background, shifted by
/// `offset` pixels so two of them differ the way two renders of slightly different meshes do.
fn render_like(size: u32, offset: u32) -> RgbaImage {
    let centre = size as f32 / 2.0;
    RgbaImage::from_fn(size, size, |x, y| {
        let (dx, dy) = ((x + offset) as f32 - centre, y as f32 - centre);
        let r = (dx * dx + dy * dy).sqrt() / (0.4 * size as f32);
        if r > 1.0 {
            return Rgba([0, 0, 0, 0]);
        }
        let shade = ((1.0 - r * r).sqrt() * 200.0) as u8;
        let stripes = if ((x + offset) / 16 + y / 16).is_multiple_of(2) { 40 } else { 0 };
        Rgba([shade.saturating_add(stripes), shade, shade / 2 + 30, 255])
    })
}

/// `triangles` triangles of `mesh` by meshoptimizer's edge collapse (position only), compacted.
fn simplified(mesh: &Mesh, triangles: usize) -> Mesh {
    let adapter =
        meshopt::VertexDataAdapter::new(bytemuck::cast_slice(&mesh.positions), 12, 0).expect("packed Vec3");
    // A loose error bound: with a tight one meshoptimizer stops far above a few hundred triangles.
    let indices =
        meshopt::simplify(&mesh.indices, &adapter, 3 * triangles, 1.0, meshopt::SimplifyOptions::None, None);
    let mut low = mesh.clone();
    low.indices = indices;
    low.remove_unreferenced_vertices();
    low
}

/// User + system time of this process, all threads, from /proc/self/stat (in clock ticks of 1/100 s,
/// Linux's USER_HZ).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are the 12th and 13th of them.
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or_default().split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

fn peak_memory() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .map(|l| l.split_whitespace().skip(1).collect::<Vec<_>>().join(" "))
        })
        .unwrap_or_else(|| "unknown".into())
}
