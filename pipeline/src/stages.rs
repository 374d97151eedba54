//! One function per stage, called by every subcommand and by the orchestrator alike: each calls its
//! stage crate with the options it is given and turns the crate's errors into [`CliError`]s: what the
//! input or the options are to blame for is a bad-input error (exit 2), anything else (no GPU, a full
//! disk) an internal one (exit 1). Messages start with the stage ("bake: ..."); callers put the file in
//! front with [`CliError::about`].
//!
//! The pipeline's own choices (the atlas padding for a map size, MikkTSpace tangents, the default
//! light) are the `*_for_*` helpers and [`Renderer::upload`], so `demo`/`run`/`sweep` share them.

use crate::cli::CliError;
use crate::recipe::{Generator, RenderPlan};
use image::DynamicImage;
use lodbake_bake::{BakeError, BakeOptions, Which};
use lodbake_io::{GlbMaterial, HeightRange, LoadLimits, LoadReport, OutputSet, SaveReport};
use lodbake_mesh::{Aabb, Mesh};
use lodbake_simplify::{SimplifyOptions, SimplifyReport, Target};
use rayon::prelude::*;
use std::path::Path;

/// The name of level `i` inside a GLB (mesh and material): `LOD0` is the finest. `simplify --lods` and
/// the orchestrator name levels alike.
pub fn level_name(i: usize) -> String {
    format!("LOD{i}")
}

/// The file-name stem of level `i`'s files: `lod0_normal.png`, `OUT_lod0.obj`.
pub fn level_stem(i: usize) -> String {
    format!("lod{i}")
}

// --- files -------------------------------------------------------------------------------------------

/// Reads a mesh under the user's limits. A file that does not load is bad input; a buffer that cannot
/// be allocated is an internal error.
pub fn load(path: &Path, limits: &LoadLimits) -> Result<lodbake_io::Loaded, CliError> {
    lodbake_io::load_with_limits(path, limits).map_err(CliError::from)
}

/// Reads a mesh with its material's maps (`.glb`) under the user's limits.
pub fn load_asset(path: &Path, limits: &LoadLimits) -> Result<lodbake_io::Asset, CliError> {
    lodbake_io::load_asset_with_limits(path, &lodbake_io::GltfOptions { scene: None, textures: true }, limits)
        .map_err(CliError::from)
}

/// Reads a whole asset (every scene, node, mesh, material, texture, skin, animation) under the user's
/// limits, images left encoded (written back byte for byte; their headers give their sizes). A file
/// that does not load is bad input.
pub fn load_scene(path: &Path, limits: &LoadLimits) -> Result<lodbake_io::Scene, CliError> {
    lodbake_io::load_scene_with(path, &scene_options(limits)).map_err(CliError::from)
}

/// [`load_scene`] with its images decoded, for the renderer.
pub fn load_scene_decoded(path: &Path, limits: &LoadLimits) -> Result<lodbake_io::Scene, CliError> {
    let options = lodbake_io::SceneOptions { decode_images: true, ..scene_options(limits) };
    Ok(lodbake_io::load_scene_with(path, &options)?)
}

/// [`load`] of standard input's bytes (`lodbake_io::read_stdin`), named `<stdin>` in errors.
pub fn load_bytes(
    bytes: &[u8],
    format: lodbake_io::Format,
    limits: &LoadLimits,
) -> Result<lodbake_io::Loaded, CliError> {
    Ok(lodbake_io::load_from_bytes(bytes, format, Path::new(lodbake_io::STDIN_NAME), limits)?)
}

/// [`load_scene`] of standard input's bytes, named `<stdin>` in errors.
pub fn load_scene_bytes(
    bytes: &[u8],
    format: lodbake_io::Format,
    limits: &LoadLimits,
) -> Result<lodbake_io::Scene, CliError> {
    let path = Path::new(lodbake_io::STDIN_NAME);
    Ok(lodbake_io::load_scene_from_bytes(bytes, format, path, &scene_options(limits))?)
}

/// A whole asset with its images decoded, and its default scene flattened into one validated mesh:
/// vertex for vertex the mesh [`lodbake_bake::SceneMaterial`] lays the scene's materials over.
pub struct TexturedAsset {
    pub scene: lodbake_io::Scene,
    pub mesh: Mesh,
    /// Primitive instances merged into `mesh`.
    pub primitives: usize,
    pub validation: lodbake_mesh::ValidationReport,
    /// What the reader could not read and what one mesh does not hold, one line each.
    pub dropped: Vec<String>,
}

/// Reads `path` as a [`TexturedAsset`] under `limits`.
pub fn load_textured(path: &Path, limits: &LoadLimits) -> Result<TexturedAsset, CliError> {
    let scene = load_scene_decoded(path, limits)?;
    let bad = |e: &dyn std::fmt::Display| CliError::bad_input(format!("{}: {e}", path.display()));
    let flattened = scene.flatten(None).map_err(|e| bad(&e))?;
    let validation = flattened.mesh.validate().map_err(|e| bad(&e))?;
    let dropped = scene.dropped.iter().chain(&flattened.dropped).cloned().collect();
    Ok(TexturedAsset {
        scene,
        mesh: flattened.mesh,
        primitives: flattened.primitives_merged,
        validation,
        dropped,
    })
}

/// Whether `path` names a format that carries materials (glTF, OBJ + MTL): the inputs worth reading as
/// a scene for their look. Standard input is read as a mesh.
pub fn has_materials_format(path: &Path) -> bool {
    !lodbake_io::is_stdin(path)
        && matches!(
            lodbake_io::Format::from_path(path),
            Ok(lodbake_io::Format::Glb | lodbake_io::Format::Gltf | lodbake_io::Format::Obj)
        )
}

/// Whether the one material of an LOD baked from `scene` is double-sided: where any of the input's
/// materials is, so that what the input draws from behind (a card, a plane seen from its back: the
/// TextureCoordinateTest's backing plane) the LOD draws too. A closed LOD's back faces stay hidden.
pub fn lod_is_double_sided(scene: &lodbake_io::Scene) -> bool {
    scene.materials.iter().any(|m| m.double_sided)
}

/// Whether some material of `scene` has colour, metal-roughness, occlusion or emission beyond glTF's
/// defaults, or some primitive has vertex colours: what makes it worth drawing with its materials.
pub fn has_a_look(scene: &lodbake_io::Scene) -> bool {
    let material_look = scene.materials.iter().any(|m| {
        m.base_color_texture.is_some()
            || m.metallic_roughness_texture.is_some()
            || m.occlusion_texture.is_some()
            || m.emissive_texture.is_some()
            || m.base_color_factor != lodbake_mesh::Vec4::ONE
            || m.emissive_factor != lodbake_mesh::Vec3::ZERO
    });
    material_look || scene.meshes.iter().flat_map(|m| &m.primitives).any(|p| p.colors.is_some())
}

/// The material maps `scene`'s look needs baked: base colour when a material has a base colour
/// texture or factor or a primitive has COLOR_0, metallic-roughness when a material has its texture
/// or factors other than the LOD material's defaults (metallic 0, roughness 0.5: the several
/// materials' factors must survive their merge into one), occlusion when one has its texture,
/// emissive when one has emission.
pub fn material_maps(scene: &lodbake_io::Scene) -> lodbake_bake::MapSet {
    let any = |has: fn(&lodbake_scene::Material) -> bool| scene.materials.iter().any(has);
    let colours = scene.meshes.iter().flat_map(|m| &m.primitives).any(|p| p.colors.is_some());
    lodbake_bake::MapSet {
        base_color: colours
            || any(|m| m.base_color_texture.is_some() || m.base_color_factor != lodbake_mesh::Vec4::ONE),
        metallic_roughness: any(|m| {
            m.metallic_roughness_texture.is_some() || m.metallic_factor != 0.0 || m.roughness_factor != 0.5
        }),
        occlusion: any(|m| m.occlusion_texture.is_some()),
        emissive: any(|m| m.emissive_texture.is_some() || m.emissive_factor != lodbake_mesh::Vec3::ZERO),
        ..lodbake_bake::MapSet::NONE
    }
}

/// How the commands read a scene: images kept encoded (they are written back as they came).
fn scene_options(limits: &LoadLimits) -> lodbake_io::SceneOptions {
    lodbake_io::SceneOptions { decode_images: false, limits: *limits }
}

/// Writes a whole asset, format by extension (checked beforehand with [`mesh_output_format`]).
pub fn save_scene(path: &Path, scene: &lodbake_io::Scene) -> Result<SaveReport, CliError> {
    lodbake_io::save_scene(path, scene).map_err(CliError::from)
}

/// Writes a mesh, format by extension (checked beforehand with [`mesh_output_format`]).
pub fn save(path: &Path, mesh: &Mesh) -> Result<SaveReport, CliError> {
    lodbake_io::save(path, mesh).map_err(CliError::from)
}

/// The format a mesh output will be written in, refused (bad input) before any work when lodbake
/// cannot write it: an unknown extension, `.gltf` (read only), or a path that is not a regular file.
pub fn mesh_output_format(path: &Path) -> Result<lodbake_io::Format, CliError> {
    let format = lodbake_io::Format::from_path(path).map_err(CliError::bad_input)?;
    lodbake_io::check_output_file(path)?;
    if format == lodbake_io::Format::Gltf {
        return Err(CliError::bad_input(format!(
            "{}: writing .gltf is not supported: use .glb",
            path.display()
        )));
    }
    Ok(format)
}

/// Refuses (bad input, before any work) an image output whose name does not end in `.png` (every image
/// lodbake writes is a PNG, and a `.jpg` name would hold PNG bytes) or that is not a regular file.
pub fn check_png_output(path: &Path) -> Result<(), CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(ext) if ext.eq_ignore_ascii_case("png") => Ok(lodbake_io::check_output_file(path)?),
        _ => Err(CliError::bad_input(format!(
            "{}: images are written as PNG: name the file .png",
            path.display()
        ))),
    }
}

/// Writes an image as PNG (the workspace's one encoder, [`lodbake_io::write_png`]).
pub fn write_png(path: &Path, image: &impl lodbake_io::PngImage) -> Result<(), CliError> {
    lodbake_io::write_png(path, image).map_err(CliError::from)
}

/// The PNG bytes of an image, to embed in a GLB and write beside it.
pub fn png_bytes(path: &Path, image: &impl lodbake_io::PngImage) -> Result<Vec<u8>, CliError> {
    lodbake_io::encode_png(path, image).map_err(CliError::from)
}

/// The folder `dir` as an all-or-nothing output set ([`OutputSet::new`]): what `demo`, `run` and `sweep`
/// write appears at once at [`OutputSet::commit`], or not at all. Refused (bad input) if `dir` holds
/// files lodbake did not write; fails at once if another run writes it.
pub fn output_folder(dir: &Path) -> Result<OutputSet, CliError> {
    Ok(OutputSet::new(dir)?)
}

/// The files that go beside `main_output` (a baked `.glb` and its maps, the views of a render) as one
/// output set ([`OutputSet::beside`]) keyed by its file name: none of them is replaced before all of them
/// are written.
pub fn output_files_beside(main_output: &Path) -> Result<OutputSet, CliError> {
    let folder = match main_output.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder,
        _ => Path::new("."),
    };
    let key = file_name(main_output)?;
    Ok(OutputSet::beside(folder, &key)?)
}

/// The file-name part of an output path, as a set's files are named.
pub fn file_name(path: &Path) -> Result<String, CliError> {
    path.file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .ok_or_else(|| CliError::bad_input(format!("{}: not a file name", path.display())))
}

/// Encodes `image` as PNG and stages it as the file `name` of `set`.
pub fn add_png(set: &mut OutputSet, name: &str, image: &impl lodbake_io::PngImage) -> Result<(), CliError> {
    let bytes = png_bytes(&set.staged_path(name), image)?;
    Ok(set.add(name, &bytes)?)
}

/// A GLB material named `name` with a normal map and, if baked, a height map and its range.
pub fn glb_material<'a>(
    name: &'a str,
    normal_png: Option<&'a [u8]>,
    height: Option<(&'a [u8], HeightRange)>,
) -> GlbMaterial<'a> {
    GlbMaterial {
        name,
        normal_png,
        height_png: height.map(|(png, _)| png),
        extras: height.map_or(serde_json::Value::Null, |(_, range)| range.to_extras()),
        ..GlbMaterial::default()
    }
}

// --- generate ----------------------------------------------------------------------------------------

/// A procedural mesh of about `triangles` triangles.
pub fn generate(kind: Generator, triangles: usize) -> Mesh {
    match kind {
        Generator::BumpySphere => lodbake_procedural::BumpySphere::default().mesh(triangles),
        Generator::ReliefPlane => lodbake_procedural::ReliefPlane::default().mesh(triangles),
    }
}

// --- simplify ----------------------------------------------------------------------------------------

fn simplify_error(e: lodbake_simplify::SimplifyError) -> CliError {
    CliError::bad_input(format!("simplify: {e}"))
}

/// Simplifies `high` to `target`; the fitting passes search `high_tracer` (the bake's BVH of `high`)
/// for closest points where the caller has it.
pub fn simplify(
    high: &Mesh,
    high_tracer: Option<&lodbake_bake::BakeTracer>,
    target: Target,
    options: &SimplifyOptions,
    extras: &lodbake_simplify::SimplifyExtras,
) -> Result<(Mesh, SimplifyReport), CliError> {
    match high_tracer {
        Some(tracer) => lodbake_simplify::simplify_with_surface(high, tracer, target, options, extras),
        None => lodbake_simplify::simplify_with(high, target, options, extras),
    }
    .map_err(simplify_error)
}

/// The remeshing proxy of `high` (see lodbake-proxy), built once and simplified to each of `targets`,
/// each level then fitted onto `high` over `fit_passes` passes ([`fit_proxy_level`]).
pub fn simplify_proxy(
    high: &Mesh,
    high_tracer: Option<&lodbake_bake::BakeTracer>,
    targets: &[Target],
    options: &SimplifyOptions,
    proxy: &lodbake_proxy::ProxyOptions,
    fit_passes: usize,
) -> Result<(Vec<(Mesh, SimplifyReport)>, lodbake_proxy::ProxyReport), CliError> {
    let bad = |e: lodbake_proxy::ProxyError| CliError::bad_input(format!("proxy: {e}"));
    let (surface, report) = lodbake_proxy::build_proxy(high, proxy).map_err(bad)?;
    let levels = targets
        .iter()
        .map(|&target| {
            let (mut low, mut simplified) =
                lodbake_proxy::simplify_proxy(&surface, target, options).map_err(bad)?;
            fit_proxy_level(high, high_tracer, &report, fit_passes, &mut low, &mut simplified);
            Ok((low, simplified))
        })
        .collect::<Result<_, CliError>>()?;
    Ok((levels, report))
}

/// A simplified proxy's vertices moved from the shell onto `high` ([`lodbake_proxy::fit_proxy_lod`],
/// through the bake's BVH where the caller has it), then its angle-weighted normals (the proxy has
/// none).
fn fit_proxy_level(
    high: &Mesh,
    high_tracer: Option<&lodbake_bake::BakeTracer>,
    proxy: &lodbake_proxy::ProxyReport,
    fit_passes: usize,
    low: &mut Mesh,
    report: &mut SimplifyReport,
) {
    let surface = high_tracer.map(|tracer| tracer as &dyn lodbake_mesh::ClosestPoints);
    lodbake_proxy::fit_proxy_lod(low, report, high, surface, proxy, fit_passes);
    low.compute_normals(lodbake_mesh::NormalWeighting::Angle);
}

/// A proxy resolution's LOD as [`simplify_level`] weighs it.
struct BuiltCandidate {
    low: Mesh,
    report: SimplifyReport,
    /// How its proxy was built.
    proxy: lodbake_proxy::ProxyReport,
    /// Its distance to the input, where it was measured.
    distance: Option<lodbake_proxy::MeasuredDistance>,
}

/// Proxy resolutions [`simplify_level`] tries, finest first: a coarser grid makes a simpler shell that
/// the simplifier can take lower before thin slabs pinch (the 2CylinderEngine's proxy reaches 622 of 500
/// triangles at 64, and pinches at 128). 48 is where the engine's and BrainStem's 500-triangle LODs
/// rank closest ([`lodbake_proxy::MeasuredDistance::rank`]; the engine 8.6% of the diagonal, RMS
/// 1.29%, against 9.0% and 1.29% at 32; BrainStem 3.3% and 0.59% against 3.0% and 0.69%, its feet
/// apart); 40, 56 and 96 were not closer on any of the three assemblies (96 stalls on two).
const PROXY_RESOLUTIONS: [u32; 4] = [128, 64, 48, 32];

/// Largest error, relative to the diagonal, the pipeline accepts from keeping the input's topology before
/// it tries the remeshing proxy: the measured Hausdorff distance (meshoptimizer's estimate over
/// [`MEASURED_CHOICE_MAX_TRIANGLES`]).
pub const KEEP_TOPOLOGY_MAX_ERROR_REL: f64 = 0.05;

/// Inputs up to this many triangles have the kept topology's Hausdorff distance measured for the choice,
/// and the proxy's when it is built: meshoptimizer's estimate does not see parts that collapsed away
/// (BrainStem at 500 triangles: estimate 4.0% of the diagonal, measured 28.8%, the proxy 7.6%).
/// Larger inputs are scans, one piece, where the estimate holds; measured, a proxy (when one is needed)
/// would be built at every one of [`PROXY_RESOLUTIONS`] over the whole input, and a caller without the
/// bake's tracer would build a closest-point index of the input for the measurements.
pub const MEASURED_CHOICE_MAX_TRIANGLES: usize = 2_000_000;

/// Samples per side of the choice's Hausdorff measurements: a tenth of `compare`'s default, enough to
/// tell candidates apart that differ by more than a few percent.
const CHOICE_SAMPLES_PER_SIDE: usize = 20_000;

/// A level as the pipeline simplifies it: the input's own topology welded by position
/// ([`new_atlas_extras`]), unless that stops more than 10% above `target_triangles` or is farther than
/// [`KEEP_TOPOLOGY_MAX_ERROR_REL`] (CAD assemblies, open shells, parts collapsed away: lodbake-proxy's
/// rule, [`lodbake_proxy::choose_lod`]); then the remeshing proxy, fitted onto the input
/// ([`fit_proxy_level`]), at the one of [`PROXY_RESOLUTIONS`] that reaches the target within 10%
/// closest to the input ([`lodbake_proxy::MeasuredDistance::rank`]; the finest that reaches it, over
/// [`MEASURED_CHOICE_MAX_TRIANGLES`]), else the one that came closest to the target, both
/// candidates' distances reported ([`lodbake_proxy::with_distances`]). Measured, a kept topology that
/// reached the target in one closed piece is still taken unless the proxy is closer by both the
/// largest and the RMS distance, the proxies built then listed with none chosen. Returns the mesh, its report,
/// the choice and, for a proxy, how it was built. `high_tracer`, the bake's BVH of `high` where the
/// caller has it, gives the fitting passes and the measurements their closest points on `high`
/// ([`lodbake_simplify::simplify_with_surface`]); without it each builds an index of its own.
pub fn simplify_level(
    high: &Mesh,
    high_tracer: Option<&lodbake_bake::BakeTracer>,
    target_triangles: usize,
) -> Result<(Mesh, SimplifyReport, lodbake_proxy::LodChoice, Option<lodbake_proxy::ProxyReport>), CliError> {
    let options = SimplifyOptions::default();
    let target = Target::Triangles(target_triangles);
    let (kept, kept_report) = simplify(high, high_tracer, target, &options, &new_atlas_extras())?;
    let measured = high.triangle_count() <= MEASURED_CHOICE_MAX_TRIANGLES;
    let distance = |low: &Mesh| -> Result<lodbake_proxy::MeasuredDistance, CliError> {
        let options = lodbake_metrics::GeometricErrorOptions {
            samples_per_side: CHOICE_SAMPLES_PER_SIDE,
            ..Default::default()
        };
        let error = geometric_error(high, high_tracer, low, &options)?;
        Ok(lodbake_proxy::MeasuredDistance { hausdorff_rel: error.hausdorff_rel, rms_rel: error.rms_rel })
    };
    let kept_distance = if measured { Some(distance(&kept)?) } else { None };
    let choice = lodbake_proxy::choose_lod(
        target_triangles,
        kept.triangle_count(),
        kept_distance.map_or(kept_report.error_rel as f64, |d| d.hausdorff_rel),
        KEEP_TOPOLOGY_MAX_ERROR_REL,
    );
    if choice.source == lodbake_proxy::LodSource::KeepTopology {
        let choice = lodbake_proxy::LodChoice {
            keep_topology_hausdorff_rel: kept_distance.map(|d| d.hausdorff_rel),
            keep_topology_rms_rel: kept_distance.map(|d| d.rms_rel),
            ..choice
        };
        return Ok((kept, kept_report, choice, None));
    }
    let limit = lodbake_proxy::target_limit(target_triangles);
    let reached = |candidate: &BuiltCandidate| candidate.low.triangle_count() <= limit;
    let candidate = |resolution: u32| -> Result<BuiltCandidate, CliError> {
        let proxy = lodbake_proxy::ProxyOptions { resolution, ..lodbake_proxy::ProxyOptions::default() };
        // Fitted only if it reached the target (or is the one taken, below): the fitting passes move
        // a proxy closer by far (BrainStem's 7.6% of the diagonal away -> 3.1%), so the distances
        // that choose are measured after them, but one that stalled is not chosen over one that
        // reached the target, and fitting its thousands of triangles would cost seconds.
        let (mut levels, proxy) = simplify_proxy(high, high_tracer, &[target], &options, &proxy, 0)?;
        let (mut low, mut report) = levels.remove(0);
        let reached = low.triangle_count() <= limit;
        if reached {
            fit_proxy_level(high, high_tracer, &proxy, PIPELINE_FIT_PASSES, &mut low, &mut report);
        }
        let distance = if measured && reached { Some(distance(&low)?) } else { None };
        Ok(BuiltCandidate { low, report, proxy, distance })
    };
    // Measured, every resolution is tried, on every core, and the closest wins: the locks around a
    // fine proxy's pinches can spend its triangles badly (BrainStem's 64-cell proxy, locked, stalls at
    // 810 triangles 18.6% of the diagonal away), so finer is not always closer. Unmeasured (a large
    // input), the finest that reaches the target is taken, and the coarser ones are not built.
    let mut candidates: Vec<BuiltCandidate> = if measured {
        let built: Vec<_> = PROXY_RESOLUTIONS.par_iter().map(|&resolution| candidate(resolution)).collect();
        // The first failure in the resolutions' order, whichever thread met it first.
        built.into_iter().collect::<Result<_, _>>()?
    } else {
        let mut tried = Vec::new();
        for resolution in PROXY_RESOLUTIONS {
            let next = candidate(resolution)?;
            let done = reached(&next);
            tried.push(next);
            if done {
                break;
            }
        }
        tried
    };
    // In the resolutions' order, the first of the best: the same choice on any number of threads.
    let rank = |c: &BuiltCandidate| c.distance.map_or(f64::NAN, |d| d.rank());
    let mut best = 0;
    for (k, next) in candidates.iter().enumerate().skip(1) {
        let taken = &candidates[best];
        let better = match (reached(next), reached(taken)) {
            (true, true) => rank(next) < rank(taken),
            (true, false) => true,
            (false, true) => false,
            (false, false) => next.low.triangle_count() < taken.low.triangle_count(),
        };
        if better {
            best = k;
        }
    }
    let mut tried: Vec<lodbake_proxy::ProxyCandidate> = candidates
        .iter()
        .enumerate()
        .map(|(k, candidate)| lodbake_proxy::ProxyCandidate {
            resolution: candidate.proxy.resolution,
            triangles: candidate.low.triangle_count(),
            target_reached: reached(candidate),
            hausdorff_rel: candidate.distance.map(|d| d.hausdorff_rel),
            rms_rel: candidate.distance.map(|d| d.rms_rel),
            chosen: k == best,
        })
        .collect();
    let BuiltCandidate { mut low, mut report, proxy, distance: proxy_distance } =
        candidates.swap_remove(best);
    if low.triangle_count() > limit {
        fit_proxy_level(high, high_tracer, &proxy, PIPELINE_FIT_PASSES, &mut low, &mut report);
    }
    let Some(kept_distance) = kept_distance else {
        let choice = lodbake_proxy::LodChoice { proxy_candidates: tried, ..choice };
        return Ok((low, report, choice, Some(proxy)));
    };
    // The one taken unreached was fitted just now, and is measured now.
    let proxy_distance = match proxy_distance {
        Some(d) => d,
        None => distance(&low)?,
    };
    (tried[best].hausdorff_rel, tried[best].rms_rel) =
        (Some(proxy_distance.hausdorff_rel), Some(proxy_distance.rms_rel));
    let kept_topology = kept.topology();
    let kept_measure = lodbake_proxy::KeptMeasure {
        distance: kept_distance,
        target_reached: kept.triangle_count() <= limit,
        closed_single_piece: kept_topology.is_closed_manifold() && kept_topology.connected_components == 1,
    };
    let choice = lodbake_proxy::with_distances(choice, kept_measure, proxy_distance);
    if choice.source == lodbake_proxy::LodSource::KeepTopology {
        tried[best].chosen = false;
        let choice = lodbake_proxy::LodChoice { proxy_candidates: tried, ..choice };
        return Ok((kept, kept_report, choice, None));
    }
    Ok((low, report, lodbake_proxy::LodChoice { proxy_candidates: tried, ..choice }, Some(proxy)))
}

/// Surface-fitting passes the pipeline runs after meshoptimizer. At 500 triangles, with them, the RMS
/// distance (MeshLab's Hausdorff filter, % of the diagonal) is below MeshLab's quadric decimation on
/// the 4M bumpy sphere (0.151 against 0.201) and on each shared scan (nefertiti 0.111 / 0.161,
/// armadillo 0.241 / 0.448, spot 0.126 / 0.264, fandisk 0.015 / 0.022, rocker-arm 0.131 / 0.193), and
/// so is the largest distance (`benches/peers/meshlab_simplify.py`, the table in the README).
pub const PIPELINE_FIT_PASSES: usize = 3;

/// How the pipeline simplifies a level that gets a new atlas and baked maps: welded by position, so
/// that the input's UV and normal seams do not hold the simplifier back (what they carried is baked),
/// then fitted to the input's surface ([`PIPELINE_FIT_PASSES`]).
pub fn new_atlas_extras() -> lodbake_simplify::SimplifyExtras {
    lodbake_simplify::SimplifyExtras {
        geometry_only: true,
        fit_passes: PIPELINE_FIT_PASSES,
        ..lodbake_simplify::SimplifyExtras::default()
    }
}

/// Simplifies one part of an asset (a primitive) to `target`, telling the input vertex of each output
/// vertex, with the vertices whose `seam_keys` differ kept apart
/// ([`lodbake_simplify::simplify_traced`]). A part the target would leave with no triangle (a
/// 12-triangle box asked for 3: its last collapses leave zero-area slivers) gets the smallest count
/// that leaves some, doubling from 4 (the least a closed piece needs), with a warning: one small piece
/// must not stop the rest of the asset.
pub fn simplify_part(
    part: &Mesh,
    seam_keys: Option<&[u32]>,
    target: Target,
    options: &SimplifyOptions,
    extras: &lodbake_simplify::SimplifyExtras,
) -> Result<lodbake_simplify::Traced, CliError> {
    let run = |target| lodbake_simplify::simplify_traced(part, seam_keys, target, options, extras);
    let mut result = run(target);
    let mut fallback = match target {
        Target::Triangles(n) => n.max(2) * 2,
        _ => 4,
    };
    while let Err(lodbake_simplify::SimplifyError::NothingLeft(why)) = &result {
        // At the input's own count the part passes through unchanged, so this ends.
        let count = fallback.min(part.triangle_count());
        let warning = format!("{why}: simplified to {count} triangles instead");
        result = run(Target::Triangles(count)).map(|mut traced| {
            traced.report.target = target;
            traced.report.warnings.push(warning);
            traced
        });
        fallback *= 2;
    }
    result.map_err(simplify_error)
}

/// An LOD chain, each level from the previous one.
pub fn simplify_lod_chain(
    high: &Mesh,
    targets: &[Target],
    options: &SimplifyOptions,
    extras: &lodbake_simplify::SimplifyExtras,
) -> Result<Vec<(Mesh, SimplifyReport)>, CliError> {
    lodbake_simplify::simplify_lod_chain_with(high, targets, options, extras).map_err(simplify_error)
}

// --- uv ----------------------------------------------------------------------------------------------

/// The atlas the pipeline lays out for a `map_size`^2 map: fresh UVs (the simplifier's output has no
/// usable ones) and 8 texels of padding at 2048, never under 2 (the bake's dilation and bilinear
/// filtering need a gap).
pub fn atlas_options_for_map(map_size: u32) -> lodbake_uv::AtlasOptions {
    lodbake_uv::AtlasOptions {
        resolution: map_size,
        padding_texels: (map_size / 256).clamp(2, 8),
        force: true,
        ..lodbake_uv::AtlasOptions::default()
    }
}

/// Builds a UV atlas. Every atlas error is about the mesh or the options.
pub fn atlas(
    low: &Mesh,
    options: &lodbake_uv::AtlasOptions,
) -> Result<(Mesh, lodbake_uv::AtlasReport), CliError> {
    lodbake_uv::build_atlas(low, options).map_err(|e| CliError::bad_input(format!("atlas: {e}")))
}

// --- tangents ----------------------------------------------------------------------------------------

/// Tangent frames with `mode`; the pipeline uses MikkTSpace, what glTF viewers decode normal maps with.
pub fn tangents(
    mesh: &Mesh,
    mode: lodbake_tangent::TangentMode,
) -> Result<(Mesh, lodbake_tangent::TangentReport), CliError> {
    let mut mesh = mesh.clone();
    let report = lodbake_tangent::generate_tangents(&mut mesh, mode).map_err(|e| match e {
        lodbake_tangent::TangentError::MissingUvs => {
            CliError::bad_input(format!("tangents: {e} (with `lodbake uv`)"))
        }
        lodbake_tangent::TangentError::Mesh(_) => CliError::bad_input(format!("tangents: {e}")),
        lodbake_tangent::TangentError::MikkTSpace(_) => CliError::internal(format!("tangents: {e}")),
    })?;
    Ok((mesh, report))
}

// --- bake --------------------------------------------------------------------------------------------

/// What [`bake`] calls the two meshes in its errors (file names, or the input and a level).
pub struct BakeNames<'a> {
    pub high: &'a str,
    pub low: &'a str,
}

/// Bakes `high` (with its material, for the material maps and its own normal maps) onto `low` (which
/// has UVs and tangents), through `tracer` when `high`'s BVH was built before ([`tracer`]). A bake error
/// is bad input (an option out of range, a mesh the bake cannot use, named through `names`) but for a
/// map the memory cannot hold.
pub fn bake(
    high: &Mesh,
    tracer: Option<&lodbake_bake::BakeTracer>,
    material: Option<&dyn lodbake_bake::HighMaterial>,
    low: &Mesh,
    options: &BakeOptions,
    progress: &dyn lodbake_bake::Progress,
    names: &BakeNames,
) -> Result<lodbake_bake::BakeOutput, CliError> {
    match tracer {
        Some(tracer) => lodbake_bake::bake_maps_traced(tracer, high, material, low, options, progress),
        None => lodbake_bake::bake_maps_with_material(high, material, low, options, progress),
    }
    .map_err(|e| bake_error(e, names))
}

/// `high`'s BVH, built once for every bake of it and for its traced renders; a mesh the bake cannot use
/// is bad input named `name`.
pub fn tracer<'a>(high: &'a Mesh, name: &str) -> Result<lodbake_bake::BakeTracer<'a>, CliError> {
    lodbake_bake::BakeTracer::build(high).map_err(|e| bake_error(e, &BakeNames { high: name, low: name }))
}

fn bake_error(e: BakeError, names: &BakeNames) -> CliError {
    let name = match &e {
        BakeError::BadOption(_) => return CliError::bad_input(format!("bake: {e}")),
        BakeError::OutOfMemory { .. } => return CliError::internal(format!("bake: {e}")),
        BakeError::InvalidMesh { mesh: Which::High, .. } => names.high,
        BakeError::InvalidMesh { mesh: Which::Low, .. }
        | BakeError::MissingAttribute { .. }
        | BakeError::NoUvArea(_) => names.low,
    };
    CliError::bad_input(format!("{name}: bake: {e}"))
}

// --- render ------------------------------------------------------------------------------------------

/// The camera of every view of a plan, framed on the ORIGINAL mesh's bounds so all renders of a view
/// align.
pub fn views(bounds: Aabb, plan: &RenderPlan) -> Vec<lodbake_render::View> {
    plan.azimuths_deg.iter().map(|&a| lodbake_render::View::orbit(bounds, a, plan.elevation_deg)).collect()
}

/// Triangles from which [`Renderer::render_original`] casts rays instead of rasterising on a software
/// renderer. lavapipe draws the 4 views of the 4M-triangle demo original in 7 s, rays through the BVH
/// that the bake builds anyway in 1.5 s, within FLIP 0.002 of the raster; at 400k triangles they agree
/// as closely, but below that, with a few triangles to a pixel, the raster's sub-sample snapping shows
/// (a mean difference of half a level at 20k) while lavapipe is fast there anyway.
pub const TRACE_FROM_TRIANGLES: usize = 1_000_000;

/// The renderer's defaults (light, MSAA, Phong) from `view`, `size`^2 pixels.
fn view_options(view: &lodbake_render::View, size: u32) -> lodbake_render::RenderOptions {
    lodbake_render::RenderOptions { width: size, height: size, ..lodbake_render::RenderOptions::new(*view) }
}

/// The GPU (or lavapipe) renderer, opened once per run.
pub struct Renderer(lodbake_render::Renderer);

/// What is on the GPU, rendered from as many views as needed: a mesh with its material and one of the
/// seed's shading modes, or a whole glTF asset with its materials (PBR).
pub enum Uploaded {
    Mesh {
        mesh: lodbake_render::GpuMesh,
        material: lodbake_render::GpuMaterial,
        shading: lodbake_render::Shading,
    },
    Scene(lodbake_render::GpuScene),
}

impl Uploaded {
    /// Triangles drawn (a scene's instances counted).
    pub fn triangle_count(&self) -> usize {
        match self {
            Uploaded::Mesh { mesh, .. } => mesh.triangle_count,
            Uploaded::Scene(scene) => scene.triangle_count,
        }
    }

    /// Whether the mesh came without normals and some were computed for the render (a scene's primitives
    /// without normals are drawn flat, as glTF says).
    pub fn normals_computed(&self) -> bool {
        matches!(self, Uploaded::Mesh { mesh, .. } if mesh.normals_computed)
    }

    pub fn shading(&self) -> lodbake_render::Shading {
        match self {
            Uploaded::Mesh { shading, .. } => *shading,
            Uploaded::Scene(_) => lodbake_render::Shading::Pbr,
        }
    }

    /// The world-space box of a scene (a mesh's is its own: see [`Mesh::bounds`]).
    pub fn scene_bounds(&self) -> Option<Aabb> {
        match self {
            Uploaded::Mesh { .. } => None,
            Uploaded::Scene(scene) => Some(scene.bounds),
        }
    }
}

/// The input's problems (a missing map or attribute, a size out of range) are bad input; the rest is
/// the machine's.
fn render_error(e: lodbake_render::RenderError) -> CliError {
    match e {
        lodbake_render::RenderError::BadInput(_) => CliError::bad_input(format!("render: {e}")),
        _ => CliError::internal(format!("render: {e}")),
    }
}

impl Renderer {
    pub fn new() -> Result<Renderer, CliError> {
        lodbake_render::Renderer::new().map(Renderer).map_err(render_error)
    }

    /// The adapter's name ("llvmpipe (LLVM 19.1.7, 256 bits)").
    pub fn adapter_name(&self) -> String {
        self.0.adapter_name()
    }

    /// Uploads `mesh` with `material`, to be drawn with `shading`.
    pub fn upload_with(
        &self,
        mesh: &Mesh,
        material: &lodbake_render::Material,
        shading: lodbake_render::Shading,
    ) -> Result<Uploaded, CliError> {
        Ok(Uploaded::Mesh {
            mesh: self.0.upload_mesh(mesh).map_err(render_error)?,
            material: self.0.upload_material(material).map_err(render_error)?,
            shading,
        })
    }

    /// Uploads scene `index` of `scene` (`None`: the default one; images decoded) with its materials.
    pub fn upload_scene(
        &self,
        scene: &lodbake_io::Scene,
        index: Option<usize>,
    ) -> Result<Uploaded, CliError> {
        self.0.upload_scene(scene, index).map(Uploaded::Scene).map_err(render_error)
    }

    /// Uploads `mesh`, to be Phong-shaded with its vertex normals or, given a tangent-space normal map,
    /// shaded with that (the pipeline's two renders of a level).
    pub fn upload(&self, mesh: &Mesh, normal_map: Option<&DynamicImage>) -> Result<Uploaded, CliError> {
        let material = lodbake_render::Material { normal_map, ..Default::default() };
        let shading = if normal_map.is_some() {
            lodbake_render::Shading::NormalMap
        } else {
            lodbake_render::Shading::Phong
        };
        self.upload_with(mesh, &material, shading)
    }

    /// `scene` as `options` say, with `options.shading` replaced by the scene's.
    pub fn render_with(
        &self,
        scene: &Uploaded,
        options: &lodbake_render::RenderOptions,
    ) -> Result<image::RgbaImage, CliError> {
        let options = lodbake_render::RenderOptions { shading: scene.shading(), ..*options };
        match scene {
            Uploaded::Mesh { mesh, material, .. } => self.0.render(mesh, material, &options),
            Uploaded::Scene(gpu) => self.0.render_uploaded_scene(gpu, &options),
        }
        .map_err(render_error)
    }

    /// `scene` from `view`, `size`^2 pixels, with the renderer's default light and MSAA.
    pub fn render(
        &self,
        scene: &Uploaded,
        view: &lodbake_render::View,
        size: u32,
    ) -> Result<image::RgbaImage, CliError> {
        self.render_with(scene, &view_options(view, size))
    }

    /// The Phong views of a plain (untextured) original `high`, as [`Renderer::render_views`] draws
    /// them: on a software rasteriser and from [`TRACE_FROM_TRIANGLES`] triangles up cast as rays through
    /// `tracer`, `high`'s BVH ([`lodbake_render::trace_phong`]), else rasterised.
    pub fn render_original(
        &self,
        high: &Mesh,
        tracer: &lodbake_bake::BakeTracer,
        views: &[lodbake_render::View],
        size: u32,
    ) -> Result<Vec<image::RgbaImage>, CliError> {
        if !self.0.is_software() || high.triangle_count() < TRACE_FROM_TRIANGLES {
            return self.render_views(&self.upload(high, None)?, views, size);
        }
        let srgb = self.0.srgb_arithmetic();
        views
            .iter()
            .map(|view| {
                lodbake_render::trace_phong(tracer, &view_options(view, size), srgb).map_err(render_error)
            })
            .collect()
    }

    /// [`Renderer::render`] of one uploaded scene from every view.
    pub fn render_views(
        &self,
        scene: &Uploaded,
        views: &[lodbake_render::View],
        size: u32,
    ) -> Result<Vec<image::RgbaImage>, CliError> {
        views.iter().map(|v| self.render(scene, v, size)).collect()
    }
}

/// The three panels side by side, labelled with their triangle counts.
pub fn three_panel_figure(
    original: (&image::RgbaImage, usize),
    simplified: &image::RgbaImage,
    mapped: &image::RgbaImage,
    simplified_triangles: usize,
) -> image::RgbaImage {
    lodbake_render::three_panel_figure(
        (original.0.clone(), original.1),
        simplified.clone(),
        mapped.clone(),
        simplified_triangles,
    )
}

// --- metrics -----------------------------------------------------------------------------------------

/// FLIP, SSIM and PSNR of `test` against `reference`. Renders that cannot be compared (sizes differ,
/// nothing in the foreground) are bad input.
pub fn compare(
    reference: &image::RgbaImage,
    test: &image::RgbaImage,
    options: &lodbake_metrics::ImageMetricsOptions,
) -> Result<lodbake_metrics::ImageComparison, CliError> {
    lodbake_metrics::compare_images(reference, test, options)
        .map_err(|e| CliError::bad_input(format!("compare: {e}")))
}

/// The Metro-style geometric error between two meshes; meshes without a surface are bad input. With
/// the reference's tracer (the bake's BVH), its closest points are searched there instead of in an
/// index built for them (same figures).
pub fn geometric_error(
    reference: &Mesh,
    reference_tracer: Option<&lodbake_bake::BakeTracer>,
    test: &Mesh,
    options: &lodbake_metrics::GeometricErrorOptions,
) -> Result<lodbake_metrics::GeometricError, CliError> {
    match reference_tracer {
        Some(tracer) => lodbake_metrics::geometric_error_in_tree(reference, tracer, test, options),
        None => lodbake_metrics::geometric_error(reference, test, options),
    }
    .map_err(|e| CliError::bad_input(format!("geometric error: {e}")))
}

// --- reports -----------------------------------------------------------------------------------------

/// A stage report's clock readings, by the report's type: the fields that differ from one run to the
/// next and that a reproducible report.json leaves out. A stage whose report gains a timing field adds
/// it here (the test below fails until it does).
pub trait ClockReadings: serde::Serialize {
    /// The report's fields that hold wall-clock times or rates.
    fn clock_fields() -> Vec<String>;

    /// The report as JSON, with its clock readings unless `timings` is false.
    fn to_json(&self, timings: bool) -> serde_json::Value {
        // The stage reports are plain structs of numbers and strings: serialising them cannot fail.
        let mut value = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let (false, Some(map)) = (timings, value.as_object_mut()) {
            for field in Self::clock_fields() {
                map.remove(&field);
            }
        }
        value
    }
}

impl ClockReadings for SimplifyReport {
    fn clock_fields() -> Vec<String> {
        vec!["seconds".into(), "meshopt_seconds".into(), "partition_seconds".into(), "fit_seconds".into()]
    }
}

impl ClockReadings for lodbake_proxy::ProxyReport {
    fn clock_fields() -> Vec<String> {
        vec!["distance_seconds".into(), "extract_seconds".into(), "seconds".into()]
    }
}

impl ClockReadings for lodbake_uv::AtlasReport {
    fn clock_fields() -> Vec<String> {
        vec!["seconds".into()]
    }
}

impl ClockReadings for lodbake_tangent::TangentReport {
    fn clock_fields() -> Vec<String> {
        vec!["seconds".into()]
    }
}

impl ClockReadings for lodbake_bake::BakeReport {
    fn clock_fields() -> Vec<String> {
        // Exactly the fields of the bake's own timing record.
        match serde_json::to_value(lodbake_bake::BakeTimings::default()) {
            Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }
}

impl ClockReadings for LoadReport {
    fn clock_fields() -> Vec<String> {
        Vec::new()
    }
}

impl ClockReadings for lodbake_metrics::GeometricError {
    fn clock_fields() -> Vec<String> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every key at any depth of `value`.
    fn keys(value: &serde_json::Value, out: &mut Vec<String>) {
        match value {
            serde_json::Value::Object(map) => {
                for (k, v) in map {
                    out.push(k.clone());
                    keys(v, out);
                }
            }
            serde_json::Value::Array(items) => items.iter().for_each(|v| keys(v, out)),
            _ => {}
        }
    }

    /// Runs every stage on a small mesh and checks each report's clock fields: all present with timings,
    /// all gone without, and nothing else in the report that looks like a clock reading.
    #[test]
    fn each_stage_report_names_exactly_its_clock_readings() {
        fn check<R: ClockReadings>(stage: &str, report: &R) {
            let with = report.to_json(true);
            let without = report.to_json(false);
            let fields = R::clock_fields();
            for field in &fields {
                assert!(with.get(field).is_some(), "{stage}: no field `{field}` in {with}");
                assert!(without.get(field).is_none(), "{stage}: `{field}` left in");
            }
            let mut left = Vec::new();
            keys(&without, &mut left);
            assert!(!left.iter().any(|k| k.contains("second")), "{stage}: an unlisted timing in {left:?}");
            let (mut a, mut b) = (Vec::new(), Vec::new());
            keys(&with, &mut a);
            keys(&without, &mut b);
            assert_eq!(a.len(), b.len() + fields.len(), "{stage}: only the clock fields go");
        }
        let high = generate(Generator::BumpySphere, 2000);
        let (low, simplified) =
            simplify(&high, None, Target::Triangles(100), &SimplifyOptions::default(), &new_atlas_extras())
                .unwrap();
        check("simplify", &simplified);
        let (low, atlas_report) = atlas(&low, &atlas_options_for_map(256)).unwrap();
        check("atlas", &atlas_report);
        let (low, tangent_report) = tangents(&low, lodbake_tangent::TangentMode::MikkTSpace).unwrap();
        check("tangents", &tangent_report);
        let options = BakeOptions { size: 64, samples: 1, ..BakeOptions::default() };
        let names = BakeNames { high: "high", low: "low" };
        let baked = bake(&high, None, None, &low, &options, &lodbake_bake::NoProgress, &names).unwrap();
        check("bake", &baked.report);
        let options = lodbake_metrics::GeometricErrorOptions { samples_per_side: 100, ..Default::default() };
        check("geometric error", &geometric_error(&high, None, &low, &options).unwrap());
    }

    #[test]
    fn a_bake_error_names_the_mesh_at_fault() {
        let high = generate(Generator::BumpySphere, 200);
        let names = BakeNames { high: "high.ply", low: "low.glb" };
        let e = bake(&high, None, None, &high, &BakeOptions::default(), &lodbake_bake::NoProgress, &names)
            .unwrap_err();
        assert!(e.message.starts_with("low.glb: bake: low mesh has no"), "{}", e.message);
        assert_eq!(e.exit_code(), crate::cli::EXIT_BAD_INPUT);
        let options = BakeOptions { samples: 0, ..BakeOptions::default() };
        let e = bake(&high, None, None, &high, &options, &lodbake_bake::NoProgress, &names).unwrap_err();
        assert!(e.message.starts_with("bake: samples must be"), "{}", e.message);
    }
}
