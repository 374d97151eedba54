//! `lodbake`: the command line over the stage crates. Each subcommand lives in `commands/` and only
//! parses options, calls its stage and reports; the chaining of stages for `demo`, `run` and `sweep`
//! lives in this crate too, since no stage crate may know the stages after it.

mod cli;
mod commands;

use clap::{Parser, Subcommand};
use cli::{CliError, Output};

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
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { cli::EXIT_BAD_INPUT } else { 0 };
            let _ = e.print();
            std::process::exit(code);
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
    };
    if let Err(e) = result {
        eprintln!("lodbake: error: {}", e.message);
        std::process::exit(e.exit_code());
    }
}
