//! Texel-centre rasterisation of UV triangles, the way a baker or a GPU decides which texels a triangle
//! owns: texel (i, j) belongs to a triangle when its centre ((i + 0.5) / R, (j + 0.5) / R) is inside it,
//! with a tie rule on edges so that a centre on an edge shared by two triangles of a chart goes to exactly
//! one of them. A texel claimed twice is then an overlap (two charts, or a chart folded onto itself).
//!
//! The atlas is processed in bands of rows, in parallel, so memory stays at a few bands whatever the
//! resolution; results come back in band order, so they do not depend on the thread count.

use glam::DVec2;
use lodbake_mesh::Vec2;
use rayon::prelude::*;

/// Rows per band: big enough to amortise the per-band triangle lists, small enough to share work.
const BAND_ROWS: u32 = 64;

/// Marks a texel no triangle covers in a band's label buffer.
pub(crate) const EMPTY: u32 = u32::MAX;

/// One band of rasterised texels: `labels[row * resolution + column]` is the label of the first
/// triangle that covered the texel (in triangle order) or [`EMPTY`].
pub(crate) struct Band<'a> {
    pub first_row: u32,
    pub labels: &'a [u32],
    /// Texels of this band covered by more than one triangle.
    pub overlapping_texels: u64,
}

/// Rasterises every triangle at `resolution`² and hands each band to `visit`. `labels[t]` is what the
/// band buffer records for triangle `t` (its chart). UVs outside [0, 1]² are clipped.
pub(crate) fn rasterise_bands<T: Send>(
    uvs: &[Vec2],
    indices: &[u32],
    labels: &[u32],
    resolution: u32,
    visit: impl Fn(Band) -> T + Sync,
) -> Vec<T> {
    let scale = resolution as f64;
    let triangles: Vec<[DVec2; 3]> =
        indices.chunks_exact(3).map(|t| [0, 1, 2].map(|k| uvs[t[k] as usize].as_dvec2() * scale)).collect();
    let band_count = resolution.div_ceil(BAND_ROWS) as usize;
    let mut band_triangles: Vec<Vec<u32>> = vec![Vec::new(); band_count];
    for (t, tri) in triangles.iter().enumerate() {
        if let Some((rows, _)) = texel_range(tri, resolution) {
            for band in (rows.0 / BAND_ROWS)..=(rows.1 / BAND_ROWS) {
                band_triangles[band as usize].push(t as u32);
            }
        }
    }
    (0..band_count)
        .into_par_iter()
        .map(|band| {
            let first_row = band as u32 * BAND_ROWS;
            let rows = BAND_ROWS.min(resolution - first_row);
            let mut buffer = vec![EMPTY; rows as usize * resolution as usize];
            let mut overlapping_texels = 0;
            for &t in &band_triangles[band] {
                let tri = &triangles[t as usize];
                let Some(((row_min, row_max), (col_min, col_max))) = texel_range(tri, resolution) else {
                    continue;
                };
                let edges = EdgeFunctions::new(tri);
                for row in row_min.max(first_row)..=row_max.min(first_row + rows - 1) {
                    let Some((first, last)) = edges.row_span(row, col_min, col_max) else {
                        continue;
                    };
                    let line =
                        &mut buffer[((row - first_row) * resolution) as usize..][..resolution as usize];
                    for texel in &mut line[first as usize..=last as usize] {
                        if *texel == EMPTY {
                            *texel = labels[t as usize];
                        } else {
                            overlapping_texels += 1;
                        }
                    }
                }
            }
            visit(Band { first_row, labels: &buffer, overlapping_texels })
        })
        .collect()
}

/// Rows and columns (inclusive) of the texels whose centres may lie in the triangle, clipped to the
/// atlas; `None` when that is empty.
fn texel_range(tri: &[DVec2; 3], resolution: u32) -> Option<((u32, u32), (u32, u32))> {
    let min = tri[0].min(tri[1]).min(tri[2]);
    let max = tri[0].max(tri[1]).max(tri[2]);
    // Centre c = i + 0.5 is in [min, max] for i in [ceil(min - 0.5), floor(max - 0.5)].
    let first = (min - 0.5).ceil().max(DVec2::ZERO);
    let last = (max - 0.5).floor().min(DVec2::splat(resolution as f64 - 1.0));
    if first.x > last.x || first.y > last.y {
        return None;
    }
    Some(((first.y as u32, last.y as u32), (first.x as u32, last.x as u32)))
}

/// The three edge functions of a triangle, oriented so that the inside is positive.
struct EdgeFunctions {
    corners: [DVec2; 3],
}

impl EdgeFunctions {
    fn new(tri: &[DVec2; 3]) -> EdgeFunctions {
        let area2 = (tri[1] - tri[0]).perp_dot(tri[2] - tri[0]);
        // Either orientation is rasterised (a flipped triangle still claims its texels, so folds show up
        // as overlaps); a zero-area triangle claims none.
        let corners = if area2 >= 0.0 { *tri } else { [tri[0], tri[2], tri[1]] };
        EdgeFunctions { corners }
    }

    /// The columns in `col_min..=col_max` of row `row` whose centres are inside: solved from the edge
    /// equations, then settled by [`Self::contains`] at both ends, so the span is exactly the set of
    /// centres `contains` accepts (contiguous, as the triangle is convex) without testing every texel.
    fn row_span(&self, row: u32, col_min: u32, col_max: u32) -> Option<(u32, u32)> {
        let y = row as f64 + 0.5;
        let (mut low, mut high) = (col_min as f64 + 0.5, col_max as f64 + 0.5);
        for k in 0..3 {
            let a = self.corners[k];
            let d = self.corners[(k + 1) % 3] - a;
            // w(x) = d.x (y - a.y) - d.y (x - a.x) is zero at x0; inside is x > x0 when d.y < 0.
            if d.y != 0.0 {
                let x0 = a.x + d.x * (y - a.y) / d.y;
                if d.y < 0.0 { low = low.max(x0) } else { high = high.min(x0) }
            }
        }
        // One column of slack each side for rounding in x0; `contains` decides.
        let mut first = ((low - 0.5).ceil() - 1.0).max(col_min as f64) as u32;
        let mut last = ((high - 0.5).floor() + 1.0).min(col_max as f64).max(0.0) as u32;
        let centre = |col: u32| DVec2::new(col as f64 + 0.5, y);
        while first <= last && !self.contains(centre(first)) {
            first += 1;
        }
        while last >= first && !self.contains(centre(last)) {
            if last == 0 {
                return None;
            }
            last -= 1;
        }
        (first <= last).then_some((first, last))
    }

    fn contains(&self, p: DVec2) -> bool {
        (0..3).all(|k| {
            let a = self.corners[k];
            let d = self.corners[(k + 1) % 3] - a;
            let w = d.perp_dot(p - a);
            // Tie rule: an edge owns the centres on it when it runs towards +y (or +x when horizontal).
            // The neighbour across a shared edge runs it the other way, so exactly one owns them.
            w > 0.0 || (w == 0.0 && (d.y > 0.0 || (d.y == 0.0 && d.x > 0.0)))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts (covered, overlapping) texels.
    fn coverage(uvs: &[Vec2], indices: &[u32], resolution: u32) -> (u64, u64) {
        let labels = vec![0; indices.len() / 3];
        rasterise_bands(uvs, indices, &labels, resolution, |b| {
            (b.labels.iter().filter(|&&l| l != EMPTY).count() as u64, b.overlapping_texels)
        })
        .into_iter()
        .fold((0, 0), |s, x| (s.0 + x.0, s.1 + x.1))
    }

    #[test]
    fn row_spans_are_exactly_the_centres_inside() {
        // Pseudo-random triangles (xorshift), a third of the coordinates on texel centres so that
        // corners and edges hit centres exactly.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = |n: f64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = (state >> 11) as f64 / (1u64 << 53) as f64 * n;
            if state.is_multiple_of(3) { x.floor() + 0.5 } else { x }
        };
        for _ in 0..300 {
            let tri = [(); 3].map(|_| DVec2::new(next(24.0) - 2.0, next(24.0) - 2.0));
            let edges = EdgeFunctions::new(&tri);
            let Some(((row_min, row_max), (col_min, col_max))) = texel_range(&tri, 20) else {
                continue;
            };
            for row in row_min..=row_max {
                let inside: Vec<u32> = (col_min..=col_max)
                    .filter(|&c| edges.contains(DVec2::new(c as f64 + 0.5, row as f64 + 0.5)))
                    .collect();
                let span = edges.row_span(row, col_min, col_max);
                let expected = (!inside.is_empty()).then(|| (inside[0], *inside.last().unwrap()));
                assert_eq!(span, expected, "{tri:?} row {row}");
                assert_eq!(inside.len() as u32, span.map_or(0, |(a, b)| b - a + 1), "not contiguous");
            }
        }
    }

    #[test]
    fn full_square_of_two_triangles_covers_every_texel_once() {
        // Edges on texel boundaries and a diagonal through texel centres: the tie rule's worst case.
        let uvs = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
        for resolution in [1, 7, 64, 100, 130] {
            let (covered, overlapping) = coverage(&uvs, &[0, 1, 2, 0, 2, 3], resolution);
            assert_eq!((covered, overlapping), ((resolution * resolution) as u64, 0), "{resolution}");
        }
    }

    #[test]
    fn triangle_covers_its_area_and_duplicates_overlap() {
        let uvs = [Vec2::ZERO, Vec2::X, Vec2::Y];
        let (covered, _) = coverage(&uvs, &[0, 1, 2], 200);
        // Half the atlas: 200² / 2 = 20000, plus the diagonal's centres (the tie rule keeps them).
        assert!((covered as i64 - 20000).abs() <= 200, "{covered}");
        let (twice, overlapping) = coverage(&uvs, &[0, 1, 2, 0, 2, 1], 200);
        assert_eq!((twice, overlapping), (covered, covered));
    }
}
