//! Single-file outputs (issue 17, items 1, 5 and 7): what is not a regular file is never replaced, a
//! symlink to one is written through, names up to the file system's limit work, and temporaries never
//! outlive their write: removed on SIGINT/SIGTERM, and left by a killed process only until the next
//! write into the folder.

use lodbake_io::{FileErrorKind, write_atomically, write_file_atomically};
use std::os::unix::fs::{FileTypeExt, symlink};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lodbake-outputs-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a NUL-terminated path that outlives the call.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "mkfifo {}", path.display());
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    names
}

#[test]
fn outputs_that_are_not_regular_files_are_refused_and_left_alone() {
    let dir = temp_dir("refused");
    let fifo = dir.join("pipe.png");
    mkfifo(&fifo);
    std::fs::create_dir(dir.join("folder.png")).unwrap();
    // A link to the device node instead of the node itself: /dev/full is never at risk.
    symlink("/dev/full", dir.join("full.png")).unwrap();
    symlink(&fifo, dir.join("to-pipe.png")).unwrap();
    symlink(dir.join("nothing"), dir.join("dangling.png")).unwrap();
    let cases = [
        ("pipe.png", "is a FIFO (named pipe), not a regular file: refusing to replace it"),
        ("folder.png", "is a directory, not a regular file: refusing to replace it"),
        ("full.png", "is a symbolic link to a character device, not a regular file: refusing to replace it"),
        (
            "to-pipe.png",
            "is a symbolic link to a FIFO (named pipe), not a regular file: refusing to replace it",
        ),
        ("dangling.png", "is a dangling symbolic link, not a regular file: refusing to replace it"),
    ];
    let before = names(&dir);
    for (name, problem) in cases {
        let path = dir.join(name);
        let e = write_file_atomically(&path, b"PNG").unwrap_err();
        assert_eq!(e.to_string(), format!("{}: {problem}", path.display()));
        assert_eq!(e.kind, FileErrorKind::Invalid, "{name}");
        assert!(e.is_bad_input());
    }
    // Nothing was created, replaced or left behind.
    assert_eq!(names(&dir), before);
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
    assert!(std::fs::read_link(dir.join("full.png")).unwrap() == Path::new("/dev/full"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_symlink_to_a_regular_file_is_written_through() {
    let dir = temp_dir("through");
    std::fs::create_dir(dir.join("real")).unwrap();
    let target = dir.join("real").join("mesh.glb");
    std::fs::write(&target, b"old").unwrap();
    let link = dir.join("link.glb");
    symlink("real/mesh.glb", &link).unwrap();
    write_file_atomically(&link, b"new content").unwrap();
    assert_eq!(std::fs::read_link(&link).unwrap(), Path::new("real/mesh.glb"), "the link stays a link");
    assert_eq!(std::fs::read(&target).unwrap(), b"new content");
    // The temporary went beside the target and is gone.
    assert_eq!(names(&dir.join("real")), ["mesh.glb"]);
    assert_eq!(names(&dir), ["link.glb", "real"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn names_up_to_255_bytes_work_and_longer_ones_are_one_line_path_errors() {
    let dir = temp_dir("long-names");
    for len in [246, 250, 255] {
        let name = format!("{}.png", "n".repeat(len - 4));
        write_file_atomically(&dir.join(&name), b"x").unwrap();
        assert_eq!(std::fs::read(dir.join(&name)).unwrap(), b"x", "{len}-byte name");
    }
    let too_long = dir.join(format!("{}.png", "n".repeat(252)));
    let e = write_file_atomically(&too_long, b"x").unwrap_err();
    assert_eq!(e.kind, FileErrorKind::Invalid, "{e}");
    assert!(!e.to_string().contains('\n') && e.to_string().contains("cannot write"), "{e}");
    assert_eq!(names(&dir).len(), 3, "no temporary left: {:?}", names(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stale_temporaries_of_killed_processes_are_removed_by_the_next_write() {
    let dir = temp_dir("stale");
    // What a writer killed with SIGKILL leaves: PID 999999999 cannot be running (above pid_max).
    std::fs::write(dir.join(".lodbake.tmp-999999999-3"), b"partial").unwrap();
    std::fs::write(dir.join("keep.txt"), b"user file").unwrap();
    write_file_atomically(&dir.join("out.png"), b"png").unwrap();
    assert_eq!(names(&dir), ["keep.txt", "out.png"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Run by [`signals_remove_the_temporary_and_exit_with_128_plus_the_signal`] in a child process: writes
/// `LODBAKE_SLOW_WRITE` slowly, announcing when the temporary exists, until a signal ends it.
#[test]
#[ignore = "helper: the signal test runs it in a child process"]
fn slow_writer_child() {
    let path = PathBuf::from(std::env::var_os("LODBAKE_SLOW_WRITE").expect("run by the signal test"));
    write_atomically(&path, |w| {
        use std::io::Write;
        w.write_all(b"started")?;
        w.flush()?;
        std::fs::write(path.with_extension("ready"), b"")?;
        std::thread::sleep(Duration::from_secs(60));
        Ok(())
    })
    .unwrap();
}

#[test]
fn signals_remove_the_temporary_and_exit_with_128_plus_the_signal() {
    for (signal, status) in [(libc::SIGTERM, 143), (libc::SIGINT, 130)] {
        let dir = temp_dir(&format!("signal-{signal}"));
        let path = dir.join("out.png");
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--ignored", "--exact", "slow_writer_child", "--nocapture", "--test-threads=1"])
            .env("LODBAKE_SLOW_WRITE", &path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while !path.with_extension("ready").exists() {
            assert!(start.elapsed() < Duration::from_secs(30), "the child never started writing");
            std::thread::sleep(Duration::from_millis(10));
        }
        assert!(names(&dir).iter().any(|n| n.starts_with(".lodbake.tmp-")), "{:?}", names(&dir));
        // SAFETY: signalling our own child.
        assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
        let exit = child.wait().unwrap();
        assert_eq!(exit.code(), Some(status), "signal {signal}");
        assert_eq!(names(&dir), ["out.ready"], "signal {signal}: temporary left or output written");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
