//! lodbake-procedural: test and demo meshes generated in code, with no download, whose exact normals
//! are known in closed form.
//!
//! In: a triangle budget. Out: a [`lodbake_mesh::Mesh`] (positions, analytic vertex normals, and UVs for
//! the plane) plus the analytic surface itself, so that later stages can be checked against ground
//! truth: [`BumpySphere::normal_at`] and [`ReliefPlane::normal_at`] give the true normal anywhere.
//! Also [`unit_cube`], the smallest closed mesh of hard creases.
//!
//! Both surfaces are sums of sine waves ("ridges") of several frequencies: smooth, so the analytic normal
//! is exact everywhere, and detailed enough that a 500-triangle version visibly loses them.

mod bumpy_sphere;
mod cube;
mod relief_plane;

pub use bumpy_sphere::BumpySphere;
pub use cube::unit_cube;
pub use relief_plane::ReliefPlane;

use glam::Vec3;

/// One ridge pattern: `amplitude * sin(frequency * dot(direction, p) + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wave {
    /// Unit direction across the ridges.
    pub direction: Vec3,
    /// Radians per object unit along `direction`.
    pub frequency: f32,
    /// Object units.
    pub amplitude: f32,
    /// Radians.
    pub phase: f32,
}

impl Wave {
    fn new(direction: [f32; 3], frequency: f32, amplitude: f32, phase: f32) -> Wave {
        Wave { direction: Vec3::from(direction).normalize(), frequency, amplitude, phase }
    }

    /// The wave's value at `p`.
    pub fn value(&self, p: Vec3) -> f32 {
        self.amplitude * (self.frequency * self.direction.dot(p) + self.phase).sin()
    }

    /// The wave's gradient at `p` (in all three dimensions).
    pub fn gradient(&self, p: Vec3) -> Vec3 {
        self.direction
            * (self.amplitude * self.frequency * (self.frequency * self.direction.dot(p) + self.phase).cos())
    }
}

/// Sum of the waves' values and of their gradients at `p`.
fn sum_waves(waves: &[Wave], p: Vec3) -> (f32, Vec3) {
    waves.iter().fold((0.0, Vec3::ZERO), |(v, g), w| (v + w.value(p), g + w.gradient(p)))
}
