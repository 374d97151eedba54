//! L2 texture stretch (Sander, Snyder, Gortler & Hoppe, "Texture Mapping Progressive Meshes", 2001):
//! how much a unit step in the texture moves on the surface, averaged over directions. For the affine
//! map S from a triangle's UVs to its positions, with Jacobian columns Ss = ∂q/∂u and St = ∂q/∂v,
//! L2 = sqrt((Ss·Ss + St·St) / 2), the RMS of its singular values. The mesh figure is the
//! surface-area-weighted RMS, sqrt(Σ L2² A3d / Σ A3d); both are multiplied by sqrt(Σ A_uv / Σ A3d), which
//! removes the atlas's global scale, so 1.0 means every triangle is mapped isometrically at one shared
//! texel density and anything above measures stretch or uneven density.

use glam::DVec3;
use lodbake_mesh::{Mesh, Vec2};

/// Stretch figures of a mesh's UVs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Stretch {
    /// Sander's mesh L2 stretch (area-weighted RMS), normalised: ≥ 1, 1 = no stretch.
    pub mean_l2: f64,
    /// Largest normalised per-triangle L2 stretch.
    pub max_l2: f64,
    /// Triangles with surface area but zero UV area: infinitely stretched, left out of the figures above.
    pub degenerate_uv_triangles: usize,
}

/// The L2 stretch of `mesh` under `uvs` (one per vertex).
pub(crate) fn l2_stretch(mesh: &Mesh, uvs: &[Vec2]) -> Stretch {
    let mut weighted_squares = 0.0; // Σ L2² A3d
    let mut max_squared: f64 = 0.0;
    let (mut area_3d, mut area_uv) = (0.0, 0.0);
    let mut degenerate_uv_triangles = 0;
    for tri in mesh.triangles() {
        let q = tri.map(|i| mesh.positions[i as usize].as_dvec3());
        let p = tri.map(|i| uvs[i as usize].as_dvec2());
        let a3 = 0.5 * (q[1] - q[0]).cross(q[2] - q[0]).length();
        if a3 == 0.0 {
            continue;
        }
        let signed2 = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        if signed2 == 0.0 {
            degenerate_uv_triangles += 1;
            continue;
        }
        // Sander et al. (2001) eq. 2 with A = signed2 / 2; the sign cancels in the squares below.
        let ss: DVec3 =
            (q[0] * (p[1].y - p[2].y) + q[1] * (p[2].y - p[0].y) + q[2] * (p[0].y - p[1].y)) / signed2;
        let st: DVec3 =
            (q[0] * (p[2].x - p[1].x) + q[1] * (p[0].x - p[2].x) + q[2] * (p[1].x - p[0].x)) / signed2;
        let l2_squared = 0.5 * (ss.length_squared() + st.length_squared());
        weighted_squares += l2_squared * a3;
        max_squared = max_squared.max(l2_squared);
        area_3d += a3;
        area_uv += 0.5 * signed2.abs();
    }
    if area_3d == 0.0 {
        return Stretch { mean_l2: 0.0, max_l2: 0.0, degenerate_uv_triangles };
    }
    let scale_squared = area_uv / area_3d;
    Stretch {
        mean_l2: (weighted_squares / area_3d * scale_squared).sqrt(),
        max_l2: (max_squared * scale_squared).sqrt(),
        degenerate_uv_triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::Vec3;

    fn two_triangles() -> Mesh {
        // Two unit right triangles side by side in the z = 0 plane.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0)];
        Mesh::new(p, vec![0, 1, 2, 1, 3, 4])
    }

    #[test]
    fn scaled_rotated_copy_has_no_stretch() {
        let m = two_triangles();
        let (s, c) = (0.3f32.sin(), 0.3f32.cos());
        let uvs: Vec<Vec2> =
            m.positions.iter().map(|p| Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y) * 0.1).collect();
        let r = l2_stretch(&m, &uvs);
        assert!((r.mean_l2 - 1.0).abs() < 1e-6 && (r.max_l2 - 1.0).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn anisotropic_and_uneven_maps_match_the_closed_form() {
        let m = two_triangles();
        // u = x, v = y / 2: singular values of the inverse map are 1 and 2, so L2 = sqrt(5/2), and the
        // normalisation sqrt(A_uv / A3d) = sqrt(1/2): normalised L2 = sqrt(5) / 2.
        let uvs: Vec<Vec2> = m.positions.iter().map(|p| Vec2::new(p.x, p.y * 0.5)).collect();
        let r = l2_stretch(&m, &uvs);
        assert!((r.mean_l2 - 5f64.sqrt() / 2.0).abs() < 1e-6, "{r:?}");
        // Isometric but with the second triangle at twice the density of the first: L2² = 1 and 1/4,
        // A_uv / A3d = (0.5 + 2) / 1 → mean = sqrt((1 + 1/4) / 2 * 2.5), max = sqrt(2.5).
        let mut uvs: Vec<Vec2> = m.positions.iter().map(|p| p.truncate()).collect();
        uvs.push(Vec2::new(1.0, 0.0));
        let mut m = m;
        m.positions.push(Vec3::X);
        m.indices[3] = 5;
        for i in [3, 4] {
            uvs[i] = Vec2::X + (uvs[i] - Vec2::X) * 2.0;
        }
        let r = l2_stretch(&m, &uvs);
        assert!((r.mean_l2 - (1.25f64 / 2.0 * 2.5).sqrt()).abs() < 1e-6, "{r:?}");
        assert!((r.max_l2 - 2.5f64.sqrt()).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn collapsed_uv_triangle_is_counted_not_averaged() {
        let m = two_triangles();
        let mut uvs: Vec<Vec2> = m.positions.iter().map(|p| p.truncate()).collect();
        uvs[3] = uvs[1];
        let r = l2_stretch(&m, &uvs);
        assert_eq!(r.degenerate_uv_triangles, 1);
        assert!((r.mean_l2 - 1.0).abs() < 1e-6, "{r:?}");
    }
}
