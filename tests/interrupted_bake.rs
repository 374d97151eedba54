//! Output sets under `kill -9`: `lodbake bake` writes `baked.glb`, `baked_normal.png` and
//! `baked_height.png` as one set (`lodbake_io::OutputSet::beside`). A bake killed at 20 points spread over
//! its run (from its first milliseconds to the renames at its end) leaves the three files of one complete
//! run, byte for byte: the previous set, or the new one when the bake had finished. Never a new map
//! beside an old `.glb`, never a partial file under a final name; what a killed bake staged is removed by
//! the next one, and a full run on 1 thread writes the bytes of the first run on 2 (the bake is
//! deterministic whatever the thread count).

use crate::common::{command, kill_points, leftovers, lodbake_ok, scratch};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

/// The files of one bake to `baked.glb`.
const OUTPUTS: [&str; 3] = ["baked_normal.png", "baked_height.png", "baked.glb"];

/// Kills, as issue 17 asks.
const TRIES: u32 = 20;

/// A bake of `high.ply` onto `low.glb` in `dir`, with `padding` texels of dilation: two paddings give two
/// sets that differ in every file.
fn bake_command(dir: &Path, threads: u32, padding: &str) -> Command {
    let mut command = command();
    command
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .args(["--quiet", "bake", "--high", "high.ply", "--low", "low.glb", "--size", "1024"])
        .args(["--padding", padding, "-o", "baked.glb"])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    command
}

/// The bytes under each final name (`None`: no such file).
fn outputs(dir: &Path) -> Vec<Option<Vec<u8>>> {
    OUTPUTS.iter().map(|n| std::fs::read(dir.join(n)).ok()).collect()
}

#[test]
fn a_bake_killed_at_20_points_leaves_the_old_set_or_the_new_one_never_a_mix() {
    let dir = scratch("bake");
    let arg = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // 300k triangles onto 500 at 1024^2: about 2.5 s of baking in the test profile, long enough to
    // kill at 20 points, short enough for CI.
    lodbake_ok(&["generate", "bumpy-sphere", "--triangles", "300000", "-o", &arg("high.ply")]);
    lodbake_ok(&["simplify", &arg("high.ply"), "--target", "500", "-o", &arg("low.ply")]);
    lodbake_ok(&["uv", &arg("low.ply"), "-o", &arg("low_uv.glb")]);
    lodbake_ok(&["tangents", &arg("low_uv.glb"), "-o", &arg("low.glb")]);

    // The new set (padding 4), then the old one (padding 8), which stays in place and is timed.
    assert!(bake_command(&dir, 2, "4").status().unwrap().success());
    let new = outputs(&dir);
    let start = Instant::now();
    assert!(bake_command(&dir, 2, "8").status().unwrap().success());
    let full = start.elapsed();
    let old = outputs(&dir);
    for (i, name) in OUTPUTS.iter().enumerate() {
        assert!(old[i].is_some() && new[i].is_some(), "{name} missing after a full bake");
        assert!(old[i] != new[i], "{name} is the same with both paddings: a mix would go unseen");
    }

    let mut current = old.clone();
    let mut killed = 0;
    for at in kill_points(TRIES, full) {
        let mut child = bake_command(&dir, 2, "4").spawn().unwrap();
        std::thread::sleep(at);
        match child.try_wait().unwrap() {
            Some(status) => {
                assert!(status.success(), "the bake failed on its own");
                current = new.clone();
            }
            None => {
                child.kill().unwrap();
                child.wait().unwrap();
                killed += 1;
            }
        }
        let now = outputs(&dir);
        if now != current {
            // A kill between two of the commit's renames: the committed journal lets the next set of
            // this name finish them. Only that may differ, and only towards the new set.
            for (i, name) in OUTPUTS.iter().enumerate() {
                assert!(now[i] == current[i] || now[i] == new[i], "{name}: neither old nor new after {at:?}");
            }
            drop(lodbake_io::OutputSet::beside(&dir, "baked.glb").unwrap());
            assert!(outputs(&dir) == new, "killed at {at:?} of {full:?}: the journal did not finish the set");
            current = new.clone();
        }
    }
    eprintln!("{killed} of {TRIES} bakes killed; left after the last: {:?}", leftovers(&dir));
    assert!(killed >= TRIES / 2, "only {killed} of {TRIES} kills landed on a running bake");

    // A full run afterwards, on one thread: the first run's bytes, and nothing staged left behind.
    assert!(bake_command(&dir, 1, "4").status().unwrap().success());
    assert!(outputs(&dir) == new, "the bake on 1 thread differs from the first run on 2");
    assert_eq!(leftovers(&dir), Vec::<String>::new(), "staging left by killed bakes");
    std::fs::remove_dir_all(&dir).unwrap();
}
