//! The unit cube: the smallest closed mesh whose every edge is a hard (90-degree) crease.

use lodbake_mesh::{Mesh, Vec3};

/// The cube [0, 1]^3 as 8 shared corners (corner `i` at `(i & 1, i >> 1 & 1, i >> 2 & 1)`) and 12
/// triangles, counter-clockwise seen from outside: closed and 2-manifold, no normals or UVs.
pub fn unit_cube() -> Mesh {
    let positions =
        (0..8).map(|i| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2 & 1) as f32)).collect();
    #[rustfmt::skip]
    let indices = vec![
        0, 2, 3, 0, 3, 1, // z = 0, normal -z
        4, 5, 7, 4, 7, 6, // z = 1
        0, 1, 5, 0, 5, 4, // y = 0
        2, 6, 7, 2, 7, 3, // y = 1
        0, 4, 6, 0, 6, 2, // x = 0
        1, 3, 7, 1, 7, 5, // x = 1
    ];
    Mesh::new(positions, indices)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_triangle_faces_away_from_the_centre() {
        let cube = unit_cube();
        assert_eq!((cube.vertex_count(), cube.triangle_count()), (8, 12));
        for t in 0..12 {
            let [a, b, c] = cube.triangle_positions(t);
            let outwards = (a + b + c) / 3.0 - Vec3::splat(0.5);
            assert!((b - a).cross(c - a).dot(outwards) > 0.0, "triangle {t}");
        }
        assert_eq!(cube.topology().boundary_edges, 0);
    }
}
