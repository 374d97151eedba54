//! Release benchmark of the goal: a 4M-triangle bumpy sphere baked onto its 500-triangle
//! simplification, 2048^2, 4 samples per texel (about 16.7M rays at full coverage), default options.
//! Prints BVH build time, Mrays/s, total bake time and peak memory, with ratios against the goals
//! (>= 3 Mrays/s, < 10 s on a 2-core machine; Blender: 10 s, 2.7 GB).
//!
//! `cargo bench -p lodbake-bake --bench bake_4m`

#[path = "../tests/support/mod.rs"]
mod support;

use lodbake_bake::NoProgress;
use lodbake_bake::{BakeOptions, bake_maps};
use lodbake_procedural::BumpySphere;
use std::time::Instant;

const GOAL_MRAYS_PER_SECOND: f64 = 3.0;
const GOAL_SECONDS: f64 = 10.0;

/// Peak resident memory of this process so far (VmHWM), in MiB.
fn peak_memory_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(f64::NAN);
    kib / 1024.0
}

/// CPU time of this process so far (user + system, all threads), in seconds: unlike wall time, it does
/// not grow when other processes share the cores.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are the 12th and 13th, in ticks.
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (ticks(11) + ticks(12)) / 100.0
}

fn main() {
    let threads = rayon::current_num_threads();
    let start = Instant::now();
    let high = BumpySphere::default().mesh(4_000_000);
    let generate_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let low = support::low_poly(&high, 500, 2048);
    let low_seconds = start.elapsed().as_secs_f64();
    let memory_before = peak_memory_mib();
    println!(
        "high {} triangles (generated in {generate_seconds:.2} s), low {} triangles with atlas and tangents \
         ({low_seconds:.2} s); {threads} threads; peak memory before the bake {memory_before:.0} MiB",
        high.triangle_count(),
        low.triangle_count()
    );

    let options = BakeOptions::default();
    let cpu_before = cpu_seconds();
    let out = bake_maps(&high, &low, &options, &NoProgress).expect("bake");
    let bake_cpu_seconds = cpu_seconds() - cpu_before;
    let r = &out.report;
    let t = &r.timings;
    let peak = peak_memory_mib();
    println!(
        "bake {}^2 x {} samples: {} texels covered ({:.1}%), {} rays, {} misses ({:.4}%), {} unresolved",
        r.size,
        r.samples_per_texel,
        r.texels_covered,
        100.0 * r.coverage_fraction,
        r.rays,
        r.misses,
        100.0 * r.miss_fraction,
        r.unresolved
    );
    println!(
        "cage {:.4} ({:.2}% of diagonal), max distance {:.4} ({:.2}%), measured in {:.3} s",
        r.cage_distance,
        100.0 * r.cage_distance_rel,
        r.max_distance,
        100.0 * r.max_distance_rel,
        t.distances_seconds
    );
    println!(
        "phases: BVH build {:.2} s, rays {:.2} s, dilation {:.3} s, encode {:.3} s",
        t.bvh_build_seconds, t.rays_seconds, t.dilation_seconds, t.encode_seconds
    );
    println!(
        "rays: {:.2} Mrays/s (goal >= {GOAL_MRAYS_PER_SECOND}: x{:.2}); total bake {:.2} s (goal < {GOAL_SECONDS} s: \
         x{:.2} of the budget); peak memory {peak:.0} MiB (VmHWM, whole process; Blender 2.7 GB)",
        t.mrays_per_second,
        t.mrays_per_second / GOAL_MRAYS_PER_SECOND,
        t.total_seconds,
        t.total_seconds / GOAL_SECONDS
    );
    // On a shared machine wall times stretch and CPU time does not: with the BVH build single-threaded
    // and the rest on all threads, an idle machine needs between cpu / threads and cpu seconds.
    println!(
        "bake CPU time {bake_cpu_seconds:.2} s on {threads} threads ({:.3} CPU-s per million rays); wall / CPU \
         = {:.2} (about 1/{threads} = {:.2} on free cores: above that, the wall figures include waiting)",
        bake_cpu_seconds / (r.rays as f64 / 1e6),
        t.total_seconds / bake_cpu_seconds,
        1.0 / threads as f64
    );
}
