//! The padding an atlas actually has: the exact smallest distance, in texels, between two triangles of
//! different charts, the pairs of charts that touch or overlap, and the distance to the atlas border.
//!
//! Geometric rather than rasterised, so a gap of 7.9 texels is not reported as 8. Candidate pairs come
//! from a uniform grid of `radius`-sized cells; when no pair of charts is that close the radius grows,
//! so the figure is exact, not capped.
//!
//! Only the triangles on a chart's outline are asked for their neighbours: two charts that do not
//! overlap are closest between their outlines, and a chart that overlaps another has an outline
//! triangle that meets one of the other's triangles (or lies inside it). Outline triangles are those
//! with an edge no other triangle of the chart shares, and, so that a folded chart's overhang is not
//! missed, every flipped or collapsed one. This keeps the search linear in the triangles: a sweep over
//! all pairs within a strip took 45 s on a 1M-triangle atlas.

use glam::DVec2;
use lodbake_mesh::Vec2;
use rayon::prelude::*;
use std::collections::BTreeSet;

/// What [`chart_gaps`] measured.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Gaps {
    /// Smallest distance between triangles of two different charts, in texels; `None` with one chart.
    pub min_chart_gap_texels: Option<f64>,
    /// Pairs of charts with at least one pair of triangles that intersect or touch.
    pub overlapping_chart_pairs: usize,
    /// Smallest distance from a used UV to the atlas border, in texels (negative outside [0, 1]²).
    pub min_border_gap_texels: f64,
}

/// First search radius, in texels: about twice the default padding, so that one pass usually settles it.
const FIRST_RADIUS_TEXELS: f64 = 16.0;
/// Most grid cells along a side; a larger extent gets larger cells (the search stays exact).
const MAX_GRID_SIDE: usize = 4096;

/// Measures the gaps of an atlas laid out for `resolution`² texels; `charts[t]` is triangle `t`'s chart.
pub(crate) fn chart_gaps(uvs: &[Vec2], indices: &[u32], charts: &[u32], resolution: u32) -> Gaps {
    let scale = resolution as f64;
    let triangles: Vec<[DVec2; 3]> =
        indices.chunks_exact(3).map(|t| [0, 1, 2].map(|k| uvs[t[k] as usize].as_dvec2() * scale)).collect();
    let min_border_gap_texels = triangles
        .iter()
        .flatten()
        .map(|p| p.x.min(p.y).min(scale - p.x).min(scale - p.y))
        .fold(f64::INFINITY, f64::min);
    let boxes: Vec<Box2> = triangles
        .iter()
        .map(|t| Box2 { min: t[0].min(t[1]).min(t[2]), max: t[0].max(t[1]).max(t[2]) })
        .collect();
    let outline = outline_triangles(indices, &triangles);
    let all: Vec<u32> = (0..triangles.len() as u32).collect();

    // The first pass puts every triangle in the grid, so that overlaps are found; a gap of 0 always
    // ends the search there. Later passes only look for distances, between outlines.
    let mut radius = FIRST_RADIUS_TEXELS;
    let mut in_grid = &all;
    loop {
        let grid = Grid::new(&boxes, in_grid, radius);
        let (min_gap, overlapping) = outline
            .par_chunks(4096)
            .map(|queries| {
                let mut near = Vec::new();
                let mut min_gap = f64::INFINITY;
                let mut overlapping = BTreeSet::new();
                for &a in queries {
                    grid.near(&boxes[a as usize], radius, &mut near);
                    for &b in &near {
                        let (a, b) = (a as usize, b as usize);
                        if charts[a] == charts[b] || boxes[a].separation(&boxes[b]) > radius {
                            continue;
                        }
                        let gap = triangle_distance(&triangles[a], &triangles[b]);
                        if gap == 0.0 {
                            overlapping.insert((charts[a].min(charts[b]), charts[a].max(charts[b])));
                        }
                        min_gap = min_gap.min(gap);
                    }
                }
                (min_gap, overlapping)
            })
            .reduce(
                || (f64::INFINITY, BTreeSet::new()),
                |mut x, y| {
                    x.1.extend(y.1);
                    (x.0.min(y.0), x.1)
                },
            );
        // Any pair closer than the radius was seen, so a gap within it is the true minimum; beyond the
        // whole atlas there is nothing left to find.
        if min_gap <= radius || radius > 4.0 * scale {
            return Gaps {
                min_chart_gap_texels: min_gap.is_finite().then_some(min_gap),
                overlapping_chart_pairs: overlapping.len(),
                min_border_gap_texels,
            };
        }
        radius *= 8.0;
        in_grid = &outline;
    }
}

/// Triangles with an edge that no other triangle shares (charts share no vertices, so a shared edge is
/// inside one chart), and those flipped or collapsed in UV (v down: counter-clockwise is negative).
fn outline_triangles(indices: &[u32], triangles: &[[DVec2; 3]]) -> Vec<u32> {
    let mut edges: Vec<(u64, u32)> = indices
        .chunks_exact(3)
        .enumerate()
        .flat_map(|(t, v)| {
            [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])]
                .map(|(a, b)| (((a.min(b) as u64) << 32) | a.max(b) as u64, t as u32))
        })
        .collect();
    edges.par_sort_unstable();
    let mut on_outline = vec![false; triangles.len()];
    for run in edges.chunk_by(|a, b| a.0 == b.0) {
        if let [(_, t)] = run {
            on_outline[*t as usize] = true;
        }
    }
    for (flag, t) in on_outline.iter_mut().zip(triangles) {
        // NaN counts as flipped too.
        *flag |= (t[1] - t[0]).perp_dot(t[2] - t[0]).partial_cmp(&0.0) != Some(std::cmp::Ordering::Less);
    }
    (0..triangles.len() as u32).filter(|&t| on_outline[t as usize]).collect()
}

#[derive(Clone, Copy, Debug)]
struct Box2 {
    min: DVec2,
    max: DVec2,
}

impl Box2 {
    /// The larger of the gaps between the boxes along x and along y (0 when they overlap): a lower bound
    /// of the distance between anything inside them.
    fn separation(&self, other: &Box2) -> f64 {
        let gap = (other.min - self.max).max(self.min - other.max).max(DVec2::ZERO);
        gap.x.max(gap.y)
    }
}

/// Triangles binned by bounding box into square cells, in compressed rows: `cell_start[c]..cell_start[c
/// + 1]` of `entries` are the triangles whose box meets cell `c`.
struct Grid {
    origin: DVec2,
    cell: f64,
    side: [usize; 2],
    cell_start: Vec<u32>,
    entries: Vec<u32>,
}

impl Grid {
    /// Cells of about `radius` texels over the boxes of `members`.
    fn new(boxes: &[Box2], members: &[u32], radius: f64) -> Grid {
        let (lo, hi) = members
            .iter()
            .map(|&t| boxes[t as usize])
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), b| (lo.min(b.min), hi.max(b.max)));
        let extent = (hi - lo).max(DVec2::ZERO);
        let cell = radius.max(extent.max_element() / MAX_GRID_SIDE as f64);
        let side = [0, 1].map(|k| (extent[k] / cell) as usize + 1);
        let mut grid = Grid { origin: lo, cell, side, cell_start: Vec::new(), entries: Vec::new() };
        let mut counts = vec![0u32; side[0] * side[1] + 1];
        for &t in members {
            grid.for_cells(&boxes[t as usize], 0.0, |c| counts[c + 1] += 1);
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        let mut fill = counts.clone();
        let mut entries = vec![0; *counts.last().unwrap() as usize];
        for &t in members {
            grid.for_cells(&boxes[t as usize], 0.0, |c| {
                entries[fill[c] as usize] = t;
                fill[c] += 1;
            });
        }
        grid.entries = entries;
        grid.cell_start = counts;
        grid
    }

    /// Calls `f` with every cell that `bounds`, grown by `margin`, meets (clamped to the grid).
    fn for_cells(&self, bounds: &Box2, margin: f64, mut f: impl FnMut(usize)) {
        let cell_of = |p: DVec2| {
            let c = ((p - self.origin) / self.cell).floor();
            [0, 1].map(|k| c[k].clamp(0.0, (self.side[k] - 1) as f64) as usize)
        };
        let (lo, hi) = (cell_of(bounds.min - margin), cell_of(bounds.max + margin));
        for y in lo[1]..=hi[1] {
            for x in lo[0]..=hi[0] {
                f(y * self.side[0] + x);
            }
        }
    }

    /// Sets `near` to the members whose boxes meet a cell within `margin` of `bounds`, each once.
    fn near(&self, bounds: &Box2, margin: f64, near: &mut Vec<u32>) {
        near.clear();
        self.for_cells(bounds, margin, |c| {
            let range = self.cell_start[c] as usize..self.cell_start[c + 1] as usize;
            near.extend_from_slice(&self.entries[range]);
        });
        near.sort_unstable();
        near.dedup();
    }
}

/// Distance between two closed triangles (0 when they intersect or touch).
fn triangle_distance(a: &[DVec2; 3], b: &[DVec2; 3]) -> f64 {
    let edges = |t: &[DVec2; 3]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
    let (edges_a, edges_b) = (edges(a), edges(b));
    if edges_a.iter().any(|ea| edges_b.iter().any(|eb| segments_intersect(*ea, *eb)))
        || contains(a, b[0])
        || contains(b, a[0])
    {
        return 0.0;
    }
    // Disjoint triangles: the closest points are a vertex of one and an edge of the other.
    let to_edges = |points: &[DVec2; 3], edges: &[(DVec2, DVec2); 3]| {
        points
            .iter()
            .flat_map(|&p| edges.iter().map(move |&(s, e)| point_segment_distance(p, s, e)))
            .fold(f64::INFINITY, f64::min)
    };
    to_edges(a, &edges_b).min(to_edges(b, &edges_a))
}

fn orientation(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Closed segments: touching end points and collinear overlaps count.
fn segments_intersect((a, b): (DVec2, DVec2), (c, d): (DVec2, DVec2)) -> bool {
    let (o1, o2) = (orientation(a, b, c), orientation(a, b, d));
    let (o3, o4) = (orientation(c, d, a), orientation(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on =
        |p: DVec2, s: DVec2, e: DVec2, o: f64| o == 0.0 && p.cmpge(s.min(e)).all() && p.cmple(s.max(e)).all();
    on(c, a, b, o1) || on(d, a, b, o2) || on(a, c, d, o3) || on(b, c, d, o4)
}

/// Whether `p` is inside or on the triangle, whichever its orientation. A collapsed triangle contains
/// nothing here: every point is collinear with it, and where it really meets the other triangle its
/// edges (segments or points) cross or touch the other's.
fn contains(t: &[DVec2; 3], p: DVec2) -> bool {
    if orientation(t[0], t[1], t[2]) == 0.0 {
        return false;
    }
    let w = [orientation(t[0], t[1], p), orientation(t[1], t[2], p), orientation(t[2], t[0], p)];
    w.iter().all(|&x| x >= 0.0) || w.iter().all(|&x| x <= 0.0)
}

fn point_segment_distance(p: DVec2, s: DVec2, e: DVec2) -> f64 {
    let d = e - s;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 { ((p - s).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (s + d * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit-texel right triangles in different charts, `dx` texels apart along x, in a 100² atlas.
    fn pair(dx: f32) -> Gaps {
        let t = |x: f32| [Vec2::new(x, 10.0), Vec2::new(x + 1.0, 10.0), Vec2::new(x, 11.0)];
        let uvs: Vec<Vec2> = [t(10.0), t(11.0 + dx)].concat().iter().map(|p| *p / 100.0).collect();
        chart_gaps(&uvs, &[0, 1, 2, 3, 4, 5], &[0, 1], 100)
    }

    #[test]
    fn gap_is_exact_and_not_capped_by_the_search_radius() {
        for dx in [0.5, 7.9, 40.0] {
            let g = pair(dx);
            assert!((g.min_chart_gap_texels.unwrap() - dx as f64).abs() < 1e-4, "{dx}: {g:?}");
            assert_eq!(g.overlapping_chart_pairs, 0);
        }
        assert!((pair(1.0).min_border_gap_texels - 10.0).abs() < 1e-4);
    }

    #[test]
    fn touching_and_overlapping_charts_are_counted() {
        assert_eq!(pair(0.0).overlapping_chart_pairs, 1);
        assert_eq!(pair(-0.5).overlapping_chart_pairs, 1);
        assert_eq!(pair(-0.5).min_chart_gap_texels, Some(0.0));
        // One triangle inside the other: no edges cross, containment must catch it.
        let uvs = [[0.1, 0.1], [0.9, 0.1], [0.1, 0.9], [0.2, 0.2], [0.3, 0.2], [0.2, 0.3]].map(Vec2::from);
        assert_eq!(chart_gaps(&uvs, &[0, 1, 2, 3, 4, 5], &[0, 1], 10).overlapping_chart_pairs, 1);
    }

    /// A triangle collapsed to a point is near another chart, touches it, or lies inside it.
    #[test]
    fn a_collapsed_triangle_overlaps_only_where_it_lies() {
        let gaps = |point: [f32; 2]| {
            let uvs = [[10.0, 10.0], [30.0, 10.0], [10.0, 30.0], point, point, point]
                .map(|p| Vec2::from(p) / 100.0);
            chart_gaps(&uvs, &[0, 2, 1, 3, 4, 5], &[0, 1], 100)
        };
        let far = gaps([5.0, 20.0]);
        assert_eq!(far.overlapping_chart_pairs, 0);
        assert!((far.min_chart_gap_texels.unwrap() - 5.0).abs() < 1e-4, "{far:?}");
        for point in [[12.0, 12.0], [20.0, 10.0], [10.0, 10.0]] {
            let inside = gaps(point);
            assert_eq!(
                (inside.overlapping_chart_pairs, inside.min_chart_gap_texels),
                (1, Some(0.0)),
                "{point:?}"
            );
        }
    }

    /// Charts of 2 × 2 quads strewn at pseudo-random places (some overlapping, some inside another's
    /// interior), and one large chart of 12 × 12 quads: the grid search against every pair of triangles.
    #[test]
    fn grid_search_matches_all_pairs() {
        let mut state = 12345u64;
        let mut random = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as f32 / (1u64 << 31) as f32
        };
        let (mut uvs, mut indices, mut charts) = (Vec::new(), Vec::new(), Vec::new());
        let mut add_chart = |origin: Vec2, quads: u32, size: f32, uvs: &mut Vec<Vec2>| {
            let chart = charts.last().map_or(0, |&c: &u32| c + 1);
            let first = uvs.len() as u32;
            let row = quads + 1;
            for y in 0..row {
                for x in 0..row {
                    uvs.push((origin + Vec2::new(x as f32, y as f32) * size / quads as f32) / 256.0);
                }
            }
            for y in 0..quads {
                for x in 0..quads {
                    let v = first + y * row + x;
                    // Counter-clockwise in the upright image (v down).
                    indices.extend([v, v + row, v + 1, v + 1, v + row, v + row + 1]);
                    charts.extend([chart, chart]);
                }
            }
        };
        add_chart(Vec2::new(100.0, 100.0), 12, 120.0, &mut uvs);
        for _ in 0..60 {
            let origin = Vec2::new(random(), random()) * 230.0;
            add_chart(origin, 2, 4.0 + 10.0 * random(), &mut uvs);
        }
        // A small chart well inside the large one, away from its outline.
        add_chart(Vec2::new(151.0, 151.0), 2, 3.0, &mut uvs);

        let triangles: Vec<[DVec2; 3]> = indices
            .chunks_exact(3)
            .map(|t| [0, 1, 2].map(|k| uvs[t[k] as usize].as_dvec2() * 256.0))
            .collect();
        let mut min_gap = f64::INFINITY;
        let mut overlapping = BTreeSet::new();
        for a in 0..triangles.len() {
            for b in a + 1..triangles.len() {
                if charts[a] != charts[b] {
                    let gap = triangle_distance(&triangles[a], &triangles[b]);
                    if gap == 0.0 {
                        overlapping.insert((charts[a], charts[b]));
                    }
                    min_gap = min_gap.min(gap);
                }
            }
        }
        let last = *charts.last().unwrap();
        assert!(overlapping.contains(&(0, last)), "the chart inside the large one");
        assert!(overlapping.len() > 5, "{overlapping:?}");
        let gaps = chart_gaps(&uvs, &indices, &charts, 256);
        assert_eq!(gaps.overlapping_chart_pairs, overlapping.len());
        assert_eq!(gaps.min_chart_gap_texels, Some(min_gap));

        // Without the overlapping charts, the smallest gap is a distance found by growing the radius.
        let kept: Vec<usize> = (0..triangles.len())
            .filter(|&t| !overlapping.iter().any(|&(a, b)| charts[t] == a || charts[t] == b))
            .collect();
        let kept_indices: Vec<u32> = kept.iter().flat_map(|&t| indices[3 * t..3 * t + 3].to_vec()).collect();
        let kept_charts: Vec<u32> = kept.iter().map(|&t| charts[t]).collect();
        let mut kept_gap = f64::INFINITY;
        for (i, &a) in kept.iter().enumerate() {
            for &b in &kept[i + 1..] {
                if charts[a] != charts[b] {
                    kept_gap = kept_gap.min(triangle_distance(&triangles[a], &triangles[b]));
                }
            }
        }
        let gaps = chart_gaps(&uvs, &kept_indices, &kept_charts, 256);
        assert_eq!(gaps.overlapping_chart_pairs, 0);
        assert!(kept_gap > 0.0);
        assert_eq!(gaps.min_chart_gap_texels, Some(kept_gap));
    }

    #[test]
    fn one_chart_has_no_chart_gap() {
        let uvs = [[0.1, 0.1], [0.9, 0.1], [0.1, 0.9]].map(Vec2::from);
        assert_eq!(chart_gaps(&uvs, &[0, 1, 2], &[0], 10).min_chart_gap_texels, None);
    }
}
