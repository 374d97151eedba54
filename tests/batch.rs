//! End-to-end tests of `lodbake batch`, `lodbake cache prune` and `run --depfile`, on a manifest over
//! copies of three of the repository's small meshes (tiny maps and renders, so a build is about a
//! second): the first run builds every asset, the second builds none, another build of lodbake builds
//! them all again, touching one input rebuilds that one only, a copy of the folder elsewhere built
//! with `--jobs 1` writes the same bytes as the first
//! with `--jobs 2`, a second checkout sharing the cache copies instead of building, a bad input exits 2
//! naming the file while `--keep-going` builds the rest, and a depfile lists every file a run read.

use crate::common::{command, files, scratch, test_mesh};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const MANIFEST: &str = r#"
inputs = ["meshes/*.ply", "meshes/**/*.obj"]
output = "out/{stem}"

[recipe]
bake = { samples = 1, height_map = false }
render = { size = 32, azimuths_deg = [30] }
output = { html = false }
[[recipe.level]]
triangles = 100
map_size = 64

[[override]]
pattern = "meshes/obj/*"
recipe.level = [{ triangles = 80, map_size = 64 }]
"#;

/// A manifest folder in `dir`: the manifest and copies of the meshes it names.
fn manifest_folder(dir: &Path, manifest: &str) -> PathBuf {
    std::fs::create_dir_all(dir.join("meshes/obj")).unwrap();
    for (from, to) in [
        ("square-torus.ply", "meshes/square-torus.ply"),
        ("nefertiti-10k.ply", "meshes/nefertiti-10k.ply"),
        ("spot.obj", "meshes/obj/spot.obj"),
    ] {
        std::fs::copy(test_mesh(from), dir.join(to)).unwrap();
    }
    let path = dir.join("manifest.toml");
    std::fs::write(&path, manifest).unwrap();
    path
}

/// One finished asset's JSON line.
struct Line {
    asset: String,
    status: String,
    value: serde_json::Value,
}

/// Runs `lodbake batch MANIFEST --log-format json EXTRA...`: exit status, JSON lines, stderr, seconds.
fn batch(manifest: &Path, extra: &[&str]) -> (i32, Vec<Line>, String, f64) {
    batch_by(command(), manifest, extra)
}

/// [`batch`] run by `lodbake` (a command naming a lodbake executable).
fn batch_by(mut lodbake: Command, manifest: &Path, extra: &[&str]) -> (i32, Vec<Line>, String, f64) {
    let start = std::time::Instant::now();
    let output =
        lodbake.arg("batch").arg(manifest).args(["--log-format", "json"]).args(extra).output().unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8(output.stdout).unwrap();
    let lines = stdout
        .lines()
        .map(|l| {
            let value: serde_json::Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"));
            let text = |k: &str| value[k].as_str().unwrap_or_default().to_string();
            Line { asset: text("asset"), status: text("status"), value }
        })
        .collect();
    (output.status.code().unwrap_or(-1), lines, String::from_utf8(output.stderr).unwrap(), seconds)
}

/// Asset -> status of a run's lines.
fn statuses(lines: &[Line]) -> BTreeMap<&str, &str> {
    lines.iter().map(|l| (l.asset.as_str(), l.status.as_str())).collect()
}

/// Every file of every asset folder under `out`.
fn outputs(out: &Path) -> BTreeMap<String, BTreeMap<String, Vec<u8>>> {
    ["square-torus", "nefertiti-10k", "spot"].iter().map(|a| (a.to_string(), files(&out.join(a)))).collect()
}

const ALL: [&str; 3] = ["meshes/nefertiti-10k.ply", "meshes/obj/spot.obj", "meshes/square-torus.ply"];

#[test]
fn a_batch_builds_once_rebuilds_what_changed_and_is_the_same_in_every_folder() {
    let root = scratch("batch");
    let a = manifest_folder(&root.join("a"), MANIFEST);

    let (code, lines, stderr, first_seconds) = batch(&a, &["--jobs", "2"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(statuses(&lines), ALL.iter().map(|a| (*a, "built")).collect(), "{stderr}");
    for line in &lines {
        let key = line.value["key"].as_str().unwrap();
        assert_eq!(key.len(), 64, "a SHA-256 key");
        assert!(line.value["estimate_bytes"].as_u64().unwrap() > 0);
        assert!(line.value["seconds"].as_f64().unwrap() > 0.0);
    }
    assert!(stderr.contains("3 assets: 3 built, 0 cached, 0 failed"), "the summary: {stderr}");
    let out = root.join("a/out");
    for asset in ["square-torus", "nefertiti-10k", "spot"] {
        assert!(out.join(asset).join("low.glb").is_file(), "{asset}");
        let report: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join(asset).join("report.json")).unwrap()).unwrap();
        assert_eq!(report["recipe"], asset);
    }
    let spot: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("spot/report.json")).unwrap()).unwrap();
    assert_eq!(spot["levels"][0]["target_triangles"], 80, "the override applies to meshes/obj/*");
    let built = outputs(&out);

    // Nothing changed: nothing is built, and every asset says it was cached.
    let (code, lines, stderr, cached_seconds) = batch(&a, &["--jobs", "2"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(statuses(&lines), ALL.iter().map(|a| (*a, "cached")).collect());
    assert_eq!(outputs(&out), built);
    eprintln!(
        "batch: first run {first_seconds:.2} s, second (all cached) {cached_seconds:.2} s: {:.1}% of the first",
        100.0 * cached_seconds / first_seconds
    );

    // Another build of lodbake (here the same one with a byte appended, which it never reads: the
    // version is the same) is not served what this one cached: it builds every asset, to the same
    // bytes. The first build then finds its own entries again.
    let rebuilt = root.join("lodbake-rebuilt");
    let mut executable = std::fs::read(env!("CARGO_BIN_EXE_lodbake")).unwrap();
    executable.push(0);
    std::fs::write(&rebuilt, executable).unwrap();
    std::fs::set_permissions(&rebuilt, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let (code, lines, stderr, _) = batch_by(Command::new(&rebuilt), &a, &[]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(statuses(&lines), ALL.iter().map(|a| (*a, "built")).collect(), "{stderr}");
    assert_eq!(outputs(&out), built);
    let (code, lines, stderr, _) = batch(&a, &[]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(statuses(&lines), ALL.iter().map(|a| (*a, "cached")).collect(), "{stderr}");

    // One input changes (same bytes plus a comment line): exactly that one is rebuilt.
    let torus = root.join("a/meshes/square-torus.ply");
    let text = std::fs::read(&torus).unwrap();
    let at = text.windows(4).position(|w| w == b"\nele").unwrap() + 1;
    let touched = [&text[..at], b"comment touched\n", &text[at..]].concat();
    std::fs::write(&torus, touched).unwrap();
    let (code, lines, stderr, _) = batch(&a, &[]);
    assert_eq!(code, 0, "{stderr}");
    let expected: BTreeMap<&str, &str> =
        [(ALL[0], "cached"), (ALL[1], "cached"), (ALL[2], "built")].into_iter().collect();
    assert_eq!(statuses(&lines), expected);
    std::fs::write(&torus, &text).unwrap();

    // A second checkout elsewhere, its own cache, one job: the same bytes as the first with two.
    let b = manifest_folder(&root.join("elsewhere/b"), MANIFEST);
    let (code, lines, stderr, _) = batch(&b, &["--jobs", "1"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(statuses(&lines), ALL.iter().map(|a| (*a, "built")).collect());
    assert_eq!(outputs(&root.join("elsewhere/b/out")), built, "byte-identical whatever the folder and jobs");

    // A third checkout sharing the first's cache copies every asset instead of building it.
    let c = manifest_folder(&root.join("c"), MANIFEST);
    let shared = root.join("a/out/.lodbake-cache");
    let (code, lines, stderr, _) = batch(&c, &["--cache", shared.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(statuses(&lines), ALL.iter().map(|a| (*a, "cached")).collect());
    assert_eq!(outputs(&root.join("c/out")), built);
    // --force builds even so.
    let (code, lines, _, _) = batch(&c, &["--cache", shared.to_str().unwrap(), "--force", "--jobs", "2"]);
    assert_eq!((code, statuses(&lines)), (0, ALL.iter().map(|a| (*a, "built")).collect()));

    // The cache is pruned to a size: the entries used longest ago go first; 0 empties it.
    let prune = |max: &str| {
        let output = command()
            .args(["--json", "cache", "prune", "--cache", shared.to_str().unwrap(), "--max-size", max])
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        serde_json::from_slice::<serde_json::Value>(&output.stdout).unwrap()
    };
    let kept = prune("1G");
    assert_eq!(kept["entries_removed"], 0, "{kept}");
    let entries = kept["entries_kept"].as_u64().unwrap();
    assert!(entries >= 4, "three assets and the touched torus: {kept}");
    let emptied = prune("0");
    assert_eq!(emptied["entries_removed"].as_u64(), Some(entries), "{emptied}");
    // The outputs stay up to date only through their entries: after the prune they are rebuilt.
    let (code, lines, _, _) = batch(&a, &["--jobs", "2"]);
    assert_eq!((code, statuses(&lines)), (0, ALL.iter().map(|a| (*a, "built")).collect()));
}

#[test]
fn a_bad_input_exits_2_naming_it_and_keep_going_builds_the_rest() {
    let root = scratch("batch-bad");
    let manifest = manifest_folder(&root, &MANIFEST.replace("\"meshes/**/*.obj\"", "\"bad/*.ply\""));
    std::fs::create_dir_all(root.join("bad")).unwrap();
    // A header that promises more than the file holds: the probe passes, the worker's load refuses it.
    let bad = root.join("bad/a-truncated.ply");
    std::fs::write(
        &bad,
        "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\n\
         property float z\nelement face 10\nproperty list uchar int vertex_indices\nend_header\n\0\0\0",
    )
    .unwrap();

    let (code, lines, stderr, _) = batch(&manifest, &["--keep-going", "--jobs", "1"]);
    assert_eq!(code, 2, "{stderr}");
    let expected: BTreeMap<&str, &str> = [
        ("bad/a-truncated.ply", "failed"),
        ("meshes/nefertiti-10k.ply", "built"),
        ("meshes/square-torus.ply", "built"),
    ]
    .into_iter()
    .collect();
    assert_eq!(statuses(&lines), expected);
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("lodbake: error:")).collect();
    assert_eq!(errors.len(), 2, "the asset's line and the batch's: {stderr}");
    assert!(errors[0].contains("a-truncated.ply") && !stderr.contains("panicked"), "{stderr}");
    assert!(!root.join("out/a-truncated").exists(), "nothing half-written");

    // Without --keep-going the first failure stops the batch: the rest are skipped, not built.
    std::fs::remove_dir_all(root.join("out")).unwrap();
    let (code, lines, stderr, _) = batch(&manifest, &["--jobs", "1"]);
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(statuses(&lines), [("bad/a-truncated.ply", "failed")].into_iter().collect());
    assert!(stderr.contains("1 failed, 2 skipped"), "{stderr}");

    // A manifest problem is one line naming the manifest and the line.
    std::fs::write(&manifest, MANIFEST.replace("meshes/*.ply", "nothing/*.ply")).unwrap();
    let (code, _, stderr, _) = batch(&manifest, &[]);
    assert_eq!(code, 2);
    assert!(stderr.trim_end().lines().count() == 1 && stderr.contains("manifest.toml:2:"), "{stderr}");
}

#[test]
fn run_writes_a_depfile_of_every_file_it_read() {
    let dir = scratch("batch-depfile");
    let obj = std::fs::read_to_string(test_mesh("spot.obj")).unwrap();
    std::fs::write(dir.join("spot.obj"), format!("mtllib spot.mtl\n{obj}")).unwrap();
    std::fs::write(dir.join("spot.mtl"), "newmtl skin\nmap_Kd skin.png\n").unwrap();
    let recipe = "[input]\nfile = \"spot.obj\"\n[bake]\nsamples = 1\n[render]\nsize = 32\nazimuths_deg = [0]\n\
                  [[level]]\ntriangles = 80\nmap_size = 64\n[output]\ndir = \"out\"\nhtml = false\n";
    std::fs::write(dir.join("spot.toml"), recipe).unwrap();
    let output = command()
        .current_dir(&dir)
        .args(["--quiet", "run", "spot.toml", "--depfile", "spot.d"])
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let depfile = std::fs::read_to_string(dir.join("spot.d")).unwrap();
    assert_eq!(depfile, "out/manifest.json: \\\n  spot.toml \\\n  spot.obj \\\n  spot.mtl \\\n  skin.png\n");
}
