//! `lodbake sweep --input FILE --targets 100,250,500 --sizes 512,1024,2048`: for research, how the
//! normal map's benefit varies with the triangle count and the map size. For every target the input is
//! simplified and rendered without a map once; for every map size it gets an atlas, tangents and a bake
//! and is rendered with the map. Writes `sweep.csv` (one row per target x size: FLIP, SSIM, PSNR without
//! and with the map, bake time) `sweep.json` (the same rows) and
//! `flip_vs_triangles.png` (FLIP against triangle count, one curve per map size plus the no-map curve)
//! to `-o`.

use crate::cli::{CliError, Output, say};
use crate::recipe::RenderPlan;
use crate::sweep_table::{self, SweepRow};
use crate::{limits, stages, sweep_plot};
use lodbake_simplify::{SimplifyOptions, Target};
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
    /// Rays per texel (1 to 64).
    #[arg(long, default_value_t = 4)]
    pub samples: u32,
    /// Width = height of every render, pixels (16 to 8192).
    #[arg(long, default_value_t = 512)]
    pub render_size: u32,
    /// Output folder (created if missing).
    #[arg(short, long, default_value = "out/sweep")]
    pub output: PathBuf,
}

/// A sweep's checked configuration.
pub struct Config {
    pub targets: Vec<usize>,
    pub sizes: Vec<u32>,
    pub bake: lodbake_bake::BakeOptions,
    pub render: RenderPlan,
}

impl Args {
    /// Every list and number checked against the limits, before any work.
    pub fn config(&self, out: &Output) -> Result<Config, CliError> {
        let bad = |e: String| CliError::bad_input(e);
        let targets = sweep_table::parse_list(&self.targets).map_err(|e| bad(format!("--targets: {e}")))?;
        let targets = targets
            .into_iter()
            .map(|t| limits::TARGET_TRIANGLES.check("--targets", t as usize))
            .collect::<Result<Vec<_>, _>>()
            .map_err(bad)?;
        let sizes = sweep_table::parse_list(&self.sizes).map_err(|e| bad(format!("--sizes: {e}")))?;
        for &size in &sizes {
            limits::MAP_SIZE.check("--sizes", size).map_err(bad)?;
            out.limits.check_texture_size("--sizes", size)?;
        }
        limits::SAMPLES.check("--samples", self.samples).map_err(bad)?;
        limits::RENDER_SIZE.check("--render-size", self.render_size).map_err(bad)?;
        out.limits.check_texture_size("--render-size", self.render_size)?;
        Ok(Config {
            targets,
            sizes,
            // The sweep scores the normal map only: no height map.
            bake: lodbake_bake::BakeOptions {
                samples: self.samples,
                maps: lodbake_bake::MapSet { normal: true, ..lodbake_bake::MapSet::NONE },
                ..lodbake_bake::BakeOptions::default()
            },
            render: RenderPlan {
                size: self.render_size,
                azimuths_deg: vec![0.0, 90.0, 180.0, 270.0],
                elevation_deg: 20.0,
            },
        })
    }
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let Config { targets, sizes, bake, render } = args.config(out)?;
    // One output set: sweep.csv, sweep.json and the plot appear together when the sweep is done.
    let mut set = stages::output_folder(&args.output)?;
    let high = stages::load(&args.input, &out.limits.load())?.mesh;
    let high = &high;
    let renderer = stages::Renderer::new()?;
    let views = stages::views(high.bounds(), &render);
    // One BVH of the input for its renders, every simplification's closest points and every bake.
    let tracer = stages::tracer(high, &args.input.to_string_lossy())?;
    let originals = renderer.render_original(high, &tracer, &views, render.size)?;
    let image_options = lodbake_metrics::ImageMetricsOptions::default();
    // Mean FLIP, SSIM and PSNR of a mesh's renders over the views.
    let scores =
        |mesh: &lodbake_mesh::Mesh, map: Option<&image::DynamicImage>| -> Result<[f64; 3], CliError> {
            let mut sum = [0.0; 3];
            let renders = renderer.render_views(&renderer.upload(mesh, map)?, &views, render.size)?;
            for (original, render) in originals.iter().zip(&renders) {
                let m = stages::compare(original, render, &image_options)?.metrics;
                sum = [sum[0] + m.flip_mean, sum[1] + m.ssim, sum[2] + m.psnr_db];
            }
            Ok(sum.map(|s| s / views.len() as f64))
        };
    let about_input = |e: CliError| e.about(args.input.display());

    let progress = out.progress("sweep", (targets.len() * sizes.len()) as u64);
    let mut rows = Vec::new();
    for &target in &targets {
        let (low, _) = stages::simplify(
            high,
            Some(&tracer),
            Target::Triangles(target),
            &SimplifyOptions::default(),
            &stages::new_atlas_extras(),
        )
        .map_err(about_input)?;
        let plain = scores(&low, None)?;
        for &size in &sizes {
            progress.set_message(format!("{target} triangles, {size}^2"));
            let (with_uvs, _) =
                stages::atlas(&low, &stages::atlas_options_for_map(size)).map_err(about_input)?;
            let (with_tangents, _) =
                stages::tangents(&with_uvs, lodbake_tangent::TangentMode::MikkTSpace).map_err(about_input)?;
            let start = Instant::now();
            let options = lodbake_bake::BakeOptions { size, ..bake.clone() };
            let names = stages::BakeNames {
                high: &args.input.to_string_lossy(),
                low: &format!("{target} triangles"),
            };
            let baked = stages::bake(
                high,
                Some(&tracer),
                None,
                &with_tangents,
                &options,
                &lodbake_bake::NoProgress,
                &names,
            )?;
            let bake_seconds = start.elapsed().as_secs_f64();
            let normal =
                baked.normal_map.ok_or_else(|| CliError::internal("bake: no normal map came back"))?;
            let mapped = scores(&with_tangents, Some(&normal))?;
            rows.push(SweepRow {
                target_triangles: target,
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
    let csv = sweep_table::to_csv(&rows);
    set.add("sweep.csv", csv.as_bytes())?;
    let json = serde_json::to_string_pretty(&rows).map_err(CliError::internal)? + "\n";
    set.add("sweep.json", json.as_bytes())?;
    match sweep_plot::plot_flip_against_triangles(&rows) {
        Ok(plot) => stages::add_png(&mut set, "flip_vs_triangles.png", &plot)?,
        Err(e) => say(&format!("lodbake: warning: no plot written: {e}")),
    }
    set.commit()?;
    out.report(&rows, || csv.clone())
}
