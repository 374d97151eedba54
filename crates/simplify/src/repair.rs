//! Clean-up around the simplifier for hard-surface and multi-part input: small parts pruned before it,
//! coincident and zero-area triangles removed after it. Everything here compares positions, not
//! vertex indices, so UV seams (split vertices at one position) do not hide a coincident pair or cut a
//! part in two.

use lodbake_mesh::{Mesh, Vec3};

/// Twice a triangle's area under this fraction of the squared bounding-box diagonal counts as zero:
/// float noise of a collapse, far below any triangle a few-hundred-triangle LOD keeps.
const ZERO_AREA_REL: f32 = 1e-12;

/// `remap[v]`: the first vertex with `v`'s exact position.
pub(crate) fn position_remap(positions: &[Vec3]) -> Vec<u32> {
    let adapter =
        meshopt::VertexDataAdapter::new(meshopt::typed_to_bytes(positions), std::mem::size_of::<Vec3>(), 0)
            .expect("Vec3 positions are 12-byte vertices");
    meshopt::generate_position_remap(&adapter)
}

/// What [`prune_small_parts`] removed.
pub(crate) struct Pruned {
    pub parts: usize,
    /// Area removed, squared object units.
    pub area: f64,
    /// Area of the whole input, squared object units.
    pub total_area: f64,
}

impl Pruned {
    pub fn fraction(&self) -> f64 {
        if self.total_area > 0.0 { self.area / self.total_area } else { 0.0 }
    }
}

/// Removes every part (triangles connected through shared positions) whose bounding-box diagonal is
/// under `min_size` object units, and the vertices left unused (from `sources` too, one per vertex).
pub(crate) fn prune_small_parts(mesh: &mut Mesh, sources: &mut Vec<u32>, min_size: f32) -> Pruned {
    let remap = position_remap(&mesh.positions);
    let welded = Mesh::new(mesh.positions.clone(), mesh.indices.iter().map(|&i| remap[i as usize]).collect());
    let (component, count) = welded.connected_components();
    let mut bounds = vec![(Vec3::MAX, Vec3::MIN); count];
    for (v, &c) in component.iter().enumerate() {
        if c != u32::MAX {
            let (lo, hi) = &mut bounds[c as usize];
            *lo = lo.min(mesh.positions[v]);
            *hi = hi.max(mesh.positions[v]);
        }
    }
    let small: Vec<bool> = bounds.iter().map(|(lo, hi)| (*hi - *lo).length() < min_size).collect();
    let mut pruned = Pruned { parts: small.iter().filter(|&&s| s).count(), area: 0.0, total_area: 0.0 };
    let mut kept = Vec::with_capacity(mesh.indices.len());
    for (t, tri) in welded.indices.chunks_exact(3).enumerate() {
        let area = 0.5 * triangle_double_area(&mesh.positions, tri) as f64;
        pruned.total_area += area;
        if small[component[tri[0] as usize] as usize] {
            pruned.area += area;
        } else {
            kept.extend_from_slice(&mesh.indices[3 * t..3 * t + 3]);
        }
    }
    if pruned.parts > 0 {
        mesh.indices = kept;
        mesh.remove_unreferenced_vertices_traced(sources);
    }
    pruned
}

/// What [`repair`] removed.
#[derive(Debug, Default, PartialEq)]
pub(crate) struct Repaired {
    /// Pairs of triangles on the same three positions with opposite winding (both removed).
    pub opposite_pairs: usize,
    /// Same-winding copies of a kept triangle.
    pub duplicates: usize,
    /// Triangles whose area is zero at [`ZERO_AREA_REL`].
    pub zero_area: usize,
}

/// Removes zero-area triangles, coincident opposite-wound pairs and repeated triangles from `mesh`
/// (indices only; the caller drops the vertices left unused). `diagonal` sets the zero-area scale.
pub(crate) fn repair(mesh: &mut Mesh, diagonal: f32) -> Repaired {
    let mut repaired = Repaired::default();
    let min_double_area = ZERO_AREA_REL * diagonal * diagonal;
    let remap = position_remap(&mesh.positions);
    // Per triangle: its positions rotated so the smallest comes first (the winding is kept), then the
    // key of its unordered position set and whether the rotation is the reverse of the sorted order.
    let mut keyed: Vec<([u32; 3], bool, u32)> = Vec::with_capacity(mesh.triangle_count());
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| remap[i as usize]);
        if a == b || b == c || a == c || triangle_double_area(&mesh.positions, tri) <= min_double_area {
            repaired.zero_area += 1;
            continue;
        }
        let (first, second, third) = if a < b && a < c {
            (a, b, c)
        } else if b < c {
            (b, c, a)
        } else {
            (c, a, b)
        };
        keyed.push(([first, second.min(third), second.max(third)], second > third, t as u32));
    }
    keyed.sort_unstable();
    let mut keep = vec![false; mesh.triangle_count()];
    for group in keyed.chunk_by(|x, y| x.0 == y.0) {
        let reversed = group.iter().filter(|k| k.1).count();
        let forward = group.len() - reversed;
        repaired.opposite_pairs += forward.min(reversed);
        if forward != reversed {
            repaired.duplicates += forward.abs_diff(reversed) - 1;
            // The first triangle (in input order) of the majority winding stays.
            let survivor = group.iter().find(|k| k.1 == (reversed > forward)).expect("majority winding");
            keep[survivor.2 as usize] = true;
        }
    }
    let indices = std::mem::take(&mut mesh.indices);
    mesh.indices = indices
        .chunks_exact(3)
        .zip(&keep)
        .filter(|(_, k)| **k)
        .flat_map(|(tri, _)| tri.iter().copied())
        .collect();
    repaired
}

/// Twice the area of triangle `tri`.
fn triangle_double_area(positions: &[Vec3], tri: &[u32]) -> f32 {
    let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| positions[i as usize]);
    (b - a).cross(c - a).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opposite_pairs_go_duplicates_collapse_to_one_and_seams_do_not_hide_them() {
        // Vertex 4 is vertex 1's position split by a UV seam: triangle 2 is triangle 0 reversed.
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::X];
        let indices = vec![
            0, 1, 2, // paired with triangle 2
            0, 2, 3, // kept
            2, 4, 0, // 0-2-1 reversed: the pair of triangle 0
            2, 3, 0, // triangle 1 rotated: a duplicate
            3, 0, 2, // again
            0, 1, 4, // repeated position: zero area
            1, 3, 2, // kept
        ];
        let mut mesh = Mesh::new(positions, indices);
        let repaired = repair(&mut mesh, 3f32.sqrt());
        assert_eq!(repaired, Repaired { opposite_pairs: 1, duplicates: 2, zero_area: 1 });
        assert_eq!(mesh.indices, vec![0, 2, 3, 1, 3, 2]);
    }

    #[test]
    fn a_needle_of_zero_area_goes() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::new(2.0, 1e-12, 0.0), Vec3::Y];
        let mut mesh = Mesh::new(positions, vec![0, 1, 2, 0, 1, 3]);
        assert_eq!(repair(&mut mesh, 3.0).zero_area, 1);
        assert_eq!(mesh.indices, vec![0, 1, 3]);
    }

    #[test]
    fn parts_under_the_size_are_pruned_with_their_area() {
        // A unit square (two triangles) and a small triangle of legs 0.1 far away.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
            Vec3::splat(5.0),
            Vec3::new(5.1, 5.0, 5.0),
            Vec3::new(5.0, 5.1, 5.0),
        ];
        let mut mesh = Mesh::new(positions, vec![0, 1, 2, 0, 2, 3, 4, 5, 6]);
        let mut sources: Vec<u32> = (0..7).collect();
        let pruned = prune_small_parts(&mut mesh, &mut sources, 0.5);
        assert_eq!(pruned.parts, 1);
        assert!((pruned.area - 0.005).abs() < 1e-6, "{}", pruned.area);
        assert!((pruned.fraction() - 0.005 / 1.005).abs() < 1e-6);
        assert_eq!((mesh.indices.len(), mesh.vertex_count()), (6, 4));
        assert_eq!(sources, vec![0, 1, 2, 3]);
    }
}
