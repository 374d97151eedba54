//! The zero level of the field as a mesh in object space, by fast-surface-nets.

use crate::grid::Grid;
use fast_surface_nets::ndshape::RuntimeShape;
use fast_surface_nets::{SurfaceNetsBuffer, surface_nets};
use lodbake_mesh::Mesh;

/// Surface nets over the whole grid, positions moved to object space. The surface is closed when the
/// grid's faces and the layer inside each upper face are outside: fast-surface-nets makes no quad for
/// the grid edges that reach an upper face (so that chunks tile), and the proxy's margin is wider.
pub(crate) fn surface(phi: &[f32], grid: &Grid) -> Mesh {
    let dims = grid.dims.map(|d| d as u32);
    let shape = RuntimeShape::<u32, 3>::new(dims);
    let mut buffer = SurfaceNetsBuffer::default();
    surface_nets(phi, &shape, [0; 3], dims.map(|d| d - 1), &mut buffer);
    let positions = buffer.positions.iter().map(|&p| grid.to_world(p)).collect();
    // fast-surface-nets winds its quads counter-clockwise seen from the positive (outside) side, as
    // glTF wants (the tests check the volume's sign).
    Mesh::new(positions, buffer.indices)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::{all_cubes_well_composed, make_well_composed};
    use crate::non_manifold_vertices;
    use lodbake_mesh::Vec3;

    /// Random inside/outside patterns with an outside border two points deep: the worst case for
    /// surface nets.
    fn random_field(grid: &Grid, seed: u64, inside_fraction: f64) -> Vec<f32> {
        let mut state = seed;
        let interior = |i: usize| grid.coords(i).iter().zip(grid.dims).all(|(&c, d)| c >= 2 && c + 2 < d);
        (0..grid.len())
            .map(|i| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                if interior(i) && u < inside_fraction { -0.2 - u as f32 } else { 0.3 + u as f32 }
            })
            .collect()
    }

    fn closed_manifold_counts(mesh: &Mesh) -> (usize, usize, usize, usize) {
        let t = mesh.topology();
        (t.boundary_edges, t.non_manifold_edges, t.inconsistently_oriented_edges, non_manifold_vertices(mesh))
    }

    #[test]
    fn repaired_random_fields_give_closed_manifold_surfaces() {
        let grid = Grid { dims: [14, 13, 12], origin: Vec3::ZERO, voxel: 1.0 };
        let mut raw_problems = 0;
        for seed in 1..=40u64 {
            let fraction = 0.2 + 0.6 * (seed % 5) as f64 / 4.0;
            let mut phi = random_field(&grid, seed, fraction);
            let raw = surface(&phi, &grid);
            let (b, e, _, v) = closed_manifold_counts(&raw);
            assert_eq!(b, 0, "seed {seed}: surface nets is always closed inside an outside border");
            raw_problems += e + v;
            make_well_composed(&mut phi, &grid, -0.1);
            assert!(all_cubes_well_composed(&phi, &grid));
            let fixed = surface(&phi, &grid);
            assert_eq!(closed_manifold_counts(&fixed), (0, 0, 0, 0), "seed {seed}");
            for t in 0..fixed.triangle_count() {
                let [a, b, c] = fixed.triangle_positions(t);
                assert!((b - a).cross(c - a).length() > 1e-6, "seed {seed}: zero-area triangle {t}");
            }
        }
        // Without the repair the same fields are full of pinches: the test sees what it fixes.
        assert!(raw_problems > 100, "{raw_problems}");
    }
}
