//! A few Gauss-Newton passes after meshoptimizer that move the simplified mesh's vertices to lower the
//! RMS distance from the ORIGINAL surface (a sample of the input's vertices) to the result:
//! meshoptimizer's quadrics only see the surface it has simplified so far, so its final positions
//! drift from the input on curved, detailed surfaces.
//!
//! Each pass finds every sample's closest point on the result (a uniform grid of the result's
//! triangles), linearises the point-to-plane distance in the positions of that triangle's corners
//! (weighted by the closest point's barycentrics) and solves the damped least-squares problem for all
//! positions at once by conjugate gradients. Vertices split by UV seams move together (one unknown
//! per position); a move that would flip a triangle is taken back. Everything is sequential and in a
//! fixed order: the result does not depend on the thread count.

use crate::repair::position_remap;
use lodbake_mesh::{Mesh, Vec3};

/// At most this many samples of the input: the RMS over a regular subsample is within a few percent
/// of the RMS over all vertices, and each pass stays a fraction of meshoptimizer's time.
const MAX_SAMPLES: usize = 400_000;
/// Grid cells along the longest side of the result's box.
const GRID_CELLS: f32 = 48.0;
/// Damping of the normal equations, relative to their mean diagonal: keeps vertices from sliding
/// along the surface where the samples do not constrain them.
const DAMPING: f64 = 0.02;
const CG_ITERATIONS: usize = 40;

/// What [`fit_to_samples`] measured, in object units over the samples it matched.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Fit {
    pub rms_before: f64,
    pub rms_after: f64,
}

/// Moves `low`'s vertices (except those `fixed`) over `passes` passes to lower the RMS distance from
/// `high`'s vertices; samples farther than `max_distance` from `low` are ignored (pieces pruned or
/// collapsed away).
pub(crate) fn fit_to_samples(
    low: &mut Mesh,
    high: &[Vec3],
    fixed: &[bool],
    passes: usize,
    max_distance: f32,
) -> Fit {
    let step = high.len().div_ceil(MAX_SAMPLES).max(1);
    let samples: Vec<Vec3> = high.iter().step_by(step).copied().collect();
    let remap = position_remap(&low.positions);
    // One unknown per distinct position.
    let mut unknown_of = vec![u32::MAX; low.vertex_count()];
    let mut representative = Vec::new();
    for v in 0..low.vertex_count() {
        let r = remap[v] as usize;
        if unknown_of[r] == u32::MAX {
            unknown_of[r] = representative.len() as u32;
            representative.push(r);
        }
        unknown_of[v] = unknown_of[r];
    }
    let locked: Vec<bool> = {
        let mut locked = vec![false; representative.len()];
        for (v, &f) in fixed.iter().enumerate() {
            locked[unknown_of[v] as usize] |= f;
        }
        locked
    };
    let triangles: Vec<[u32; 3]> = low.triangles().map(|t| t.map(|v| unknown_of[v as usize])).collect();
    let mut x: Vec<Vec3> = representative.iter().map(|&v| low.positions[v]).collect();

    let mut fit = Fit::default();
    for pass in 0..passes {
        let matches = match_samples(&samples, &x, &triangles, max_distance);
        let rms = rms_of(&matches);
        if pass == 0 {
            fit.rms_before = rms;
        }
        let delta = solve(&matches, &triangles, &locked, x.len());
        let before = x.clone();
        for (p, d) in x.iter_mut().zip(&delta) {
            *p += *d;
        }
        undo_flips(&mut x, &before, &triangles);
    }
    fit.rms_after = rms_of(&match_samples(&samples, &x, &triangles, max_distance));
    if fit.rms_after > fit.rms_before {
        // Never worse than meshoptimizer's placement.
        fit.rms_after = fit.rms_before;
        return fit;
    }
    for v in 0..low.vertex_count() {
        low.positions[v] = x[unknown_of[v] as usize];
    }
    fit
}

/// Vertices on an open border (an edge of one triangle once vertices at one position are one).
pub(crate) fn border_vertices(mesh: &Mesh) -> Vec<bool> {
    let remap = position_remap(&mesh.positions);
    let mut edges: Vec<(u32, u32)> = mesh
        .triangles()
        .flat_map(|t| {
            let t = t.map(|v| remap[v as usize]);
            [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])].map(|(a, b)| (a.min(b), a.max(b)))
        })
        .collect();
    edges.sort_unstable();
    let mut on_border = vec![false; mesh.vertex_count()];
    for run in edges.chunk_by(|a, b| a == b) {
        if run.len() == 1 {
            on_border[run[0].0 as usize] = true;
            on_border[run[0].1 as usize] = true;
        }
    }
    (0..mesh.vertex_count()).map(|v| on_border[remap[v] as usize]).collect()
}

/// A sample matched to its closest point on the result.
struct Match {
    triangle: u32,
    barycentric: [f32; 3],
    normal: Vec3,
    /// Signed point-to-plane distance of the closest point from the sample along `normal`.
    residual: f32,
}

fn rms_of(matches: &[Match]) -> f64 {
    if matches.is_empty() {
        return 0.0;
    }
    (matches.iter().map(|m| (m.residual as f64).powi(2)).sum::<f64>() / matches.len() as f64).sqrt()
}

/// Every sample within `max_distance` of the result, with its closest triangle.
fn match_samples(samples: &[Vec3], x: &[Vec3], triangles: &[[u32; 3]], max_distance: f32) -> Vec<Match> {
    let grid = Grid::new(x, triangles, max_distance);
    let mut matches = Vec::with_capacity(samples.len());
    for &p in samples {
        let mut best: Option<(f32, u32, [f32; 3])> = None;
        for &t in grid.candidates(p) {
            let [a, b, c] = triangles[t as usize].map(|v| x[v as usize]);
            let bary = closest_barycentric(p, a, b, c);
            let q = a * bary[0] + b * bary[1] + c * bary[2];
            let d = (p - q).length_squared();
            if best.is_none_or(|(bd, bt, _)| d < bd || (d == bd && t < bt)) {
                best = Some((d, t, bary));
            }
        }
        if let Some((_, t, barycentric)) = best.filter(|(d, ..)| *d <= max_distance * max_distance) {
            let [a, b, c] = triangles[t as usize].map(|v| x[v as usize]);
            let Some(normal) = (b - a).cross(c - a).try_normalize() else { continue };
            let q = a * barycentric[0] + b * barycentric[1] + c * barycentric[2];
            let residual = normal.dot(q - p);
            matches.push(Match { triangle: t, barycentric, normal, residual });
        }
    }
    matches
}

/// The damped least-squares step for all unknowns: minimise
/// sum_i (r_i + sum_k b_ik n_i . d_k)^2 + lambda |d|^2 by conjugate gradients (locked unknowns stay 0).
fn solve(matches: &[Match], triangles: &[[u32; 3]], locked: &[bool], unknowns: usize) -> Vec<Vec3> {
    // y = J^T J d (per-sample row: b_k n^T for each corner k)
    let apply = |d: &[Vec3], y: &mut [Vec3]| {
        y.iter_mut().for_each(|v| *v = Vec3::ZERO);
        for m in matches {
            let corners = triangles[m.triangle as usize];
            let s: f32 = (0..3).map(|k| m.barycentric[k] * m.normal.dot(d[corners[k] as usize])).sum();
            for k in 0..3 {
                y[corners[k] as usize] += m.normal * (m.barycentric[k] * s);
            }
        }
    };
    let mut diagonal = vec![0.0f64; unknowns];
    let mut rhs = vec![Vec3::ZERO; unknowns];
    for m in matches {
        let corners = triangles[m.triangle as usize];
        for k in 0..3 {
            diagonal[corners[k] as usize] += (m.barycentric[k] as f64).powi(2);
            rhs[corners[k] as usize] -= m.normal * (m.barycentric[k] * m.residual);
        }
    }
    let free = |v: usize| !locked[v] && diagonal[v] > 0.0;
    let mean_diagonal = diagonal.iter().enumerate().filter(|&(v, _)| free(v)).map(|(_, d)| d).sum::<f64>()
        / unknowns.max(1) as f64;
    let lambda = (DAMPING * mean_diagonal) as f32;
    let mask = |v: &mut [Vec3]| {
        for (i, value) in v.iter_mut().enumerate() {
            if !free(i) {
                *value = Vec3::ZERO;
            }
        }
    };
    mask(&mut rhs);
    let dot = |a: &[Vec3], b: &[Vec3]| a.iter().zip(b).map(|(x, y)| x.dot(*y) as f64).sum::<f64>();
    let mut d = vec![Vec3::ZERO; unknowns];
    let mut r = rhs.clone();
    let mut p = r.clone();
    let mut ap = vec![Vec3::ZERO; unknowns];
    let mut rr = dot(&r, &r);
    let stop = rr * 1e-10;
    for _ in 0..CG_ITERATIONS {
        if rr <= stop || rr == 0.0 {
            break;
        }
        apply(&p, &mut ap);
        for (a, q) in ap.iter_mut().zip(&p) {
            *a += *q * lambda;
        }
        mask(&mut ap);
        let alpha = rr / dot(&p, &ap);
        for ((d, r), (p, ap)) in d.iter_mut().zip(r.iter_mut()).zip(p.iter().zip(&ap)) {
            *d += *p * alpha as f32;
            *r -= *ap * alpha as f32;
        }
        let rr_new = dot(&r, &r);
        let beta = (rr_new / rr) as f32;
        for (p, r) in p.iter_mut().zip(&r) {
            *p = *r + *p * beta;
        }
        rr = rr_new;
    }
    d
}

/// Puts back the vertices of every triangle whose normal turned by more than 90 degrees.
fn undo_flips(x: &mut [Vec3], before: &[Vec3], triangles: &[[u32; 3]]) {
    let normal = |p: &[Vec3], t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| p[v as usize]);
        (b - a).cross(c - a)
    };
    // Undoing one vertex can flip a neighbour that was fine: repeat until none flips (bounded).
    for _ in 0..8 {
        let mut undone = false;
        for t in triangles {
            if normal(before, t).dot(normal(x, t)) <= 0.0 {
                for &v in t {
                    if x[v as usize] != before[v as usize] {
                        x[v as usize] = before[v as usize];
                        undone = true;
                    }
                }
            }
        }
        if !undone {
            break;
        }
    }
}

/// Barycentric coordinates of the point of triangle abc closest to p (Ericson, Real-Time Collision
/// Detection 5.1.5).
fn closest_barycentric(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> [f32; 3] {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return [0.0, 1.0, 0.0];
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [1.0 - v, v, 0.0];
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return [0.0, 0.0, 1.0];
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [1.0 - w, 0.0, w];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [0.0, 1.0 - w, w];
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    [1.0 - v - w, v, w]
}

/// The result's triangles binned in a uniform grid, each in every cell its box (grown by the match
/// distance) touches: a sample's candidates are its cell's list.
struct Grid {
    origin: Vec3,
    inv_cell: f32,
    dims: [usize; 3],
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(x: &[Vec3], triangles: &[[u32; 3]], reach: f32) -> Grid {
        let (mut lo, mut hi) = (Vec3::MAX, Vec3::MIN);
        for p in x {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        lo -= Vec3::splat(reach);
        hi += Vec3::splat(reach);
        let cell = ((hi - lo).max_element() / GRID_CELLS).max(f32::MIN_POSITIVE);
        let inv_cell = 1.0 / cell;
        let dims = ((hi - lo) * inv_cell).ceil().max(Vec3::ONE).to_array().map(|d| d as usize);
        let range = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| x[v as usize]);
            let cell_of = |p: Vec3, k: usize| (((p[k] - lo[k]) * inv_cell) as usize).min(dims[k] - 1);
            let (tlo, thi) = (a.min(b).min(c) - Vec3::splat(reach), a.max(b).max(c) + Vec3::splat(reach));
            [0, 1, 2].map(|k| (cell_of(tlo, k), cell_of(thi, k)))
        };
        let cell_count = dims[0] * dims[1] * dims[2];
        let mut counts = vec![0u32; cell_count + 1];
        let each_cell = |t: &[u32; 3], f: &mut dyn FnMut(usize)| {
            let r = range(t);
            for k in r[2].0..=r[2].1 {
                for j in r[1].0..=r[1].1 {
                    for i in r[0].0..=r[0].1 {
                        f((k * dims[1] + j) * dims[0] + i);
                    }
                }
            }
        };
        for t in triangles {
            each_cell(t, &mut |c| counts[c + 1] += 1);
        }
        for c in 0..cell_count {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[cell_count] as usize];
        for (ti, t) in triangles.iter().enumerate() {
            each_cell(t, &mut |c| {
                items[fill[c] as usize] = ti as u32;
                fill[c] += 1;
            });
        }
        Grid { origin: lo, inv_cell, dims, starts: counts, items }
    }

    fn candidates(&self, p: Vec3) -> &[u32] {
        let mut cell = [0usize; 3];
        for k in 0..3 {
            let c = (p[k] - self.origin[k]) * self.inv_cell;
            if !(c >= 0.0 && (c as usize) < self.dims[k]) {
                return &[];
            }
            cell[k] = c as usize;
        }
        let c = (cell[2] * self.dims[1] + cell[1]) * self.dims[0] + cell[0];
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_offset_from_its_samples_moves_onto_them() {
        // Samples on z = 0; the result is a square at z = 0.01 whose corners are free.
        let samples: Vec<Vec3> = (0..=20)
            .flat_map(|i| (0..=20).map(move |j| Vec3::new(i as f32 / 20.0, j as f32 / 20.0, 0.0)))
            .collect();
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.01),
            Vec3::new(1.0, 0.0, 0.01),
            Vec3::new(1.0, 1.0, 0.01),
            Vec3::new(0.0, 1.0, 0.01),
        ];
        let mut low = Mesh::new(positions, vec![0, 1, 2, 0, 2, 3]);
        let fit = fit_to_samples(&mut low, &samples, &[false; 4], 3, 0.1);
        assert!((fit.rms_before - 0.01).abs() < 1e-6, "{fit:?}");
        assert!(fit.rms_after < 1e-4, "{fit:?}");
        for p in &low.positions {
            assert!(p.z.abs() < 1e-4 && (p.x - p.x.round()).abs() < 0.01, "{p}");
        }
    }

    #[test]
    fn closest_barycentrics_in_each_region() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        assert_eq!(closest_barycentric(Vec3::new(-1.0, -1.0, 0.0), a, b, c), [1.0, 0.0, 0.0]);
        assert_eq!(closest_barycentric(Vec3::new(0.25, 0.25, 3.0), a, b, c), [0.5, 0.25, 0.25]);
        assert_eq!(closest_barycentric(Vec3::new(0.5, -1.0, 0.0), a, b, c), [0.5, 0.5, 0.0]);
    }
}
