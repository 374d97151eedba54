//! The high mesh as a ray target: an obvhs binary BVH (PLOC) over its triangles, collapsed into a
//! 4-wide tree ([`Bvh4`]) whose nodes test four boxes at once, with the triangles stored in the tree's
//! order so that no index indirection is paid per intersection; a hit
//! returns the distance, the interpolated high vertex normal and where on which triangle it lies (for
//! material lookups), and occlusion rays stop at the first triangle met. A texel's samples are traced
//! four at a time, walked together ([`HighMesh::trace4`]), with the hits of four separate walks. Where rays find nothing both
//! ways, the closest point of the surface stands in ([`HighMesh::nearest`]: lodbake-mesh's exact
//! best-first search, through this same BVH). A closest-point index of its own would cost some 45
//! bytes a triangle (0.7 GB at 16M), built for what is often a handful of samples.
//!
//! Why not obvhs's 8-wide CWBVH, made from the binary tree: on the bake's 10.7M rays at 4M triangles
//! it traced no faster than the binary tree (1.99 Mrays/s on one thread against 2.05), built in 3.0 s
//! against 1.4, and its conversion's cost table (56 bytes a binary node, 1.8 GB at 16M triangles) was
//! the largest allocation of a large bake; the 4-wide collapse is one pass over the binary tree and
//! needs nothing beside it. The traversal stack is sized by the tree's depth, so degenerate surfaces (a
//! fan of 2,000 slivers chains into a binary tree 2,000 deep) are traversed correctly, where the
//! CWBVH's 32 entries skipped subtrees.

use crate::BakeError;
use crate::bvh4::{Bvh4, Lane, Packet};
use glam::{Vec3, Vec3A, Vec4};
use lodbake_mesh::{BoxTree, Mesh, NormalWeighting, SearchScratch, closest_in_tree};
use obvhs::{
    BvhBuildParams,
    aabb::Aabb,
    bvh2::{Bvh2, node::Bvh2Node},
    ploc::PlocBuilder,
    ray::Ray,
    rt_triangle::RtTriangle,
};
use rayon::prelude::*;
use std::borrow::Cow;

/// A ray hit on the high surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hit {
    /// Distance along the (unit) ray direction.
    pub t: f32,
    /// Interpolated high vertex normal at the hit, unit.
    pub normal: Vec3,
    /// The hit triangle's unit geometric normal (counter-clockwise winding).
    pub face_normal: Vec3,
    /// The hit triangle's index in the high mesh as given (`indices` / 3).
    pub triangle: u32,
    /// Weights of the triangle's corners 0, 1, 2 at the hit.
    pub barycentrics: Vec3,
    /// The triangle's place in the BVH's order, for [`HighMesh::on_plane`] (`None` for a closest point).
    pub slot: Option<u32>,
}

/// Builds what `build_bvh2` with `BvhBuildParams::fastest_build()` builds (PLOC, minimal search radius,
/// one triangle per leaf, no reinsertion) over `count` triangles, `bounds(i)` giving triangle i's box.
/// The leaves go straight into the builder's node list,
/// as `PlocBuilder::build_ploc` itself fills it, instead of through a list of boxes that the build
/// would hold to its end (32 bytes a triangle, 0.5 GB at 16M). fastest_build: on the 4M bumpy sphere it
/// took 1.9 CPU s against fast_build's 2.8, and the bake's 10.7M rays cost the same CPU time with
/// either (5.1 s; bake_4m bench, single-threaded build).
pub(crate) fn build_bvh(count: usize, bounds: impl Fn(u32) -> Aabb + Sync) -> Bvh2 {
    let params = BvhBuildParams::fastest_build();
    let mut builder = PlocBuilder::new();
    builder.current_nodes =
        (0..count as u32).into_par_iter().map(|i| Bvh2Node::new(bounds(i), 1, i)).collect();
    // Minimum and maximum are exact in any order: the total does not depend on the thread count.
    let total = builder
        .current_nodes
        .par_iter()
        .fold(Aabb::empty, |total, node| total.union(node.aabb()))
        .reduce(Aabb::empty, |a, b| a.union(&b));
    // The node list (2 per triangle, 3.2 GB at 50M) comes from `Bvh2::zeroed` as untouched zero pages,
    // and each page is touched once here, on every core, so that the kernel's zeroing of fresh pages
    // runs in parallel rather than inside PLOC's single-threaded merge loop. Resizing an empty list
    // (`reset_for_reuse`) wrote every node on one thread: at 50M the build took 19.3 s that way, 18.5
    // with untouched pages alone, 16.6 s with this.
    let mut bvh = Bvh2::zeroed(count);
    bvh.primitive_indices.par_iter_mut().enumerate().for_each(|(i, slot)| *slot = i as u32);
    let nodes_per_page = (4096 / std::mem::size_of::<Bvh2Node>()).max(1);
    bvh.nodes.par_chunks_mut(nodes_per_page).for_each(|page| page[0] = Bvh2Node::default());
    // PlocSearchDistance::Minimum is the search distance 1; not a partial rebuild.
    builder.build_ploc_from_leaves::<1, false>(
        &mut bvh,
        total,
        params.sort_precision,
        params.search_depth_threshold,
    );
    bvh
}

/// The ray from `origin` along the unit `direction`, t in [0, t_max].
pub(crate) fn bake_ray(origin: Vec3, direction: Vec3, t_max: f32) -> Ray {
    // `+ 0.0` turns -0.0 into +0.0: obvhs picks the child order from the direction's sign test
    // (`d < 0`) but the slab test from its inverse (-inf for -0.0), and the two disagree on -0.0,
    // so such a ray (the negated normal of an axis-aligned plane) misses everything.
    Ray::new(origin.into(), (direction + Vec3::ZERO).into(), 0.0, t_max)
}

/// `RtTriangle::intersect` of `triangle` against the four rays of `packet`, one lane a ray: the same
/// operations in the same order (glam's SSE2 `dot` adds x and y, then z; no fused multiply-add on
/// this target), so the same distances, bit for bit, and +inf where it misses.
#[inline(always)]
fn intersect4(triangle: &RtTriangle, packet: &Packet) -> Vec4 {
    let splat = |v: Vec3A| [v.x, v.y, v.z].map(Vec4::splat);
    let (v0, e1, e2, ng) = (splat(triangle.v0), splat(triangle.e1), splat(triangle.e2), splat(triangle.ng));
    let dot = |a: &[Vec4; 3], b: &[Vec4; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let [ox, oy, oz] = packet.origin;
    let d = &packet.direction;
    let c = [v0[0] - ox, v0[1] - oy, v0[2] - oz];
    // direction x c, as glam's cross computes it.
    let r = [d[1] * c[2] - c[1] * d[2], d[2] * c[0] - c[2] * d[0], d[0] * c[1] - c[0] * d[1]];
    let inv_det = Vec4::ONE / dot(&ng, d);
    let u = dot(&r, &e2) * inv_det;
    let v = dot(&r, &e1) * inv_det;
    let w = Vec4::ONE - u - v;
    let t = dot(&ng, &c) * inv_det;
    let inside = !(u.is_negative_bitmask() | v.is_negative_bitmask() | w.is_negative_bitmask());
    let valid = inv_det.cmpne(Vec4::ZERO).bitmask()
        & inside
        & t.cmpge(packet.tmin).bitmask()
        & t.cmple(packet.tmax).bitmask();
    Vec4::from_array(std::array::from_fn(|k| if valid >> k & 1 != 0 { t[k] } else { f32::INFINITY }))
}

/// [`BoxTree`] names the whole tree so, and any other node as its parent's index and lane.
const WHOLE_TREE: u64 = u64::MAX;

/// The BVH as [`closest_in_tree`] searches it: the same triangles, corners and zero-area rule as
/// lodbake-mesh's `SurfaceIndex`, so the same closest points. A node is a lane of a 4-wide node
/// (`index << 2 | lane`), or [`WHOLE_TREE`].
impl BoxTree for HighMesh<'_> {
    type Children = [Option<u64>; 4];

    fn mesh_triangle_count(&self) -> usize {
        self.triangles.len()
    }

    fn root(&self) -> u64 {
        WHOLE_TREE
    }

    fn bounds(&self, node: u64) -> lodbake_mesh::Aabb {
        let aabb = if node == WHOLE_TREE {
            *self.bvh.bounds()
        } else {
            self.bvh.lane_bounds((node >> 2) as u32, (node & 3) as usize)
        };
        lodbake_mesh::Aabb { min: aabb.min.into(), max: aabb.max.into() }
    }

    fn visit(&self, node: u64, mut triangle: impl FnMut(u32, [Vec3; 3])) -> [Option<u64>; 4] {
        let inner = if node == WHOLE_TREE {
            self.bvh.root()
        } else {
            match self.bvh.lane((node >> 2) as u32, (node & 3) as usize) {
                Lane::Inner(index) => Some(index),
                Lane::Primitive(slot) => {
                    let [a, b, c] = self.triangles[slot as usize];
                    if (b - a).cross(c - a) != Vec3::ZERO {
                        triangle(self.primitive_indices[slot as usize], [a, b, c]);
                    }
                    None
                }
                Lane::Empty => None,
            }
        };
        let Some(index) = inner else { return [None; 4] };
        std::array::from_fn(|lane| {
            (self.bvh.lane(index, lane) != Lane::Empty).then_some((index as u64) << 2 | lane as u64)
        })
    }
}

pub(crate) struct HighMesh<'a> {
    bvh: Bvh4,
    /// The high mesh's index of the triangle at each slot of the tree's order.
    primitive_indices: Vec<u32>,
    /// Corner positions of the triangles, in `primitive_indices` order: 36 bytes a triangle, where
    /// the `RtTriangle` that a ray test needs is 64 (0.5 GB more at 16M triangles, 1.4 GB at 50M).
    /// It is made from them for each test ([`HighMesh::ray_triangle`]): the same values, for a few
    /// more operations and less memory read.
    triangles: Vec<[Vec3; 3]>,
    /// Vertex indices of `triangles`, same order.
    corners: Vec<[u32; 3]>,
    /// The high mesh's vertex normals, borrowed (12 bytes a vertex: 96 MB at 16M triangles), or computed
    /// (angle-weighted) for a mesh without them.
    normals: Cow<'a, [Vec3]>,
    /// Whether the high mesh came without normals and they were computed (angle-weighted).
    pub normals_computed: bool,
    diagonal: f32,
}

impl<'a> HighMesh<'a> {
    /// Checks `high` (indices, finite values, some non-degenerate triangle) and builds the BVH.
    pub(crate) fn build(high: &'a Mesh) -> Result<HighMesh<'a>, BakeError> {
        // Not `validate`: its counts of duplicates cost a sort of every triangle (2 s at 16M), and the
        // pipeline has them from reading the file.
        high.check_surface().map_err(|source| BakeError::InvalidMesh { mesh: crate::Which::High, source })?;
        let normals = match &high.normals {
            Some(n) => Cow::Borrowed(n.as_slice()),
            None => {
                let mut copy = Mesh::new(high.positions.clone(), high.indices.clone());
                copy.compute_normals(NormalWeighting::Angle);
                Cow::Owned(copy.normals.expect("just computed"))
            }
        };
        // The box of the triangle as the ray test sees it (corners 1 and 2 rebuilt from its edges).
        let bounds = |i: u32| {
            let [a, b, c] = high.triangle_positions(i as usize).map(Vec3A::from);
            RtTriangle::new(a, b, c).aabb()
        };
        // The build needs only the boxes. The binary tree (64 bytes a triangle) is gone before the
        // triangles are gathered, once, in its order, so that the two are never held together.
        let mut binary = build_bvh(high.triangle_count(), bounds);
        let bvh = Bvh4::from_bvh2(&binary);
        let primitive_indices = std::mem::take(&mut binary.primitive_indices);
        drop(binary);
        let triangles = primitive_indices.par_iter().map(|&i| high.triangle_positions(i as usize)).collect();
        let corners = primitive_indices.par_iter().map(|&i| high.triangle(i as usize)).collect();
        Ok(HighMesh {
            bvh,
            primitive_indices,
            triangles,
            corners,
            normals_computed: high.normals.is_none(),
            normals,
            diagonal: high.bounds().diagonal(),
        })
    }

    /// The point of the high surface closest to `p`, as a hit at distance `t` from `p`, and the point
    /// itself; `high` is the mesh this was built from. `None` only for a surface of zero area.
    pub(crate) fn nearest(&self, high: &Mesh, p: Vec3) -> Option<(Hit, Vec3)> {
        let closest = closest_in_tree(self, p, &mut SearchScratch::default());
        if closest.triangle == u32::MAX {
            return None;
        }
        let [a, b, c] = high.triangle_positions(closest.triangle as usize);
        let face_normal = (b - a).cross(c - a).try_normalize().unwrap_or(Vec3::Z);
        let w = closest.barycentric;
        let [na, nb, nc] = high.triangle(closest.triangle as usize).map(|i| self.normals[i as usize]);
        let normal = (na * w.x + nb * w.y + nc * w.z).try_normalize().unwrap_or(face_normal);
        let hit = Hit {
            t: closest.distance_squared.sqrt(),
            normal,
            face_normal,
            triangle: closest.triangle,
            barycentrics: w,
            slot: None,
        };
        Some((hit, a * w.x + b * w.y + c * w.z))
    }

    /// The nearest hit along `origin + t * direction`, t in [0, t_max]; `direction` is unit.
    pub(crate) fn trace(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<Hit> {
        let ray = bake_ray(origin, direction, t_max);
        let (slot, t) = self.nearest1(&ray)?;
        Some(self.hit(slot, t, &ray))
    }

    /// What [`HighMesh::trace`] finds before it makes the hit: the triangle (its slot in the BVH's
    /// order) and the distance.
    pub(crate) fn nearest1(&self, ray: &Ray) -> Option<(u32, f32)> {
        self.bvh.nearest(*ray, |slot, ray| self.ray_triangle(slot as usize).intersect(ray))
    }

    /// [`HighMesh::trace`] for up to four rays (`origin`, unit `direction`, `t_max`) walked together
    /// through the tree ([`Bvh4::nearest4`]): the same hits, each triangle tested against the four in
    /// one SIMD pass with the same arithmetic. Close rays (a texel's samples) share their nodes: on
    /// the bake's rays 4.7 node visits a ray, against 14.6 alone. Rays whose directions differ in
    /// sign along an axis are traced alone.
    pub(crate) fn trace4(&self, rays: [Option<(Vec3, Vec3, f32)>; 4]) -> [Option<Hit>; 4] {
        let rays = rays.map(|ray| ray.map(|(origin, direction, t_max)| bake_ray(origin, direction, t_max)));
        let nearest = self.nearest4(&rays);
        std::array::from_fn(|k| {
            let (ray, (slot, t)) = (rays[k].as_ref()?, nearest[k]?);
            Some(self.hit(slot, t, ray))
        })
    }

    /// What [`HighMesh::trace4`] finds before it makes the hits: each ray's triangle (its slot in
    /// the BVH's order) and distance.
    pub(crate) fn nearest4(&self, rays: &[Option<Ray>; 4]) -> [Option<(u32, f32)>; 4] {
        match Packet::new(rays) {
            Some(mut packet) => self
                .bvh
                .nearest4(&mut packet, |slot, packet| intersect4(&self.ray_triangle(slot as usize), packet)),
            None => rays.map(|ray| self.nearest1(&ray?)),
        }
    }

    /// The hit at distance `t` along `ray` on the triangle at `slot` of the BVH's order.
    fn hit(&self, slot: u32, t: f32, ray: &Ray) -> Hit {
        let id = slot as usize;
        let triangle = self.ray_triangle(id);
        // RtTriangle's barycentrics are the weights of corners 1 and 2 (the Möller-Trumbore u, v).
        let uv = triangle.compute_barycentric(ray);
        let barycentrics = Vec3::new(1.0 - uv.x - uv.y, uv.x, uv.y);
        let [a, b, c] = self.corners[id].map(|i| self.normals[i as usize]);
        let face_normal = Vec3::from(triangle.compute_normal()).try_normalize().unwrap_or(Vec3::Z);
        let normal = (a * barycentrics.x + b * barycentrics.y + c * barycentrics.z)
            .try_normalize()
            .unwrap_or(face_normal);
        let triangle = self.primitive_indices[id];
        Hit { t, normal, face_normal, triangle, barycentrics, slot: Some(slot) }
    }

    /// Where `origin + t * direction` meets the plane of the triangle at `slot` (an index into the
    /// BVH's order, [`Hit::slot`]), inside the triangle or not: the distance t and the vertex normals
    /// interpolated (or extrapolated) there, unit. `None` for a ray parallel to the plane.
    pub(crate) fn on_plane(&self, slot: u32, origin: Vec3, direction: Vec3) -> Option<(f32, Vec3)> {
        let triangle = self.ray_triangle(slot as usize);
        let ng = Vec3::from(triangle.ng);
        let across = ng.dot(direction);
        if across.abs() <= f32::MIN_POSITIVE {
            return None;
        }
        let t = (Vec3::from(triangle.v0) - origin).dot(ng) / across;
        let ray = Ray::new(origin.into(), direction.into(), 0.0, f32::INFINITY);
        let uv = triangle.compute_barycentric(&ray);
        let [a, b, c] = self.corners[slot as usize].map(|i| self.normals[i as usize]);
        let normal = (a * (1.0 - uv.x - uv.y) + b * uv.x + c * uv.y).try_normalize()?;
        Some((t, normal))
    }

    /// Whether anything of the high surface lies along `origin + t * direction`, t in [0, t_max]
    /// (`direction` unit): an any-hit traversal, cheaper than [`HighMesh::trace`].
    pub(crate) fn occluded(&self, origin: Vec3, direction: Vec3, t_max: f32) -> bool {
        let ray = bake_ray(origin, direction, t_max);
        self.bvh.any(ray, |slot, ray| self.ray_triangle(slot as usize).intersect(ray))
    }

    /// The triangle at `slot` of the BVH's order, ready for ray tests.
    #[inline]
    fn ray_triangle(&self, slot: usize) -> RtTriangle {
        let [a, b, c] = self.triangles[slot].map(Vec3A::from);
        RtTriangle::new(a, b, c)
    }

    /// Whether `high` has the triangle and vertex counts of the mesh this was built from: the cheap
    /// check that a caller's tracer is not another mesh's.
    pub(crate) fn built_from(&self, high: &Mesh) -> bool {
        self.triangles.len() == high.triangle_count() && self.normals.len() == high.vertex_count()
    }

    pub(crate) fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    pub(crate) fn vertex_count(&self) -> usize {
        self.normals.len()
    }

    /// Length of the high mesh's bounding-box diagonal, object units.
    pub(crate) fn diagonal(&self) -> f32 {
        self.diagonal
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Numbers in 0..=1 from a xorshift generator seeded with `seed` (not 0): the same sequence on
    /// every machine, for the random soups and rays of the tests.
    pub(crate) fn uniform(mut seed: u32) -> impl FnMut() -> f32 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        }
    }

    /// The corners of `triangles` triangles strewn in the cube -1..1, each within a cube of side
    /// `size` around its centre, drawn from `next`.
    fn soup(next: &mut impl FnMut() -> f32, triangles: usize, size: f32) -> Vec<Vec3> {
        let mut point = || Vec3::new(next(), next(), next());
        (0..triangles)
            .flat_map(|_| {
                let center = point() * 2.0 - 1.0;
                [(); 3].map(|_| center + (point() - 0.5) * size)
            })
            .collect()
    }

    #[test]
    fn hit_normal_interpolates_the_right_corners() {
        // One triangle in z = 0 whose corners carry different normals; hit it near corner 1.
        let mut mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        let tilted = [Vec3::Z, Vec3::new(1.0, 0.0, 1.0).normalize(), Vec3::new(0.0, 1.0, 1.0).normalize()];
        mesh.normals = Some(tilted.to_vec());
        let high = HighMesh::build(&mesh).unwrap();
        // -Z is (-0, -0, -1): the sign of zero must not matter.
        let hit = high.trace(Vec3::new(0.9, 0.05, 1.0), -Vec3::Z, 2.0).unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        let expected = (tilted[0] * 0.05 + tilted[1] * 0.9 + tilted[2] * 0.05).normalize();
        assert!(hit.normal.distance(expected) < 1e-5, "{:?} vs {expected:?}", hit.normal);
        assert_eq!(high.trace(Vec3::new(0.9, 0.05, 1.0), -Vec3::Z, 0.5), None);
        assert_eq!(high.trace(Vec3::new(0.9, 0.9, 1.0), -Vec3::Z, 2.0), None);
        assert_eq!((hit.triangle, hit.face_normal), (0, Vec3::Z));
        assert!((hit.barycentrics - Vec3::new(0.05, 0.9, 0.05)).length() < 1e-5);
        assert!(high.occluded(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 2.0));
        assert!(!high.occluded(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 0.5));
        assert!(!high.occluded(Vec3::new(0.2, 0.2, 1.0), Vec3::Z, 2.0));
    }

    /// The closest points through the ray BVH are lodbake-mesh's `SurfaceIndex`'s, bit for bit, also
    /// with zero-area triangles (left out by both) and queries inside, on and far off the surface.
    #[test]
    fn nearest_through_the_ray_bvh_equals_the_surface_index() {
        let mut mesh = lodbake_procedural::BumpySphere::default().mesh(2_000);
        // Two zero-area triangles: a repeated corner and three collinear ones.
        let n = mesh.positions.len() as u32;
        mesh.positions.extend([Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.5, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0)]);
        mesh.normals.as_mut().unwrap().extend([Vec3::X; 3]);
        mesh.indices.extend([n, n + 1, n + 2, n, n, n + 1]);
        let high = HighMesh::build(&mesh).unwrap();
        let index = lodbake_mesh::SurfaceIndex::new((&mesh).into()).unwrap();
        let mut scratch = SearchScratch::default();
        for q in 0..500 {
            let f = q as f32;
            let p = Vec3::new((f * 0.37).sin(), (f * 0.61).cos(), (f * 0.13).sin())
                * (0.2 + (q % 9) as f32 * 0.25);
            let expected = index.closest(p, &mut scratch);
            let (hit, _) = high.nearest(&mesh, p).unwrap();
            assert_eq!(
                (hit.triangle, hit.barycentrics, hit.t),
                (expected.triangle, expected.barycentric, expected.distance_squared.sqrt()),
                "query {q} at {p}"
            );
        }
        // On the degenerate triangles (the last two), the closest point lies on a real one.
        let (hit, _) = high.nearest(&mesh, Vec3::new(2.5, 0.0, 0.0)).unwrap();
        assert!(hit.triangle < mesh.triangle_count() as u32 - 2 && hit.t > 0.5, "{hit:?}");
    }

    /// Queries just off the vertices of a finer sphere, whose closest point is the vertex that five or
    /// six triangles share: equally near to the last bit, their boxes' rounded distances apart from
    /// theirs. Both trees must still give the lowest triangle (36 of these 10,088 queries differed
    /// before the search opened boxes a little beyond the best).
    #[test]
    fn ties_at_shared_vertices_go_the_same_way_in_both_trees() {
        let mesh = lodbake_procedural::BumpySphere::default().mesh(20_000);
        let high = HighMesh::build(&mesh).unwrap();
        let index = lodbake_mesh::SurfaceIndex::new((&mesh).into()).unwrap();
        let mut scratch = SearchScratch::default();
        for (q, &vertex) in mesh.positions.iter().enumerate() {
            let p = vertex * (1.0 + (q % 5) as f32 * 0.01);
            let expected = index.closest(p, &mut scratch);
            let (hit, _) = high.nearest(&mesh, p).unwrap();
            assert_eq!(
                (hit.triangle, hit.t),
                (expected.triangle, expected.distance_squared.sqrt()),
                "query {q}"
            );
        }
    }

    /// The 4-wide traversal against every triangle tried: a soup of 3,000 small triangles strewn in a
    /// cube and 2,000 rays through it, short and long; the nearest distance is the least over all
    /// triangles, its triangle is one at that distance, and `occluded` says whether there is one.
    #[test]
    fn traversal_finds_what_trying_every_triangle_finds() {
        let mut next = uniform(0x2545_f491);
        let positions = soup(&mut next, 3_000, 0.2);
        let mesh = Mesh::new(positions, (0..9_000).collect());
        let high = HighMesh::build(&mesh).unwrap();
        let mut hits = 0;
        for ray in 0..2_000 {
            let origin = Vec3::new(next(), next(), next()) * 3.0 - 1.5;
            let direction = (Vec3::new(next(), next(), next()) - 0.5).normalize();
            let t_max = if ray % 2 == 0 { 0.5 } else { f32::INFINITY };
            let probe = Ray::new(origin.into(), direction.into(), 0.0, t_max);
            let distances: Vec<f32> = (0..mesh.triangle_count())
                .map(|i| {
                    let [a, b, c] = mesh.triangle_positions(i).map(Vec3A::from);
                    RtTriangle::new(a, b, c).intersect(&probe)
                })
                .collect();
            let nearest = distances.iter().copied().fold(f32::INFINITY, f32::min);
            let hit = high.trace(origin, direction, t_max);
            assert_eq!(hit.map(|h| h.t), nearest.is_finite().then_some(nearest), "ray {ray}");
            if let Some(hit) = hit {
                assert_eq!(distances[hit.triangle as usize], hit.t, "ray {ray}");
                hits += 1;
            }
            assert_eq!(high.occluded(origin, direction, t_max), nearest.is_finite(), "ray {ray}");
        }
        // Both outcomes are tried often.
        assert!((200..1_800).contains(&hits), "{hits} hits");
    }

    /// Four rays walked together find what each finds alone, bit for bit: on a soup whose first 300
    /// triangles are there twice (equally near: the lower slot wins, both ways), for groups of rays
    /// that start close together as a texel's samples do, groups strewn apart whose directions share
    /// their signs (walked together, within wide bounds) and groups of any directions (mostly walked
    /// alone), some with an empty lane.
    #[test]
    fn four_rays_walked_together_find_what_each_finds_alone() {
        let mut next = uniform(0x1b87_3593);
        let mut positions = soup(&mut next, 3_000, 0.3);
        positions.extend_from_within(..900);
        let mesh = Mesh::new(positions, (0..9_900).collect());
        let high = HighMesh::build(&mesh).unwrap();
        let mut slot_of = vec![0; mesh.triangle_count()];
        for (slot, &triangle) in high.primitive_indices.iter().enumerate() {
            slot_of[triangle as usize] = slot as u32;
        }
        let (mut hits, mut ties, mut packets) = (0, 0, [0; 3]);
        for group in 0..1_500 {
            let base = Vec3::new(next(), next(), next()) * 3.0 - 1.5;
            let aim = (Vec3::new(next(), next(), next()) - 0.5).normalize();
            let rays: [Option<(Vec3, Vec3, f32)>; 4] = std::array::from_fn(|k| {
                let strewn = Vec3::new(next(), next(), next()) * 3.0 - 1.5;
                let (origin, direction) = match group % 3 {
                    0 => {
                        let jitter = Vec3::new(next(), next(), next()) - 0.5;
                        (base + jitter * 0.01, (aim + jitter * 0.02).normalize())
                    }
                    1 => (strewn, (Vec3::new(next(), next(), next()) * aim.signum()).normalize()),
                    _ => (strewn, (Vec3::new(next(), next(), next()) - 0.5).normalize()),
                };
                let t_max = if k == 1 { 0.8 } else { f32::INFINITY };
                (group % 5 != 0 || k != 3).then_some((origin, direction, t_max))
            });
            let walked =
                rays.map(|ray| ray.map(|(origin, direction, t_max)| bake_ray(origin, direction, t_max)));
            packets[group % 3] += usize::from(Packet::new(&walked).is_some());
            let together = high.trace4(rays);
            for (k, ray) in rays.iter().enumerate() {
                let alone = ray.and_then(|(origin, direction, t_max)| high.trace(origin, direction, t_max));
                assert_eq!(together[k], alone, "group {group}, ray {k}");
                let Some(hit) = alone else { continue };
                hits += 1;
                let twin = match hit.triangle {
                    t @ 0..300 => Some(t + 3_000),
                    t @ 3_000.. => Some(t - 3_000),
                    _ => None,
                };
                if let Some(twin) = twin {
                    ties += 1;
                    let pair = [slot_of[hit.triangle as usize], slot_of[twin as usize]];
                    assert_eq!(hit.slot, pair.iter().min().copied(), "group {group}, ray {k}");
                }
            }
        }
        assert!(hits > 2_000 && ties > 100, "{hits} hits, {ties} on a triangle that is there twice");
        // The close and the strewn groups of one sign are walked together; of 500 groups of any
        // directions, a few.
        assert!(packets[0] > 450 && packets[1] == 500 && packets[2] < 50, "{packets:?} walked together");
    }

    /// A 2,000-corner disk fan-triangulated from its first corner (the hostile corpus's
    /// `obj_polygon_2000_corners.obj`): its BVH is far deeper than a fixed 32-entry stack, and every ray
    /// straight down onto the disk hits it at the right distance and triangle.
    #[test]
    fn a_fan_of_slivers_deeper_than_a_fixed_stack_is_traced_whole() {
        const CORNERS: u32 = 2000;
        let positions = (0..CORNERS)
            .map(|i| {
                let angle = std::f32::consts::TAU * i as f32 / CORNERS as f32;
                Vec3::new(angle.cos(), angle.sin(), 0.0)
            })
            .collect();
        let indices = (1..CORNERS - 1).flat_map(|i| [0, i, i + 1]).collect();
        let mesh = Mesh::new(positions, indices);
        let high = HighMesh::build(&mesh).unwrap();
        // Deeper than obvhs's fixed 32 entries, and than the traversal's largest stack array (192).
        assert!(high.bvh.depth() > 64, "depth {}", high.bvh.depth());
        for i in 0..400 {
            // Points on a spiral inside the disk, away from its rim (the chords cut it).
            let (radius, angle) = (0.9 * (i as f32 + 0.5) / 400.0, 2.399_963 * i as f32);
            let point = Vec3::new(radius * angle.cos(), radius * angle.sin(), 0.0);
            let hit = high.trace(point + Vec3::Z, -Vec3::Z, 2.0).unwrap_or_else(|| panic!("{point} missed"));
            assert!((hit.t - 1.0).abs() < 1e-5, "{point}: t = {}", hit.t);
            let [a, b, c] = mesh.triangle(hit.triangle as usize).map(|v| mesh.positions[v as usize]);
            let at = a * hit.barycentrics.x + b * hit.barycentrics.y + c * hit.barycentrics.z;
            assert!(at.distance(point) < 1e-4, "{point}: the hit triangle {} is elsewhere", hit.triangle);
            assert!(high.occluded(point + Vec3::Z, -Vec3::Z, 2.0));
        }
    }
}
