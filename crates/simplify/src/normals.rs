//! Vertex normals of the simplified mesh that are smooth across UV seams.
//!
//! [`Mesh::compute_normals`] averages the faces that use a vertex index; at a UV seam the surface point
//! is two vertices, each seeing only the faces on its side, so the shading would crease along every
//! seam. Computing the normals on the position-welded connectivity and copying them back to every
//! vertex at that position gives each point one normal.

use crate::repair::position_remap;
use lodbake_mesh::{Mesh, NormalWeighting, Vec2, Vec3};

/// Sets `mesh.normals` to angle-weighted normals shared by all vertices at one position (+Z where all
/// faces around a position have zero area).
pub(crate) fn compute_seamless_normals(mesh: &mut Mesh) {
    let remap = position_remap(&mesh.positions);
    let mut welded =
        Mesh::new(mesh.positions.clone(), mesh.indices.iter().map(|&i| remap[i as usize]).collect());
    welded.compute_normals(NormalWeighting::Angle);
    let welded_normals = welded.normals.expect("compute_normals sets normals");
    mesh.normals = Some(remap.iter().map(|&r| welded_normals[r as usize]).collect());
}

/// Sets `mesh.normals` to angle-weighted normals that are smooth across UV seams and split where the
/// faces around a position meet at more than `crease_deg` degrees: each corner of a triangle takes the
/// faces around its position whose normal is within `crease_deg` of its own face's, and a vertex whose
/// corners disagree becomes one vertex per normal (its other attributes copied, `sources` extended to
/// match). Tangents are dropped (they follow the normals; the tangent stage recomputes them).
/// Deterministic: new vertices are numbered in corner order.
pub(crate) fn split_at_creases(mesh: &mut Mesh, sources: &mut Vec<u32>, crease_deg: f32) {
    let remap = position_remap(&mesh.positions);
    let triangles = mesh.triangle_count();
    let face: Vec<Vec3> = (0..triangles)
        .map(|t| {
            let [a, b, c] = mesh.triangle_positions(t);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect();
    // The corners at each welded position, as (triangle, corner) pairs.
    let mut start = vec![0u32; mesh.vertex_count() + 1];
    for &i in &mesh.indices {
        start[remap[i as usize] as usize + 1] += 1;
    }
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
    let mut fill = start.clone();
    let mut corners = vec![0u32; mesh.indices.len()];
    for (c, &i) in mesh.indices.iter().enumerate() {
        let w = remap[i as usize] as usize;
        corners[fill[w] as usize] = c as u32;
        fill[w] += 1;
    }
    // Each corner's angle, its weight in the normals of the corners around its position.
    let corner_angle: Vec<f32> = (0..mesh.indices.len())
        .map(|c| {
            let (t, k) = (c / 3, c % 3);
            let p = mesh.triangle_positions(t);
            (p[(k + 1) % 3] - p[k]).angle_between(p[(k + 2) % 3] - p[k])
        })
        .collect();
    let cos_crease = crease_deg.to_radians().cos();
    let corner_normal = |c: usize| {
        let w = remap[mesh.indices[c] as usize] as usize;
        let own = face[c / 3];
        let around = &corners[start[w] as usize..start[w + 1] as usize];
        let sum: Vec3 = (around.iter().map(|&o| o as usize))
            .filter(|&o| face[o / 3].dot(own) >= cos_crease)
            .map(|o| face[o / 3] * corner_angle[o])
            .sum();
        sum.try_normalize().unwrap_or(if own == Vec3::ZERO { Vec3::Z } else { own })
    };
    let mut ids: std::collections::HashMap<(u32, [u32; 3]), u32> = std::collections::HashMap::new();
    let mut origin: Vec<u32> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    let indices: Vec<u32> = (0..mesh.indices.len())
        .map(|c| {
            let v = mesh.indices[c];
            let n = corner_normal(c);
            *ids.entry((v, n.to_array().map(f32::to_bits))).or_insert_with(|| {
                origin.push(v);
                normals.push(n);
                origin.len() as u32 - 1
            })
        })
        .collect();
    let gather = |values: &[Vec2]| origin.iter().map(|&v| values[v as usize]).collect::<Vec<_>>();
    mesh.uvs = mesh.uvs.as_deref().map(gather);
    mesh.positions = origin.iter().map(|&v| mesh.positions[v as usize]).collect();
    mesh.tangents = None;
    mesh.normals = Some(normals);
    mesh.indices = indices;
    *sources = origin.iter().map(|&v| sources[v as usize]).collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_vertices_of_a_fold_get_one_normal() {
        // Two faces folded 90 degrees along the edge 0-1, the edge's vertices split (a UV seam).
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ZERO, Vec3::X, Vec3::Z];
        let mut mesh = Mesh::new(positions, vec![0, 1, 2, 4, 3, 5]);
        mesh.uvs = Some(vec![Vec2::ZERO; 6]);
        compute_seamless_normals(&mut mesh);
        let normals = mesh.normals.unwrap();
        let expected = Vec3::new(0.0, 1.0, 1.0).normalize();
        for v in [0, 1, 3, 4] {
            assert!((normals[v] - expected).length() < 1e-6, "vertex {v}: {}", normals[v]);
        }
        assert!((normals[2] - Vec3::Z).length() < 1e-6);
        assert!((normals[5] - Vec3::Y).length() < 1e-6);
    }

    /// The unit cube's 8 corners: with a 45-degree crease every corner takes its face's normal (24
    /// vertices, 4 a face, each along an axis); with 100 degrees it stays smooth (8).
    #[test]
    fn a_crease_splits_the_cube_into_its_faces_and_a_wide_angle_keeps_it_smooth() {
        use lodbake_procedural::unit_cube as cube;
        let mut mesh = cube();
        let mut sources: Vec<u32> = (10..18).collect();
        split_at_creases(&mut mesh, &mut sources, 45.0);
        assert_eq!((mesh.vertex_count(), mesh.triangle_count()), (24, 12));
        let normals = mesh.normals.as_ref().unwrap();
        for t in 0..12 {
            let [a, b, c] = mesh.triangle_positions(t);
            let face = (b - a).cross(c - a).normalize();
            for v in mesh.triangle(t) {
                assert!(
                    (normals[v as usize] - face).length() < 1e-6,
                    "triangle {t}: {}",
                    normals[v as usize]
                );
            }
        }
        // Each new vertex comes from the input vertex at its position.
        for (v, &s) in sources.iter().enumerate() {
            assert_eq!(cube().positions[s as usize - 10], mesh.positions[v]);
        }

        let mut smooth = cube();
        let mut sources: Vec<u32> = (0..8).collect();
        split_at_creases(&mut smooth, &mut sources, 100.0);
        assert_eq!(smooth.vertex_count(), 8);
        // New vertices are numbered in corner order: find the corner at (1, 1, 1).
        let far = smooth.positions.iter().position(|&p| p == Vec3::ONE).unwrap();
        let corner = smooth.normals.as_ref().unwrap()[far];
        assert!((corner - Vec3::ONE.normalize()).length() < 1e-5, "{corner}");
    }
}
