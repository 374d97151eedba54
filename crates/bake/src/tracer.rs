//! The high mesh as a ray target: an obvhs CWBVH (8-wide compressed BVH, its fastest CPU traversal) over
//! its triangles, stored in BVH order so that a leaf's triangles are contiguous and no index indirection
//! is paid per intersection; a hit returns the distance, the interpolated high vertex normal and where on
//! which triangle it lies (for material lookups), and occlusion rays stop at the first triangle met.

use crate::BakeError;
use glam::{Vec3, Vec3A};
use lodbake_mesh::{Mesh, NormalWeighting};
use obvhs::{
    BvhBuildParams,
    cwbvh::{CwBvh, builder::build_cwbvh},
    ray::{Ray, RayHit},
    rt_triangle::RtTriangle,
};
use std::borrow::Cow;
use std::time::Duration;

/// A ray hit on the high surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hit {
    /// Distance along the (unit) ray direction.
    pub t: f32,
    /// Interpolated high vertex normal at the hit, unit.
    pub normal: Vec3,
    /// The hit triangle's unit geometric normal (counter-clockwise winding).
    pub face_normal: Vec3,
    /// The hit triangle's index in the high mesh as given (`indices` / 3).
    pub triangle: u32,
    /// Weights of the triangle's corners 0, 1, 2 at the hit.
    pub barycentrics: Vec3,
}

pub(crate) struct HighMesh {
    bvh: CwBvh,
    /// Triangles in `bvh.primitive_indices` order.
    triangles: Vec<RtTriangle>,
    /// Vertex indices of `triangles`, same order.
    corners: Vec<[u32; 3]>,
    normals: Vec<Vec3>,
    /// Whether the high mesh came without normals and they were computed (angle-weighted).
    pub normals_computed: bool,
    diagonal: f32,
}

impl HighMesh {
    /// Checks `high` (indices, finite values, some non-degenerate triangle) and builds the BVH.
    pub(crate) fn build(high: &Mesh) -> Result<HighMesh, BakeError> {
        high.validate().map_err(|source| BakeError::InvalidMesh { mesh: crate::Which::High, source })?;
        let normals = match &high.normals {
            Some(n) => Cow::Borrowed(n),
            None => {
                let mut copy = Mesh::new(high.positions.clone(), high.indices.clone());
                copy.compute_normals(NormalWeighting::Angle);
                Cow::Owned(copy.normals.expect("just computed"))
            }
        };
        let positions = &high.positions;
        let triangles: Vec<RtTriangle> = high
            .triangles()
            .map(|[a, b, c]| {
                let p = |i: u32| Vec3A::from(positions[i as usize]);
                RtTriangle::new(p(a), p(b), p(c))
            })
            .collect();
        // fastest_build (PLOC, minimal search radius, one triangle per leaf, no reinsertion): on the 4M
        // bumpy sphere it takes 1.9 CPU s against fast_build's 2.8, and the bake's 10.7M rays cost the same
        // CPU time with either (5.1 s; bake_4m bench, single-threaded build).
        let bvh = build_cwbvh(&triangles, BvhBuildParams::fastest_build(), &mut Duration::default());
        let triangles = bvh.primitive_indices.iter().map(|&i| triangles[i as usize]).collect();
        let corners = bvh.primitive_indices.iter().map(|&i| high.triangle(i as usize)).collect();
        Ok(HighMesh {
            bvh,
            triangles,
            corners,
            normals_computed: high.normals.is_none(),
            normals: normals.into_owned(),
            diagonal: high.bounds().diagonal(),
        })
    }

    /// The nearest hit along `origin + t * direction`, t in [0, t_max]; `direction` is unit.
    pub(crate) fn trace(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<Hit> {
        // `+ 0.0` turns -0.0 into +0.0: obvhs picks the child order from the direction's sign test
        // (`d < 0`) but the slab test from its inverse (-inf for -0.0), and the two disagree on -0.0,
        // so such a ray (the negated normal of an axis-aligned plane) misses everything.
        let ray = Ray::new(origin.into(), (direction + Vec3::ZERO).into(), 0.0, t_max);
        let mut hit = RayHit::none();
        if !self.bvh.ray_traverse(ray, &mut hit, |ray, id| self.triangles[id].intersect(ray)) {
            return None;
        }
        let id = hit.primitive_id as usize;
        let triangle = &self.triangles[id];
        // RtTriangle's barycentrics are the weights of corners 1 and 2 (the Möller-Trumbore u, v).
        let uv = triangle.compute_barycentric(&ray);
        let barycentrics = Vec3::new(1.0 - uv.x - uv.y, uv.x, uv.y);
        let [a, b, c] = self.corners[id].map(|i| self.normals[i as usize]);
        let face_normal = Vec3::from(triangle.compute_normal()).try_normalize().unwrap_or(Vec3::Z);
        let normal = (a * barycentrics.x + b * barycentrics.y + c * barycentrics.z)
            .try_normalize()
            .unwrap_or(face_normal);
        let triangle = self.bvh.primitive_indices[id];
        Some(Hit { t: hit.t, normal, face_normal, triangle, barycentrics })
    }

    /// Whether anything of the high surface lies along `origin + t * direction`, t in [0, t_max]
    /// (`direction` unit): an any-hit traversal, cheaper than [`HighMesh::trace`].
    pub(crate) fn occluded(&self, origin: Vec3, direction: Vec3, t_max: f32) -> bool {
        let ray = Ray::new(origin.into(), (direction + Vec3::ZERO).into(), 0.0, t_max);
        !self.bvh.ray_traverse_miss(ray, |ray, id| self.triangles[id].intersect(ray))
    }

    /// Length of the high mesh's bounding-box diagonal, object units.
    pub(crate) fn diagonal(&self) -> f32 {
        self.diagonal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hit_normal_interpolates_the_right_corners() {
        // One triangle in z = 0 whose corners carry different normals; hit it near corner 1.
        let mut mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        let tilted = [Vec3::Z, Vec3::new(1.0, 0.0, 1.0).normalize(), Vec3::new(0.0, 1.0, 1.0).normalize()];
        mesh.normals = Some(tilted.to_vec());
        let high = HighMesh::build(&mesh).unwrap();
        // -Z is (-0, -0, -1): the sign of zero must not matter.
        let hit = high.trace(Vec3::new(0.9, 0.05, 1.0), -Vec3::Z, 2.0).unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        let expected = (tilted[0] * 0.05 + tilted[1] * 0.9 + tilted[2] * 0.05).normalize();
        assert!(hit.normal.distance(expected) < 1e-5, "{:?} vs {expected:?}", hit.normal);
        assert_eq!(high.trace(Vec3::new(0.9, 0.05, 1.0), -Vec3::Z, 0.5), None);
        assert_eq!(high.trace(Vec3::new(0.9, 0.9, 1.0), -Vec3::Z, 2.0), None);
        assert_eq!((hit.triangle, hit.face_normal), (0, Vec3::Z));
        assert!((hit.barycentrics - Vec3::new(0.05, 0.9, 0.05)).length() < 1e-5);
        assert!(high.occluded(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 2.0));
        assert!(!high.occluded(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 0.5));
        assert!(!high.occluded(Vec3::new(0.2, 0.2, 1.0), Vec3::Z, 2.0));
    }
}
