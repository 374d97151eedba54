//! The low mesh as the bake sees it: per triangle, UVs, corners, vertex normals and tangents, and the
//! interpolated surface point and orthonormal (T, B, N) frame at any barycentric position.

use crate::BakeError;
use glam::{Vec2, Vec3, Vec4};
use lodbake_mesh::Mesh;

/// A point of the low surface with its tangent frame, as used for one ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Object-space position on the (flat) low triangle.
    pub position: Vec3,
    /// Interpolated vertex normal, unit, outwards.
    pub normal: Vec3,
    /// Interpolated tangent, Gram-Schmidt orthogonalised against `normal`, unit.
    pub tangent: Vec3,
    /// `w * cross(normal, tangent)` (docs/CONVENTIONS.md): towards the top of the image.
    pub bitangent: Vec3,
}

impl SurfacePoint {
    /// Object-space direction `n` in this point's (T, B, N) frame.
    pub fn to_tangent_space(&self, n: Vec3) -> Vec3 {
        Vec3::new(n.dot(self.tangent), n.dot(self.bitangent), n.dot(self.normal))
    }

    /// Tangent-space direction `n` back in object space.
    pub fn to_object_space(&self, n: Vec3) -> Vec3 {
        self.tangent * n.x + self.bitangent * n.y + self.normal * n.z
    }
}

/// One low triangle, with everything interpolation needs in one cache line or two.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LowTriangle {
    pub uv: [Vec2; 3],
    pub position: [Vec3; 3],
    pub normal: [Vec3; 3],
    pub tangent: [Vec4; 3],
}

/// A point of the low surface where a sample's rays start: what [`SurfacePoint`] has without the
/// tangent frame, which only the texel's centre needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SamplePoint {
    /// Object-space position on the (flat) low triangle.
    pub position: Vec3,
    /// Interpolated vertex normal, unit, outwards.
    pub normal: Vec3,
}

impl LowTriangle {
    /// The sample point at barycentrics `b` (weights of corners 0, 1, 2, summing to 1): the position
    /// and normal of [`LowTriangle::point`], without the tangent it interpolates and orthogonalises
    /// (a 2048^2 bake's 4 samples a texel are 17M points; its frames, one a texel, 4M).
    pub(crate) fn sample(&self, b: Vec3) -> SamplePoint {
        let lerp3 = |v: &[Vec3; 3]| v[0] * b.x + v[1] * b.y + v[2] * b.z;
        let normal = lerp3(&self.normal).try_normalize().unwrap_or_else(|| {
            let [p0, p1, p2] = self.position;
            (p1 - p0).cross(p2 - p0).try_normalize().unwrap_or(Vec3::Z)
        });
        SamplePoint { position: lerp3(&self.position), normal }
    }

    /// The surface point at barycentrics `b` (weights of corners 0, 1, 2, summing to 1).
    pub(crate) fn point(&self, b: Vec3) -> SurfacePoint {
        let SamplePoint { position, normal } = self.sample(b);
        let t4 = self.tangent[0] * b.x + self.tangent[1] * b.y + self.tangent[2] * b.z;
        let t = t4.truncate();
        let tangent =
            (t - normal * normal.dot(t)).try_normalize().unwrap_or_else(|| normal.any_orthonormal_vector());
        let handedness = if t4.w < 0.0 { -1.0 } else { 1.0 };
        SurfacePoint { position, normal, tangent, bitangent: handedness * normal.cross(tangent) }
    }

    /// Twice the signed UV area: positive for counter-clockwise in (u, v) with v downwards.
    pub(crate) fn uv_area2(&self) -> f32 {
        let [a, b, c] = self.uv;
        (b - a).perp_dot(c - a)
    }
}

/// Checks that `low` carries what a bake needs and gathers its triangles.
pub(crate) fn low_triangles(low: &Mesh) -> Result<Vec<LowTriangle>, BakeError> {
    low.validate().map_err(|source| BakeError::InvalidMesh { mesh: crate::Which::Low, source })?;
    let uvs = low.uvs.as_ref().ok_or(BakeError::MissingAttribute {
        attribute: "UVs (TEXCOORD_0)",
        hint: "run `lodbake uv` first",
    })?;
    let normals = low.normals.as_ref().ok_or(BakeError::MissingAttribute {
        attribute: "normals",
        hint: "the tangent frames need them (`lodbake tangents` computes both)",
    })?;
    let tangents = low
        .tangents
        .as_ref()
        .ok_or(BakeError::MissingAttribute { attribute: "tangents", hint: "run `lodbake tangents` first" })?;
    Ok(low
        .triangles()
        .map(|tri| {
            let at = |i: usize| tri[i] as usize;
            LowTriangle {
                uv: [0, 1, 2].map(|i| uvs[at(i)]),
                position: [0, 1, 2].map(|i| low.positions[at(i)]),
                normal: [0, 1, 2].map(|i| normals[at(i)]),
                tangent: [0, 1, 2].map(|i| tangents[at(i)]),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_follows_handedness() {
        let tri = LowTriangle {
            uv: [Vec2::ZERO, Vec2::X, Vec2::Y],
            position: [Vec3::ZERO, Vec3::X, Vec3::Y],
            normal: [Vec3::Z, Vec3::new(0.2, 0.0, 1.0).normalize(), Vec3::Z],
            tangent: [Vec4::new(1.0, 0.0, 0.3, -1.0); 3],
        };
        let p = tri.point(Vec3::new(0.2, 0.5, 0.3));
        assert!((p.position - Vec3::new(0.5, 0.3, 0.0)).length() < 1e-6);
        for v in [p.normal, p.tangent, p.bitangent] {
            assert!((v.length() - 1.0).abs() < 1e-5);
        }
        assert!(p.normal.dot(p.tangent).abs() < 1e-6 && p.normal.dot(p.bitangent).abs() < 1e-6);
        // w = -1 mirrors B: cross(N, T) points along +Y here, B must point along -Y.
        assert!(p.bitangent.y < -0.9, "{:?}", p.bitangent);
        let n = Vec3::new(0.3, -0.4, 0.866).normalize();
        assert!((p.to_object_space(p.to_tangent_space(n)) - n).length() < 1e-5);
    }
}
