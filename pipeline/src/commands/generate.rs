//! `lodbake generate SHAPE --triangles N -o FILE`: writes a procedural mesh, no download needed. The
//! format follows the output's extension (.glb, .ply or .obj).
//!
//! - `bumpy-sphere`: closed, welded, 2-manifold; a sphere displaced by ridges of several frequencies,
//!   with its analytic normals as vertex normals.
//! - `relief-plane`: an open height field over x, z in [-1, 1] (+Y up) with UVs and analytic normals.

use crate::cli::{CliError, Output};
use lodbake_io::SaveReport;
use lodbake_procedural::{BumpySphere, ReliefPlane};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    BumpySphere,
    ReliefPlane,
}

#[derive(clap::Args)]
pub struct Args {
    /// Which surface to generate.
    #[arg(value_enum)]
    pub shape: Shape,
    /// Triangle budget: the tessellation closest to it is generated (the report gives the exact count).
    #[arg(long, default_value_t = 4_000_000, value_parser = clap::value_parser!(u64).range(2..=100_000_000))]
    pub triangles: u64,
    /// Output file (.glb, .ply or .obj).
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    shape: Shape,
    output: &'a std::path::Path,
    triangles_requested: u64,
    triangles: usize,
    vertices: usize,
    generate_seconds: f64,
    save_seconds: f64,
    save: SaveReport,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    // Checked before the work: a wrong extension should not cost a 4M-triangle generation.
    lodbake_io::Format::from_path(&args.output).map_err(CliError::bad_input)?;
    let start = Instant::now();
    let triangles = args.triangles as usize;
    let mesh = match args.shape {
        Shape::BumpySphere => BumpySphere::default().mesh(triangles),
        Shape::ReliefPlane => ReliefPlane::default().mesh(triangles),
    };
    let generate_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let save = lodbake_io::save(&args.output, &mesh).map_err(CliError::internal)?;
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
