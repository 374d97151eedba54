//! lodbake-tangent: tangent frames that follow a mesh's UVs, for tangent-space normal maps.
//!
//! In: a [`Mesh`] with UVs (glTF TEXCOORD_0, v downwards) and, ideally, unit vertex normals (computed
//! with `Mesh::compute_normals` when absent, and reported). Out: the same mesh with `tangents` set to
//! unit T (along increasing u, orthogonal to N) and w = +1 / -1 such that B = w * cross(N, T) points to
//! decreasing v (the top of the image), per docs/CONVENTIONS.md; vertices are split where their
//! triangles need different frames (split copies are appended, existing vertices keep their index), and
//! a [`TangentReport`] counts what was split, mirrored, degenerate or given a fallback frame.
//!
//! Two constructions ([`TangentMode`]): MikkTSpace (bevy_mikktspace, what glTF viewers, Blender and
//! engines decode normal maps with; the default) and the seed material's per-vertex average. Both give
//! each corner a tangent and then split vertices by those, so a vertex where mirrored and
//! regular UVs meet gets one vertex per handedness instead of an averaged frame.
//!
//! [`frame_from_vertex`] and [`TangentFrame`] rebuild the orthonormal frame from a vertex's (or an
//! interpolated) normal and tangent, with the seed's tangent <-> object space changes of basis: the
//! baker and the renderer use them so that all three agree.

mod adjacency;
mod frame;
mod mikktspace;
mod per_vertex;
mod split;
mod triangle;

pub use frame::{TangentFrame, fallback_tangent, frame_from_vertex};

use adjacency::CornersByVertex;
use lodbake_mesh::{Mesh, MeshError, NormalWeighting};
use std::time::Instant;
use triangle::UvLayout;

/// Which construction [`generate_tangents`] uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum TangentMode {
    /// Mikkelsen's MikkTSpace through `bevy_mikktspace`: the tangents glTF prescribes when a mesh has
    /// none, so a normal map baked here decodes identically in other tools. Sequential.
    #[default]
    #[serde(rename = "mikktspace")]
    MikkTSpace,
    /// The seed material's construction: each vertex averages its triangles' T and B (weighted by corner
    /// angle), T is Gram-Schmidt orthogonalised against N, w = sign((N x T) . B). Parallel (rayon).
    #[serde(rename = "per-vertex")]
    PerVertex,
}

/// What [`generate_tangents`] did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TangentReport {
    pub mode: TangentMode,
    pub triangles: usize,
    pub vertices_before: usize,
    pub vertices_after: usize,
    /// Vertex copies appended because the vertex's corners needed different frames (mirrored UVs, hard
    /// tangent seams): `vertices_after - vertices_before`.
    pub vertices_split: usize,
    /// The mesh had no normals: they were computed (angle-weighted) before the tangents.
    pub normals_computed: bool,
    /// Of the computed normals, those of vertices whose faces all have zero area (set to +Z).
    pub normal_fallback_vertices: usize,
    /// Triangles whose UVs are mirrored (clockwise in (u, 1 - v)): their frames have w = -1.
    pub mirrored_triangles: usize,
    /// Triangles with collinear or coincident UVs (and a non-zero position area): no UV direction.
    pub zero_uv_area_triangles: usize,
    /// Triangles with collinear or coincident corners.
    pub zero_position_area_triangles: usize,
    /// Vertices written with [`fallback_tangent`] because none of their triangles gave a direction
    /// (only zero-area triangles, T parallel to N) or because no triangle uses them.
    pub fallback_frame_vertices: usize,
    pub seconds: f64,
}

/// Why no tangents could be computed. One line, for the caller to prefix with the file name.
#[derive(Debug, thiserror::Error)]
pub enum TangentError {
    #[error(
        "the mesh has no UVs (TEXCOORD_0), and tangents follow the UV directions: give it an atlas first"
    )]
    MissingUvs,
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error("bevy_mikktspace failed: {0}")]
    MikkTSpace(String),
}

/// Computes `mesh.tangents` with `mode`, replacing any tangents it had, splitting vertices where their
/// corners need different frames and computing normals first if it has none. The result is the same
/// bits whatever the number of rayon threads.
pub fn generate_tangents(mesh: &mut Mesh, mode: TangentMode) -> Result<TangentReport, TangentError> {
    let start = Instant::now();
    if mesh.uvs.is_none() {
        return Err(TangentError::MissingUvs);
    }
    mesh.check_structure()?;
    let normals_computed = mesh.normals.is_none();
    let normal_fallback_vertices =
        if normals_computed { mesh.compute_normals(NormalWeighting::Angle) } else { 0 };
    let normals = mesh.normals.as_deref().expect("normals computed above");
    let uvs = mesh.uvs.as_deref().expect("UVs checked above");
    let triangles = triangle::triangle_uv_frames(&mesh.positions, uvs, &mesh.indices);
    let adjacency = CornersByVertex::new(mesh.vertex_count(), &mesh.indices);
    let corners = match mode {
        TangentMode::MikkTSpace => {
            mikktspace::mikktspace_corner_tangents(&mesh.positions, normals, uvs, &mesh.indices)?
        }
        TangentMode::PerVertex => {
            per_vertex::per_vertex_corner_tangents(normals, &mesh.indices, &adjacency, &triangles)
        }
    };
    let vertices_before = mesh.vertex_count();
    let counts = split::split_vertices(mesh, &adjacency, corners);
    let mut layouts = [0usize; 4];
    for t in &triangles {
        layouts[t.layout as usize] += 1;
    }
    Ok(TangentReport {
        mode,
        triangles: mesh.triangle_count(),
        vertices_before,
        vertices_after: mesh.vertex_count(),
        vertices_split: mesh.vertex_count() - vertices_before,
        normals_computed,
        normal_fallback_vertices,
        mirrored_triangles: layouts[UvLayout::Mirrored as usize],
        zero_uv_area_triangles: layouts[UvLayout::ZeroUvArea as usize],
        zero_position_area_triangles: layouts[UvLayout::ZeroPositionArea as usize],
        fallback_frame_vertices: counts.fallback_frame_vertices,
        seconds: start.elapsed().as_secs_f64(),
    })
}
