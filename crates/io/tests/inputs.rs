//! Bounded reads (issue 17, item 3): headers are judged from a bounded prefix and the file's real length
//! before the body is read, and what is not a regular file is refused without blocking. Time and memory
//! are bounded: each refusal below takes milliseconds and no buffer of the file's size (checked with the
//! process's peak resident memory, VmHWM, and a generous 2 s bound that only a read of the body breaks).

use lodbake_io::{FileErrorKind, LoadLimits, load, load_with_limits};
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lodbake-inputs-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Peak resident memory of this process so far, bytes (Linux `VmHWM`).
fn peak_rss() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    line[6..].trim().trim_end_matches("kB").trim().parse::<u64>().unwrap() * 1024
}

/// Loads `path` on a thread, failing the test if it takes more than 10 s (a blocked open or a read of
/// the whole body), and returns the error with the time it took.
fn refusal(path: &Path, limits: LoadLimits) -> (lodbake_io::FileError, Duration) {
    let path = path.to_path_buf();
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let start = Instant::now();
        let result = load_with_limits(&path, &limits).map(|_| ());
        let _ = send.send((result, start.elapsed()));
    });
    let (result, elapsed) =
        receive.recv_timeout(Duration::from_secs(10)).expect("the load blocked or read the whole file");
    (result.expect_err("the load must be refused"), elapsed)
}

fn assert_quick_one_line(e: &lodbake_io::FileError, elapsed: Duration, expected: &str) {
    let text = e.to_string();
    assert!(text.contains(expected), "{text}");
    assert!(!text.contains('\n'), "{text}");
    assert!(elapsed < Duration::from_secs(2), "{elapsed:?}: {text}");
}

#[test]
fn device_fifo_and_symlink_to_dev_zero_are_refused_without_blocking() {
    let dir = temp_dir("special");
    let zero = dir.join("z.ply");
    symlink("/dev/zero", &zero).unwrap();
    let fifo = dir.join("f.obj");
    let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a NUL-terminated path that outlives the call.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let peak = peak_rss();
    let (e, elapsed) = refusal(&zero, LoadLimits::default());
    assert_quick_one_line(&e, elapsed, "z.ply: is a character device, not a regular file");
    assert_eq!(e.kind, FileErrorKind::Invalid);
    // Nobody writes to the FIFO: a blocking open would hang here.
    let (e, elapsed) = refusal(&fifo, LoadLimits::default());
    assert_quick_one_line(&e, elapsed, "f.obj: is a FIFO (named pipe), not a regular file");
    assert!(peak_rss() < peak + (200 << 20));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A 6 GB file of which only the header is written (`set_len`: the rest is a hole, no disk used).
fn sparse(dir: &Path, name: &str, header: &[u8], len: u64) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, header).unwrap();
    std::fs::OpenOptions::new().write(true).open(&path).unwrap().set_len(len).unwrap();
    path
}

const SIX_GB: u64 = 6_000_000_000;

#[test]
fn a_sparse_6_gb_ply_is_refused_from_its_header() {
    let dir = temp_dir("sparse-ply");
    let header = |faces: u64| {
        format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\n\
             property float z\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n"
        )
        .into_bytes()
    };
    let peak = peak_rss();
    // 6e9 faces: over the default triangle limit.
    let path = sparse(&dir, "limit.ply", &header(6_000_000_000), SIX_GB);
    let (e, elapsed) = refusal(&path, LoadLimits::default());
    assert_quick_one_line(
        &e,
        elapsed,
        "the face element declares at least 6000000000 triangles, over the limit of 50000000 (max_triangles)",
    );
    // With no triangle limit: 6e9 faces of at least 1 byte each do not fit in the bytes after 1000
    // vertices of 12 bytes.
    let unlimited = LoadLimits { max_triangles: u64::MAX, ..LoadLimits::default() };
    let (e, elapsed) = refusal(&path, unlimited);
    assert_quick_one_line(
        &e,
        elapsed,
        "the header declares 6000000000 face elements (at least 1 bytes each)",
    );
    // A header that fits its (600 GB, sparse) file: the file and its 5.9e11-triangle mesh take more
    // memory than any machine has.
    let path = sparse(&dir, "memory.ply", &header(590_000_000_000), 100 * SIX_GB);
    let (e, elapsed) = refusal(&path, unlimited);
    assert_quick_one_line(&e, elapsed, "bytes for the file and the mesh it declares: only");
    assert!(peak_rss() < peak + (200 << 20), "peak resident memory grew by more than 200 MB");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sparse_6_gb_obj_and_lying_glb_are_refused_before_their_body_is_read() {
    let dir = temp_dir("sparse-other");
    let peak = peak_rss();
    // OBJ is streamed: a first "line" of a million zero bytes ends the read.
    let path = sparse(&dir, "zeros.obj", b"v 0 0 0\n", SIX_GB);
    let (e, elapsed) = refusal(&path, LoadLimits::default());
    assert_quick_one_line(&e, elapsed, "zeros.obj: line 2: longer than 1048576 bytes");
    // A GLB header declaring 4 GB in a 12-byte file.
    let path = dir.join("lying.glb");
    let mut glb = b"glTF".to_vec();
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&4_000_000_000u32.to_le_bytes());
    std::fs::write(&path, &glb).unwrap();
    let (e, elapsed) = refusal(&path, LoadLimits::default());
    assert_quick_one_line(
        &e,
        elapsed,
        "lying.glb: truncated GLB: header declares 4000000000 bytes, the file has 12",
    );
    assert!(peak_rss() < peak + (200 << 20));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn regular_files_still_load_and_empty_ones_are_named() {
    let dir = temp_dir("regular");
    let path = dir.join("t.obj");
    std::fs::write(&path, "v 0 0 0\r\nv 1 0 0\nv 0 1 0\nf 1 2 3").unwrap();
    assert_eq!(load(&path).unwrap().mesh.triangle_count(), 1);
    // Through a symlink to a regular file too.
    symlink(&path, dir.join("link.obj")).unwrap();
    assert_eq!(load(&dir.join("link.obj")).unwrap().mesh.triangle_count(), 1);
    std::fs::write(dir.join("empty.ply"), b"").unwrap();
    assert_eq!(load(&dir.join("empty.ply")).unwrap_err().problem, "empty file");
    std::fs::remove_dir_all(&dir).unwrap();
}
