//! The chaining of the stages for `lodbake demo`, `lodbake run` and `lodbake sweep`.
//!
//! In: a [`crate::recipe::Plan`] (parsed from a recipe, or built by `demo`). Out: in the plan's output folder,
//! one GLB holding every level with its normal map, the maps as PNG, the renders of the original and of
//! every level (plain Phong and normal-mapped) from every view, FLIP heat maps, `figure.png`,
//! `report.json` and `report.html`.
//!
//! A textured input (a glTF or OBJ whose materials have colour, metal-roughness, occlusion or emission,
//! or vertex colours) is read as a scene: every level also gets the maps its look needs baked from the
//! input's materials (base colour, ORM, emissive) into its one material, and the original and the levels
//! are drawn with their materials (PBR): a level "without its map" is drawn with its baked colours but
//! without its normal map.
//!
//! Honesty: the levels are rendered from the GLB as written and read back, not from memory, so the
//! scores are those of the file a user gets.
//! All or nothing: the folder is one `lodbake_io::OutputSet`. Every file is staged, and the folder is
//! swapped into place after the last one (report.json, report.html) is written, with `manifest.json`
//! listing every file with its SHA-256: a kill, a failure or a full disk leaves the previous folder
//! whole, never a report that describes other maps.
//! Determinism: stages are deterministic whatever the thread count, file names derive from level and
//! view numbers only, and report.json holds no clock reading unless the plan asks for timings.

use crate::cli::{BarProgress, CliError, Output};
use crate::meter::Meter;
use crate::recipe::{Field, InputSource, Plan};
use crate::report::{
    self, ImageScores, InputReport, LevelReport, LevelSummary, PipelineReport, RenderSettings, ViewReport,
};
use crate::report_html;
use crate::stages::{self, ClockReadings};
use indicatif::ProgressBar;
use lodbake_io::{HeightRange, OutputSet};
use lodbake_mesh::Mesh;
use rayon::prelude::*;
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

/// The high-poly mesh with a description of where it came from.
pub struct Input {
    pub mesh: Mesh,
    /// A textured input's scene (images decoded), of which `mesh` is the flattened default scene.
    pub scene: Option<lodbake_io::Scene>,
    pub source: String,
    pub report: serde_json::Value,
}

/// Loads the input file or runs the generator.
pub fn input(source: &InputSource, limits: &lodbake_io::LoadLimits) -> Result<Input, CliError> {
    match source {
        InputSource::File { path, shown } if stages::has_materials_format(path) => {
            let textured = stages::load_textured(path, limits)?;
            let report = serde_json::json!({
                "scene": {
                    "primitives_merged": textured.primitives,
                    "materials": textured.scene.materials.len(),
                    "textures": textured.scene.textures.len(),
                },
                "validation": textured.validation,
                "dropped": textured.dropped,
            });
            // Without a look the input is its one mesh, and the scene (a second copy of the geometry)
            // goes now: it is not read again as a mesh (a 4M-triangle GLB's input stage took 1.0 s
            // that way, the mesh reader 0.45 s of it).
            let scene = stages::has_a_look(&textured.scene).then_some(textured.scene);
            Ok(Input { mesh: textured.mesh, scene, source: shown.clone(), report })
        }
        InputSource::File { path, shown } => {
            let loaded = stages::load(path, limits)?;
            let report = loaded.report.to_json(true);
            Ok(Input { mesh: loaded.mesh, scene: None, source: shown.clone(), report })
        }
        InputSource::Generator { kind, triangles } => {
            let mesh = stages::generate(*kind, *triangles);
            let report = serde_json::json!({
                "generator": kind.name(),
                "triangles_asked": triangles,
                "triangles": mesh.triangle_count(),
                "vertices": mesh.vertex_count(),
            });
            let source = format!("{}, {triangles} triangles asked", kind.name());
            Ok(Input { mesh, scene: None, source, report })
        }
    }
}

/// A level ready to be written: its mesh (UVs, tangents), maps and stage reports.
struct BuiltLevel {
    name: String,
    mesh: Mesh,
    normal: image::DynamicImage,
    height: Option<image::DynamicImage>,
    height_range: HeightRange,
    /// Base colour, ORM and emissive maps of a textured input, and which were asked for.
    material: MaterialMaps,
    /// Whether its material is double-sided ([`stages::lod_is_double_sided`]).
    double_sided: bool,
    /// Whether the mesh kept the input's topology or is the remeshing proxy, why, and the proxy's report.
    source: serde_json::Value,
    simplify: serde_json::Value,
    atlas: serde_json::Value,
    tangents: serde_json::Value,
    bake: serde_json::Value,
}

/// The material maps of a level, as the bake made them.
struct MaterialMaps {
    maps: lodbake_bake::MapSet,
    base_color: Option<image::DynamicImage>,
    orm: Option<image::DynamicImage>,
    emissive: Option<image::DynamicImage>,
}

/// The file names a level's maps were written under.
struct MapNames {
    normal: String,
    height: Option<String>,
    /// By map: `base_color`, `orm`, `emissive`.
    material: std::collections::BTreeMap<String, String>,
}

/// Runs `plan`, writing every output, and returns the report it wrote as report.json.
pub fn run_plan(plan: &Plan, out: &Output) -> Result<PipelineReport, CliError> {
    let dir = &plan.output.dir;
    let timings = plan.output.timings;
    let mut steps = Steps { meter: Meter::default(), out };
    // Everything the plan asks for is checked before the input is read or the output folder made: a
    // bad value leaves nothing behind.
    plan.check(Field::recipe_key).map_err(|e| CliError::bad_input(e.message))?;
    out.limits.check_texture_size("render size", plan.render.size)?;
    for level in &plan.levels {
        out.limits.check_texture_size("map size", level.map_size)?;
    }
    // Before the input is read: a folder lodbake may not replace, or one another run is writing, is
    // refused at once.
    let mut set = stages::output_folder(dir)?;
    let input = steps.run("input", |_| input(&plan.input, &out.limits.load()))?;
    let high = &input.mesh;
    let bounds = high.bounds();

    let renderer = steps.run("renderer", |_| stages::Renderer::new())?;
    let views = stages::views(bounds, &plan.render);
    let material = input
        .scene
        .as_ref()
        .map(|scene| lodbake_bake::SceneMaterial::new(scene, None, high))
        .transpose()
        .map_err(|e| CliError::internal(format!("{}: {e}", input.source)))?;
    let material_maps = match &input.scene {
        Some(scene) if plan.bake.material => stages::material_maps(scene),
        _ => lodbake_bake::MapSet::NONE,
    };
    let material_maps = lodbake_bake::MapSet { ao: plan.bake.ao, ..material_maps };
    // One BVH of the original for everything that searches it: every level's simplification (the
    // closest points of its fitting passes and of its measured keep-or-proxy choice) and bake, the
    // original's renders for a large plain mesh on a software rasteriser (stages::TRACE_FROM_TRIANGLES)
    // and the geometric errors. Built before the first simplification, the BVH is held through it,
    // but the simplification no longer builds an index of the input of its own (45 bytes a triangle
    // and a sort; at 50M triangles 2.2 GB and most of its fitting's 12 s).
    let tracer = steps.run("original BVH", |_| stages::tracer(high, &input.source))?;
    let mut built = Vec::new();
    for (i, level) in plan.levels.iter().enumerate() {
        let name = stages::level_name(i);
        // A stage's complaint is about the input mesh: say which.
        let about_input = |e: CliError| e.about(&input.source);
        let (simplified, simplify_report, lod_source, proxy) = steps
            .run(&format!("{name} simplify"), |_| {
                stages::simplify_level(high, Some(&tracer), level.target_triangles)
            })
            .map_err(about_input)?;
        let (with_uvs, atlas_report) = steps
            .run(&format!("{name} atlas"), |_| {
                stages::atlas(&simplified, &stages::atlas_options_for_map(level.map_size))
            })
            .map_err(about_input)?;
        let (low, tangent_report) = steps
            .run(&format!("{name} tangents"), |_| {
                stages::tangents(&with_uvs, lodbake_tangent::TangentMode::MikkTSpace)
            })
            .map_err(about_input)?;
        let baked = steps.run(&format!("{name} bake"), |bar| {
            let options = lodbake_bake::BakeOptions {
                size: level.map_size,
                samples: plan.bake.samples,
                maps: lodbake_bake::MapSet { normal: true, height: plan.bake.height_map, ..material_maps },
                ..lodbake_bake::BakeOptions::default()
            };
            let names = stages::BakeNames { high: &input.source, low: &name };
            let material = material.as_ref().map(|m| m as &dyn lodbake_bake::HighMaterial);
            stages::bake(high, Some(&tracer), material, &low, &options, &BarProgress(bar), &names)
        })?;
        let normal = baked.normal_map.ok_or_else(|| CliError::internal("bake: no normal map came back"))?;
        built.push(BuiltLevel {
            name,
            mesh: low,
            normal,
            height: baked.height_map,
            height_range: baked.height_range.into(),
            material: MaterialMaps {
                maps: material_maps,
                base_color: baked.base_color_map,
                orm: baked.orm_map,
                emissive: baked.emissive_map,
            },
            double_sided: input.scene.as_ref().is_some_and(stages::lod_is_double_sided),
            source: {
                // The choice as `simplify --auto-proxy` reports it, with how the proxy was built.
                let mut source = serde_json::json!(lod_source);
                source["proxy"] = serde_json::json!(proxy.map(|p| p.to_json(timings)));
                source
            },
            simplify: simplify_report.to_json(timings),
            atlas: atlas_report.to_json(timings),
            tangents: tangent_report.to_json(timings),
            bake: baked.report.to_json(timings),
        });
    }

    let (original_renders, original_names) = steps.run("render original", |_| {
        let renders = match &input.scene {
            Some(scene) => {
                renderer.render_views(&renderer.upload_scene(scene, None)?, &views, plan.render.size)?
            }
            None => renderer.render_original(high, &tracer, &views, plan.render.size)?,
        };
        let mut names = Vec::new();
        for (k, image) in renders.iter().enumerate() {
            names.push(format!("original_view{k}.png"));
            stages::add_png(&mut set, &names[k], image)?;
        }
        Ok::<_, CliError>((renders, names))
    })?;
    // The BVH (some 115 bytes an input triangle) stays for the geometric errors, which search the
    // original's closest points in it rather than in an index of their own (45 bytes a triangle and a
    // sort, for each level).
    let map_names = steps.run("write", |_| write_levels(&mut set, &plan.output.glb, &built))?;
    let glb = set.staged_path(&plan.output.glb);
    let reloaded = steps.run("reload", |_| reload_levels(&glb, built.len()))?;
    // A textured input's levels are drawn with their materials, from the file as a scene (scene `i` is
    // level `i`).
    let mut reloaded_scene = input
        .scene
        .as_ref()
        .map(|_| steps.run("reload scene", |_| stages::load_scene_decoded(&glb, &out.limits.load())))
        .transpose()?;

    let mut levels = Vec::new();
    let mut figure_panels = None;
    for (i, ((level, plan_level), low)) in built.iter().zip(&plan.levels).zip(&reloaded).enumerate() {
        let views_report = steps.run(&format!("{} renders+metrics", level.name), |_| {
            let (plain_scene, mapped_scene) = match &mut reloaded_scene {
                Some(scene) => {
                    // Uploaded without its normal maps, then with them.
                    let normal_maps: Vec<_> =
                        scene.materials.iter_mut().map(|m| m.normal_texture.take()).collect();
                    let plain = renderer.upload_scene(scene, Some(i))?;
                    scene.materials.iter_mut().zip(normal_maps).for_each(|(m, n)| m.normal_texture = n);
                    (plain, renderer.upload_scene(scene, Some(i))?)
                }
                None => {
                    (renderer.upload(&low.mesh, None)?, renderer.upload(&low.mesh, Some(&low.normal_map))?)
                }
            };
            // The renderer draws the views one after another; their scores (FLIP above all: most of
            // this stage's time) and PNGs are made on every core, then staged in the views' order.
            let renders = views
                .iter()
                .map(|view| {
                    let plain = renderer.render(&plain_scene, view, plan.render.size)?;
                    Ok([plain, renderer.render(&mapped_scene, view, plan.render.size)?])
                })
                .collect::<Result<Vec<_>, CliError>>()?;
            let stem = stages::level_stem(i);
            let staged = &set;
            let scored = renders
                .par_iter()
                .enumerate()
                .map(|(k, [plain, mapped])| {
                    let (without_map, with_map) = rayon::join(
                        || score(staged, &original_renders[k], plain, &format!("{stem}_plain_view{k}")),
                        || score(staged, &original_renders[k], mapped, &format!("{stem}_mapped_view{k}")),
                    );
                    Ok([without_map?, with_map?])
                })
                .collect::<Result<Vec<_>, CliError>>()?;
            let mut reports = Vec::new();
            for (k, [without_map, with_map]) in scored.into_iter().enumerate() {
                let without_map = without_map.stage(&mut set)?;
                let with_map = with_map.stage(&mut set)?;
                reports.push(ViewReport { azimuth_deg: plan.render.azimuths_deg[k], without_map, with_map });
            }
            if i + 1 == built.len()
                && let Some([plain, mapped]) = renders.into_iter().next()
            {
                figure_panels = Some((plain, mapped, low.mesh.triangle_count()));
            }
            Ok::<_, CliError>(reports)
        })?;
        let geometric = steps.run(&format!("{} geometric error", level.name), |_| {
            let options = lodbake_metrics::GeometricErrorOptions::default();
            stages::geometric_error(high, Some(&tracer), &low.mesh, &options)
        })?;
        let summary = LevelSummary::of_views(&views_report, geometric.hausdorff_rel, geometric.rms_rel);
        levels.push(LevelReport {
            level: i,
            target_triangles: plan_level.target_triangles,
            triangles: low.mesh.triangle_count(),
            vertices: low.mesh.vertex_count(),
            map_size_px: plan_level.map_size,
            mesh_name: level.name.clone(),
            normal_map: map_names[i].normal.clone(),
            height_map: map_names[i].height.clone(),
            material_maps: map_names[i].material.clone(),
            source: level.source.clone(),
            simplify: level.simplify.clone(),
            atlas: level.atlas.clone(),
            tangents: level.tangents.clone(),
            bake: level.bake.clone(),
            geometric_error: geometric.to_json(timings),
            views: views_report,
            summary,
        });
    }

    // The three-panel figure, from the first view of the last (coarsest) level.
    let figure = match &figure_panels {
        Some((plain, mapped, low_triangles)) => {
            let name = "figure.png".to_string();
            let original = (&original_renders[0], high.triangle_count());
            steps.run("figure", |_| {
                let figure = stages::three_panel_figure(original, plain, mapped, *low_triangles);
                stages::add_png(&mut set, &name, &figure)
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
        files: Vec::new(),
        timings: None,
    };
    if timings {
        let meter = &steps.meter;
        report.timings = Some(report::Timings {
            total_seconds: meter.total_seconds(),
            cpu_seconds: meter.cpu_seconds(),
            peak_memory_bytes: meter.peak_memory_bytes(),
            stages: meter.stages.clone(),
        });
    }
    report.files = set.manifest().files;
    write_reports(&report, &mut set, plan.output.html)?;
    set.commit()?;
    Ok(report)
}

/// Stages the maps of every level as PNG files and the GLB `glb`: one scene per level (scene `i` holds
/// `LODi`, scene 0 is the default), each mesh with a material embedding the very PNG bytes staged
/// beside it and the height range in its `extras`.
fn write_levels(set: &mut OutputSet, glb: &str, levels: &[BuiltLevel]) -> Result<Vec<MapNames>, CliError> {
    let mut names = Vec::new();
    let mut pngs = Vec::new();
    for (i, level) in levels.iter().enumerate() {
        let stem = stages::level_stem(i);
        let mut stage = |suffix: &str, map: &Option<image::DynamicImage>| -> Result<_, CliError> {
            let Some(map) = map else { return Ok(None) };
            let name = format!("{stem}_{suffix}.png");
            let bytes = stages::png_bytes(&set.staged_path(&name), map)?;
            set.add(&name, &bytes)?;
            Ok(Some((name, bytes)))
        };
        let (normal, normal_png) =
            stage("normal", &Some(level.normal.clone()))?.expect("a level always has a normal map");
        let height = stage("height", &level.height)?;
        let m = &level.material;
        let material = [
            ("base_color", stage("base_color", &m.base_color)?),
            ("orm", stage("orm", &m.orm)?),
            ("emissive", stage("emissive", &m.emissive)?),
        ];
        names.push(MapNames {
            normal,
            height: height.as_ref().map(|(name, _)| name.clone()),
            material: material
                .iter()
                .filter_map(|(map, staged)| staged.as_ref().map(|(name, _)| (map.to_string(), name.clone())))
                .collect(),
        });
        let bytes = |staged: Option<(String, Vec<u8>)>| staged.map(|(_, bytes)| bytes);
        let [(_, base_color), (_, orm), (_, emissive)] = material;
        pngs.push((normal_png, bytes(height), bytes(base_color), bytes(orm), bytes(emissive)));
    }
    let meshes: Vec<lodbake_io::GlbMesh> = levels
        .iter()
        .zip(&pngs)
        .map(|(l, (normal_png, height_png, base_color_png, orm_png, emissive_png))| lodbake_io::GlbMesh {
            name: &l.name,
            mesh: &l.mesh,
            material: Some(lodbake_io::GlbMaterial {
                base_color_png: base_color_png.as_deref(),
                orm_png: orm_png.as_deref(),
                orm_slots: lodbake_io::OrmSlots {
                    occlusion: l.material.maps.occlusion || l.material.maps.ao,
                    metallic_roughness: l.material.maps.metallic_roughness,
                },
                emissive_png: emissive_png.as_deref(),
                double_sided: l.double_sided,
                ..stages::glb_material(
                    &l.name,
                    Some(normal_png),
                    height_png.as_deref().map(|png| (png, l.height_range)),
                )
            }),
        })
        .collect();
    lodbake_io::add_glb_scene(set, glb, &meshes, lodbake_io::SceneLayout::ScenePerMesh)?;
    Ok(names)
}

/// A level as read back from the GLB.
struct Reloaded {
    mesh: Mesh,
    normal_map: image::DynamicImage,
}

/// Reads the `count` levels back from the GLB the run wrote: what is rendered and scored is the file.
fn reload_levels(glb: &Path, count: usize) -> Result<Vec<Reloaded>, CliError> {
    (0..count)
        .map(|i| {
            let asset =
                lodbake_io::load_asset_with(glb, &lodbake_io::GltfOptions { scene: Some(i), textures: true })
                    .map_err(CliError::internal)?;
            let normal_map = asset.normal_map.ok_or_else(|| {
                CliError::internal(format!("{}: level {i} has no normal map", glb.display()))
            })?;
            Ok(Reloaded { mesh: asset.mesh, normal_map })
        })
        .collect()
}

/// A render's scores and its two PNGs, encoded but not yet staged ([`Scored::stage`]).
struct Scored {
    scores: ImageScores,
    /// (file name, PNG bytes) of the render and of its heat map.
    files: [(String, Vec<u8>); 2],
}

impl Scored {
    /// Stages the render and the heat map; their scores.
    fn stage(self, set: &mut OutputSet) -> Result<ImageScores, CliError> {
        for (name, bytes) in &self.files {
            set.add(name, bytes)?;
        }
        Ok(self.scores)
    }
}

/// Scores `test` against `reference`, with the render as `NAME.png` and the heat map as
/// `NAME_flip.png` for `set` (which only names them here: any thread may score).
fn score(
    set: &OutputSet,
    reference: &image::RgbaImage,
    test: &image::RgbaImage,
    name: &str,
) -> Result<Scored, CliError> {
    let render = format!("{name}.png");
    let flip_heat_map = format!("{name}_flip.png");
    let render_png = stages::png_bytes(&set.staged_path(&render), test)?;
    let empty = |image: &image::RgbaImage| image.pixels().all(|p| p.0[3] == 0);
    if empty(reference) && empty(test) {
        // Seen edge-on (a flat asset from the side), neither shows anything: identical, nothing differs
        // (the heat map is that empty render); the level's means leave such views out.
        let detail = serde_json::json!({ "foreground_pixels": 0 });
        let files = [(render.clone(), render_png.clone()), (flip_heat_map.clone(), render_png)];
        let scores =
            ImageScores { render, flip_heat_map, flip_mean: 0.0, ssim: 1.0, psnr_db: f64::INFINITY, detail };
        return Ok(Scored { scores, files });
    }
    let comparison = stages::compare(reference, test, &lodbake_metrics::ImageMetricsOptions::default())?;
    let files = [
        (render.clone(), render_png),
        (flip_heat_map.clone(), stages::png_bytes(&set.staged_path(&flip_heat_map), &comparison.heatmap())?),
    ];
    let m = comparison.metrics;
    let scores = ImageScores {
        render,
        flip_heat_map,
        flip_mean: m.flip_mean,
        ssim: m.ssim,
        psnr_db: m.psnr_db,
        detail: serde_json::to_value(m).map_err(CliError::internal)?,
    };
    Ok(Scored { scores, files })
}

/// Stages report.json and, if asked, report.html (which reads the staged images back).
fn write_reports(report: &PipelineReport, set: &mut OutputSet, html: bool) -> Result<(), CliError> {
    let value = serde_json::to_value(report).map_err(CliError::internal)?;
    let mut json = serde_json::to_string_pretty(&value).map_err(CliError::internal)?;
    json.push('\n');
    set.add("report.json", json.as_bytes())?;
    if html {
        let page = report_html::render_page(report, &json, |name| set.staged_path(name))
            .map_err(CliError::internal)?;
        set.add("report.html", page.as_bytes())?;
    }
    Ok(())
}
