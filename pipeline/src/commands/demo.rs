//! `lodbake demo`: the whole pipeline on one mesh, the command a new user runs first. Without `--input`
//! it generates the 4-million-triangle bumpy sphere; it simplifies to `--target` triangles, builds the
//! atlas and MikkTSpace tangents, bakes a `--size`^2 normal map (and height map), writes the LOD as GLB,
//! reads it back, renders original / simplified / simplified + normal map from four views, scores them
//! (FLIP, SSIM, PSNR, geometric error) and writes figure.png, report.json and report.html to `-o`.
//! Same as `lodbake run pipeline/recipes/reproduce-4m-vs-500.toml` with its defaults.

use crate::cli::{CliError, Output};
use crate::recipe::{self, Field};
use crate::{orchestrate, report};
use std::path::PathBuf;

/// Triangles of the generated input: the three-panel figure's original.
const DEMO_TRIANGLES: usize = 4_000_000;

#[derive(clap::Args)]
pub struct Args {
    /// High-poly mesh (.glb, .gltf, .obj, .ply). Default: a generated 4M-triangle bumpy sphere.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Triangles of the simplified mesh.
    #[arg(long, default_value_t = 500)]
    pub target: usize,
    /// Width = height of the normal and height maps, texels (16 to 16384).
    #[arg(long, default_value_t = 2048)]
    pub size: u32,
    /// Rays per texel (1 to 64).
    #[arg(long, default_value_t = 4)]
    pub samples: u32,
    /// Also bake ambient occlusion of the input (into the ORM map's red channel, the material's
    /// occlusionTexture).
    #[arg(long)]
    pub ao: bool,
    /// Width = height of every render, pixels (16 to 8192).
    #[arg(long, default_value_t = 512)]
    pub render_size: u32,
    /// Output folder (created if missing).
    #[arg(short, long, default_value = "out/demo")]
    pub output: PathBuf,
}

impl Args {
    /// The demo's plan, checked against the limits (messages name this command's options).
    pub fn plan(&self) -> Result<recipe::Plan, CliError> {
        let input = match &self.input {
            Some(path) => recipe::InputSource::File { path: path.clone(), shown: path.display().to_string() },
            None => recipe::InputSource::Generator {
                kind: recipe::Generator::BumpySphere,
                triangles: DEMO_TRIANGLES,
            },
        };
        let plan = recipe::Plan {
            name: "demo".into(),
            input,
            levels: vec![recipe::LevelPlan { target_triangles: self.target, map_size: self.size }],
            bake: recipe::BakePlan { ao: self.ao, ..recipe::BakePlan::with_samples(self.samples) },
            render: recipe::RenderPlan {
                size: self.render_size,
                azimuths_deg: vec![0.0, 90.0, 180.0, 270.0],
                elevation_deg: 20.0,
            },
            output: recipe::OutputPlan {
                dir: self.output.clone(),
                glb: "low.glb".into(),
                html: true,
                timings: true,
            },
        };
        plan.check(option_name).map_err(|e| CliError::bad_input(e.message))?;
        Ok(plan)
    }
}

/// The option of `lodbake demo` that sets a plan field.
fn option_name(field: Field) -> &'static str {
    match field {
        Field::GeneratorTriangles => "generated triangles",
        Field::LevelTriangles(_) => "--target",
        Field::LevelMapSize(_) => "--size",
        Field::Samples => "--samples",
        Field::RenderSize => "--render-size",
        Field::Azimuths => "views",
        Field::Elevation => "elevation",
    }
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let plan = args.plan()?;
    let report = orchestrate::run_plan(&plan, out)?;
    out.report(&report, || report::summary_table(&report))
}
