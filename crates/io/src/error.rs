use std::path::{Path, PathBuf};

/// A file that could not be read, parsed or written. Displays as one line: `PATH: PROBLEM`.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub problem: String,
    /// Whose fault it is, hence the exit status a command line tool should give (see [`FileErrorKind`]).
    pub kind: FileErrorKind,
}

/// What kind of failure a [`FileError`] is. A command line tool maps [`FileErrorKind::Invalid`] to its
/// "bad input" status (lodbake: exit 2) and the others to its "internal failure" status (exit 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileErrorKind {
    /// The user must change the input or the path: a malformed file, a file over a [`crate::LoadLimits`]
    /// limit, an input or output that is not a regular file (FIFO, device, directory), an output
    /// folder that lodbake did not write and will not replace.
    Invalid,
    /// The system failed: disk full, permission denied, an I/O error, a failed rename.
    Io,
    /// Another process is writing the same output set ([`crate::OutputSet`]): retry when it is done.
    Busy,
    /// A buffer could not be allocated (the problem names what it was for and its size in bytes).
    OutOfMemory,
}

impl FileError {
    /// A [`FileErrorKind::Invalid`] error: what every loader reports about a file it cannot use.
    pub fn new(path: &Path, problem: impl std::fmt::Display) -> FileError {
        FileError::of_kind(FileErrorKind::Invalid, path, problem)
    }

    /// An error of `kind`.
    pub fn of_kind(kind: FileErrorKind, path: &Path, problem: impl std::fmt::Display) -> FileError {
        FileError { path: path.to_path_buf(), problem: problem.to_string(), kind }
    }

    /// A [`FileErrorKind::Io`] error: `what` failed with `error` (e.g. "cannot write", disk full).
    pub fn io(path: &Path, what: &str, error: std::io::Error) -> FileError {
        FileError::of_kind(FileErrorKind::Io, path, format!("{what}: {error}"))
    }

    /// Whether the user must fix the input or the path ([`FileErrorKind::Invalid`]): exit 2 at the CLI.
    pub fn is_bad_input(&self) -> bool {
        self.kind == FileErrorKind::Invalid
    }
}
