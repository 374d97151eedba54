//! Closest-point queries on a triangle surface through a linear BVH (Lauterbach et al. 2009): triangles
//! sorted along the Morton curve of their centroids, grouped by [`LEAF_SIZE`], and boxes merged pairwise
//! level by level up to one root.
//!
//! Why not obvhs' BVH, which the bake uses: its traversals are for rays, boxes and point containment, and
//! its PLOC builder runs single-threaded here (obvhs' `parallel` feature needs a crate the workspace does
//! not have). Measured with the 4M-triangle demo sphere and its LOD, on the shared 2-core machine: the
//! obvhs build took 9.3 s wall with `fast_build` and 4.0 s with `fastest_build`, this one 3.2 s wall
//! (0.9 s CPU) for both meshes under the same load, and the benchmark's peak memory fell from 1.18 GB to
//! 0.53 GB. Results are identical, as they must be (see below).
//!
//! The traversal is best-first (a priority queue of boxes by distance, nearest first) and stops at the
//! first box farther than the best triangle so far by more than the rounding between a box's distance
//! and its triangles'; among equally close triangles the lowest index wins. The answer is therefore
//! the exact closest point whatever the tree's shape, and the same on any number of threads. (Without
//! that slack, ties at vertices shared by several triangles went to different triangles in different
//! trees: 36 of 10,088 queries off a sphere's vertices.) Two things make it cheaper than a plain
//! best-first search with the same answers: the nearest child of the box just opened is opened next
//! without a trip through the queue while no queued box is nearer (the same boxes in the same order),
//! and a triangle whose own box lies beyond the reach is not tested (as a leaf of that one triangle
//! would not be opened). Measured on the fitting passes' searches, three scans (2,930 to 43,243
//! vertices) against their 500-triangle LODs both ways, bounded and not, one thread: 0.51 to 0.68 of
//! the time, every answer the same to the bit.
//! [`closest_in_tree`] is that search over any [`BoxTree`]: the bake runs it
//! through the BVH it already has for its rays, rather than holding this index beside it.

use crate::point_triangle::closest_point_barycentric;
use crate::{Aabb, MeshRef, Vec3};
use rayon::prelude::*;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Triangles per leaf. Measured on the 4M-triangle demo sphere against its 500-triangle LOD (one thread,
/// CPU seconds for 200 000 queries from the LOD): 2 -> 3.2 s, 4 -> 2.6 s, 8 -> 2.4 s, 16 -> 2.3 s; 8
/// keeps most of the gain with leaf boxes still tight.
const LEAF_SIZE: usize = 8;

/// The point of a surface nearest to a query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    pub triangle: u32,
    pub barycentric: Vec3,
    pub distance_squared: f32,
}

/// A mesh's triangles of non-zero area in a BVH. Zero-area triangles are left out: their points all lie
/// on edges of neighbouring triangles (or nowhere a surface exists), and the closest-point formula needs
/// a non-zero area.
pub struct SurfaceIndex {
    /// Corners of the kept triangles in Morton order, so that a leaf reads one contiguous block.
    corners: Vec<[Vec3; 3]>,
    /// Mesh triangle index of each entry of `corners`.
    triangles: Vec<u32>,
    /// `levels[0]` holds the leaf boxes (`LEAF_SIZE` consecutive triangles each); box `i` of level
    /// `k + 1` bounds boxes `2i` and `2i + 1` of level `k`. The last level is the root alone.
    levels: Vec<Vec<Aabb>>,
    /// The indexed mesh's triangle count, zero-area ones included.
    mesh_triangles: usize,
}

impl SurfaceIndex {
    /// `None` if no triangle has a non-zero area.
    pub fn new(mesh: MeshRef) -> Option<SurfaceIndex> {
        let triangle_positions =
            |t: usize| [0, 1, 2].map(|k| mesh.positions[mesh.indices[3 * t + k] as usize]);
        let mut keyed: Vec<(u64, u32)> = (0..mesh.triangle_count() as u32)
            .into_par_iter()
            .filter(|&t| {
                let [a, b, c] = triangle_positions(t as usize);
                (b - a).cross(c - a) != Vec3::ZERO
            })
            .map(|t| (0, t))
            .collect();
        if keyed.is_empty() {
            return None;
        }
        let centroid = |t: u32| {
            let [a, b, c] = triangle_positions(t as usize);
            (a + b + c) / 3.0
        };
        let bounds = keyed.iter().fold(Aabb::EMPTY, |b, &(_, t)| union(b, Aabb::from_points(&[centroid(t)])));
        keyed.par_iter_mut().for_each(|(code, t)| *code = morton_code(centroid(*t), &bounds));
        // (code, triangle) pairs are all distinct, so the order is unique.
        keyed.par_sort_unstable();

        let triangles: Vec<u32> = keyed.iter().map(|&(_, t)| t).collect();
        drop(keyed);
        let corners: Vec<[Vec3; 3]> = triangles.par_iter().map(|&t| triangle_positions(t as usize)).collect();
        let leaves: Vec<Aabb> =
            corners.par_chunks(LEAF_SIZE).map(|leaf| Aabb::from_points(leaf.as_flattened())).collect();
        let mut levels = vec![leaves];
        while let Some(below) = levels.last().filter(|level| level.len() > 1) {
            let above =
                below.par_chunks(2).map(|pair| pair.iter().fold(Aabb::EMPTY, |b, &c| union(b, c))).collect();
            levels.push(above);
        }
        Some(SurfaceIndex { corners, triangles, levels, mesh_triangles: mesh.triangle_count() })
    }

    /// The closest point of the surface to `p`. `scratch` is reused across queries.
    pub fn closest(&self, p: Vec3, scratch: &mut SearchScratch) -> ClosestPoint {
        closest_in_tree(self, p, scratch)
    }
}

/// A node of a [`SurfaceIndex`]: its level (0 for the leaves) in the high 32 bits, its place in the
/// level in the low ones.
fn level_node(level: usize, node: usize) -> u64 {
    ((level as u64) << 32) | node as u64
}

impl BoxTree for SurfaceIndex {
    type Children = [Option<u64>; 2];

    fn mesh_triangle_count(&self) -> usize {
        self.mesh_triangles
    }

    fn root(&self) -> u64 {
        level_node(self.levels.len() - 1, 0)
    }

    fn bounds(&self, node: u64) -> Aabb {
        self.levels[(node >> 32) as usize][node as u32 as usize]
    }

    fn visit(&self, node: u64, mut triangle: impl FnMut(u32, [Vec3; 3])) -> [Option<u64>; 2] {
        let (level, node) = ((node >> 32) as usize, node as u32 as usize);
        if level > 0 {
            // The last box of a level may have one child.
            let children = self.levels[level - 1].len();
            return [2 * node, 2 * node + 1]
                .map(|child| (child < children).then(|| level_node(level - 1, child)));
        }
        let first = node * LEAF_SIZE;
        let last = (first + LEAF_SIZE).min(self.corners.len());
        for (&corners, &t) in self.corners[first..last].iter().zip(&self.triangles[first..last]) {
            triangle(t, corners);
        }
        [None, None]
    }
}

/// A binary tree of boxes over some of a mesh's triangles, for [`closest_in_tree`]. Nodes are named by
/// any `u64` the tree chooses.
pub trait BoxTree {
    /// Triangles of the mesh the tree was built over (the indices it reports are below this), for a
    /// caller's check that the tree is of the mesh it has.
    fn mesh_triangle_count(&self) -> usize;
    /// The node whose box holds everything.
    fn root(&self) -> u64;
    /// The box of `node`, which holds every triangle below it.
    fn bounds(&self, node: u64) -> Aabb;
    /// What [`BoxTree::visit`] gives: a fixed array of slots, one a child at most (`[Option<u64>; 2]`
    /// for a binary tree), so that a search needs no allocation per node.
    type Children: IntoIterator<Item = Option<u64>>;
    /// The children of an inner node; for a leaf none, after calling `triangle` with the mesh index
    /// and the corners of each of its triangles. Triangles of zero area must be left out (the
    /// closest-point formula divides by the area).
    fn visit(&self, node: u64, triangle: impl FnMut(u32, [Vec3; 3])) -> Self::Children;
}

/// A borrowed tree is searched as the tree itself.
impl<T: BoxTree> BoxTree for &T {
    type Children = T::Children;

    fn mesh_triangle_count(&self) -> usize {
        (**self).mesh_triangle_count()
    }

    fn root(&self) -> u64 {
        (**self).root()
    }

    fn bounds(&self, node: u64) -> Aabb {
        (**self).bounds(node)
    }

    fn visit(&self, node: u64, triangle: impl FnMut(u32, [Vec3; 3])) -> T::Children {
        (**self).visit(node, triangle)
    }
}

/// Closest points on one mesh's surface behind a trait object: what code that must not be generic over
/// the tree (a stage's options, a library's entry point) takes from a caller who holds one, such as the
/// bake's BVH. Every [`BoxTree`] is one, through [`closest_in_tree`].
pub trait ClosestPoints: Sync {
    /// Triangles of the mesh the points are on (the indices [`ClosestPoint::triangle`] names are below
    /// this), for a caller's check that it is the mesh it has.
    fn mesh_triangle_count(&self) -> usize;
    /// The closest point to `p` within `max_distance_squared` (squared object units; infinity for
    /// any distance), as [`closest_in_tree_within`] finds it; `scratch` is reused across queries.
    fn closest_point(&self, p: Vec3, max_distance_squared: f32, scratch: &mut SearchScratch) -> ClosestPoint;
}

impl<T: BoxTree + Sync> ClosestPoints for T {
    fn mesh_triangle_count(&self) -> usize {
        BoxTree::mesh_triangle_count(self)
    }

    fn closest_point(&self, p: Vec3, max_distance_squared: f32, scratch: &mut SearchScratch) -> ClosestPoint {
        closest_in_tree_within(self, p, max_distance_squared, scratch)
    }
}

/// The closest point to `p` of the triangles in `tree`, by best-first search: a priority queue of boxes
/// by distance, nearest first, that stops at the first box farther than the best triangle so far (by
/// more than a rounding slack); among equally close triangles the lowest mesh index wins. The answer is therefore the exact
/// closest point whatever the tree's shape, the same from any tree over the same triangles, on any
/// number of threads. `scratch` is reused across queries. With no triangle, the triangle
/// is `u32::MAX` at an infinite distance.
pub fn closest_in_tree(tree: &impl BoxTree, p: Vec3, scratch: &mut SearchScratch) -> ClosestPoint {
    closest_in_tree_within(tree, p, f32::INFINITY, scratch)
}

/// [`closest_in_tree`] for a caller that only wants a point within `max_distance_squared` of `p`
/// (squared object units): the search starts as if a triangle had been found at that distance, so no
/// box beyond it is opened. What it finds within the bound (at the bound included) is what
/// [`closest_in_tree`] finds; with nothing there, the triangle is `u32::MAX` at an infinite distance.
/// A query far from the surface then costs little: the fitting passes' samples on a remeshing proxy
/// over an assembly's inner parts, which are dropped beyond their reach anyway.
pub fn closest_in_tree_within(
    tree: &impl BoxTree,
    p: Vec3,
    max_distance_squared: f32,
    scratch: &mut SearchScratch,
) -> ClosestPoint {
    let mut best =
        ClosestPoint { triangle: u32::MAX, barycentric: Vec3::ZERO, distance_squared: max_distance_squared };
    let root = tree.root();
    // A box's distance and its triangles' are rounded apart: a triangle whose closest point lies on
    // its box's face (a vertex shared with the best triangle) can come out nearer, or as near with a
    // lower index, than its box. Boxes are opened up to this slack beyond the best so far, so every
    // triangle the tie rule could pick is tried whatever the tree (2^-15 relative, and 2^-30 of the
    // squared coordinates for the subtractions near the surface).
    let absolute_slack = p.length_squared() * (-30f32).exp2();
    let reach = |best: f32| best + best * (-15f32).exp2() + absolute_slack;
    let mut opened_up_to = reach(best.distance_squared);
    let queue = &mut scratch.queue;
    queue.clear();
    // The box to open next: the nearest child of the last one opened, kept out of the queue while no
    // queued box is nearer (a push and a pop saved per level of the descent), else the queue's nearest.
    let mut next = Some(QueueEntry::new(box_distance_squared(&tree.bounds(root), p), root));
    loop {
        let entry = match next.take() {
            Some(entry) => entry,
            None => match queue.pop() {
                Some(Reverse(entry)) => entry,
                None => break,
            },
        };
        // Nearest box first: once the nearest remaining box is farther than the best triangle (and the
        // slack), every other one is too.
        if entry.distance_squared() > opened_up_to {
            break;
        }
        let children = tree.visit(entry.node, |triangle, [a, b, c]| {
            let (low, high) = (a.min(b).min(c), a.max(b).max(c));
            if (low - p).max(p - high).max(Vec3::ZERO).length_squared() > opened_up_to {
                return;
            }
            let barycentric = closest_point_barycentric(p, a, b, c);
            let on_surface = a * barycentric.x + b * barycentric.y + c * barycentric.z;
            let distance_squared = on_surface.distance_squared(p);
            if distance_squared < best.distance_squared
                || (distance_squared == best.distance_squared && triangle < best.triangle)
            {
                best = ClosestPoint { triangle, barycentric, distance_squared };
                opened_up_to = reach(distance_squared);
            }
        });
        for child in children.into_iter().flatten() {
            let distance_squared = box_distance_squared(&tree.bounds(child), p);
            if distance_squared > opened_up_to {
                continue;
            }
            let child = QueueEntry::new(distance_squared, child);
            match next {
                Some(held) if held <= child => queue.push(Reverse(child)),
                Some(held) => {
                    queue.push(Reverse(held));
                    next = Some(child);
                }
                None => next = Some(child),
            }
        }
        if let (Some(held), Some(Reverse(top))) = (next, queue.peek())
            && *top < held
        {
            queue.push(Reverse(held));
            next = None;
        }
    }
    if best.triangle == u32::MAX {
        best.distance_squared = f32::INFINITY;
    }
    best
}

/// Scratch space of a closest-point search (its queue of boxes), reused across queries so that a
/// query allocates nothing once the queue has grown.
#[derive(Debug, Default)]
pub struct SearchScratch {
    queue: BinaryHeap<Reverse<QueueEntry>>,
}

/// A box waiting in the best-first queue, ordered by its distance to the query.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct QueueEntry {
    /// Bits of the non-negative squared distance: for non-negative floats, integer order is numeric
    /// order, and an integer key makes the ordering total.
    distance_bits: u32,
    node: u64,
}

impl QueueEntry {
    fn new(distance_squared: f32, node: u64) -> QueueEntry {
        QueueEntry { distance_bits: distance_squared.to_bits(), node }
    }

    fn distance_squared(&self) -> f32 {
        f32::from_bits(self.distance_bits)
    }
}

fn union(a: Aabb, b: Aabb) -> Aabb {
    Aabb { min: a.min.min(b.min), max: a.max.max(b.max) }
}

fn box_distance_squared(aabb: &Aabb, p: Vec3) -> f32 {
    (aabb.min - p).max(p - aabb.max).max(Vec3::ZERO).length_squared()
}

/// 63-bit Morton code of `p` quantised to 2^21 steps per axis of `bounds`.
fn morton_code(p: Vec3, bounds: &Aabb) -> u64 {
    const STEPS: f32 = (1u32 << 21) as f32;
    let extent = (bounds.max - bounds.min).max(Vec3::splat(f32::MIN_POSITIVE));
    let cell = ((p - bounds.min) / extent * STEPS).clamp(Vec3::ZERO, Vec3::splat(STEPS - 1.0));
    spread_bits(cell.x as u64) | (spread_bits(cell.y as u64) << 1) | (spread_bits(cell.z as u64) << 2)
}

/// Inserts two zero bits after each of the low 21 bits of `x`.
fn spread_bits(mut x: u64) -> u64 {
    x &= 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mesh;

    #[test]
    fn morton_bits_interleave_x_y_z() {
        assert_eq!(spread_bits(0b1011), 0b1_000_001_001);
        assert_eq!(spread_bits(0x1f_ffff), 0x1249_2492_4924_9249);
        let bounds = Aabb { min: Vec3::ZERO, max: Vec3::ONE };
        assert_eq!(morton_code(Vec3::ZERO, &bounds), 0);
        assert_eq!(morton_code(Vec3::ONE, &bounds), (1u64 << 63) - 1);
    }

    #[test]
    fn tree_search_equals_brute_force() {
        // A strip of 37 triangles (not a power of two: the last leaf and the odd boxes are partial).
        let positions: Vec<Vec3> =
            (0..39).map(|i| Vec3::new(i as f32 * 0.3, (i % 2) as f32, (i as f32 * 0.7).sin())).collect();
        let indices: Vec<u32> = (0..37).flat_map(|i| [i, i + 1, i + 2]).collect();
        let mesh = Mesh::new(positions, indices);
        let index = SurfaceIndex::new((&mesh).into()).unwrap();
        let mut scratch = SearchScratch::default();
        for q in 0..200 {
            let p =
                Vec3::new(q as f32 * 0.06 - 0.5, (q as f32 * 1.3).cos() * 2.0, (q % 7) as f32 * 0.4 - 1.2);
            let found = index.closest(p, &mut scratch);
            let brute = (0..37)
                .map(|t| {
                    let [a, b, c] = mesh.triangle_positions(t);
                    let w = closest_point_barycentric(p, a, b, c);
                    (a * w.x + b * w.y + c * w.z).distance_squared(p)
                })
                .fold(f32::INFINITY, f32::min);
            assert_eq!(found.distance_squared, brute, "query {q}");
            // Bounded at, just under and over the distance: found exactly when within, as it was.
            for bound in [brute, brute.next_down(), brute * 4.0, 0.0] {
                let within = closest_in_tree_within(&index, p, bound, &mut scratch);
                if brute <= bound {
                    assert_eq!(within, found, "query {q} within {bound}");
                } else {
                    assert_eq!((within.triangle, within.distance_squared), (u32::MAX, f32::INFINITY));
                }
            }
        }
    }
}
