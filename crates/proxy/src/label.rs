//! Inside and outside of a possibly open, self-intersecting input: the shrink-wrap.
//!
//! The field `phi` (voxels, negative inside) is built from the unsigned distance `d`:
//! 1. the outside is flooded from the grid's faces through points farther than `closing` from every
//!    triangle, so it cannot pass through gaps and openings narrower than about `2 * closing`;
//! 2. it then creeps down towards the surface, one step at a time while `d` keeps decreasing and stays
//!    above `offset`: that brings it to the shell at distance `offset` all around, without letting it
//!    cross a gap (crossing one means climbing away from the far side again);
//! 3. outside points get `phi = d - offset` (positive), every other point `-|d - offset|`, so the
//!    zero level is the offset surface where the outside meets it and a cap across the gaps it did not
//!    enter. Enclosed empty space (the inside of closed parts, cavities) is inside.
//!
//! The rest of the module keeps the inside in one piece: enclosed outside pockets are filled, pieces
//! too small to matter are dropped and the others joined by bridges along shortest grid paths.

use crate::grid::Grid;
use std::collections::{BTreeMap, VecDeque};

/// Smallest magnitude of `phi`, voxels: surface nets puts a vertex at a grid point whose value is
/// exactly 0, where two cubes' vertices could coincide.
pub(crate) const MIN_MAGNITUDE: f32 = 1e-3;
/// `phi` of a point turned inside to mend the labelling, voxels: the surface passes just beyond it.
pub(crate) const FILLED: f32 = -0.1;
/// `phi` of the points along a bridge's path and of their face neighbours (its skin), voxels.
const BRIDGE: f32 = -1.0;
const BRIDGE_SKIN: f32 = -0.25;

/// `phi` from the unsigned distance (voxels), and the number of enclosed regions of empty space
/// (farther than `closing` from the input but out of the outside's reach) that became inside.
pub(crate) fn shrink_wrap(distance: &[f32], grid: &Grid, offset: f32, closing: f32) -> (Vec<f32>, usize) {
    let n = grid.len();
    let mut outside = vec![false; n];
    // Queues hold u32 points: half the memory of usize on the largest grids.
    let mut queue: VecDeque<u32> =
        (0..n).filter(|&i| grid.on_border(i) && distance[i] > closing).map(|i| i as u32).collect();
    for &i in &queue {
        outside[i as usize] = true;
    }
    while let Some(i) = queue.pop_front() {
        for j in grid.neighbours(i as usize) {
            if !outside[j] && distance[j] > closing {
                outside[j] = true;
                queue.push_back(j as u32);
            }
        }
    }
    // Creep towards the surface: every outside point is a start, in index order.
    let mut queue: VecDeque<u32> = (0..n).filter(|&i| outside[i]).map(|i| i as u32).collect();
    while let Some(i) = queue.pop_front() {
        let i = i as usize;
        for j in grid.neighbours(i) {
            if !outside[j] && distance[j] > offset && distance[j] < distance[i] {
                outside[j] = true;
                queue.push_back(j as u32);
            }
        }
    }
    let cavities = count_regions(grid, |i| !outside[i] && distance[i] > closing);
    let phi = distance
        .iter()
        .zip(&outside)
        .map(
            |(&d, &out)| {
                if out { (d - offset).max(MIN_MAGNITUDE) } else { -(d - offset).abs().max(MIN_MAGNITUDE) }
            },
        )
        .collect();
    (phi, cavities)
}

/// Outside points (`phi >= 0`) that the grid's faces cannot reach are turned inside. Returns how many
/// pockets there were.
pub(crate) fn fill_pockets(phi: &mut [f32], grid: &Grid) -> usize {
    let n = grid.len();
    let mut reached = vec![false; n];
    let mut queue: VecDeque<u32> =
        (0..n).filter(|&i| grid.on_border(i) && phi[i] >= 0.0).map(|i| i as u32).collect();
    for &i in &queue {
        reached[i as usize] = true;
    }
    while let Some(i) = queue.pop_front() {
        for j in grid.neighbours(i as usize) {
            if !reached[j] && phi[j] >= 0.0 {
                reached[j] = true;
                queue.push_back(j as u32);
            }
        }
    }
    let pockets = count_regions(grid, |i| phi[i] >= 0.0 && !reached[i]);
    for (value, reached) in phi.iter_mut().zip(reached) {
        if *value >= 0.0 && !reached {
            *value = FILLED;
        }
    }
    pockets
}

/// Face-connected regions of the points `member` selects.
fn count_regions(grid: &Grid, member: impl Fn(usize) -> bool) -> usize {
    label_regions(grid, member).1.len()
}

/// The region of every point (`u32::MAX` outside all) and each region's size, regions numbered in
/// order of their lowest point.
fn label_regions(grid: &Grid, member: impl Fn(usize) -> bool) -> (Vec<u32>, Vec<usize>) {
    let n = grid.len();
    let mut label = vec![u32::MAX; n];
    let mut sizes = Vec::new();
    let mut queue = VecDeque::new();
    for start in 0..n {
        if label[start] != u32::MAX || !member(start) {
            continue;
        }
        let id = sizes.len() as u32;
        label[start] = id;
        queue.push_back(start as u32);
        let mut size = 0;
        while let Some(i) = queue.pop_front() {
            size += 1;
            for j in grid.neighbours(i as usize) {
                if label[j] == u32::MAX && member(j) {
                    label[j] = id;
                    queue.push_back(j as u32);
                }
            }
        }
        sizes.push(size);
    }
    (label, sizes)
}

/// What [`unite`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Union {
    /// Inside pieces before.
    pub pieces: usize,
    pub islands_dropped: usize,
    pub bridges: usize,
    /// Grid points along the bridges' paths (their skins not counted).
    pub bridge_points: usize,
}

/// Makes the inside one face-connected piece: pieces of fewer than `min_points` grid points (except
/// the largest piece) are dropped, the rest joined by a minimum spanning tree of shortest grid paths
/// through the outside (Kruskal over the closest pair of points of each two neighbouring pieces),
/// made solid with their face neighbours.
/// Needs a well-composed labelling, where face-connected pieces never share a cube, so that dropping
/// a piece leaves every cube well composed.
pub(crate) fn unite(phi: &mut [f32], grid: &Grid, min_points: usize) -> Union {
    let (label, sizes) = label_regions(grid, |i| phi[i] < 0.0);
    let mut union = Union { pieces: sizes.len(), ..Union::default() };
    if sizes.len() <= 1 {
        return union;
    }
    let largest = (0..sizes.len()).max_by_key(|&k| (sizes[k], std::cmp::Reverse(k))).unwrap_or(0);
    let dropped: Vec<bool> = (0..sizes.len()).map(|k| k != largest && sizes[k] < min_points).collect();
    union.islands_dropped = dropped.iter().filter(|&&d| d).count();
    for (value, &l) in phi.iter_mut().zip(&label) {
        if l != u32::MAX && dropped[l as usize] {
            *value = value.abs().max(MIN_MAGNITUDE);
        }
    }
    if sizes.len() - union.islands_dropped <= 1 {
        return union;
    }

    // Breadth-first search from all kept pieces at once: each outside point learns its nearest piece
    // (the first to reach it), the distance in steps and the step it came from.
    let n = grid.len();
    let mut owner = vec![u32::MAX; n];
    let mut steps = vec![0u32; n];
    let mut parent = vec![u32::MAX; n];
    let mut queue = VecDeque::new();
    for i in 0..n {
        if label[i] != u32::MAX && !dropped[label[i] as usize] {
            owner[i] = label[i];
            queue.push_back(i as u32);
        }
    }
    while let Some(i) = queue.pop_front() {
        let i = i as usize;
        for j in grid.neighbours(i) {
            if owner[j] == u32::MAX && phi[j] >= 0.0 {
                owner[j] = owner[i];
                steps[j] = steps[i] + 1;
                parent[j] = i as u32;
                queue.push_back(j as u32);
            }
        }
    }
    // The shortest link between each two pieces whose regions touch: (length, first point, second).
    let mut links: BTreeMap<(u32, u32), (u32, usize, usize)> = BTreeMap::new();
    for i in 0..n {
        if owner[i] == u32::MAX {
            continue;
        }
        for j in grid.neighbours(i).filter(|&j| j > i) {
            let (a, b) = (owner[i], owner[j]);
            if b == u32::MAX || a == b {
                continue;
            }
            let link = (steps[i] + steps[j] + 1, i, j);
            let key = (a.min(b), a.max(b));
            links.entry(key).and_modify(|best| *best = (*best).min(link)).or_insert(link);
        }
    }
    // (bridge length in steps, start point, end point) and the two pieces it joins.
    type Bridge = ((u32, usize, usize), (u32, u32));
    let mut edges: Vec<Bridge> = links.into_iter().map(|(k, v)| (v, k)).collect();
    edges.sort_unstable();
    let mut root: Vec<u32> = (0..sizes.len() as u32).collect();
    fn find(root: &mut [u32], mut k: u32) -> u32 {
        while root[k as usize] != k {
            root[k as usize] = root[root[k as usize] as usize];
            k = root[k as usize];
        }
        k
    }
    for ((_, i, j), (a, b)) in edges {
        let (ra, rb) = (find(&mut root, a), find(&mut root, b));
        if ra == rb {
            continue;
        }
        root[ra.max(rb) as usize] = ra.min(rb);
        union.bridges += 1;
        for start in [i, j] {
            // Seeds (points of the pieces) have no parent; every other point on the way is outside
            // or already part of a bridge.
            let mut p = start;
            while parent[p] != u32::MAX {
                if phi[p] != BRIDGE {
                    phi[p] = BRIDGE;
                    union.bridge_points += 1;
                }
                // A skin of face neighbours makes the tube about two voxels thick, which the
                // simplifier can thin without pinching it (a one-point path was pinched at a few
                // thousand triangles).
                for q in grid.neighbours(p) {
                    if phi[q] >= 0.0 {
                        phi[q] = BRIDGE_SKIN;
                    }
                }
                p = parent[p] as usize;
            }
        }
    }
    union
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::{Aabb, Vec3};

    fn grid(n: usize) -> Grid {
        Grid { dims: [n; 3], origin: Vec3::ZERO, voxel: 1.0 }
    }

    #[test]
    fn shrink_wrap_of_a_hollow_ball_is_solid_and_offset() {
        let g = grid(20);
        let centre = Vec3::splat(9.5);
        // A sphere of radius 6 (an unsigned distance: open inside as well).
        let distance: Vec<f32> = (0..g.len())
            .map(|i| {
                let [x, y, z] = g.coords(i);
                ((Vec3::new(x as f32, y as f32, z as f32) - centre).length() - 6.0).abs()
            })
            .collect();
        let (phi, cavities) = shrink_wrap(&distance, &g, 0.75, 2.0);
        assert_eq!(cavities, 1);
        for (i, &value) in phi.iter().enumerate() {
            let [x, y, z] = g.coords(i);
            let r = (Vec3::new(x as f32, y as f32, z as f32) - centre).length();
            assert_eq!(value < 0.0, r <= 6.75, "point at radius {r}: phi {value}");
        }
    }

    #[test]
    fn pockets_are_filled_and_pieces_bridged() {
        let g = Grid::around(Aabb { min: Vec3::ZERO, max: Vec3::splat(11.0) }, 11, 2);
        let mut phi = vec![1.0f32; g.len()];
        // A hollow 5^3 cube (one pocket) and a separate 2x2x2 block.
        for z in 3..8 {
            for y in 3..8 {
                for x in 3..8 {
                    let shell = [x, y, z].iter().any(|&c| c == 3 || c == 7);
                    if shell {
                        phi[g.index(x, y, z)] = -1.0;
                    }
                }
            }
        }
        for z in 10..12 {
            for y in 10..12 {
                for x in 10..12 {
                    phi[g.index(x, y, z)] = -1.0;
                }
            }
        }
        assert_eq!(fill_pockets(&mut phi, &g), 1);
        assert!(phi[g.index(5, 5, 5)] < 0.0);
        let kept = phi.clone();
        let united = unite(&mut phi, &g, 8);
        assert_eq!((united.pieces, united.islands_dropped, united.bridges), (2, 0, 1));
        // From (7,7,7) to (10,10,10): 9 steps, 8 new points.
        assert_eq!(united.bridge_points, 8);
        assert_eq!(label_regions(&g, |i| phi[i] < 0.0).1.len(), 1);
        // With a larger minimum the block is dropped instead.
        let mut phi = kept;
        let united = unite(&mut phi, &g, 9);
        assert_eq!((united.islands_dropped, united.bridges), (1, 0));
        assert!(phi[g.index(10, 10, 10)] > 0.0);
    }
}
