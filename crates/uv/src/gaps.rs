//! The padding an atlas actually has: the exact smallest distance, in texels, between two triangles of
//! different charts, the pairs of charts that touch or overlap, and the distance to the atlas border.
//!
//! Geometric rather than rasterised, so a gap of 7.9 texels is not reported as 8. Candidate pairs come
//! from a sweep over triangle bounding boxes sorted by x within a search radius; when no pair of charts
//! is that close the radius grows, so the figure is exact, not capped.

use glam::DVec2;
use lodbake_mesh::Vec2;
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
    let boxes: Vec<(DVec2, DVec2)> =
        triangles.iter().map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]))).collect();
    let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
    order.sort_by(|&a, &b| boxes[a as usize].0.x.total_cmp(&boxes[b as usize].0.x).then(a.cmp(&b)));

    let mut overlapping = BTreeSet::new();
    let mut radius = 16.0;
    loop {
        let mut min_gap = f64::INFINITY;
        for (k, &a) in order.iter().enumerate() {
            let (min_a, max_a) = boxes[a as usize];
            for &b in &order[k + 1..] {
                let (min_b, max_b) = boxes[b as usize];
                if min_b.x > max_a.x + radius {
                    break;
                }
                if charts[a as usize] == charts[b as usize]
                    || min_b.y > max_a.y + radius
                    || min_a.y > max_b.y + radius
                {
                    continue;
                }
                let gap = triangle_distance(&triangles[a as usize], &triangles[b as usize]);
                if gap == 0.0 {
                    let pair = (charts[a as usize], charts[b as usize]);
                    overlapping.insert((pair.0.min(pair.1), pair.0.max(pair.1)));
                }
                min_gap = min_gap.min(gap);
            }
        }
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

/// Whether `p` is inside or on the triangle, whichever its orientation.
fn contains(t: &[DVec2; 3], p: DVec2) -> bool {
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

    #[test]
    fn one_chart_has_no_chart_gap() {
        let uvs = [[0.1, 0.1], [0.9, 0.1], [0.1, 0.9]].map(Vec2::from);
        assert_eq!(chart_gaps(&uvs, &[0, 1, 2], &[0], 10).min_chart_gap_texels, None);
    }
}
