//! Unsigned distance from every grid point to the input's triangles, exact within a narrow band.
//!
//! Each triangle visits the grid points of its bounding box grown by the band, so the cost is linear in
//! the triangles and in the band's volume, with no tree to build. The grid is cut into slabs of z-layers
//! processed in parallel, each slab owning its part of the array; a point's value is the minimum over
//! the triangles, which does not depend on the order they are visited in, so the field is the same on
//! any number of threads.

use crate::grid::Grid;
use lodbake_mesh::{Mesh, Vec3};
use rayon::prelude::*;

/// z-layers per parallel task: enough work per task to amortise it, enough tasks to balance 2 to 16
/// threads on a 128-point grid.
const SLAB_LAYERS: usize = 4;

/// Distances in voxels from each grid point to the nearest triangle, or `band` for points farther
/// than `band` voxels.
pub(crate) fn unsigned_distance(mesh: &Mesh, grid: &Grid, band: f32) -> Vec<f32> {
    let [nx, ny, nz] = grid.dims;
    let triangles: Vec<[Vec3; 3]> =
        mesh.triangles().map(|t| t.map(|i| grid.to_grid(mesh.positions[i as usize]))).collect();
    let slabs = nz.div_ceil(SLAB_LAYERS);
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); slabs];
    for (t, corners) in triangles.iter().enumerate() {
        let (lo, hi) = z_range(corners, band, nz);
        if lo <= hi {
            for bin in &mut bins[lo / SLAB_LAYERS..=hi / SLAB_LAYERS] {
                bin.push(t as u32);
            }
        }
    }

    let band_squared = band * band;
    let mut distance_squared = vec![band_squared; grid.len()];
    distance_squared.par_chunks_mut(nx * ny * SLAB_LAYERS).zip(bins.par_iter()).enumerate().for_each(
        |(slab, (values, bin))| {
            let z0 = slab * SLAB_LAYERS;
            let z1 = z0 + values.len() / (nx * ny) - 1;
            for &t in bin {
                let corners = &triangles[t as usize];
                let lo = corners[0].min(corners[1]).min(corners[2]) - band;
                let hi = corners[0].max(corners[1]).max(corners[2]) + band;
                let (x0, x1) = clamp_range(lo.x, hi.x, nx);
                let (y0, y1) = clamp_range(lo.y, hi.y, ny);
                let (zl, zh) = clamp_range(lo.z, hi.z, nz);
                let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize_or_zero();
                for z in zl.max(z0)..=zh.min(z1) {
                    for y in y0..=y1 {
                        let row = nx * (y + ny * (z - z0));
                        for x in x0..=x1 {
                            let p = Vec3::new(x as f32, y as f32, z as f32);
                            // The plane's distance bounds the triangle's from below: most points of the
                            // box are rejected with one dot product.
                            let plane = normal.dot(p - corners[0]);
                            if plane * plane >= values[row + x] {
                                continue;
                            }
                            let d = point_triangle_distance_squared(p, corners);
                            let slot = &mut values[row + x];
                            if d < *slot {
                                *slot = d;
                            }
                        }
                    }
                }
            }
        },
    );
    distance_squared.par_iter_mut().for_each(|d| *d = d.sqrt());
    distance_squared
}

/// The z-layers a triangle's grown box covers, `lo > hi` when none.
fn z_range(corners: &[Vec3; 3], band: f32, n: usize) -> (usize, usize) {
    let lo = corners[0].z.min(corners[1].z).min(corners[2].z) - band;
    let hi = corners[0].z.max(corners[1].z).max(corners[2].z) + band;
    clamp_range(lo, hi, n)
}

/// Grid indices in `[lo, hi]` (grid units), clamped to `0..n`.
fn clamp_range(lo: f32, hi: f32, n: usize) -> (usize, usize) {
    let lo = lo.ceil().max(0.0) as usize;
    let hi = (hi.floor().max(-1.0) as isize).min(n as isize - 1);
    if hi < 0 { (1, 0) } else { (lo, hi as usize) }
}

/// Squared distance from `p` to the closed triangle (Ericson, Real-Time Collision Detection, 5.1.5),
/// also right for degenerate triangles (it falls back to the nearest edge or corner).
fn point_triangle_distance_squared(p: Vec3, [a, b, c]: &[Vec3; 3]) -> f32 {
    let (ab, ac, ap) = (*b - *a, *c - *a, p - *a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length_squared();
    }
    let bp = p - *b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length_squared();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (ap - ab * v).length_squared();
    }
    let cp = p - *c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length_squared();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (ap - ac * w).length_squared();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (bp - (*c - *b) * w).length_squared();
    }
    let denominator = va + vb + vc;
    if denominator <= 0.0 {
        // Collinear corners that none of the edge tests caught (float rounding): the nearest corner.
        return ap.length_squared().min(bp.length_squared()).min(cp.length_squared());
    }
    let (v, w) = (vb / denominator, vc / denominator);
    (ap - ab * v - ac * w).length_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::Aabb;

    #[test]
    fn point_triangle_distance_in_each_region() {
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let d = |p: [f32; 3]| point_triangle_distance_squared(Vec3::from(p), &t).sqrt();
        assert!((d([0.25, 0.25, 2.0]) - 2.0).abs() < 1e-6); // face
        assert!((d([-1.0, -1.0, 0.0]) - 2f32.sqrt()).abs() < 1e-6); // corner a
        assert!((d([0.5, -3.0, 4.0]) - 5.0).abs() < 1e-6); // edge ab
        assert!((d([1.0, 1.0, 0.0]) - 0.5f32.sqrt()).abs() < 1e-6); // edge bc
        assert!((d([2.0, 0.0, 0.0]) - 1.0).abs() < 1e-6); // corner b
        let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert!((point_triangle_distance_squared(Vec3::new(1.0, 3.0, 0.0), &line).sqrt() - 3.0).abs() < 1e-6);
    }

    #[test]
    fn field_of_one_triangle_matches_brute_force_and_is_clamped() {
        let mesh = Mesh::new(
            vec![Vec3::new(0.1, 0.2, 0.3), Vec3::new(0.9, 0.3, 0.5), Vec3::new(0.4, 0.8, 0.7)],
            vec![0, 1, 2],
        );
        let grid = Grid::around(Aabb { min: Vec3::ZERO, max: Vec3::ONE }, 10, 2);
        let band = 2.5;
        let field = unsigned_distance(&mesh, &grid, band);
        let corners = mesh.triangle_positions(0).map(|p| grid.to_grid(p));
        for (i, &d) in field.iter().enumerate() {
            let [x, y, z] = grid.coords(i);
            let exact = point_triangle_distance_squared(Vec3::new(x as f32, y as f32, z as f32), &corners)
                .sqrt()
                .min(band);
            assert!((d - exact).abs() < 1e-5, "point {i}: {d} vs {exact}");
        }
    }
}
