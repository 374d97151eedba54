//! Release benchmark of how the demo's stages grow with the input (issue 16): generated bumpy spheres
//! of 1M, 4M and 16M triangles (and 50M with `--50m`), each written as a binary PLY by `lodbake
//! generate`, then `lodbake demo --input` on it (500 triangles, a 2048^2 map, 4 samples per texel, 4
//! views), each in its own process so that every peak is its own. Prints, per size and stage, wall
//! seconds and peak resident memory (the demo's per-stage VmHWM), then the growth exponent between
//! consecutive sizes (1.0: linear in the triangles), the peak bytes per input triangle, and the goals:
//! the 4M demo under 10 s, the 16M under 30 s and 3.5 GB, the 50M under 120 s and 12 GB, and no more
//! peak memory per triangle at 16M than at 4M.
//!
//!     cargo bench -p lodbake --bench scale [-- --50m]
//!
//! The inputs go to the system's temporary folder (16M: about 0.5 GB, 50M: 1.5 GB) and are removed.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// One demo run: the input's triangles, the whole process's seconds, and the stages' figures.
struct Run {
    /// The size asked for, in millions of triangles (the sphere's tessellation is close to it).
    millions: u64,
    triangles: u64,
    process_seconds: f64,
    peak_bytes: f64,
    stages: Vec<(String, f64, f64)>,
}

fn lodbake(args: &[&str]) -> serde_json::Value {
    let result =
        Command::new(env!("CARGO_BIN_EXE_lodbake")).args(args).output().expect("cannot start lodbake");
    if !result.status.success() {
        panic!("lodbake {} failed: {}", args.join(" "), String::from_utf8_lossy(&result.stderr));
    }
    serde_json::from_slice(&result.stdout).expect("--json prints a report")
}

fn demo(dir: &Path, triangles: u64) -> Run {
    let input = dir.join(format!("sphere-{triangles}.ply"));
    let input = input.to_str().expect("a UTF-8 temporary folder");
    let generated =
        lodbake(&["--json", "generate", "bumpy-sphere", "--triangles", &triangles.to_string(), "-o", input]);
    let out = dir.join(format!("demo-{triangles}"));
    let start = Instant::now();
    let report = lodbake(&[
        "--json",
        "demo",
        "--input",
        input,
        "--max-triangles",
        "100000000",
        "-o",
        out.to_str().expect("a UTF-8 temporary folder"),
    ]);
    let process_seconds = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_file(input);
    let _ = std::fs::remove_dir_all(&out);
    let timings = &report["timings"];
    let stages = (timings["stages"].as_array().expect("timings.stages").iter())
        .map(|s| {
            (
                s["stage"].as_str().unwrap_or("?").to_string(),
                s["seconds"].as_f64().unwrap_or(f64::NAN),
                s["peak_memory_bytes"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect();
    Run {
        millions: triangles / 1_000_000,
        triangles: generated["triangles"].as_u64().unwrap_or(triangles),
        process_seconds,
        peak_bytes: timings["peak_memory_bytes"].as_f64().unwrap_or(f64::NAN),
        stages,
    }
}

fn main() {
    let with_50m = std::env::args().any(|a| a == "--50m");
    let mut sizes = vec![1_000_000u64, 4_000_000, 16_000_000];
    if with_50m {
        sizes.push(50_000_000);
    }
    let dir = std::env::temp_dir().join(format!("lodbake-bench-scale-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("cannot create the temporary folder");
    let threads = std::thread::available_parallelism().map_or(0, |n| n.get());
    println!("lodbake demo --input (bumpy sphere -> 500 triangles, 2048^2 x 4 samples), {threads} threads");
    let mut runs: Vec<Run> = Vec::new();
    for &n in &sizes {
        let run = demo(&dir, n);
        println!(
            "\n{} triangles: {:.2} s, peak {:.2} GB",
            run.triangles,
            run.process_seconds,
            run.peak_bytes / 1e9
        );
        println!("  {:<26} {:>9} {:>10}", "stage", "seconds", "peak MiB");
        for (stage, seconds, peak) in &run.stages {
            println!("  {stage:<26} {seconds:>9.3} {:>10.0}", peak / (1 << 20) as f64);
        }
        runs.push(run);
    }
    let _ = std::fs::remove_dir_all(&dir);

    println!("\ngrowth exponent between sizes (seconds, peak memory; 1.0 = linear in the triangles)");
    for pair in runs.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let size = (b.triangles as f64 / a.triangles as f64).ln();
        let exponent = |x: f64, y: f64| (y / x).ln() / size;
        println!(
            "  {}M -> {}M: whole {:.2}, peak {:.2}",
            a.millions,
            b.millions,
            exponent(a.process_seconds, b.process_seconds),
            exponent(a.peak_bytes, b.peak_bytes)
        );
        for ((stage, sa, _), (_, sb, _)) in a.stages.iter().zip(&b.stages) {
            println!("    {stage:<24} {:.2}", exponent(*sa, *sb));
        }
    }
    println!("\npeak bytes per input triangle");
    for run in &runs {
        println!("  {}M: {:.0}", run.millions, run.peak_bytes / run.triangles as f64);
    }
    println!("\ngoals (this 2-core machine, idle)");
    let find = |m: u64| runs.iter().find(|r| r.millions == m / 1_000_000);
    let verdict = |ok: bool| if ok { "met" } else { "missed" };
    for (m, seconds, gb) in
        [(4_000_000u64, 10.0, f64::INFINITY), (16_000_000, 30.0, 3.5), (50_000_000, 120.0, 12.0)]
    {
        if let Some(run) = find(m) {
            let ok = run.process_seconds < seconds && run.peak_bytes / 1e9 < gb;
            let memory_goal = if gb.is_finite() { format!(" (goal < {gb} GB)") } else { String::new() };
            println!(
                "  {}M: {:.1} s (goal < {seconds} s), {:.2} GB{memory_goal}: {}",
                m / 1_000_000,
                run.process_seconds,
                run.peak_bytes / 1e9,
                verdict(ok)
            );
        }
    }
    if let (Some(four), Some(sixteen)) = (find(4_000_000), find(16_000_000)) {
        let per = |r: &Run| r.peak_bytes / r.triangles as f64;
        println!(
            "  peak per triangle 16M / 4M: {:.2} (goal <= 1): {}",
            per(sixteen) / per(four),
            verdict(per(sixteen) <= per(four))
        );
    }
}
