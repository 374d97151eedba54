//! A sphere whose radius is displaced by ridges: closed, welded, 2-manifold, with exact normals.
//!
//! Tessellation is a cube sphere with the equal-angle mapping (each cube face an n x n grid, points at
//! tan(angle)), which keeps triangles within a factor ~1.4 of each other in size, unlike a UV sphere's
//! slivers at the poles. Vertices come from integer lattice points of the cube surface, so the points
//! on an edge shared by two faces are computed from the same integers, have identical bits, and weld.

use crate::{Wave, sum_waves};
use glam::Vec3;
use lodbake_mesh::{Mesh, WeldOptions};
use rayon::prelude::*;

/// The surface `p(d) = (radius + sum of waves(d)) * d` over unit directions `d`.
#[derive(Clone, Debug, PartialEq)]
pub struct BumpySphere {
    /// Mean radius, object units.
    pub radius: f32,
    /// Ridges evaluated on the unit direction `d`.
    pub waves: Vec<Wave>,
}

impl Default for BumpySphere {
    /// Five ridge families from 8 to 31 radians per unit: the finest has a wavelength of about a fifth
    /// of the radius, finer than the edges of a 500-triangle sphere, so simplification loses all of it.
    fn default() -> Self {
        BumpySphere {
            radius: 1.0,
            waves: vec![
                Wave::new([1.0, 0.3, 0.2], 8.0, 0.040, 0.0),
                Wave::new([-0.2, 1.0, 0.4], 11.0, 0.030, 1.0),
                Wave::new([0.3, -0.5, 1.0], 17.0, 0.015, 2.0),
                Wave::new([0.9, 0.8, -0.3], 23.0, 0.010, 0.5),
                Wave::new([-0.6, 0.2, 0.9], 31.0, 0.006, 1.5),
            ],
        }
    }
}

impl BumpySphere {
    /// Radius of the surface in unit direction `d`.
    pub fn radius_at(&self, d: Vec3) -> f32 {
        self.radius + sum_waves(&self.waves, d).0
    }

    /// The surface point in the direction of `p` (any non-zero vector).
    pub fn surface_point(&self, p: Vec3) -> Vec3 {
        let d = p.normalize();
        d * self.radius_at(d)
    }

    /// The exact outward unit normal of the surface point in the direction of `p`.
    ///
    /// The surface is the zero set of `F(x) = |x| - r(x / |x|)`; its gradient at the surface is
    /// `d - g / r` where `g` is the tangential part of the waves' gradient at `d`.
    pub fn normal_at(&self, p: Vec3) -> Vec3 {
        let d = p.normalize();
        let (value, gradient) = sum_waves(&self.waves, d);
        let tangential = gradient - d * gradient.dot(d);
        (d - tangential / (self.radius + value)).normalize()
    }

    /// The closest cube-sphere tessellation to `triangles` (12 n^2 triangles for n grid cells per cube
    /// edge), with the analytic normals as vertex normals. 4,000,000 asks give 3,995,148 triangles.
    pub fn mesh(&self, triangles: usize) -> Mesh {
        let n = ((triangles as f64 / 12.0).sqrt().round() as u32).max(1);
        let cells = n as usize * n as usize;
        let side = (n + 1) as usize;
        // The equal-angle coordinate of lattice index i, shared by every face that has the point.
        let coordinate: Vec<f32> = (0..=n)
            .map(|i| ((2.0 * i as f64 / n as f64 - 1.0) * std::f64::consts::FRAC_PI_4).tan() as f32)
            .collect();

        let faces: Vec<(Vec<Vec3>, Vec<u32>)> = (0..6u32)
            .into_par_iter()
            .map(|face| {
                let axis = (face / 2) as usize;
                let outward = face % 2 == 0;
                let fixed = if outward { n as usize } else { 0 };
                let mut positions = Vec::with_capacity(side * side);
                for j in 0..side {
                    for i in 0..side {
                        let mut lattice = [0usize; 3];
                        lattice[axis] = fixed;
                        lattice[(axis + 1) % 3] = i;
                        lattice[(axis + 2) % 3] = j;
                        positions.push(self.surface_point(Vec3::from(lattice.map(|l| coordinate[l]))));
                    }
                }
                // d/di x d/dj is +axis: counter-clockwise from outside on the positive face only.
                let base = face * side as u32 * side as u32;
                let mut indices = Vec::with_capacity(6 * cells);
                for j in 0..n {
                    for i in 0..n {
                        let v = |di: u32, dj: u32| base + (j + dj) * side as u32 + i + di;
                        let (a, b, c, d) = (v(0, 0), v(1, 0), v(1, 1), v(0, 1));
                        if outward {
                            indices.extend_from_slice(&[a, b, c, a, c, d]);
                        } else {
                            indices.extend_from_slice(&[a, c, b, a, d, c]);
                        }
                    }
                }
                (positions, indices)
            })
            .collect();

        let mut mesh = Mesh::default();
        for (positions, indices) in faces {
            mesh.positions.extend(positions);
            mesh.indices.extend(indices);
        }
        mesh.weld(WeldOptions::default());
        mesh.normals = Some(mesh.positions.par_iter().map(|&p| self.normal_at(p)).collect());
        mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::NormalWeighting;

    #[test]
    fn mesh_is_closed_welded_and_manifold() {
        let mesh = BumpySphere::default().mesh(20_000);
        let n = 41; // round(sqrt(20000 / 12))
        assert_eq!(mesh.triangle_count(), 12 * n * n);
        assert_eq!(mesh.vertex_count(), 6 * n * n + 2); // Euler: V - E + F = 2
        let topology = mesh.topology();
        assert!(topology.is_closed_manifold(), "{topology:?}");
        assert_eq!(topology.inconsistently_oriented_edges, 0);
        assert_eq!(topology.connected_components, 1);
        assert_eq!(mesh.validate().unwrap().degenerate_triangles, 0);
    }

    #[test]
    fn triangles_face_outwards() {
        let mesh = BumpySphere::default().mesh(2_000);
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle_positions(t);
            assert!((b - a).cross(c - a).dot(a + b + c) > 0.0, "triangle {t} faces inwards");
        }
    }

    #[test]
    fn analytic_normal_matches_finite_differences() {
        let sphere = BumpySphere::default();
        let d = Vec3::new(0.3, -0.7, 0.5).normalize();
        let (t1, t2) = d.any_orthonormal_pair();
        let h = 1e-3;
        let point = |a: f32, b: f32| sphere.surface_point(d + t1 * a + t2 * b);
        let du = point(h, 0.0) - point(-h, 0.0);
        let dv = point(0.0, h) - point(0.0, -h);
        let numeric = du.cross(dv).normalize();
        let angle = numeric.angle_between(sphere.normal_at(d)).to_degrees();
        assert!(angle < 0.01, "analytic normal off by {angle} degrees");
        // The ridges tilt the normal well away from the radial direction somewhere.
        let tilted = (0..1000).any(|k| {
            let d = Vec3::new((k as f32 * 0.37).sin(), (k as f32 * 0.73).cos(), 0.5).normalize();
            sphere.normal_at(d).angle_between(d).to_degrees() > 20.0
        });
        assert!(tilted);
    }

    #[test]
    fn computed_vertex_normals_agree_with_analytic_normals() {
        // The full demo size: the figure the issue asks for, and cheap enough (seconds) for a test.
        let mut mesh = BumpySphere::default().mesh(4_000_000);
        assert!(mesh.topology().is_closed_manifold());
        let analytic = mesh.normals.clone().unwrap();
        mesh.compute_normals(NormalWeighting::Angle);
        let worst = analytic
            .iter()
            .zip(mesh.normals.as_ref().unwrap())
            .map(|(a, b)| a.angle_between(*b).to_degrees())
            .fold(0.0f32, f32::max);
        eprintln!("worst vertex normal: {worst} degrees");
        assert!(worst < 0.5, "worst vertex normal is {worst} degrees from the analytic normal");
    }
}
