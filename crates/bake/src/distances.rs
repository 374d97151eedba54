//! Default search distances, measured: how far the high surface lies from the low one.
//!
//! Probes on a barycentric grid over every low triangle (corners, edges and interior: a flat triangle
//! strays furthest from a curved original inside), at least `MIN_PROBES` in all, look both ways along
//! the interpolated low normal for the nearest high surface. Per chart,
//! the cage is twice the largest outward distance seen on it, the max distance twice the largest inward
//! one, each at least 0.5% and at most 5% of the low mesh's bounding-box diagonal: probes only sample
//! the surface, and too short a window costs fallback rays while too long a one sees the wrong layer.
//! Measured over the whole mesh, one chart spanning a gap between parts (its distances at the cap)
//! would give every chart a window that starts inside the neighbouring parts; chart by chart, the
//! CesiumMilkTruck's 500-triangle LOD is mapped closer to the original (FLIP 0.069 -> 0.066).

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

/// A window for the rays of one chart: they start `cage` outside the low surface and look down to
/// `max_distance` below it (object units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Window {
    pub cage: f32,
    pub max_distance: f32,
}

/// The windows measured between `low` and `high`: one for the whole mesh (the largest distances seen
/// anywhere) and one per chart (`chart_of_triangle`, `charts` of them) from its own triangles' probes.
/// A chart whose probes found nothing either way takes the whole mesh's window.
pub(crate) fn measure(
    low: &[LowTriangle],
    chart_of_triangle: &[u32],
    charts: usize,
    high: &HighMesh,
    diagonal: f32,
) -> (Window, Vec<Window>) {
    // A grid with k + 1 points per edge has (k + 1)(k + 2) / 2 points; k >= 2 reaches edge midpoints.
    let per_triangle = MIN_PROBES.div_ceil(low.len().max(1));
    let k = (((2 * per_triangle) as f64).sqrt().ceil() as usize).max(2);
    let probes: Vec<Vec3> = (0..=k)
        .flat_map(|i| (0..=k - i).map(move |j| Vec3::new(i as f32, j as f32, (k - i - j) as f32) / k as f32))
        .collect();
    let reach = diagonal * MAX_REL;
    // (outward, inward, seen) per chart
    let mut seen = vec![(0.0f32, 0.0f32, false); charts];
    for (triangle, &chart) in low.iter().zip(chart_of_triangle) {
        let (outward, inward, any) = &mut seen[chart as usize];
        for &b in &probes {
            let point = triangle.point(b);
            let out = high.trace(point.position, point.normal, reach).map(|h| h.t);
            let into = high.trace(point.position, -point.normal, reach).map(|h| h.t);
            match (out, into) {
                (Some(o), Some(i)) if o < i => *outward = outward.max(o),
                (Some(o), None) => *outward = outward.max(o),
                (_, Some(i)) => *inward = inward.max(i),
                (None, None) => continue,
            }
            *any = true;
        }
    }
    let clamp = |d: f32| (d * MARGIN).clamp(diagonal * MIN_REL, diagonal * MAX_REL);
    let window = |(outward, inward): (f32, f32)| Window { cage: clamp(outward), max_distance: clamp(inward) };
    let whole = window(seen.iter().fold((0.0, 0.0), |(o, i), &(co, ci, _)| (o.max(co), i.max(ci))));
    let per_chart = seen.iter().map(|&(o, i, any)| if any { window((o, i)) } else { whole }).collect();
    (whole, per_chart)
}
