//! lodbake: the command line and the orchestration over the stage crates (mesh -> simplify -> uv ->
//! tangent -> bake -> render -> metrics; the contract between them is `docs/CONVENTIONS.md`). No stage
//! crate knows the stages after it, so whatever chains them lives here.
//!
//! - [`stages`]: one function per stage, calling its crate with typed options and turning its errors
//!   into [`CliError`]s (bad input: exit 2; the machine's fault: exit 1). Every subcommand and the
//!   orchestrator call these, so `lodbake bake` and the bake inside `lodbake demo` are one code path.
//! - [`scene_stages`]: the stages run primitive by primitive over a whole glTF asset (`simplify`,
//!   `tangents`), keeping what they do not change, and the warnings (or `--strict` errors) for what
//!   cannot be carried.
//! - [`limits`]: the one table of accepted parameter ranges, checked before any work by the subcommands
//!   and by [`recipe`].
//! - [`recipe`]: recipes (TOML) parsed strictly into a [`recipe::Plan`]; `demo` builds a plan directly.
//! - [`batch`]: batch manifests (input globs, one recipe, overrides, an output layout) resolved into
//!   one recipe per asset; [`cache`] keys assets by content and keeps their finished output sets;
//!   [`schedule`] runs the assets' worker processes under a job count and a memory budget;
//!   [`depfile`] writes Make/Ninja depfiles (`run --depfile`).
//! - [`orchestrate`]: runs a plan (`demo`, `run`), writing the GLB, maps, renders, [`report`] and
//!   [`report_html`]; [`meter`] times each stage; [`sweep_table`] and [`sweep_plot`] serve `sweep`.
//! - [`commands`]: one module per subcommand, each a thin adapter: its `Args` are checked into a typed
//!   configuration before any file is read, then it calls [`stages`] (or [`orchestrate`]) and prints.
//! - [`cli`]: errors, exit codes, `--json` reports, progress bars, stderr messages that cannot fail.
//!
//! In: the command line ([`run_cli`]). Out: the files each subcommand documents, a report on stderr (or
//! stdout with `--json`) and the exit status.

pub mod batch;
pub mod cache;
pub mod cli;
pub mod commands;
pub mod depfile;
pub mod limits;
pub mod meter;
pub mod orchestrate;
pub mod recipe;
pub mod report;
pub mod report_html;
pub mod scene_stages;
pub mod schedule;
pub mod stages;
pub mod sweep_plot;
pub mod sweep_table;

pub use cli::{CliError, Output};

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "lodbake",
    version,
    about = "Simplify huge meshes and bake their lost detail into normal maps"
)]
struct Cli {
    /// Print the report as JSON on stdout instead of a human summary.
    #[arg(long, global = true)]
    json: bool,
    /// No progress bars (they are drawn only on a terminal anyway).
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Refuse input meshes of more triangles than this (checked from the file's header, before
    /// anything is allocated).
    #[arg(long, global = true, value_name = "N", default_value_t = lodbake_io::DEFAULT_MAX_TRIANGLES,
          value_parser = clap::value_parser!(u64).range(1..))]
    max_triangles: u64,
    /// Refuse textures (read, baked or rendered) wider or taller than this many texels.
    #[arg(long, global = true, value_name = "N", default_value_t = lodbake_io::DEFAULT_MAX_TEXTURE_SIZE,
          value_parser = clap::value_parser!(u32).range(1..))]
    max_texture_size: u32,
    #[command(subcommand)]
    command: Command,
}

/// The subcommands. Adding one: a module in `commands/` with `Args` and `run`, a variant here, an arm
/// in [`run_cli`], and a bad-argument test in `tests/cli_args.rs`.
#[derive(Subcommand)]
enum Command {
    /// Write a procedural mesh (no download): bumpy-sphere or relief-plane.
    Generate(commands::generate::Args),
    /// Counts, bounds, attributes, topology and problems of a mesh file.
    Info(commands::info::Args),
    /// Simplify a mesh to a triangle count, ratio or error bound; LOD chains.
    Simplify(commands::simplify::Args),
    /// Build a UV atlas for a mesh without UVs.
    Uv(commands::uv::Args),
    /// Compute tangent frames (MikkTSpace or per-vertex).
    Tangents(commands::tangents::Args),
    /// Bake normal and height maps from a high-poly mesh onto a low-poly one.
    Bake(commands::bake::Args),
    /// Render a mesh headlessly with one of five shading modes.
    Render(commands::render::Args),
    /// The three-panel figure: original / simplified / simplified + normal map.
    Figure(commands::figure::Args),
    /// Compare two renders (PSNR, SSIM, FLIP, heat map) or, with --meshes, two meshes (Metro error).
    Compare(commands::compare::Args),
    /// The whole pipeline on one mesh (default: a generated 4M-triangle bumpy sphere).
    Demo(commands::demo::Args),
    /// Run a recipe (TOML).
    Run(commands::run::Args),
    /// Sweep triangle counts and map sizes, write a CSV and a plot.
    Sweep(commands::sweep::Args),
    /// Interactive window comparing the original with its LODs (needs an X11 display).
    View(commands::view::Args),
    /// Run a batch manifest: many inputs by glob, incremental, in parallel under a memory budget.
    Batch(commands::batch::Args),
    /// Manage the cache of `lodbake batch`.
    Cache(commands::cache::Args),
    /// One asset of `lodbake batch` (its resolved recipe on standard input), in a process of its own.
    #[command(hide = true)]
    BatchWorker(commands::run::WorkerArgs),
}

/// Parses the process's arguments, runs the subcommand and returns the exit status: 0, or
/// [`cli::EXIT_BAD_INPUT`] / [`cli::EXIT_INTERNAL`] after a one-line `lodbake: error: ...` on stderr.
pub fn run_cli() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { cli::EXIT_BAD_INPUT } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let limits = cli::Limits { max_triangles: cli.max_triangles, max_texture_size: cli.max_texture_size };
    let out = Output::new(cli.json, cli.quiet, limits);
    let result: Result<(), CliError> = match &cli.command {
        Command::Generate(a) => commands::generate::run(a, &out),
        Command::Info(a) => commands::info::run(a, &out),
        Command::Simplify(a) => commands::simplify::run(a, &out),
        Command::Uv(a) => commands::uv::run(a, &out),
        Command::Tangents(a) => commands::tangents::run(a, &out),
        Command::Bake(a) => commands::bake::run(a, &out),
        Command::Render(a) => commands::render::run(a, &out),
        Command::Figure(a) => commands::figure::run(a, &out),
        Command::Compare(a) => commands::compare::run(a, &out),
        Command::Demo(a) => commands::demo::run(a, &out),
        Command::Run(a) => commands::run::run(a, &out),
        Command::Sweep(a) => commands::sweep::run(a, &out),
        Command::View(a) => commands::view::run(a, &out),
        Command::Batch(a) => commands::batch::run(a, &out),
        Command::Cache(a) => commands::cache::run(a, &out),
        Command::BatchWorker(a) => commands::run::run_worker(a, &out),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            cli::say(&format!("lodbake: error: {}", e.message));
            e.exit_code()
        }
    }
}
