//! Default search distances, measured: how far the high surface lies from the low one.
//!
//! Probes on a barycentric grid over every low triangle (corners, edges and interior: a flat triangle
//! strays furthest from a curved original inside), at least `MIN_PROBES` in all, look both ways along
//! the interpolated low normal for the nearest high surface. The max distance is twice the largest
//! inward distance seen, and each chart's cage twice the largest outward distance seen on that chart,
//! each at least 0.5% and at most 5% of the low mesh's bounding-box diagonal: probes only sample the
//! surface, and too short a window costs fallback rays while too long a one sees the wrong layer.
//! The cage is the chart's own because one cage for the whole mesh, set by the chart farthest inside
//! its part, would start every other chart's rays beyond whatever lies that far outside it (a
//! neighbouring part), which they would then hit first: chart by chart, the CesiumMilkTruck's
//! 500-triangle LOD is mapped closer to the original (FLIP 0.069 -> 0.066). The reach stays the whole
//! mesh's: shorter per chart, it sent more samples of the remeshing proxies to the closest-point
//! fallback (BrainStem's 8.7% -> 8.9%) for no gain anywhere.

use crate::surface::LowTriangle;
use crate::tracer::HighMesh;
use glam::Vec3;

/// Window bounds, relative to the bounding-box diagonal.
const MIN_REL: f32 = 0.005;
const MAX_REL: f32 = 0.05;
/// Safety factor over the largest probed distance.
const MARGIN: f32 = 2.0;
/// Fewest probes over the whole mesh: a 2-triangle low mesh still gets a dense grid.
const MIN_PROBES: usize = 4096;

/// Where the rays start and how far they look: they start `cage` outside the low surface and look
/// down to `max_distance` below it (object units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Window {
    pub cage: f32,
    pub max_distance: f32,
}

/// The distances measured between `low` and `high`: the whole mesh's window (the largest distances
/// seen anywhere), and each chart's cage (`chart_of_triangle`, `charts` of them) from its own
/// triangles' probes. A chart whose probes found nothing either way takes the whole mesh's cage.
pub(crate) fn measure(
    low: &[LowTriangle],
    chart_of_triangle: &[u32],
    charts: usize,
    high: &HighMesh,
    diagonal: f32,
) -> (Window, Vec<f32>) {
    // A grid with k + 1 points per edge has (k + 1)(k + 2) / 2 points; k >= 2 reaches edge midpoints.
    let per_triangle = MIN_PROBES.div_ceil(low.len().max(1));
    let k = (((2 * per_triangle) as f64).sqrt().ceil() as usize).max(2);
    let probes: Vec<Vec3> = (0..=k)
        .flat_map(|i| (0..=k - i).map(move |j| Vec3::new(i as f32, j as f32, (k - i - j) as f32) / k as f32))
        .collect();
    let reach = diagonal * MAX_REL;
    // Each chart's largest outward distance, if any probe of it found a surface either way.
    let mut outward: Vec<Option<f32>> = vec![None; charts];
    let mut inward = 0.0f32;
    for (triangle, &chart) in low.iter().zip(chart_of_triangle) {
        let chart_outward = &mut outward[chart as usize];
        for &b in &probes {
            let point = triangle.point(b);
            let out = high.trace(point.position, point.normal, reach).map(|h| h.t);
            let into = high.trace(point.position, -point.normal, reach).map(|h| h.t);
            let seen_outward = match (out, into) {
                (Some(o), Some(i)) if o < i => o,
                (Some(o), None) => o,
                (_, Some(i)) => {
                    inward = inward.max(i);
                    0.0
                }
                (None, None) => continue,
            };
            *chart_outward = Some(chart_outward.unwrap_or(0.0).max(seen_outward));
        }
    }
    let clamp = |d: f32| (d * MARGIN).clamp(diagonal * MIN_REL, diagonal * MAX_REL);
    let whole_outward = outward.iter().flatten().fold(0.0f32, |a, &b| a.max(b));
    let whole = Window { cage: clamp(whole_outward), max_distance: clamp(inward) };
    let cages = outward.iter().map(|o| o.map_or(whole.cage, clamp)).collect();
    (whole, cages)
}
