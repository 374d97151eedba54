//! An open height field `y = h(x, z)` over the square [-1, 1]^2: a surface with a border, for the
//! simplifier's border locks, and with UVs, for the stages that need given texture coordinates.

use crate::{Wave, sum_waves};
use glam::{Vec2, Vec3};
use lodbake_mesh::Mesh;

/// The height field `y = sum of waves(x, 0, z)`, +Y up.
#[derive(Clone, Debug, PartialEq)]
pub struct ReliefPlane {
    /// Ridges evaluated on `(x, 0, z)`; their directions should lie in the xz plane.
    pub waves: Vec<Wave>,
}

impl Default for ReliefPlane {
    fn default() -> Self {
        ReliefPlane {
            waves: vec![
                Wave::new([1.0, 0.0, 0.2], 6.0, 0.06, 0.0),
                Wave::new([-0.3, 0.0, 1.0], 13.0, 0.025, 1.0),
                Wave::new([0.7, 0.0, 0.7], 29.0, 0.008, 2.0),
            ],
        }
    }
}

impl ReliefPlane {
    pub fn height_at(&self, x: f32, z: f32) -> f32 {
        sum_waves(&self.waves, Vec3::new(x, 0.0, z)).0
    }

    /// The exact upward unit normal above or below `p` (only x and z of `p` are used).
    pub fn normal_at(&self, p: Vec3) -> Vec3 {
        let g = sum_waves(&self.waves, Vec3::new(p.x, 0.0, p.z)).1;
        Vec3::new(-g.x, 1.0, -g.z).normalize()
    }

    /// An n x n grid (2 n^2 triangles, the closest to `triangles`) with analytic normals and UVs
    /// `u = (x + 1) / 2`, `v = (z + 1) / 2`: +u along +x, and the bitangent (towards decreasing v) along
    /// -z, so with N = +Y the frame is right-handed (w = +1).
    pub fn mesh(&self, triangles: usize) -> Mesh {
        let n = ((triangles as f64 / 2.0).sqrt().round() as u32).max(1);
        let side = n + 1;
        let mut mesh = Mesh::default();
        let mut uvs = Vec::with_capacity((side * side) as usize);
        for j in 0..side {
            for i in 0..side {
                let uv = Vec2::new(i as f32 / n as f32, j as f32 / n as f32);
                let (x, z) = (uv.x * 2.0 - 1.0, uv.y * 2.0 - 1.0);
                mesh.positions.push(Vec3::new(x, self.height_at(x, z), z));
                uvs.push(uv);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let v = |di: u32, dj: u32| (j + dj) * side + i + di;
                // Counter-clockwise seen from +Y: (x, z), (x, z + dz), (x + dx, z).
                mesh.indices.extend_from_slice(&[v(0, 0), v(0, 1), v(1, 0), v(1, 0), v(0, 1), v(1, 1)]);
            }
        }
        mesh.normals = Some(mesh.positions.iter().map(|&p| self.normal_at(p)).collect());
        mesh.uvs = Some(uvs);
        mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_has_one_border_loop_and_faces_up() {
        let mesh = ReliefPlane::default().mesh(800);
        assert_eq!(mesh.triangle_count(), 800);
        let topology = mesh.topology();
        assert_eq!((topology.boundary_edges, topology.non_manifold_edges), (4 * 20, 0));
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle_positions(t);
            assert!((b - a).cross(c - a).y > 0.0, "triangle {t} faces down");
        }
    }

    #[test]
    fn analytic_normal_matches_finite_differences() {
        let plane = ReliefPlane::default();
        let (x, z, h) = (0.31, -0.42, 1e-3);
        let dx = Vec3::new(2.0 * h, plane.height_at(x + h, z) - plane.height_at(x - h, z), 0.0);
        let dz = Vec3::new(0.0, plane.height_at(x, z + h) - plane.height_at(x, z - h), 2.0 * h);
        let numeric = dz.cross(dx).normalize();
        let angle = numeric.angle_between(plane.normal_at(Vec3::new(x, 0.0, z))).to_degrees();
        assert!(angle < 0.01, "{angle}");
    }
}
