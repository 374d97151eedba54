//! The stages run over a whole asset, primitive by primitive: what `simplify` and `tangents` do to a
//! glTF file so that everything they do not change (materials, textures, the node hierarchy, skins,
//! animations, cameras, COLOR_0, TEXCOORD_1, JOINTS_0/WEIGHTS_0) comes out as it went in. Each mesh
//! is processed once however many nodes place it, so instancing is kept; per-vertex data the stage
//! crates do not see follows the vertex it belonged to ([`Primitive::gather_extra_attributes`]).
//! What cannot be carried is a line in the command's `dropped` list: a warning on stderr, or with
//! `--strict` an error before anything is written ([`check_dropped`]).

use crate::cli::{self, CliError};
use crate::stages;
use lodbake_io::Format;
use lodbake_scene::{AnimationPath, Primitive, Scene};
use lodbake_simplify::{NormalMode, SimplifyExtras, SimplifyOptions, SimplifyReport, Target, Traced};
use lodbake_tangent::{TangentMode, TangentReport};
use rayon::prelude::*;
use std::path::Path;

/// Whether a command writing `output_format` works on the whole asset: a `.glb` holds all of it, from
/// any input (a glTF's lists, an OBJ's `usemtl` materials and primitives, OBJ and PLY vertex colours).
/// OBJ and PLY outputs hold one mesh, and the commands work on the merged mesh for them.
pub fn whole_scene(output_format: Format) -> bool {
    output_format == Format::Glb
}

/// Says each line of `dropped` (what `input` lost on the way) as one warning on stderr; with `strict`,
/// refuses the run instead (bad input, exit 2), naming the first loss and counting the others.
pub fn check_dropped(input: &Path, dropped: &[String], strict: bool) -> Result<(), CliError> {
    if let (true, Some(first)) = (strict, dropped.first()) {
        let more = match dropped.len() - 1 {
            0 => String::new(),
            n => format!(" (and {n} more)"),
        };
        return Err(CliError::bad_input(format!(
            "{}: --strict: cannot carry {first}{more}",
            input.display()
        )));
    }
    for line in dropped {
        cli::say(&format!("lodbake: warning: {}: cannot carry {line}", input.display()));
    }
    Ok(())
}

/// Refuses (bad input) an asset the stages cannot work on, as the merged-mesh loader would: no
/// triangle primitive at all, or a primitive that does not validate (non-finite values, no usable
/// triangle).
pub fn check_primitives(input: &Path, scene: &Scene) -> Result<(), CliError> {
    let bad = |problem: String| CliError::bad_input(format!("{}: {problem}", input.display()));
    if scene.primitive_count() == 0 {
        return Err(bad(
            "no triangle primitive (points and lines are not simplified or given tangents)".into()
        ));
    }
    for at in primitive_indices(scene) {
        primitive(scene, at).mesh.validate().map_err(|e| bad(format!("{at}: {e}")))?;
    }
    Ok(())
}

/// Where a primitive is: `meshes[mesh].primitives[primitive]`.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PrimitiveIndex {
    pub mesh: usize,
    pub primitive: usize,
}

impl std::fmt::Display for PrimitiveIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "mesh {} primitive {}", self.mesh, self.primitive)
    }
}

/// Every primitive of `scene`, mesh by mesh.
fn primitive_indices(scene: &Scene) -> Vec<PrimitiveIndex> {
    (scene.meshes.iter().enumerate())
        .flat_map(|(mesh, m)| {
            (0..m.primitives.len()).map(move |primitive| PrimitiveIndex { mesh, primitive })
        })
        .collect()
}

fn primitive(scene: &Scene, at: PrimitiveIndex) -> &Primitive {
    &scene.meshes[at.mesh].primitives[at.primitive]
}

// --- simplify ----------------------------------------------------------------------------------------

/// What [`simplify_scene_lods`] made.
pub struct SimplifiedScene {
    /// The asset with level 0's meshes and, with several levels, their `MSFT_lod` chains.
    pub scene: Scene,
    /// Each level's primitive reports.
    pub levels: Vec<Vec<SimplifiedPrimitive>>,
    /// What could not be carried, one line each.
    pub dropped: Vec<String>,
}

/// An LOD chain of `scene` in glTF's convention (`MSFT_lod`): level 0 simplified to `targets[0]`
/// replaces the meshes, and each node placing a mesh lists the nodes of the lower levels, each level
/// simplified from the previous one (a ratio or a count is of the triangles the input draws,
/// instances counted, and is shared over the primitives by error, [`shares_by_error`]; an error bound
/// applies to each step, so errors add up). A mesh placed by
/// several nodes has one mesh per level, placed by each node's level node. Screen coverage: level `i`
/// is shown down to 2^-(i+1) of the screen height. The primitives of mesh `joint` (the merged mesh of
/// `--merge`) are simplified together ([`simplify_scene`]).
pub fn simplify_scene_lods(
    scene: &Scene,
    targets: &[Target],
    options: &SimplifyOptions,
    joint: Option<usize>,
) -> Result<SimplifiedScene, CliError> {
    let triangles = primitive_triangles(scene);
    let placements = scene.mesh_placements(None).map_err(CliError::internal)?;
    let placed_input = placed_triangles(scene, &placements);
    let mut levels: Vec<Scene> = Vec::with_capacity(targets.len());
    let mut reports = Vec::with_capacity(targets.len());
    let mut dropped = Vec::new();
    for target in targets {
        let mut level = levels.last().unwrap_or(scene).clone();
        let budget = match *target {
            Target::Triangles(n) => Some(n),
            Target::Ratio(r) => Some(((r * placed_input as f64).floor() as usize).max(1)),
            Target::MaxError { .. } => None,
        };
        let balanced = match budget {
            Some(budget) if budget < placed_triangles(&level, &placements) => {
                shares_by_error(&level, &placements, budget, options, joint)?
            }
            _ => None,
        };
        let shares = match (balanced, budget) {
            (Some(shares), _) => shares,
            (None, Some(budget)) => shares_in_proportion(&level, &placements, budget),
            (None, None) => target.shares(&triangles),
        };
        let (mut primitives, lost) = simplify_scene(&mut level, &shares, options, joint)?;
        for p in &mut primitives {
            p.instances = placements[p.at.mesh].nodes.max(1);
        }
        levels.push(level);
        reports.push(primitives);
        dropped.extend(lost);
    }
    if levels.is_empty() {
        return Err(CliError::bad_input("simplify: no LOD level asked for"));
    }
    let lower = levels.split_off(1);
    let mut chain = levels.remove(0);
    if lower.is_empty() {
        return Ok(SimplifiedScene { scene: chain, levels: reports, dropped });
    }
    let base_meshes = chain.meshes.len();
    let coverage: Vec<f32> = (0..=lower.len()).map(|i| 0.5f32.powi(i as i32 + 1)).collect();
    let placed: Vec<(usize, usize)> =
        (chain.nodes.iter().enumerate()).filter_map(|(n, node)| Some((n, node.mesh?))).collect();
    // The level meshes of each mesh, from its first node; later nodes placing it share them.
    let mut level_meshes: Vec<Option<Vec<usize>>> = vec![None; base_meshes];
    for (node, mesh) in placed {
        if chain.nodes[node].lod.is_some() {
            dropped.push(format!("the MSFT_lod chain of node {node} (replaced by the new levels)"));
        }
        let meshes = (lower.iter().enumerate())
            .map(|(i, level)| {
                let mut lod = level.meshes[mesh].clone();
                lod.name = Some(format!("{}_LOD{}", lod.name.as_deref().unwrap_or("mesh"), i + 1));
                lod
            })
            .collect();
        let ids = chain.add_lod_chain(node, meshes, coverage.clone()).map_err(CliError::internal)?;
        let shared = level_meshes[mesh]
            .get_or_insert_with(|| ids.iter().filter_map(|&id| chain.nodes[id].mesh).collect());
        for (&id, &m) in ids.iter().zip(shared.iter()) {
            chain.nodes[id].mesh = Some(m);
        }
    }
    // The copies made for the later instances are placed by no node: drop them, renumbering the rest.
    let keep: Vec<bool> = (chain.placed_meshes().into_iter().enumerate())
        .map(|(m, placed)| placed || m < base_meshes)
        .collect();
    chain.retain_meshes(&keep);
    Ok(SimplifiedScene { scene: chain, levels: reports, dropped })
}

/// One primitive's simplification.
#[derive(serde::Serialize)]
pub struct SimplifiedPrimitive {
    #[serde(flatten)]
    pub at: PrimitiveIndex,
    /// The other primitives of the same mesh simplified together with this one (`--merge`), as they
    /// were numbered before: `simplify` is of them all.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub with: Vec<usize>,
    pub simplify: SimplifyReport,
    /// Nodes placing the primitive's mesh (at least 1): what each of its triangles counts for in the
    /// level's totals ([`simplify_totals`]) and in a count target.
    pub instances: usize,
    /// MikkTSpace tangents recomputed on the result, for a primitive that had TANGENT (the simplifier
    /// cannot carry them: they follow the surface it changes).
    pub tangents: Option<TangentReport>,
}

/// The triangles of every primitive of `scene`, mesh by mesh: what [`Target::shares`] shares a target
/// over.
pub fn primitive_triangles(scene: &Scene) -> Vec<usize> {
    primitive_indices(scene).into_iter().map(|a| primitive(scene, a).mesh.triangle_count()).collect()
}

/// The triangles `scene` draws: each mesh's times the nodes placing it (`placements`, from
/// [`Scene::mesh_placements`]; the meshes are those of the input, which simplification keeps); a
/// mesh no node places counts once.
fn placed_triangles(scene: &Scene, placements: &[lodbake_scene::Placement]) -> usize {
    (scene.meshes.iter().zip(placements))
        .map(|(m, p)| p.nodes.max(1) * m.primitives.iter().map(|p| p.mesh.triangle_count()).sum::<usize>())
        .sum()
}

/// A set of primitives simplified in one run, as the probes of [`shares_by_error`] see it: one
/// primitive (the indices are into [`primitive_indices`]), or one batch of the joint mesh.
struct ProbeRun<'a> {
    members: Vec<usize>,
    mesh: std::borrow::Cow<'a, lodbake_scene::Mesh>,
    seam_keys: Option<Vec<u32>>,
    options: SimplifyOptions,
    placement: lodbake_scene::Placement,
    /// Probed with the normals recomputed and split at creases, as [`simplify_part_reaching`] retries
    /// a primitive whose carried normals stop it.
    recomputed: bool,
}

impl ProbeRun<'_> {
    /// The triangles this run keeps within `world_error` (world units).
    fn triangles_within(&self, world_error: f32) -> Result<usize, CliError> {
        let value = world_error / self.placement.max_scale.max(f32::MIN_POSITIVE);
        let target = Target::MaxError { value, absolute: true };
        let (options, extras) = match self.recomputed {
            true => recomputed_with_creases(&self.options),
            false => (self.options.clone(), SimplifyExtras::default()),
        };
        let traced = stages::simplify_part(&self.mesh, self.seam_keys.as_deref(), target, &options, &extras)?;
        Ok(traced.report.output_triangles)
    }
}

/// Bisection steps of [`shares_by_error`] at most, over an error range of 10^7: each halves its
/// logarithm, so 24 leave it within 0.0001% of the error the budget needs.
const ERROR_SEARCH_STEPS: usize = 24;

/// The largest asset (triangles of its meshes) whose count is shared by error: the search simplifies
/// the asset up to 25 times, about 0.4 s for the 75,730-triangle engine on this 2-core machine, so a
/// multi-million-triangle asset would wait minutes; above this it is shared in proportion.
const BALANCED_TRIANGLES_MAX: usize = 2_000_000;

/// The largest common error, relative to the diagonal of the largest part (world units), at which [`shares_by_error`] keeps the
/// carried normals of primitives that they stop: beyond it the rest of the asset would pay more in
/// shape than those primitives gain in shading. 1%: the gltfpack benchmark's truck at 0.42 of its
/// triangles needs 0.7% and keeps its window frame's normals (FLIP 0.75x gltfpack's; 1.06x with them
/// recomputed); at 0.25 it needs 13%.
const CARRIED_NORMALS_MAX_ERROR_REL: f32 = 0.01;

/// Count targets for every primitive of `scene` (in [`primitive_indices`] order) that together draw
/// at most `budget` triangles, and at least 98% of it, with the same error everywhere in world units:
/// the triangles go where the asset needs them, as one mesh's own simplification spends them, not
/// in proportion to each primitive's size (a window frame of few, large triangles keeps them; a
/// densely tessellated wheel gives them up). A triangle of a mesh placed by n nodes costs n, and a
/// mesh's error in world units is its error in object units times its placements' largest scale.
///
/// The error is found by bisection, each step simplifying every run (a primitive, or a batch of the
/// joint mesh, as [`simplify_scene`] will) to an error bound and counting what it keeps; the counts
/// of the last step within the budget are the shares. `None` when there is nothing to balance (one
/// run), when the asset is over [`BALANCED_TRIANGLES_MAX`], or when even the largest error leaves more than `budget` (topology stops the simplifier:
/// then the count is shared in proportion, and the count target's own fallbacks apply).
fn shares_by_error(
    scene: &Scene,
    placements: &[lodbake_scene::Placement],
    budget: usize,
    options: &SimplifyOptions,
    joint: Option<usize>,
) -> Result<Option<Vec<Target>>, CliError> {
    let at = primitive_indices(scene);
    let mut runs: Vec<ProbeRun> = Vec::new();
    for (i, &a) in at.iter().enumerate().filter(|(_, a)| Some(a.mesh) != joint) {
        let p = primitive(scene, a);
        runs.push(ProbeRun {
            members: vec![i],
            mesh: std::borrow::Cow::Borrowed(&p.mesh),
            seam_keys: p.extra_attribute_keys(),
            options: primitive_options(p, options),
            placement: placements[a.mesh],
            recomputed: false,
        });
    }
    if let Some(m) = joint {
        let primitives = &scene.meshes[m].primitives;
        let first = at.iter().position(|a| a.mesh == m).unwrap_or(0);
        for members in joint_batches(primitives) {
            let (joined, member_of, _) = join_primitives(primitives, &members);
            let seam_keys = Some(member_seam_keys(&joined, &member_of));
            runs.push(ProbeRun {
                members: members.iter().map(|&k| first + k).collect(),
                mesh: std::borrow::Cow::Owned(joined.mesh),
                seam_keys,
                options: options.clone(),
                placement: placements[m],
                recomputed: false,
            });
        }
    }
    let triangles: usize = runs.iter().map(|r| r.mesh.triangle_count()).sum();
    if runs.len() < 2 || triangles > BALANCED_TRIANGLES_MAX {
        return Ok(None);
    }
    let instances: Vec<usize> = runs.iter().map(|r| r.placement.nodes.max(1)).collect();
    let placed = |counts: &[usize]| -> usize { counts.iter().zip(&instances).map(|(&n, &i)| n * i).sum() };
    let counts_at = |runs: &[ProbeRun], world_error: f32| -> Result<Vec<usize>, CliError> {
        runs.par_iter().map(|r| r.triangles_within(world_error)).collect()
    };
    let extent =
        (runs.iter()).map(|r| r.mesh.bounds().diagonal() * r.placement.max_scale).fold(0.0f32, f32::max);
    let search = |runs: &[ProbeRun]| -> Result<Option<(f32, Vec<usize>)>, CliError> {
        let (mut low, mut high) = (extent * 1e-7, extent);
        let mut best = counts_at(runs, high)?;
        if placed(&best) > budget {
            return Ok(None);
        }
        for _ in 0..ERROR_SEARCH_STEPS {
            let middle = (low * high).sqrt();
            let counts = counts_at(runs, middle)?;
            if placed(&counts) > budget {
                low = middle;
                continue;
            }
            high = middle;
            best = counts;
            if placed(&best) * 50 >= budget * 49 {
                break;
            }
        }
        Ok(Some((high, best)))
    };
    let carried = search(&runs)?;
    // Carried hard edges can stop a run far above what the others reach (the truck's window frame
    // at 276 of 288 triangles), and the search then takes the whole cut from the others (at a
    // quarter, its wheels down to 24 triangles, 32% of the diagonal away). Where the others end up
    // more than CARRIED_NORMALS_MAX_ERROR_REL of the extent away, or nothing fits, the runs that get
    // more than 10% further with recomputed normals are probed that way, as the count target will
    // then simplify them.
    if carried.as_ref().is_some_and(|(error, _)| *error <= extent * CARRIED_NORMALS_MAX_ERROR_REL) {
        return Ok(carried.map(|(_, best)| shares_of(scene, &at, &runs, &best)));
    }
    let floors = counts_at(&runs, extent)?;
    let mut switched = false;
    for (run, &floor) in runs.iter_mut().zip(&floors) {
        if run.options.normals != NormalMode::Carry || run.mesh.normals.is_none() {
            continue;
        }
        run.recomputed = true;
        run.recomputed = run.triangles_within(extent)? * 11 < floor * 10;
        switched |= run.recomputed;
    }
    let result = if switched { search(&runs)? } else { carried };
    Ok(result.map(|(_, best)| shares_of(scene, &at, &runs, &best)))
}

/// The count targets of [`shares_by_error`]: each run's count, a batch's split among its members
/// in proportion to their triangles.
fn shares_of(scene: &Scene, at: &[PrimitiveIndex], runs: &[ProbeRun], counts: &[usize]) -> Vec<Target> {
    let mut shares = vec![Target::Triangles(1); at.len()];
    for (run, &count) in runs.iter().zip(counts) {
        let sizes: Vec<usize> =
            run.members.iter().map(|&i| primitive(scene, at[i]).mesh.triangle_count()).collect();
        for (&i, share) in run.members.iter().zip(Target::Triangles(count.max(1)).shares(&sizes)) {
            shares[i] = share;
        }
    }
    shares
}

/// Count targets for every primitive of `scene` (in [`primitive_indices`] order) that together draw
/// `budget` triangles, each primitive's share in proportion to the triangles it draws (its mesh's
/// placements from [`Scene::mesh_placements`]), at least 1: where [`shares_by_error`] does not apply.
fn shares_in_proportion(
    scene: &Scene,
    placements: &[lodbake_scene::Placement],
    budget: usize,
) -> Vec<Target> {
    let at = primitive_indices(scene);
    let instances = |a: PrimitiveIndex| placements[a.mesh].nodes.max(1);
    let drawn: Vec<usize> =
        at.iter().map(|&a| primitive(scene, a).mesh.triangle_count() * instances(a)).collect();
    (Target::Triangles(budget).shares(&drawn).into_iter().zip(&at))
        .map(|(share, &a)| match share {
            Target::Triangles(n) => Target::Triangles((n / instances(a)).max(1)),
            other => other,
        })
        .collect()
}

/// The options a primitive is simplified with: skinned primitives keep their vertices where they are
/// (`keep_input_positions`), since a moved vertex would be deformed by the weights of another point.
fn primitive_options(input: &Primitive, options: &SimplifyOptions) -> SimplifyOptions {
    SimplifyOptions {
        keep_input_positions: options.keep_input_positions || input.joints.is_some(),
        ..options.clone()
    }
}

/// Simplifies every primitive of `scene` in place, primitive `i` (mesh by mesh) to `shares[i]` (from
/// [`shares_by_error`] or [`Target::shares`]). Skinned primitives keep their vertices where they are
/// ([`primitive_options`]). The primitives of mesh `joint` are
/// simplified together instead ([`simplify_jointly`]), and those left without a triangle are removed.
/// Returns the report of each simplification and what was dropped.
pub fn simplify_scene(
    scene: &mut Scene,
    shares: &[Target],
    options: &SimplifyOptions,
    joint: Option<usize>,
) -> Result<(Vec<SimplifiedPrimitive>, Vec<String>), CliError> {
    let at = primitive_indices(scene);
    let (together, alone): (Vec<usize>, Vec<usize>) = (0..at.len()).partition(|&i| Some(at[i].mesh) == joint);
    let source: &Scene = scene;
    // In parallel, collected in order: the same result whatever the thread count.
    let results: Vec<Result<(Primitive, SimplifiedPrimitive), CliError>> = (alone.par_iter())
        .map(|&i| {
            simplify_primitive(primitive(source, at[i]), at[i], shares[i], options)
                .map_err(|e| e.about(at[i]))
        })
        .collect();
    let jointly = match joint {
        Some(m) => {
            let shares: Vec<Target> = together.iter().map(|&i| shares[i]).collect();
            simplify_jointly(&source.meshes[m].primitives, m, &shares, options)?
        }
        None => (Vec::new(), Vec::new()),
    };
    let mut reports = Vec::with_capacity(results.len() + jointly.1.len());
    let mut lost_targets = Vec::new();
    for (&i, result) in alone.iter().zip(results) {
        let (simplified, report) = result?;
        let a = at[i];
        let slot = &mut scene.meshes[a.mesh].primitives[a.primitive];
        if !report.simplify.passed_through && !slot.targets.is_empty() && !lost_targets.contains(&a.mesh) {
            lost_targets.push(a.mesh);
        }
        *slot = simplified;
        reports.push(report);
    }
    let mut dropped: Vec<String> =
        lost_targets.into_iter().flat_map(|m| drop_morph_targets(scene, m)).collect();
    if let Some(m) = joint {
        let (primitives, joint_reports) = jointly;
        let gone: Vec<String> = (primitives.iter().enumerate())
            .filter(|(_, p)| p.mesh.indices.is_empty())
            .map(|(k, p)| format!("primitive {k} of mesh {m} (material {:?}): simplified away", p.material))
            .collect();
        dropped.extend(gone);
        scene.meshes[m].primitives = primitives.into_iter().filter(|p| !p.mesh.indices.is_empty()).collect();
        reports.extend(joint_reports);
    }
    Ok((reports, dropped))
}

fn simplify_primitive(
    input: &Primitive,
    at: PrimitiveIndex,
    target: Target,
    options: &SimplifyOptions,
) -> Result<(Primitive, SimplifiedPrimitive), CliError> {
    let options = primitive_options(input, options);
    let seam_keys = input.extra_attribute_keys();
    let Traced { mesh, sources, report } =
        simplify_part_reaching(&input.mesh, seam_keys.as_deref(), target, &options)?;
    let output = Primitive { mesh, ..input.gather_extra_attributes(&sources) };
    let (output, tangents) = finish_primitive(input, output, report.passed_through)?;
    Ok((output, SimplifiedPrimitive { at, with: Vec::new(), simplify: report, instances: 1, tangents }))
}

/// Where a primitive simplified again with recomputed normals keeps its hard edges
/// ([`SimplifyExtras::crease_angle_deg`]): faces meeting at more than this many degrees.
const RECOMPUTED_CREASE_ANGLE_DEG: f32 = 30.0;

/// [`stages::simplify_part`]; when carried normals stop it more than 10% above a count target (their
/// hard edges are seams the simplifier keeps), simplified again with the normals recomputed on the
/// result, split at creases sharper than [`RECOMPUTED_CREASE_ANGLE_DEG`], if that gets closer: a count
/// is what a build asked for, and a warning says what it cost.
fn simplify_part_reaching(
    mesh: &lodbake_scene::Mesh,
    seam_keys: Option<&[u32]>,
    target: Target,
    options: &SimplifyOptions,
) -> Result<Traced, CliError> {
    let carried = stages::simplify_part(mesh, seam_keys, target, options, &SimplifyExtras::default())?;
    let reached = carried.report.output_triangles;
    let (Target::Triangles(n), NormalMode::Carry, Some(_)) = (target, options.normals, &mesh.normals) else {
        return Ok(carried);
    };
    if reached * 10 <= n * 11 {
        return Ok(carried);
    }
    let (recompute, creases) = recomputed_with_creases(options);
    let mut retry = stages::simplify_part(mesh, seam_keys, target, &recompute, &creases)?;
    if retry.report.output_triangles >= reached {
        return Ok(carried);
    }
    retry.report.warnings.push(format!(
        "the carried normals' hard edges stopped the simplifier at {reached} triangles: normals recomputed \
         (split at creases over {RECOMPUTED_CREASE_ANGLE_DEG} degrees)"
    ));
    Ok(retry)
}

/// `options` with the normals recomputed on the result and split at creases sharper than
/// [`RECOMPUTED_CREASE_ANGLE_DEG`]: how a primitive whose carried normals stop it is simplified.
fn recomputed_with_creases(options: &SimplifyOptions) -> (SimplifyOptions, SimplifyExtras) {
    let recompute = SimplifyOptions { normals: NormalMode::Recompute, ..options.clone() };
    let creases =
        SimplifyExtras { crease_angle_deg: RECOMPUTED_CREASE_ANGLE_DEG, ..SimplifyExtras::default() };
    (recompute, creases)
}

/// A simplified primitive as its input was: flat-shaded (no normals) if it was, with MikkTSpace
/// tangents recomputed if it had tangents (the simplifier cannot carry them: they follow the surface
/// it changes).
fn finish_primitive(
    input: &Primitive,
    mut output: Primitive,
    passed_through: bool,
) -> Result<(Primitive, Option<TangentReport>), CliError> {
    if passed_through {
        return Ok((output, None));
    }
    if input.mesh.normals.is_none() {
        // The simplifier computes smooth normals; a primitive without stays flat-shaded, as it was.
        output.mesh.normals = None;
    }
    if input.mesh.tangents.is_some() && output.mesh.uvs.is_some() {
        let (with_tangents, report) = stages::tangents(&output.mesh, TangentMode::MikkTSpace)?;
        return Ok((with_split_vertices(&output, with_tangents), Some(report)));
    }
    Ok((output, None))
}

/// Simplifies `primitives` (those of mesh `m`, `shares[k]` the share of primitive `k`) together, as
/// one surface with one budget (`simplify --merge`): one simplification per set of attributes, in
/// which the primitives are told apart as seams are (their vertices never weld), so that the
/// triangles go where the error is across materials and every result triangle stays in its
/// primitive. Returns the primitives in their order (a primitive may be left with no triangle) and
/// one report per simplification.
fn simplify_jointly(
    primitives: &[Primitive],
    m: usize,
    shares: &[Target],
    options: &SimplifyOptions,
) -> Result<(Vec<Primitive>, Vec<SimplifiedPrimitive>), CliError> {
    let batches = joint_batches(primitives);
    // Every primitive is in one batch, so each slot is filled below: nothing of the input is copied.
    let mut out: Vec<Option<Primitive>> = primitives.iter().map(|_| None).collect();
    let mut reports = Vec::with_capacity(batches.len());
    for members in &batches {
        let target = match shares[members[0]] {
            Target::Triangles(_) => Target::Triangles(
                members.iter().map(|&k| if let Target::Triangles(n) = shares[k] { n } else { 0 }).sum(),
            ),
            other => other,
        };
        let (joined, member_of, first_vertex) = join_primitives(primitives, members);
        let keys = member_seam_keys(&joined, &member_of);
        let Traced { mesh, sources, report } =
            simplify_part_reaching(&joined.mesh, Some(&keys), target, options)
                .map_err(|e| e.about(format!("mesh {m}")))?;
        let mut tangent_reports = Vec::new();
        for (g, &k) in members.iter().enumerate() {
            let mut part = mesh.clone();
            part.indices = (mesh.indices.chunks_exact(3))
                .filter(|t| member_of[sources[t[0] as usize] as usize] as usize == g)
                .flatten()
                .copied()
                .collect();
            let mut origins = sources.clone();
            part.remove_unreferenced_vertices_traced(&mut origins);
            let local: Vec<u32> = origins.iter().map(|&v| v - first_vertex[g]).collect();
            let output = Primitive { mesh: part, ..primitives[k].gather_extra_attributes(&local) };
            let (output, tangents) = finish_primitive(&primitives[k], output, report.passed_through)?;
            if let Some(tangents) = tangents {
                tangent_reports
                    .push(PrimitiveTangents { at: PrimitiveIndex { mesh: m, primitive: k }, tangents });
            }
            out[k] = Some(output);
        }
        reports.push(SimplifiedPrimitive {
            at: PrimitiveIndex { mesh: m, primitive: members[0] },
            with: members[1..].to_vec(),
            simplify: report,
            instances: 1,
            tangents: (!tangent_reports.is_empty())
                .then(|| tangent_totals(TangentMode::MikkTSpace, &tangent_reports)),
        });
    }
    let out = out.into_iter().map(|p| p.expect("every primitive is in a batch")).collect();
    Ok((out, reports))
}

/// The primitives of the joint mesh simplified together: those with the same attributes, in order of
/// first appearance.
fn joint_batches(primitives: &[Primitive]) -> Vec<Vec<usize>> {
    let mut batches: Vec<(Vec<&'static str>, Vec<usize>)> = Vec::new();
    for (k, p) in primitives.iter().enumerate() {
        let names = p.attribute_names();
        match batches.iter_mut().find(|(known, _)| *known == names) {
            Some((_, members)) => members.push(k),
            None => batches.push((names, vec![k])),
        }
    }
    batches.into_iter().map(|(_, members)| members).collect()
}

/// `members` of `primitives` (all with the same attributes) as one primitive, with the member each
/// vertex came from and each member's first vertex.
fn join_primitives(primitives: &[Primitive], members: &[usize]) -> (Primitive, Vec<u32>, Vec<u32>) {
    fn extend<T: Copy>(to: &mut Option<Vec<T>>, from: &Option<Vec<T>>) {
        if let (Some(to), Some(from)) = (to, from) {
            to.extend_from_slice(from);
        }
    }
    let mut joined = primitives[members[0]].empty_like();
    let (mut member_of, mut first_vertex) = (Vec::new(), Vec::with_capacity(members.len()));
    for (g, &k) in members.iter().enumerate() {
        let p = &primitives[k];
        let base = joined.mesh.positions.len() as u32;
        first_vertex.push(base);
        joined.mesh.positions.extend_from_slice(&p.mesh.positions);
        extend(&mut joined.mesh.normals, &p.mesh.normals);
        extend(&mut joined.mesh.uvs, &p.mesh.uvs);
        extend(&mut joined.mesh.tangents, &p.mesh.tangents);
        extend(&mut joined.uvs1, &p.uvs1);
        extend(&mut joined.colors, &p.colors);
        joined.mesh.indices.extend(p.mesh.indices.iter().map(|&i| i + base));
        member_of.resize(joined.mesh.positions.len(), g as u32);
    }
    (joined, member_of, first_vertex)
}

/// One key per vertex of `joined`: vertices of different members, or whose attributes outside the mesh
/// differ ([`Primitive::extra_attribute_keys`]), never weld. Numbered in order of first appearance.
fn member_seam_keys(joined: &Primitive, member_of: &[u32]) -> Vec<u32> {
    let extra = joined.extra_attribute_keys();
    let mut ids = std::collections::HashMap::new();
    (0..member_of.len())
        .map(|v| {
            let key = (member_of[v], extra.as_ref().map_or(0, |e| e[v]));
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect()
}

/// `primitive` with its mesh replaced by `split`, the same triangles over vertices the tangent stage
/// split (kept vertices first, copies appended), the other attributes following their vertex.
fn with_split_vertices(primitive: &Primitive, split: lodbake_scene::Mesh) -> Primitive {
    let mut sources: Vec<u32> = (0..split.vertex_count() as u32).collect();
    for (&before, &after) in primitive.mesh.indices.iter().zip(&split.indices) {
        sources[after as usize] = before;
    }
    Primitive { mesh: split, ..primitive.gather_extra_attributes(&sources) }
}

/// Removes the morph targets of mesh `m` (of every primitive: glTF wants the same number in each), its
/// weights and those of the nodes placing it, and the animation channels driving them (an animation
/// left without channels goes too); one line for each thing lost.
fn drop_morph_targets(scene: &mut Scene, m: usize) -> Vec<String> {
    let mesh = &mut scene.meshes[m];
    let count = mesh.primitives.iter().map(|p| p.targets.len()).max().unwrap_or(0);
    mesh.primitives.iter_mut().for_each(|p| p.targets.clear());
    mesh.weights.clear();
    let mut lines = vec![format!("{count} morph targets of mesh {m} (its primitives were simplified)")];
    let nodes: Vec<usize> = (0..scene.nodes.len()).filter(|&n| scene.nodes[n].mesh == Some(m)).collect();
    for &n in &nodes {
        scene.nodes[n].weights.clear();
    }
    let drives_weights = |c: &lodbake_scene::Channel| {
        c.path == AnimationPath::Weights && c.node.is_some_and(|n| nodes.contains(&n))
    };
    for (a, animation) in scene.animations.iter_mut().enumerate() {
        let removed = animation.channels.iter().filter(|c| drives_weights(c)).count();
        if removed == 0 {
            continue;
        }
        animation.channels.retain(|c| !drives_weights(c));
        lines.push(format!("{removed} morph weight channels of animation {a}, driving mesh {m}"));
        // Samplers no channel uses any more go, the others keep their order.
        let mut used = vec![false; animation.samplers.len()];
        for c in &animation.channels {
            used[c.sampler] = true;
        }
        let renumbered = lodbake_scene::retain_renumbered(&mut animation.samplers, &used);
        for c in &mut animation.channels {
            c.sampler = renumbered[c.sampler];
        }
    }
    let before = scene.animations.len();
    scene.animations.retain(|a| !a.channels.is_empty());
    if scene.animations.len() < before {
        lines.push(format!(
            "{} animations that only drove mesh {m}'s morph weights",
            before - scene.animations.len()
        ));
    }
    lines
}

/// The figures of every primitive's simplification as one report, for the command's summary and for
/// the `levels` of its JSON: triangle and vertex counts of what the scene draws (each primitive's
/// times its [`SimplifiedPrimitive::instances`]), removals and seconds added up, errors the largest of any
/// primitive, the target reached when every primitive reached its share, warnings once each with the
/// primitives they are about.
pub fn simplify_totals(target: Target, parts: &[SimplifiedPrimitive]) -> SimplifyReport {
    let reports: Vec<&SimplifyReport> = parts.iter().map(|p| &p.simplify).collect();
    let sum = |f: fn(&SimplifyReport) -> usize| reports.iter().map(|r| f(r)).sum::<usize>();
    let drawn =
        |f: fn(&SimplifyReport) -> usize| parts.iter().map(|p| p.instances * f(&p.simplify)).sum::<usize>();
    let max = |f: fn(&SimplifyReport) -> f32| reports.iter().map(|r| f(r)).fold(0.0f32, f32::max);
    let seconds = |f: fn(&SimplifyReport) -> f64| reports.iter().map(|r| f(r)).sum::<f64>();
    let welds: Vec<&lodbake_mesh::WeldReport> = reports.iter().filter_map(|r| r.weld.as_ref()).collect();
    let weld = (!welds.is_empty()).then(|| lodbake_mesh::WeldReport {
        tolerance_object_units: welds.iter().map(|w| w.tolerance_object_units).fold(0.0, f32::max),
        vertices_before: welds.iter().map(|w| w.vertices_before).sum(),
        vertices_after: welds.iter().map(|w| w.vertices_after).sum(),
        attributes_discarded: welds.iter().map(|w| w.attributes_discarded).sum(),
        triangles_collapsed: welds.iter().map(|w| w.triangles_collapsed).sum(),
    });
    let mut warnings: Vec<(String, Vec<String>)> = Vec::new();
    for part in parts {
        for warning in &part.simplify.warnings {
            match warnings.iter_mut().find(|(w, _)| w == warning) {
                Some((_, at)) => at.push(part.at.to_string()),
                None => warnings.push((warning.clone(), vec![part.at.to_string()])),
            }
        }
    }
    let about = |at: &[String]| match at {
        [one] => one.clone(),
        many => format!("{} primitives", many.len()),
    };
    let mut dropped_attributes: Vec<&'static str> = Vec::new();
    for name in reports.iter().flat_map(|r| &r.dropped_attributes) {
        if !dropped_attributes.contains(name) {
            dropped_attributes.push(name);
        }
    }
    SimplifyReport {
        target,
        // A count is the asset's, however it was shared; a ratio's shares add up to it.
        target_triangles: match target {
            Target::Triangles(n) => Some(n),
            _ => parts.iter().map(|p| p.simplify.target_triangles.map(|n| n * p.instances)).sum(),
        },
        input_triangles: drawn(|r| r.input_triangles),
        input_vertices: drawn(|r| r.input_vertices),
        output_triangles: drawn(|r| r.output_triangles),
        output_vertices: drawn(|r| r.output_vertices),
        target_reached: reports.iter().all(|r| r.target_reached),
        stop_reason: parts
            .iter()
            .find_map(|p| p.simplify.stop_reason.as_ref().map(|reason| format!("{}: {reason}", p.at))),
        passed_through: reports.iter().all(|r| r.passed_through),
        sloppy_used: reports.iter().any(|r| r.sloppy_used),
        regularization: {
            let mut ran = reports.iter().filter_map(|r| r.regularization);
            let first = ran.next();
            if ran.all(|r| Some(r) == first) {
                first
            } else {
                Some(lodbake_simplify::Regularization::Adaptive)
            }
        },
        weld,
        meshopt_extent_object_units: max(|r| r.meshopt_extent_object_units),
        error_rel_meshopt: max(|r| r.error_rel_meshopt),
        error_object_units: max(|r| r.error_object_units),
        error_rel: max(|r| r.error_rel),
        accumulated_error_object_units: max(|r| r.accumulated_error_object_units),
        accumulated_error_rel: max(|r| r.accumulated_error_rel),
        normals: reports.iter().find_map(|r| r.normals),
        dropped_attributes,
        pruned_components: reports.iter().filter_map(|r| r.pruned_components).reduce(|a, b| a + b),
        degenerate_triangles_removed: sum(|r| r.degenerate_triangles_removed),
        pruned_small_parts: sum(|r| r.pruned_small_parts),
        pruned_area: reports.iter().map(|r| r.pruned_area).sum(),
        pruned_area_fraction: max(|r| r.pruned_area_fraction),
        coincident_pairs_removed: sum(|r| r.coincident_pairs_removed),
        duplicate_triangles_removed: sum(|r| r.duplicate_triangles_removed),
        partitions: reports.iter().map(|r| r.partitions).max().unwrap_or(1),
        partition_shared_vertices: sum(|r| r.partition_shared_vertices),
        partition_seconds: seconds(|r| r.partition_seconds),
        fit_rms_before_rel: max(|r| r.fit_rms_before_rel),
        fit_rms_after_rel: max(|r| r.fit_rms_after_rel),
        fit_seconds: seconds(|r| r.fit_seconds),
        warnings: warnings.iter().map(|(w, at)| format!("{}: {w}", about(at))).collect(),
        seconds: seconds(|r| r.seconds),
        meshopt_seconds: seconds(|r| r.meshopt_seconds),
    }
}

// --- tangents ----------------------------------------------------------------------------------------

/// One primitive's tangents.
#[derive(serde::Serialize)]
pub struct PrimitiveTangents {
    #[serde(flatten)]
    pub at: PrimitiveIndex,
    pub tangents: TangentReport,
}

/// Computes tangents with `mode` for every primitive of `scene` that has UVs, in place; those without
/// are left as they are and listed. Refused (the tangent stage's "no UVs" error) when no primitive has
/// UVs: there would be nothing to do.
pub fn tangents_scene(
    scene: &mut Scene,
    mode: TangentMode,
) -> Result<(Vec<PrimitiveTangents>, Vec<PrimitiveIndex>), CliError> {
    let (with_uvs, without_uvs): (Vec<PrimitiveIndex>, Vec<PrimitiveIndex>) =
        primitive_indices(scene).into_iter().partition(|&a| primitive(scene, a).mesh.uvs.is_some());
    if with_uvs.is_empty()
        && let Some(&first) = without_uvs.first()
    {
        // The stage's own error, so every command says "no UVs" alike.
        stages::tangents(&primitive(scene, first).mesh, mode)?;
    }
    let source: &Scene = scene;
    let results: Vec<Result<(Primitive, TangentReport), CliError>> = with_uvs
        .par_iter()
        .map(|&a| {
            let input = primitive(source, a);
            let (mesh, report) = stages::tangents(&input.mesh, mode).map_err(|e| e.about(a))?;
            Ok((with_split_vertices(input, mesh), report))
        })
        .collect();
    let mut reports = Vec::with_capacity(results.len());
    for (&a, result) in with_uvs.iter().zip(results) {
        let (with_tangents, tangents) = result?;
        scene.meshes[a.mesh].primitives[a.primitive] = with_tangents;
        reports.push(PrimitiveTangents { at: a, tangents });
    }
    Ok((reports, without_uvs))
}

/// Every primitive's tangent figures as one report: counts and seconds added up, normals computed
/// when they were for any primitive.
pub fn tangent_totals(mode: TangentMode, parts: &[PrimitiveTangents]) -> TangentReport {
    let sum = |f: fn(&TangentReport) -> usize| parts.iter().map(|p| f(&p.tangents)).sum::<usize>();
    TangentReport {
        mode,
        triangles: sum(|t| t.triangles),
        vertices_before: sum(|t| t.vertices_before),
        vertices_after: sum(|t| t.vertices_after),
        vertices_split: sum(|t| t.vertices_split),
        normals_computed: parts.iter().any(|p| p.tangents.normals_computed),
        normal_fallback_vertices: sum(|t| t.normal_fallback_vertices),
        mirrored_triangles: sum(|t| t.mirrored_triangles),
        zero_uv_area_triangles: sum(|t| t.zero_uv_area_triangles),
        zero_position_area_triangles: sum(|t| t.zero_position_area_triangles),
        fallback_frame_vertices: sum(|t| t.fallback_frame_vertices),
        seconds: parts.iter().map(|p| p.tangents.seconds).sum(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_scene::{Animation, AnimationSampler, Channel, MorphTarget, Node, SceneMesh, Vec3};

    /// Mesh 0 with a morph target, placed by node 0; animation 0 drives node 0's weights and node 1's
    /// translation, animation 1 only node 0's weights.
    fn morphing_scene() -> Scene {
        let mut primitive =
            Primitive::new(lodbake_scene::Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]));
        primitive.targets = vec![MorphTarget { positions: Some(vec![Vec3::Z; 3]), ..MorphTarget::default() }];
        let channel = |sampler, node, path| Channel { sampler, node: Some(node), path };
        let sampler =
            |value: f32| AnimationSampler { input: vec![0.0], output: vec![value; 3], ..Default::default() };
        Scene {
            nodes: vec![Node { mesh: Some(0), weights: vec![1.0], ..Node::default() }, Node::default()],
            meshes: vec![SceneMesh {
                primitives: vec![primitive],
                weights: vec![0.5],
                ..SceneMesh::default()
            }],
            animations: vec![
                Animation {
                    channels: vec![
                        channel(0, 0, AnimationPath::Weights),
                        channel(1, 1, AnimationPath::Translation),
                    ],
                    samplers: vec![sampler(1.0), sampler(2.0)],
                    ..Animation::default()
                },
                Animation {
                    channels: vec![channel(0, 0, AnimationPath::Weights)],
                    samplers: vec![sampler(3.0)],
                    ..Animation::default()
                },
            ],
            ..Scene::default()
        }
    }

    #[test]
    fn dropping_morph_targets_takes_their_weights_and_channels_along() {
        let mut scene = morphing_scene();
        let lines = drop_morph_targets(&mut scene, 0);
        assert_eq!(lines.len(), 4, "{lines:?}");
        assert!(lines[0].starts_with("1 morph targets of mesh 0"), "{lines:?}");
        assert!(scene.meshes[0].primitives[0].targets.is_empty() && scene.meshes[0].weights.is_empty());
        assert!(scene.nodes[0].weights.is_empty());
        // Animation 0 keeps its translation channel, now on sampler 0; animation 1 is gone.
        assert_eq!(scene.animations.len(), 1);
        let kept = &scene.animations[0];
        assert_eq!(
            kept.channels,
            vec![Channel { sampler: 0, node: Some(1), path: AnimationPath::Translation }]
        );
        assert_eq!(kept.samplers.len(), 1);
        assert_eq!(kept.samplers[0].output[0], 2.0);
    }

    #[test]
    fn a_simplified_primitive_loses_its_morph_targets_and_one_passed_through_keeps_them() {
        let mut sphere = Primitive::new(lodbake_procedural::BumpySphere::default().mesh(2_000));
        let vertices = sphere.mesh.vertex_count();
        sphere.targets =
            vec![MorphTarget { positions: Some(vec![Vec3::Z; vertices]), ..MorphTarget::default() }];
        sphere.colors = Some(vec![lodbake_scene::Vec4::ONE; vertices]);
        let scene = Scene::single_mesh("sphere", vec![sphere], Vec::new());
        let options = SimplifyOptions::default();
        let mut kept = scene.clone();
        let (_, dropped) = simplify_scene(&mut kept, &[Target::Ratio(1.0)], &options, None).unwrap();
        assert!(dropped.is_empty());
        assert_eq!(kept.meshes[0].primitives[0].targets.len(), 1);
        let mut simplified = scene.clone();
        let (reports, dropped) =
            simplify_scene(&mut simplified, &[Target::Triangles(200)], &options, None).unwrap();
        assert_eq!(dropped.len(), 1, "{dropped:?}");
        let primitive = &simplified.meshes[0].primitives[0];
        assert!(primitive.targets.is_empty());
        assert_eq!(primitive.colors.as_ref().unwrap().len(), primitive.mesh.vertex_count());
        assert!(reports[0].simplify.output_triangles <= 200);
    }
}
