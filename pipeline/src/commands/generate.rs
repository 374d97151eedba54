//! `lodbake generate SHAPE --triangles N -o FILE`: writes a procedural mesh, no download needed. The
//! format follows the output's extension (.glb, .ply or .obj).
//!
//! - `bumpy-sphere`: closed, welded, 2-manifold; a sphere displaced by ridges of several frequencies,
//!   with its analytic normals as vertex normals.
//! - `relief-plane`: an open height field over x, z in [-1, 1] (+Y up) with UVs and analytic normals.

use crate::cli::{CliError, Output};
use crate::recipe::Generator;
use crate::{limits, stages};
use lodbake_io::SaveReport;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Which surface to generate.
    #[arg(value_enum)]
    pub shape: Generator,
    /// Triangle budget (2 to 100,000,000): the tessellation closest to it is generated (the report gives
    /// the exact count).
    #[arg(long, default_value_t = 4_000_000)]
    pub triangles: usize,
    /// Output file (.glb, .ply or .obj).
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    shape: Generator,
    output: &'a std::path::Path,
    triangles_requested: usize,
    triangles: usize,
    vertices: usize,
    generate_seconds: f64,
    save_seconds: f64,
    save: SaveReport,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    // Checked before the work: a wrong extension should not cost a 4M-triangle generation.
    stages::mesh_output_format(&args.output)?;
    limits::GENERATED_TRIANGLES.check("--triangles", args.triangles).map_err(CliError::bad_input)?;
    let start = Instant::now();
    let mesh = stages::generate(args.shape, args.triangles);
    let generate_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let save = stages::save(&args.output, &mesh)?;
    let report = Report {
        shape: args.shape,
        output: &args.output,
        triangles_requested: args.triangles,
        triangles: mesh.triangle_count(),
        vertices: mesh.vertex_count(),
        generate_seconds,
        save_seconds: start.elapsed().as_secs_f64(),
        save,
    };
    out.report(&report, || {
        format!(
            "{}: {:?}, {} triangles, {} vertices ({:.2} s to generate, {:.2} s to write {} bytes)",
            report.output.display(),
            report.shape,
            report.triangles,
            report.vertices,
            report.generate_seconds,
            report.save_seconds,
            report.save.bytes_written
        )
    })
}
