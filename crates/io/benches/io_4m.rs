//! Load/save speed and peak memory on a 4M-triangle bumpy sphere (positions + normals), against the
//! goals of the I/O issue: load a 4M-triangle GLB in under 1 s, a binary PLY in under 2 s, with peak
//! memory under 2.5x the mesh's raw size.
//!
//! `cargo bench -p lodbake-io --bench io_4m` (set `LODBAKE_BENCH_TRIANGLES` for another size).
//! Each load runs in a child process of this binary, so that its peak resident memory (VmHWM from
//! /proc/self/status) is the load's own, not the generator's.

use lodbake_io::{load, save};
use lodbake_procedural::BumpySphere;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// Set in the child process: the file to load.
const CHILD_ENV: &str = "LODBAKE_IO_BENCH_LOAD";

fn vm_hwm_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap_or("VmHWM: 0 kB");
    line.split_whitespace().nth(1).and_then(|kb| kb.parse::<u64>().ok()).unwrap_or(0) * 1024
}

/// User + system CPU time of this process so far (fields 14 and 15 of /proc/self/stat, in ticks of
/// 1/100 s): on a shared machine, wall time also counts the other processes.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The command name (field 2) may hold spaces; count fields after its closing parenthesis.
    let fields: Vec<&str> = stat.rsplit_once(')').map_or("", |(_, rest)| rest).split_whitespace().collect();
    let ticks = |k: usize| fields.get(k).and_then(|t| t.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// Child: load one file and print "wall_seconds cpu_seconds peak_bytes triangles".
fn child(path: &Path) {
    let start = Instant::now();
    let loaded = load(path).unwrap_or_else(|e| panic!("{e}"));
    let seconds = start.elapsed().as_secs_f64();
    println!("{seconds} {} {} {}", cpu_seconds(), vm_hwm_bytes(), loaded.mesh.triangle_count());
}

fn main() {
    if let Ok(path) = std::env::var(CHILD_ENV) {
        return child(Path::new(&path));
    }
    let triangles: usize =
        std::env::var("LODBAKE_BENCH_TRIANGLES").ok().and_then(|t| t.parse().ok()).unwrap_or(4_000_000);
    let dir = std::env::temp_dir().join(format!("lodbake-io-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();

    let start = Instant::now();
    let mesh = BumpySphere::default().mesh(triangles);
    let generate_seconds = start.elapsed().as_secs_f64();
    // Raw size: the vectors a Mesh holds (positions and normals 12 bytes per vertex, 4 per index).
    let raw_bytes = (mesh.vertex_count() * 24 + mesh.indices.len() * 4) as f64;
    println!(
        "bumpy sphere: {} triangles, {} vertices, raw {:.1} MB; generated in {generate_seconds:.3} s \
         ({} threads)",
        mesh.triangle_count(),
        mesh.vertex_count(),
        raw_bytes / 1e6,
        rayon_threads()
    );

    let goals = [("glb", 1.0), ("ply", 2.0)];
    let mut paths = Vec::new();
    for (ext, _) in goals {
        let path = dir.join(format!("sphere.{ext}"));
        let start = Instant::now();
        let report = save(&path, &mesh).unwrap();
        println!(
            "save {ext}: {:.3} s, {:.1} MB",
            start.elapsed().as_secs_f64(),
            report.bytes_written as f64 / 1e6
        );
        paths.push(path);
    }
    drop(mesh);

    let mut all_met = true;
    for ((ext, goal_seconds), path) in goals.iter().zip(&paths) {
        let output = Command::new(std::env::current_exe().unwrap()).env(CHILD_ENV, path).output().unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let text = String::from_utf8(output.stdout).unwrap();
        let fields: Vec<f64> = text.split_whitespace().map(|f| f.parse().unwrap()).collect();
        let (seconds, cpu, peak) = (fields[0], fields[1], fields[2]);
        let ratio = peak / raw_bytes;
        let met = seconds < *goal_seconds && ratio < 2.5;
        all_met &= met;
        println!(
            "load {ext}: {seconds:.3} s wall, {cpu:.2} s CPU (goal < {goal_seconds} s: {:.2}x of it), \
             peak memory {:.1} MB = {ratio:.2}x raw (goal < 2.5x){}",
            seconds / goal_seconds,
            peak / 1e6,
            if met { "" } else { "  MISSED" }
        );
    }
    println!("{}", if all_met { "all goals met" } else { "some goals missed" });
    std::fs::remove_dir_all(&dir).unwrap();
}

fn rayon_threads() -> String {
    std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| {
        std::thread::available_parallelism().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
    })
}
