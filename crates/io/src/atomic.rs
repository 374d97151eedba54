//! Atomic output: write to a temporary file in the destination's folder, flush it to disk, rename it
//! over the final name. A process killed midway leaves at most a `.lodbake.tmp-PID-N` file (removed on
//! SIGINT/SIGTERM, and by the next write into that folder once PID has exited: see [`crate::temporary`]),
//! never a truncated file under the name a later build step looks for.
//!
//! Only regular files are replaced. An output path that exists and is anything else (a directory, a
//! FIFO, a device such as `/dev/full`, a socket, a dangling symlink) is refused with a
//! [`FileErrorKind::Invalid`] error before anything is written. A symlink to a regular file is written
//! through: the file it points to is replaced (the temporary goes next to that file, the rename onto it)
//! and the link stays a link.

use crate::input::describe;
use crate::temporary::{Temporary, remove_stale};
use crate::{FileError, FileErrorKind};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `path` through `write`, atomically. On any error the temporary file is removed and `path` is
/// left as it was. Errors: [`FileErrorKind::Invalid`] for an output that is not a regular file (or a
/// link to one) and for a name the file system refuses; [`FileErrorKind::Io`] for a failed write.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), FileError> {
    let target = output_target(path)?;
    let dir = match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    remove_stale(dir);
    let (temporary, file) = Temporary::file(dir).map_err(|e| write_error(path, e))?;
    let mut writer = BufWriter::new(file);
    let written = (|| {
        write(&mut writer)?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()
    })();
    written.map_err(|e| write_error(path, e))?;
    temporary.rename_to(&target).map_err(|e| write_error(path, e))?;
    sync_dir(dir);
    Ok(())
}

/// [`write_atomically`] for bytes already in memory.
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    write_atomically(path, |w| w.write_all(bytes))
}

/// Refuses, as [`write_atomically`] would, an output `path` that exists and is not a regular file (or a
/// symlink to one): for a command to check its outputs before any work.
pub fn check_output_file(path: &Path) -> Result<(), FileError> {
    output_target(path).map(|_| ())
}

/// The file the rename must replace: `path` itself, or the regular file a symlink at `path` resolves
/// to. Anything else that exists at `path` is refused.
pub(crate) fn output_target(path: &Path) -> Result<PathBuf, FileError> {
    let refuse = |what: String| {
        FileError::of_kind(
            FileErrorKind::Invalid,
            path,
            format!("is {what}, not a regular file: refusing to replace it"),
        )
    };
    let metadata = match std::fs::symlink_metadata(path) {
        Ok(metadata) => metadata,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(path.to_path_buf()),
        Err(e) => return Err(write_error(path, e)),
    };
    let kind = metadata.file_type();
    if kind.is_file() {
        return Ok(path.to_path_buf());
    }
    if !kind.is_symlink() {
        return Err(refuse(describe(&kind).to_string()));
    }
    match std::fs::metadata(path) {
        Ok(target) if target.is_file() => std::fs::canonicalize(path).map_err(|e| write_error(path, e)),
        Ok(target) => Err(refuse(format!("a symbolic link to {}", describe(&target.file_type())))),
        Err(_) => Err(refuse("a dangling symbolic link".to_string())),
    }
}

/// A failed write: [`FileErrorKind::Invalid`] when the path is at fault (a name too long, a missing
/// folder, a file where a folder should be), else [`FileErrorKind::Io`].
pub(crate) fn write_error(path: &Path, e: std::io::Error) -> FileError {
    use std::io::ErrorKind;
    let kind = match e.kind() {
        ErrorKind::InvalidFilename | ErrorKind::NotFound | ErrorKind::NotADirectory => FileErrorKind::Invalid,
        _ => FileErrorKind::Io,
    };
    FileError::of_kind(kind, path, format!("cannot write: {e}"))
}

/// Flushes `dir`'s entries to disk, so that the rename survives a power cut. Best effort: some file
/// systems cannot sync a folder, and the file's own data is already on disk.
pub(crate) fn sync_dir(dir: &Path) {
    if let Ok(dir) = File::open(dir) {
        let _ = dir.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_nothing_under_either_name() {
        let dir = crate::test_util::temp_dir("atomic");
        let path = dir.join("out.bin");
        let err = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("out.bin") && err.to_string().contains("disk full"), "{err}");
        assert_eq!(err.kind, FileErrorKind::Io);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        write_file_atomically(&path, b"whole").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"whole");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
