//! The chaining of the stages for `lodbake demo`, `lodbake run` and `lodbake sweep`.
//!
//! In: a [`recipe::Plan`] (parsed from a recipe, or built by `demo`). Out: in the plan's output folder,
//! one GLB holding every level with its normal map, the maps as PNG, the renders of the original and of
//! every level (plain Phong and normal-mapped) from every view, FLIP heat maps, `figure.png`,
//! `report.json` and `report.html`.
//!
//! Honesty: the levels are rendered from the GLB as written and read back, not from memory, so the
//! scores are those of the file a user gets. Every file goes through `lodbake_io::write_atomically`.
//! Determinism: stages are deterministic whatever the thread count, file names derive from level and
//! view numbers only, and report.json holds no clock reading unless the plan asks for timings.

pub mod meter;
pub mod recipe;
pub mod report;
pub mod report_html;
pub mod stages;
pub mod sweep_plot;
pub mod sweep_table;

use crate::cli::{CliError, Output};
use indicatif::ProgressBar;
use meter::Meter;
use recipe::Plan;
use report::{
    ImageScores, InputReport, LevelReport, LevelSummary, PipelineReport, RenderSettings, ViewReport,
};
use std::path::Path;

/// Runs stages one after the other, each with its own progress line (on a terminal) and its wall time
/// and peak memory recorded.
struct Steps<'a> {
    meter: Meter,
    out: &'a Output,
}

impl Steps<'_> {
    fn run<T>(&mut self, name: &str, work: impl FnOnce(&ProgressBar) -> T) -> T {
        let bar = self.out.progress(name, 1);
        let result = self.meter.stage(name, || work(&bar));
        bar.finish();
        result
    }
}

/// Runs `plan`, writing every output, and returns the report it wrote as report.json.
pub fn run_plan(plan: &Plan, out: &Output) -> Result<PipelineReport, CliError> {
    let dir = &plan.output.dir;
    let mut steps = Steps { meter: Meter::default(), out };
    // The input is checked before the output folder is made: a bad input leaves nothing behind.
    out.limits.check_texture_size("render size", plan.render.size)?;
    for level in &plan.levels {
        out.limits.check_texture_size("map size", level.map_size)?;
    }
    let input = steps.run("input", |_| stages::input(&plan.input, &out.limits.load()))?;
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::bad_input(format!("{}: cannot create output folder: {e}", dir.display())))?;
    let high = &input.mesh;
    let bounds = high.bounds();

    let renderer = steps.run("renderer", |_| stages::Renderer::new())?;
    let views = stages::views(bounds, &plan.render);
    let (original_renders, original_names) = steps.run("render original", |_| {
        let renders = renderer.render_views(&renderer.upload(high, None)?, &views, plan.render.size)?;
        let mut names = Vec::new();
        for (k, image) in renders.iter().enumerate() {
            names.push(format!("original_view{k}.png"));
            stages::write_png(&dir.join(&names[k]), image)?;
        }
        Ok::<_, CliError>((renders, names))
    })?;

    let mut built = Vec::new();
    for (i, level) in plan.levels.iter().enumerate() {
        // A stage's complaint is about the input mesh: say which.
        let about_input = |e: CliError| CliError { message: format!("{}: {}", input.source, e.message), ..e };
        let simplified = steps
            .run(&format!("LOD{i} simplify"), |_| stages::simplify(high, level.target_triangles))
            .map_err(about_input)?;
        let atlas = steps
            .run(&format!("LOD{i} atlas"), |_| stages::atlas(&simplified.mesh, level.map_size))
            .map_err(about_input)?;
        let tangents =
            steps.run(&format!("LOD{i} tangents"), |_| stages::tangents(&atlas.mesh)).map_err(about_input)?;
        let maps = steps
            .run(&format!("LOD{i} bake"), |bar| {
                stages::bake(high, &tangents.mesh, level.map_size, &plan.bake, bar)
            })
            .map_err(about_input)?;
        built.push(stages::BuiltLevel {
            name: format!("LOD{i}"),
            mesh: tangents.mesh,
            maps,
            simplify: simplified.report,
            atlas: atlas.report,
            tangents: tangents.report,
        });
    }

    let glb_path = dir.join(&plan.output.glb);
    let map_names = steps.run("write", |_| stages::write_levels(dir, &glb_path, &built))?;
    let reloaded = steps.run("reload", |_| stages::reload_levels(&glb_path, built.len()))?;

    let mut levels = Vec::new();
    let mut figure_panels = None;
    for (i, ((level, plan_level), low)) in built.iter().zip(&plan.levels).zip(&reloaded).enumerate() {
        let views_report = steps.run(&format!("LOD{i} renders+metrics"), |_| {
            let plain_scene = renderer.upload(&low.mesh, None)?;
            let mapped_scene = renderer.upload(&low.mesh, Some(&low.normal_map))?;
            let mut reports = Vec::new();
            for (k, view) in views.iter().enumerate() {
                let plain = renderer.render(&plain_scene, view, plan.render.size)?;
                let mapped = renderer.render(&mapped_scene, view, plan.render.size)?;
                let without_map = score(dir, &original_renders[k], &plain, &format!("lod{i}_plain_view{k}"))?;
                let with_map = score(dir, &original_renders[k], &mapped, &format!("lod{i}_mapped_view{k}"))?;
                if i + 1 == built.len() && k == 0 {
                    figure_panels = Some((plain, mapped, low.mesh.triangle_count()));
                }
                reports.push(ViewReport { azimuth_deg: plan.render.azimuths_deg[k], without_map, with_map });
            }
            Ok::<_, CliError>(reports)
        })?;
        let geometric =
            steps.run(&format!("LOD{i} geometric error"), |_| stages::geometric_error(high, &low.mesh))?;
        let summary =
            LevelSummary::of_views(&views_report, geometric.hausdorff_rel, geometric.rms_distance_rel);
        levels.push(LevelReport {
            level: i,
            target_triangles: plan_level.target_triangles,
            triangles: low.mesh.triangle_count(),
            vertices: low.mesh.vertex_count(),
            map_size_px: plan_level.map_size,
            mesh_name: level.name.clone(),
            normal_map: map_names[i].normal.clone(),
            height_map: map_names[i].height.clone(),
            simplify: level.simplify.clone(),
            atlas: level.atlas.clone(),
            tangents: level.tangents.clone(),
            bake: level.maps.report.clone(),
            geometric_error: geometric.report,
            views: views_report,
            summary,
        });
    }

    // The seed's figure, from the first view of the last (coarsest) level.
    let figure = match &figure_panels {
        Some((plain, mapped, low_triangles)) => {
            let name = "figure.png".to_string();
            let original = (&original_renders[0], high.triangle_count());
            steps.run("figure", |_| {
                stages::write_png(&dir.join(&name), &stages::figure(original, plain, mapped, *low_triangles))
            })?;
            Some(name)
        }
        None => None,
    };

    let mut report = PipelineReport {
        recipe: plan.name.clone(),
        input: InputReport {
            source: input.source,
            triangles: high.triangle_count(),
            vertices: high.vertex_count(),
            bbox_diagonal: bounds.diagonal(),
            stage: input.report,
        },
        render: RenderSettings {
            size_px: plan.render.size,
            azimuths_deg: plan.render.azimuths_deg.clone(),
            elevation_deg: plan.render.elevation_deg,
        },
        levels,
        original_renders: original_names,
        figure,
        timings: None,
    };
    if plan.output.timings {
        let meter = &steps.meter;
        report.timings = Some(report::Timings {
            total_seconds: meter.total_seconds(),
            cpu_seconds: meter.cpu_seconds(),
            peak_memory_bytes: meter.peak_memory_bytes(),
            stages: meter.stages.clone(),
        });
    }
    write_reports(&report, dir, plan.output.html, plan.output.timings)?;
    Ok(report)
}

/// Scores `test` against `reference`, writing the render as `NAME.png` and the heat map as
/// `NAME_flip.png`.
fn score(
    dir: &Path,
    reference: &image::RgbaImage,
    test: &image::RgbaImage,
    name: &str,
) -> Result<ImageScores, CliError> {
    let render = format!("{name}.png");
    let flip_heat_map = format!("{name}_flip.png");
    stages::write_png(&dir.join(&render), test)?;
    let comparison = stages::compare(reference, test)?;
    stages::write_png(&dir.join(&flip_heat_map), &comparison.heatmap())?;
    let m = comparison.metrics;
    Ok(ImageScores {
        render,
        flip_heat_map,
        flip_mean: m.flip_mean,
        ssim: m.ssim,
        psnr_db: m.psnr_db,
        detail: serde_json::to_value(m).map_err(CliError::internal)?,
    })
}

/// Writes report.json and, if asked, report.html (which reads the images back from `dir`). Without
/// `timings`, the clock readings the stages put in their own reports are left out too.
pub fn write_reports(report: &PipelineReport, dir: &Path, html: bool, timings: bool) -> Result<(), CliError> {
    let mut value = serde_json::to_value(report).map_err(CliError::internal)?;
    if !timings {
        stages::strip_clock_readings(&mut value);
    }
    let mut json = serde_json::to_string_pretty(&value).map_err(CliError::internal)?;
    json.push('\n');
    lodbake_io::write_file_atomically(&dir.join("report.json"), json.as_bytes())
        .map_err(CliError::internal)?;
    if html {
        let page = report_html::render_page(report, &json, dir).map_err(CliError::internal)?;
        lodbake_io::write_file_atomically(&dir.join("report.html"), page.as_bytes())
            .map_err(CliError::internal)?;
    }
    Ok(())
}
