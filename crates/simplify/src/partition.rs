//! Parallel pre-simplification of large meshes: the welded mesh is cut into spatial partitions (a
//! median split of the triangle centroids along the longest axis, repeated), each partition is
//! simplified on its own with the vertices it shares with other partitions locked, in parallel, and the
//! pieces are stitched back through those shared vertices. The caller then simplifies the stitched mesh
//! to the target in one ordinary pass, which removes the dense strips left along the locked cuts.
//!
//! The partition count comes from the triangle count (or the caller), never from the thread count, and
//! every partition's work is independent and sequential inside, so the result is the same bytes with 1
//! thread or 16.

use crate::simplify::{AttributeLayout, Collapse, collapse};
use lodbake_mesh::{Mesh, Vec3};
use meshopt::SimplifyVertex;
use rayon::prelude::*;

/// Triangles per partition the automatic count aims at. Below 2x this a mesh is simplified in one pass,
/// as before partitions existed: the cuts cost a little accuracy, which only pays on large inputs.
const AUTO_PARTITION_TRIANGLES: usize = 500_000;
/// The automatic count stops here: 16 partitions keep 16 cores busy, and each cut adds locked strips.
const MAX_AUTO_PARTITIONS: usize = 16;
/// The stitched mesh keeps this many times the final triangle count (at least): enough for the final
/// pass to place the last collapses with almost the accuracy of a single pass.
const STITCHED_TRIANGLES_PER_TARGET: usize = 40;
/// ...and at least this fraction of the input, so that the locked cuts stay a small part of it.
const STITCHED_MIN_FRACTION: usize = 100;

/// The partition count for `triangles` input triangles: the largest power of two up to
/// [`MAX_AUTO_PARTITIONS`] that leaves each partition at least [`AUTO_PARTITION_TRIANGLES`].
pub(crate) fn auto_partition_count(triangles: usize) -> usize {
    let mut count = 1;
    while count * 2 <= MAX_AUTO_PARTITIONS && triangles / (count * 2) >= AUTO_PARTITION_TRIANGLES {
        count *= 2;
    }
    count
}

/// The triangle count the stitched mesh is simplified to, for a final target of `target` triangles.
pub(crate) fn stitched_target(input_triangles: usize, target: usize) -> usize {
    (target * STITCHED_TRIANGLES_PER_TARGET).max(input_triangles / STITCHED_MIN_FRACTION)
}

/// What [`presimplify`] did.
pub(crate) struct Presimplified {
    /// The largest error of a partition (object units, meshoptimizer's estimate).
    pub error: f32,
    /// Vertices locked because two or more partitions use them.
    pub shared_vertices: usize,
}

/// Simplifies `mesh` (welded, attributes as `layout` reads them) in `partitions` spatial pieces, each
/// towards its share of `stitched_triangles` (or, with no count, within `error_limit`), in parallel.
/// On return `mesh` is the stitched result, its unused vertices removed (from `sources` too, one per
/// vertex); its surface is the input's topology with the cuts between partitions exactly where they
/// were.
pub(crate) fn presimplify(
    mesh: &mut Mesh,
    sources: &mut Vec<u32>,
    layout: &AttributeLayout,
    partitions: usize,
    stitched_triangles: Option<usize>,
    collapse_settings: &Collapse,
) -> Presimplified {
    let triangle_count = mesh.triangle_count();
    let parts = spatial_partitions(mesh, partitions);

    // A vertex used by two partitions is on a cut: locked, so both sides still meet after simplifying.
    const UNSEEN: u32 = u32::MAX;
    const SHARED: u32 = u32::MAX - 1;
    let mut owner = vec![UNSEEN; mesh.vertex_count()];
    for (p, triangles) in parts.iter().enumerate() {
        for &t in triangles {
            for &v in &mesh.indices[3 * t as usize..3 * t as usize + 3] {
                let slot = &mut owner[v as usize];
                if *slot == UNSEEN {
                    *slot = p as u32;
                } else if *slot != p as u32 {
                    *slot = SHARED;
                }
            }
        }
    }
    let shared_vertices = owner.iter().filter(|&&o| o == SHARED).count();

    let source: &Mesh = mesh;
    let results: Vec<(Vec<u32>, Mesh, f32)> = parts
        .par_iter()
        .map(|triangles| {
            let (globals, mut piece) = extract(source, triangles);
            let locks: Vec<SimplifyVertex> =
                globals
                    .iter()
                    .map(|&g| {
                        if owner[g as usize] == SHARED { SimplifyVertex::Lock } else { SimplifyVertex::None }
                    })
                    .collect();
            let target_index_count =
                stitched_triangles.map_or(0, |n| 3 * (n * triangles.len()).div_ceil(triangle_count).max(1));
            let error = collapse(&mut piece, layout, Some(&locks), target_index_count, collapse_settings);
            (globals, piece, error)
        })
        .collect();

    let mut indices = Vec::with_capacity(results.iter().map(|(_, piece, _)| piece.indices.len()).sum());
    let mut error = 0.0f32;
    for (globals, piece, piece_error) in &results {
        error = error.max(*piece_error);
        for (local, &g) in globals.iter().enumerate() {
            // Shared vertices are locked: every partition left them where they were.
            if owner[g as usize] != SHARED {
                let g = g as usize;
                mesh.positions[g] = piece.positions[local];
                if let (Some(to), Some(from)) = (&mut mesh.uvs, &piece.uvs) {
                    to[g] = from[local];
                }
                if let (Some(to), Some(from)) = (&mut mesh.normals, &piece.normals) {
                    to[g] = from[local];
                }
            }
        }
        indices.extend(piece.indices.iter().map(|&l| globals[l as usize]));
    }
    mesh.indices = indices;
    mesh.remove_unreferenced_vertices_traced(sources);
    Presimplified { error, shared_vertices }
}

/// The sub-mesh of `triangles` with compact vertices (in input order), and the input vertex of each of
/// its vertices. The vertices used are marked one bit each, with the count of marks before each word of
/// 64, so that a vertex's local index is its rank among them: no sort of the corners, no search (the 16
/// partitions of the 16M bumpy sphere took 2.9 s of CPU with a sort and binary searches, 0.5 s so).
fn extract(mesh: &Mesh, triangles: &[u32]) -> (Vec<u32>, Mesh) {
    let corners = || triangles.iter().flat_map(|&t| &mesh.indices[3 * t as usize..3 * t as usize + 3]);
    let mut used = vec![0u64; mesh.vertex_count().div_ceil(64)];
    for &g in corners() {
        used[g as usize / 64] |= 1 << (g % 64);
    }
    let mut before = Vec::with_capacity(used.len());
    let mut globals = Vec::new();
    for (word, &bits) in used.iter().enumerate() {
        before.push(globals.len() as u32);
        let mut rest = bits;
        while rest != 0 {
            globals.push((64 * word) as u32 + rest.trailing_zeros());
            rest &= rest - 1;
        }
    }
    let rank = |g: u32| {
        let (word, bit) = (g as usize / 64, g % 64);
        before[word] + (used[word] & ((1u64 << bit) - 1)).count_ones()
    };
    let indices = corners().map(|&g| rank(g)).collect();
    let piece = Mesh {
        positions: globals.iter().map(|&g| mesh.positions[g as usize]).collect(),
        normals: gather(&mesh.normals, &globals),
        uvs: gather(&mesh.uvs, &globals),
        tangents: None,
        indices,
    };
    (globals, piece)
}

/// The values of the vertices `globals`, when there are values.
fn gather<T: Copy>(values: &Option<Vec<T>>, globals: &[u32]) -> Option<Vec<T>> {
    values.as_ref().map(|v| globals.iter().map(|&g| v[g as usize]).collect())
}

/// The triangles of each of `count` spatial partitions, in input order within each: the centroids are
/// split at their median along the longest side of their bounds, recursively, with the partitions
/// shared out in proportion.
fn spatial_partitions(mesh: &Mesh, count: usize) -> Vec<Vec<u32>> {
    let p = &mesh.positions;
    // Three times the centroid: only the order matters.
    let centroids: Vec<Vec3> = mesh
        .indices
        .par_chunks_exact(3)
        .map(|t| p[t[0] as usize] + p[t[1] as usize] + p[t[2] as usize])
        .collect();
    let mut order: Vec<u32> = (0..centroids.len() as u32).collect();
    split(&mut order, &centroids, count);
    let mut parts = Vec::with_capacity(count);
    collect_parts(&mut order, count, &mut parts);
    parts
}

/// The size of the first half when `len` triangles are shared among `count` partitions.
fn left_share(len: usize, count: usize) -> (usize, usize) {
    let left_count = count / 2;
    (len * left_count / count, left_count)
}

fn split(triangles: &mut [u32], centroids: &[Vec3], count: usize) {
    if count <= 1 || triangles.len() < 2 {
        return;
    }
    let (min, max) = triangles.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &t| {
        let c = centroids[t as usize];
        (lo.min(c), hi.max(c))
    });
    let size = max - min;
    let axis = if size.x >= size.y && size.x >= size.z {
        0
    } else if size.y >= size.z {
        1
    } else {
        2
    };
    let (mid, left_count) = left_share(triangles.len(), count);
    if mid > 0 && mid < triangles.len() {
        // Ties broken by triangle index: a total order, so the split does not depend on anything else.
        triangles.select_nth_unstable_by(mid, |&a, &b| {
            centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis]).then(a.cmp(&b))
        });
    }
    let (left, right) = triangles.split_at_mut(mid);
    rayon::join(|| split(left, centroids, left_count), || split(right, centroids, count - left_count));
}

fn collect_parts(triangles: &mut [u32], count: usize, parts: &mut Vec<Vec<u32>>) {
    if count <= 1 || triangles.len() < 2 {
        let mut part = triangles.to_vec();
        // Input order inside a partition: the input's locality, and meshoptimizer sees the same order
        // whatever the split did.
        part.sort_unstable();
        parts.push(part);
        return;
    }
    let (mid, left_count) = left_share(triangles.len(), count);
    let (left, right) = triangles.split_at_mut(mid);
    collect_parts(left, left_count, parts);
    collect_parts(right, count - left_count, parts);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_count_follows_the_triangle_count() {
        assert_eq!(auto_partition_count(999_999), 1);
        assert_eq!(auto_partition_count(1_000_000), 2);
        assert_eq!(auto_partition_count(4_000_000), 8);
        assert_eq!(auto_partition_count(100_000_000), MAX_AUTO_PARTITIONS);
    }

    /// The sub-mesh's vertices are the used ones, each once, in input order, and its corners name the
    /// same input vertices as the triangles taken; vertices 0, 63, 64 and the last word's are among
    /// them.
    #[test]
    fn extracted_vertices_are_the_used_ones_in_input_order() {
        let positions: Vec<Vec3> = (0..200).map(|i| Vec3::new(i as f32, (i * i % 7) as f32, 0.0)).collect();
        let mut indices = vec![0, 63, 64, 199, 64, 63];
        let mut state = 7u32;
        for _ in 0..300 {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            indices.push((state >> 8) % 200);
        }
        let mesh = Mesh::new(positions, indices);
        let taken: Vec<u32> = (0..mesh.triangle_count() as u32).filter(|t| t % 3 != 2).collect();
        let (globals, piece) = extract(&mesh, &taken);
        let mut used: Vec<u32> =
            taken.iter().flat_map(|&t| mesh.indices[3 * t as usize..3 * t as usize + 3].to_vec()).collect();
        used.sort_unstable();
        used.dedup();
        assert_eq!(globals, used);
        assert!(globals.starts_with(&[0]) && globals.contains(&63) && globals.contains(&64));
        assert_eq!(globals.last(), Some(&199));
        for (k, &t) in taken.iter().enumerate() {
            for c in 0..3 {
                let local = piece.indices[3 * k + c] as usize;
                assert_eq!(globals[local], mesh.indices[3 * t as usize + c]);
                assert_eq!(piece.positions[local], mesh.positions[globals[local] as usize]);
            }
        }
    }

    #[test]
    fn partitions_cover_every_triangle_once_and_are_compact() {
        // A strip of 64 unit quads along x: 4 partitions are 4 runs of 16 quads.
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        for i in 0..=64u32 {
            positions.extend([Vec3::new(i as f32, 0.0, 0.0), Vec3::new(i as f32, 1.0, 0.0)]);
            if i < 64 {
                let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
                indices.extend([a, c, b, b, c, d]);
            }
        }
        let mesh = Mesh::new(positions, indices);
        let parts = spatial_partitions(&mesh, 4);
        assert_eq!(parts.len(), 4);
        let mut all: Vec<u32> = parts.concat();
        all.sort_unstable();
        assert_eq!(all, (0..128).collect::<Vec<u32>>());
        for (p, part) in parts.iter().enumerate() {
            assert_eq!(part.len(), 32);
            assert_eq!(part, &(32 * p as u32..32 * (p as u32 + 1)).collect::<Vec<u32>>());
        }
        // Odd counts share the triangles in proportion.
        let sizes: Vec<usize> = spatial_partitions(&mesh, 3).iter().map(Vec::len).collect();
        assert_eq!(sizes, vec![42, 43, 43]);
    }
}
