//! Release benchmark of the default `lodbake demo`: a generated 4M-triangle bumpy sphere simplified to
//! 500 triangles, atlas, MikkTSpace tangents, a 2048^2 bake with 4 samples per texel, renders of 4 views
//! and every metric. Prints wall time and peak resident memory per stage (as the demo measures them:
//! VmHWM reset before each stage) and the totals against the goals: under 30 s and 3 GB on 2 cores.
//!
//!     cargo bench -p lodbake --bench demo

use std::process::Command;
use std::time::Instant;

const GOAL_SECONDS: f64 = 30.0;
const GOAL_PEAK_BYTES: f64 = 3e9;

fn main() {
    let out = std::env::temp_dir().join(format!("lodbake-bench-demo-{}", std::process::id()));
    let start = Instant::now();
    let result = Command::new(env!("CARGO_BIN_EXE_lodbake"))
        .args(["--json", "demo", "-o"])
        .arg(&out)
        .output()
        .expect("cannot start lodbake");
    let process_seconds = start.elapsed().as_secs_f64();
    if !result.status.success() {
        panic!("lodbake demo failed: {}", String::from_utf8_lossy(&result.stderr));
    }
    let report: serde_json::Value =
        serde_json::from_slice(&result.stdout).expect("demo --json prints its report");
    let timings = &report["timings"];
    println!("lodbake demo, {} threads", std::thread::available_parallelism().map_or(0, |n| n.get()));
    println!("{:<26} {:>9} {:>10}", "stage", "seconds", "peak MiB");
    for stage in timings["stages"].as_array().expect("timings.stages") {
        println!(
            "{:<26} {:>9.3} {:>10.0}",
            stage["stage"].as_str().unwrap_or("?"),
            stage["seconds"].as_f64().unwrap_or(f64::NAN),
            stage["peak_memory_bytes"].as_f64().unwrap_or(f64::NAN) / (1 << 20) as f64
        );
    }
    let stages_seconds = timings["total_seconds"].as_f64().unwrap_or(f64::NAN);
    let peak = timings["peak_memory_bytes"].as_f64().unwrap_or(f64::NAN);
    println!(
        "stages {stages_seconds:.2} s, whole process {process_seconds:.2} s: {:.2} of the {GOAL_SECONDS} s goal",
        process_seconds / GOAL_SECONDS
    );
    println!("peak memory {:.2} GB: {:.2} of the 3 GB goal", peak / 1e9, peak / GOAL_PEAK_BYTES);
    let level = &report["levels"][0]["summary"];
    println!(
        "FLIP without map {:.4}, with map {:.4} (ratio {:.3}, goal <= 0.5); SSIM {:.4} -> {:.4}",
        level["flip_mean_without_map"].as_f64().unwrap_or(f64::NAN),
        level["flip_mean_with_map"].as_f64().unwrap_or(f64::NAN),
        level["flip_ratio_with_to_without"].as_f64().unwrap_or(f64::NAN),
        level["ssim_without_map"].as_f64().unwrap_or(f64::NAN),
        level["ssim_with_map"].as_f64().unwrap_or(f64::NAN)
    );
    let _ = std::fs::remove_dir_all(&out);
}
