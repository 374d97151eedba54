//! `lodbake simplify IN -o OUT (--target N | --ratio R | --max-error E [--absolute] | --lods LIST)`:
//! simplifies a mesh with meshoptimizer after welding it, and writes the result (format by extension).
//!
//! A `.glb` output is simplified as the whole asset (a glTF's lists, an OBJ's materials, OBJ and PLY
//! vertex colours): each primitive of each mesh on its own ([`scene_stages::simplify_scene`]), a mesh
//! placed by several nodes once, with its material,
//! UV seams (the textures stay valid), colours, second UV set and skin weights; nodes, skins,
//! animations, cameras, textures and images are written back as they were. A count or a ratio is of
//! the triangles the asset draws (a mesh placed by n nodes counts n times) and is shared among the
//! primitives by error ([`scene_stages::simplify_scene_lods`]): each gets what keeps the world-space
//! error the same everywhere. An error bound applies to each primitive.
//! What cannot be carried (a morph target of a simplified primitive, what the reader could not read)
//! is a warning on stderr and an entry in the report's `dropped`; `--strict` refuses the run instead.
//! With `--lods`, the levels are an `MSFT_lod` chain ([`scene_stages::simplify_scene_lods`]): level 0
//! replaces the meshes, each node lists its lower levels. With `--merge`, the parts are first merged in
//! world space into one primitive per material ([`lodbake_scene::Scene::merged_by_material`]), placed
//! by one new node. OBJ and PLY outputs are one merged mesh.
//!
//! With `--lods 0.25,0.05,500` (an entry with a decimal point is a ratio of the input, a whole number a
//! triangle count) each level is simplified from the previous one; a `.glb` output holds the chain as
//! `MSFT_lod` levels (a viewer without the extension shows level 0), other formats get one file per
//! level, `OUT_lod0.obj`, `OUT_lod1.obj`, ...

use crate::cli::{CliError, Output};
use crate::scene_stages::{self, SimplifiedPrimitive};
use crate::{limits, stages};
use lodbake_io::{Format, LoadReport, SaveReport};
use lodbake_mesh::Mesh;
use lodbake_simplify::{NormalMode, Regularization, SimplifyExtras, SimplifyOptions, SimplifyReport, Target};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Input mesh (.glb, .gltf, .obj or .ply).
    pub input: PathBuf,
    /// Output file (.glb, .obj or .ply); with --lods and a format other than .glb, the name pattern of
    /// the per-level files.
    #[arg(short, long)]
    pub output: PathBuf,
    /// At most this many triangles (at least 90% of them whenever the input allows it). For a whole
    /// asset (.glb), the triangles it draws, instances counted, shared among its primitives by error.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub target: Option<String>,
    /// This fraction of the input's triangles (e.g. 0.01); for a .glb, of the triangles it draws.
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub ratio: Option<String>,
    /// As many triangles as possible within this error: a fraction of the mesh's extent (its bounding
    /// box's largest side, meshoptimizer's unit; 0.005 = 0.5%), or object units with --absolute.
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    pub max_error: Option<String>,
    /// --max-error is in object units.
    #[arg(long, requires = "max_error")]
    pub absolute: bool,
    /// An LOD chain, e.g. 0.25,0.05,500 (at most 16 levels): each level from the previous one, errors
    /// accumulated.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub lods: Option<String>,
    /// Keep open borders exactly in place (terrain tiles, pieces that must still meet).
    #[arg(long)]
    pub lock_border: bool,
    /// Remove small disconnected pieces when that costs less error than simplifying them.
    #[arg(long)]
    pub prune: bool,
    /// When the topology stops meshoptimizer above a count target, finish with sloppy simplification
    /// (may open holes and merge pieces; the report says so).
    #[arg(long)]
    pub allow_sloppy: bool,
    /// Carry the input's normals (weighted in the metric, hard edges kept) instead of recomputing them
    /// on the simplified surface: the default for a .glb output, so the asset keeps its shading (a
    /// CAD part's hard edges, a game asset's authored normals); for .ply and .obj with this option.
    #[arg(long, conflicts_with = "recompute_normals")]
    pub carry_normals: bool,
    /// Recompute the normals on the simplified surface (smooth, angle-weighted) for a .glb output too.
    #[arg(long)]
    pub recompute_normals: bool,
    /// Weight of UVs in the error metric: a UV change of 0.01 costs as much as moving a vertex by 1% of
    /// the extent. 0 leaves them out (seams are kept either way).
    #[arg(long, default_value_t = SimplifyOptions::default().uv_weight)]
    pub uv_weight: f32,
    /// Weight of each normal component with --carry-normals.
    #[arg(long, default_value_t = SimplifyOptions::default().normal_weight)]
    pub normal_weight: f32,
    /// Weld grid cell relative to the bounding-box diagonal (0: exactly equal positions only).
    #[arg(long, default_value_t = SimplifyOptions::default().weld_tolerance_rel)]
    pub weld_tolerance: f32,
    /// Trade of error for evenly shaped triangles.
    /// `adaptive`: light, unless that costs more than twice the error of off (sharp CAD creases).
    #[arg(long, value_enum, default_value_t = RegularizeArg::Adaptive)]
    pub regularize: RegularizeArg,
    /// Keep the input's vertex positions instead of letting meshoptimizer move them to lower the error.
    #[arg(long)]
    pub keep_positions: bool,
    /// Weld by position alone, dropping UVs and normals, so that seams no longer hold the simplifier
    /// back: for an LOD that gets a new atlas and baked maps (`lodbake uv --force`, `lodbake bake`).
    /// Writes .ply or .obj.
    #[arg(long)]
    pub geometry_only: bool,
    /// Before simplifying, remove each connected part whose bounding-box diagonal is under this fraction
    /// of the whole mesh's (e.g. 0.02; 0: none); the report gives the count and area removed.
    #[arg(long, default_value_t = 0.0, value_name = "FRACTION")]
    pub prune_smaller_than: f32,
    /// Passes that move the result's vertices towards the input's surface after meshoptimizer (0 to 8;
    /// 2 to 4 are enough), lowering the RMS distance; the report gives it before and after. Default 0,
    /// and 3 with --proxy: its shell otherwise stands off every part by its offset.
    #[arg(long, value_name = "N")]
    pub fit_passes: Option<usize>,
    /// Simplify a remeshing proxy instead of the input: one closed, manifold shell wrapped around every
    /// part (what Simplygon's remeshing makes), for the lowest LODs of assemblies and open shells whose
    /// own topology stops the simplifier. Writes .ply or .obj (no UVs: `lodbake uv`, then `bake`).
    /// The shell is simplified, then fitted onto the input (--fit-passes); --prune-smaller-than does
    /// not apply to it.
    #[arg(long, conflicts_with = "prune_smaller_than")]
    pub proxy: bool,
    /// Proxy grid cells along the input's longest side (8 to 512): finer keeps thinner parts, costs
    /// memory (about 80 MB at 128).
    #[arg(long, default_value_t = lodbake_proxy::ProxyOptions::default().resolution, requires = "proxy")]
    pub proxy_resolution: u32,
    /// The pipeline's rule (what `demo` and `run` do): weld by position and keep the topology, unless
    /// that stops more than 10% above the --target or costs more than 5% of the diagonal; then the
    /// remeshing proxy, fitted onto the input, at the resolution (128, 64, 48, 32) that reaches the target
    /// closest to the input by its largest and RMS distances together (inputs over 2M triangles: the
    /// finest that reaches it), unless the kept topology reached the target in one closed piece and
    /// no proxy is nearer by both. One --target.
    /// The rule has its own settings (welded by position, 3 fitting passes, the default options
    /// otherwise), so the options that tune the simplification are refused beside it.
    #[arg(
        long,
        requires = "target",
        conflicts_with_all = [
            "proxy", "lods", "ratio", "max_error", "lock_border", "prune", "allow_sloppy", "carry_normals",
            "uv_weight", "normal_weight", "weld_tolerance", "regularize", "keep_positions",
            "prune_smaller_than", "fit_passes",
        ]
    )]
    pub auto_proxy: bool,
    /// For a .glb output: merge the asset's parts in world space into one primitive per material
    /// (instances expanded, materials and textures kept) and simplify those, so that a count target
    /// goes where the error is rather than part by part, and parts that touch simplify as one surface.
    /// Skinned and morphing meshes stay as they are. (OBJ and PLY outputs are one merged mesh anyway.)
    #[arg(long)]
    pub merge: bool,
    /// Refuse (exit 2, nothing written) instead of warning when something of the input cannot be
    /// carried to the output: a morph target of a simplified primitive, data the reader could not read.
    #[arg(long)]
    pub strict: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RegularizeArg {
    Off,
    Light,
    Full,
    Adaptive,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    input: &'a Path,
    load: LoadReport,
    options: SimplifyOptions,
    /// The hard-surface settings, `prune_smaller_than` in object units.
    extras: SimplifyExtras,
    /// With --auto-proxy: which mesh was simplified, and why.
    #[serde(skip_serializing_if = "Option::is_none")]
    lod_source: Option<lodbake_proxy::LodChoice>,
    /// With --proxy: how the remeshing proxy was built.
    #[serde(skip_serializing_if = "Option::is_none")]
    proxy: Option<lodbake_proxy::ProxyReport>,
    /// One entry per LOD level; one entry without --lods.
    levels: Vec<LevelReport>,
    load_seconds: f64,
    save_seconds: f64,
}

/// The report of a whole asset simplified primitive by primitive.
#[derive(serde::Serialize)]
struct SceneReport<'a> {
    input: &'a Path,
    options: SimplifyOptions,
    /// One entry per LOD level (one without `--lods`): the figures of every primitive together
    /// ([`scene_stages::simplify_totals`]) and each primitive's.
    levels: Vec<LevelReport>,
    /// With `--merge`: the primitives the parts were merged into.
    #[serde(skip_serializing_if = "Option::is_none")]
    merge: Option<MergeReport>,
    /// What the input had and the output does not, one line each (also warned on stderr).
    dropped: Vec<String>,
    save: SaveReport,
    load_seconds: f64,
    save_seconds: f64,
}

/// What `--merge` made of the asset's parts.
#[derive(serde::Serialize)]
struct MergeReport {
    /// One entry per merged primitive (one per material and set of attributes), in the output's order.
    primitives: Vec<MergedPrimitive>,
    /// Input meshes left unmerged because they deform (skinned, or with morph targets).
    meshes_kept: Vec<usize>,
}

#[derive(serde::Serialize)]
struct MergedPrimitive {
    material: Option<usize>,
    /// Placed primitives merged into it (a mesh placed by two nodes counts twice).
    primitives_merged: usize,
    /// Its triangles before simplification.
    triangles: usize,
}

#[derive(serde::Serialize)]
struct LevelReport {
    output: PathBuf,
    simplify: SimplifyReport,
    /// Each primitive's simplification, for a whole asset (`simplify` is their total); empty for a
    /// merged mesh.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    primitives: Vec<SimplifiedPrimitive>,
}

/// A simplification's checked configuration.
pub struct Config {
    pub targets: Vec<Target>,
    /// Several levels, each from the previous one (`--lods`).
    pub chain: bool,
    pub options: SimplifyOptions,
    /// The hard-surface settings; `prune_smaller_than` still relative to the diagonal until the input is
    /// read ([`Config::extras_for`]).
    pub extras: SimplifyExtras,
    /// `--proxy`: simplify the remeshing proxy built with these options instead of the input.
    pub proxy: Option<lodbake_proxy::ProxyOptions>,
    pub format: Format,
}

impl Config {
    /// The extras for `mesh`: `--prune-smaller-than` turned into object units of its diagonal.
    fn extras_for(&self, mesh: &Mesh) -> SimplifyExtras {
        let prune_smaller_than = self.extras.prune_smaller_than * mesh.bounds().diagonal();
        SimplifyExtras { prune_smaller_than, ..self.extras.clone() }
    }
}

impl Args {
    /// The targets, options and output format, checked before the input is read: a wrong extension
    /// or a target out of range should not cost a 4M-triangle simplification.
    pub fn config(&self) -> Result<Config, CliError> {
        let targets = targets(self)?;
        let format = stages::mesh_output_format(&self.output)?;
        let options = options(self, scene_stages::whole_scene(format));
        options.check().map_err(CliError::bad_input)?;
        let chain = self.lods.is_some();
        let default_fit_passes = if self.proxy { stages::PIPELINE_FIT_PASSES } else { 0 };
        let extras = SimplifyExtras {
            geometry_only: self.geometry_only,
            prune_smaller_than: self.prune_smaller_than,
            fit_passes: self.fit_passes.unwrap_or(default_fit_passes),
            ..SimplifyExtras::default()
        };
        limits::PRUNE_SMALLER_THAN_REL
            .check("--prune-smaller-than", self.prune_smaller_than)
            .map_err(CliError::bad_input)?;
        limits::FIT_PASSES.check("--fit-passes", extras.fit_passes).map_err(CliError::bad_input)?;
        let hard_surface = extras != SimplifyExtras::default() || self.proxy || self.auto_proxy;
        if hard_surface && scene_stages::whole_scene(format) {
            return Err(CliError::bad_input(format!(
                "{}: --geometry-only, --prune-smaller-than, --fit-passes and --proxy simplify the asset as one mesh: \
                 write .ply or .obj (a .glb output keeps every primitive and its material)",
                self.output.display()
            )));
        }
        let proxy = self.proxy.then(|| lodbake_proxy::ProxyOptions {
            resolution: self.proxy_resolution,
            ..lodbake_proxy::ProxyOptions::default()
        });
        if let Some(proxy) = &proxy {
            proxy.check().map_err(|e| CliError::bad_input(format!("--proxy-resolution: {e}")))?;
        }
        if chain && !scene_stages::whole_scene(format) {
            for level in 0..targets.len() {
                stages::mesh_output_format(&level_path(&self.output, level))?;
            }
        }
        Ok(Config { targets, chain, options, extras, proxy, format })
    }
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let config = args.config()?;
    if scene_stages::whole_scene(config.format) {
        return run_on_scene(args, &config.targets, config.options, out);
    }
    let Config { targets, chain, options, .. } = &config;
    let start = Instant::now();
    let loaded = stages::load(&args.input, &out.limits.load())?;
    let load_seconds = start.elapsed().as_secs_f64();
    // What the one mesh does not hold (a glTF's other materials, COLOR_0, skins) is said, as the
    // scene path says what it drops, and refused with --strict.
    scene_stages::check_dropped(&args.input, &loaded.report.ignored, args.strict)?;
    let about_input = |e: CliError| e.about(args.input.display());
    let extras = config.extras_for(&loaded.mesh);
    let mut lod_source = None;
    let (levels, proxy) = if let (true, Target::Triangles(n)) = (args.auto_proxy, targets[0]) {
        let (low, report, choice, proxy) =
            stages::simplify_level(&loaded.mesh, None, n).map_err(about_input)?;
        lod_source = Some(choice);
        (vec![(low, report)], proxy)
    } else if let Some(proxy) = &config.proxy {
        let (levels, report) =
            stages::simplify_proxy(&loaded.mesh, None, targets, options, proxy, extras.fit_passes)
                .map_err(about_input)?;
        (levels, Some(report))
    } else if *chain {
        (stages::simplify_lod_chain(&loaded.mesh, targets, options, &extras).map_err(about_input)?, None)
    } else {
        (vec![stages::simplify(&loaded.mesh, None, targets[0], options, &extras).map_err(about_input)?], None)
    };

    let start = Instant::now();
    let outputs = write_levels(&args.output, *chain, &levels)?;
    let report = Report {
        input: &args.input,
        load: loaded.report,
        options: options.clone(),
        extras,
        lod_source,
        proxy,
        levels: levels
            .into_iter()
            .zip(outputs)
            .map(|((_, simplify), output)| LevelReport { output, simplify, primitives: Vec::new() })
            .collect(),
        load_seconds,
        save_seconds: start.elapsed().as_secs_f64(),
    };
    out.report(&report, || {
        let mut summary = human_summary(&report.levels);
        if let Some(choice) = &report.lod_source {
            let made_from = match choice.source {
                lodbake_proxy::LodSource::KeepTopology => "the input's topology",
                lodbake_proxy::LodSource::Proxy => "the remeshing proxy",
            };
            summary = format!("simplified {made_from}: {}\n{summary}", choice.reason);
            if !choice.proxy_candidates.is_empty() {
                let tried: Vec<String> = choice
                    .proxy_candidates
                    .iter()
                    .map(|c| {
                        let distance = match (c.target_reached, c.hausdorff_rel, c.rms_rel) {
                            (false, ..) => " (over the target)".to_string(),
                            (true, Some(d), Some(rms)) => format!(" at {:.2}% (RMS {:.2}%)", 100.0 * d, 100.0 * rms),
                            (true, ..) => String::new(),
                        };
                        let taken = if c.chosen { ", taken" } else { "" };
                        format!("{} cells: {} triangles{distance}{taken}", c.resolution, c.triangles)
                    })
                    .collect();
                summary = format!("proxy resolutions tried: {}\n{summary}", tried.join("; "));
            }
        }
        match &report.proxy {
            Some(p) => format!(
                "proxy: {} input triangles wrapped in one closed {}-triangle shell (resolution {}, voxel {:.3}% \
                 of the diagonal, {:.3}% outside the input; {} pieces, {} bridged, {} dropped)\n{summary}",
                p.input_triangles,
                p.output_triangles,
                p.resolution,
                100.0 * p.voxel_size_rel,
                100.0 * p.offset_rel,
                p.pieces,
                p.bridges,
                p.islands_dropped
            ),
            None => summary,
        }
    })
}

/// `simplify` of a whole asset written as `.glb`: every primitive, everything else kept; a chain as
/// `MSFT_lod` levels.
fn run_on_scene(
    args: &Args,
    targets: &[Target],
    options: SimplifyOptions,
    out: &Output,
) -> Result<(), CliError> {
    let about_input = |e: CliError| e.about(args.input.display());
    let start = Instant::now();
    let mut scene = stages::load_scene(&args.input, &out.limits.load())?;
    let load_seconds = start.elapsed().as_secs_f64();
    scene_stages::check_primitives(&args.input, &scene)?;
    let mut dropped = std::mem::take(&mut scene.dropped);
    let (mut merge, mut joint) = (None, None);
    if args.merge {
        let merged = scene
            .merged_by_material()
            .map_err(|e| CliError::bad_input(format!("{}: --merge: {e}", args.input.display())))?;
        scene = merged.scene;
        joint = merged.mesh;
        dropped.extend(merged.dropped);
        let primitives = (merged.groups.iter())
            .map(|g| MergedPrimitive {
                material: g.material,
                primitives_merged: g.primitives_merged,
                triangles: g.triangles,
            })
            .collect();
        merge = Some(MergeReport { primitives, meshes_kept: merged.meshes_kept });
    }
    let simplified =
        scene_stages::simplify_scene_lods(&scene, targets, &options, joint).map_err(about_input)?;
    dropped.extend(simplified.dropped);
    scene_stages::check_dropped(&args.input, &dropped, args.strict)?;

    let start = Instant::now();
    let save = stages::save_scene(&args.output, &simplified.scene)?;
    let levels = (targets.iter().zip(simplified.levels))
        .map(|(&target, primitives)| LevelReport {
            output: args.output.clone(),
            simplify: scene_stages::simplify_totals(target, &primitives),
            primitives,
        })
        .collect();
    let report = SceneReport {
        input: &args.input,
        options,
        levels,
        merge,
        dropped,
        save,
        load_seconds,
        save_seconds: start.elapsed().as_secs_f64(),
    };
    out.report(&report, || {
        let merged = match &report.merge {
            Some(m) => format!(
                "merged {} placed primitives into {} (one per material){}\n",
                m.primitives.iter().map(|p| p.primitives_merged).sum::<usize>(),
                m.primitives.len(),
                match m.meshes_kept.len() {
                    0 => String::new(),
                    n => format!("; {n} meshes kept as they were (skinned, morphing or animated)"),
                }
            ),
            None => String::new(),
        };
        format!(
            "{merged}{} meshes, {} primitives, {} materials, {} textures, {} skins, {} animations kept\n{}",
            scene.meshes.len(),
            scene.primitive_count(),
            scene.materials.len(),
            scene.textures.len(),
            scene.skins.len(),
            scene.animations.len(),
            human_summary(&report.levels)
        )
    })
}

/// Exactly one of the target options, parsed and checked against the limits.
fn targets(args: &Args) -> Result<Vec<Target>, CliError> {
    let given =
        [&args.target, &args.ratio, &args.max_error, &args.lods].iter().filter(|a| a.is_some()).count();
    if given != 1 {
        return Err(CliError::bad_input("give exactly one of --target, --ratio, --max-error and --lods"));
    }
    let (option, parsed) = if let Some(text) = &args.target {
        ("--target", Target::parse_triangles(text).map(|t| vec![t]))
    } else if let Some(text) = &args.ratio {
        ("--ratio", Target::parse_ratio(text).map(|t| vec![t]))
    } else if let Some(text) = &args.max_error {
        ("--max-error", Target::parse_max_error(text, args.absolute).map(|t| vec![t]))
    } else {
        ("--lods", Target::parse_lod_list(args.lods.as_deref().unwrap_or_default()))
    };
    let targets = parsed.map_err(|e| CliError::bad_input(format!("{option}: {e}")))?;
    let bad = CliError::bad_input;
    if args.lods.is_some() {
        limits::LOD_LEVELS.check("--lods (levels)", targets.len()).map_err(bad)?;
    }
    for target in &targets {
        match *target {
            Target::Triangles(n) => {
                limits::TARGET_TRIANGLES.check(option, n).map_err(bad)?;
            }
            Target::Ratio(r) => {
                limits::check_ratio(option, r).map_err(bad)?;
            }
            // Finite and above 0 (the simplifier's parser checks): any such bound is meaningful.
            Target::MaxError { .. } => {}
        }
    }
    Ok(targets)
}

/// The options of `args`; `whole_scene`: the output is a whole asset (`.glb`), whose normals are
/// carried unless `--recompute-normals`.
fn options(args: &Args, whole_scene: bool) -> SimplifyOptions {
    let carry = args.carry_normals || (whole_scene && !args.recompute_normals);
    SimplifyOptions {
        weld_tolerance_rel: args.weld_tolerance,
        lock_border: args.lock_border,
        prune: args.prune,
        allow_sloppy: args.allow_sloppy,
        normals: if carry { NormalMode::Carry } else { NormalMode::Recompute },
        uv_weight: args.uv_weight,
        normal_weight: args.normal_weight,
        regularize: match args.regularize {
            RegularizeArg::Off => Regularization::Off,
            RegularizeArg::Light => Regularization::Light,
            RegularizeArg::Full => Regularization::Full,
            RegularizeArg::Adaptive => Regularization::Adaptive,
        },
        keep_input_positions: args.keep_positions,
    }
}

/// Writes the levels (OBJ or PLY: `.glb` chains are whole assets) and returns the file each went to:
/// `OUT_lodK.EXT` files for a chain, `OUT` for a single result.
fn write_levels(
    output: &Path,
    chain: bool,
    levels: &[(Mesh, SimplifyReport)],
) -> Result<Vec<PathBuf>, CliError> {
    if !chain {
        stages::save(output, &levels[0].0)?;
        return Ok(vec![output.to_path_buf()]);
    }
    // The levels are one output set: all of them are replaced, or none.
    let mut set = stages::output_files_beside(output)?;
    let mut paths = Vec::with_capacity(levels.len());
    for (k, (mesh, _)) in levels.iter().enumerate() {
        let path = level_path(output, k);
        let _: SaveReport = lodbake_io::add_mesh(&mut set, &stages::file_name(&path)?, mesh)?;
        paths.push(path);
    }
    set.commit()?;
    Ok(paths)
}

/// `dir/name.ext` -> `dir/name_lodK.ext`.
fn level_path(output: &Path, level: usize) -> PathBuf {
    let stem = output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let lod = stages::level_stem(level);
    let name = match output.extension() {
        Some(ext) => format!("{stem}_{lod}.{}", ext.to_string_lossy()),
        None => format!("{stem}_{lod}"),
    };
    output.with_file_name(name)
}

fn human_summary(levels: &[LevelReport]) -> String {
    let mut lines = Vec::new();
    for (k, level) in levels.iter().enumerate() {
        let s = &level.simplify;
        let prefix = if levels.len() > 1 { format!("{}: ", stages::level_name(k)) } else { String::new() };
        lines.push(format!(
            "{prefix}{} -> {} triangles ({} vertices), error {:.3}% of extent = {:.4e} units = {:.3}% of \
             diagonal (accumulated {:.3}%), {:.2} s{} -> {}",
            s.input_triangles,
            s.output_triangles,
            s.output_vertices,
            s.error_rel_meshopt * 100.0,
            s.error_object_units,
            s.error_rel * 100.0,
            s.accumulated_error_rel * 100.0,
            s.seconds,
            if s.sloppy_used { ", sloppy" } else { "" },
            level.output.display()
        ));
        if let Some(weld) = &s.weld {
            lines.push(format!(
                "  welded {} -> {} vertices (grid {:.3e} units)",
                weld.vertices_before, weld.vertices_after, weld.tolerance_object_units
            ));
        }
        if s.fit_rms_before_rel > 0.0 {
            lines.push(format!(
                "  fitted to the input: RMS distance {:.3}% -> {:.3}% of its diagonal, {:.2} s",
                s.fit_rms_before_rel * 100.0,
                s.fit_rms_after_rel * 100.0,
                s.fit_seconds
            ));
        }
        lines.extend(s.warnings.iter().map(|w| format!("  warning: {w}")));
    }
    lines.join("\n")
}
