//! Edge padding: texels outside every chart take the value of the nearest covered texel, out to a
//! Chebyshev distance of `padding` texels, so that bilinear filtering and mipmapping never blend the
//! background into a chart's border.
//!
//! Breadth-first rings over the 8-neighbourhood: ring r holds the empty texels at Chebyshev distance r
//! from the covered set. Each picks, among the sources of its neighbours in ring r - 1, the one nearest
//! in Euclidean distance (ties: lower texel index). Only the advancing front is visited, so the cost is
//! the padded area, not the image; a ring reads only earlier rings, so the result is order-free.

use crate::TexelCoverage;

/// For each texel of a `size` x `size` image (row-major) that `coverage` marks empty and that lies within
/// `padding` of a covered texel: marks it [`TexelCoverage::Padding`] and returns (texel, source) pairs,
/// source being the covered texel whose value it takes.
pub(crate) fn padding_sources(coverage: &mut [TexelCoverage], size: u32, padding: u32) -> Vec<(u32, u32)> {
    let n = size as i64;
    let mut source = vec![u32::MAX; coverage.len()];
    let mut front: Vec<u32> = Vec::new();
    for (t, c) in coverage.iter().enumerate() {
        if *c == TexelCoverage::Covered {
            source[t] = t as u32;
            // Only covered texels with an empty neighbour can seed ring 1.
            if neighbours(t as u32, n).any(|q| coverage[q as usize] == TexelCoverage::Empty) {
                front.push(t as u32);
            }
        }
    }
    let mut filled = Vec::new();
    for _ring in 0..padding {
        let mut candidates: Vec<u32> = front
            .iter()
            .flat_map(|&t| neighbours(t, n))
            .filter(|&q| source[q as usize] == u32::MAX)
            .collect();
        candidates.sort_unstable();
        candidates.dedup();
        if candidates.is_empty() {
            break;
        }
        let chosen: Vec<u32> = candidates
            .iter()
            .map(|&q| {
                let (qx, qy) = ((q as i64 % n), (q as i64 / n));
                neighbours(q, n)
                    .map(|p| source[p as usize])
                    .filter(|&s| s != u32::MAX)
                    .min_by_key(|&s| {
                        let (dx, dy) = (s as i64 % n - qx, s as i64 / n - qy);
                        (dx * dx + dy * dy, s)
                    })
                    .expect("a candidate borders the previous ring")
            })
            .collect();
        for (&q, &s) in candidates.iter().zip(&chosen) {
            source[q as usize] = s;
            coverage[q as usize] = TexelCoverage::Padding;
            filled.push((q, s));
        }
        front = candidates;
    }
    filled
}

/// The up to 8 neighbours of texel `t` in an `n` x `n` image.
fn neighbours(t: u32, n: i64) -> impl Iterator<Item = u32> {
    let (x, y) = (t as i64 % n, t as i64 / n);
    (-1..=1i64)
        .flat_map(move |dy| (-1..=1i64).map(move |dx| (x + dx, y + dy)))
        .filter(move |&(qx, qy)| (qx, qy) != (x, y) && (0..n).contains(&qx) && (0..n).contains(&qy))
        .map(move |(qx, qy)| (qy * n + qx) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use TexelCoverage::*;

    #[test]
    fn rings_reach_exactly_the_padding_distance_and_copy_the_nearest_texel() {
        let size = 9u32;
        let mut coverage = vec![Empty; 81];
        coverage[4 * 9 + 4] = Covered;
        coverage[4 * 9 + 5] = Covered;
        let filled = padding_sources(&mut coverage, size, 2);
        for y in 0..9i64 {
            for x in 0..9i64 {
                let t = (y * 9 + x) as usize;
                let chebyshev = (x - 4).abs().min((x - 5).abs()).max((y - 4).abs());
                let expected = match chebyshev {
                    0 => Covered,
                    1 | 2 => Padding,
                    _ => Empty,
                };
                assert_eq!(coverage[t], expected, "texel ({x}, {y})");
            }
        }
        // Texel (7, 4) is nearest to (5, 4); texel (2, 3) nearest to (4, 4).
        assert!(filled.contains(&(4 * 9 + 7, 4 * 9 + 5)));
        assert!(filled.contains(&(3 * 9 + 2, 4 * 9 + 4)));
        assert_eq!(filled.len(), 6 * 5 - 2);
    }
}
