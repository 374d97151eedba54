//! Helpers of the io integration tests: scratch folders, the bundled glTF samples, the validator.

#![allow(dead_code)] // each test file uses its own subset

use std::path::{Path, PathBuf};

/// A fresh empty folder for one test.
pub fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lodbake-io-it-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `assets/gltf-samples` of the repository.
pub fn samples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/gltf-samples")
}

/// The `.gltf` file of the bundled sample `name`; fails (never skips) when it is missing.
pub fn sample(name: &str) -> PathBuf {
    let path = samples_dir().join(name).join("glTF").join(format!("{name}.gltf"));
    assert!(path.is_file(), "{} is missing from the repository", path.display());
    path
}

/// Every bundled sample's name, sorted.
pub fn sample_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(samples_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("glTF").is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The glTF validator's report on `files`; the validator must be installed (`npm ci` in
/// tests/gltf-validator), or the test fails saying so.
pub fn validate_gltf(files: &[PathBuf]) -> String {
    lodbake_gltf_validate::validate_gltf(files).unwrap_or_else(|missing| panic!("{missing}"))
}
