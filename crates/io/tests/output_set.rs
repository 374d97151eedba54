//! All-or-nothing output sets (issue 17, item 4): a reader, a kill -9 at a random point or a second
//! writer never sees a mix of old and new files.

use lodbake_io::{FileErrorKind, MANIFEST_NAME, Manifest, OutputSet, verify_folder};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lodbake-set-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    names
}

/// The files of generation `g`: three of different sizes, each naming its generation at every byte.
fn generation(g: u32) -> Vec<(String, Vec<u8>)> {
    ["normal.png", "height.png", "low.glb"]
        .iter()
        .enumerate()
        .map(|(k, name)| {
            (name.to_string(), format!("{g:08}").repeat(2000 * (k + 1) + g as usize % 7).into_bytes())
        })
        .collect()
}

/// The generation every file of `names` in `dir` holds, failing if they differ or one is cut.
fn generation_of(dir: &Path, names: &[&str]) -> Option<u32> {
    let mut seen = None;
    for name in names {
        let bytes = match std::fs::read(dir.join(name)) {
            Ok(bytes) => bytes,
            Err(_) => {
                assert!(seen.is_none(), "{name} missing beside {seen:?}");
                continue;
            }
        };
        let g: u32 = std::str::from_utf8(&bytes[..8]).unwrap().parse().unwrap();
        let expected = generation(g).into_iter().find(|(n, _)| n == name).unwrap().1;
        assert!(bytes == expected, "{name}: generation {g} cut or mixed");
        assert!(seen.is_none_or(|s| s == g), "{name} is generation {g}, another file {seen:?}");
        seen = Some(g);
    }
    seen
}

fn write_set(set: &mut OutputSet, g: u32) {
    for (name, bytes) in generation(g) {
        set.add(&name, &bytes).unwrap();
    }
}

#[test]
fn a_folder_set_replaces_the_whole_folder_with_its_manifest() {
    let dir = temp_dir("folder");
    let dest = dir.join("demo");
    let mut set = OutputSet::new(&dest).unwrap();
    write_set(&mut set, 1);
    set.add("extra.txt", b"only in the first set").unwrap();
    assert!(!dest.exists(), "nothing visible before the commit");
    assert_eq!(std::fs::read(set.staged_path("extra.txt")).unwrap(), b"only in the first set");
    let manifest = set.commit().unwrap();
    assert_eq!(manifest.files.len(), 4);
    assert_eq!(verify_folder(&dest).unwrap(), manifest);
    let entry = manifest.files.iter().find(|f| f.name == "extra.txt").unwrap();
    assert_eq!(entry.bytes, 21);
    assert_eq!(entry.sha256, format!("{:x}", Sha256::digest(b"only in the first set")));
    // The manifest as report.json would embed it.
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dest.join(MANIFEST_NAME)).unwrap()).unwrap();
    assert_eq!(json["files"][0]["name"], "extra.txt");

    let mut set = OutputSet::new(&dest).unwrap();
    write_set(&mut set, 2);
    set.commit().unwrap();
    assert_eq!(names(&dest), ["height.png", "low.glb", MANIFEST_NAME, "normal.png"]);
    assert_eq!(generation_of(&dest, &["normal.png", "height.png", "low.glb"]), Some(2));
    verify_folder(&dest).unwrap();
    // Only the destination is left beside it: the lock file goes with the set.
    assert_eq!(names(&dir).len(), 1, "{:?}", names(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_abandoned_set_leaves_the_destination_as_it_was() {
    let dir = temp_dir("abandoned");
    let dest = dir.join("out");
    let mut set = OutputSet::new(&dest).unwrap();
    write_set(&mut set, 1);
    set.commit().unwrap();
    let mut set = OutputSet::new(&dest).unwrap();
    write_set(&mut set, 2);
    let e = set.add("low.glb", b"twice").unwrap_err();
    assert!(e.to_string().ends_with("cannot add \"low.glb\" to the set: already added"), "{e}");
    drop(set);
    assert_eq!(generation_of(&dest, &["normal.png", "height.png", "low.glb"]), Some(1));
    assert_eq!(names(&dir), ["out"], "staging folder or lock file left");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn folders_lodbake_did_not_write_and_non_folders_are_refused() {
    let dir = temp_dir("refused");
    let home = dir.join("home");
    std::fs::create_dir(&home).unwrap();
    std::fs::write(home.join("thesis.tex"), b"years of work").unwrap();
    let e = OutputSet::new(&home).unwrap_err();
    assert_eq!(e.kind, FileErrorKind::Invalid);
    assert!(e.to_string().contains("holds files but no manifest.json"), "{e}");
    std::fs::write(dir.join("file"), b"x").unwrap();
    let e = OutputSet::new(&dir.join("file")).unwrap_err();
    assert!(e.to_string().ends_with("file: is a regular file, not a folder: refusing to replace it"), "{e}");
    assert_eq!(std::fs::read(home.join("thesis.tex")).unwrap(), b"years of work");
    // An empty folder is fine.
    std::fs::create_dir(dir.join("empty")).unwrap();
    OutputSet::new(&dir.join("empty")).unwrap().commit().unwrap();
    assert_eq!(names(&dir.join("empty")), [MANIFEST_NAME]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_second_writer_of_the_same_set_fails_clearly() {
    let dir = temp_dir("busy");
    let first = OutputSet::new(&dir.join("out")).unwrap();
    let e = OutputSet::new(&dir.join("out")).unwrap_err();
    assert_eq!(e.kind, FileErrorKind::Busy);
    assert!(e.to_string().contains("another process is writing this output set"), "{e}");
    let beside = OutputSet::beside(&dir, "baked.glb").unwrap();
    assert_eq!(OutputSet::beside(&dir, "baked.glb").unwrap_err().kind, FileErrorKind::Busy);
    drop((first, beside));
    assert_eq!(names(&dir), Vec::<String>::new(), "no lock file left once the writers are done");
    OutputSet::new(&dir.join("out")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The hash key the sets use for a name: 16 hex digits of its SHA-256.
fn key(name: &str) -> String {
    Sha256::digest(name.as_bytes())[..8].iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn a_swap_killed_between_its_two_renames_is_finished_by_the_next_set() {
    // What the two-rename fallback leaves when killed between its renames: no destination, the old set
    // aside, the complete new one staged (its manifest written).
    let dir = temp_dir("half-swap");
    let dest = dir.join("out");
    let mut set = OutputSet::new(&dest).unwrap();
    write_set(&mut set, 5);
    set.commit().unwrap();
    let staged = dir.join(format!(".lodbake.set-{}-999999999-0", key("folder:out")));
    std::fs::rename(&dest, dir.join(format!(".lodbake.old-{}-999999999-1", key("folder:out")))).unwrap();
    std::fs::create_dir(&staged).unwrap();
    let mut manifest = Manifest::default();
    for (name, bytes) in generation(6) {
        std::fs::write(staged.join(&name), &bytes).unwrap();
        let sha256 = format!("{:x}", Sha256::digest(&bytes));
        manifest.files.push(lodbake_io::ManifestEntry { name, bytes: bytes.len() as u64, sha256 });
    }
    manifest.files.sort_by(|a, b| a.name.cmp(&b.name));
    std::fs::write(staged.join(MANIFEST_NAME), serde_json::to_vec(&manifest).unwrap()).unwrap();
    drop(OutputSet::new(&dest).unwrap());
    assert_eq!(generation_of(&dest, &["normal.png", "height.png", "low.glb"]), Some(6));
    verify_folder(&dest).unwrap();
    assert_eq!(names(&dir), ["out"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn files_beside_others_are_moved_in_and_an_interrupted_commit_rolls_forward() {
    let dir = temp_dir("beside");
    std::fs::write(dir.join("notes.txt"), b"the user's").unwrap();
    let mut set = OutputSet::beside(&dir, "low.glb").unwrap();
    write_set(&mut set, 1);
    assert_eq!(set.commit().unwrap().files.len(), 3);
    let files = ["normal.png", "height.png", "low.glb"];
    assert_eq!(generation_of(&dir, &files), Some(1));
    // A commit killed after moving one file: its journal is in the staging folder.
    let staged = dir.join(format!(".lodbake.set-{}-999999999-0", key("beside:low.glb")));
    std::fs::create_dir(&staged).unwrap();
    let mut manifest = Manifest::default();
    for (name, bytes) in generation(2) {
        let sha256 = format!("{:x}", Sha256::digest(&bytes));
        manifest.files.push(lodbake_io::ManifestEntry {
            name: name.clone(),
            bytes: bytes.len() as u64,
            sha256,
        });
        let to = if name == "normal.png" { dir.join(&name) } else { staged.join(&name) };
        std::fs::write(to, &bytes).unwrap();
    }
    std::fs::write(staged.join(MANIFEST_NAME), serde_json::to_vec(&manifest).unwrap()).unwrap();
    drop(OutputSet::beside(&dir, "low.glb").unwrap());
    assert_eq!(generation_of(&dir, &files), Some(2));
    assert_eq!(std::fs::read(dir.join("notes.txt")).unwrap(), b"the user's");
    assert_eq!(names(&dir).len(), 4, "{:?}", names(&dir)); // 3 files and the notes, no lock file
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Run by the kill tests in a child process: commits generation after generation of a set to
/// `LODBAKE_SET_DEST` (a folder set) or beside its files (`LODBAKE_SET_BESIDE`) until killed.
#[test]
#[ignore = "helper: the kill -9 tests run it in a child process"]
fn set_writer_child() {
    let dest = PathBuf::from(std::env::var_os("LODBAKE_SET_DEST").expect("run by a kill test"));
    let beside = std::env::var_os("LODBAKE_SET_BESIDE").is_some();
    let first: u32 = std::env::var("LODBAKE_SET_FIRST").unwrap().parse().unwrap();
    for g in first.. {
        let mut set =
            if beside { OutputSet::beside(&dest, "low.glb") } else { OutputSet::new(&dest) }.unwrap();
        write_set(&mut set, g);
        set.commit().unwrap();
    }
}

/// Kills a set writer with SIGKILL at 20 pseudo-random points; after each kill the destination holds
/// one complete generation (checked before any recovery for a folder set, after the next set's
/// recovery for files beside others), and a later generation after each try.
fn kill_at_random_points(beside: bool) {
    let dir = temp_dir(if beside { "kill-beside" } else { "kill-folder" });
    let dest = if beside { dir.clone() } else { dir.join("out") };
    let files = ["normal.png", "height.png", "low.glb"];
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut last = 0;
    for attempt in 0..20 {
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--ignored", "--exact", "set_writer_child", "--test-threads=1"])
            .env("LODBAKE_SET_DEST", &dest)
            .env("LODBAKE_SET_FIRST", ((attempt + 1) * 1_000_000).to_string())
            .envs(beside.then_some(("LODBAKE_SET_BESIDE", "1")))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        std::thread::sleep(Duration::from_millis(20 + state % 180));
        child.kill().unwrap();
        child.wait().unwrap();
        if !beside && dest.exists() {
            // A reader now, before any recovery: one complete set, as its manifest says.
            verify_folder(&dest).unwrap_or_else(|e| panic!("attempt {attempt}: {e}"));
            generation_of(&dest, &files);
        }
        // The next writer's recovery, as any later run does first.
        drop(if beside { OutputSet::beside(&dest, "low.glb") } else { OutputSet::new(&dest) }.unwrap());
        let checked = if beside { &dir } else { &dest };
        if let Some(g) = checked.exists().then(|| generation_of(checked, &files)).flatten() {
            assert!(g >= last, "attempt {attempt}: generation {g} after {last}");
            last = g;
        }
        if !beside && dest.exists() {
            verify_folder(&dest).unwrap();
        }
    }
    assert!(last > 0, "no set was ever committed: the kills came too early");
    // Nothing but the set is left: each killed writer's lock file went with the next set.
    let expected = if beside { 3 } else { 1 };
    assert_eq!(names(&dir).len(), expected, "{:?}", names(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn kill_9_of_a_folder_set_writer_leaves_a_complete_set() {
    kill_at_random_points(false);
}

#[test]
fn kill_9_of_a_beside_set_writer_leaves_a_complete_set_after_recovery() {
    kill_at_random_points(true);
}

/// A mesh staged in a set (`add_mesh`) is, byte for byte, the file `save` writes, in every format the
/// set takes; `.gltf` (two files) is refused.
#[test]
fn meshes_added_to_a_set_are_the_files_save_writes() {
    let dir = temp_dir("meshes");
    let mut mesh = lodbake_procedural::BumpySphere::default().mesh(500);
    mesh.uvs = Some(mesh.positions.iter().map(|p| glam::Vec2::new(p.x, p.y)).collect());
    let mut set = OutputSet::beside(&dir, "lods").unwrap();
    for name in ["lod.glb", "lod.obj", "lod.ply"] {
        let report = lodbake_io::add_mesh(&mut set, name, &mesh).unwrap();
        let alone = dir.join(format!("alone_{name}"));
        assert_eq!(lodbake_io::save(&alone, &mesh).unwrap(), report, "{name}");
    }
    let refused = lodbake_io::add_mesh(&mut set, "lod.gltf", &mesh).unwrap_err();
    assert!(refused.problem.contains("several files"), "{refused}");
    set.commit().unwrap();
    for name in ["lod.glb", "lod.obj", "lod.ply"] {
        let (staged, alone) = (
            std::fs::read(dir.join(name)).unwrap(),
            std::fs::read(dir.join(format!("alone_{name}"))).unwrap(),
        );
        assert!(staged == alone, "{name} differs from what save writes");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
