//! Release benchmark of the simplify stage against its goals (`cargo bench -p lodbake-simplify`):
//! 4M -> 500 triangles of the bumpy sphere in under 4 s on 2 cores, the single pass (one partition)
//! under 1.15x a bare `meshopt::simplify` call on the same buffers, and the partitioned stage on 2
//! threads at most 0.6x the single pass's wall time on 1 thread with at most 1.1x its RMS distance.
//! Prints wall times, peak memory (VmHWM, reset before each measured run), triangles reached,
//! meshoptimizer's error and a measured distance between the result and the true surface.
//!
//! The thread comparison is always wall-clock (CPU time adds the threads up), the best of
//! `LODBAKE_BENCH_REPEATS` runs (default 3) so that other work on a shared machine disturbs it less.

use lodbake_mesh::{Mesh, Vec3};
use lodbake_procedural::BumpySphere;
use lodbake_simplify::{NormalMode, SimplifyExtras, SimplifyOptions, Target, simplify_with};
use std::time::Instant;

const TARGET_TRIANGLES: usize = 500;
const GOAL_SECONDS: f64 = 4.0;
const GOAL_RATIO: f64 = 1.15;
const GOAL_THREAD_RATIO: f64 = 0.6;
const GOAL_RMS_RATIO: f64 = 1.1;

fn main() {
    let clock = if std::env::var_os("LODBAKE_BENCH_CPU_TIME").is_some_and(|v| v == "1") {
        "CPU time"
    } else {
        "wall-clock (LODBAKE_BENCH_CPU_TIME=1 for CPU time on a busy machine)"
    };
    println!("seconds are {clock}");
    let sphere = BumpySphere::default();
    // LODBAKE_BENCH_SIZES=4000000 runs one size.
    let sizes: Vec<usize> = std::env::var("LODBAKE_BENCH_SIZES")
        .ok()
        .map(|list| list.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![4_000_000, 1_000_000]);
    for input_triangles in sizes {
        let mesh = sphere.mesh(input_triangles);
        println!("\n== bumpy sphere, {} triangles -> {TARGET_TRIANGLES}", mesh.triangle_count());

        let (bare_triangles, bare_seconds) = measure(|| bare_meshopt_simplify(&mesh));
        println!("bare meshopt::simplify:      {bare_seconds:6.3} s, {} triangles", bare_triangles);

        // It updates the buffers in place: copies made before the clock starts, freed before the stage.
        let (update_triangles, update_seconds) = {
            let (mut indices, mut positions) = (mesh.indices.clone(), mesh.positions.clone());
            measure(|| bare_meshopt_simplify_with_update(&mut indices, &mut positions))
        };
        println!(
            "bare simplify_with_update:   {update_seconds:6.3} s, {update_triangles} triangles (the stage's call)"
        );

        compare_threads(&sphere, &mesh);

        let single = SimplifyExtras { partitions: 1, ..Default::default() };
        reset_peak_memory();
        let ((low, report), seconds) = measure(|| {
            simplify_with(&mesh, Target::Triangles(TARGET_TRIANGLES), &SimplifyOptions::default(), &single)
                .unwrap()
        });
        let peak = peak_memory_mib();
        let ratio = seconds / bare_seconds;
        println!(
            "stage, single pass:         {seconds:6.3} s (goal < {GOAL_SECONDS} s: {}), peak {peak:.0} MiB, \
             {} triangles (peak resident memory of the process, input mesh included)",
            verdict(seconds < GOAL_SECONDS),
            report.output_triangles,
        );
        println!(
            "stage / bare meshopt::simplify = {ratio:.3} (goal < {GOAL_RATIO}: {})",
            verdict(ratio < GOAL_RATIO)
        );
        print_quality("single pass", &sphere, &mesh, &low, report.error_rel);

        for (name, options) in [
            ("keep input positions", SimplifyOptions { keep_input_positions: true, ..Default::default() }),
            ("normals carried", SimplifyOptions { normals: NormalMode::Carry, ..Default::default() }),
        ] {
            let ((low, report), seconds) = measure(|| {
                simplify_with(&mesh, Target::Triangles(TARGET_TRIANGLES), &options, &single).unwrap()
            });
            println!("{name:<27} {seconds:6.3} s, {} triangles", report.output_triangles);
            print_quality(name, &sphere, &mesh, &low, report.error_rel);
        }
    }
}

/// The single pass on 1 thread against the default (partitioned) stage on 1 and 2 threads: best
/// wall-clock of the repeats, the ratios to the goals, and the distances of each result.
fn compare_threads(sphere: &BumpySphere, mesh: &Mesh) {
    let repeats: usize =
        std::env::var("LODBAKE_BENCH_REPEATS").ok().and_then(|r| r.parse().ok()).unwrap_or(3).max(1);
    let target = Target::Triangles(TARGET_TRIANGLES);
    let run = |threads: usize, partitions: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let extras = SimplifyExtras { partitions, ..Default::default() };
        let (mut best, mut cpu) = (f64::MAX, f64::MAX);
        let mut result = None;
        for _ in 0..repeats {
            let (start, cpu_start) = (Instant::now(), process_cpu_seconds());
            let out =
                pool.install(|| simplify_with(mesh, target, &SimplifyOptions::default(), &extras).unwrap());
            best = best.min(start.elapsed().as_secs_f64());
            cpu = cpu.min(process_cpu_seconds() - cpu_start);
            result = Some(out);
        }
        // CPU time of all threads: the work done, which a busy machine disturbs less than wall time.
        println!(
            "  ({threads} thread(s), partitions option {partitions}: {cpu:.2} s CPU time, best of {repeats})"
        );
        let (low, report) = result.unwrap();
        (low, report, best)
    };
    let (single_low, single_report, single_seconds) = run(1, 1);
    println!(
        "single pass, 1 thread:      {single_seconds:6.3} s wall (best of {repeats}), {} triangles",
        single_report.output_triangles
    );
    let single_rms = print_quality("single pass", sphere, mesh, &single_low, single_report.error_rel);
    let (_, one_report, one_seconds) = run(1, 0);
    println!(
        "default, {} partitions, 1 thread: {one_seconds:6.3} s wall ({:.3} s in the partitions)",
        one_report.partitions, one_report.partition_seconds
    );
    let (low, report, two_seconds) = run(2, 0);
    println!(
        "default, {} partitions, 2 threads: {two_seconds:6.3} s wall ({:.3} s in the partitions), {} triangles, \
         {} shared vertices",
        report.partitions,
        report.partition_seconds,
        report.output_triangles,
        report.partition_shared_vertices
    );
    let rms = print_quality("partitioned", sphere, mesh, &low, report.error_rel);
    let (time_ratio, rms_ratio) = (two_seconds / single_seconds, rms / single_rms);
    println!(
        "2 threads / single pass on 1 thread = {time_ratio:.3} (goal <= {GOAL_THREAD_RATIO}: {}); \
         2 threads / 1 thread, same partitions = {:.3}; RMS ratio {rms_ratio:.3} (goal <= {GOAL_RMS_RATIO}: {})",
        verdict(time_ratio <= GOAL_THREAD_RATIO),
        two_seconds / one_seconds,
        verdict(rms_ratio <= GOAL_RMS_RATIO)
    );

    let fitted = SimplifyExtras { fit_passes: 3, ..Default::default() };
    let start = Instant::now();
    let (low, report) = simplify_with(mesh, target, &SimplifyOptions::default(), &fitted).unwrap();
    println!(
        "default + 3 fitting passes: {:6.3} s wall ({:.3} s fitting), sampled RMS {:.3}% -> {:.3}%",
        start.elapsed().as_secs_f64(),
        report.fit_seconds,
        report.fit_rms_before_rel * 100.0,
        report.fit_rms_after_rel * 100.0
    );
    print_quality("fitted", sphere, mesh, &low, report.error_rel);
}

/// meshoptimizer alone, on the buffers the stage gets (the sphere is welded already), no error bound.
fn bare_meshopt_simplify(mesh: &Mesh) -> usize {
    let adapter = meshopt::VertexDataAdapter::new(
        meshopt::typed_to_bytes(&mesh.positions),
        std::mem::size_of::<Vec3>(),
        0,
    )
    .unwrap();
    let indices = meshopt::simplify(
        &mesh.indices,
        &adapter,
        3 * TARGET_TRIANGLES,
        f32::MAX,
        meshopt::SimplifyOptions::None,
        None,
    );
    indices.len() / 3
}

/// The call the stage makes (position-only, RegularizeLight, no error bound).
fn bare_meshopt_simplify_with_update(indices: &mut [u32], positions: &mut [Vec3]) -> usize {
    let count = meshopt::simplify_with_update(
        indices,
        bytemuck::cast_slice_mut(positions),
        &mut [],
        &[],
        0,
        None,
        3 * TARGET_TRIANGLES,
        f32::MAX,
        meshopt::SimplifyOptions::ErrorAbsolute | meshopt::SimplifyOptions::RegularizeLight,
        None,
    );
    count / 3
}

/// Distances between the result and the analytic surface, relative to the diagonal: from a sample of
/// the input's vertices (which lie on the surface) to the nearest point of the result, and from points
/// spread over the result's triangles radially to the surface (an upper bound of their distance).
/// Returns the input->result RMS, in % of the diagonal.
fn print_quality(name: &str, sphere: &BumpySphere, high: &Mesh, low: &Mesh, error_rel: f32) -> f64 {
    let diagonal = high.bounds().diagonal() as f64;
    let step = (high.vertex_count() / 20_000).max(1);
    let high_to_low: Vec<f64> = high
        .positions
        .iter()
        .step_by(step)
        .map(|&p| {
            (0..low.triangle_count())
                .map(|t| distance_to_triangle(p, low.triangle_positions(t)))
                .fold(f64::MAX, f64::min)
        })
        .collect();
    let mut low_to_high = Vec::new();
    for t in 0..low.triangle_count() {
        let [a, b, c] = low.triangle_positions(t);
        const N: usize = 8;
        for i in 0..=N {
            for j in 0..=N - i {
                let (u, v) = (i as f32 / N as f32, j as f32 / N as f32);
                let p = a + (b - a) * u + (c - a) * v;
                low_to_high.push((p - sphere.surface_point(p)).length() as f64);
            }
        }
    }
    let rms = |d: &[f64]| (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt() / diagonal * 100.0;
    let max = |d: &[f64]| d.iter().cloned().fold(0.0, f64::max) / diagonal * 100.0;
    println!(
        "  {name}: input->result RMS {:.3}% max {:.3}%; result->surface RMS {:.3}% max {:.3}% of diagonal; \
         meshopt error {:.3}%",
        rms(&high_to_low),
        max(&high_to_low),
        rms(&low_to_high),
        max(&low_to_high),
        error_rel * 100.0
    );
    rms(&high_to_low)
}

/// Distance from `p` to the triangle (closest-point regions of Ericson, Real-Time Collision Detection 5.1.5).
fn distance_to_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length() as f64;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length() as f64;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).length() as f64;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length() as f64;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).length() as f64;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).length() as f64;
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).length() as f64
}

/// Runs `f` and returns its value and its seconds: wall-clock, or with `LODBAKE_BENCH_CPU_TIME=1` this
/// process's CPU time, which a busy shared machine disturbs far less (everything measured with it is
/// single-threaded).
fn measure<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let use_cpu_time = std::env::var_os("LODBAKE_BENCH_CPU_TIME").is_some_and(|v| v == "1");
    let (start, cpu_start) = (Instant::now(), process_cpu_seconds());
    let value = f();
    let seconds =
        if use_cpu_time { process_cpu_seconds() - cpu_start } else { start.elapsed().as_secs_f64() };
    (value, seconds)
}

/// User + system CPU time of this process, from /proc/self/stat (fields 14 and 15, in clock ticks of
/// 1/100 s on Linux).
fn process_cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name, which may itself contain spaces.
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (ticks(11) + ticks(12)) / 100.0
}

fn verdict(ok: bool) -> &'static str {
    if ok { "met" } else { "MISSED" }
}

/// Resets the kernel's peak resident set size of this process (Linux `clear_refs` value 5).
fn reset_peak_memory() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn peak_memory_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|line| line.strip_prefix("VmHWM:"))
        .and_then(|kib| kib.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kib| kib / 1024.0)
}
