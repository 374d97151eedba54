//! What every subcommand shares: errors with exit codes, reports (human or `--json`), progress bars, and
//! messages on stderr that never fail the run (a closed or full stderr loses the message, not the output).

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::io::Write;

/// Exit status for input the tool cannot use (bad file, bad option): the caller should fix the input.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit status for a failure of the tool or the machine (no GPU adapter, disk full): retrying elsewhere
/// may help, fixing the input will not.
pub const EXIT_INTERNAL: i32 = 1;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    BadInput,
    Internal,
}

/// A one-line error for the user. The message names the file and the problem.
#[derive(Debug)]
pub struct CliError {
    pub kind: ErrorKind,
    pub message: String,
}

impl CliError {
    pub fn bad_input(message: impl std::fmt::Display) -> CliError {
        CliError { kind: ErrorKind::BadInput, message: message.to_string() }
    }

    pub fn internal(message: impl std::fmt::Display) -> CliError {
        CliError { kind: ErrorKind::Internal, message: message.to_string() }
    }

    /// The same error with `context` (a file name, a stage) and ": " before its message.
    pub fn about(self, context: impl std::fmt::Display) -> CliError {
        CliError { message: format!("{context}: {}", self.message), ..self }
    }

    pub fn exit_code(&self) -> i32 {
        match self.kind {
            ErrorKind::BadInput => EXIT_BAD_INPUT,
            ErrorKind::Internal => EXIT_INTERNAL,
        }
    }
}

/// A file error keeps its one line (`PATH: PROBLEM`); whose fault it is picks the exit status: a file
/// or path the user must change (malformed, over a limit, not a regular file, a folder lodbake did not
/// write) is bad input, a failed write, a busy output set or a failed allocation internal.
impl From<lodbake_io::FileError> for CliError {
    fn from(e: lodbake_io::FileError) -> CliError {
        match e.is_bad_input() {
            true => CliError::bad_input(e),
            false => CliError::internal(e),
        }
    }
}

/// What the user allows one run to take (global `--max-triangles`, `--max-texture-size`): a build farm
/// sets them so that one oversized asset is refused with a clear error instead of exhausting memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// The most triangles an input mesh may declare (checked by the loader before it allocates).
    pub max_triangles: u64,
    /// The largest texture, in texels a side, to read or to produce (`--size` of bake and render).
    pub max_texture_size: u32,
}

impl Limits {
    /// The loader's view of these limits: pass it to `lodbake_io::load_with_limits`.
    pub fn load(&self) -> lodbake_io::LoadLimits {
        lodbake_io::LoadLimits { max_triangles: self.max_triangles, max_texture_size: self.max_texture_size }
    }

    /// An error when an output texture of `size` texels a side (named by `option`) exceeds the limit.
    pub fn check_texture_size(&self, option: &str, size: u32) -> Result<(), CliError> {
        if size > self.max_texture_size {
            return Err(CliError::bad_input(format!(
                "{option} {size} is over the limit of {} texels a side (raise it with --max-texture-size)",
                self.max_texture_size
            )));
        }
        Ok(())
    }
}

/// Where a subcommand's report and progress go, and the limits it runs under.
pub struct Output {
    pub json: bool,
    pub quiet: bool,
    pub limits: Limits,
}

impl Output {
    pub fn new(json: bool, quiet: bool, limits: Limits) -> Output {
        Output { json, quiet, limits }
    }

    /// Prints the report: as pretty JSON on stdout with `--json`, else `human` on stderr (stdout stays
    /// free for pipes).
    pub fn report<R: Serialize>(&self, report: &R, human: impl FnOnce() -> String) -> Result<(), CliError> {
        if self.json {
            let text = serde_json::to_string_pretty(report).map_err(CliError::internal)?;
            // A reader that stops early (`| head`) is not an error of ours.
            match writeln!(std::io::stdout().lock(), "{text}") {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => return Err(CliError::internal(e)),
                _ => {}
            }
        } else {
            say(&human());
        }
        Ok(())
    }

    /// A progress bar of `total` steps with a stage label. indicatif draws only when stderr is a
    /// terminal, so pipes and CI logs stay clean; `--quiet` and `--json` hide it everywhere.
    pub fn progress(&self, label: &str, total: u64) -> ProgressBar {
        if self.quiet || self.json {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::new(total);
        bar.set_style(
            ProgressStyle::with_template("{prefix:>10} [{bar:40}] {pos}/{len} {elapsed_precise} {msg}")
                .expect("static template")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        bar
    }
}

/// Writes `text` and a newline to stderr. A failed write (stderr closed, `2>/dev/full`) is ignored:
/// the message is lost but the run's outputs and exit status stay what they are (`eprintln!` would
/// panic).
pub fn say(text: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// A terminal progress bar as the bake's [`lodbake_bake::Progress`]: one step per tile, the phase as
/// its message. indicatif ignores failed writes itself.
pub struct BarProgress<'a>(pub &'a ProgressBar);

impl lodbake_bake::Progress for BarProgress<'_> {
    fn phase(&self, name: &str) {
        self.0.set_message(name.to_string());
    }
    fn tiles(&self, total: u64) {
        self.0.set_length(total);
        self.0.set_position(0);
    }
    fn tile_done(&self) {
        self.0.inc(1);
    }
    fn finished(&self) {
        self.0.finish_and_clear();
    }
}

/// A size in bytes as the options take it (`--max-memory 8G`, `--max-size 500M`): a number, optionally
/// with a decimal fraction, and K, M, G or T (powers of 1024; a trailing B or iB is allowed).
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let upper = text.trim().to_ascii_uppercase();
    let number = upper.trim_end_matches("IB").trim_end_matches('B');
    let (digits, shift) = match number.chars().last() {
        Some('K') => (&number[..number.len() - 1], 10),
        Some('M') => (&number[..number.len() - 1], 20),
        Some('G') => (&number[..number.len() - 1], 30),
        Some('T') => (&number[..number.len() - 1], 40),
        _ => (number, 0),
    };
    let value: f64 =
        digits.trim().parse().map_err(|_| format!("{text:?} is not a size (e.g. 8G, 512M, 1000000)"))?;
    let bytes = value * (1u64 << shift) as f64;
    if !bytes.is_finite() || bytes < 0.0 || bytes >= u64::MAX as f64 {
        return Err(format!("{text:?} is out of range"));
    }
    Ok(bytes as u64)
}

/// A size for people: `812 MB`, `2.1 GB` (powers of 1024, as [`parse_bytes`] reads them).
pub fn show_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KB", "MB", "GB", "TB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    match unit {
        0 => format!("{bytes} B"),
        _ if value < 10.0 => format!("{value:.1} {}", UNITS[unit]),
        _ => format!("{value:.0} {}", UNITS[unit]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_units_and_show_back() {
        assert_eq!(parse_bytes("8G"), Ok(8 << 30));
        assert_eq!(parse_bytes("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_bytes("512m"), Ok(512 << 20));
        assert_eq!(parse_bytes("1000"), Ok(1000));
        assert!(parse_bytes("lots").is_err() && parse_bytes("-1G").is_err());
        assert_eq!(show_bytes(3 << 29), "1.5 GB");
        assert_eq!(show_bytes(300 << 20), "300 MB");
        assert_eq!(show_bytes(12), "12 B");
    }
}
