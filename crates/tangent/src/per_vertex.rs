//! The seed material's per-vertex tangent frames: average the triangles' T and B at each vertex,
//! Gram-Schmidt T against the vertex normal, normalise, w = sign((N x T) . B).
//!
//! Weighting: each triangle contributes its unit T and B times its corner angle at the vertex (the
//! weighting `NormalWeighting::Angle` uses for normals, and MikkTSpace for tangents), so the result does
//! not depend on how the surface around the vertex is triangulated nor on the triangles' UV scale.
//!
//! Mirrored UVs: at a vertex where regular and mirrored triangles meet, averaging would cancel T or B.
//! Each handedness is averaged on its own and gets its own frame; `split` then gives the corners of the
//! handedness met second (in corner order) a copy of the vertex. Corners of zero-area triangles take
//! the frame of the majority (ties: regular).
//!
//! Determinism: each vertex sums its corners in ascending corner order ([`CornersByVertex`]), in
//! parallel over vertices with no shared accumulators, so the result is the same bits for any thread
//! count.

use crate::adjacency::CornersByVertex;
use crate::frame::{fallback_tangent, orthogonal_tangent};
use crate::split::CornerTangents;
use crate::triangle::{TriangleUvFrame, UvLayout};
use glam::{Vec3, Vec4};
use rayon::prelude::*;

/// The two frames of one vertex, indexed by handedness (0: regular, 1: mirrored), and which one the
/// corners of its zero-area triangles take.
#[derive(Clone, Copy)]
struct VertexFrames {
    frames: [Vec4; 2],
    /// Whether each frame is [`fallback_tangent`] (no usable triangle, or T parallel to N).
    fallback: [bool; 2],
    main: usize,
}

/// Per-corner tangents of the seed's construction: corner `3 t + k` is vertex `indices[3 t + k]` as
/// triangle `t` sees it. A zero normal (nothing to be orthogonal to) gets fallback frames.
pub(crate) fn per_vertex_corner_tangents(
    normals: &[Vec3],
    indices: &[u32],
    adjacency: &CornersByVertex,
    triangles: &[TriangleUvFrame],
) -> CornerTangents {
    let vertex_frames: Vec<VertexFrames> = (0..normals.len())
        .into_par_iter()
        .map(|v| vertex_frames(normals[v], triangles, adjacency.of(v)))
        .collect();
    let (tangents, fallback) = indices
        .par_iter()
        .enumerate()
        .map(|(corner, &v)| {
            let f = &vertex_frames[v as usize];
            let slot = handedness_slot(triangles[corner / 3].layout).unwrap_or(f.main);
            (f.frames[slot], f.fallback[slot])
        })
        .unzip();
    CornerTangents { tangents, fallback }
}

/// 0 for regular, 1 for mirrored triangles; `None` for zero-area ones, which vote for neither.
fn handedness_slot(layout: UvLayout) -> Option<usize> {
    match layout {
        UvLayout::Regular => Some(0),
        UvLayout::Mirrored => Some(1),
        UvLayout::ZeroUvArea | UvLayout::ZeroPositionArea => None,
    }
}

fn vertex_frames(normal: Vec3, triangles: &[TriangleUvFrame], corners: &[u32]) -> VertexFrames {
    // Per handedness: angle-weighted sums of T and B, and how many triangles voted.
    let mut t_sum = [Vec3::ZERO; 2];
    let mut b_sum = [Vec3::ZERO; 2];
    let mut votes = [0usize; 2];
    for &corner in corners {
        let triangle = &triangles[corner as usize / 3];
        let Some(slot) = handedness_slot(triangle.layout) else { continue };
        let angle = triangle.corner_angles[corner as usize % 3];
        t_sum[slot] += triangle.t * angle;
        b_sum[slot] += triangle.b * angle;
        votes[slot] += 1;
    }
    let mut frames = [fallback_tangent(normal); 2];
    let mut is_fallback = [true; 2];
    let Some(normal) = normal.try_normalize() else {
        return VertexFrames { frames, fallback: is_fallback, main: 0 };
    };
    for slot in 0..2 {
        if votes[slot] == 0 {
            continue;
        }
        if let Some(t) = orthogonal_tangent(normal, t_sum[slot]) {
            let w = normal.cross(t).dot(b_sum[slot]);
            // B parallel to T (w = 0) leaves the handedness to the triangles' layout.
            let w = if w > 0.0 || (w == 0.0 && slot == 0) { 1.0 } else { -1.0 };
            frames[slot] = t.extend(w);
            is_fallback[slot] = false;
        }
    }
    let main = if votes[1] > votes[0] { 1 } else { 0 };
    VertexFrames { frames, fallback: is_fallback, main }
}
