//! Atomic outputs under `kill -9`: a `lodbake bake` killed midway leaves no file under its final names
//! (at most a `.NAME.tmp-PID` temporary, reported here), a bake killed late leaves only complete files
//! (the maps, written first, byte-identical to a full run's; the `.glb`, written last, only with both
//! maps), and a full run afterwards writes all three files, byte-identical to the first full run
//! (which ran on 2 threads, the last on 1: the bake is deterministic whatever the thread count).

use crate::common::{command, lodbake_ok, scratch};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The files a bake to `baked.glb` writes, in the order it renames them into place.
const OUTPUTS: [&str; 3] = ["baked_normal.png", "baked_height.png", "baked.glb"];

fn bake_command(dir: &Path, threads: u32) -> Command {
    let mut command = command();
    command
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .args([
            "--quiet",
            "bake",
            "--high",
            "high.ply",
            "--low",
            "low.glb",
            "--size",
            "1024",
            "-o",
            "baked.glb",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    command
}

/// Starts a bake and kills it (SIGKILL) after `delay`; returns whether it had finished by then and the
/// names of the temporaries it left.
fn bake_killed_after(dir: &Path, delay: Duration) -> (bool, Vec<String>) {
    let mut child = bake_command(dir, 2).spawn().unwrap();
    std::thread::sleep(delay);
    let finished = child.try_wait().unwrap().is_some();
    if !finished {
        child.kill().unwrap();
        child.wait().unwrap();
    }
    let temporaries = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    (finished, temporaries)
}

fn remove_outputs(dir: &Path) {
    for name in OUTPUTS {
        let _ = std::fs::remove_file(dir.join(name));
    }
}

#[test]
fn a_killed_bake_leaves_no_output_under_its_final_names() {
    let dir = scratch("bake");
    let arg = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // 300k triangles onto 500 at 1024^2: about 2.5 s of baking in the test profile, long enough to
    // kill in the middle, short enough for CI.
    lodbake_ok(&["generate", "bumpy-sphere", "--triangles", "300000", "-o", &arg("high.ply")]);
    lodbake_ok(&["simplify", &arg("high.ply"), "--target", "500", "-o", &arg("low.ply")]);
    lodbake_ok(&["uv", &arg("low.ply"), "-o", &arg("low_uv.glb")]);
    lodbake_ok(&["tangents", &arg("low_uv.glb"), "-o", &arg("low.glb")]);

    // A full run: the reference files and how long a bake takes here.
    let start = Instant::now();
    assert!(bake_command(&dir, 2).status().unwrap().success());
    let full = start.elapsed();
    let reference: Vec<Vec<u8>> = OUTPUTS.iter().map(|n| std::fs::read(dir.join(n)).unwrap()).collect();
    remove_outputs(&dir);

    // Killed halfway (the rays are being cast): nothing under a final name.
    let (finished, temporaries) = bake_killed_after(&dir, full / 2);
    assert!(!finished, "the bake finished within half of {full:?}: nothing was interrupted");
    for name in OUTPUTS {
        assert!(!dir.join(name).exists(), "{name} exists after a bake killed at {:?} of {full:?}", full / 2);
    }
    eprintln!("killed at {:?} of {full:?}: temporaries left {temporaries:?}", full / 2);

    // Killed late (encoding or writing): whatever is under a final name is complete, and the .glb
    // only comes with both maps.
    let late = full.mul_f64(0.95);
    // (On a loaded machine the run may even finish first: the checks hold all the same.)
    let (_, temporaries) = bake_killed_after(&dir, late);
    let present: Vec<bool> = OUTPUTS.iter().map(|n| dir.join(n).exists()).collect();
    for (i, name) in OUTPUTS.iter().enumerate() {
        if present[i] {
            assert!(std::fs::read(dir.join(name)).unwrap() == reference[i], "{name} is incomplete");
        }
    }
    assert!(!present[2] || (present[0] && present[1]), "the .glb without its maps: {present:?}");
    eprintln!("killed at {late:?}: final files present {present:?}, temporaries left {temporaries:?}");

    // A full run afterwards, on one thread, writes everything, the same bytes as the first.
    for temporary in temporaries {
        std::fs::remove_file(dir.join(temporary)).unwrap();
    }
    assert!(bake_command(&dir, 1).status().unwrap().success());
    for (name, expected) in OUTPUTS.iter().zip(&reference) {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        assert!(bytes == *expected, "{name} on 1 thread differs from the first run on 2");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
