//! Several parts (meshes placed by transforms, as in a glTF scene of a CAD assembly) simplified
//! together in world space, so that the triangle budget is shared by error rather than by part, and
//! small parts can be pruned by their size.

use crate::simplify::{Traced, simplify_level};
use crate::{SimplifyError, SimplifyExtras, SimplifyOptions, SimplifyReport, Target};
use glam::{Mat3, Mat4};
use lodbake_mesh::Mesh;

/// One part of an assembly: a mesh in its own space and the transform to world space (object units
/// of the result).
#[derive(Clone, Copy, Debug)]
pub struct Part<'a> {
    pub mesh: &'a Mesh,
    pub transform: Mat4,
}

/// The parts as one mesh in world space. Positions are transformed, normals by the inverse transpose
/// and renormalised, mirrored parts (negative determinant) get their winding reversed so that they
/// still face outwards. UVs and normals are kept when every part has them, else dropped; tangents are
/// always dropped (the tangent stage recomputes them). Errors for no part, a transform that is not
/// finite or not invertible, or more vertices than 32-bit indices address.
pub fn merge_parts(parts: &[Part<'_>]) -> Result<Mesh, SimplifyError> {
    if parts.is_empty() {
        return Err(SimplifyError::InvalidMesh("no part to merge".into()));
    }
    let vertex_total: usize = parts.iter().map(|p| p.mesh.vertex_count()).sum();
    if vertex_total > u32::MAX as usize {
        return Err(SimplifyError::InvalidMesh(format!(
            "{vertex_total} vertices in all parts: more than 32-bit indices address"
        )));
    }
    let keep_uvs = parts.iter().all(|p| p.mesh.uvs.is_some());
    let keep_normals = parts.iter().all(|p| p.mesh.normals.is_some());
    let mut merged = Mesh {
        positions: Vec::with_capacity(vertex_total),
        normals: keep_normals.then(|| Vec::with_capacity(vertex_total)),
        uvs: keep_uvs.then(|| Vec::with_capacity(vertex_total)),
        tangents: None,
        indices: Vec::with_capacity(parts.iter().map(|p| p.mesh.indices.len()).sum()),
    };
    for (i, part) in parts.iter().enumerate() {
        let m = part.transform;
        let determinant = m.determinant();
        if !(m.is_finite() && determinant.is_finite() && determinant != 0.0) {
            return Err(SimplifyError::InvalidMesh(format!(
                "part {i}: transform is not finite or not invertible (determinant {determinant})"
            )));
        }
        let base = merged.positions.len() as u32;
        merged.positions.extend(part.mesh.positions.iter().map(|&p| m.transform_point3(p)));
        if let (Some(to), Some(from)) = (&mut merged.normals, &part.mesh.normals) {
            let normal_matrix = Mat3::from_mat4(m).inverse().transpose();
            to.extend(from.iter().map(|&n| (normal_matrix * n).normalize_or_zero()));
        }
        if let (Some(to), Some(from)) = (&mut merged.uvs, &part.mesh.uvs) {
            to.extend_from_slice(from);
        }
        for tri in part.mesh.indices.chunks_exact(3) {
            let tri = if determinant < 0.0 { [tri[0], tri[2], tri[1]] } else { [tri[0], tri[1], tri[2]] };
            merged.indices.extend(tri.map(|v| base + v));
        }
    }
    Ok(merged)
}

/// Merges `parts` ([`merge_parts`]) and simplifies them together to `target` ([`simplify_with`]):
/// one budget for the whole assembly, parts under `extras.prune_smaller_than` (world units) pruned
/// first. To simplify each part on its own instead, call [`simplify_with`] per part.
///
/// [`simplify_with`]: crate::simplify_with
pub fn simplify_parts(
    parts: &[Part<'_>],
    target: Target,
    options: &SimplifyOptions,
    extras: &SimplifyExtras,
) -> Result<(Mesh, SimplifyReport), SimplifyError> {
    let merged = merge_parts(parts)?;
    let Traced { mesh, mut report, .. } =
        simplify_level((&merged).into(), None, None, target, options, extras, true)?;
    let some_uvs = parts.iter().any(|p| p.mesh.uvs.is_some());
    if some_uvs && merged.uvs.is_none() && !report.dropped_attributes.contains(&"TEXCOORD_0") {
        report.dropped_attributes.push("TEXCOORD_0");
        report.warnings.push("UVs dropped: not every part has them".into());
    }
    if parts.iter().any(|p| p.mesh.tangents.is_some()) && !report.dropped_attributes.contains(&"TANGENT") {
        report.dropped_attributes.push("TANGENT");
    }
    Ok((mesh, report))
}
