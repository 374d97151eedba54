//! Release benchmark of the proxy against its goal (`cargo bench -p lodbake-proxy`): the build under
//! 5 s at the default resolution on this 2-core machine for a 150k-triangle input. Runs on the
//! procedural bumpy sphere at 150k triangles and the repo's `assets/bumpy-sphere-20k.ply` (always there),
//! and on `../shared/gltf-samples/ReciprocatingSaw` (139k triangles, CAD) and `2CylinderEngine` when
//! present (it says so when they are missing). For each: build time, topology of the proxy, Hausdorff
//! and RMS distance of the proxy and of its 500-triangle LOD to the input (lodbake-metrics), beside the
//! input simplified to 500 with its own topology.

use lodbake_mesh::Mesh;
use lodbake_metrics::{GeometricErrorOptions, geometric_error};
use lodbake_procedural::BumpySphere;
use lodbake_proxy::{ProxyOptions, build_proxy, non_manifold_vertices, simplify_proxy};
use lodbake_simplify::{SimplifyOptions, Target, simplify};
use std::path::Path;
use std::time::Instant;

const GOAL_SECONDS: f64 = 5.0;
const LOD_TRIANGLES: usize = 500;

fn main() {
    println!("seconds are wall-clock; RAYON_NUM_THREADS={:?}", std::env::var("RAYON_NUM_THREADS").ok());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let repo = manifest.join("../..");
    run("bumpy sphere 150k (procedural)", &BumpySphere::default().mesh(150_000));
    run_file("assets/bumpy-sphere-20k.ply", &repo.join("assets/bumpy-sphere-20k.ply"));
    for name in ["ReciprocatingSaw", "2CylinderEngine"] {
        let path = repo.join(format!("../shared/gltf-samples/{name}/glTF/{name}.gltf"));
        if path.exists() {
            run_file(name, &path);
        } else {
            println!("\n== {name}: MISSING ({} not found): not measured", path.display());
        }
    }
}

fn run_file(name: &str, path: &Path) {
    match lodbake_io::load(path) {
        Ok(loaded) => run(name, &loaded.mesh),
        Err(e) => println!("\n== {name}: could not be read ({e}): not measured"),
    }
}

fn run(name: &str, mesh: &Mesh) {
    println!("\n== {name}: {} triangles", mesh.triangle_count());
    let options = ProxyOptions::default();
    let start = Instant::now();
    let (proxy, report) = build_proxy(mesh, &options).expect("proxy");
    let seconds = start.elapsed().as_secs_f64();
    let topology = proxy.topology();
    println!(
        "proxy at resolution {} ({}x{}x{} points, voxel {:.4} = {:.3}% of the diagonal): {seconds:.2} s \
         (goal < {GOAL_SECONDS} s: {}; distance field {:.2} s, surface nets {:.2} s)",
        report.resolution,
        report.grid_points[0],
        report.grid_points[1],
        report.grid_points[2],
        report.voxel_size_object_units,
        100.0 * report.voxel_size_rel,
        if seconds < GOAL_SECONDS { "PASS" } else { "FAIL" },
        report.distance_seconds,
        report.extract_seconds,
    );
    println!(
        "  {} triangles; boundary edges {}, non-manifold edges {}, non-manifold vertices {}, components {}; \
         pieces {}, bridges {} ({:.3} units), islands dropped {}, cavities filled {}, repair points {}",
        proxy.triangle_count(),
        topology.boundary_edges,
        topology.non_manifold_edges,
        non_manifold_vertices(&proxy),
        topology.connected_components,
        report.pieces,
        report.bridges,
        report.bridge_length_object_units,
        report.islands_dropped,
        report.interior_cavities_filled,
        report.manifold_repair_points,
    );
    print_error("  proxy", mesh, &proxy);

    let start = Instant::now();
    let target = Target::Triangles(LOD_TRIANGLES);
    match simplify_proxy(&proxy, target, &SimplifyOptions::default()) {
        Ok((low, _)) => {
            let t = low.topology();
            println!(
                "  proxy -> {} triangles in {:.2} s; closed manifold {}, components {}, non-manifold vertices {}",
                low.triangle_count(),
                start.elapsed().as_secs_f64(),
                t.is_closed_manifold(),
                t.connected_components,
                non_manifold_vertices(&low),
            );
            print_error("  proxy LOD", mesh, &low);
        }
        Err(e) => println!("  proxy LOD failed: {e}"),
    }
    match simplify(mesh, target, &SimplifyOptions::default()) {
        Ok((low, _)) => {
            println!("  keep topology -> {} triangles", low.triangle_count());
            print_error("  keep-topology LOD", mesh, &low);
        }
        Err(e) => println!("  keep-topology LOD failed: {e}"),
    }
}

fn print_error(label: &str, reference: &Mesh, test: &Mesh) {
    let options = GeometricErrorOptions { samples_per_side: 100_000, ..Default::default() };
    match geometric_error(reference, test, &options) {
        Ok(e) => println!(
            "{label}: Hausdorff {:.3}% of the diagonal (input -> it {:.3}%, it -> input {:.3}%), RMS {:.3}%",
            100.0 * e.hausdorff_rel,
            100.0 * e.reference_to_test.hausdorff_rel,
            100.0 * e.test_to_reference.hausdorff_rel,
            100.0 * e.rms_rel
        ),
        Err(e) => println!("{label}: error not measured ({e})"),
    }
}
