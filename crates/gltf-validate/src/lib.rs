//! lodbake-gltf-validate: the Khronos glTF validator for the test suites, so that `lodbake-io`'s
//! integration tests and the binary's end-to-end tests run it the same way.
//!
//! In: `.glb`/`.gltf` files. Out: the report of `tests/gltf-validator/validate.mjs` (Node, with the
//! validator that `npm ci` installs there), after asserting that it found no error. A dev-dependency
//! only: whether a missing validator skips or fails a test is each suite's choice.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs the validator on `files` and returns its report, panicking with it when it finds errors.
/// `Err` says that the validator is not installed and how to install it.
pub fn validate_gltf<P: AsRef<Path>>(files: &[P]) -> Result<String, String> {
    let folder: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/gltf-validator");
    if !folder.join("node_modules/gltf-validator").is_dir() {
        return Err(format!("the glTF validator is not installed: run `npm ci` in {}", folder.display()));
    }
    let output = Command::new("node")
        .arg(folder.join("validate.mjs"))
        .args(files.iter().map(AsRef::as_ref))
        .output()
        .expect("node runs (install nodejs)");
    let text =
        String::from_utf8_lossy(&output.stdout).into_owned() + &String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "the glTF validator reports errors:\n{text}");
    Ok(text)
}
