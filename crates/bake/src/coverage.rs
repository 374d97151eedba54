//! Conservative UV-space rasterisation of the low mesh: which triangles overlap each texel's square, and
//! for a sample position inside a texel, which triangle it belongs to and where.
//!
//! A texel is covered when its square overlaps a UV triangle with positive area (separating axes: the
//! two image axes and the three edge normals), so a texel on a chart border whose centre lies just
//! outside still gets baked. A sample outside every triangle takes the nearest point of the nearest
//! overlapping triangle (its barycentrics clamped onto the triangle). Ties go to the lower triangle index,
//! so the result never depends on evaluation order.

use crate::surface::LowTriangle;
use glam::{Vec2, Vec3};

/// Side of the square tiles that texels are binned, scheduled and traced in. 16 x 16 texels x 4 samples
/// is about 1000 neighbouring rays: coherent enough to keep BVH nodes in cache, small enough to balance.
const TILE: u32 = 16;

/// Low triangles in texel units (u * size, v * size), binned per tile.
pub(crate) struct UvRaster {
    /// Triangle corners in texel units; `None` for triangles without UV area (they cannot be baked into).
    corners: Vec<Option<[Vec2; 3]>>,
    tiles_per_side: u32,
    tile_triangles: Vec<Vec<u32>>,
}

impl UvRaster {
    pub(crate) fn new(triangles: &[LowTriangle], size: u32) -> UvRaster {
        let scale = size as f32;
        let corners: Vec<Option<[Vec2; 3]>> =
            triangles.iter().map(|t| (t.uv_area2().abs() > 0.0).then(|| t.uv.map(|uv| uv * scale))).collect();
        let tiles_per_side = size.div_ceil(TILE);
        let mut tile_triangles = vec![Vec::new(); (tiles_per_side * tiles_per_side) as usize];
        for (index, corner) in corners.iter().enumerate() {
            let Some(c) = corner else { continue };
            let lo = c[0].min(c[1]).min(c[2]);
            let hi = c[0].max(c[1]).max(c[2]);
            let tile_range = |lo: f32, hi: f32| {
                let first = (lo / TILE as f32).floor().max(0.0) as u32;
                let last = ((hi / TILE as f32).floor().max(-1.0) as i64).min(tiles_per_side as i64 - 1);
                first..(last + 1).max(0) as u32
            };
            for ty in tile_range(lo.y, hi.y) {
                for tx in tile_range(lo.x, hi.x) {
                    let min = Vec2::new(tx as f32, ty as f32) * TILE as f32;
                    if overlaps_box(c, min, min + TILE as f32) {
                        tile_triangles[(ty * tiles_per_side + tx) as usize].push(index as u32);
                    }
                }
            }
        }
        UvRaster { corners, tiles_per_side, tile_triangles }
    }

    pub(crate) fn tiles_per_side(&self) -> u32 {
        self.tiles_per_side
    }

    /// Low triangles with no UV area.
    pub(crate) fn triangles_without_uv_area(&self) -> usize {
        self.corners.iter().filter(|c| c.is_none()).count()
    }

    /// Calls `visit(i, j, triangles)` for each texel (i, j) of tile `tile` (row-major, in row-major order)
    /// that some triangle overlaps, with those triangles in increasing index order.
    pub(crate) fn for_each_covered_texel(
        &self,
        tile: u32,
        size: u32,
        mut visit: impl FnMut(u32, u32, &[u32]),
    ) {
        let candidates = &self.tile_triangles[tile as usize];
        if candidates.is_empty() {
            return;
        }
        let (x0, y0) = ((tile % self.tiles_per_side) * TILE, (tile / self.tiles_per_side) * TILE);
        let mut texel_triangles = Vec::with_capacity(candidates.len());
        for j in y0..(y0 + TILE).min(size) {
            for i in x0..(x0 + TILE).min(size) {
                let min = Vec2::new(i as f32, j as f32);
                texel_triangles.clear();
                texel_triangles.extend(candidates.iter().copied().filter(|&t| {
                    let c = self.corners[t as usize].as_ref().expect("binned triangles have UV area");
                    overlaps_box(c, min, min + 1.0)
                }));
                if !texel_triangles.is_empty() {
                    visit(i, j, &texel_triangles);
                }
            }
        }
    }

    /// The triangle of `texel_triangles` (non-empty) that the sample at `p` (texel units) belongs to, and
    /// its barycentrics there, clamped onto the triangle when `p` lies outside it.
    pub(crate) fn locate(&self, texel_triangles: &[u32], p: Vec2) -> (u32, Vec3) {
        let mut best = (texel_triangles[0], Vec3::ZERO, f32::INFINITY);
        for &t in texel_triangles {
            let c = self.corners[t as usize].as_ref().expect("binned triangles have UV area");
            let (b, distance) = nearest_barycentrics(p, c);
            if distance < best.2 {
                best = (t, b, distance);
                if distance == 0.0 {
                    break;
                }
            }
        }
        (best.0, best.1)
    }
}

/// Whether triangle `c` and the box [min, max] share an area (touching edges do not count).
fn overlaps_box(c: &[Vec2; 3], min: Vec2, max: Vec2) -> bool {
    let lo = c[0].min(c[1]).min(c[2]);
    let hi = c[0].max(c[1]).max(c[2]);
    if hi.x <= min.x || lo.x >= max.x || hi.y <= min.y || lo.y >= max.y {
        return false;
    }
    let centre = (min + max) * 0.5;
    let half = (max - min) * 0.5;
    (0..3).all(|k| {
        let axis = (c[(k + 1) % 3] - c[k]).perp();
        let projected = [c[0].dot(axis), c[1].dot(axis), c[2].dot(axis)];
        let tri_lo = projected[0].min(projected[1]).min(projected[2]);
        let tri_hi = projected[0].max(projected[1]).max(projected[2]);
        let box_centre = centre.dot(axis);
        let box_half = half.x * axis.x.abs() + half.y * axis.y.abs();
        tri_hi > box_centre - box_half && tri_lo < box_centre + box_half
    })
}

/// Barycentrics of the point of triangle `c` nearest to `p`, and the distance to it (exactly 0 inside).
/// Ericson, Real-Time Collision Detection, 5.1.5: correct for either winding.
fn nearest_barycentrics(p: Vec2, c: &[Vec2; 3]) -> (Vec3, f32) {
    let [a, b, cc] = *c;
    let area2 = (b - a).perp_dot(cc - a);
    let wa = (b - p).perp_dot(cc - p) / area2;
    let wb = (cc - p).perp_dot(a - p) / area2;
    let wc = 1.0 - wa - wb;
    if wa >= 0.0 && wb >= 0.0 && wc >= 0.0 {
        return (Vec3::new(wa, wb, wc), 0.0);
    }
    let ab = b - a;
    let ac = cc - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    let weights = 'nearest: {
        if d1 <= 0.0 && d2 <= 0.0 {
            break 'nearest Vec3::X;
        }
        let bp = p - b;
        let d3 = ab.dot(bp);
        let d4 = ac.dot(bp);
        if d3 >= 0.0 && d4 <= d3 {
            break 'nearest Vec3::Y;
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            let v = d1 / (d1 - d3);
            break 'nearest Vec3::new(1.0 - v, v, 0.0);
        }
        let cp = p - cc;
        let d5 = ab.dot(cp);
        let d6 = ac.dot(cp);
        if d6 >= 0.0 && d5 <= d6 {
            break 'nearest Vec3::Z;
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            let w = d2 / (d2 - d6);
            break 'nearest Vec3::new(1.0 - w, 0.0, w);
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
            let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            break 'nearest Vec3::new(0.0, 1.0 - w, w);
        }
        // Numerically inside after all (p on an edge): keep the unclamped weights, renormalised.
        let clamped = Vec3::new(wa, wb, wc).max(Vec3::ZERO);
        clamped / clamped.element_sum()
    };
    let nearest = a * weights.x + b * weights.y + cc * weights.z;
    (weights, nearest.distance(p).max(f32::MIN_POSITIVE))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: [Vec2; 3] = [Vec2::new(1.0, 1.0), Vec2::new(5.0, 1.0), Vec2::new(1.0, 5.0)];

    #[test]
    fn box_overlap_is_exact_at_the_hypotenuse() {
        // The hypotenuse x + y = 6 passes through the corner (3, 3) of texel (2, 2): touching is no overlap.
        assert!(overlaps_box(&TRI, Vec2::new(2.0, 2.0), Vec2::new(3.0, 3.0)));
        assert!(!overlaps_box(&TRI, Vec2::new(3.0, 3.0), Vec2::new(4.0, 4.0)));
        // Texel (5, 1) touches the triangle's vertical extent x <= 5 along its left edge only.
        assert!(!overlaps_box(&TRI, Vec2::new(5.0, 1.0), Vec2::new(6.0, 2.0)));
        // Texel (3, 1) reaches x + y = 5 < 6 at its corner (3, 2).
        assert!(overlaps_box(&TRI, Vec2::new(3.0, 1.0), Vec2::new(4.0, 2.0)));
        assert!(!overlaps_box(&TRI, Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0)));
    }

    #[test]
    fn nearest_barycentrics_clamp_onto_the_triangle_for_either_winding() {
        for corners in [TRI, [TRI[0], TRI[2], TRI[1]]] {
            let (b, d) = nearest_barycentrics(Vec2::new(2.0, 2.0), &corners);
            assert_eq!(d, 0.0);
            let back = corners[0] * b.x + corners[1] * b.y + corners[2] * b.z;
            assert!(back.distance(Vec2::new(2.0, 2.0)) < 1e-5);
            // Beyond the hypotenuse: nearest point (3, 3), at distance sqrt(2).
            let (b, d) = nearest_barycentrics(Vec2::new(4.0, 4.0), &corners);
            let back = corners[0] * b.x + corners[1] * b.y + corners[2] * b.z;
            assert!(back.distance(Vec2::new(3.0, 3.0)) < 1e-5 && (d - 2f32.sqrt()).abs() < 1e-5);
            assert!(b.cmpge(Vec3::ZERO).all() && (b.element_sum() - 1.0).abs() < 1e-6);
            // Beyond a corner.
            let (b, _) = nearest_barycentrics(Vec2::new(0.0, 0.0), &corners);
            assert_eq!(b, Vec3::X);
        }
    }
}
