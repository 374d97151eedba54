//! Bounded input: a loader opens its file here, looks at a bounded prefix (a header) and the file's real
//! length before deciding to read the body, and reads the body into a buffer allocated fallibly.
//!
//! Only regular files are read. A FIFO, a character or block device or a socket (also through a
//! symlink: `z.ply -> /dev/zero`) is refused with one line, without blocking: the file is opened with
//! `O_NONBLOCK`, so that opening a FIFO that has no writer returns at once, and its type is taken from
//! the opened handle, so that a path swapped between a check and the open cannot slip through.
//! Standard input is read only when it is asked for by name, `-` ([`is_stdin`]): read to its end in
//! fallibly grown blocks (it has no length to check first), its format told by its first bytes.

use crate::{FileError, alloc};
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::Path;

/// An opened regular, non-empty input file.
pub(crate) struct Input<'a> {
    path: &'a Path,
    file: File,
    len: u64,
}

/// Opens `path` for reading, refusing what is not a regular file and empty files.
pub(crate) fn open(path: &Path) -> Result<Input<'_>, FileError> {
    let file = open_nonblocking(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    let metadata = file.metadata().map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    let kind = metadata.file_type();
    if kind.is_dir() {
        return Err(FileError::new(path, "is a directory, not a mesh file"));
    }
    if !kind.is_file() {
        return Err(FileError::new(
            path,
            format!("is {}, not a regular file: lodbake reads only regular files", describe(&kind)),
        ));
    }
    if metadata.len() == 0 {
        return Err(FileError::new(path, "empty file"));
    }
    Ok(Input { path, file, len: metadata.len() })
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK: a FIFO without a writer opens at once instead of blocking; on a regular file it
    // changes nothing. O_NOCTTY: a terminal named as input does not become our controlling terminal.
    std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY).open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

/// "a FIFO", "a character device"... for a refusal message.
pub(crate) fn describe(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a directory"
    } else if kind.is_file() {
        "a regular file"
    } else if kind.is_symlink() {
        "a symbolic link"
    } else {
        "not a regular file"
    }
}

impl Input<'_> {
    /// The file's length in bytes, from the opened handle.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// The first `max` bytes of the file (all of it if shorter).
    pub fn prefix(&mut self, max: usize) -> Result<Vec<u8>, FileError> {
        let mut prefix = Vec::with_capacity(max.min(self.len as usize));
        let read = (|| {
            self.file.rewind()?;
            (&mut self.file).take(max as u64).read_to_end(&mut prefix)
        })();
        read.map_err(|e| FileError::new(self.path, format!("cannot read: {e}")))?;
        Ok(prefix)
    }

    /// The whole file, in a buffer allocated fallibly for its real length (an error naming the size if
    /// the memory is not there). A file that changes length while it is read is an error.
    pub fn read_all(mut self) -> Result<Vec<u8>, FileError> {
        let len = usize::try_from(self.len)
            .map_err(|_| FileError::new(self.path, format!("{} bytes do not fit in memory", self.len)))?;
        let mut bytes = alloc::vec_with_capacity::<u8>(len, &format!("reading the file's {len} bytes"))
            .map_err(|e| FileError::of_kind(crate::FileErrorKind::OutOfMemory, self.path, e))?;
        let read = (|| {
            self.file.rewind()?;
            // One byte more than expected: a file that grew is noticed instead of silently cut.
            (&mut self.file).take(self.len + 1).read_to_end(&mut bytes)
        })();
        read.map_err(|e| FileError::new(self.path, format!("cannot read: {e}")))?;
        if bytes.len() as u64 != self.len {
            return Err(FileError::new(
                self.path,
                format!("the file changed while it was read ({} bytes, then {})", self.len, bytes.len()),
            ));
        }
        Ok(bytes)
    }

    /// The file from its start, buffered, for a streaming parser.
    pub fn reader(mut self) -> Result<BufReader<File>, FileError> {
        self.file.rewind().map_err(|e| FileError::new(self.path, format!("cannot read: {e}")))?;
        Ok(BufReader::with_capacity(1 << 16, self.file))
    }
}

/// Whether `path` asks for standard input: `-`.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// What errors about standard input name instead of a file.
pub const STDIN_NAME: &str = "<stdin>";

/// Standard input to its end, with its format told by its first bytes: for a command that parses it more
/// than once (the loaders take `-` themselves). Grown in 1 MiB steps that are each allocated fallibly (an
/// error naming the size reached instead of an abort); an empty input is an error.
pub fn read_stdin() -> Result<(Vec<u8>, crate::Format), FileError> {
    const STEP: usize = 1 << 20;
    let path = Path::new(STDIN_NAME);
    let mut bytes = Vec::new();
    let mut stdin = std::io::stdin().lock();
    loop {
        let reached = bytes.len();
        bytes.try_reserve(STEP).map_err(|_| {
            let what = format!("cannot allocate {} bytes for standard input", reached + STEP);
            FileError::of_kind(crate::FileErrorKind::OutOfMemory, path, what)
        })?;
        let read = (&mut stdin).take(STEP as u64).read_to_end(&mut bytes);
        match read {
            Ok(0) => break,
            Ok(_) => {}
            Err(e) => return Err(FileError::new(path, format!("cannot read: {e}"))),
        }
    }
    if bytes.is_empty() {
        return Err(FileError::new(path, "empty input"));
    }
    let format = sniff_format(&bytes);
    Ok((bytes, format))
}

/// The format of a mesh given without a name, by its first bytes: GLB's magic, PLY's, a JSON object
/// (glTF), else OBJ text.
fn sniff_format(bytes: &[u8]) -> crate::Format {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).map_or(&[][..], |i| &bytes[i..]);
    if bytes.starts_with(b"glTF") {
        crate::Format::Glb
    } else if bytes.starts_with(b"ply") {
        crate::Format::Ply
    } else if start.starts_with(b"{") {
        crate::Format::Gltf
    } else {
        crate::Format::Obj
    }
}
