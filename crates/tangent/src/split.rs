//! From per-corner tangents to per-vertex TANGENT: a vertex whose corners all got the same tangent keeps
//! its index; each further distinct tangent at a vertex gets a new vertex (a copy of its position,
//! normal and UV) appended after the existing ones, in the order of its first corner. Vertices are
//! therefore split exactly where the frames differ, and never merged with others.
//!
//! Tangents are compared bitwise (after mapping -0.0 to +0.0). Each corner looks for the first corner
//! of its vertex with the same tangent (in parallel; the scan stops at the first match, usually the
//! vertex's first corner), then one sequential pass in corner order numbers the copies: the result does
//! not depend on the thread count.

use crate::adjacency::CornersByVertex;
use crate::frame::fallback_tangent;
use glam::{Vec3, Vec4};
use lodbake_mesh::Mesh;
use rayon::prelude::*;

/// One tangent per triangle corner (`3 t + k`), and whether it is a fallback frame.
pub(crate) struct CornerTangents {
    pub tangents: Vec<Vec4>,
    pub fallback: Vec<bool>,
}

/// What [`split_vertices`] did.
pub(crate) struct SplitCounts {
    /// Vertices written with a fallback frame, including those no triangle uses.
    pub fallback_frame_vertices: usize,
}

/// Writes `mesh.tangents` from `corners` (one per index), appending vertex copies where a vertex's
/// corners disagree and renumbering `mesh.indices` accordingly. `adjacency` is that of `mesh.indices`.
pub(crate) fn split_vertices(
    mesh: &mut Mesh,
    adjacency: &CornersByVertex,
    corners: CornerTangents,
) -> SplitCounts {
    let tangents_of_corners = &corners.tangents;
    // -0.0 and +0.0 are the same direction but not the same bits: adding +0.0 maps the former to the latter.
    let key = |corner: u32| (tangents_of_corners[corner as usize] + Vec4::ZERO).to_array().map(f32::to_bits);
    // The first corner of the same vertex with the same tangent (the corner itself if none before it).
    let mut output_vertex: Vec<u32> = (0..mesh.indices.len() as u32)
        .into_par_iter()
        .map(|corner| {
            let own = key(corner);
            let same = adjacency.of(mesh.indices[corner as usize] as usize).iter().find(|&&c| key(c) == own);
            *same.expect("a corner is among its vertex's corners")
        })
        .collect();

    let vertex_count = mesh.positions.len();
    let normals = mesh.normals.as_deref();
    // Vertices no triangle uses keep a fallback frame.
    let mut tangents: Vec<Vec4> =
        (0..vertex_count).map(|v| fallback_tangent(normals.map_or(Vec3::Z, |n| n[v]))).collect();
    let mut is_fallback = vec![true; vertex_count];
    let mut taken = vec![false; vertex_count];
    // In corner order, so each representative precedes the corners that refer to it: overwrite each
    // entry with the output vertex.
    for corner in 0..output_vertex.len() {
        let first = output_vertex[corner] as usize;
        if first != corner {
            output_vertex[corner] = output_vertex[first];
            continue;
        }
        let v = mesh.indices[corner] as usize;
        let target = if taken[v] {
            copy_vertex(mesh, v);
            tangents.push(Vec4::ZERO);
            is_fallback.push(false);
            mesh.positions.len() - 1
        } else {
            taken[v] = true;
            v
        };
        tangents[target] = corners.tangents[corner];
        is_fallback[target] = corners.fallback[corner];
        output_vertex[corner] = target as u32;
    }
    mesh.indices = output_vertex;
    mesh.tangents = Some(tangents);
    SplitCounts { fallback_frame_vertices: is_fallback.iter().filter(|&&f| f).count() }
}

/// Appends a copy of vertex `v` (position, normal, UV; tangents are written by the caller).
fn copy_vertex(mesh: &mut Mesh, v: usize) {
    mesh.positions.push(mesh.positions[v]);
    if let Some(n) = &mut mesh.normals {
        n.push(n[v]);
    }
    if let Some(uv) = &mut mesh.uvs {
        uv.push(uv[v]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    #[test]
    fn vertices_split_only_where_corner_tangents_differ() {
        // A quad as two triangles sharing vertices 0 and 2; vertex 4 is unused.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y, Vec3::Z];
        let mut mesh = Mesh::new(p, vec![0, 1, 2, 0, 2, 3]);
        mesh.normals = Some(vec![Vec3::Z; 5]);
        mesh.uvs = Some(vec![Vec2::ZERO; 5]);
        let t = Vec4::new(1.0, 0.0, 0.0, 1.0);
        let mirrored = Vec4::new(-1.0, 0.0, 0.0, -1.0);
        // Vertex 2 disagrees between the two triangles; vertex 0's -0.0 is the same tangent as +0.0.
        let corners = CornerTangents {
            tangents: vec![t, t, t, Vec4::new(1.0, -0.0, 0.0, 1.0), mirrored, mirrored],
            fallback: vec![false; 6],
        };
        let adjacency = CornersByVertex::new(5, &mesh.indices);
        let counts = split_vertices(&mut mesh, &adjacency, corners);
        assert_eq!(mesh.indices, vec![0, 1, 2, 0, 5, 3]);
        assert_eq!(mesh.positions.len(), 6);
        assert_eq!(mesh.positions[5], mesh.positions[2]);
        let tangents = mesh.tangents.unwrap();
        assert_eq!(&tangents[..4], &[t, t, t, mirrored]);
        assert_eq!(tangents[5], mirrored);
        assert_eq!(tangents[4], fallback_tangent(Vec3::Z));
        assert_eq!(counts.fallback_frame_vertices, 1, "only the unused vertex");
        assert_eq!((mesh.normals.unwrap().len(), mesh.uvs.unwrap().len()), (6, 6));
    }
}
