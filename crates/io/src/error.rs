use std::path::{Path, PathBuf};

/// A file that could not be read, parsed or written. Displays as one line: `PATH: PROBLEM`.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub problem: String,
}

impl FileError {
    pub fn new(path: &Path, problem: impl std::fmt::Display) -> FileError {
        FileError { path: path.to_path_buf(), problem: problem.to_string() }
    }
}
