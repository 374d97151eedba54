//! Make/Ninja depfiles (`--depfile OUT.d`): one rule, `TARGET: INPUT...`, naming every file a run read,
//! so that a build system reruns the action when any of them changes (Ninja: `deps = gcc`).
//!
//! In: the target (the file a build edge declares as its output) and the recipe a run read. Out: the
//! depfile, written atomically: the recipe, then the input and every file it references
//! ([`lodbake_io::probe`]: a glTF's buffers and images, an OBJ's MTL files and textures), paths as the
//! run opened them (relative stays relative, so the depfile is the same in every checkout).

use crate::cli::CliError;
use crate::recipe::{InputSource, Plan};
use std::path::{Path, PathBuf};

/// The files a run of `plan`, read from `recipe`, depends on.
pub fn inputs_of(recipe: &Path, plan: &Plan) -> Result<Vec<PathBuf>, CliError> {
    let mut files = vec![recipe.to_path_buf()];
    if let InputSource::File { path, .. } = &plan.input {
        files.extend(lodbake_io::probe(path)?.files);
    }
    Ok(files)
}

/// The target a run of `plan` is declared by: its output folder's `manifest.json`, written last.
pub fn target_of(plan: &Plan) -> PathBuf {
    plan.output.dir.join(lodbake_io::MANIFEST_NAME)
}

/// Writes the depfile `path`: `target` depends on `inputs`.
pub fn write(path: &Path, target: &Path, inputs: &[PathBuf]) -> Result<(), CliError> {
    let mut text = escape(target);
    text.push(':');
    for input in inputs {
        text.push_str(" \\\n  ");
        text.push_str(&escape(input));
    }
    text.push('\n');
    Ok(lodbake_io::write_file_atomically(path, text.as_bytes())?)
}

/// A path as Make and Ninja read it: spaces and `#` after a backslash, `$` doubled.
fn escape(path: &Path) -> String {
    let mut out = String::new();
    for c in path.to_string_lossy().chars() {
        match c {
            ' ' | '#' => out.extend(['\\', c]),
            '$' => out.push_str("$$"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_depfile_is_one_rule_with_escaped_paths() {
        let dir = std::env::temp_dir().join(format!("lodbake-depfile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.d");
        let inputs = [PathBuf::from("r.toml"), PathBuf::from("my mesh#1$.obj")];
        write(&path, Path::new("out/a/manifest.json"), &inputs).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "out/a/manifest.json: \\\n  r.toml \\\n  my\\ mesh\\#1$$.obj\n");
    }
}
