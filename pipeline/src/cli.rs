//! What every subcommand shares: errors with exit codes, reports (human or `--json`), progress bars.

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

    pub fn exit_code(&self) -> i32 {
        match self.kind {
            ErrorKind::BadInput => EXIT_BAD_INPUT,
            ErrorKind::Internal => EXIT_INTERNAL,
        }
    }
}

/// Where a subcommand's report and progress go.
pub struct Output {
    pub json: bool,
    pub quiet: bool,
}

impl Output {
    pub fn new(json: bool, quiet: bool) -> Output {
        Output { json, quiet }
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
            eprintln!("{}", human());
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
