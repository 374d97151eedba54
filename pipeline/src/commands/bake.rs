//! `lodbake bake`: not yet built (see its issue).

use crate::cli::{CliError, Output};

#[derive(clap::Args)]
pub struct Args {}

pub fn run(_args: &Args, _out: &Output) -> Result<(), CliError> {
    Err(CliError::internal("`lodbake bake` is not yet built"))
}
