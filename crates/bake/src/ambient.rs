//! Ambient occlusion of the high surface at a hit: the cosine-weighted fraction of the hemisphere above
//! the surface from which nothing of the high mesh is seen within a distance. That is the integral a
//! renderer's ambient term assumes: 1 on an open plane, the view factor to the opening inside a box.
//!
//! Rays are stratified on a k x k grid of the unit square when the count is a square (plain jitter
//! otherwise), mapped to the hemisphere by Malley's method (uniform on the disc, lifted), and drawn from
//! a counter-based hash of (seed, key, ray): the same hit gives the same value on any thread.

use crate::sampling::{mix, unit};
use crate::tracer::{HighMesh, Hit};
use glam::Vec3;

/// How ambient occlusion rays are cast.
pub(crate) struct AmbientOcclusion {
    rays: u32,
    /// Side of the stratification grid when `rays` is a perfect square, 0 otherwise.
    grid: u32,
    /// Occluders farther than this, object units, do not count.
    distance: f32,
    seed: u64,
}

impl AmbientOcclusion {
    /// `rays` >= 1 per hit; `distance` > 0, object units.
    pub(crate) fn new(rays: u32, distance: f32, seed: u64) -> AmbientOcclusion {
        let k = (rays as f64).sqrt().round() as u32;
        AmbientOcclusion { rays, grid: if k * k == rays { k } else { 0 }, distance, seed }
    }

    /// Rays cast per hit.
    pub(crate) fn rays(&self) -> u32 {
        self.rays
    }

    /// The unoccluded fraction in [0, 1] at `hit` (reached at `position`), `key` naming the hit (texel
    /// and sample) for the random stream.
    ///
    /// The hemisphere is the geometric face's, turned to the side of the interpolated normal: on a flat
    /// face it is exact, and no ray starts into the surface it leaves. Rays start a hair off the face
    /// (1e-5 of the high mesh's diagonal) so that they cannot hit it.
    pub(crate) fn at(&self, high: &HighMesh, hit: &Hit, position: Vec3, key: u64) -> f32 {
        let up = if hit.face_normal.dot(hit.normal) < 0.0 { -hit.face_normal } else { hit.face_normal };
        let (tangent, bitangent) = up.any_orthonormal_pair();
        let origin = position + up * (high.diagonal() * 1e-5);
        let stream = mix(self.seed ^ mix(key.wrapping_mul(0xA24B_AED4_963E_E407)));
        let mut open = 0u32;
        for r in 0..self.rays {
            let bits = mix(stream ^ r as u64);
            let jitter = (unit(bits), unit(bits >> 32));
            let (x, y) = if self.grid > 0 {
                let g = self.grid as f32;
                (((r % self.grid) as f32 + jitter.0) / g, ((r / self.grid) as f32 + jitter.1) / g)
            } else {
                jitter
            };
            let radius = x.sqrt();
            let angle = std::f32::consts::TAU * y;
            let lift = (1.0 - x).max(0.0).sqrt();
            let direction =
                (tangent * (radius * angle.cos()) + bitangent * (radius * angle.sin()) + up * lift)
                    .normalize();
            if !high.occluded(origin, direction, self.distance) {
                open += 1;
            }
        }
        open as f32 / self.rays as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::Mesh;

    /// A unit open box: the floor z = 0 and four walls to z = 1, all facing inwards, and under the floor
    /// its outside face, facing down.
    fn open_box() -> Mesh {
        let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
        let quads = [
            [p(0., 0., 0.), p(1., 0., 0.), p(1., 1., 0.), p(0., 1., 0.)], // floor, +z
            [p(0., 0., 0.), p(0., 0., 1.), p(1., 0., 1.), p(1., 0., 0.)], // y = 0 wall, +y
            [p(1., 1., 0.), p(1., 1., 1.), p(0., 1., 1.), p(0., 1., 0.)], // y = 1 wall, -y
            [p(0., 1., 0.), p(0., 1., 1.), p(0., 0., 1.), p(0., 0., 0.)], // x = 0 wall, +x
            [p(1., 0., 0.), p(1., 0., 1.), p(1., 1., 1.), p(1., 1., 0.)], // x = 1 wall, -x
            [p(0., 0., -0.01), p(0., 1., -0.01), p(1., 1., -0.01), p(1., 0., -0.01)], // outside, -z
        ];
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        for q in quads {
            let base = positions.len() as u32;
            positions.extend(q);
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
        Mesh::new(positions, indices)
    }

    /// View factor from a point to a parallel a x b rectangle at height 1 whose corner is straight above
    /// it (the classic differential-area-to-rectangle formula).
    fn corner_rectangle(a: f64, b: f64) -> f64 {
        let term = |a: f64, b: f64| a / (1.0 + a * a).sqrt() * (b / (1.0 + a * a).sqrt()).atan();
        (term(a, b) + term(b, a)) / std::f64::consts::TAU
    }

    fn occlusion_at(high: &HighMesh, origin: Vec3, direction: Vec3, rays: u32) -> f32 {
        let hit = high.trace(origin, direction, 10.0).expect("the probe hits the box");
        let position = origin + direction * hit.t;
        AmbientOcclusion::new(rays, 10.0, 7).at(high, &hit, position, 0)
    }

    #[test]
    fn open_box_matches_the_view_factors_to_its_opening() {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mesh = open_box();
            let high = pool.install(|| HighMesh::build(&mesh).unwrap());
            let down = -Vec3::Z;
            // Floor centre: four 0.5 x 0.5 rectangles of the opening.
            let centre = occlusion_at(&high, Vec3::new(0.5, 0.5, 0.5), down, 4096);
            let expected = 4.0 * corner_rectangle(0.5, 0.5);
            assert!((centre as f64 - expected).abs() < 0.05, "centre {centre} vs {expected}");
            // Near the inner corner (0, 0): the whole 1 x 1 opening has its corner above it.
            let corner = occlusion_at(&high, Vec3::new(1e-3, 1e-3, 0.5), down, 4096);
            let expected = corner_rectangle(1.0, 1.0);
            assert!((corner as f64 - expected).abs() < 0.05, "corner {corner} vs {expected}");
            // The outside face under the floor: nothing below it.
            let outside = occlusion_at(&high, Vec3::new(0.5, 0.5, -0.5), Vec3::Z, 256);
            assert_eq!(outside, 1.0);
        }
    }
}
