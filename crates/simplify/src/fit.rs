//! A few Gauss-Newton passes after meshoptimizer that move the simplified mesh's vertices to lower the
//! RMS distance between the ORIGINAL surface and the result, both ways: meshoptimizer's quadrics only
//! see the surface it has simplified so far, so its final positions drift from the input on curved,
//! detailed surfaces.
//!
//! Each pass matches a sample of the input's vertices to their closest points on the result (a
//! uniform grid of the result's triangles), and samples spread over the result's triangles to their
//! closest points on the input ([`SurfaceIndex`]); it linearises each point-to-plane distance in the
//! positions of the result triangle's corners (weighted by the barycentrics of the point on it) and
//! solves the damped least-squares problem for all positions at once by conjugate gradients, the two
//! directions weighed equally. One direction alone is not enough: fitted only to the input's
//! vertices, the result's triangles that span a concavity or a thin part no input vertex is close to
//! are pushed away from the input (armadillo at 500 triangles: 1.85% -> 3.13% of the diagonal from
//! the result to the input while the other way fell 1.66% -> 1.22%). Vertices split by UV seams move
//! together (one unknown per position); a move that would flip a triangle is taken back. The samples
//! are matched in parallel and kept in their order, and the rest is sequential: the result does not
//! depend on the thread count.

use crate::SimplifyReport;
use crate::repair::position_remap;
use lodbake_mesh::{ClosestPoints, Mesh, MeshRef, SearchScratch, SurfaceIndex, Vec3};
use rayon::prelude::*;
use std::time::Instant;

/// At most this many samples of the input: the RMS over a regular subsample is within a few percent
/// of the RMS over all vertices, and each pass stays a fraction of meshoptimizer's time (the 4M demo
/// sphere: fitting 1.6 s with 100 000, 2.8 s with 400 000, the same distances to 0.1%).
const MAX_SAMPLES: usize = 100_000;
/// Samples of the result: this many per result triangle, within these bounds (8,000 for 500
/// triangles: a few per input vertex of what each result triangle covers is what the step needs).
const RESULT_SAMPLES_PER_TRIANGLE: usize = 16;
const RESULT_SAMPLES: (usize, usize) = (4_000, 100_000);
/// Damping of the normal equations, relative to their mean diagonal: keeps vertices from sliding
/// along the surface where the samples do not constrain them.
const DAMPING: f64 = 0.02;
const CG_ITERATIONS: usize = 40;

/// What [`fit_to_surface`] measured, in object units: the RMS of the matched distances of each
/// direction, the two mean squares averaged.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Fit {
    pub rms_before: f64,
    pub rms_after: f64,
}

/// Moves `low`'s vertices (except those `fixed`) over `passes` passes to lower the RMS distance
/// between `high`'s surface and `low`'s, both ways; samples farther than `max_distance` from the other
/// surface are ignored (pieces pruned or collapsed away). Closest points on `high` come from
/// `high_surface` where the caller has them for a mesh of `high`'s triangle count, else from a
/// [`SurfaceIndex`] built here (45 bytes a triangle, most of this function's time on a large input).
pub(crate) fn fit_to_surface(
    low: &mut Mesh,
    high: MeshRef,
    high_surface: Option<&dyn ClosestPoints>,
    fixed: &[bool],
    passes: usize,
    max_distance: f32,
) -> Fit {
    let step = high.positions.len().div_ceil(MAX_SAMPLES).max(1);
    let samples: Vec<Vec3> = high.positions.iter().step_by(step).copied().collect();
    let built;
    let input = match high_surface.filter(|s| s.mesh_triangle_count() == high.triangle_count()) {
        Some(given) => Some(given),
        None => {
            built = SurfaceIndex::new(high);
            built.as_ref().map(|index| index as &dyn ClosestPoints)
        }
    };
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
    let result_samples = spread_samples(
        &x,
        &triangles,
        (RESULT_SAMPLES_PER_TRIANGLE * triangles.len()).clamp(RESULT_SAMPLES.0, RESULT_SAMPLES.1),
    );
    let match_both = |x: &[Vec3]| {
        let mut matches = match_samples(&samples, x, &triangles, max_distance);
        let forward = matches.len();
        if let Some(input) = input {
            matches.extend(match_result_samples(&result_samples, x, &triangles, input, high, max_distance));
        }
        let backward = matches.len() - forward;
        for (i, m) in matches.iter_mut().enumerate() {
            m.weight = 1.0 / if i < forward { forward } else { backward } as f32;
        }
        matches
    };

    let mut fit = Fit::default();
    for pass in 0..passes {
        let matches = match_both(&x);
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
    fit.rms_after = rms_of(&match_both(&x));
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

/// The fitting passes for a mesh simplified from something other than `high` (a remeshing proxy's
/// LOD, which lodbake-proxy simplifies from its shell around `high`): moves `low`'s vertices over
/// `passes` passes (0 to do nothing) towards `high`'s surface as [`crate::SimplifyExtras::fit_passes`]
/// does after meshoptimizer, samples farther than `reach` (object units) from the other surface
/// ignored, and puts the RMS before and after (relative to `high`'s diagonal) and the seconds in
/// `report` (its `seconds` too). `high_surface`, where the caller has one for `high`, gives the
/// closest points on it; else an index of `high` is built here.
pub fn fit_simplified(
    low: &mut Mesh,
    report: &mut SimplifyReport,
    high: &Mesh,
    high_surface: Option<&dyn ClosestPoints>,
    passes: usize,
    reach: f32,
) {
    if passes == 0 {
        return;
    }
    let start = Instant::now();
    let fixed = vec![false; low.vertex_count()];
    let fit = fit_to_surface(low, MeshRef::from(high), high_surface, &fixed, passes, reach);
    let diagonal = f64::from(high.bounds().diagonal());
    report.fit_rms_before_rel = (fit.rms_before / diagonal) as f32;
    report.fit_rms_after_rel = (fit.rms_after / diagonal) as f32;
    report.fit_seconds = start.elapsed().as_secs_f64();
    report.seconds += report.fit_seconds;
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

/// A point of the result (on `triangle`, at `barycentric`) matched to a point of the input.
struct Match {
    triangle: u32,
    barycentric: [f32; 3],
    /// The plane's normal: the result triangle's for an input sample, the input triangle's for a
    /// result sample.
    normal: Vec3,
    /// Signed point-to-plane distance, along `normal`, of the result's point from the input's.
    residual: f32,
    /// One over the matches of its direction, so that each direction counts the same.
    weight: f32,
}

/// The RMS of the directions' mean squares averaged (the weights of each direction sum to 1).
fn rms_of(matches: &[Match]) -> f64 {
    let weights: f64 = matches.iter().map(|m| m.weight as f64).sum();
    if weights == 0.0 {
        return 0.0;
    }
    (matches.iter().map(|m| m.weight as f64 * (m.residual as f64).powi(2)).sum::<f64>() / weights).sqrt()
}

/// About `count` points spread over the result's triangles in proportion to their areas, at least one
/// each: the centroids of a regular subdivision of each triangle, as (triangle, barycentrics).
fn spread_samples(x: &[Vec3], triangles: &[[u32; 3]], count: usize) -> Vec<(u32, [f32; 3])> {
    let area = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| x[v as usize]);
        0.5 * (b - a).cross(c - a).length()
    };
    let total: f32 = triangles.iter().map(area).sum();
    let mut samples = Vec::with_capacity(count + triangles.len());
    for (t, corners) in triangles.iter().enumerate() {
        let share = if total > 0.0 { area(corners) / total * count as f32 } else { 1.0 };
        let n = share.sqrt().ceil().max(1.0) as usize;
        let inv = 1.0 / n as f32;
        for i in 0..n {
            for j in 0..n - i {
                let up = [(i as f32 + 1.0 / 3.0) * inv, (j as f32 + 1.0 / 3.0) * inv];
                samples.push((t as u32, [1.0 - up[0] - up[1], up[0], up[1]]));
                if j + 1 < n - i {
                    let down = [(i as f32 + 2.0 / 3.0) * inv, (j as f32 + 2.0 / 3.0) * inv];
                    samples.push((t as u32, [1.0 - down[0] - down[1], down[0], down[1]]));
                }
            }
        }
    }
    samples
}

/// Every input sample within `max_distance` of the result, with the plane of its closest result point.
fn match_samples(samples: &[Vec3], x: &[Vec3], triangles: &[[u32; 3]], max_distance: f32) -> Vec<Match> {
    let result =
        MeshRef { positions: x, normals: None, uvs: None, tangents: None, indices: triangles.as_flattened() };
    let Some(index) = SurfaceIndex::new(result) else { return Vec::new() };
    samples
        .par_iter()
        .map_init(SearchScratch::default, |scratch, &p| {
            let closest = index.closest_point(p, max_distance * max_distance, scratch);
            if closest.distance_squared > max_distance * max_distance {
                return None;
            }
            let [a, b, c] = triangles[closest.triangle as usize].map(|v| x[v as usize]);
            let normal = (b - a).cross(c - a).try_normalize()?;
            let w = closest.barycentric;
            let residual = normal.dot(a * w.x + b * w.y + c * w.z - p);
            Some(Match {
                triangle: closest.triangle,
                barycentric: w.to_array(),
                normal,
                residual,
                weight: 0.0,
            })
        })
        .flatten()
        .collect()
}

/// Every result sample within `max_distance` of the input, with the plane of its closest input point.
fn match_result_samples(
    samples: &[(u32, [f32; 3])],
    x: &[Vec3],
    triangles: &[[u32; 3]],
    input: &dyn ClosestPoints,
    high: MeshRef,
    max_distance: f32,
) -> Vec<Match> {
    samples
        .par_iter()
        .map_init(SearchScratch::default, |scratch, &(triangle, barycentric)| {
            let [a, b, c] = triangles[triangle as usize].map(|v| x[v as usize]);
            let p = a * barycentric[0] + b * barycentric[1] + c * barycentric[2];
            let closest = input.closest_point(p, max_distance * max_distance, scratch);
            if closest.distance_squared > max_distance * max_distance {
                return None;
            }
            let [ha, hb, hc] =
                [0, 1, 2].map(|k| high.positions[high.indices[3 * closest.triangle as usize + k] as usize]);
            let normal = (hb - ha).cross(hc - ha).try_normalize()?;
            let w = closest.barycentric;
            let residual = normal.dot(p - (ha * w.x + hb * w.y + hc * w.z));
            Some(Match { triangle, barycentric, normal, residual, weight: 0.0 })
        })
        .flatten()
        .collect()
}

/// The damped least-squares step for all unknowns: minimise
/// sum_i w_i (r_i + sum_k b_ik n_i . d_k)^2 + lambda |d|^2 by conjugate gradients (locked unknowns stay 0).
fn solve(matches: &[Match], triangles: &[[u32; 3]], locked: &[bool], unknowns: usize) -> Vec<Vec3> {
    // y = J^T J d (per-sample row: b_k n^T for each corner k)
    let apply = |d: &[Vec3], y: &mut [Vec3]| {
        y.iter_mut().for_each(|v| *v = Vec3::ZERO);
        for m in matches {
            let corners = triangles[m.triangle as usize];
            let s: f32 = (0..3).map(|k| m.barycentric[k] * m.normal.dot(d[corners[k] as usize])).sum();
            for k in 0..3 {
                y[corners[k] as usize] += m.normal * (m.weight * m.barycentric[k] * s);
            }
        }
    };
    let mut diagonal = vec![0.0f64; unknowns];
    let mut rhs = vec![Vec3::ZERO; unknowns];
    for m in matches {
        let corners = triangles[m.triangle as usize];
        for k in 0..3 {
            diagonal[corners[k] as usize] += m.weight as f64 * (m.barycentric[k] as f64).powi(2);
            rhs[corners[k] as usize] -= m.normal * (m.weight * m.barycentric[k] * m.residual);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The plane z = 0 over the unit square, `n` by `n` quads.
    fn plane(n: u32) -> Mesh {
        let positions = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| Vec3::new(i as f32 / n as f32, j as f32 / n as f32, 0.0)))
            .collect();
        let at = |i: u32, j: u32| j * (n + 1) + i;
        let indices = (0..n)
            .flat_map(|j| {
                (0..n).flat_map(move |i| {
                    [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1)]
                })
            })
            .collect();
        Mesh::new(positions, indices)
    }

    #[test]
    fn a_plane_offset_from_the_input_moves_onto_it() {
        // The input is z = 0; the result is a square at z = 0.01 whose corners are free.
        let high = plane(20);
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.01),
            Vec3::new(1.0, 0.0, 0.01),
            Vec3::new(1.0, 1.0, 0.01),
            Vec3::new(0.0, 1.0, 0.01),
        ];
        let mut low = Mesh::new(positions, vec![0, 1, 2, 0, 2, 3]);
        let fit = fit_to_surface(&mut low, MeshRef::from(&high), None, &[false; 4], 3, 0.1);
        assert!((fit.rms_before - 0.01).abs() < 1e-6, "{fit:?}");
        assert!(fit.rms_after < 1e-4, "{fit:?}");
        for p in &low.positions {
            assert!(p.z.abs() < 1e-4 && (p.x - p.x.round()).abs() < 0.01, "{p}");
        }
    }

    #[test]
    fn a_peak_no_input_vertex_sees_is_pulled_down_onto_the_input() {
        // The input is the unit square in two triangles: its only vertices are the corners, which
        // the result's corners already touch. The result is a tent over it, its apex 0.05 up: only
        // the result's own samples see that it is off the input.
        let high = plane(1);
        let mut positions: Vec<Vec3> = high.positions.clone();
        positions.push(Vec3::new(0.5, 0.5, 0.05));
        let mut low = Mesh::new(positions, vec![0, 1, 4, 1, 3, 4, 3, 2, 4, 2, 0, 4]);
        let fixed = [true, true, true, true, false];
        let fit = fit_to_surface(&mut low, MeshRef::from(&high), None, &fixed, 3, 0.1);
        assert!(low.positions[4].z.abs() < 1e-3, "{}", low.positions[4]);
        assert!(fit.rms_before > 0.01 && fit.rms_after < 1e-3, "{fit:?}");
    }
}
