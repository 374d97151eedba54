//! What one triangle's UV layout says about the surface: the seed material's tangent T = dp/du and
//! bitangent B (towards the top of the image), its handedness, or why it says nothing.
//!
//! Solving p2 - p1 = (u2 - u1) T + (v2 - v1) B, p3 - p1 = (u3 - u1) T + (v3 - v1) B gives the seed's
//!   T = ((v3-v1)(p2-p1) - (v2-v1)(p3-p1)) / ((u2-u1)(v3-v1) - (v2-v1)(u3-u1)),
//!   B = ((u3-u1)(p2-p1) - (u2-u1)(p3-p1)) / ((v2-v1)(u3-u1) - (u2-u1)(v3-v1)).
//! The seed writes v upwards; glTF's v grows downwards, so the formulas are applied to v' = 1 - v, whose
//! differences are exactly -(v_j - v_i): B then points to decreasing glTF v as CONVENTIONS.md requires.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// How a triangle's UVs relate to its surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum UvLayout {
    /// Counter-clockwise in (u, 1 - v) as in space: w = +1.
    Regular,
    /// Mirrored in UV space (clockwise in (u, 1 - v)): w = -1.
    Mirrored,
    /// The UVs are collinear or coincide: no direction in the image to follow.
    ZeroUvArea,
    /// The positions are collinear or coincide (checked first: such a triangle has no surface at all).
    ZeroPositionArea,
}

/// One triangle's UV directions. `t` and `b` are unit vectors (zero for the two zero-area layouts).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriangleUvFrame {
    pub t: Vec3,
    pub b: Vec3,
    /// The interior angle at each corner, radians (zero for the zero-area layouts): the per-vertex
    /// average's weights, computed here where the corners' positions are at hand.
    pub corner_angles: [f32; 3],
    pub layout: UvLayout,
}

/// A triangle is taken as flat when the sine of the angle between its two edges (in space or in UV
/// space) is below this, i.e. within float rounding of collinear; exactly coincident corners count too.
const COLLINEAR_SINE: f32 = f32::EPSILON;

/// The UV frame of every triangle, in triangle order.
pub(crate) fn triangle_uv_frames(positions: &[Vec3], uvs: &[Vec2], indices: &[u32]) -> Vec<TriangleUvFrame> {
    indices
        .par_chunks_exact(3)
        .map(|tri| {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
            triangle_uv_frame([positions[a], positions[b], positions[c]], [uvs[a], uvs[b], uvs[c]])
        })
        .collect()
}

/// The seed's T and B of one triangle, normalised. Their lengths (|dp/du|, |dp/dv|) are dropped: only
/// directions are averaged at vertices, so that a triangle with a tiny UV extent does not outweigh its
/// neighbours; the common denominator then only contributes its sign (the handedness), and dividing by
/// it, which overflows for nearly flat UV triangles, is skipped.
fn triangle_uv_frame(p: [Vec3; 3], uv: [Vec2; 3]) -> TriangleUvFrame {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    if e1.cross(e2).length() <= COLLINEAR_SINE * e1.length() * e2.length() {
        return TriangleUvFrame::flat(UvLayout::ZeroPositionArea);
    }
    let (du2, du3) = (uv[1].x - uv[0].x, uv[2].x - uv[0].x);
    // v' = 1 - v: differences negate exactly.
    let (dv2, dv3) = (uv[0].y - uv[1].y, uv[0].y - uv[2].y);
    let denominator = du2 * dv3 - dv2 * du3;
    let uv_edge_lengths = Vec2::new(du2, dv2).length() * Vec2::new(du3, dv3).length();
    if denominator.abs() <= COLLINEAR_SINE * uv_edge_lengths {
        return TriangleUvFrame::flat(UvLayout::ZeroUvArea);
    }
    let sign = denominator.signum();
    // The seed's B denominator is the negated T denominator: B = ((u2-u1)(p3-p1) - (u3-u1)(p2-p1)) / d.
    let t = ((e1 * dv3 - e2 * dv2) * sign).normalize();
    let b = ((e2 * du2 - e1 * du3) * sign).normalize();
    let layout = if sign > 0.0 { UvLayout::Regular } else { UvLayout::Mirrored };
    let angle_0 = e1.angle_between(e2);
    let angle_1 = (p[2] - p[1]).angle_between(-e1);
    let corner_angles = [angle_0, angle_1, (std::f32::consts::PI - angle_0 - angle_1).max(0.0)];
    TriangleUvFrame { t, b, corner_angles, layout }
}

impl TriangleUvFrame {
    fn flat(layout: UvLayout) -> TriangleUvFrame {
        TriangleUvFrame { t: Vec3::ZERO, b: Vec3::ZERO, corner_angles: [0.0; 3], layout }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A triangle in the z = 0 plane, facing +Z, with glTF UVs u = x, v = 1 - y (image top at +y).
    fn upright() -> ([Vec3; 3], [Vec2; 3]) {
        let p = [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0)];
        (p, p.map(|p| Vec2::new(p.x, 1.0 - p.y)))
    }

    #[test]
    fn upright_uvs_give_t_along_x_and_b_towards_the_image_top() {
        let (p, uv) = upright();
        let f = triangle_uv_frame(p, uv);
        assert_eq!(f.layout, UvLayout::Regular);
        assert!((f.t - Vec3::X).length() < 1e-6 && (f.b - Vec3::Y).length() < 1e-6, "{f:?}");
    }

    #[test]
    fn mirrored_u_flips_t_and_the_layout() {
        let (p, uv) = upright();
        let f = triangle_uv_frame(p, uv.map(|uv| Vec2::new(1.0 - uv.x, uv.y)));
        assert_eq!(f.layout, UvLayout::Mirrored);
        assert!((f.t + Vec3::X).length() < 1e-6 && (f.b - Vec3::Y).length() < 1e-6, "{f:?}");
    }

    #[test]
    fn directions_are_the_seed_formulas_applied_to_u_and_one_minus_v() {
        let p = [Vec3::new(0.1, 0.2, 0.3), Vec3::new(1.3, -0.4, 0.7), Vec3::new(0.2, 1.1, -0.5)];
        for uv in [
            [Vec2::new(0.1, 0.9), Vec2::new(0.6, 0.7), Vec2::new(0.3, 0.2)],
            [Vec2::new(0.6, 0.7), Vec2::new(0.1, 0.9), Vec2::new(0.3, 0.2)],
        ] {
            // The seed's T and B, literally, on (u, 1 - v).
            let [(u1, v1), (u2, v2), (u3, v3)] = uv.map(|t| (t.x, 1.0 - t.y));
            let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
            let t = ((v3 - v1) * e1 - (v2 - v1) * e2) / ((u2 - u1) * (v3 - v1) - (v2 - v1) * (u3 - u1));
            let b = ((u3 - u1) * e1 - (u2 - u1) * e2) / ((v2 - v1) * (u3 - u1) - (u2 - u1) * (v3 - v1));
            let f = triangle_uv_frame(p, uv);
            assert!((f.t - t.normalize()).length() < 1e-6 && (f.b - b.normalize()).length() < 1e-6, "{f:?}");
            // p2 - p1 = (u2 - u1) T + (v2' - v1') B: the solution reproduces the edges.
            assert!((e1 - ((u2 - u1) * t + (v2 - v1) * b)).length() < 1e-5);
            let sum: f32 = f.corner_angles.iter().sum();
            assert!((sum - std::f32::consts::PI).abs() < 1e-6);
        }
    }

    #[test]
    fn flat_triangles_are_classified() {
        let (p, uv) = upright();
        let line = [Vec2::ZERO, Vec2::new(0.5, 0.5), Vec2::ONE];
        assert_eq!(triangle_uv_frame(p, line).layout, UvLayout::ZeroUvArea);
        assert_eq!(triangle_uv_frame(p, [uv[0]; 3]).layout, UvLayout::ZeroUvArea);
        let collinear = [Vec3::ZERO, Vec3::X, Vec3::X * 3.0];
        assert_eq!(triangle_uv_frame(collinear, uv).layout, UvLayout::ZeroPositionArea);
        assert_eq!(triangle_uv_frame([p[0]; 3], line).layout, UvLayout::ZeroPositionArea);
    }
}
