//! Vertex normals of the simplified mesh that are smooth across UV seams.
//!
//! [`Mesh::compute_normals`] averages the faces that use a vertex index; at a UV seam the surface point
//! is two vertices, each seeing only the faces on its side, so the shading would crease along every
//! seam. Computing the normals on the position-welded connectivity and copying them back to every
//! vertex at that position gives each point one normal.

use crate::repair::position_remap;
use lodbake_mesh::{Mesh, NormalWeighting};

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

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::{Vec2, Vec3};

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
}
