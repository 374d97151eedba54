//! Hostile inputs through the `lodbake` binary: every file of `tests/corpus/` (listed with its
//! expectation in `MANIFEST.tsv`, written by `make_corpus.py`, described in its README) goes through
//! `lodbake info`, `lodbake simplify --target 10`, `lodbake tangents` and, as the high mesh, `lodbake
//! bake` under 128 MiB of address space, and through every other command that reads a mesh (`uv`,
//! `render`, `compare --meshes`, `demo --input`) under 1 GiB (the renderer's software Vulkan needs
//! more than 128). Each run must either succeed (files marked `ok`) or fail with exit status 2 and one line
//! `lodbake: error: PATH: PROBLEM` naming the file; never a panic, a signal, a hang (each child is
//! killed after 20 s: `common::lodbake_under`) or more memory than the input justifies (each child runs under an
//! address-space limit, [`ADDRESS_SPACE_LIMIT_KIB`], so an allocation sized from a lying header
//! aborts the child instead of succeeding, and the test sees the abort).

use crate::common::{Run, assert_one_line_error, lodbake_under, scratch};
use std::path::{Path, PathBuf};

/// Address space (`ulimit -v`) of one child, in KiB. Measured on the debug binary: `lodbake info` on
/// `obj_one_triangle.obj` runs in 24 MiB of address space and not in 16 MiB (the binary, libc, one
/// malloc arena); `lodbake simplify` with its two rayon threads runs in 32 MiB; the peak RSS over the
/// whole corpus is 9.6 MiB (`/usr/bin/time -f %M`, on `gltf_deep_chain_5000.gltf`). 128 MiB is 4x
/// the largest need, while every corpus file is under 300 KiB: an allocation sized from a header's claim
/// (4 billion vertices is 48 GB) fails, the child aborts, and the test sees the signal.
const ADDRESS_SPACE_LIMIT_KIB: u64 = 128 * 1024;

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/corpus")
}

/// Address space of the commands that start the renderer, in KiB: lavapipe (LLVM, a thread per core)
/// maps about 300 MiB for a 64 px render; 1 GiB, as issue 17 asks.
const RENDERER_ADDRESS_SPACE_LIMIT_KIB: u64 = 1024 * 1024;

/// Runs `lodbake ARGS` under [`ADDRESS_SPACE_LIMIT_KIB`].
fn lodbake_limited(args: &[&str]) -> Run {
    lodbake_under(ADDRESS_SPACE_LIMIT_KIB, args)
}

/// One line of `MANIFEST.tsv`.
struct Case {
    file: String,
    ok: bool,
    description: String,
}

fn manifest() -> Vec<Case> {
    let text = std::fs::read_to_string(corpus_dir().join("MANIFEST.tsv")).expect("tests/corpus/MANIFEST.tsv");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|line| {
            let mut fields = line.splitn(3, '\t');
            let (file, expect, description) =
                (fields.next().unwrap(), fields.next().unwrap(), fields.next().unwrap());
            assert!(expect == "ok" || expect == "error", "MANIFEST.tsv: bad expectation in {line}");
            Case { file: file.to_string(), ok: expect == "ok", description: description.to_string() }
        })
        .collect()
}

/// Asserts that `run` is a clean refusal of `file`: exit 2, one line naming the file.
fn assert_refused(run: &Run, file: &Path, what: &str) {
    assert_one_line_error(run, 2, file, what);
}

/// The corpus and its manifest agree, and it is big enough to mean something.
#[test]
fn manifest_lists_every_corpus_file() {
    let cases = manifest();
    assert!(cases.len() >= 30, "only {} corpus files", cases.len());
    let mut listed: Vec<&str> = cases.iter().map(|c| c.file.as_str()).collect();
    listed.sort_unstable();
    let mut present: Vec<String> = std::fs::read_dir(corpus_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !matches!(n.as_str(), "MANIFEST.tsv" | "README.md" | "make_corpus.py"))
        .collect();
    present.sort_unstable();
    assert_eq!(listed, present);
}

#[test]
fn info_refuses_every_bad_file_and_reads_every_good_one() {
    let mut slowest = (0.0, String::new());
    for case in manifest() {
        let path = corpus_dir().join(&case.file);
        let run = lodbake_limited(&["info", path.to_str().unwrap()]);
        let what = format!("info {} ({})", case.file, case.description);
        if case.ok {
            assert_eq!(run.code, Some(0), "{what}: {}", run.stderr);
        } else {
            assert_refused(&run, &path, &what);
        }
        if run.seconds > slowest.0 {
            slowest = (run.seconds, case.file.clone());
        }
    }
    eprintln!("slowest info: {:.3} s on {}", slowest.0, slowest.1);
}

#[test]
fn simplify_refuses_bad_files_without_writing_and_simplifies_good_ones() {
    let dir = scratch("simplify");
    for case in manifest() {
        let path = corpus_dir().join(&case.file);
        let out = dir.join(format!("{}.glb", case.file));
        let run = lodbake_limited(&[
            "simplify",
            path.to_str().unwrap(),
            "--target",
            "10",
            "-o",
            out.to_str().unwrap(),
        ]);
        let what = format!("simplify {} ({})", case.file, case.description);
        if case.ok {
            assert_eq!(run.code, Some(0), "{what}: {}", run.stderr);
            assert!(out.exists(), "{what}: no output");
        } else {
            assert_refused(&run, &path, &what);
            assert!(!out.exists(), "{what}: output written for a refused input");
        }
    }
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.iter().all(|n| !n.to_string_lossy().contains(".tmp")), "temporary files left: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// No corpus mesh has UVs, so `tangents` must refuse every one of them, good or bad, by name.
#[test]
fn tangents_refuse_meshes_without_uvs() {
    let dir = scratch("tangents");
    for case in manifest() {
        let path = corpus_dir().join(&case.file);
        let out = dir.join(format!("{}.glb", case.file));
        let run = lodbake_limited(&["tangents", path.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        let what = format!("tangents {} ({})", case.file, case.description);
        assert_refused(&run, &path, &what);
        if case.ok {
            assert!(
                run.stderr.to_lowercase().contains("uv"),
                "{what}: the error does not say UVs: {}",
                run.stderr
            );
        }
        assert!(!out.exists(), "{what}: output written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `bake` refuses a low mesh without UVs, and any bad high mesh, before baking anything.
#[test]
fn bake_refuses_a_low_mesh_without_uvs_and_bad_high_meshes() {
    let dir = scratch("bake");
    let low = corpus_dir().join("obj_no_uvs_quad.obj");
    let high = corpus_dir().join("obj_polygon_2000_corners.obj");
    let out = dir.join("baked.glb");
    let bake = |high: &Path, low: &Path| {
        lodbake_limited(&[
            "bake",
            "--high",
            high.to_str().unwrap(),
            "--low",
            low.to_str().unwrap(),
            "--size",
            "64",
            "-o",
            out.to_str().unwrap(),
        ])
    };
    let run = bake(&high, &low);
    assert_refused(&run, &low, "bake with a low mesh without UVs");
    assert!(run.stderr.to_lowercase().contains("uv"), "{}", run.stderr);
    for case in manifest().iter().filter(|c| !c.ok) {
        let bad = corpus_dir().join(&case.file);
        let run = bake(&bad, &low);
        // Whichever file is checked first, the refusal names a file and exits 2.
        let what = format!("bake --high {} ({})", case.file, case.description);
        assert_eq!(run.code, Some(2), "{what}: {:?} {}", run.code, run.stderr);
        assert!(!run.stderr.contains("panicked"), "{what}: {}", run.stderr);
        assert!(!out.exists(), "{what}: output written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--max-triangles` refuses an input mesh over the limit by name before reading it, and lets one at
/// the limit through; `--max-texture-size` refuses a bake `--size` over it.
#[test]
fn user_limits_refuse_oversized_inputs_and_outputs() {
    let dir = scratch("limits");
    // 2000 corners fan into 1998 triangles.
    let high = corpus_dir().join("obj_polygon_2000_corners.obj");
    let low = corpus_dir().join("obj_no_uvs_quad.obj");
    let out = dir.join("baked.glb");
    let bake = |limit: &[&str], size: &str| {
        let mut args = limit.to_vec();
        let paths = [high.to_str().unwrap(), low.to_str().unwrap(), out.to_str().unwrap()];
        args.extend(["bake", "--high", paths[0], "--low", paths[1], "--size", size, "-o", paths[2]]);
        lodbake_limited(&args)
    };
    let run = bake(&["--max-triangles", "1997"], "64");
    assert_refused(&run, &high, "--max-triangles 1997");
    assert!(run.stderr.contains("the faces reach 1998 triangles, over the limit of 1997"), "{}", run.stderr);
    // At the limit the high mesh loads, and the low mesh (no UVs) is what is refused.
    let run = bake(&["--max-triangles", "1998"], "64");
    assert_refused(&run, &low, "--max-triangles 1998");

    let run = bake(&["--max-texture-size", "32"], "64");
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_eq!(
        run.stderr.trim_end(),
        "lodbake: error: --size 64 is over the limit of 32 texels a side (raise it with --max-texture-size)"
    );
    let run = bake(&["--max-texture-size", "0"], "64");
    assert_eq!(run.code, Some(2), "a zero limit is a usage error: {}", run.stderr);
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The fuzz corpus (`fuzz/corpus/<format>/`: the seeds above plus inputs libFuzzer kept for new
/// coverage, and crash reproducers such as `glb/crash-e7e06298...`, the missing-POSITION-accessor
/// panic of gltf-json): `lodbake info` either reads each or refuses it with a one-line error.
#[test]
fn fuzz_corpus_is_read_or_refused_never_crashes() {
    let dir = scratch("fuzz-corpus");
    let mut counts = [0usize; 2];
    for format in ["glb", "gltf", "obj", "ply"] {
        let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus").join(format);
        let mut entries: Vec<PathBuf> =
            std::fs::read_dir(&folder).unwrap().map(|e| e.unwrap().path()).collect();
        entries.sort();
        assert!(entries.len() >= 20, "{}: only {} files", folder.display(), entries.len());
        for entry in entries {
            // The loaders pick the format by extension: give each input its folder's.
            let path = dir.join(format!("{}.{format}", entry.file_name().unwrap().to_string_lossy()));
            std::fs::copy(&entry, &path).unwrap();
            let run = lodbake_limited(&["info", path.to_str().unwrap()]);
            if run.code == Some(0) {
                counts[0] += 1;
            } else {
                assert_refused(&run, &path, &format!("info on fuzz input {}", entry.display()));
                counts[1] += 1;
            }
            std::fs::remove_file(&path).unwrap();
        }
    }
    eprintln!("fuzz corpus: {} read, {} refused", counts[0], counts[1]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The commands that read a mesh and are not above, on every corpus file under 1 GiB: a bad file is
/// refused by name, a good one goes through (`uv` and `compare` read it; `render` draws it; `demo` runs
/// the whole pipeline on it, at 16 px, and writes its folder or refuses a view it cannot score).
#[test]
fn uv_render_compare_and_demo_refuse_every_bad_file_and_take_every_good_one_in_1_gib() {
    let dir = scratch("every-command");
    let under = |args: &[&str]| lodbake_under(RENDERER_ADDRESS_SPACE_LIMIT_KIB, args);
    for case in manifest() {
        let path = corpus_dir().join(&case.file);
        let input = path.to_str().unwrap();
        let out = |name: &str| dir.join(format!("{}_{name}", case.file)).to_str().unwrap().to_string();
        let runs = [
            ("uv", under(&["uv", input, "-o", &out("uv.glb")])),
            ("render", under(&["render", input, "--size", "16", "-o", &out("render.png")])),
            ("compare", under(&["compare", "--meshes", input, input, "--samples", "1000"])),
            (
                "demo",
                under(&[
                    "demo",
                    "--input",
                    input,
                    "--target",
                    "10",
                    "--size",
                    "16",
                    "--samples",
                    "1",
                    "--render-size",
                    "16",
                    "-o",
                    &out("demo"),
                ]),
            ),
        ];
        for (command, run) in runs {
            let what = format!("{command} {} ({})", case.file, case.description);
            match (case.ok, command) {
                // A one-triangle mesh seen edge-on leaves a view without a pixel to score: the demo
                // may refuse that in one line, but must not crash.
                (true, "demo") if run.code == Some(2) => {
                    assert!(run.stderr.trim_end().lines().count() == 1, "{what}: {}", run.stderr);
                    assert!(!Path::new(&out("demo")).exists(), "{what}: a refused demo wrote its folder");
                }
                (true, _) => assert_eq!(run.code, Some(0), "{what}: {}", run.stderr),
                (false, _) => assert_refused(&run, &path, &what),
            }
        }
        for name in ["uv.glb", "render.png"] {
            assert_eq!(Path::new(&out(name)).exists(), case.ok, "{}: {name}", case.file);
        }
        if !case.ok {
            assert!(!Path::new(&out("demo")).exists(), "{}: a refused demo wrote its folder", case.file);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
