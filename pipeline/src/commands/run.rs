//! `lodbake run RECIPE.toml [--depfile OUT.d]`: runs a recipe (inputs, levels, bake and render options,
//! outputs; see [`crate::recipe`]) and writes its GLB, maps, renders, report.json and report.html. A
//! recipe with an unknown key or an out-of-range value is rejected with its line number (exit 2) before
//! any work. `--depfile` writes, after the outputs, a Make/Ninja depfile ([`crate::depfile`]) whose
//! target is the output folder's `manifest.json`.
//!
//! `lodbake batch-worker` (hidden) is the same run for `lodbake batch`: the resolved recipe comes on
//! standard input, with the folder its paths are relative to and its name as options.

use crate::cli::{CliError, Output};
use crate::{depfile, orchestrate, recipe, report};
use std::io::Read;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The recipe (TOML). Paths inside it are relative to the recipe's folder.
    pub recipe: PathBuf,
    /// Also write a Make/Ninja depfile listing every file the run read (the recipe, the input and the
    /// files it references); its target is OUTPUT_DIR/manifest.json.
    #[arg(long, value_name = "OUT.d")]
    pub depfile: Option<PathBuf>,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    if let Some(path) = &args.depfile {
        lodbake_io::check_output_file(path)?;
    }
    let plan = recipe::load(&args.recipe).map_err(CliError::bad_input)?;
    let report = orchestrate::run_plan(&plan, out)?;
    if let Some(path) = &args.depfile {
        depfile::write(path, &depfile::target_of(&plan), &depfile::inputs_of(&args.recipe, &plan)?)?;
    }
    out.report(&report, || report::summary_table(&report))
}

/// The arguments of `lodbake batch-worker`.
#[derive(clap::Args)]
pub struct WorkerArgs {
    /// The folder the recipe's paths are relative to (the batch manifest's).
    #[arg(long)]
    pub base: PathBuf,
    /// The recipe's name (in report.json).
    #[arg(long)]
    pub name: String,
}

/// Runs the recipe on standard input: one asset of `lodbake batch`, in a process of its own.
pub fn run_worker(args: &WorkerArgs, out: &Output) -> Result<(), CliError> {
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| CliError::internal(format!("batch-worker: cannot read the recipe: {e}")))?;
    let plan = recipe::parse(&text, &args.name, &args.base)
        .map_err(|e| CliError::bad_input(format!("{}: {}", args.name, e.message)))?;
    orchestrate::run_plan(&plan, out).map(|_| ())
}
