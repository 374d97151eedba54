//! Parallel simplification through spatial partitions: the same bytes whatever the thread count, a
//! single partition is the stage as it was, and the partitioned result is as closed and as close to
//! the surface as a single pass.

use lodbake_mesh::Mesh;
use lodbake_procedural::{BumpySphere, ReliefPlane};
use lodbake_simplify::{SimplifyExtras, SimplifyOptions, SimplifyReport, Target, simplify, simplify_with};

fn partitioned(count: usize) -> SimplifyExtras {
    SimplifyExtras { partitions: count, ..Default::default() }
}

/// Every bit of the result: positions, UVs, normals, indices.
fn bits(mesh: &Mesh) -> Vec<u32> {
    let mut bits: Vec<u32> = mesh.positions.iter().flat_map(|p| p.to_array()).map(f32::to_bits).collect();
    bits.extend(mesh.uvs.iter().flatten().flat_map(|uv| uv.to_array()).map(f32::to_bits));
    bits.extend(mesh.normals.iter().flatten().flat_map(|n| n.to_array()).map(f32::to_bits));
    bits.extend(&mesh.indices);
    bits
}

/// FNV-1a over `bits`: a short fingerprint to compare with a value recorded before partitions existed.
fn fingerprint(bits: &[u32]) -> u64 {
    bits.iter()
        .flat_map(|b| b.to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325, |h, byte| (h ^ byte as u64).wrapping_mul(0x0100_0000_01b3))
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

#[test]
fn one_partition_is_the_single_pass_of_before_byte_for_byte() {
    // Recorded with the stage at commit ae2413f, before partitions and repairs existed.
    let sphere = BumpySphere::default().mesh(50_000);
    let (low, report) = simplify(&sphere, Target::Triangles(500), &SimplifyOptions::default()).unwrap();
    assert_eq!(report.partitions, 1);
    let (explicit, _) =
        simplify_with(&sphere, Target::Triangles(500), &SimplifyOptions::default(), &partitioned(1)).unwrap();
    assert_eq!(bits(&low), bits(&explicit));
    assert_eq!((low.triangle_count(), fingerprint(&bits(&low))), (SPHERE_TRIANGLES, SPHERE_FINGERPRINT));

    let plane = ReliefPlane::default().mesh(20_000);
    let locked = SimplifyOptions { lock_border: true, ..Default::default() };
    let (low, _) = simplify(&plane, Target::Triangles(1000), &locked).unwrap();
    assert_eq!((low.triangle_count(), fingerprint(&bits(&low))), (PLANE_TRIANGLES, PLANE_FINGERPRINT));
}

const SPHERE_TRIANGLES: usize = 500;
const SPHERE_FINGERPRINT: u64 = 3_880_165_619_983_928_488;
const PLANE_TRIANGLES: usize = 1000;
const PLANE_FINGERPRINT: u64 = 10_148_713_878_829_593_386;

#[test]
fn partitioned_output_is_the_same_bytes_on_one_thread_and_on_three() {
    let sphere = BumpySphere::default().mesh(60_000);
    let run = || {
        simplify_with(&sphere, Target::Triangles(300), &SimplifyOptions::default(), &partitioned(4)).unwrap()
    };
    let (one, report) = in_pool(1, run);
    let (three, _) = in_pool(3, run);
    assert_eq!(report.partitions, 4);
    assert!(report.partition_shared_vertices > 0);
    assert_eq!(bits(&one), bits(&three));
}

#[test]
fn partitioned_sphere_is_closed_reaches_the_target_and_stays_near_the_surface() {
    let sphere = BumpySphere::default();
    let high = sphere.mesh(200_000);
    let single = |p| {
        simplify_with(&high, Target::Triangles(500), &SimplifyOptions::default(), &partitioned(p)).unwrap()
    };
    let (one, one_report) = single(1);
    let (low, report) = single(8);
    assert_eq!(report.partitions, 8);
    assert!(report.target_reached && (450..=500).contains(&low.triangle_count()), "{report:?}");
    let topology = low.topology();
    assert!(topology.is_closed_manifold(), "{topology:?}");
    assert_eq!((topology.connected_components, topology.inconsistently_oriented_edges), (1, 0));
    assert_eq!(low.vertex_count() as i64 - topology.edges as i64 + low.triangle_count() as i64, 2);
    // The reported error (partitions plus final pass) bounds the kept vertices' distance to the true
    // surface, and is of the single pass's size.
    let worst =
        |m: &Mesh| m.positions.iter().map(|&p| (p - sphere.surface_point(p)).length()).fold(0.0, f32::max);
    assert!(worst(&low) <= report.error_object_units, "{} > {}", worst(&low), report.error_object_units);
    assert!(worst(&low) < 1.5 * worst(&one), "{} vs {}", worst(&low), worst(&one));
    assert!(report.error_object_units < 2.0 * one_report.error_object_units, "{report:?}");
}

#[test]
fn error_bound_holds_across_partitions_and_final_pass() {
    let high = BumpySphere::default().mesh(100_000);
    let bound = 0.004;
    let target = Target::MaxError { value: bound, absolute: false };
    let (low, report): (Mesh, SimplifyReport) =
        simplify_with(&high, target, &SimplifyOptions::default(), &partitioned(4)).unwrap();
    assert!(report.error_rel_meshopt <= bound, "{report:?}");
    // Half the bound goes to the partitions: the result keeps a few more triangles than one pass
    // (10.5k against under 10k of 200k here), never more than a fifth of the input.
    assert!(low.triangle_count() < high.triangle_count() / 5, "{}", low.triangle_count());
    assert!(low.topology().is_closed_manifold());
}

#[test]
fn locked_border_of_an_open_mesh_survives_partitions() {
    let high = ReliefPlane::default().mesh(50_000);
    let options = SimplifyOptions { lock_border: true, ..Default::default() };
    let (low, report) = simplify_with(&high, Target::Triangles(2000), &options, &partitioned(4)).unwrap();
    assert!(report.target_reached && (1800..=2000).contains(&low.triangle_count()), "{report:?}");
    let topology = low.topology();
    // The square's outline, 4 x 158 edges, is all that is open: the cuts closed up again.
    assert_eq!(
        (topology.boundary_edges, topology.non_manifold_edges, topology.connected_components),
        (632, 0, 1)
    );
    for p in &low.positions {
        if p.x.abs() == 1.0 || p.z.abs() == 1.0 {
            assert!(high.positions.contains(p), "border vertex {p} moved");
        }
    }
}
