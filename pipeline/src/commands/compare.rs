//! `lodbake compare`: not yet built (see its issue).

use crate::cli::{CliError, Output};

#[derive(clap::Args)]
pub struct Args {}

pub fn run(_args: &Args, _out: &Output) -> Result<(), CliError> {
    Err(CliError::internal("`lodbake compare` is not yet built"))
}
