//! All-or-nothing output sets: several files that a reader must see together (a baked `.glb` and its
//! maps, a demo folder and the `report.json` that describes it), written so that a reader, a kill at any
//! point, a full disk or a second writer never leaves a mix of old and new files.
//!
//! Every file is staged in a hidden folder next to the destination (`.lodbake.set-KEY-PID-N`, on the
//! same file system), written and flushed to disk, hashed (SHA-256) and listed in a [`Manifest`]; the
//! set is put in place only by [`OutputSet::commit`], after everything else succeeded. Two kinds:
//!
//! **A folder set** ([`OutputSet::new`]): the destination folder *is* the set (e.g. `out/demo/`), and
//! `manifest.json` in it lists every other file with its size and hash. Commit swaps the staged folder
//! and the destination:
//! - on Linux, with one `renameat2(RENAME_EXCHANGE)`, which POSIX readers see atomically: before it the
//!   old complete folder, after it the new complete one, and a kill -9 at any instant leaves one or the
//!   other (plus a hidden staging folder that the next set of that destination removes);
//! - where the file system cannot exchange, with two renames (destination to `.lodbake.old-KEY-PID-N`,
//!   staged folder to the destination). Between them the destination is briefly absent; a kill there
//!   leaves both complete folders, and the next [`OutputSet::new`] of that destination finishes the swap
//!   (the staged folder's `manifest.json`, written last, proves it complete) before anything else.
//!
//!   An existing destination is replaced only if it is empty or holds a `manifest.json` (a set lodbake
//!   wrote): `-o ~` never deletes a home folder.
//!
//! **Files beside others** ([`OutputSet::beside`]): the set's files go into a folder that holds other
//! files too (`baked.glb`, `baked_normal.png` and `baked_height.png` in the user's folder), so no
//! folder can be swapped. Commit writes the manifest into the staging folder as a journal, then renames
//! each file into place (each rename atomic), then removes the staging folder. A kill during the renames
//! leaves some new files beside old ones *until the next [`OutputSet::beside`] with the same key*,
//! which replays the journal (rolls forward) first: what is atomic here is each file, and the set after
//! recovery. A reader that must never see a mix uses a folder set.
//!
//! Concurrent writers of one destination: each set holds an exclusive lock (`flock` through
//! [`File::try_lock`]) on `.lodbake.lock-KEY` next to it from creation to commit; a second writer fails
//! at once with [`FileErrorKind::Busy`]. The set removes its lock file when it is done (committed or
//! dropped), so nothing but the outputs stays beside them; only a killed writer leaves one, which the
//! next writer takes over and removes. KEY is 16 hex digits of the SHA-256 of `folder:NAME` (NAME the
//! destination folder's name) or `beside:KEY` (the key given), so every name fits any file system.

use crate::atomic::{output_target, sync_dir, write_error};
use crate::temporary::{Temporary, is_running, owner_pid};
use crate::{FileError, FileErrorKind};
use sha2::{Digest, Sha256};
use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// The name of the manifest in a folder set (and of the journal in a staging folder).
pub const MANIFEST_NAME: &str = "manifest.json";
const STAGING_PREFIX: &str = ".lodbake.set-";
const OLD_PREFIX: &str = ".lodbake.old-";
const LOCK_PREFIX: &str = ".lodbake.lock-";

/// Every file of a set with its size and SHA-256, sorted by name: the `files` list a `report.json` can
/// embed (`serde` gives `{"files": [{"name": ..., "bytes": ..., "sha256": ...}]}`).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    pub files: Vec<ManifestEntry>,
}

/// One file of a [`Manifest`].
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ManifestEntry {
    /// The file name in the set (no folder part).
    pub name: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the content, 64 lowercase hex digits.
    pub sha256: String,
}

#[derive(Debug)]
enum Kind {
    /// The destination folder is the set.
    Folder { dest: PathBuf },
    /// The files go into `folder`, each to the resolved target of its name there.
    Beside { folder: PathBuf, targets: Vec<PathBuf> },
}

/// A set of output files being written; nothing is visible at the destination until [`Self::commit`].
/// Dropped without a commit, it removes what it staged and leaves the destination as it was.
#[derive(Debug)]
pub struct OutputSet {
    kind: Kind,
    /// Declared before `_lock`: the staging folder is removed while the lock is still held.
    staging: Temporary,
    manifest: Manifest,
    _lock: SetLock,
}

/// A set's held lock: its open, locked `.lodbake.lock-KEY` file. Dropped, it removes the file while
/// still holding the lock (the fields drop in order), then closes it, which unlocks; the signal thread
/// removes it too ([`Temporary::adopt`]). A writer that opened the file before the removal and locks it
/// after sees that the path no longer names its file and starts again ([`lock`]), so two writers never
/// each hold a lock of the same key.
#[derive(Debug)]
struct SetLock {
    /// Where an open file cannot be removed (Windows), it stays, as a killed writer's does.
    _path: Temporary,
    /// Held for its lock: closing it unlocks.
    _file: File,
}

impl OutputSet {
    /// A set that is the whole folder `dest` (created with its parents as needed). Refused
    /// ([`FileErrorKind::Invalid`]) if `dest` exists and is not a folder (or a symlink to one), or is a
    /// folder that is neither empty nor a set lodbake wrote (no `manifest.json`); [`FileErrorKind::Busy`]
    /// if another process is writing it. First finishes or removes what a killed writer left.
    pub fn new(dest: &Path) -> Result<OutputSet, FileError> {
        let dest = match std::fs::symlink_metadata(dest) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => dest.to_path_buf(),
            Err(e) => return Err(write_error(dest, e)),
            Ok(_) => std::fs::canonicalize(dest).map_err(|e| write_error(dest, e))?,
        };
        let name = dest.file_name().ok_or_else(|| FileError::new(&dest, "not a folder name"))?;
        let parent = parent_of(&dest);
        std::fs::create_dir_all(&parent).map_err(|e| write_error(&parent, e))?;
        let key = key_of(&format!("folder:{}", name.to_string_lossy()));
        let lock = lock(&parent, &key, &dest)?;
        recover_folder(&parent, &key, &dest)?;
        if let Ok(metadata) = std::fs::metadata(&dest) {
            if !metadata.is_dir() {
                let what = crate::input::describe(&metadata.file_type());
                return Err(FileError::new(
                    &dest,
                    format!("is {what}, not a folder: refusing to replace it"),
                ));
            }
            let mut entries = std::fs::read_dir(&dest).map_err(|e| write_error(&dest, e))?;
            if !dest.join(MANIFEST_NAME).is_file() && entries.next().is_some() {
                return Err(FileError::new(
                    &dest,
                    format!(
                        "holds files but no {MANIFEST_NAME}, so lodbake did not write it: refusing to \
                         replace it (remove it or choose another folder)"
                    ),
                ));
            }
        }
        let staging =
            Temporary::dir(&parent, &format!("{STAGING_PREFIX}{key}-")).map_err(|e| write_error(&dest, e))?;
        Ok(OutputSet { kind: Kind::Folder { dest }, staging, manifest: Manifest::default(), _lock: lock })
    }

    /// A set of files that go into the existing folder `folder` beside other files; `key` names the set
    /// for its lock and its recovery (e.g. the main output's file name, `baked.glb`). First replays the
    /// journal of a writer of the same key that was killed during its commit.
    pub fn beside(folder: &Path, key: &str) -> Result<OutputSet, FileError> {
        let folder = if folder.as_os_str().is_empty() { Path::new(".") } else { folder };
        if !folder.is_dir() {
            return Err(FileError::new(folder, "is not a folder"));
        }
        let key = key_of(&format!("beside:{key}"));
        let lock = lock(folder, &key, folder)?;
        recover_beside(folder, &key)?;
        let staging =
            Temporary::dir(folder, &format!("{STAGING_PREFIX}{key}-")).map_err(|e| write_error(folder, e))?;
        let kind = Kind::Beside { folder: folder.to_path_buf(), targets: Vec::new() };
        Ok(OutputSet { kind, staging, manifest: Manifest::default(), _lock: lock })
    }

    /// Stages `bytes` as the file `name` of the set.
    pub fn add(&mut self, name: &str, bytes: &[u8]) -> Result<(), FileError> {
        self.write(name, |w| w.write_all(bytes)).map(|_| ())
    }

    /// Stages the file `name`, written by `write` (streamed, and seekable as image encoders need). `name`
    /// is a plain file name, not yet in the set, not `manifest.json` and not starting with `.lodbake.`.
    /// Returns the file's size in bytes.
    pub fn write(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
    ) -> Result<u64, FileError> {
        let path = self.staged_path(name);
        let bad = |problem: &str| FileError::new(&path, format!("cannot add {name:?} to the set: {problem}"));
        if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\', '\0']) {
            return Err(bad("not a plain file name"));
        }
        if name == MANIFEST_NAME || name.starts_with(".lodbake.") {
            return Err(bad("the name is reserved"));
        }
        if self.manifest.files.iter().any(|f| f.name == name) {
            return Err(bad("already added"));
        }
        let target = match &self.kind {
            Kind::Beside { folder, .. } => Some(output_target(&folder.join(name))?),
            Kind::Folder { .. } => None,
        };
        let written = (|| {
            let mut writer = BufWriter::new(File::create_new(&path)?);
            write(&mut writer)?;
            writer.into_inner().map_err(|e| e.into_error())?.sync_all()?;
            hash_file(&path)
        })();
        let (bytes, sha256) = written.map_err(|e| {
            let _ = std::fs::remove_file(&path);
            write_error(&path, e)
        })?;
        if let (Kind::Beside { targets, .. }, Some(target)) = (&mut self.kind, target) {
            targets.push(target);
        }
        self.manifest.files.push(ManifestEntry { name: name.to_string(), bytes, sha256 });
        Ok(bytes)
    }

    /// Where the staged file `name` is until the commit: to read back what was added (a report page
    /// that embeds the images written before it). Never a path to keep.
    pub fn staged_path(&self, name: &str) -> PathBuf {
        self.staging.path().join(name)
    }

    /// The files added so far, sorted by name (for a report written into the set last).
    pub fn manifest(&self) -> Manifest {
        let mut manifest = self.manifest.clone();
        manifest.files.sort_by(|a, b| a.name.cmp(&b.name));
        manifest
    }

    /// Puts the set in place (see the module doc for what is atomic) and returns its manifest.
    pub fn commit(self) -> Result<Manifest, FileError> {
        let manifest = self.manifest();
        let journal = self.staged_path(MANIFEST_NAME);
        let mut json = serde_json::to_vec_pretty(&manifest).expect("a manifest serialises");
        json.push(b'\n');
        let written = (|| {
            let mut file = std::fs::OpenOptions::new().write(true).create_new(true).open(&journal)?;
            file.write_all(&json)?;
            file.sync_all()
        })();
        written.map_err(|e| write_error(&journal, e))?;
        sync_dir(self.staging.path());
        match &self.kind {
            Kind::Folder { dest } => swap_into_place(self.staging, dest)?,
            Kind::Beside { folder, targets } => {
                let moves: Vec<(PathBuf, PathBuf)> = manifest_order(&self.manifest, targets)
                    .map(|(name, target)| (self.staging.path().join(name), target.clone()))
                    .collect();
                self.staging.with_lock(|_| {
                    moves
                        .iter()
                        .try_for_each(|(from, to)| std::fs::rename(from, to).map_err(|e| write_error(to, e)))
                })?;
                for target in targets {
                    sync_dir(&parent_of(target));
                }
                sync_dir(folder);
            }
        }
        Ok(manifest)
    }
}

/// The (name, target) pairs of a beside set, in the order the files were added.
fn manifest_order<'a>(
    manifest: &'a Manifest,
    targets: &'a [PathBuf],
) -> impl Iterator<Item = (&'a str, &'a PathBuf)> {
    manifest.files.iter().map(|f| f.name.as_str()).zip(targets)
}

/// The size and SHA-256 (hex) of the file at `path`, read in 64 KiB blocks.
fn hash_file(path: &Path) -> std::io::Result<(u64, String)> {
    let mut file = File::open(path)?;
    let (mut hasher, mut bytes, mut block) = (Sha256::new(), 0u64, vec![0u8; 1 << 16]);
    loop {
        match file.read(&mut block)? {
            0 => return Ok((bytes, hex(&hasher.finalize()))),
            n => {
                hasher.update(&block[..n]);
                bytes += n as u64;
            }
        }
    }
}

/// Reads the `manifest.json` of the folder set `dir` and checks that the folder holds exactly the
/// files it lists, with their sizes and hashes. Returns the manifest; an error names the first file
/// that differs.
pub fn verify_folder(dir: &Path) -> Result<Manifest, FileError> {
    let manifest_path = dir.join(MANIFEST_NAME);
    let text = std::fs::read(&manifest_path)
        .map_err(|e| FileError::new(&manifest_path, format!("cannot read: {e}")))?;
    let manifest: Manifest = serde_json::from_slice(&text)
        .map_err(|e| FileError::new(&manifest_path, format!("invalid manifest: {e}")))?;
    for entry in &manifest.files {
        let path = dir.join(&entry.name);
        let (bytes, sha256) =
            hash_file(&path).map_err(|e| FileError::new(&path, format!("cannot read: {e}")))?;
        if bytes != entry.bytes || sha256 != entry.sha256 {
            return Err(FileError::new(&path, "differs from the manifest (size or SHA-256)"));
        }
    }
    let listed = manifest.files.len() + 1;
    let present = std::fs::read_dir(dir).map_err(|e| write_error(dir, e))?.count();
    if present != listed {
        return Err(FileError::new(dir, format!("holds {present} files, the manifest lists {listed}")));
    }
    Ok(manifest)
}

/// Puts the complete staged folder at `dest`: a rename if `dest` does not exist, else an atomic exchange
/// (the old set then sits at the staging path and is removed with it), else two renames.
fn swap_into_place(staging: Temporary, dest: &Path) -> Result<(), FileError> {
    let parent = parent_of(dest);
    if std::fs::symlink_metadata(dest).is_err() {
        staging.rename_to(dest).map_err(|e| write_error(dest, e))?;
        sync_dir(&parent);
        return Ok(());
    }
    let swapped = staging.with_lock(|staged| match exchange(staged, dest) {
        Ok(()) => Ok(()),
        Err(e) if exchange_unsupported(&e) => {
            let old = parent.join(format!("{OLD_PREFIX}{}", staged_suffix(staged)));
            std::fs::rename(dest, &old)?;
            if let Err(e) = std::fs::rename(staged, dest) {
                let _ = std::fs::rename(&old, dest);
                return Err(e);
            }
            // The old set now sits where the staging folder was: dropping the staging guard removes it.
            std::fs::rename(&old, staged)
        }
        Err(e) => Err(e),
    });
    swapped.map_err(|e| write_error(dest, e))?;
    sync_dir(&parent);
    drop(staging);
    Ok(())
}

/// The `KEY-PID-N` end of a staging folder's name.
fn staged_suffix(staged: &Path) -> String {
    let name = staged.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    name.strip_prefix(STAGING_PREFIX).unwrap_or(&name).to_string()
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let a = std::ffi::CString::new(a.as_os_str().as_bytes())?;
    let b = std::ffi::CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: two NUL-terminated paths that live across the call; renameat2 reads them only.
    let result = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if result == 0 { Ok(()) } else { Err(std::io::Error::last_os_error()) }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::ErrorKind::Unsupported.into())
}

/// Whether `exchange` failed because the kernel or file system cannot exchange (not a real failure).
fn exchange_unsupported(e: &std::io::Error) -> bool {
    #[cfg(target_os = "linux")]
    if matches!(e.raw_os_error(), Some(libc::EINVAL | libc::ENOSYS | libc::EOPNOTSUPP)) {
        return true;
    }
    e.kind() == std::io::ErrorKind::Unsupported
}

/// Takes the set's lock file `.lodbake.lock-KEY` in `dir`, or fails with [`FileErrorKind::Busy`].
fn lock(dir: &Path, key: &str, dest: &Path) -> Result<SetLock, FileError> {
    let path = dir.join(format!("{LOCK_PREFIX}{key}"));
    let busy = || {
        FileError::of_kind(
            FileErrorKind::Busy,
            dest,
            format!("another process is writing this output set (it holds {})", path.display()),
        )
    };
    // Each retry follows a writer that finished between our open and our lock; a few in a row mean
    // writers come and go faster than we can look, which is a busy destination too.
    for _ in 0..16 {
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| write_error(&path, e))?;
        match file.try_lock() {
            Ok(()) if names_file(&path, &file) => {
                return Ok(SetLock { _path: Temporary::adopt(path), _file: file });
            }
            Ok(()) => continue,
            Err(std::fs::TryLockError::WouldBlock) => return Err(busy()),
            Err(std::fs::TryLockError::Error(e)) => return Err(write_error(&path, e)),
        }
    }
    Err(busy())
}

/// Whether `path` still names the open `file` (not removed, not replaced by another file).
fn names_file(path: &Path, file: &File) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(path), file.metadata()) {
            (Ok(a), Ok(b)) => (a.dev(), a.ino()) == (b.dev(), b.ino()),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (path, file);
        true
    }
}

/// The staging and old folders of `key` in `dir` whose writer no longer runs, with whether each is a
/// staging folder (else an old set).
fn dead_folders(dir: &Path, key: &str) -> Vec<(PathBuf, bool)> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let (staging, old) = (format!("{STAGING_PREFIX}{key}-"), format!("{OLD_PREFIX}{key}-"));
    let mut found: Vec<(PathBuf, bool)> = entries
        .flatten()
        .filter_map(|entry| {
            let name = entry.file_name().into_string().ok()?;
            let (rest, is_staging) = match name.strip_prefix(&staging) {
                Some(rest) => (rest, true),
                None => (name.strip_prefix(&old)?, false),
            };
            let pid = owner_pid(rest)?;
            (!is_running(pid) || pid == std::process::id()).then(|| (entry.path(), is_staging))
        })
        .collect();
    found.sort();
    found
}

/// Finishes a two-rename swap of `dest` that a kill interrupted, then removes what dead writers left.
/// A staging folder of our own PID can only be left by a set of this process that was leaked with
/// `mem::forget`, or by an earlier process that had our PID: both are dead writers too (we hold the lock).
fn recover_folder(parent: &Path, key: &str, dest: &Path) -> Result<(), FileError> {
    let leftovers = dead_folders(parent, key);
    if std::fs::symlink_metadata(dest).is_err()
        && let Some((complete, _)) =
            leftovers.iter().find(|(path, is_staging)| *is_staging && path.join(MANIFEST_NAME).is_file())
    {
        std::fs::rename(complete, dest).map_err(|e| write_error(dest, e))?;
    }
    for (path, _) in leftovers {
        let _ = std::fs::remove_dir_all(path);
    }
    Ok(())
}

/// Replays the journal of a beside set of `key` whose writer was killed during its commit (moves the
/// files it had not moved yet), and removes staging folders of killed writers that had not committed.
fn recover_beside(folder: &Path, key: &str) -> Result<(), FileError> {
    for (staged, _) in dead_folders(folder, key) {
        if let Ok(journal) = std::fs::read(staged.join(MANIFEST_NAME))
            && let Ok(manifest) = serde_json::from_slice::<Manifest>(&journal)
        {
            for entry in &manifest.files {
                let from = staged.join(&entry.name);
                if from.is_file() {
                    let to = output_target(&folder.join(&entry.name))?;
                    std::fs::rename(&from, &to).map_err(|e| write_error(&to, e))?;
                }
            }
            sync_dir(folder);
        }
        let _ = std::fs::remove_dir_all(&staged);
    }
    Ok(())
}

fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// 16 hex digits of the SHA-256 of `name`: a fixed-length stand-in for a name of any length.
fn key_of(name: &str) -> String {
    hex(&Sha256::digest(name.as_bytes())[..8])
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
