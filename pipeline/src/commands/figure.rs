//! `lodbake figure ORIGINAL LOW.glb -o FIG.png`: the three-panel figure from one view, framed from
//! the original's bounding box: the original (Phong), the simplified mesh (Phong), and the simplified mesh
//! with its baked normal map, each captioned with its triangle count.

use super::render::{ViewArgs, framing_bounds, upload};
use crate::cli::{CliError, Output};
use crate::stages::{self, Renderer};
use lodbake_render::{NormalMapSpace, Shading, View};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The high-poly original (.glb, .gltf, .obj or .ply).
    pub original: PathBuf,
    /// The simplified mesh with its normal map (.glb from `lodbake bake`).
    pub low: PathBuf,
    /// Output PNG: three panels of --size x --size pixels side by side, captions above.
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub view: ViewArgs,
}

#[derive(serde::Serialize)]
struct Report {
    output: PathBuf,
    adapter: String,
    original_triangles: usize,
    low_triangles: usize,
    width: u32,
    height: u32,
    seconds: f64,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    stages::check_png_output(&args.output)?;
    args.view.check(out)?;
    let start = Instant::now();
    let original = stages::load_asset(&args.original, &out.limits.load())?;
    let low = stages::load_asset(&args.low, &out.limits.load())?;
    if low.normal_map.is_none() {
        return Err(CliError::bad_input(format!(
            "{}: no normal map in the material (bake one with `lodbake bake`)",
            args.low.display()
        )));
    }
    let bounds = framing_bounds(&args.view, &original, out)?;
    let options = args.view.render_options(View::orbit(bounds, args.view.azimuth, args.view.elevation));
    let renderer = Renderer::new().map_err(|e| e.about(args.original.display()))?;

    let tangent = NormalMapSpace::Tangent;
    let original_scene = upload(&renderer, &args.original, &original, tangent, Shading::Phong)?;
    let original_image =
        renderer.render_with(&original_scene, &options).map_err(|e| e.about(args.original.display()))?;
    let original_triangles = original_scene.triangle_count();
    // The original may be millions of triangles: free it before the low mesh goes up.
    drop((original_scene, original));
    let about_low = |e: CliError| e.about(args.low.display());
    let low_scene = upload(&renderer, &args.low, &low, tangent, Shading::Phong)?;
    let low_image = renderer.render_with(&low_scene, &options).map_err(about_low)?;
    let low_triangles = low_scene.triangle_count();
    drop(low_scene);
    let mapped_scene = upload(&renderer, &args.low, &low, tangent, Shading::NormalMap)?;
    let mapped_image = renderer.render_with(&mapped_scene, &options).map_err(about_low)?;

    let figure = stages::three_panel_figure(
        (&original_image, original_triangles),
        &low_image,
        &mapped_image,
        low_triangles,
    );
    stages::write_png(&args.output, &figure)?;
    let report = Report {
        output: args.output.clone(),
        adapter: renderer.adapter_name(),
        original_triangles,
        low_triangles,
        width: figure.width(),
        height: figure.height(),
        seconds: start.elapsed().as_secs_f64(),
    };
    out.report(&report, || format!("wrote {} ({}x{})", report.output.display(), report.width, report.height))
}
