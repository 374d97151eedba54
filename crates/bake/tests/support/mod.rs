//! Low meshes for bake tests and benchmarks, made the way the pipeline makes them: meshopt
//! simplification of the welded high mesh, angle-weighted normals, a lodbake-uv atlas, MikkTSpace tangents.

use lodbake_mesh::{Mesh, NormalWeighting};

/// `high` simplified to about `triangles` triangles, with an atlas laid out for `atlas_size` texels.
pub fn low_poly(high: &Mesh, triangles: usize, atlas_size: u32) -> Mesh {
    let adapter = meshopt::VertexDataAdapter::new(meshopt::typed_to_bytes(&high.positions), 12, 0)
        .expect("tightly packed positions");
    // A relative error bound of 1 never stops the simplifier before the target count.
    let indices = meshopt::simplify(
        &high.indices,
        &adapter,
        triangles * 3,
        1.0,
        meshopt::SimplifyOptions::RegularizeLight,
        None,
    );
    let mut low = Mesh::new(high.positions.clone(), indices);
    low.remove_unreferenced_vertices();
    low.compute_normals(NormalWeighting::Angle);
    let options = lodbake_uv::AtlasOptions {
        resolution: atlas_size,
        padding_texels: 4,
        ..lodbake_uv::AtlasOptions::default()
    };
    let (mut low, _) = lodbake_uv::build_atlas(&low, &options).expect("atlas of a closed sphere");
    lodbake_tangent::generate_tangents(&mut low, lodbake_tangent::TangentMode::MikkTSpace)
        .expect("tangents of an atlas");
    low
}
