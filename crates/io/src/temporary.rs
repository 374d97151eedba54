//! Temporary files and folders that never outlive the write that made them.
//!
//! Every temporary is created next to its destination (a rename never crosses file systems) under a
//! short name that fits any file system whatever the destination's name: `.lodbake.tmp-PID-N` for a
//! file, `.lodbake.set-KEY-PID-N` for an [`crate::OutputSet`]'s staging folder, where PID is the writing
//! process and KEY a hash of the set's destination.
//!
//! They are removed:
//! - when the write fails or its guard is dropped ([`Temporary`]);
//! - on SIGINT, SIGTERM or SIGHUP: a live registry of every temporary path, and a thread (signal-hook)
//!   that removes them all and exits with status 128 + the signal number (130, 143, 129), as a process
//!   killed by that signal reports in a shell;
//! - after a `kill -9` (no handler runs): by the next write into the same folder, which removes
//!   `.lodbake.tmp-PID-N` files whose PID is no longer a running process ([`remove_stale`]).
//!
//! Renames into place run under the registry's lock, so the signal thread never removes a path while a
//! rename is moving it.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, Once};

/// The prefix of every temporary file.
const FILE_PREFIX: &str = ".lodbake.tmp-";

/// What the signal thread removes: every temporary alive now, file or folder.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Makes names unique within the process (with the PID, across processes).
static SEQUENCE: AtomicU64 = AtomicU64::new(0);
static HANDLER: Once = Once::new();

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock leaves the list as valid as before: keep using it.
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A temporary file or folder, removed when dropped unless [`Temporary::rename_to`] moved it away.
#[derive(Debug)]
pub(crate) struct Temporary {
    path: PathBuf,
    is_dir: bool,
}

impl Temporary {
    /// A new empty file `.lodbake.tmp-PID-N` in `dir`, open for writing.
    pub fn file(dir: &Path) -> std::io::Result<(Temporary, File)> {
        let mut file = None;
        let temporary = Temporary::create(dir, FILE_PREFIX, false, |path| {
            file = Some(std::fs::OpenOptions::new().write(true).create_new(true).open(path)?);
            Ok(())
        })?;
        Ok((temporary, file.expect("created with the temporary")))
    }

    /// A new empty folder `PREFIX PID-N` in `dir`.
    pub fn dir(dir: &Path, prefix: &str) -> std::io::Result<Temporary> {
        Temporary::create(dir, prefix, true, |path| std::fs::create_dir(path))
    }

    /// The existing file `path`, registered as a temporary: removed when dropped and by the signal
    /// thread (an output set's lock file, which must not outlive its writer).
    pub fn adopt(path: PathBuf) -> Temporary {
        install_signal_handler();
        live().push(path.clone());
        Temporary { path, is_dir: false }
    }

    /// Creates and registers under the lock, so that a signal arriving between the two cannot leave an
    /// unregistered file behind. Retries with the next number if the name exists (a stale temporary of
    /// an earlier process that had our PID).
    fn create(
        dir: &Path,
        prefix: &str,
        is_dir: bool,
        mut make: impl FnMut(&Path) -> std::io::Result<()>,
    ) -> std::io::Result<Temporary> {
        install_signal_handler();
        let mut live = live();
        let mut attempts = 0;
        loop {
            let n = SEQUENCE.fetch_add(1, Ordering::Relaxed);
            let path = dir.join(format!("{prefix}{}-{n}", std::process::id()));
            match make(&path) {
                Ok(()) => {
                    live.push(path.clone());
                    return Ok(Temporary { path, is_dir });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempts < 100 => attempts += 1,
                Err(e) => return Err(e),
            }
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the temporary to `target` (under the registry's lock); it is then no longer removed.
    pub fn rename_to(self, target: &Path) -> std::io::Result<()> {
        let mut live = live();
        std::fs::rename(&self.path, target)?;
        live.retain(|p| p != &self.path);
        drop(live);
        std::mem::forget(self);
        Ok(())
    }

    /// Runs `work` on the temporary's path under the registry's lock: a rename or exchange that must not
    /// race with the signal thread's removal. The temporary stays registered and is removed when dropped.
    pub fn with_lock<T>(&self, work: impl FnOnce(&Path) -> T) -> T {
        let _live = live();
        work(&self.path)
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        let mut live = live();
        remove(&self.path, self.is_dir);
        live.retain(|p| p != &self.path);
    }
}

fn remove(path: &Path, is_dir: bool) {
    let _ = if is_dir { std::fs::remove_dir_all(path) } else { std::fs::remove_file(path) };
}

/// Starts, once per process, the thread that cleans up on SIGINT, SIGTERM and SIGHUP. If the handler
/// cannot be installed, signals keep their default action (temporaries are then left for
/// [`remove_stale`]).
fn install_signal_handler() {
    #[cfg(unix)]
    HANDLER.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        let _ = std::thread::Builder::new().name("lodbake-cleanup".into()).spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // Held until exit: no rename can complete and no temporary be created after this.
                let live = live();
                // Newest first, as drops would: an output set's staging folder before its lock file.
                for path in live.iter().rev() {
                    remove(path, path.is_dir());
                }
                std::process::exit(128 + signal);
            }
        });
    });
}

/// Removes the temporary files in `dir` left by processes that no longer run (killed with SIGKILL, or
/// by a power cut). Files of running processes, ours included, are left alone. Errors are ignored: this
/// is housekeeping, and a file that cannot be removed now will be tried again by the next write.
pub(crate) fn remove_stale(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix(FILE_PREFIX)).and_then(owner_pid) else {
            continue;
        };
        if !is_running(pid) && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The PID in `PID-N`, the end of a temporary's name.
pub(crate) fn owner_pid(rest: &str) -> Option<u32> {
    let (pid, n) = rest.split_once('-')?;
    n.parse::<u64>().ok()?;
    pid.parse().ok().filter(|&pid| pid > 0)
}

/// Whether process `pid` exists (possibly another user's: then it cannot be signalled but is alive).
pub(crate) fn is_running(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else { return true };
        // SAFETY: kill with signal 0 only checks that the process exists; it sends nothing.
        if unsafe { libc::kill(pid, 0) } == 0 {
            return true;
        }
        std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::temp_dir;

    #[test]
    fn temporaries_are_removed_when_dropped_and_names_carry_the_pid() {
        let dir = temp_dir("temporary");
        let (temporary, _file) = Temporary::file(&dir).unwrap();
        let name = temporary.path().file_name().unwrap().to_str().unwrap().to_string();
        assert_eq!(owner_pid(name.strip_prefix(FILE_PREFIX).unwrap()), Some(std::process::id()));
        assert!(live().contains(&temporary.path().to_path_buf()));
        drop(temporary);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn stale_temporaries_of_dead_processes_only_are_removed() {
        let dir = temp_dir("stale");
        // A PID that cannot be running: above the kernel's maximum (4194304 on Linux).
        let dead = dir.join(format!("{FILE_PREFIX}999999999-0"));
        let ours = dir.join(format!("{FILE_PREFIX}{}-77", std::process::id()));
        let user = dir.join(".lodbake.tmp-notes.txt");
        for path in [&dead, &ours, &user] {
            std::fs::write(path, b"x").unwrap();
        }
        assert!(!is_running(999_999_999) && is_running(std::process::id()));
        remove_stale(&dir);
        assert!(!dead.exists() && ours.exists() && user.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
