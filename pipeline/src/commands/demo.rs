//! `lodbake demo`: the whole pipeline on one mesh, the command a new user runs first. Without `--input`
//! it generates the 4-million-triangle bumpy sphere; it simplifies to `--target` triangles, builds the
//! atlas and MikkTSpace tangents, bakes a `--size`^2 normal map (and height map), writes the LOD as GLB,
//! reads it back, renders original / simplified / simplified + normal map from four views, scores them
//! (FLIP, SSIM, PSNR, geometric error) and writes figure.png, report.json and report.html to `-o`.
//! Same as `lodbake run pipeline/recipes/reproduce-4m-vs-500.toml` with its defaults.

use super::run::orchestrate::{self, recipe, report};
use crate::cli::{CliError, Output};
use std::path::PathBuf;

/// Triangles of the generated input: the seed's figure.
const DEMO_TRIANGLES: usize = 4_000_000;

#[derive(clap::Args)]
pub struct Args {
    /// High-poly mesh (.glb, .gltf, .obj, .ply). Default: a generated 4M-triangle bumpy sphere.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Triangles of the simplified mesh.
    #[arg(long, default_value_t = 500)]
    pub target: usize,
    /// Width = height of the normal and height maps, texels.
    #[arg(long, default_value_t = 2048)]
    pub size: u32,
    /// Rays per texel.
    #[arg(long, default_value_t = 4)]
    pub samples: u32,
    /// Width = height of every render, pixels.
    #[arg(long, default_value_t = 512)]
    pub render_size: u32,
    /// Output folder (created if missing).
    #[arg(short, long, default_value = "out/demo")]
    pub output: PathBuf,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let input = match &args.input {
        Some(path) => recipe::InputSource::File { path: path.clone(), shown: path.display().to_string() },
        None => {
            recipe::InputSource::Generator { kind: recipe::Generator::BumpySphere, triangles: DEMO_TRIANGLES }
        }
    };
    if !(16..=recipe::MAX_MAP_SIZE).contains(&args.size) {
        return Err(CliError::bad_input(format!(
            "--size {} is outside [16, {}]",
            args.size,
            recipe::MAX_MAP_SIZE
        )));
    }
    if !(16..=recipe::MAX_RENDER_SIZE).contains(&args.render_size) {
        return Err(CliError::bad_input(format!(
            "--render-size {} is outside [16, {}]",
            args.render_size,
            recipe::MAX_RENDER_SIZE
        )));
    }
    if args.target < 2 || args.samples == 0 {
        return Err(CliError::bad_input("--target must be at least 2 and --samples at least 1"));
    }
    let plan = recipe::Plan {
        name: "demo".into(),
        input,
        levels: vec![recipe::LevelPlan { target_triangles: args.target, map_size: args.size }],
        bake: recipe::BakePlan { samples: args.samples, height_map: true },
        render: recipe::RenderPlan {
            size: args.render_size,
            azimuths_deg: vec![0.0, 90.0, 180.0, 270.0],
            elevation_deg: 20.0,
        },
        output: recipe::OutputPlan {
            dir: args.output.clone(),
            glb: "low.glb".into(),
            html: true,
            timings: true,
        },
    };
    let report = orchestrate::run_plan(&plan, out)?;
    out.report(&report, || report::summary_table(&report))
}
