//! Issue 17's probes through the binary, one test per item, each reproducing the case and checking the
//! fixed behaviour. Items tested elsewhere: 4 (kill -9 at 20 points) in `interrupted_bake` (bake) and
//! `pipeline` (demo); 6 (`2>/dev/full`), 9 (NaN, infinite and out-of-range floats), 10 (late parameter
//! checks) and 11 (`render --views` bounds) in `cli_args`; the hostile corpus under `ulimit -v` in
//! `hostile_inputs`.

use crate::common::{
    Run, assert_one_line_error, command, leftovers, lodbake_ok, lodbake_under, path, run, scratch, test_mesh,
};
use std::path::Path;
use std::time::{Duration, Instant};

/// `mkfifo PATH`.
fn mkfifo(path: &Path) {
    assert!(std::process::Command::new("mkfifo").arg(path).status().unwrap().success());
}

/// `Run` of a finished `lodbake` with its one-line checks, for the helpers of `common`.
fn run_of(args: &[&str]) -> Run {
    let start = Instant::now();
    let (code, _, stderr) = run(args);
    Run { code: Some(code), stderr, seconds: start.elapsed().as_secs_f64() }
}

/// A 2,000-triangle sphere with UVs and tangents (`sphere.glb`) in `dir`, to render and bake.
fn sphere_with_uvs(dir: &Path) -> String {
    let (high, low) = (dir.join("high.glb"), dir.join("uv.glb"));
    lodbake_ok(&["generate", "bumpy-sphere", "--triangles", "2000", "-o", path(&high)]);
    lodbake_ok(&["uv", path(&high), "--resolution", "256", "-o", path(&low)]);
    let sphere = dir.join("sphere.glb");
    lodbake_ok(&["tangents", path(&low), "-o", path(&sphere)]);
    path(&sphere).to_string()
}

/// Item 1: an output that exists and is not a regular file (a FIFO, a device behind a symlink, a
/// dangling symlink, a folder) is refused by name with exit 2 before any work, and left as it was; a
/// symlink to a regular file is written through and stays a link.
#[test]
fn outputs_that_are_not_regular_files_are_refused_before_any_work_and_left_alone() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("outputs");
    let sphere = sphere_with_uvs(&dir);
    let fifo = dir.join("fifo.png");
    mkfifo(&fifo);
    let full = dir.join("full.png");
    std::os::unix::fs::symlink("/dev/full", &full).unwrap();
    let dangling = dir.join("dangling.png");
    std::os::unix::fs::symlink(dir.join("nowhere.png"), &dangling).unwrap();
    let folder = dir.join("folder.png");
    std::fs::create_dir(&folder).unwrap();
    for (output, what) in [
        (&fifo, "a FIFO"),
        (&full, "a character device"),
        (&dangling, "a dangling"),
        (&folder, "a directory"),
    ] {
        let run = run_of(&["render", &sphere, "--size", "32", "-o", path(output)]);
        assert_one_line_error(&run, 2, output, &format!("render -o {what}"));
        assert!(run.stderr.contains(what), "{}", run.stderr);
    }
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
    assert!(std::fs::symlink_metadata(&dangling).unwrap().file_type().is_symlink());
    assert!(!dir.join("nowhere.png").exists() && folder.is_dir());

    // The bake's maps are outputs too: a FIFO in the place of one refuses the bake before it starts.
    let maps_fifo = dir.join("baked_normal.png");
    mkfifo(&maps_fifo);
    let baked = dir.join("baked.glb");
    let run = run_of(&["bake", "--high", &sphere, "--low", &sphere, "--size", "64", "-o", path(&baked)]);
    assert_one_line_error(&run, 2, &maps_fifo, "bake with a FIFO as its normal map");
    assert!(!baked.exists() && std::fs::metadata(&maps_fifo).unwrap().file_type().is_fifo());

    // Through a symlink to a regular file: the file is replaced, the link stays.
    let target = dir.join("target.png");
    std::fs::write(&target, b"old").unwrap();
    let link = dir.join("link.png");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    lodbake_ok(&["render", &sphere, "--size", "32", "-o", path(&link)]);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read(&target).unwrap().starts_with(b"\x89PNG"), "the link's target is not the render");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Item 2: a buffer the memory cannot hold is one line naming the stage and its size in bytes, exit 1,
/// not an abort (`bake --size 16384` needs 3.2 GB of normals: refused under 2 GiB of address space,
/// before the rays); a parameter that implies a huge allocation is refused up front (exit 2).
#[test]
fn allocation_failure_is_a_one_line_error_and_huge_parameters_are_refused_up_front() {
    let dir = scratch("allocation");
    let sphere = sphere_with_uvs(&dir);
    let baked = dir.join("baked.glb");
    let args = ["bake", "--high", &sphere, "--low", &sphere, "--size", "16384", "-o", path(&baked)];
    let run = lodbake_under(2 * 1024 * 1024, &args);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    let line = run.stderr.trim_end();
    assert!(!line.contains('\n') && !line.contains("memory allocation of"), "{line}");
    assert!(line.starts_with("lodbake: error: bake: cannot allocate "), "{line}");
    assert!(line.contains(" bytes for the ") && line.contains("of a 16384x16384 map"), "{line}");
    assert!(run.seconds < 10.0, "{} s: the refusal must come before the rays", run.seconds);
    assert!(!baked.exists());

    // 10^8 samples a mesh is 2.4 GB of points: refused before either file is read (they do not exist).
    let run = run_of(&["compare", "--meshes", "a.ply", "b.ply", "--samples", "100000000"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_eq!(
        run.stderr.trim_end(),
        "lodbake: error: --samples = 100000000 is outside [1, 10000000] (points per surface)"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Item 3: inputs are judged from a bounded prefix and the file's real length, under 200 MB of address
/// space and in under 2 s: `/dev/zero` behind a `.ply` name, a FIFO without a writer, a sparse 6 GB PLY
/// that claims 6e9 faces, and a 3.6 GB GLB whose JSON declares 10^8 triangles (over `--max-triangles`:
/// refused from its JSON chunk, before its BIN chunk is read).
#[test]
fn devices_fifos_and_huge_sparse_files_are_refused_in_bounded_memory_and_time() {
    const LIMIT_KIB: u64 = 200 * 1024;
    let dir = scratch("inputs");
    let zero = dir.join("zero.ply");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let fifo = dir.join("fifo.ply");
    mkfifo(&fifo);
    let ply = dir.join("sparse.ply");
    let header = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                  property float z\nelement face 6000000000\nproperty list uchar int vertex_indices\nend_header\n";
    let file = std::fs::File::create(&ply).unwrap();
    std::io::Write::write_all(&mut &file, header.as_bytes()).unwrap();
    file.set_len(6_000_000_000).unwrap();
    let glb = dir.join("sparse.glb");
    write_sparse_glb(&glb, 300_000_000);

    let cases: [(&Path, &[&str], &str); 4] = [
        (&zero, &[], "a character device"),
        (&fifo, &[], "a FIFO"),
        (&ply, &[], "6000000000"),
        (&glb, &["--max-triangles", "1000000"], "the primitives declare 100000000 triangles, over the limit"),
    ];
    for (input, flags, expected) in cases {
        let mut args: Vec<&str> = flags.to_vec();
        args.extend(["info", path(input)]);
        let run = lodbake_under(LIMIT_KIB, &args);
        assert_one_line_error(&run, 2, input, &format!("info {}", input.display()));
        assert!(run.stderr.contains(expected), "{}", run.stderr);
        assert!(run.seconds < 2.0, "{}: {} s", input.display(), run.seconds);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A GLB of `vertices` float positions (no indices: one triangle each 3), sparse after its JSON chunk.
fn write_sparse_glb(path: &Path, vertices: u64) {
    let bin_bytes = vertices * 12;
    let json = serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": bin_bytes }],
        "bufferViews": [{ "buffer": 0, "byteLength": bin_bytes }],
        "accessors": [{ "bufferView": 0, "componentType": 5126, "count": vertices, "type": "VEC3",
                        "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0] }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }],
    });
    let mut json = serde_json::to_vec(&json).unwrap();
    json.resize(json.len().next_multiple_of(4), b' ');
    let total = 12 + 8 + json.len() as u64 + 8 + bin_bytes;
    let mut head = Vec::new();
    head.extend(b"glTF");
    head.extend(2u32.to_le_bytes());
    head.extend(u32::try_from(total).unwrap().to_le_bytes());
    head.extend((json.len() as u32).to_le_bytes());
    head.extend(b"JSON");
    head.extend(&json);
    head.extend((bin_bytes as u32).to_le_bytes());
    head.extend(b"BIN\0");
    std::fs::write(path, &head).unwrap();
    std::fs::OpenOptions::new().write(true).open(path).unwrap().set_len(total).unwrap();
}

/// A small demo into `out` (about 2 s in the test profile), its stderr captured.
fn small_demo(out: &Path) -> std::process::Command {
    let mut command = command();
    command
        .args(["--quiet", "demo", "--input"])
        .arg(test_mesh("nefertiti-10k.ply"))
        .args(["--target", "200", "--size", "512", "--samples", "4", "--render-size", "64", "-o"])
        .arg(out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    command
}

/// Waits until a demo writing into `dir`'s child folder has staged its set (it is running, mid-way).
fn wait_for_staging(dir: &Path, child: &mut std::process::Child) {
    let start = Instant::now();
    while !leftovers(dir).iter().any(|n| n.starts_with(".lodbake.set-")) {
        assert!(child.try_wait().unwrap().is_none(), "the demo ended before staging its set");
        assert!(start.elapsed() < Duration::from_secs(60), "no staging folder after 60 s");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Item 4 (concurrency): a second run writing the same output set while the first one runs fails at
/// once with one line (exit 1: retrying later helps), and the first one completes its set.
#[test]
fn a_second_writer_of_the_same_folder_fails_at_once_and_the_first_completes() {
    let dir = scratch("concurrent");
    let out = dir.join("demo");
    let mut first = small_demo(&out).spawn().unwrap();
    wait_for_staging(&dir, &mut first);
    let start = Instant::now();
    let second = small_demo(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{stderr}");
    assert!(start.elapsed() < Duration::from_secs(2), "the second writer waited {:?}", start.elapsed());
    let line = stderr.trim_end();
    assert!(!line.contains('\n') && line.contains("another process is writing this output set"), "{line}");
    assert!(line.contains(path(&out)), "{line}");
    assert!(first.wait().unwrap().success(), "the first demo failed");
    lodbake_io::verify_folder(&out).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Item 5: SIGINT and SIGTERM end a run with 128 + the signal (as a shell reports a killed process),
/// leaving no staged file or temporary; the folder is still the previous complete set.
#[test]
fn sigint_and_sigterm_remove_what_was_staged_and_keep_the_previous_set() {
    let dir = scratch("signals");
    let out = dir.join("demo");
    assert!(small_demo(&out).status().unwrap().success());
    let before = lodbake_io::verify_folder(&out).unwrap();
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let mut child = small_demo(&out).spawn().unwrap();
        wait_for_staging(&dir, &mut child);
        let sent = std::process::Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(sent.success(), "kill -{signal}");
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}");
        assert_eq!(leftovers(&dir), Vec::<String>::new(), "left after SIG{signal}");
        assert!(lodbake_io::verify_folder(&out).unwrap() == before, "SIG{signal} changed the folder");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Item 7: output names up to 255 bytes (what Linux file systems accept) are written; 256 is one line.
#[test]
fn output_names_of_255_bytes_work_and_256_is_a_one_line_error() {
    let dir = scratch("names");
    let sphere = sphere_with_uvs(&dir);
    for length in [246, 255] {
        let output = dir.join(format!("{}.png", "n".repeat(length - 4)));
        lodbake_ok(&["render", &sphere, "--size", "16", "-o", path(&output)]);
        assert!(output.is_file(), "{length} bytes");
        let mesh = dir.join(format!("{}.ply", "m".repeat(length - 4)));
        lodbake_ok(&["simplify", &sphere, "--target", "100", "-o", path(&mesh)]);
        assert!(mesh.is_file(), "{length} bytes");
    }
    let output = dir.join(format!("{}.png", "n".repeat(252)));
    let run = run_of(&["render", &sphere, "--size", "16", "-o", path(&output)]);
    assert_one_line_error(&run, 2, &output, "a 256-byte name");
    assert_eq!(leftovers(&dir), Vec::<String>::new());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Item 8: `render --size` has one stated bound, 8192, checked first (16384 is refused in one line before
/// the GPU is touched), and a render at the bound works.
#[test]
fn render_size_over_the_bound_is_refused_first_and_the_bound_renders() {
    let dir = scratch("render-size");
    let sphere = sphere_with_uvs(&dir);
    let output = dir.join("big.png");
    let run = run_of(&["render", &sphere, "--size", "16384", "-o", path(&output)]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_eq!(run.stderr.trim_end(), "lodbake: error: --size = 16384 is outside [16, 8192] (pixels a side)");
    lodbake_ok(&["render", &sphere, "--size", "8192", "--msaa", "1", "-o", path(&output)]);
    let png = std::fs::read(&output).unwrap();
    // IHDR: width and height, big-endian, at bytes 16..24.
    assert_eq!((&png[16..20], &png[20..24]), (&8192u32.to_be_bytes()[..], &8192u32.to_be_bytes()[..]));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Item 3 (stdin): a pipe is read when asked for by name, `-`, its format told by its first bytes: the
/// same mesh as from the file, in PLY and GLB; an empty one is one line naming `<stdin>`.
#[test]
fn standard_input_is_read_when_asked_for_by_dash() {
    let dir = scratch("stdin");
    let glb = dir.join("sphere.glb");
    lodbake_ok(&["generate", "bumpy-sphere", "--triangles", "2000", "-o", path(&glb)]);
    for input in [test_mesh("nefertiti-10k.ply"), glb] {
        let from_file = crate::common::json(&lodbake_ok(&["--json", "info", path(&input)]));
        let piped = command()
            .args(["--json", "info", "-"])
            .stdin(std::fs::File::open(&input).unwrap())
            .output()
            .unwrap();
        let from_stdin = crate::common::json(&piped);
        for key in ["triangles", "vertices"] {
            assert_eq!(from_stdin[key], from_file[key], "{}: {key}", input.display());
        }
        assert!(from_file["triangles"].as_u64().unwrap() >= 2000, "{from_file}");
    }
    let empty = command().args(["info", "-"]).stdin(std::process::Stdio::null()).output().unwrap();
    let stderr = String::from_utf8_lossy(&empty.stderr);
    assert_eq!(empty.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end(), "lodbake: error: <stdin>: empty input");
    std::fs::remove_dir_all(&dir).unwrap();
}
