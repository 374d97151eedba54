//! Release benchmark of the tangent stage (`cargo bench -p lodbake-tangent`): both modes on the
//! 1M-triangle relief plane (UVs and analytic normals), against a bare `bevy_mikktspace` call on the
//! same buffers. Goals: per-vertex under 1 s (bare bevy_mikktspace measured 2.6 s on this machine), and
//! MikkTSpace mode within a few percent of bare bevy_mikktspace (what it adds: checks, the report's
//! triangle classification and the vertex split). Prints wall times (best of a few runs), ratios, the
//! per-vertex mode on one thread (its rayon speed-up and its bit-identical output), and peak memory.

#[path = "../tests/common/mod.rs"]
mod common;

use lodbake_mesh::Mesh;
use lodbake_procedural::ReliefPlane;
use lodbake_tangent::{TangentMode, TangentReport, generate_tangents};
use std::time::Instant;

const TRIANGLES: usize = 1_000_000;
const PER_VERTEX_GOAL_SECONDS: f64 = 1.0;
const MIKKTSPACE_OVERHEAD_GOAL: f64 = 1.10;

fn main() {
    let input = ReliefPlane::default().mesh(TRIANGLES);
    let threads = rayon::current_num_threads();
    println!(
        "relief plane: {} triangles, {} vertices, {threads} rayon threads",
        input.triangle_count(),
        input.vertex_count()
    );

    let bare = best_of(2, || {
        let start = Instant::now();
        std::hint::black_box(common::bevy_mikktspace_corners(&input));
        start.elapsed().as_secs_f64()
    });
    println!("bare bevy_mikktspace (per corner):  {bare:6.3} s");

    let (mikk, mikk_report) = run_mode(&input, TangentMode::MikkTSpace, 2);
    println!(
        "mikktspace mode:                    {mikk:6.3} s  = {:.3} x bare (goal < {MIKKTSPACE_OVERHEAD_GOAL}: {}), \
         {} vertices split",
        mikk / bare,
        verdict(mikk / bare < MIKKTSPACE_OVERHEAD_GOAL),
        mikk_report.vertices_split
    );

    let (per_vertex, report) = run_mode(&input, TangentMode::PerVertex, 3);
    println!(
        "per-vertex mode:                    {per_vertex:6.3} s  (goal < {PER_VERTEX_GOAL_SECONDS} s: {}) \
         = {:.3} x bare bevy_mikktspace, {:.1} x faster",
        verdict(per_vertex < PER_VERTEX_GOAL_SECONDS),
        per_vertex / bare,
        bare / per_vertex
    );

    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let (one_thread, _) = pool.install(|| run_mode(&input, TangentMode::PerVertex, 2));
    println!(
        "per-vertex mode, 1 thread:          {one_thread:6.3} s  ({:.2} x speed-up on {threads} threads)",
        one_thread / per_vertex
    );
    let identical = tangent_bits(&input, TangentMode::PerVertex)
        == pool.install(|| tangent_bits(&input, TangentMode::PerVertex));
    println!("per-vertex output identical on 1 and {threads} threads: {}", verdict(identical));
    let validate = best_of(2, || {
        let start = Instant::now();
        input.validate().unwrap();
        start.elapsed().as_secs_f64()
    });
    println!("(for scale: Mesh::validate alone takes {validate:.3} s; the stage checks only what it needs)");
    println!("report: {}", serde_json::to_string(&report).unwrap());
    println!("peak memory (VmHWM): {:.0} MiB", peak_memory_mib());
}

/// Best wall time of `runs` runs of `mode` on a fresh copy of `input` (the copy is not timed), and the
/// last report.
fn run_mode(input: &Mesh, mode: TangentMode, runs: usize) -> (f64, TangentReport) {
    let mut report = None;
    let seconds = best_of(runs, || {
        let mut mesh = input.clone();
        let start = Instant::now();
        report = Some(generate_tangents(&mut mesh, mode).unwrap());
        start.elapsed().as_secs_f64()
    });
    (seconds, report.unwrap())
}

fn tangent_bits(input: &Mesh, mode: TangentMode) -> (Vec<[u32; 4]>, Vec<u32>) {
    let mut mesh = input.clone();
    generate_tangents(&mut mesh, mode).unwrap();
    let bits = mesh.tangents.unwrap().iter().map(|t| t.to_array().map(f32::to_bits)).collect();
    (bits, mesh.indices)
}

fn best_of(runs: usize, mut once: impl FnMut() -> f64) -> f64 {
    (0..runs).map(|_| once()).fold(f64::INFINITY, f64::min)
}

fn verdict(ok: bool) -> &'static str {
    if ok { "ok" } else { "MISSED" }
}

/// Peak resident memory of this process (VmHWM), MiB; 0 where /proc is unavailable.
fn peak_memory_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .unwrap_or(0.0);
    kib / 1024.0
}
