//! Area-uniform, stratified random points on a triangle surface, reproducible from a seed.
//!
//! Sample `i` of `n` takes a triangle by inverting the cumulative area at `(i + r) / n` (one sample per
//! equal-area stratum, so no region is over- or under-sampled by chance) and a uniformly distributed
//! point in it from the square-root parametrisation (Turk 1990, Osada et al. 2002). The random numbers
//! come from a counter-based hash of `(seed, i)`, so each sample is computed independently, in parallel,
//! with the same result for any thread count.

use lodbake_mesh::{Mesh, Vec3};
use rayon::prelude::*;

/// A point on a triangle: which triangle and its barycentric coordinates (weights of corners 0, 1, 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SurfacePoint {
    pub triangle: u32,
    pub barycentric: Vec3,
}

/// `count` points on `mesh` into `samples` (allocated by the caller, fallibly), or `false` if its
/// surface area is zero.
pub(crate) fn sample_surface(mesh: &Mesh, count: usize, seed: u64, samples: &mut Vec<SurfacePoint>) -> bool {
    // Running area sums in f64: with millions of triangles an f32 sum would stop growing.
    let mut cumulative_area = Vec::with_capacity(mesh.triangle_count());
    let mut total = 0.0f64;
    for t in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.triangle_positions(t);
        total += 0.5 * f64::from((b - a).cross(c - a).length());
        cumulative_area.push(total);
    }
    if total.is_nan() || total <= 0.0 {
        return false;
    }
    (0..count)
        .into_par_iter()
        .map(|i| {
            let [r0, r1, r2] = random_unit_floats(seed, i as u64);
            let target = (i as f64 + r0) / count as f64 * total;
            // The first triangle whose running sum exceeds the target; zero-area triangles never match,
            // and rounding at the very end falls back to the last triangle of non-zero area.
            let t = cumulative_area.partition_point(|&s| s <= target);
            let t =
                if t < cumulative_area.len() { t } else { cumulative_area.partition_point(|&s| s < total) };
            let sqrt_r1 = (r1 as f32).sqrt();
            let barycentric = Vec3::new(1.0 - sqrt_r1, sqrt_r1 * (1.0 - r2 as f32), sqrt_r1 * r2 as f32);
            SurfacePoint { triangle: t as u32, barycentric }
        })
        .collect_into_vec(samples);
    true
}

/// Three independent uniform numbers in [0, 1) for sample `index`: SplitMix64 (Steele, Lea & Flood 2014)
/// over the counter, 53 bits each.
fn random_unit_floats(seed: u64, index: u64) -> [f64; 3] {
    std::array::from_fn(|k| {
        let counter = index.wrapping_mul(3).wrapping_add(k as u64 + 1);
        let mut z = seed.wrapping_add(counter.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    })
}
