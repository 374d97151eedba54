//! Release timings of `build_atlas` against the budgets (a 500-triangle mesh well under a second; issue
//! 16: 100k triangles under 2 s, 1M under 20 s, with no flips and no overlaps), with the quality
//! figures, on the 500-triangle bumpy sphere and on 2k, 20k, 100k and 1M-triangle versions.
//! `cargo bench -p lodbake-uv`.

#[path = "../tests/common/mod.rs"]
mod common;

use lodbake_uv::{AtlasOptions, build_atlas};
use std::time::Instant;

fn main() {
    let sphere = lodbake_procedural::BumpySphere::default();
    let cases = [
        ("bumpy sphere 500", common::bumpy_sphere_500()),
        ("bumpy sphere 2k", common::low_poly(&sphere.mesh(20_000), 2000)),
        ("bumpy sphere 20k", sphere.mesh(20_000)),
        ("bumpy sphere 100k", sphere.mesh(100_000)),
        ("bumpy sphere 1M", sphere.mesh(1_000_000)),
    ];
    let options = AtlasOptions::default();
    for (name, mesh) in &cases {
        // The large ones take seconds: one run is steady enough.
        let runs = if mesh.triangle_count() > 50_000 { 1 } else { 5 };
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..runs {
            let started = Instant::now();
            let result = build_atlas(mesh, &options).expect("atlas");
            best = best.min(started.elapsed().as_secs_f64());
            last = Some(result);
        }
        let (atlas, report) = last.unwrap();
        let started = Instant::now();
        lodbake_uv::measure_atlas(&atlas, options.resolution);
        let measuring = started.elapsed().as_secs_f64();
        let q = &report.quality;
        println!(
            "{name}: {} triangles, best of {runs}: {:.1} ms, of which measuring {:.1} ms; {} charts, \
             utilisation {:.3} (goal >= 0.6), L2 stretch mean {:.4} (goal < 1.2) max {:.3}, flipped {}, \
             overlapping pairs {}, min gap {:.2} / border {:.2} texels (padding {})",
            report.triangles,
            best * 1e3,
            measuring * 1e3,
            q.charts,
            q.utilisation,
            q.mean_l2_stretch,
            q.max_l2_stretch,
            q.flipped_triangles,
            q.overlapping_chart_pairs,
            q.min_chart_gap_texels.unwrap_or(f64::NAN),
            q.min_border_gap_texels,
            options.padding_texels,
        );
    }
}
