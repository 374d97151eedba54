//! Default search distances, measured: how far the high surface lies from the low one.
//!
//! Probes on a barycentric grid over every low triangle (corners, edges and interior: a flat triangle
//! strays furthest from a curved original inside), at least `MIN_PROBES` in all, look both ways along
//! the interpolated low normal for the nearest high surface. The
//! cage is twice the largest outward distance seen, the max distance twice the largest inward one, each
//! at least 0.5% and at most 5% of the low mesh's bounding-box diagonal: probes only sample the
//! surface, and too short a window costs fallback rays while too long a one sees the wrong layer.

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

/// (cage, max distance) in object units, measured between `low` and `high`.
pub(crate) fn measure(low: &[LowTriangle], high: &HighMesh, diagonal: f32) -> (f32, f32) {
    // A grid with k + 1 points per edge has (k + 1)(k + 2) / 2 points; k >= 2 reaches edge midpoints.
    let per_triangle = MIN_PROBES.div_ceil(low.len().max(1));
    let k = (((2 * per_triangle) as f64).sqrt().ceil() as usize).max(2);
    let probes: Vec<Vec3> = (0..=k)
        .flat_map(|i| (0..=k - i).map(move |j| Vec3::new(i as f32, j as f32, (k - i - j) as f32) / k as f32))
        .collect();
    let reach = diagonal * MAX_REL;
    let (mut outward, mut inward) = (0.0f32, 0.0f32);
    for triangle in low {
        for &b in &probes {
            let point = triangle.point(b);
            let out = high.trace(point.position, point.normal, reach).map(|h| h.t);
            let into = high.trace(point.position, -point.normal, reach).map(|h| h.t);
            match (out, into) {
                (Some(o), Some(i)) if o < i => outward = outward.max(o),
                (Some(o), None) => outward = outward.max(o),
                (_, Some(i)) => inward = inward.max(i),
                (None, None) => {}
            }
        }
    }
    let clamp = |d: f32| (d * MARGIN).clamp(diagonal * MIN_REL, diagonal * MAX_REL);
    (clamp(outward), clamp(inward))
}
