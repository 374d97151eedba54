//! Geometric error against distances known in closed form: scaled spheres, translated and tilted planes.

use lodbake_mesh::{Mesh, MeshError, MeshRef, SurfaceIndex, Vec3};
use lodbake_metrics::{GeometricErrorOptions, MetricsError, geometric_error, geometric_error_in_tree};

/// A latitude-longitude sphere of `radius` around `centre`, welded (one vertex per pole), with its
/// analytic normals.
fn uv_sphere(radius: f32, centre: Vec3, rings: u32, segments: u32) -> Mesh {
    let mut directions = vec![Vec3::Y];
    for ring in 1..rings {
        let theta = std::f32::consts::PI * ring as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            directions.push(Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin()));
        }
    }
    directions.push(Vec3::NEG_Y);
    let south = directions.len() as u32 - 1;
    let at = |ring: u32, s: u32| 1 + (ring - 1) * segments + s % segments;
    let mut indices = Vec::new();
    for s in 0..segments {
        indices.extend([0, at(1, s), at(1, s + 1)]);
        indices.extend([south, at(rings - 1, s + 1), at(rings - 1, s)]);
        for ring in 1..rings - 1 {
            let (a, b, c, d) = (at(ring, s), at(ring + 1, s), at(ring + 1, s + 1), at(ring, s + 1));
            indices.extend([a, b, c, a, c, d]);
        }
    }
    let mut mesh = Mesh::new(directions.iter().map(|&d| centre + d * radius).collect(), indices);
    mesh.normals = Some(directions);
    mesh
}

/// The square [-1, 1]² of the plane y = 0 as an n x n grid, without normals.
fn grid_plane(n: u32) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push(Vec3::new(
                -1.0 + 2.0 * i as f32 / n as f32,
                0.0,
                -1.0 + 2.0 * j as f32 / n as f32,
            ));
        }
    }
    let mut indices = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            indices.extend([a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2]);
        }
    }
    Mesh::new(positions, indices)
}

fn transformed(mesh: &Mesh, f: impl Fn(Vec3) -> Vec3) -> Mesh {
    Mesh::new(mesh.positions.iter().map(|&p| f(p)).collect(), mesh.indices.clone())
}

fn options(samples: usize) -> GeometricErrorOptions {
    GeometricErrorOptions { samples_per_side: samples, ..GeometricErrorOptions::default() }
}

#[test]
fn a_mesh_is_at_zero_distance_from_itself() {
    let sphere = uv_sphere(1.0, Vec3::ZERO, 24, 48);
    let e = geometric_error(&sphere, &sphere, &options(20_000)).unwrap();
    // Re-projecting a sample onto its own triangle only rounds.
    assert!(e.hausdorff < 1e-6 && e.rms < 1e-6, "{e:?}");
    assert!(e.normal_angle_mean_deg < 1e-3, "{e:?}");
    assert_eq!(e.reference_to_test.samples, 20_000);
    assert_eq!(e.test_to_reference.samples, 20_000);
}

#[test]
fn spheres_of_radius_1_and_1_01_are_0_01_apart_both_ways() {
    let inner = uv_sphere(1.0, Vec3::ZERO, 48, 96);
    let outer = uv_sphere(1.01, Vec3::ZERO, 48, 96);
    let e = geometric_error(&inner, &outer, &options(50_000)).unwrap();
    // The two polyhedra are scaled copies: facet to facet, the distance is 0.01 times the facet planes'
    // distance to the centre, 0.1% short of 1 at this tessellation (measured 0.009991).
    for side in [e.reference_to_test, e.test_to_reference] {
        for d in [side.mean, side.rms, side.hausdorff] {
            assert!((d - 0.01).abs() < 2e-4, "{side:?}");
        }
        assert!(side.normal_angle_mean_deg < 0.05, "{side:?}");
    }
    // Bounding-box diagonal of the unit sphere's mesh: 2 sqrt(3) (its equator vertices reach x = +-1).
    assert!((e.reference_diagonal - 2.0 * 3f64.sqrt()).abs() < 1e-3, "{}", e.reference_diagonal);
    assert!((e.mean_rel - e.mean / e.reference_diagonal).abs() < 1e-12);
}

#[test]
fn a_plane_moved_along_its_normal_is_exactly_that_far_everywhere() {
    let plane = grid_plane(16);
    let d = 0.05;
    let moved = transformed(&plane, |p| p + Vec3::Y * d);
    let e = geometric_error(&plane, &moved, &options(20_000)).unwrap();
    for value in [e.hausdorff, e.mean, e.rms] {
        assert!((value - f64::from(d)).abs() < 1e-6, "{e:?}");
    }
    let diagonal = 8f64.sqrt();
    assert!((e.reference_diagonal - diagonal).abs() < 1e-6);
    assert!((e.hausdorff_rel - f64::from(d) / diagonal).abs() < 1e-6, "{e:?}");
    assert!(e.normal_angle_mean_deg < 1e-3, "computed normals of two flat planes agree: {e:?}");
}

#[test]
fn a_translated_sphere_has_the_translation_as_hausdorff_distance() {
    let sphere = uv_sphere(1.0, Vec3::ZERO, 32, 64);
    let d = 0.1;
    let moved = uv_sphere(1.0, Vec3::new(d, 0.0, 0.0), 32, 64);
    let e = geometric_error(&sphere, &moved, &options(50_000)).unwrap();
    // The farthest points are the two ends of the x axis, at d; on average |cos| of the angle to x is
    // 1/2, so the mean distance is close to d / 2.
    assert!((e.hausdorff - f64::from(d)).abs() < 2e-3, "{e:?}");
    assert!((e.mean - f64::from(d) / 2.0).abs() < 3e-3, "{e:?}");
}

#[test]
fn a_tilted_plane_has_the_tilt_as_normal_angle() {
    let plane = grid_plane(8);
    let tilt = 10f32.to_radians();
    let rotation = glam::Quat::from_rotation_z(tilt);
    let tilted = transformed(&plane, |p| rotation * p);
    let e = geometric_error(&plane, &tilted, &options(20_000)).unwrap();
    assert!((e.normal_angle_mean_deg - 10.0).abs() < 1e-3, "{e:?}");
    // The tilted square's edges rise to sin(10 deg) above the plane: the largest distance.
    assert!((e.test_to_reference.hausdorff - f64::from(tilt.sin())).abs() < 5e-3, "{e:?}");
}

#[test]
fn relative_figures_do_not_change_with_scale() {
    let a = uv_sphere(1.0, Vec3::ZERO, 16, 32);
    let b = uv_sphere(1.0, Vec3::new(0.05, 0.02, 0.0), 12, 24);
    let small = geometric_error(&a, &b, &options(10_000)).unwrap();
    let big =
        geometric_error(&transformed(&a, |p| p * 10.0), &transformed(&b, |p| p * 10.0), &options(10_000))
            .unwrap();
    assert!((big.hausdorff_rel - small.hausdorff_rel).abs() < 1e-5, "{small:?} {big:?}");
    assert!((big.rms_rel - small.rms_rel).abs() < 1e-5, "{small:?} {big:?}");
    assert!((big.mean / small.mean - 10.0).abs() < 1e-3, "{small:?} {big:?}");
}

#[test]
fn same_result_on_one_and_two_threads_and_a_seed_changes_the_samples() {
    let a = uv_sphere(1.0, Vec3::ZERO, 16, 32);
    let b = uv_sphere(1.02, Vec3::new(0.01, 0.0, 0.0), 10, 20);
    let run = |threads, seed| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let options = GeometricErrorOptions { samples_per_side: 10_000, seed };
        pool.install(|| geometric_error(&a, &b, &options).unwrap())
    };
    let seed = GeometricErrorOptions::DEFAULT_SEED;
    assert_eq!(run(1, seed), run(2, seed));
    let (first, other) = (run(2, seed), run(2, seed + 7));
    assert_ne!(first.mean, other.mean);
    assert!((first.mean - other.mean).abs() < 0.02 * first.mean, "{first:?} {other:?}");
}

#[test]
fn degenerate_triangles_are_skipped_and_broken_meshes_are_errors() {
    // One real triangle plus a zero-area one far away: the sliver is never sampled nor matched.
    let mut one = Mesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::splat(5.0), Vec3::splat(6.0), Vec3::splat(7.0)],
        vec![0, 2, 1, 3, 4, 5],
    );
    let e = geometric_error(&one, &one, &options(1000)).unwrap();
    assert!(e.hausdorff < 1e-6, "{e:?}");

    let flat = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], vec![0, 1, 2]);
    let err = geometric_error(&one, &flat, &options(1000)).unwrap_err();
    assert_eq!(err, MetricsError::InvalidMesh { which: "test", problem: MeshError::AllDegenerate(1) });
    assert_eq!(err.to_string(), "test mesh: all 1 triangles are degenerate (zero area)");

    let mut not_finite = one.clone();
    not_finite.positions[4].y = f32::NAN;
    let err = geometric_error(&one, &not_finite, &options(1000)).unwrap_err();
    assert_eq!(err.to_string(), "test mesh: POSITION of vertex 4 is not finite ([6, NaN, 6])");

    one.indices.push(9);
    one.indices.extend([0, 1]);
    let err = geometric_error(&one, &flat, &options(1000)).unwrap_err();
    assert!(matches!(err, MetricsError::InvalidMesh { which: "reference", .. }), "{err}");
    assert_eq!(geometric_error(&flat, &flat, &options(0)).unwrap_err(), MetricsError::NoSamples);
}

/// The reference's closest points searched in a tree given by the caller give the same figures, and a
/// tree of another mesh is refused.
#[test]
fn a_given_tree_of_the_reference_gives_the_same_figures() {
    let reference = uv_sphere(1.0, Vec3::ZERO, 24, 48);
    let test = transformed(&uv_sphere(1.0, Vec3::ZERO, 8, 16), |p| p * 1.02 + Vec3::X * 0.01);
    let tree = SurfaceIndex::new(MeshRef::from(&reference)).unwrap();
    let own = geometric_error(&reference, &test, &options(20_000)).unwrap();
    assert_eq!(geometric_error_in_tree(&reference, &tree, &test, &options(20_000)).unwrap(), own);
    assert!(own.hausdorff_rel > 0.005, "{own:?}");
    let other = SurfaceIndex::new(MeshRef::from(&test)).unwrap();
    assert_eq!(
        geometric_error_in_tree(&reference, &other, &test, &options(100)),
        Err(MetricsError::TreeMismatch {
            tree_triangles: test.triangle_count(),
            reference_triangles: reference.triangle_count()
        })
    );
}
