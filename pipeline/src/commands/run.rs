//! `lodbake run RECIPE.toml`: runs a recipe (inputs, levels, bake and render options, outputs; see
//! [`crate::recipe`]) and writes its GLB, maps, renders, report.json and report.html. A recipe with an
//! unknown key or an out-of-range value is rejected with its line number (exit 2) before any work.

use crate::cli::{CliError, Output};
use crate::{orchestrate, recipe, report};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The recipe (TOML). Paths inside it are relative to the recipe's folder.
    pub recipe: PathBuf,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let plan = recipe::load(&args.recipe).map_err(CliError::bad_input)?;
    let report = orchestrate::run_plan(&plan, out)?;
    out.report(&report, || report::summary_table(&report))
}
