//! One simplification: weld, collapse edges with meshoptimizer (sloppy fallback only where allowed),
//! compact, normals.

use crate::SimplifyExtras;
use crate::fit::{border_vertices, fit_to_surface};
use crate::normals::{compute_seamless_normals, split_at_creases};
use crate::partition::{auto_partition_count, presimplify, stitched_target};
use crate::repair::{prune_small_parts, repair};
use crate::{
    ADAPTIVE_MAX_ERROR_RATIO, NormalMode, Regularization, SimplifyError, SimplifyOptions, SimplifyReport,
    Target,
};
use lodbake_mesh::{ClosestPoints, Mesh, MeshRef, Vec2, Vec3, WeldOptions};
use meshopt::{SimplifyOptions as Flags, SimplifyVertex};
use std::time::Instant;

/// A result under this fraction of a count target is reported: the input allowed more triangles.
const COUNT_TARGET_MIN_FRACTION: f64 = 0.9;
/// The fitting passes match input vertices up to twice meshoptimizer's error from the result, and at
/// least this fraction of the diagonal.
const FIT_MIN_REACH_REL: f32 = 0.005;

/// Simplifies `mesh` to `target` with [`SimplifyExtras::default`]. Errors only for a bad target, bad
/// options, a mesh with invalid indices or non-finite values, or a result with no triangle left; a
/// target at or above the input's size returns the input unchanged with a warning (one recipe can run
/// over assets of every size).
pub fn simplify<'a>(
    mesh: impl Into<MeshRef<'a>>,
    target: Target,
    options: &SimplifyOptions,
) -> Result<(Mesh, SimplifyReport), SimplifyError> {
    simplify_with(mesh, target, options, &SimplifyExtras::default())
}

/// [`simplify`] with the settings of [`SimplifyExtras`].
pub fn simplify_with<'a>(
    mesh: impl Into<MeshRef<'a>>,
    target: Target,
    options: &SimplifyOptions,
    extras: &SimplifyExtras,
) -> Result<(Mesh, SimplifyReport), SimplifyError> {
    let traced = simplify_level(mesh.into(), None, None, target, options, extras, true)?;
    Ok((traced.mesh, traced.report))
}

/// [`simplify_with`], its fitting passes ([`SimplifyExtras::fit_passes`]) taking closest points on
/// `mesh` from `surface`, a tree the caller already holds over `mesh`'s very triangles (the bake's BVH,
/// `lodbake_bake::BakeTracer`), instead of indexing `mesh` themselves: at 50M triangles that index
/// takes 2.2 GB and most of the fitting's 12 s. The same result. A surface of another triangle count
/// is not used.
pub fn simplify_with_surface<'a>(
    mesh: impl Into<MeshRef<'a>>,
    surface: &dyn ClosestPoints,
    target: Target,
    options: &SimplifyOptions,
    extras: &SimplifyExtras,
) -> Result<(Mesh, SimplifyReport), SimplifyError> {
    let traced = simplify_level(mesh.into(), None, Some(surface), target, options, extras, true)?;
    Ok((traced.mesh, traced.report))
}

/// A simplified mesh with the input vertex each of its vertices was made from: what a caller holding
/// per-vertex data outside [`Mesh`] (colours, a second UV set, skin weights) needs to carry it over.
#[derive(Clone, Debug)]
pub struct Traced {
    pub mesh: Mesh,
    /// For output vertex `i`, the input vertex it is: a vertex that survived the collapses (its
    /// position and UV moved by meshoptimizer unless `keep_input_positions`).
    pub sources: Vec<u32>,
    pub report: SimplifyReport,
}

/// [`simplify_with`], also telling where each output vertex came from ([`Traced::sources`]).
/// `seam_keys` (one per input vertex, or `None`) keeps apart vertices that the caller's own data tells
/// apart, as UV seams are kept: two vertices at one position with different keys are never welded.
pub fn simplify_traced<'a>(
    mesh: impl Into<MeshRef<'a>>,
    seam_keys: Option<&[u32]>,
    target: Target,
    options: &SimplifyOptions,
    extras: &SimplifyExtras,
) -> Result<Traced, SimplifyError> {
    simplify_level(mesh.into(), seam_keys, None, target, options, extras, true)
}

/// [`simplify_traced`], with [`simplify_with_surface`]'s `surface` where given; `given_normals` says
/// whether `mesh`'s normals came from the caller (worth a warning when they are replaced) rather than
/// from the previous level of an LOD chain.
pub(crate) fn simplify_level(
    mesh: MeshRef<'_>,
    seam_keys: Option<&[u32]>,
    surface: Option<&dyn ClosestPoints>,
    target: Target,
    options: &SimplifyOptions,
    extras: &SimplifyExtras,
    given_normals: bool,
) -> Result<Traced, SimplifyError> {
    let start = Instant::now();
    target.check()?;
    options.check()?;
    extras.check()?;
    mesh.check_structure().map_err(|e| SimplifyError::InvalidMesh(e.to_string()))?;
    if let Some(keys) = seam_keys.filter(|k| k.len() != mesh.vertex_count()) {
        return Err(SimplifyError::InvalidMesh(format!(
            "{} seam keys for {} vertices",
            keys.len(),
            mesh.vertex_count()
        )));
    }
    let input_triangles = mesh.triangle_count();
    let target_triangles = target.triangles_for(input_triangles)?;
    if let Some(n) = target_triangles.filter(|&n| n >= input_triangles) {
        let warning = format!("target of {n} triangles is at or above the input's {input_triangles}");
        return Ok(pass_through(mesh, target, warning, start));
    }

    let mut report = empty_report(mesh, target, target_triangles);
    let carry_normals =
        options.normals == NormalMode::Carry && mesh.normals.is_some() && !extras.geometry_only;
    // Tangents describe the input's surface and UV frame; the tangent stage recomputes them.
    let mut work = Mesh {
        positions: mesh.positions.to_vec(),
        normals: if carry_normals { mesh.normals.map(<[Vec3]>::to_vec) } else { None },
        uvs: if extras.geometry_only { None } else { mesh.uvs.map(<[Vec2]>::to_vec) },
        tangents: None,
        indices: mesh.indices.to_vec(),
    };
    if mesh.tangents.is_some() {
        report.dropped_attributes.push("TANGENT");
    }
    if extras.geometry_only && mesh.uvs.is_some() {
        report.dropped_attributes.push("TEXCOORD_0");
    }
    report.normals = Some(if carry_normals { NormalMode::Carry } else { NormalMode::Recompute });
    if given_normals && mesh.normals.is_some() && !carry_normals {
        report.warnings.push("input normals replaced by normals of the simplified surface".into());
    }

    let diagonal = mesh.bounds().diagonal();
    let (weld, mut sources) = work.weld_traced(
        WeldOptions {
            tolerance: options.weld_tolerance_rel * diagonal,
            keep_attribute_seams: !extras.geometry_only,
        },
        seam_keys,
    );
    if extras.prune_smaller_than > 0.0 {
        let pruned = prune_small_parts(&mut work, &mut sources, extras.prune_smaller_than);
        if work.indices.is_empty() {
            return Err(SimplifyError::NothingLeft(format!(
                "every part is smaller than the prune size of {} object units",
                extras.prune_smaller_than
            )));
        }
        report.pruned_small_parts = pruned.parts;
        report.pruned_area = pruned.area as f32;
        report.pruned_area_fraction = pruned.fraction() as f32;
    }
    let components_before = options.prune.then(|| work.connected_components().1);
    let extent = meshopt::simplify_scale(&position_adapter(&work.positions));
    report.meshopt_extent_object_units = extent;
    report.weld = Some(weld);

    let (target_index_count, error_limit) = match (target_triangles, target) {
        // No error bound: meshoptimizer stalls far above a few hundred triangles under small ones.
        (Some(n), _) => ((3 * n).min(work.indices.len()), f32::MAX),
        (None, Target::MaxError { value, absolute }) => (0, if absolute { value } else { value * extent }),
        (None, _) => unreachable!("only error bounds resolve to no triangle count"),
    };
    let layout = AttributeLayout::new(&work, options);
    let mut flags = Flags::ErrorAbsolute;
    flags |= match options.regularize {
        Regularization::Off => Flags::None,
        Regularization::Light | Regularization::Adaptive => Flags::RegularizeLight,
        Regularization::Full => Flags::Regularize,
    };
    if options.lock_border {
        flags |= Flags::LockBorder;
    }
    if options.prune {
        flags |= Flags::Prune;
    }
    let mut settings = Collapse { error_limit, flags, keep_input_positions: options.keep_input_positions };

    let meshopt_start = Instant::now();
    let mut error = 0.0f32;
    let partitions = match extras.partitions {
        0 => auto_partition_count(work.triangle_count()),
        n => n,
    };
    if partitions > 1 {
        // Count targets: the partitions stop at a multiple of the target. Error bounds: half the
        // bound for the partitions, what they left for the final pass (the errors add up).
        let stitched = target_triangles.map(|n| stitched_target(work.triangle_count(), n));
        let partition_settings = Collapse {
            error_limit: if target_triangles.is_some() { f32::MAX } else { error_limit / 2.0 },
            ..settings
        };
        let presimplified =
            presimplify(&mut work, &mut sources, &layout, partitions, stitched, &partition_settings);
        error = presimplified.error;
        if target_triangles.is_none() {
            settings.error_limit = (error_limit - error).max(0.0);
        }
        report.partitions = partitions;
        report.partition_shared_vertices = presimplified.shared_vertices;
        report.partition_seconds = meshopt_start.elapsed().as_secs_f64();
    }

    // One run: with no error bound meshoptimizer collapses pass after pass until the target or until no
    // collapse keeps the topology, and a second run on its result was measured to add nothing (spot.obj
    // to 30 triangles, the border-locked relief plane to 500).
    let mut regularization = match options.regularize {
        Regularization::Adaptive => Regularization::Light,
        asked => asked,
    };
    let locks = (partitions <= 1 && !extras.locked_vertices.is_empty())
        .then(|| locks_at_positions(&work.positions, mesh.positions, &extras.locked_vertices));
    let locks = locks.as_deref();
    if options.regularize == Regularization::Adaptive && partitions <= 1 {
        let mut unregularized = work.clone();
        let plain = Collapse { flags: settings.flags - Flags::RegularizeLight, ..settings };
        // The two runs are independent: side by side they cost one on two cores.
        let (plain_error, light_error) = rayon::join(
            || collapse(&mut unregularized, &layout, locks, target_index_count, &plain),
            || collapse(&mut work, &layout, locks, target_index_count, &settings),
        );
        if light_error > ADAPTIVE_MAX_ERROR_RATIO * plain_error
            && unregularized.indices.len() <= work.indices.len()
        {
            work = unregularized;
            regularization = Regularization::Off;
            error += plain_error;
        } else {
            error += light_error;
        }
    } else {
        error += collapse(&mut work, &layout, locks, target_index_count, &settings);
    }
    report.regularization = Some(regularization);
    let mut index_count = work.indices.len();

    if let Some(n) = target_triangles
        && index_count > 3 * n
    {
        let stalled_at = index_count / 3;
        if options.allow_sloppy {
            let mut sloppy_error = 0.0f32;
            // The sloppy simplifier's error is always relative to the extent; 1.0 is its largest bound.
            let kept = meshopt::simplify_sloppy(
                &work.indices[..index_count],
                &position_adapter(&work.positions),
                3 * n,
                1.0,
                Some(&mut sloppy_error),
            );
            work.indices[..kept.len()].copy_from_slice(&kept);
            index_count = kept.len();
            error += sloppy_error * extent;
            report.sloppy_used = true;
            report.warnings.push(format!(
                "meshoptimizer stalled at {stalled_at} triangles; sloppy simplification finished (the \
                 topology may have changed)"
            ));
        } else {
            let reason = stall_reason(stalled_at, options, work.uvs.is_some());
            report.warnings.push(reason.clone());
            report.stop_reason = Some(reason);
        }
    }
    report.meshopt_seconds = meshopt_start.elapsed().as_secs_f64();

    work.indices.truncate(index_count);
    report.degenerate_triangles_removed = work.remove_degenerate_triangles();
    if extras.repair {
        let repaired = repair(&mut work, diagonal);
        report.degenerate_triangles_removed += repaired.zero_area;
        report.coincident_pairs_removed = repaired.opposite_pairs;
        report.duplicate_triangles_removed = repaired.duplicates;
    }
    work.remove_unreferenced_vertices_traced(&mut sources);
    if work.indices.is_empty() {
        return Err(SimplifyError::NothingLeft(format!(
            "simplifying to {target} left no triangle of {input_triangles} (zero-area input, or a target \
             below the 4 triangles a closed piece needs)"
        )));
    }
    if extras.fit_passes > 0 && !options.keep_input_positions {
        let fit_start = Instant::now();
        let fixed =
            if options.lock_border { border_vertices(&work) } else { vec![false; work.vertex_count()] };
        // Samples farther than this belong to pieces pruned or collapsed away: not the result's to fit.
        let reach = (2.0 * error).max(FIT_MIN_REACH_REL * diagonal);
        let fit = fit_to_surface(&mut work, mesh, surface, &fixed, extras.fit_passes, reach);
        report.fit_rms_before_rel = (fit.rms_before / diagonal as f64) as f32;
        report.fit_rms_after_rel = (fit.rms_after / diagonal as f64) as f32;
        report.fit_seconds = fit_start.elapsed().as_secs_f64();
    }
    finish_normals(&mut work, &mut sources, carry_normals, extras.crease_angle_deg);
    if let Some(before) = components_before {
        report.pruned_components = Some(before.saturating_sub(work.connected_components().1));
    }

    report.output_triangles = work.triangle_count();
    report.output_vertices = work.vertex_count();
    report.target_reached = target_triangles.is_none_or(|n| report.output_triangles <= n);
    if let Some(n) = target_triangles
        && (report.output_triangles as f64) < COUNT_TARGET_MIN_FRACTION * n as f64
    {
        report.warnings.push(format!(
            "only {} triangles, under 90% of the target of {n} (pruned pieces or collapsed triangles)",
            report.output_triangles
        ));
    }
    set_error(&mut report, error, diagonal);
    report.seconds = start.elapsed().as_secs_f64();
    Ok(Traced { mesh: work, sources, report })
}

/// The input unchanged, with `warning` in its report.
pub(crate) fn pass_through(mesh: MeshRef<'_>, target: Target, warning: String, start: Instant) -> Traced {
    let target_triangles = target.triangles_for(mesh.triangle_count()).ok().flatten();
    let mut report = empty_report(mesh, target, target_triangles);
    report.output_triangles = mesh.triangle_count();
    report.output_vertices = mesh.vertex_count();
    report.passed_through = true;
    report.target_reached = true;
    report.warnings.push(format!("{warning}: mesh passed through unchanged"));
    report.seconds = start.elapsed().as_secs_f64();
    Traced { mesh: mesh.to_mesh(), sources: (0..mesh.vertex_count() as u32).collect(), report }
}

fn empty_report(mesh: MeshRef<'_>, target: Target, target_triangles: Option<usize>) -> SimplifyReport {
    SimplifyReport {
        target,
        target_triangles,
        input_triangles: mesh.triangle_count(),
        input_vertices: mesh.vertex_count(),
        output_triangles: 0,
        output_vertices: 0,
        target_reached: false,
        stop_reason: None,
        passed_through: false,
        sloppy_used: false,
        regularization: None,
        weld: None,
        meshopt_extent_object_units: 0.0,
        error_rel_meshopt: 0.0,
        error_object_units: 0.0,
        error_rel: 0.0,
        accumulated_error_object_units: 0.0,
        accumulated_error_rel: 0.0,
        normals: None,
        dropped_attributes: Vec::new(),
        pruned_components: None,
        degenerate_triangles_removed: 0,
        pruned_small_parts: 0,
        pruned_area: 0.0,
        pruned_area_fraction: 0.0,
        coincident_pairs_removed: 0,
        duplicate_triangles_removed: 0,
        partitions: 1,
        partition_shared_vertices: 0,
        partition_seconds: 0.0,
        fit_rms_before_rel: 0.0,
        fit_rms_after_rel: 0.0,
        fit_seconds: 0.0,
        warnings: Vec::new(),
        seconds: 0.0,
        meshopt_seconds: 0.0,
    }
}

fn set_error(report: &mut SimplifyReport, error_object_units: f32, diagonal: f32) {
    let relative = |value: f32, unit: f32| if unit > 0.0 { value / unit } else { 0.0 };
    report.error_object_units = error_object_units;
    report.error_rel_meshopt = relative(error_object_units, report.meshopt_extent_object_units);
    report.error_rel = relative(error_object_units, diagonal);
    report.accumulated_error_object_units = error_object_units;
    report.accumulated_error_rel = report.error_rel;
}

fn stall_reason(stalled_at: usize, options: &SimplifyOptions, has_uvs: bool) -> String {
    let mut locks =
        vec![if options.lock_border { "open borders locked by lock_border" } else { "open borders" }];
    if has_uvs {
        locks.push("UV seams");
    }
    locks.extend(["non-manifold edges", "small closed pieces"]);
    format!(
        "meshoptimizer stopped at {stalled_at} triangles: no further edge collapse keeps the topology ({}); \
         {}allow_sloppy finishes at the cost of the topology",
        locks.join(", "),
        if options.prune { "" } else { "prune may remove small pieces, " }
    )
}

/// Vertex normals of the result: carried ones renormalised (meshoptimizer interpolates them), else
/// recomputed, split at creases sharper than `crease_deg` (0: none; `sources` follows the split). A
/// carried normal that interpolated to zero takes the recomputed one.
fn finish_normals(mesh: &mut Mesh, sources: &mut Vec<u32>, carried: bool, crease_deg: f32) {
    if !carried && crease_deg > 0.0 {
        split_at_creases(mesh, sources, crease_deg);
        return;
    }
    let carried_normals = if carried { mesh.normals.take() } else { None };
    compute_seamless_normals(mesh);
    if let (Some(carried), Some(computed)) = (carried_normals, mesh.normals.as_mut()) {
        for (normal, carried) in computed.iter_mut().zip(carried) {
            if let Some(unit) = carried.try_normalize() {
                *normal = unit;
            }
        }
    }
}

/// How one meshoptimizer run collapses edges.
#[derive(Clone, Copy)]
pub(crate) struct Collapse {
    /// meshoptimizer's error bound, in object units (`Flags::ErrorAbsolute` is always set).
    pub error_limit: f32,
    pub flags: Flags,
    pub keep_input_positions: bool,
}

/// One meshoptimizer run on `mesh` towards `target_index_count` indices (0: as far as the error bound
/// allows), `locks` marking vertices that must not move. On return `mesh.indices` is the result
/// (referencing the same vertex buffer) and the positions and the attributes `layout` weighs are
/// where meshoptimizer moved them. Returns meshoptimizer's error in object units.
pub(crate) fn collapse(
    mesh: &mut Mesh,
    layout: &AttributeLayout,
    locks: Option<&[SimplifyVertex]>,
    target_index_count: usize,
    settings: &Collapse,
) -> f32 {
    let mut attributes = layout.interleave(mesh);
    let mut error = 0.0f32;
    // meshoptimizer asserts that the target is at most the input.
    let target_index_count = target_index_count.min(mesh.indices.len());
    let index_count = if settings.keep_input_positions {
        let unlocked;
        let locks = match locks {
            Some(locks) => locks,
            None => {
                unlocked = vec![SimplifyVertex::None; mesh.positions.len()];
                &unlocked
            }
        };
        let kept = meshopt::simplify_with_attributes_and_locks(
            &mesh.indices,
            &position_adapter(&mesh.positions),
            &attributes,
            &layout.weights,
            layout.stride_bytes(),
            locks,
            target_index_count,
            settings.error_limit,
            settings.flags,
            Some(&mut error),
        );
        mesh.indices[..kept.len()].copy_from_slice(&kept);
        kept.len()
    } else {
        meshopt::simplify_with_update(
            &mut mesh.indices,
            bytemuck::cast_slice_mut(&mut mesh.positions),
            &mut attributes,
            &layout.weights,
            layout.stride_bytes(),
            locks,
            target_index_count,
            settings.error_limit,
            settings.flags,
            Some(&mut error),
        )
    };
    mesh.indices.truncate(index_count);
    layout.write_back(&attributes, mesh);
    error
}

/// meshoptimizer's lock flags for `positions`: locked where the position is that of one of the input's
/// `locked` vertices (welding keeps positions, so this finds them after it).
fn locks_at_positions(positions: &[Vec3], input: &[Vec3], locked: &[u32]) -> Vec<SimplifyVertex> {
    let bits = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut wanted: Vec<[u32; 3]> =
        locked.iter().filter_map(|&v| input.get(v as usize)).map(|&p| bits(p)).collect();
    wanted.sort_unstable();
    positions
        .iter()
        .map(
            |&p| {
                if wanted.binary_search(&bits(p)).is_ok() {
                    SimplifyVertex::Lock
                } else {
                    SimplifyVertex::None
                }
            },
        )
        .collect()
}

/// The vertex attributes meshoptimizer weighs, interleaved per vertex: u, v, then the normal when it
/// is carried.
pub(crate) struct AttributeLayout {
    uv: bool,
    normal: bool,
    weights: Vec<f32>,
}

impl AttributeLayout {
    fn new(mesh: &Mesh, options: &SimplifyOptions) -> AttributeLayout {
        let uv = mesh.uvs.is_some() && options.uv_weight > 0.0;
        let normal = mesh.normals.is_some() && options.normal_weight > 0.0;
        let mut weights = Vec::new();
        if uv {
            weights.extend([options.uv_weight; 2]);
        }
        if normal {
            weights.extend([options.normal_weight; 3]);
        }
        AttributeLayout { uv, normal, weights }
    }

    fn stride_bytes(&self) -> usize {
        self.weights.len() * std::mem::size_of::<f32>()
    }

    fn interleave(&self, mesh: &Mesh) -> Vec<f32> {
        if self.weights.is_empty() {
            return Vec::new();
        }
        let mut values = Vec::with_capacity(mesh.vertex_count() * self.weights.len());
        for v in 0..mesh.vertex_count() {
            if let (true, Some(uvs)) = (self.uv, &mesh.uvs) {
                values.extend(uvs[v].to_array());
            }
            if let (true, Some(normals)) = (self.normal, &mesh.normals) {
                values.extend(normals[v].to_array());
            }
        }
        values
    }

    /// Copies the attributes meshoptimizer updated back into the mesh.
    fn write_back(&self, values: &[f32], mesh: &mut Mesh) {
        let stride = self.weights.len();
        if stride == 0 {
            return;
        }
        for (v, vertex) in values.chunks_exact(stride).enumerate() {
            let mut offset = 0;
            if let (true, Some(uvs)) = (self.uv, &mut mesh.uvs) {
                uvs[v] = Vec2::new(vertex[0], vertex[1]);
                offset = 2;
            }
            if let (true, Some(normals)) = (self.normal, &mut mesh.normals) {
                normals[v] = Vec3::from_slice(&vertex[offset..offset + 3]);
            }
        }
    }
}

pub(crate) fn position_adapter(positions: &[Vec3]) -> meshopt::VertexDataAdapter<'_> {
    meshopt::VertexDataAdapter::new(meshopt::typed_to_bytes(positions), std::mem::size_of::<Vec3>(), 0)
        .expect("Vec3 positions are 12-byte vertices")
}
