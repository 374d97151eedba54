//! A 4-wide BVH made from obvhs's binary one, and its ray traversals: each node holds its four
//! children's boxes axis by axis (four x minima in one SIMD vector, and so on), so one ray meets all
//! four boxes in a dozen vector operations where the binary tree tests one box at a time and reduces
//! it across lanes. This is the layout of Embree's BVH4; its collapse takes, at each node, the child
//! of largest surface area apart until there are four (Wald et al., "Getting Rid of Packets", 2008).
//!
//! What goes in: a [`Bvh2`] whose leaves hold one primitive each (what `tracer::build_bvh` builds).
//! What comes out: nodes of 112 bytes, about one for two primitives (some 56 bytes a primitive, against
//! the binary tree's 64), traversed for the nearest hit ([`Bvh4::nearest`], or four rays' at once,
//! [`Bvh4::nearest4`]) or for any hit ([`Bvh4::any`]), and walked node by node for closest-point
//! searches ([`Bvh4::lane_bounds`], [`Bvh4::lane`]). Primitives are named by their slot, the binary
//! tree's `primitive_indices` order.

use glam::{BVec4A, Vec4};
use obvhs::{aabb::Aabb, bvh2::Bvh2, fast_stack, faststack::FastStack, ray::Ray};
use rayon::prelude::*;

/// A lane's child is this bit and a primitive's slot, or an inner node's index without it.
const LEAF: u32 = 1 << 31;
/// The child of a lane that holds nothing.
const EMPTY: u32 = u32::MAX;

/// Four children's boxes, axis by axis, and what each child is. An empty lane's box is +inf..+inf:
/// a ray with a finite `tmax` misses it whatever its direction (its near distance is +inf along a
/// positive axis, its far distance -inf along a negative one).
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub(crate) struct Node4 {
    min: [Vec4; 3],
    max: [Vec4; 3],
    child: [u32; 4],
}

impl Node4 {
    const EMPTY: Node4 = Node4 { min: [Vec4::INFINITY; 3], max: [Vec4::INFINITY; 3], child: [EMPTY; 4] };

    fn set_lane(&mut self, lane: usize, aabb: &Aabb, child: u32) {
        for axis in 0..3 {
            self.min[axis][lane] = aabb.min[axis];
            self.max[axis][lane] = aabb.max[axis];
        }
        self.child[lane] = child;
    }
}

/// What a lane of a node holds ([`Bvh4::lane`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Lane {
    Inner(u32),
    Primitive(u32),
    Empty,
}

/// Four rays for [`Bvh4::nearest4`], axis by axis with a lane a ray (four origins' x in one vector,
/// and so on), and the bounds of their origins and inverse directions, with which a node's four
/// boxes are met by all four in one pass. A lane without a ray has a negative `tmax`: it meets
/// nothing, and its origin and direction are another lane's, so that the bounds hold the rays only.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Packet {
    pub origin: [Vec4; 3],
    pub direction: [Vec4; 3],
    /// obvhs's `Ray::inv_direction`, so that the boxes are met as [`Bvh4::nearest`] meets them.
    inverse: [Vec4; 3],
    pub tmin: Vec4,
    pub tmax: Vec4,
    /// Per axis: the least and greatest origin and inverse direction of the four, each in all four
    /// lanes, and whether the inverse directions are negative.
    origin_bounds: [[Vec4; 2]; 3],
    inverse_bounds: [[Vec4; 2]; 3],
    negative: [bool; 3],
}

impl Packet {
    /// The rays of `rays` in their lanes (a `None` lane meets nothing). `None` when all are `None`,
    /// or when the rays' directions differ in sign along some axis (their inverse directions then
    /// span infinity and bound nothing): such rays are walked alone.
    pub(crate) fn new(rays: &[Option<Ray>; 4]) -> Option<Packet> {
        let first = rays.iter().flatten().next()?;
        let filler = Ray { tmax: -1.0, ..*first };
        let rays = rays.map(|ray| ray.unwrap_or(filler));
        let by_lane =
            |of: fn(&Ray) -> glam::Vec3A| [0, 1, 2].map(|a| Vec4::from_array(rays.map(|r| of(&r)[a])));
        let (origin, inverse) = (by_lane(|r| r.origin), by_lane(|r| r.inv_direction));
        let negative = inverse.map(|axis| axis.is_negative_bitmask());
        if negative.iter().any(|&signs| signs != 0 && signs != 0b1111) {
            return None;
        }
        let bounds = |axis: Vec4| [Vec4::splat(axis.min_element()), Vec4::splat(axis.max_element())];
        Some(Packet {
            origin,
            direction: by_lane(|r| r.direction),
            inverse,
            tmin: Vec4::from_array(rays.map(|r| r.tmin)),
            tmax: Vec4::from_array(rays.map(|r| r.tmax)),
            origin_bounds: origin.map(bounds),
            inverse_bounds: inverse.map(bounds),
            negative: negative.map(|signs| signs != 0),
        })
    }

    /// Which rays meet lane `lane` of `node`: each ray's own box test, as [`OneRay`] makes it.
    #[inline(always)]
    fn rays_meeting(&self, node: &Node4, lane: usize) -> u32 {
        let corner = |c: &[Vec4; 3]| c.map(|axis| Vec4::splat(axis[lane]));
        let box_lanes = [corner(&node.min), corner(&node.max)];
        slabs(&box_lanes, &self.origin, &self.inverse, self.tmin, self.tmax).0.bitmask()
    }

    /// The lanes of `node` that some ray may meet, and a distance no farther than any ray meets
    /// each: interval arithmetic on the bounds. Subtraction and multiplication round monotonically,
    /// so what is computed from the extreme origins and inverse directions bounds what each ray's
    /// own test computes: a lane that any ray meets is met here.
    #[inline(always)]
    fn meet_bounds(&self, node: &Node4) -> (u32, Vec4) {
        let mut near_of = Vec4::splat(self.tmin.min_element());
        let mut far_of = Vec4::splat(self.tmax.max_element());
        for axis in 0..3 {
            let [origin_low, origin_high] = self.origin_bounds[axis];
            let [inverse_low, inverse_high] = self.inverse_bounds[axis];
            // Entered through the min plane along a positive direction, the max plane along a
            // negative one: the entry is least from the origin nearest that plane's far side.
            let (entry, exit) = if self.negative[axis] {
                (node.max[axis] - origin_low, node.min[axis] - origin_high)
            } else {
                (node.min[axis] - origin_high, node.max[axis] - origin_low)
            };
            near_of = near_of.max((entry * inverse_low).min(entry * inverse_high));
            far_of = far_of.min((exit * inverse_low).max(exit * inverse_high));
        }
        (near_of.cmple(far_of).bitmask(), near_of)
    }
}

/// What [`Bvh4::traverse`] walks the tree for: one ray or four.
trait Probe {
    /// The lanes of `node` met (a bit a lane) and how near each is met (for four rays: the
    /// nearest of those that meet it).
    fn meet(&mut self, node: &Node4) -> (u32, Vec4);
    /// How far the probe still looks: lanes met beyond it are passed over.
    fn reach(&self) -> f32;
    /// Visits the primitive `slot` in lane `lane` of `node`, the node last met; whether to stop.
    fn visit(&mut self, node: &Node4, lane: usize, slot: u32) -> bool;
}

/// The slab test in four lanes: lane k's box (`[min, max]`, axis by axis) against lane k's ray from
/// `origin` with `inverse` direction within `tmin..=tmax`; which lanes meet and from how near. One
/// ray against a node's four boxes ([`OneRay`]) and four rays against one box
/// ([`Packet::rays_meeting`]) are this test with the other side splatted, so each ray meets a box
/// the same way, bit for bit, in both walks.
#[inline(always)]
fn slabs(
    [min, max]: &[[Vec4; 3]; 2],
    origin: &[Vec4; 3],
    inverse: &[Vec4; 3],
    tmin: Vec4,
    tmax: Vec4,
) -> (BVec4A, Vec4) {
    let (mut near_of, mut far_of) = (tmin, tmax);
    for axis in 0..3 {
        let a = (min[axis] - origin[axis]) * inverse[axis];
        let b = (max[axis] - origin[axis]) * inverse[axis];
        near_of = near_of.max(a.min(b));
        far_of = far_of.min(a.max(b));
    }
    (near_of.cmple(far_of), near_of)
}

/// One ray; `visit(slot, ray)` may shrink `ray.tmax` and says whether to stop.
struct OneRay<'r, V> {
    ray: &'r mut Ray,
    origin: [Vec4; 3],
    inverse: [Vec4; 3],
    visit: V,
}

impl<'r, V: FnMut(u32, &mut Ray) -> bool> OneRay<'r, V> {
    fn new(ray: &'r mut Ray, visit: V) -> Self {
        // Empty lanes are missed only by a finite tmax.
        ray.tmax = ray.tmax.min(f32::MAX);
        let origin = [ray.origin.x, ray.origin.y, ray.origin.z].map(Vec4::splat);
        let inverse = [ray.inv_direction.x, ray.inv_direction.y, ray.inv_direction.z].map(Vec4::splat);
        OneRay { ray, origin, inverse, visit }
    }
}

impl<V: FnMut(u32, &mut Ray) -> bool> Probe for OneRay<'_, V> {
    #[inline(always)]
    fn meet(&mut self, node: &Node4) -> (u32, Vec4) {
        let (tmin, tmax) = (Vec4::splat(self.ray.tmin), Vec4::splat(self.ray.tmax));
        let (met, near_of) = slabs(&[node.min, node.max], &self.origin, &self.inverse, tmin, tmax);
        (met.bitmask(), near_of)
    }

    #[inline(always)]
    fn reach(&self) -> f32 {
        self.ray.tmax
    }

    #[inline(always)]
    fn visit(&mut self, _node: &Node4, _lane: usize, slot: u32) -> bool {
        (self.visit)(slot, self.ray)
    }
}

/// Four rays looking for their nearest primitives; `intersect(slot, packet)` gives the four
/// distances to primitive `slot`.
struct FourRays<'p, I> {
    packet: &'p mut Packet,
    intersect: I,
    /// Each ray's nearest primitive so far and its distance.
    nearest: [Option<(u32, f32)>; 4],
}

impl<I: FnMut(u32, &Packet) -> Vec4> Probe for FourRays<'_, I> {
    #[inline(always)]
    fn meet(&mut self, node: &Node4) -> (u32, Vec4) {
        self.packet.meet_bounds(node)
    }

    #[inline(always)]
    fn reach(&self) -> f32 {
        self.packet.tmax.max_element()
    }

    /// Tests the primitive against the rays that meet its lane, each taking it if nearer (or
    /// equally near and of a lower slot) than what it has.
    #[inline(always)]
    fn visit(&mut self, node: &Node4, lane: usize, slot: u32) -> bool {
        let met = self.packet.rays_meeting(node, lane);
        if met == 0 {
            return false;
        }
        let t = (self.intersect)(slot, self.packet);
        let tmax = self.packet.tmax;
        let lower = (0..4).fold(0, |rays, ray| {
            rays | u32::from(self.nearest[ray].is_none_or(|(best, _)| slot < best)) << ray
        });
        let mut rays = met & (t.cmplt(tmax).bitmask() | (t.cmpeq(tmax).bitmask() & lower));
        while rays != 0 {
            let ray = rays.trailing_zeros() as usize;
            rays &= rays - 1;
            self.packet.tmax[ray] = t[ray];
            self.nearest[ray] = Some((slot, t[ray]));
        }
        false
    }
}

pub(crate) struct Bvh4 {
    nodes: Vec<Node4>,
    /// The box of everything (the root's four lanes together).
    bounds: Aabb,
    /// Entries a traversal's stack may need: three a level (the lanes not taken at once), and one.
    stack_size: usize,
}

impl Bvh4 {
    /// The 4-wide tree over the same primitives and boxes as `bvh`: its first [`PARALLEL_BELOW`]
    /// levels on one thread, then the subtrees below them on every core, each counted and then written
    /// into its own part of one list. The list starts as untouched zero pages, so that the kernel's
    /// zeroing of them (first touch runs at about 0.5 GB/s a core here) is spread over the cores too.
    /// The same nodes in the same order whatever the thread count.
    ///
    /// Panics if a leaf of `bvh` holds more than one primitive (the tracer's builder makes one a
    /// leaf; a lane names one primitive).
    pub(crate) fn from_bvh2(bvh: &Bvh2) -> Bvh4 {
        let Some(root) = bvh.nodes.first() else {
            return Bvh4 { nodes: Vec::new(), bounds: Aabb::empty(), stack_size: 1 };
        };
        let mut top_nodes = [Node4::EMPTY; TOP_NODES_MAX];
        let top = walk(bvh, 0, 0, Some(PARALLEL_BELOW), |index, node| top_nodes[index] = node);
        let counts: Vec<usize> =
            top.cut.par_iter().map(|cut| walk(bvh, cut.binary, 0, None, |_, _| {}).nodes).collect();
        let mut nodes: Vec<Node4> = bytemuck::zeroed_vec(top.nodes + counts.iter().sum::<usize>());
        let (head, mut rest) = nodes.split_at_mut(top.nodes);
        head.copy_from_slice(&top_nodes[..top.nodes]);
        let mut parts = Vec::with_capacity(counts.len());
        let mut offset = top.nodes;
        for (cut, &count) in top.cut.iter().zip(&counts) {
            let (part, tail) = rest.split_at_mut(count);
            head[cut.node as usize].child[cut.lane] = offset as u32;
            parts.push((cut.binary, offset as u32, part));
            (rest, offset) = (tail, offset + count);
        }
        let depth = parts
            .into_par_iter()
            .map(|(binary, first, part)| {
                PARALLEL_BELOW + walk(bvh, binary, first, None, |index, node| part[index] = node).depth
            })
            .max()
            .unwrap_or(0)
            .max(top.depth);
        Bvh4 { nodes, bounds: *root.aabb(), stack_size: 3 * depth + 1 }
    }

    /// The nearest primitive along `ray` and its distance: `intersect(slot, ray)` gives the distance
    /// to primitive `slot` within `ray.tmin..=ray.tmax` (+inf for a miss), and `ray.tmax` shrinks to
    /// each nearer hit. Equally near primitives: the lowest slot wins, whatever the order they are met
    /// in, so that [`Bvh4::nearest4`] finds the same.
    pub(crate) fn nearest(
        &self,
        mut ray: Ray,
        mut intersect: impl FnMut(u32, &Ray) -> f32,
    ) -> Option<(u32, f32)> {
        let mut nearest: Option<(u32, f32)> = None;
        self.traverse(&mut OneRay::new(&mut ray, |slot, ray: &mut Ray| {
            let t = intersect(slot, ray);
            if t < ray.tmax || (t == ray.tmax && nearest.is_none_or(|(best, _)| slot < best)) {
                ray.tmax = t;
                nearest = Some((slot, t));
            }
            false
        }));
        nearest
    }

    /// [`Bvh4::nearest`] for the four rays of `packet` at once, walked together: a node is entered
    /// while any of them may still find something nearer in it, its four boxes met by the four rays
    /// at once ([`Packet`]'s bounds), and a primitive tested against the rays that meet its own box
    /// (each ray's test, as [`Bvh4::nearest`] makes it) in one SIMD pass (`intersect(slot, packet)`:
    /// the four distances, as [`Bvh4::nearest`]'s `intersect` gives one). Each ray finds what it
    /// finds alone, the same primitive and distance. What is saved is node visits when the rays are
    /// close together: a texel's four samples walk nearly the same nodes (18.7 visits for the four
    /// on the bake's rays, against 14.6 for each alone).
    pub(crate) fn nearest4(
        &self,
        packet: &mut Packet,
        intersect: impl FnMut(u32, &Packet) -> Vec4,
    ) -> [Option<(u32, f32)>; 4] {
        packet.tmax = packet.tmax.min(Vec4::splat(f32::MAX));
        let mut probe = FourRays { packet, intersect, nearest: [None; 4] };
        self.traverse(&mut probe);
        probe.nearest
    }

    /// Whether some primitive lies along `ray` (`intersect` as for [`Bvh4::nearest`]); stops at the
    /// first.
    pub(crate) fn any(&self, mut ray: Ray, mut intersect: impl FnMut(u32, &Ray) -> f32) -> bool {
        let mut found = false;
        self.traverse(&mut OneRay::new(&mut ray, |slot, ray: &mut Ray| {
            found = intersect(slot, ray) <= ray.tmax;
            found
        }));
        found
    }

    /// Visits the primitives whose lanes `probe` meets, nearer boxes first, until the probe says stop.
    ///
    /// The order is that of a stack onto which each node's inner lanes are pushed farthest first
    /// (equally near ones in lane order), its leaves visited in lane order before. But the nearest inner
    /// lane is not pushed and popped: the walk goes down to it at once, and the usual cases of one or
    /// two inner lanes met are told apart without a sort. What this saves is branches, not memory: on
    /// the bake's rays, on one thread, a ray traced twice in a row costs twice the time (its nodes are
    /// in cache the second time), so the walk is bound by its mispredicted branches, not by its loads.
    #[inline]
    fn traverse(&self, probe: &mut impl Probe) {
        if self.nodes.is_empty() {
            return;
        }
        fast_stack!((u32, f32), (96, 192), self.stack_size, stack, {
            let mut index = 0u32;
            loop {
                let node = &self.nodes[index as usize];
                let (hits, near_of) = probe.meet(node);
                // The LEAF bit is the sign bit; an empty lane has it too but is never met.
                let leaf_lanes = (0..4).fold(0, |lanes, lane| lanes | (node.child[lane] >> 31) << lane);
                let mut leaves = hits & leaf_lanes;
                while leaves != 0 {
                    let lane = leaves.trailing_zeros() as usize;
                    leaves &= leaves - 1;
                    if probe.visit(node, lane, node.child[lane] & !LEAF) {
                        return;
                    }
                }
                // Inner lanes beyond a nearer hit found in this node's leaves would be popped and
                // passed over; they are left out at once.
                let reach = probe.reach();
                let mut inner = hits & !leaf_lanes & near_of.cmple(Vec4::splat(reach)).bitmask();
                let next = match inner.count_ones() {
                    0 => None,
                    1 => Some(node.child[inner.trailing_zeros() as usize]),
                    2 => {
                        let first = inner.trailing_zeros() as usize;
                        let second = (inner & (inner - 1)).trailing_zeros() as usize;
                        // Equally near: the later lane is on top of the stack, so it goes first.
                        let (go, push) = if near_of[first].total_cmp(&near_of[second]).is_lt() {
                            (first, second)
                        } else {
                            (second, first)
                        };
                        stack.push((node.child[push], near_of[push]));
                        Some(node.child[go])
                    }
                    count => {
                        // Farthest first, equally near ones in lane order: an insertion sort.
                        let mut sorted = [(0u32, 0f32); 4];
                        for placed in 0..count as usize {
                            let lane = inner.trailing_zeros() as usize;
                            inner &= inner - 1;
                            let entry = (node.child[lane], near_of[lane]);
                            let mut at = placed;
                            while at > 0 && sorted[at - 1].1.total_cmp(&entry.1).is_lt() {
                                sorted[at] = sorted[at - 1];
                                at -= 1;
                            }
                            sorted[at] = entry;
                        }
                        let (nearest, farther) = sorted[..count as usize].split_last().expect("3 or 4");
                        for &entry in farther {
                            stack.push(entry);
                        }
                        Some(nearest.0)
                    }
                };
                index = match next {
                    Some(child) => child,
                    None => loop {
                        let Some((child, near)) = stack.pop() else { return };
                        if near <= probe.reach() {
                            break child;
                        }
                    },
                };
            }
        });
    }

    /// The box of everything.
    pub(crate) fn bounds(&self) -> &Aabb {
        &self.bounds
    }

    /// The root node's index (its lanes hold the whole tree), `None` for a tree of nothing.
    pub(crate) fn root(&self) -> Option<u32> {
        (!self.nodes.is_empty()).then_some(0)
    }

    /// What lane `lane` (0 to 3) of node `node` holds.
    pub(crate) fn lane(&self, node: u32, lane: usize) -> Lane {
        match self.nodes[node as usize].child[lane] {
            EMPTY => Lane::Empty,
            child if child & LEAF != 0 => Lane::Primitive(child & !LEAF),
            child => Lane::Inner(child),
        }
    }

    /// The box of lane `lane` of node `node` (+inf..+inf for an empty lane).
    pub(crate) fn lane_bounds(&self, node: u32, lane: usize) -> Aabb {
        let node = &self.nodes[node as usize];
        let corner = |c: &[Vec4; 3]| glam::Vec3A::new(c[0][lane], c[1][lane], c[2][lane]);
        Aabb { min: corner(&node.min), max: corner(&node.max) }
    }

    /// Levels of nodes on the longest path from the root.
    #[cfg(test)]
    pub(crate) fn depth(&self) -> usize {
        (self.stack_size - 1) / 3
    }
}

/// Levels of 4-wide nodes made on one thread before the subtrees below them are made in parallel: up
/// to 4^3 = 64 subtrees, enough to keep 16 cores busy to the end.
const PARALLEL_BELOW: usize = 3;
/// Nodes in those levels at most: 1 + 4 + 16.
const TOP_NODES_MAX: usize = (4usize.pow(PARALLEL_BELOW as u32) - 1) / 3;

/// What [`walk`] found of a subtree.
struct Walk {
    /// 4-wide nodes made.
    nodes: usize,
    /// Levels of them.
    depth: usize,
    /// The inner lanes left empty at the cut level, in order, for the subtrees below them.
    cut: Vec<Cut>,
}

/// A lane whose subtree is made apart: `child[lane]` of the walk's node `node` is to name the 4-wide
/// node made from `binary`.
struct Cut {
    binary: u32,
    node: u32,
    lane: usize,
}

/// Makes the 4-wide nodes of the binary subtree at `binary`, down to `cut_at` levels (its inner lanes
/// there left to [`Walk::cut`]) or to its leaves, giving each to `place` with its index in the walk
/// (0 for the subtree's root); an inner lane names its child as `first` plus that index.
fn walk(
    bvh: &Bvh2,
    binary: u32,
    first: u32,
    cut_at: Option<usize>,
    mut place: impl FnMut(usize, Node4),
) -> Walk {
    let mut walk = Walk { nodes: 1, depth: 1, cut: Vec::new() };
    // (binary node, its index in the walk, level)
    let mut pending = vec![(binary, 0u32, 1usize)];
    while let Some((binary, index, level)) = pending.pop() {
        walk.depth = walk.depth.max(level);
        let mut node = Node4::EMPTY;
        let (lanes, count) = collapse(bvh, binary);
        for (lane, &child) in lanes[..count].iter().enumerate() {
            let child_node = &bvh.nodes[child as usize];
            let id = if child_node.is_leaf() {
                assert_eq!(child_node.prim_count, 1, "a BVH4 lane names one primitive");
                LEAF | child_node.first_index
            } else if cut_at == Some(level) {
                walk.cut.push(Cut { binary: child, node: index, lane });
                EMPTY
            } else {
                let child_index = walk.nodes as u32;
                walk.nodes += 1;
                pending.push((child, child_index, level + 1));
                first + child_index
            };
            node.set_lane(lane, child_node.aabb(), id);
        }
        place(index as usize, node);
    }
    walk
}

/// Up to four nodes of `bvh` below `binary` that together hold everything under it: its two children,
/// then the inner one of largest surface area replaced by its own two, until there are four or only
/// leaves. A leaf `binary` (a tree of one primitive) is its own one lane.
fn collapse(bvh: &Bvh2, binary: u32) -> ([u32; 4], usize) {
    let node = &bvh.nodes[binary as usize];
    if node.is_leaf() {
        return ([binary, 0, 0, 0], 1);
    }
    // A leaf's area is -inf: never taken apart.
    let area = |index: u32| {
        let node = &bvh.nodes[index as usize];
        if node.is_leaf() { f32::NEG_INFINITY } else { node.aabb().half_area() }
    };
    let mut lanes = [node.first_index, node.first_index + 1, 0, 0];
    let mut areas = [area(lanes[0]), area(lanes[1]), 0.0, 0.0];
    let mut count = 2;
    while count < 4 {
        let widest =
            (1..count).fold(0, |widest, lane| if areas[lane] > areas[widest] { lane } else { widest });
        if areas[widest] == f32::NEG_INFINITY {
            break;
        }
        let first = bvh.nodes[lanes[widest] as usize].first_index;
        (lanes[widest], lanes[count]) = (first, first + 1);
        (areas[widest], areas[count]) = (area(first), area(first + 1));
        count += 1;
    }
    (lanes, count)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;
    use obvhs::rt_triangle::RtTriangle;

    /// The walk as a plain stack gives it: a node's four boxes tested against the ray as it enters
    /// the node, then its lanes met in lane order, leaves visited at once, inner lanes pushed farthest
    /// first (a stable sort), each popped one skipped when beyond `tmax`. What [`Bvh4::traverse`] must
    /// visit, in the same order.
    fn stack_walk(bvh: &Bvh4, mut ray: Ray, mut visit: impl FnMut(u32, &mut Ray)) {
        ray.tmax = ray.tmax.min(f32::MAX);
        let mut stack = vec![(0u32, ray.tmin)];
        while let Some((index, near)) = stack.pop() {
            if near > ray.tmax {
                continue;
            }
            // All four boxes against the ray as it enters the node, then the lanes met, in order.
            let met: Vec<(usize, f32)> = (0..4)
                .filter_map(|lane| {
                    let bounds = bvh.lane_bounds(index, lane);
                    let (mut near_of, mut far_of) = (ray.tmin, ray.tmax);
                    for axis in 0..3 {
                        let a = (bounds.min[axis] - ray.origin[axis]) * ray.inv_direction[axis];
                        let b = (bounds.max[axis] - ray.origin[axis]) * ray.inv_direction[axis];
                        near_of = near_of.max(a.min(b));
                        far_of = far_of.min(a.max(b));
                    }
                    (near_of <= far_of).then_some((lane, near_of))
                })
                .collect();
            let mut inner = Vec::new();
            for (lane, near_of) in met {
                match bvh.lane(index, lane) {
                    Lane::Primitive(slot) => visit(slot, &mut ray),
                    Lane::Inner(child) => inner.push((child, near_of)),
                    Lane::Empty => {}
                }
            }
            inner.sort_by(|a, b| b.1.total_cmp(&a.1));
            stack.extend(inner);
        }
    }

    /// On a soup of small triangles, for rays from inside and outside it (inside, many boxes hold
    /// the origin and are equally near, at 0), the walk visits the primitives of the plain stack walk
    /// in its order: visiting every lane met, and shrinking `tmax` to each nearer hit as
    /// [`Bvh4::nearest`] does.
    #[test]
    fn the_walk_visits_in_the_plain_stack_walks_order() {
        let mut next = crate::tracer::tests::uniform(0x9e37_79b9);
        let triangles: Vec<RtTriangle> = (0..2_000)
            .map(|_| {
                let center = Vec3A::new(next(), next(), next()) * 2.0 - 1.0;
                let mut corner = || center + (Vec3A::new(next(), next(), next()) - 0.5) * 0.3;
                RtTriangle::new(corner(), corner(), corner())
            })
            .collect();
        let binary = crate::tracer::build_bvh(triangles.len(), |i| triangles[i as usize].aabb());
        let bvh = Bvh4::from_bvh2(&binary);
        let triangle = |slot: u32| &triangles[binary.primitive_indices[slot as usize] as usize];
        let (mut visits_seen, mut longest) = (0, 0);
        for r in 0..1_000 {
            let origin = Vec3A::new(next(), next(), next()) * if r % 2 == 0 { 2.0 } else { 4.0 } - 1.0;
            let direction = (Vec3A::new(next(), next(), next()) - 0.5).normalize();
            let ray = Ray::new(origin, direction, 0.0, if r % 3 == 0 { 0.7 } else { f32::INFINITY });
            for shrink in [false, true] {
                let record = |order: &mut Vec<u32>, slot: u32, ray: &mut Ray| {
                    order.push(slot);
                    let t = triangle(slot).intersect(ray);
                    if shrink && t < ray.tmax {
                        ray.tmax = t;
                    }
                };
                let (mut expected, mut walked) = (Vec::new(), Vec::new());
                stack_walk(&bvh, ray, |slot, ray| record(&mut expected, slot, ray));
                let mut walked_ray = ray;
                bvh.traverse(&mut OneRay::new(&mut walked_ray, |slot, ray: &mut Ray| {
                    record(&mut walked, slot, ray);
                    false
                }));
                assert_eq!(walked, expected, "ray {r}, shrinking: {shrink}");
                visits_seen += walked.len();
                longest = longest.max(walked.len());
            }
        }
        // Long rays through the soup meet many lanes: the orders compared are not all short.
        assert!(visits_seen > 5_000 && longest >= 20, "{visits_seen} visits, the longest {longest}");
    }
}
