//! Test meshes shared by the tests and the benchmark: the low-poly meshes the atlas is made for.

use lodbake_mesh::{Mesh, WeldOptions};

/// `mesh` welded by position and simplified by meshoptimizer to about `triangles` triangles, the way
/// the pipeline's simplify stage makes the atlas's input. The error bound is loose (0.5 of the extent)
/// so that the triangle target, not the error, decides where it stops.
pub fn low_poly(mesh: &Mesh, triangles: usize) -> Mesh {
    let mut mesh = mesh.clone();
    mesh.weld(WeldOptions { tolerance: 0.0, keep_attribute_seams: false });
    let adapter = meshopt::VertexDataAdapter::new(meshopt::typed_to_bytes(&mesh.positions), 12, 0)
        .expect("positions are 12-byte vertices");
    mesh.indices =
        meshopt::simplify(&mesh.indices, &adapter, 3 * triangles, 0.5, meshopt::SimplifyOptions::None, None);
    mesh.remove_unreferenced_vertices();
    mesh
}

/// The 500-triangle bumpy sphere of the atlas goals, from the 20,000-triangle tessellation.
pub fn bumpy_sphere_500() -> Mesh {
    low_poly(&lodbake_procedural::BumpySphere::default().mesh(20_000), 500)
}
