//! Helpers of every end-to-end test (one copy, used by all the modules of `tests/main.rs`): a scratch
//! folder per test, the built binary, the test meshes kept in the repository.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh, empty scratch folder for one test, unique in the run (process id and a counter), so that
/// tests running in parallel in the one binary never share one.
pub fn scratch(test: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("lodbake-e2e-{}-{n}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The built `lodbake` binary, as a command to add arguments to.
pub fn command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lodbake"))
}

/// Runs `lodbake args` to the end.
pub fn lodbake(args: &[&str]) -> Output {
    command().args(args).output().expect("run lodbake")
}

/// Runs `lodbake args` with `RAYON_NUM_THREADS=threads`.
pub fn lodbake_threads(args: &[&str], threads: &str) -> Output {
    command().args(args).env("RAYON_NUM_THREADS", threads).output().expect("run lodbake")
}

/// Runs `lodbake args` and asserts that it succeeded.
pub fn lodbake_ok(args: &[&str]) -> Output {
    let output = lodbake(args);
    assert!(output.status.success(), "lodbake {args:?}: {}", String::from_utf8_lossy(&output.stderr));
    output
}

/// Exit status, stdout and stderr of a finished run (-1: killed by a signal).
pub fn outcome(output: Output) -> (i32, String, String) {
    let text = |b: Vec<u8>| String::from_utf8(b).expect("utf-8 output");
    (output.status.code().unwrap_or(-1), text(output.stdout), text(output.stderr))
}

/// [`outcome`] of `lodbake args`.
pub fn run(args: &[&str]) -> (i32, String, String) {
    outcome(lodbake(args))
}

/// [`outcome`] of `lodbake args` on `threads` rayon threads.
pub fn run_threads(args: &[&str], threads: &str) -> (i32, String, String) {
    outcome(lodbake_threads(args, threads))
}

/// The `--json` report of a run that must have succeeded.
pub fn json(output: &Output) -> serde_json::Value {
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).expect("JSON report on stdout")
}

pub fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file of `dir` by name, with its bytes.
pub fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
        })
        .collect()
}

/// A test mesh kept in the repository: `tests/data/NAME`, else `assets/NAME` (see their READMEs for
/// sources and terms). A missing one fails the test.
pub fn test_mesh(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let found = ["tests/data", "assets"].iter().map(|d| root.join(d).join(name)).find(|p| p.is_file());
    found.unwrap_or_else(|| panic!("test mesh {name} is in neither tests/data/ nor assets/"))
}

/// `tries` instants at which to kill a run that takes `full` when left alone: one in each of `tries`
/// equal slices of the run, at a pseudo-random place inside it (a fixed sequence, so a failure
/// reproduces), from the first milliseconds to the last ones, where the files are being renamed.
pub fn kill_points(tries: u32, full: std::time::Duration) -> Vec<std::time::Duration> {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    (0..tries)
        .map(|i| {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let within_slice = (state >> 11) as f64 / (1u64 << 53) as f64;
            full.mul_f64((f64::from(i) + within_slice) / f64::from(tries))
        })
        .collect()
}

/// Names in `dir` that lodbake uses while writing: staging folders, temporaries, old sets and the
/// sets' `.lodbake.lock-*` files (removed when a set is done).
pub fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".lodbake."))
        .collect()
}

/// What a run of the binary under [`lodbake_under`] gave.
pub struct Run {
    /// Exit status, `None` when killed by a signal (abort, out of memory, the time limit).
    pub code: Option<i32>,
    pub stderr: String,
    pub seconds: f64,
}

/// Wall-clock limit of a run under [`lodbake_under`]: a small input that takes longer is hung.
const TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(20);

/// Runs `lodbake ARGS` with its address space (`ulimit -v`) limited to `address_space_kib` KiB, so that
/// an allocation sized from a lying header fails instead of succeeding, and kills it (failing the test)
/// after [`TIME_LIMIT`].
pub fn lodbake_under(address_space_kib: u64, args: &[&str]) -> Run {
    use std::process::Stdio;
    // `sh -c 'ulimit -v N; exec "$0" "$@"' BIN ARGS...`: the limit applies to the binary only.
    let script = format!("ulimit -v {address_space_kib} && exec \"$0\" \"$@\"");
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_lodbake"))
        .args(args)
        // Thread stacks count against the address space: as many threads as CI has cores.
        .env("RAYON_NUM_THREADS", "2")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run sh");
    let start = std::time::Instant::now();
    // stderr is read on a thread so that a chatty child cannot block on a full pipe.
    let mut pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = Vec::new();
        std::io::Read::read_to_end(&mut pipe, &mut text).unwrap();
        String::from_utf8_lossy(&text).into_owned()
    });
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > TIME_LIMIT {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("lodbake {args:?} hung: killed after {TIME_LIMIT:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    Run { code: status.code(), stderr: reader.join().unwrap(), seconds: start.elapsed().as_secs_f64() }
}

/// Asserts that `run` is a clean refusal naming `file`: exit `code`, one line `lodbake: error: ...`
/// that contains the file's path, no panic.
pub fn assert_one_line_error(run: &Run, code: i32, file: &Path, what: &str) {
    let name = file.display().to_string();
    assert_eq!(run.code, Some(code), "{what}: expected exit {code}, got {:?}: {}", run.code, run.stderr);
    assert!(!run.stderr.contains("panicked"), "{what}: panic: {}", run.stderr);
    let line = run.stderr.trim_end();
    assert!(!line.contains('\n'), "{what}: error is not one line: {line}");
    assert!(line.starts_with("lodbake: error: "), "{what}: {line}");
    assert!(line.contains(&name), "{what}: error does not name {name}: {line}");
}

/// The glTF validator's report on `files`. None (after saying why) when the validator is not installed
/// and this is not CI; in CI a missing validator fails the test.
pub fn validate_gltf(files: &[&Path]) -> Option<String> {
    match lodbake_gltf_validate::validate_gltf(files) {
        Ok(text) => Some(text),
        Err(missing) => {
            assert!(std::env::var_os("CI").is_none(), "CI is set but {missing}");
            eprintln!("skipped: {missing}");
            None
        }
    }
}

/// The `.gltf` file of the bundled Khronos sample `name` (`assets/gltf-samples`, see its README).
pub fn gltf_sample(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/gltf-samples");
    let path = root.join(name).join("glTF").join(format!("{name}.gltf"));
    assert!(path.is_file(), "{} is missing from the repository", path.display());
    path
}
