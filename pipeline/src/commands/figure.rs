//! `lodbake figure ORIGINAL LOW.glb -o FIG.png`: the seed's three-panel figure from one view, framed from
//! the original's bounding box: the original (Phong), the simplified mesh (Phong), and the simplified mesh
//! with its baked normal map, each captioned with its triangle count.

use super::render::{ViewArgs, framing_bounds, render_error, render_options, upload, write_png};
use crate::cli::{CliError, Output};
use lodbake_render::{NormalMapSpace, RenderOptions, Renderer, Shading, View, seed_figure};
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
    out.limits.check_texture_size("--size", args.view.size)?;
    let start = Instant::now();
    let original = lodbake_io::load_asset_with_limits(
        &args.original,
        &lodbake_io::GltfOptions { scene: None, textures: true },
        &out.limits.load(),
    )
    .map_err(CliError::bad_input)?;
    let low = lodbake_io::load_asset_with_limits(
        &args.low,
        &lodbake_io::GltfOptions { scene: None, textures: true },
        &out.limits.load(),
    )
    .map_err(CliError::bad_input)?;
    if low.normal_map.is_none() {
        return Err(CliError::bad_input(format!(
            "{}: no normal map in the material (bake one with `lodbake bake`)",
            args.low.display()
        )));
    }
    let bounds = framing_bounds(&args.view, &original, out)?;
    let options = render_options(&args.view, View::orbit(bounds, args.view.azimuth, args.view.elevation));
    let phong = RenderOptions { shading: Shading::Phong, ..options };
    let mapped = RenderOptions { shading: Shading::NormalMap, ..options };
    let renderer = Renderer::new().map_err(|e| render_error(&args.original, e))?;

    let (original_mesh, original_material) =
        upload(&renderer, &args.original, &original, NormalMapSpace::Tangent)?;
    let original_image = renderer
        .render(&original_mesh, &original_material, &phong)
        .map_err(|e| render_error(&args.original, e))?;
    let original_triangles = original_mesh.triangle_count;
    // The original may be millions of triangles: free it before the low mesh goes up.
    drop((original_mesh, original_material, original));
    let (low_mesh, low_material) = upload(&renderer, &args.low, &low, NormalMapSpace::Tangent)?;
    let render_low = |o| renderer.render(&low_mesh, &low_material, o).map_err(|e| render_error(&args.low, e));
    let (low_image, mapped_image) = (render_low(&phong)?, render_low(&mapped)?);

    let low_triangles = low_mesh.triangle_count;
    let figure = seed_figure((original_image, original_triangles), low_image, mapped_image, low_triangles);
    write_png(&args.output, &figure)?;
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
