//! `lodbake sweep --input FILE --targets 100,250,500 --sizes 512,1024,2048`: for research, how the
//! normal map's benefit varies with the triangle count and the map size. For every target the input is
//! simplified and rendered without a map once; for every map size it gets an atlas, tangents and a bake
//! and is rendered with the map. Writes `sweep.csv` (one row per target x size: FLIP, SSIM, PSNR without
//! and with the map, bake time) `sweep.json` (the same rows) and
//! `flip_vs_triangles.png` (FLIP against triangle count, one curve per map size plus the no-map curve)
//! to `-o`.

use super::run::orchestrate::recipe::{BakePlan, InputSource, RenderPlan};
use super::run::orchestrate::stages;
use super::run::orchestrate::sweep_plot;
use super::run::orchestrate::sweep_table::{self, SweepRow};
use crate::cli::{CliError, Output};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// High-poly mesh (.glb, .gltf, .obj, .ply).
    #[arg(long)]
    pub input: PathBuf,
    /// Triangle targets, comma-separated.
    #[arg(long, default_value = "100,250,500,1000,2000")]
    pub targets: String,
    /// Map sizes (width = height, texels), comma-separated.
    #[arg(long, default_value = "512,1024,2048")]
    pub sizes: String,
    /// Rays per texel.
    #[arg(long, default_value_t = 4)]
    pub samples: u32,
    /// Width = height of every render, pixels.
    #[arg(long, default_value_t = 512)]
    pub render_size: u32,
    /// Output folder (created if missing).
    #[arg(short, long, default_value = "out/sweep")]
    pub output: PathBuf,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let targets =
        sweep_table::parse_list(&args.targets).map_err(|e| CliError::bad_input(format!("--targets: {e}")))?;
    let sizes =
        sweep_table::parse_list(&args.sizes).map_err(|e| CliError::bad_input(format!("--sizes: {e}")))?;
    if let Some(&big) =
        sizes.iter().find(|&&s| !(16..=super::run::orchestrate::recipe::MAX_MAP_SIZE).contains(&s))
    {
        return Err(CliError::bad_input(format!("--sizes: {big} is outside [16, 16384]")));
    }
    std::fs::create_dir_all(&args.output).map_err(|e| {
        CliError::bad_input(format!("{}: cannot create output folder: {e}", args.output.display()))
    })?;
    let input = stages::input(
        &InputSource::File { path: args.input.clone(), shown: args.input.display().to_string() },
        &out.limits.load(),
    )?;
    let high = &input.mesh;
    let render = RenderPlan {
        size: args.render_size,
        azimuths_deg: vec![0.0, 90.0, 180.0, 270.0],
        elevation_deg: 20.0,
    };
    let bake = BakePlan { samples: args.samples, height_map: false };
    let renderer = stages::Renderer::new()?;
    let views = stages::views(high.bounds(), &render);
    let originals = renderer.render_views(&renderer.upload(high, None)?, &views, render.size)?;
    // Mean FLIP, SSIM and PSNR of a mesh's renders over the views.
    let scores =
        |mesh: &lodbake_mesh::Mesh, map: Option<&image::DynamicImage>| -> Result<[f64; 3], CliError> {
            let mut sum = [0.0; 3];
            let renders = renderer.render_views(&renderer.upload(mesh, map)?, &views, render.size)?;
            for (original, render) in originals.iter().zip(&renders) {
                let m = stages::compare(original, render)?.metrics;
                sum = [sum[0] + m.flip_mean, sum[1] + m.ssim, sum[2] + m.psnr_db];
            }
            Ok(sum.map(|s| s / views.len() as f64))
        };

    let progress = out.progress("sweep", (targets.len() * sizes.len()) as u64);
    let mut rows = Vec::new();
    for &target in &targets {
        let low = stages::simplify(high, target as usize)?.mesh;
        let plain = scores(&low, None)?;
        for &size in &sizes {
            progress.set_message(format!("{target} triangles, {size}^2"));
            let with_tangents = stages::tangents(&stages::atlas(&low, size)?.mesh)?.mesh;
            let start = Instant::now();
            let maps = stages::bake(high, &with_tangents, size, &bake, &indicatif::ProgressBar::hidden())?;
            let bake_seconds = start.elapsed().as_secs_f64();
            let mapped = scores(&with_tangents, Some(&maps.normal))?;
            rows.push(SweepRow {
                target_triangles: target as usize,
                triangles: low.triangle_count(),
                map_size_px: size,
                flip_without_map: plain[0],
                flip_with_map: mapped[0],
                ssim_without_map: plain[1],
                ssim_with_map: mapped[1],
                psnr_db_without_map: plain[2],
                psnr_db_with_map: mapped[2],
                bake_seconds,
            });
            progress.inc(1);
        }
    }
    progress.finish_and_clear();
    let write = |name: &str, text: &str| {
        lodbake_io::write_file_atomically(&args.output.join(name), text.as_bytes())
            .map_err(CliError::internal)
    };
    let csv = sweep_table::to_csv(&rows);
    write("sweep.csv", &csv)?;
    write("sweep.json", &(serde_json::to_string_pretty(&rows).map_err(CliError::internal)? + "\n"))?;
    match sweep_plot::plot_flip_against_triangles(&rows) {
        Ok(plot) => stages::write_png(&args.output.join("flip_vs_triangles.png"), &plot)?,
        Err(e) => eprintln!("lodbake: warning: no plot written: {e}"),
    }
    out.report(&rows, || csv.clone())
}
