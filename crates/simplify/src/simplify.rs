//! One simplification: weld, collapse edges with meshoptimizer (sloppy fallback only where allowed),
//! compact, normals.

use crate::normals::compute_seamless_normals;
use crate::{NormalMode, Regularization, SimplifyError, SimplifyOptions, SimplifyReport, Target};
use lodbake_mesh::{Mesh, MeshError, Vec2, Vec3, WeldOptions};
use meshopt::SimplifyOptions as Flags;
use std::time::Instant;

/// A result under this fraction of a count target is reported: the input allowed more triangles.
const COUNT_TARGET_MIN_FRACTION: f64 = 0.9;

/// Simplifies `mesh` to `target`. Errors only for a bad target, bad options, a mesh with invalid
/// indices or non-finite values, or a result with no triangle left; a target at or above the input's size returns the input unchanged
/// with a warning (one recipe can run over assets of every size).
pub fn simplify(
    mesh: &Mesh,
    target: Target,
    options: &SimplifyOptions,
) -> Result<(Mesh, SimplifyReport), SimplifyError> {
    simplify_level(mesh, target, options, true)
}

/// [`simplify`]; `given_normals` says whether `mesh`'s normals came from the caller (worth a warning
/// when they are replaced) rather than from the previous level of an LOD chain.
pub(crate) fn simplify_level(
    mesh: &Mesh,
    target: Target,
    options: &SimplifyOptions,
    given_normals: bool,
) -> Result<(Mesh, SimplifyReport), SimplifyError> {
    let start = Instant::now();
    target.check()?;
    options.check()?;
    check_mesh(mesh)?;
    let input_triangles = mesh.triangle_count();
    let target_triangles = target.triangles_for(input_triangles)?;
    if let Some(n) = target_triangles.filter(|&n| n >= input_triangles) {
        let warning = format!("target of {n} triangles is at or above the input's {input_triangles}");
        return Ok(pass_through(mesh, target, warning, start));
    }

    let mut report = empty_report(mesh, target, target_triangles);
    let carry_normals = options.normals == NormalMode::Carry && mesh.normals.is_some();
    // Tangents describe the input's surface and UV frame; the tangent stage recomputes them.
    let mut work = Mesh {
        positions: mesh.positions.clone(),
        normals: if carry_normals { mesh.normals.clone() } else { None },
        uvs: mesh.uvs.clone(),
        tangents: None,
        indices: mesh.indices.clone(),
    };
    if mesh.tangents.is_some() {
        report.dropped_attributes.push("TANGENT");
    }
    report.normals = Some(if carry_normals { NormalMode::Carry } else { NormalMode::Recompute });
    if given_normals && mesh.normals.is_some() && !carry_normals {
        report.warnings.push("input normals replaced by normals of the simplified surface".into());
    }

    let diagonal = mesh.bounds().diagonal();
    let weld = work
        .weld(WeldOptions { tolerance: options.weld_tolerance_rel * diagonal, keep_attribute_seams: true });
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
    let mut attributes = layout.interleave(&work);
    let mut flags = Flags::ErrorAbsolute;
    flags |= match options.regularize {
        Regularization::Off => Flags::None,
        Regularization::Light => Flags::RegularizeLight,
        Regularization::Full => Flags::Regularize,
    };
    if options.lock_border {
        flags |= Flags::LockBorder;
    }
    if options.prune {
        flags |= Flags::Prune;
    }

    // One run: with no error bound meshoptimizer collapses pass after pass until the target or until no
    // collapse keeps the topology, and a second run on its result was measured to add nothing (spot.obj
    // to 30 triangles, the border-locked relief plane to 500).
    let meshopt_start = Instant::now();
    let mut error = 0.0f32;
    let mut index_count = if options.keep_input_positions {
        let kept = meshopt::simplify_with_attributes_and_locks(
            &work.indices,
            &position_adapter(&work.positions),
            &attributes,
            &layout.weights,
            layout.stride_bytes(),
            &vec![false; work.positions.len()],
            target_index_count,
            error_limit,
            flags,
            Some(&mut error),
        );
        work.indices[..kept.len()].copy_from_slice(&kept);
        kept.len()
    } else {
        meshopt::simplify_with_update(
            &mut work.indices,
            bytemuck::cast_slice_mut(&mut work.positions),
            &mut attributes,
            &layout.weights,
            layout.stride_bytes(),
            None,
            target_index_count,
            error_limit,
            flags,
            Some(&mut error),
        )
    };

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
    layout.write_back(&attributes, &mut work);
    work.remove_unreferenced_vertices();
    report.degenerate_triangles_removed = work.remove_degenerate_triangles();
    if report.degenerate_triangles_removed > 0 {
        work.remove_unreferenced_vertices();
    }
    if work.indices.is_empty() {
        return Err(SimplifyError::NothingLeft(format!(
            "simplifying to {target} left no triangle of {input_triangles} (zero-area input, or a target \
             below the 4 triangles a closed piece needs)"
        )));
    }
    finish_normals(&mut work, carry_normals);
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
    Ok((work, report))
}

/// The input unchanged, with `warning` in its report.
pub(crate) fn pass_through(
    mesh: &Mesh,
    target: Target,
    warning: String,
    start: Instant,
) -> (Mesh, SimplifyReport) {
    let target_triangles = target.triangles_for(mesh.triangle_count()).ok().flatten();
    let mut report = empty_report(mesh, target, target_triangles);
    report.output_triangles = mesh.triangle_count();
    report.output_vertices = mesh.vertex_count();
    report.passed_through = true;
    report.target_reached = true;
    report.warnings.push(format!("{warning}: mesh passed through unchanged"));
    report.seconds = start.elapsed().as_secs_f64();
    (mesh.clone(), report)
}

fn empty_report(mesh: &Mesh, target: Target, target_triangles: Option<usize>) -> SimplifyReport {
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
/// recomputed. A carried normal that interpolated to zero takes the recomputed one.
fn finish_normals(mesh: &mut Mesh, carried: bool) {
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

/// The vertex attributes meshoptimizer weighs, interleaved per vertex: u, v, then the normal when it
/// is carried.
struct AttributeLayout {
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

/// The checks meshoptimizer needs for memory safety and meaningful output, in one pass over the
/// indices and positions. (`Mesh::validate` also sorts every triangle to count duplicates: on 4M
/// triangles that would cost about a tenth of the whole stage.)
fn check_mesh(mesh: &Mesh) -> Result<(), SimplifyError> {
    let invalid = |e: MeshError| Err(SimplifyError::InvalidMesh(e.to_string()));
    let n = mesh.vertex_count();
    if !mesh.indices.len().is_multiple_of(3) {
        return invalid(MeshError::IndexCountNotTriangles(mesh.indices.len()));
    }
    if mesh.indices.is_empty() {
        return invalid(MeshError::Empty);
    }
    if let Some(position) = mesh.indices.iter().position(|&i| i as usize >= n) {
        let index = mesh.indices[position];
        return invalid(MeshError::IndexOutOfRange { triangle: position / 3, index, vertex_count: n });
    }
    check_finite("POSITION", &mesh.positions, |p| p.is_finite())?;
    let lengths = [
        ("NORMAL", mesh.normals.as_ref().map(Vec::len)),
        ("TEXCOORD_0", mesh.uvs.as_ref().map(Vec::len)),
        ("TANGENT", mesh.tangents.as_ref().map(Vec::len)),
    ];
    for (attribute, len) in lengths {
        if let Some(len) = len.filter(|&len| len != n) {
            return invalid(MeshError::AttributeLength { attribute, len, vertex_count: n });
        }
    }
    if let Some(uvs) = &mesh.uvs {
        check_finite("TEXCOORD_0", uvs, |uv| uv.is_finite())?;
    }
    if let Some(normals) = &mesh.normals {
        check_finite("NORMAL", normals, |n| n.is_finite())?;
    }
    Ok(())
}

fn check_finite<T: std::fmt::Display>(
    attribute: &'static str,
    values: &[T],
    is_finite: impl Fn(&T) -> bool,
) -> Result<(), SimplifyError> {
    match values.iter().position(|v| !is_finite(v)) {
        Some(vertex) => Err(SimplifyError::InvalidMesh(
            MeshError::NonFinite { attribute, vertex, value: values[vertex].to_string() }.to_string(),
        )),
        None => Ok(()),
    }
}
