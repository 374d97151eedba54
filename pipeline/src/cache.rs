//! The build cache of `lodbake batch`: completed output sets stored by a content key, so that an
//! unchanged asset is not rebuilt and a second checkout (or a second layout) copies instead of building.
//!
//! In: an asset's [`batch::Asset`] and [`lodbake_io::Probe`]. Out: its key (SHA-256, hex) over the
//! lodbake version and the SHA-256 of the running lodbake executable, the asset's name, its canonical
//! recipe and, for every file its input references (the input first), its path relative to the
//! manifest and the SHA-256 of its bytes (or that it is missing). The executable is in the key because
//! the version stays the same from one build to the next: a rebuilt or upgraded lodbake whose
//! simplifier or bake changed must not be served the outputs an older build cached (as a build
//! system keys an action on its tool's digest). Nothing of the machine enters the key: no absolute
//! path, time or thread count, because the outputs do not depend on them.
//!
//! The cache folder holds one folder set (`lodbake_io::OutputSet`, with its `manifest.json`) per key,
//! written all or nothing like any output. An asset's output folder is up to date when it verifies
//! against its own manifest and that manifest is byte-identical to its key's entry; an entry is
//! restored by copying it through a new output set, every file checked against its hash. A hit touches
//! the entry's manifest, so that [`prune`] removes the entries used longest ago first.

use crate::batch;
use crate::cli::CliError;
use lodbake_io::{MANIFEST_NAME, Manifest};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The cache key of `asset`, whose input references `probe.files` (paths as opened from here; named in
/// the key relative to `base`, the manifest's folder).
pub fn key(asset: &batch::Asset, probe: &lodbake_io::Probe, base: &Path) -> Result<String, CliError> {
    let mut hasher = Sha256::new();
    hasher.update(format!(
        "lodbake {} {}\nname {}\nrecipe {}\n",
        env!("CARGO_PKG_VERSION"),
        executable_digest()?,
        asset.name,
        asset.canonical_recipe
    ));
    for file in &probe.files {
        let shown = file.strip_prefix(base).unwrap_or(file).to_string_lossy().replace('\\', "/");
        let digest = match file_digest(file) {
            Ok(digest) => digest,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => "missing".to_string(),
            Err(e) => return Err(CliError::bad_input(format!("{}: cannot read: {e}", file.display()))),
        };
        hasher.update(format!("file {shown} {digest}\n"));
    }
    Ok(format!("{:x}", hasher.finalize()))
}

/// The SHA-256 (hex) of `file`'s bytes, streamed: an input may be as large as the memory a run of it
/// takes.
fn file_digest(file: &Path) -> std::io::Result<String> {
    let mut hasher = Sha256::new();
    std::io::copy(&mut std::fs::File::open(file)?, &mut hasher)?;
    Ok(format!("{:x}", hasher.finalize()))
}

/// The SHA-256 of the running lodbake executable, read once per process: a batch whose assets are all
/// cached took 0.19-0.22 s with it on this 2-core machine (the release build is 131 MB), instant
/// before.
fn executable_digest() -> Result<&'static str, CliError> {
    static DIGEST: std::sync::OnceLock<Result<String, String>> = std::sync::OnceLock::new();
    let digest = DIGEST.get_or_init(|| {
        let exe = std::env::current_exe().map_err(|e| format!("cannot find the lodbake executable: {e}"))?;
        file_digest(&exe).map_err(|e| format!("{}: cannot read the lodbake executable: {e}", exe.display()))
    });
    digest.as_deref().map_err(|e| CliError::internal(format!("the cache key: {e}")))
}

/// A cache folder.
pub struct Cache {
    pub dir: PathBuf,
}

impl Cache {
    fn entry(&self, key: &str) -> PathBuf {
        self.dir.join(key)
    }

    /// Whether the output folder `out` holds exactly the entry of `key` (and verifies). Touches the
    /// entry when it does.
    pub fn is_current(&self, key: &str, out: &Path) -> bool {
        let entry = self.entry(key).join(MANIFEST_NAME);
        let current = match (std::fs::read(&entry), std::fs::read(out.join(MANIFEST_NAME))) {
            (Ok(a), Ok(b)) => a == b && lodbake_io::verify_folder(out).is_ok(),
            _ => false,
        };
        if current {
            touch(&entry);
        }
        current
    }

    /// Copies the entry of `key` to the output folder `out`, if the cache holds a complete one. False
    /// when it holds none.
    pub fn restore(&self, key: &str, out: &Path) -> Result<bool, CliError> {
        let entry = self.entry(key);
        if lodbake_io::verify_folder(&entry).is_err() {
            return Ok(false);
        }
        copy_set(&entry, out)?;
        touch(&entry.join(MANIFEST_NAME));
        Ok(true)
    }

    /// Stores the output folder `out` (just built) as the entry of `key`.
    pub fn store(&self, key: &str, out: &Path) -> Result<(), CliError> {
        copy_set(out, &self.entry(key)).map(|_| ())
    }
}

/// Marks `manifest` as used now (its modification time), for [`prune`]. A failure only makes the entry
/// look older.
fn touch(manifest: &Path) {
    if let Ok(file) = std::fs::OpenOptions::new().write(true).open(manifest) {
        let _ = file.set_modified(std::time::SystemTime::now());
    }
}

/// Copies the folder set `from` (verified first) to the folder set `to`, all or nothing, checking every
/// copied file against the hash `from`'s manifest lists.
fn copy_set(from: &Path, to: &Path) -> Result<Manifest, CliError> {
    let manifest = lodbake_io::verify_folder(from).map_err(CliError::internal)?;
    let mut set = crate::stages::output_folder(to)?;
    for entry in &manifest.files {
        let source = from.join(&entry.name);
        let mut reader = std::fs::File::open(&source)
            .map_err(|e| CliError::internal(format!("{}: cannot read: {e}", source.display())))?;
        set.write(&entry.name, |w| std::io::copy(&mut reader, w).map(|_| ()))?;
    }
    if set.manifest() != manifest {
        return Err(CliError::internal(format!("{}: changed while it was copied", from.display())));
    }
    Ok(set.commit()?)
}

/// What [`prune`] did.
#[derive(Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct PruneReport {
    pub entries_kept: usize,
    pub bytes_kept: u64,
    pub entries_removed: usize,
    pub bytes_removed: u64,
}

/// Keeps the entries of the cache folder `dir` used most recently that together take at most
/// `max_bytes` and removes the others, and every entry that does not verify (a copy a kill interrupted cannot be one: sets are
/// all or nothing; this is damage from outside). Only folders named by a key are touched.
pub fn prune(dir: &Path, max_bytes: u64) -> Result<PruneReport, CliError> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| CliError::bad_input(format!("{}: {e}", dir.display())))?;
    let mut found = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.len() != 64 || !name.bytes().all(|b| b.is_ascii_hexdigit()) {
            continue;
        }
        let path = entry.path();
        let size =
            lodbake_io::verify_folder(&path).ok().map(|m| m.files.iter().map(|f| f.bytes).sum::<u64>());
        let used = std::fs::metadata(path.join(MANIFEST_NAME)).and_then(|m| m.modified()).ok();
        found.push((path, size, used));
    }
    // Newest first; ties (and entries without a time) by name, so that the choice is reproducible.
    found.sort_by(|a, b| b.2.cmp(&a.2).then_with(|| a.0.cmp(&b.0)));
    let mut report = PruneReport::default();
    let mut full = false;
    for (path, size, _) in found {
        match size {
            Some(size) if !full && report.bytes_kept + size <= max_bytes => {
                report.entries_kept += 1;
                report.bytes_kept += size;
            }
            _ => {
                // Once one entry does not fit, every older one goes: what is kept is the newest.
                full |= size.is_some();
                std::fs::remove_dir_all(&path)
                    .map_err(|e| CliError::internal(format!("{}: cannot remove: {e}", path.display())))?;
                report.entries_removed += 1;
                report.bytes_removed += size.unwrap_or(0);
            }
        }
    }
    Ok(report)
}
