//! Helpers shared by end-to-end tests (`mod common;`): a scratch folder per test and the built binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh scratch folder for one test, named after the test binary, the process and the test.
pub fn scratch(test: &str) -> PathBuf {
    let binary = env!("CARGO_CRATE_NAME");
    let dir = std::env::temp_dir().join(format!("lodbake-{binary}-e2e-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `lodbake args`, with `RAYON_NUM_THREADS` set when `threads` is given.
pub fn lodbake(args: &[&str], threads: Option<&str>) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lodbake"));
    command.args(args);
    if let Some(n) = threads {
        command.env("RAYON_NUM_THREADS", n);
    }
    command.output().unwrap()
}

pub fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}
