//! The tangent frame (T, B, N) at a point, rebuilt from a vertex's (or an interpolated) normal and
//! TANGENT attribute, and the two changes of basis the baker and the renderer need.
//!
//! Convention (docs/CONVENTIONS.md): T along increasing u, B = w * cross(N, T) towards the top of the
//! image (decreasing glTF v), N outwards. A tangent-space vector (x, y, z) is x T + y B + z N.

use glam::{Mat3, Vec3, Vec4};

/// An orthonormal tangent frame: the columns of the TBN matrix of the seed material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentFrame {
    /// Unit tangent, along increasing u.
    pub t: Vec3,
    /// Unit bitangent, towards decreasing glTF v (the top of the image): `w * cross(n, t)`.
    pub b: Vec3,
    /// Unit normal, outwards.
    pub n: Vec3,
}

impl TangentFrame {
    /// Object-space vector to tangent space: the transpose of the TBN matrix is its inverse because the
    /// frame is orthonormal (the seed's shortcut), so this is three dot products.
    pub fn to_tangent_space(&self, object: Vec3) -> Vec3 {
        Vec3::new(self.t.dot(object), self.b.dot(object), self.n.dot(object))
    }

    /// Tangent-space vector (x along T, y along B, z along N) to object space: TBN times the vector.
    pub fn to_object_space(&self, tangent: Vec3) -> Vec3 {
        self.t * tangent.x + self.b * tangent.y + self.n * tangent.z
    }

    /// The TBN matrix, columns T, B, N: object = matrix * tangent-space.
    pub fn matrix(&self) -> Mat3 {
        Mat3::from_cols(self.t, self.b, self.n)
    }

    /// The handedness w that rebuilds `b` from `n` and `t`: +1 or -1.
    pub fn handedness(&self) -> f32 {
        if self.n.cross(self.t).dot(self.b) < 0.0 { -1.0 } else { 1.0 }
    }
}

/// The frame of a vertex from its normal and its TANGENT attribute (xyz tangent, w handedness).
///
/// Both may be interpolated across a triangle, hence neither unit nor orthogonal: the normal is
/// normalised, the tangent is made orthogonal to it (Gram-Schmidt, `t - n (n . t)`) and normalised, and
/// only the sign of w is used, so the result is always orthonormal. A tangent parallel to the normal (or
/// zero) gets [`fallback_tangent`]'s direction; a zero normal becomes +Z, so the call never fails.
pub fn frame_from_vertex(normal: Vec3, tangent: Vec4) -> TangentFrame {
    let n = normal.try_normalize().unwrap_or(Vec3::Z);
    let t = orthogonal_tangent(n, tangent.truncate()).unwrap_or_else(|| fallback_tangent(n).truncate());
    let w = if tangent.w < 0.0 { -1.0 } else { 1.0 };
    TangentFrame { t, b: w * n.cross(t), n }
}

/// `t` made orthogonal to the unit normal `n` and normalised; `None` when nothing of it is left.
pub(crate) fn orthogonal_tangent(n: Vec3, t: Vec3) -> Option<Vec3> {
    (t - n * n.dot(t)).try_normalize()
}

/// The frame written where the UVs say nothing (zero UV or position area, no usable neighbour): a
/// deterministic unit vector perpendicular to the normal (Duff et al. 2017's branchless basis, which
/// gives T = +X for N = +Z) with w = +1. It depends on the normal alone, so it is stable: the same
/// normal always gets the same frame. A zero normal gets T = +X.
pub fn fallback_tangent(normal: Vec3) -> Vec4 {
    match normal.try_normalize() {
        Some(n) => n.any_orthonormal_pair().0.extend(1.0),
        None => Vec4::new(1.0, 0.0, 0.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_orthonormal(f: &TangentFrame) {
        let m = f.matrix();
        let identity = m.transpose() * m;
        assert!(identity.abs_diff_eq(Mat3::IDENTITY, 1e-6), "{f:?}");
    }

    #[test]
    fn frame_of_an_interpolated_tangent_is_orthonormal_and_keeps_handedness() {
        let f = frame_from_vertex(Vec3::new(0.0, 0.0, 2.0), Vec4::new(1.0, 0.0, 0.5, -1.0));
        assert_orthonormal(&f);
        assert!((f.t - Vec3::X).length() < 1e-6);
        assert!((f.b + Vec3::Y).length() < 1e-6, "w = -1 flips B = cross(N, T) = +Y");
        assert_eq!(f.handedness(), -1.0);
    }

    #[test]
    fn tangent_object_tangent_round_trip_is_identity() {
        let f = frame_from_vertex(Vec3::new(0.3, -0.5, 0.8), Vec4::new(0.2, 0.9, 0.1, 1.0));
        assert_orthonormal(&f);
        for v in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.3, -0.7, 0.64)] {
            assert!((f.to_tangent_space(f.to_object_space(v)) - v).length() < 1e-6);
            assert!((f.to_object_space(f.to_tangent_space(v)) - v).length() < 1e-6);
        }
        // The normal itself is (0, 0, 1) in tangent space: the light blue of normal maps.
        assert!((f.to_tangent_space(f.n) - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn tangent_along_the_normal_falls_back_to_a_perpendicular() {
        let f = frame_from_vertex(Vec3::Z, Vec4::new(0.0, 0.0, 3.0, 1.0));
        assert_eq!(f.t, Vec3::X);
        assert_eq!(f.b, Vec3::Y);
        for n in [Vec3::X, -Vec3::Z, Vec3::new(1.0, 2.0, -3.0).normalize()] {
            let t = fallback_tangent(n);
            assert!(t.truncate().dot(n).abs() < 1e-6 && (t.truncate().length() - 1.0).abs() < 1e-6);
            assert_eq!(t.w, 1.0);
        }
    }
}
