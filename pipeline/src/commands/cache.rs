//! `lodbake cache prune --cache DIR --max-size SIZE`: bounds the cache folder of `lodbake batch`
//! ([`crate::cache`]), keeping the entries used most recently that fit in SIZE and removing the others
//! (and any entry that does not verify against its manifest). Prints what it kept and removed.

use crate::cache;
use crate::cli::{self, CliError, Output, show_bytes};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(clap::Subcommand)]
pub enum Action {
    /// Keep the most recently used entries that fit in --max-size; remove the others.
    Prune(PruneArgs),
}

#[derive(clap::Args)]
pub struct PruneArgs {
    /// The cache folder (`lodbake batch --cache`, or the manifest's).
    #[arg(long, value_name = "DIR")]
    pub cache: PathBuf,
    /// What the kept entries may take (500M, 8G, bytes; 0 empties the cache).
    #[arg(long, value_name = "SIZE")]
    pub max_size: String,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    match &args.action {
        Action::Prune(a) => {
            let max_size =
                cli::parse_bytes(&a.max_size).map_err(|e| CliError::bad_input(format!("--max-size: {e}")))?;
            let report = cache::prune(&a.cache, max_size)?;
            out.report(&report, || {
                format!(
                    "{}: kept {} entries ({}), removed {} ({})",
                    a.cache.display(),
                    report.entries_kept,
                    show_bytes(report.bytes_kept),
                    report.entries_removed,
                    show_bytes(report.bytes_removed)
                )
            })
        }
    }
}
