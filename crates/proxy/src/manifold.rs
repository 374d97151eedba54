//! Makes the inside/outside labelling one that surface nets turns into a 2-manifold.
//!
//! Surface nets puts one vertex in every grid cube whose corners change sign and one quad across every
//! grid edge that does. The quads around a cube's vertex form one disk exactly when the cube's inside
//! corners are connected along the cube's edges and so are its outside corners; otherwise the vertex is
//! shared by two sheets (a non-manifold vertex), and a face whose diagonal corners agree (a checkerboard,
//! which always makes one of the two sets disconnected in both cubes beside it) puts four quads on one
//! mesh edge. So a labelling in which every cube passes that test gives a closed 2-manifold surface.
//! [`make_well_composed`] gets there by only ever turning outside points inside, the fewest per cube
//! (chosen by a table over the 256 corner patterns), cube after cube in a fixed order until a whole pass
//! changes nothing: it terminates because the inside only grows, and is deterministic.

use crate::grid::Grid;
use std::sync::OnceLock;

/// Corner `k` of a cube is at offset (k & 1, k >> 1 & 1, k >> 2 & 1) from its lowest corner, as in
/// fast-surface-nets. Bit `k` of a pattern is set when corner `k` is inside.
fn corners_connected(set: u8) -> bool {
    if set == 0 {
        return true;
    }
    let first = set.trailing_zeros() as u8;
    let mut reached = 1u8 << first;
    loop {
        let mut grown = reached;
        for k in 0..8 {
            if reached & (1 << k) != 0 {
                for axis in 0..3 {
                    grown |= (1 << (k ^ (1 << axis))) & set;
                }
            }
        }
        if grown == reached {
            return reached == set;
        }
        reached = grown;
    }
}

fn is_well_composed(pattern: u8) -> bool {
    corners_connected(pattern) && corners_connected(!pattern)
}

/// For each corner pattern, the outside corners to turn inside: none for a good pattern, else the
/// smallest set (lowest bit pattern among equals) that makes it good. Filling every corner always
/// works, so every pattern has one.
fn fill_table() -> &'static [u8; 256] {
    static TABLE: OnceLock<[u8; 256]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = [0u8; 256];
        for pattern in 0..=255u8 {
            if is_well_composed(pattern) {
                continue;
            }
            let outside = !pattern;
            table[pattern as usize] = (1..=255u8)
                .filter(|&fill| fill & !outside == 0 && is_well_composed(pattern | fill))
                .min_by_key(|&fill| (fill.count_ones(), fill))
                .expect("filling all corners gives a well-composed cube");
        }
        table
    })
}

/// Turns outside points (`phi >= 0`) inside (setting them to `filled`, a negative value in voxels)
/// until every cube's corner pattern is well composed. Returns how many points changed.
pub(crate) fn make_well_composed(phi: &mut [f32], grid: &Grid, filled: f32) -> usize {
    debug_assert!(filled < 0.0);
    let table = fill_table();
    let [nx, ny, nz] = grid.dims;
    let corner_offsets: [usize; 8] =
        std::array::from_fn(|k| (k & 1) + nx * ((k >> 1 & 1) + ny * (k >> 2 & 1)));
    let mut changed = 0;
    loop {
        let mut pass_changed = 0;
        for z in 0..nz - 1 {
            for y in 0..ny - 1 {
                for x in 0..nx - 1 {
                    let base = grid.index(x, y, z);
                    let pattern = pattern_at(phi, base, &corner_offsets);
                    let fill = table[pattern as usize];
                    if fill != 0 {
                        for (k, offset) in corner_offsets.iter().enumerate() {
                            if fill & (1 << k) != 0 {
                                phi[base + offset] = filled;
                                pass_changed += 1;
                            }
                        }
                    }
                }
            }
        }
        if pass_changed == 0 {
            return changed;
        }
        changed += pass_changed;
    }
}

fn pattern_at(phi: &[f32], base: usize, corner_offsets: &[usize; 8]) -> u8 {
    let mut pattern = 0u8;
    for (k, offset) in corner_offsets.iter().enumerate() {
        if phi[base + offset] < 0.0 {
            pattern |= 1 << k;
        }
    }
    pattern
}

/// Whether every cube of the labelling passes the test surface nets needs (for the tests).
#[cfg(test)]
pub(crate) fn all_cubes_well_composed(phi: &[f32], grid: &Grid) -> bool {
    let [nx, ny, nz] = grid.dims;
    let corner_offsets: [usize; 8] =
        std::array::from_fn(|k| (k & 1) + nx * ((k >> 1 & 1) + ny * (k >> 2 & 1)));
    (0..nz - 1).all(|z| {
        (0..ny - 1).all(|y| {
            (0..nx - 1).all(|x| is_well_composed(pattern_at(phi, grid.index(x, y, z), &corner_offsets)))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_knows_the_ambiguous_patterns() {
        let table = fill_table();
        // One corner, one edge, one face inside: fine.
        for good in [0b0000_0001u8, 0b0000_0011, 0b0000_1111, 0b1111_1110] {
            assert_eq!(table[good as usize], 0, "{good:08b}");
        }
        // Two diagonal corners of a face: one more corner joins them.
        assert_eq!(table[0b0000_1001].count_ones(), 1);
        // Opposite corners of the cube: two more corners make a path.
        assert_eq!(table[0b1000_0001].count_ones(), 2);
        // Every pattern is fixed by its entry.
        for pattern in 0..=255u8 {
            assert!(is_well_composed(pattern | table[pattern as usize]), "{pattern:08b}");
            assert_eq!(table[pattern as usize] & pattern, 0);
        }
        // The good patterns: 2 (empty, full) plus those with both sets connected.
        let good = (0..=255u8).filter(|&p| is_well_composed(p)).count();
        assert!(good > 100 && good < 256, "{good}");
    }
}
