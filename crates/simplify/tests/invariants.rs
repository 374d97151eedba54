//! The simplifier on generated meshes with known shape: counts, topology, borders, seams, errors,
//! determinism and bad targets.

use lodbake_mesh::{Mesh, Vec2, Vec3, Vec4, WeldOptions};
use lodbake_procedural::{BumpySphere, ReliefPlane};
use lodbake_simplify::{
    ADAPTIVE_MAX_ERROR_RATIO, NormalMode, Regularization, SimplifyError, SimplifyExtras, SimplifyOptions,
    SimplifyReport, Target, simplify, simplify_lod_chain, simplify_traced, simplify_with,
    simplify_with_surface,
};

fn run(mesh: &Mesh, target: Target, options: &SimplifyOptions) -> (Mesh, SimplifyReport) {
    simplify(mesh, target, options).unwrap()
}

/// Valid indices, no zero-area triangle, no unused vertex, every normal unit length.
fn assert_clean(mesh: &Mesh) {
    let validation = mesh.validate().unwrap();
    assert_eq!(validation.degenerate_triangles, 0);
    assert_eq!(validation.unreferenced_vertices, 0);
    for n in mesh.normals.as_ref().expect("normals") {
        assert!((n.length() - 1.0).abs() < 1e-5, "{n}");
    }
}

#[test]
fn bumpy_sphere_goes_to_450_to_500_triangles_and_stays_closed() {
    let sphere = BumpySphere::default();
    let high = sphere.mesh(200_000);
    let (low, report) = run(&high, Target::Triangles(500), &SimplifyOptions::default());
    assert!((450..=500).contains(&low.triangle_count()), "{}", low.triangle_count());
    assert!(report.target_reached && !report.sloppy_used && report.stop_reason.is_none());
    assert_eq!((report.output_triangles, report.output_vertices), (low.triangle_count(), low.vertex_count()));
    assert_clean(&low);
    let topology = low.topology();
    assert!(topology.is_closed_manifold(), "{topology:?}");
    assert_eq!((topology.connected_components, topology.inconsistently_oriented_edges), (1, 0));
    // A closed genus-0 surface: V - E + F = 2.
    assert_eq!(low.vertex_count() as i64 - topology.edges as i64 + low.triangle_count() as i64, 2);
    // Recomputed normals point outwards, close to the radial direction of a sphere this coarse.
    for (p, n) in low.positions.iter().zip(low.normals.as_ref().unwrap()) {
        assert!(n.dot(p.normalize()) > 0.8, "{p} {n}");
    }
    // The sphere came with normals: they are replaced, and the report says so.
    assert_eq!(report.normals, Some(NormalMode::Recompute));
    assert!(report.warnings.iter().any(|w| w.contains("normals replaced")), "{:?}", report.warnings);
}

#[test]
fn reported_error_grows_as_the_target_shrinks_and_bounds_the_true_distance() {
    let sphere = BumpySphere::default();
    let high = sphere.mesh(100_000);
    let diagonal = high.bounds().diagonal();
    let mut previous = 0.0;
    for target in [5000, 1000, 200] {
        let (low, report) = run(&high, Target::Triangles(target), &SimplifyOptions::default());
        assert!(
            report.error_object_units > previous,
            "{target}: {} <= {previous}",
            report.error_object_units
        );
        previous = report.error_object_units;
        assert!((report.error_rel - report.error_object_units / diagonal).abs() < 1e-7);
        let extent = report.meshopt_extent_object_units;
        assert!((report.error_rel_meshopt * extent - report.error_object_units).abs() < 1e-6);
        // meshoptimizer's extent is the largest side of the box: 2 x the largest radius, about 1.1.
        assert!(extent > 2.0 && extent < 2.4, "{extent}");
        // The kept vertices lie within the reported error of the true surface.
        let worst = low.positions.iter().map(|&p| (p - sphere.surface_point(p)).length()).fold(0.0, f32::max);
        assert!(worst <= report.error_object_units, "{target}: {worst} > {}", report.error_object_units);
    }
}

#[test]
fn error_bound_is_respected_relative_and_absolute() {
    let high = BumpySphere::default().mesh(100_000);
    let (low, report) =
        run(&high, Target::MaxError { value: 0.004, absolute: false }, &SimplifyOptions::default());
    assert!(report.error_rel_meshopt <= 0.004 && report.error_rel_meshopt > 0.002, "{report:?}");
    assert!(report.target_reached && report.target_triangles.is_none());
    assert!(low.triangle_count() < high.triangle_count() / 10, "{}", low.triangle_count());
    let (tighter, report) =
        run(&high, Target::MaxError { value: 0.001, absolute: true }, &SimplifyOptions::default());
    assert!(report.error_object_units <= 0.001, "{report:?}");
    assert!(tighter.triangle_count() > low.triangle_count());
}

#[test]
fn locked_border_stays_where_it_was() {
    let high = ReliefPlane::default().mesh(50_000);
    let options = SimplifyOptions { lock_border: true, ..Default::default() };
    let (low, report) = run(&high, Target::Triangles(2000), &options);
    assert!(report.target_reached && (1800..=2000).contains(&low.triangle_count()), "{report:?}");
    assert_clean(&low);
    let border = border_vertices(&low);
    // The input's border: 4 x 158 edges; the lock keeps every one of its vertices.
    assert_eq!(border.len(), 4 * 158);
    for v in border {
        let p = low.positions[v];
        assert!(p.x.abs() == 1.0 || p.z.abs() == 1.0, "border vertex {p} left the edge of the square");
        assert!(high.positions.contains(&p), "border vertex {p} moved");
    }
    assert_eq!(low.topology().boundary_edges, 4 * 158);
}

#[test]
fn a_border_locked_too_tightly_stops_with_a_reason_unless_sloppy_is_allowed() {
    // 632 locked border vertices need at least 630 triangles: 300 is out of reach.
    let high = ReliefPlane::default().mesh(50_000);
    let locked = SimplifyOptions { lock_border: true, ..Default::default() };
    let (low, report) = run(&high, Target::Triangles(300), &locked);
    assert!(!report.target_reached && !report.sloppy_used);
    assert!(low.triangle_count() >= 630 && low.triangle_count() < 2000, "{}", low.triangle_count());
    let reason = report.stop_reason.as_deref().unwrap();
    assert!(reason.contains(&low.triangle_count().to_string()) && reason.contains("lock_border"), "{reason}");
    assert_clean(&low);

    let sloppy = SimplifyOptions { allow_sloppy: true, ..locked };
    let (low, report) = run(&high, Target::Triangles(300), &sloppy);
    assert!(report.target_reached && report.sloppy_used, "{report:?}");
    assert!(low.triangle_count() <= 300 && low.triangle_count() > 0);
    assert!(report.warnings.iter().any(|w| w.contains("sloppy")));
    assert_clean(&low);
}

#[test]
fn uv_seams_stay_closed_and_charts_stay_apart() {
    let high = plane_with_seam(100_000);
    let (low, report) = run(&high, Target::Triangles(800), &SimplifyOptions::default());
    assert!(report.target_reached && (720..=800).contains(&low.triangle_count()), "{report:?}");
    assert_clean(&low);
    let uvs = low.uvs.as_ref().unwrap();
    // Every triangle takes its UVs from one chart: chart B is chart A shifted by SEAM_SHIFT in u.
    for t in low.triangles() {
        let chart = t.map(|v| chart_of(low.positions[v as usize], uvs[v as usize]));
        assert!(chart[0] == chart[1] && chart[1] == chart[2], "triangle {t:?} mixes charts {chart:?}");
    }
    // The seam is still there: some vertices at x = 0 are doubled, with one UV per chart.
    let seam: Vec<usize> = (0..low.vertex_count()).filter(|&v| low.positions[v].x.abs() < 1e-6).collect();
    assert!(seam.len() >= 4, "{}", seam.len());
    // Welded by position, the surface has no crack: only the square's outline is open.
    let mut welded = low.clone();
    welded.weld(WeldOptions { tolerance: 0.0, keep_attribute_seams: false });
    let topology = welded.topology();
    assert_eq!((topology.connected_components, topology.non_manifold_edges), (1, 0));
    let outline = border_vertices(&welded);
    for v in outline {
        let p = welded.positions[v];
        assert!(p.x.abs() > 0.999 || p.z.abs() > 0.999, "a crack at {p}");
    }
    // Normals agree across the seam.
    let normals = low.normals.as_ref().unwrap();
    for &a in &seam {
        for &b in &seam {
            if low.positions[a] == low.positions[b] {
                assert_eq!(normals[a], normals[b]);
            }
        }
    }
}

#[test]
fn keep_input_positions_outputs_a_subset_of_the_input_vertices() {
    let high = ReliefPlane::default().mesh(20_000);
    let options = SimplifyOptions { keep_input_positions: true, ..Default::default() };
    let (low, report) = run(&high, Target::Triangles(400), &options);
    assert!(report.target_reached && low.triangle_count() >= 360, "{report:?}");
    assert_clean(&low);
    let input: std::collections::HashSet<[u32; 5]> =
        high.positions.iter().zip(high.uvs.as_ref().unwrap()).map(|(p, uv)| vertex_bits(*p, *uv)).collect();
    for (p, uv) in low.positions.iter().zip(low.uvs.as_ref().unwrap()) {
        assert!(input.contains(&vertex_bits(*p, *uv)), "{p} {uv} is not an input vertex");
    }
    // By default meshoptimizer moves the kept interior vertices to lower the error.
    let (moved, _) = run(&high, Target::Triangles(400), &SimplifyOptions::default());
    let moved_vertices = (0..moved.vertex_count())
        .filter(|&v| !input.contains(&vertex_bits(moved.positions[v], moved.uvs.as_ref().unwrap()[v])))
        .count();
    assert!(moved_vertices > moved.vertex_count() / 2, "{moved_vertices} of {}", moved.vertex_count());
}

fn vertex_bits(p: Vec3, uv: Vec2) -> [u32; 5] {
    [p.x, p.y, p.z, uv.x, uv.y].map(f32::to_bits)
}

#[test]
fn output_is_identical_across_runs() {
    let high = plane_with_seam(50_000);
    let options = SimplifyOptions { prune: true, ..Default::default() };
    let (a, _) = run(&high, Target::Triangles(500), &options);
    let (b, _) = run(&high, Target::Triangles(500), &options);
    let bits = |m: &Mesh| {
        let mut bits: Vec<u32> = m.positions.iter().flat_map(|p| p.to_array()).map(f32::to_bits).collect();
        bits.extend(m.uvs.iter().flatten().flat_map(|uv| uv.to_array()).map(f32::to_bits));
        bits.extend(m.normals.iter().flatten().flat_map(|n| n.to_array()).map(f32::to_bits));
        bits.extend(&m.indices);
        bits
    };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn bad_targets_options_and_meshes_are_errors() {
    let high = BumpySphere::default().mesh(2_000);
    let options = SimplifyOptions::default();
    for target in [
        Target::Triangles(0),
        Target::Ratio(0.0),
        Target::Ratio(-0.5),
        Target::Ratio(f64::NAN),
        Target::Ratio(f64::INFINITY),
        Target::Ratio(1e-6),
        Target::MaxError { value: 0.0, absolute: false },
        Target::MaxError { value: -1.0, absolute: true },
        Target::MaxError { value: f32::NAN, absolute: false },
        Target::MaxError { value: f32::INFINITY, absolute: true },
    ] {
        let error = simplify(&high, target, &options).unwrap_err();
        assert!(matches!(error, SimplifyError::InvalidTarget(_)), "{target:?}: {error:?}");
        assert!(simplify_lod_chain(&high, &[Target::Triangles(100), target], &options).is_err());
    }
    let bad_weight = SimplifyOptions { uv_weight: f32::NAN, ..Default::default() };
    assert!(matches!(
        simplify(&high, Target::Triangles(10), &bad_weight),
        Err(SimplifyError::InvalidOptions(_))
    ));
    let mut broken = high.clone();
    broken.indices[7] = broken.vertex_count() as u32;
    let error = simplify(&broken, Target::Triangles(10), &options).unwrap_err();
    assert!(error.to_string().contains("triangle 2 uses vertex"), "{error}");
    broken = high.clone();
    broken.positions[3].y = f32::NAN;
    assert!(simplify(&broken, Target::Triangles(10), &options).unwrap_err().to_string().contains("POSITION"));
    assert!(simplify_lod_chain(&high, &[], &options).is_err());
}

#[test]
fn a_target_at_or_above_the_input_passes_it_through_with_a_warning() {
    let mut high = BumpySphere::default().mesh(2_000);
    high.tangents = Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); high.vertex_count()]);
    for target in [Target::Triangles(high.triangle_count()), Target::Triangles(1 << 40), Target::Ratio(1.5)] {
        let (out, report) = run(&high, target, &SimplifyOptions::default());
        assert_eq!(out, high, "{target:?}");
        assert!(report.passed_through && report.target_reached && report.weld.is_none());
        assert!(report.warnings[0].contains("passed through unchanged"), "{:?}", report.warnings);
        assert_eq!(report.error_object_units, 0.0);
    }
    // Below the input's size it simplifies, and says the tangents had to go.
    let (out, report) = run(&high, Target::Ratio(0.5), &SimplifyOptions::default());
    assert!(!report.passed_through && out.tangents.is_none());
    assert!(out.triangle_count() <= high.triangle_count() / 2);
    assert_eq!(report.dropped_attributes, vec!["TANGENT"]);
}

#[test]
fn lod_chain_levels_nest_and_accumulate_their_errors() {
    let high = BumpySphere::default().mesh(100_000);
    let targets = [Target::Ratio(0.25), Target::Ratio(0.05), Target::Triangles(500), Target::Triangles(800)];
    let levels = simplify_lod_chain(&high, &targets, &SimplifyOptions::default()).unwrap();
    let counts: Vec<usize> = levels.iter().map(|(m, _)| m.triangle_count()).collect();
    let asked = [high.triangle_count() / 4, high.triangle_count() / 20, 500];
    for (count, asked) in counts.iter().zip(asked) {
        assert!(*count <= asked && *count as f64 >= 0.9 * asked as f64, "{counts:?}");
    }
    let mut sum = 0.0;
    for (level, (mesh, report)) in levels.iter().enumerate() {
        assert_eq!(report.target, targets[level]);
        sum += report.error_object_units;
        assert!((report.accumulated_error_object_units - sum).abs() < 1e-6);
        assert!(mesh.topology().is_closed_manifold(), "level {level}");
    }
    // Only the chain's input had normals of its own to replace.
    let replaced = |level: usize| levels[level].1.warnings.iter().any(|w| w.contains("normals replaced"));
    assert!(replaced(0) && !replaced(1) && !replaced(2));
    // The last level asks for more than the previous level has: it passes through.
    assert!(levels[3].1.passed_through && counts[3] == counts[2]);
    assert!(levels[2].1.accumulated_error_rel > levels[1].1.accumulated_error_rel);

    // Error bounds hold for the accumulated error.
    let bounds = [
        Target::MaxError { value: 0.002, absolute: false },
        Target::MaxError { value: 0.01, absolute: false },
    ];
    let levels = simplify_lod_chain(&high, &bounds, &SimplifyOptions::default()).unwrap();
    let extent = levels[0].1.meshopt_extent_object_units;
    assert!(levels[0].1.accumulated_error_object_units <= 0.002 * extent);
    assert!(levels[1].1.accumulated_error_object_units <= 0.01 * extent);
    assert!(levels[1].0.triangle_count() < levels[0].0.triangle_count());
}

#[test]
fn prune_removes_a_small_separate_piece() {
    let mut mesh = BumpySphere::default().mesh(50_000);
    let pebble = BumpySphere { radius: 0.02, ..BumpySphere::default() }.mesh(2_000);
    let offset = mesh.vertex_count() as u32;
    mesh.positions.extend(pebble.positions.iter().map(|&p| p * 0.3 + Vec3::new(3.0, 0.0, 0.0)));
    mesh.normals.as_mut().unwrap().extend(pebble.normals.as_ref().unwrap());
    mesh.indices.extend(pebble.indices.iter().map(|&i| i + offset));
    let (kept, _) = run(&mesh, Target::Triangles(300), &SimplifyOptions::default());
    assert_eq!(kept.topology().connected_components, 2);
    let options = SimplifyOptions { prune: true, ..Default::default() };
    let (pruned, report) = run(&mesh, Target::Triangles(300), &options);
    assert_eq!(pruned.topology().connected_components, 1);
    assert_eq!(report.pruned_components, Some(1));
    assert!(pruned.positions.iter().all(|p| p.x < 2.0));
}

#[test]
fn carried_normals_stay_close_to_the_analytic_ones() {
    let sphere = BumpySphere::default();
    let high = sphere.mesh(50_000);
    let options = SimplifyOptions { normals: NormalMode::Carry, ..Default::default() };
    let (low, report) = run(&high, Target::Triangles(2000), &options);
    assert_eq!(report.normals, Some(NormalMode::Carry));
    assert_clean(&low);
    let mean_angle: f32 = low
        .positions
        .iter()
        .zip(low.normals.as_ref().unwrap())
        .map(|(&p, n)| n.angle_between(sphere.normal_at(p)).to_degrees())
        .sum::<f32>()
        / low.vertex_count() as f32;
    assert!(mean_angle < 8.0, "{mean_angle}");
}

/// Vertices on edges used by one triangle.
fn border_vertices(mesh: &Mesh) -> Vec<usize> {
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for t in mesh.triangles() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    let mut border = Vec::new();
    for (i, e) in edges.iter().enumerate() {
        let repeated = (i > 0 && edges[i - 1] == *e) || edges.get(i + 1) == Some(e);
        if !repeated {
            border.extend([e.0 as usize, e.1 as usize]);
        }
    }
    border.sort_unstable();
    border.dedup();
    border
}

/// How far chart B's u is shifted from chart A's.
const SEAM_SHIFT: f32 = 0.1;

/// The relief plane with a UV seam along x = 0: triangles with x > 0 use copies of their vertices
/// whose u is shifted by `SEAM_SHIFT`, so the seam vertices exist twice with different UVs.
fn plane_with_seam(triangles: usize) -> Mesh {
    let mut mesh = ReliefPlane::default().mesh(triangles);
    mesh.normals = None;
    let original = mesh.vertex_count();
    let mut copy_of = vec![u32::MAX; original];
    let uvs = mesh.uvs.as_mut().unwrap();
    for t in 0..mesh.indices.len() / 3 {
        let corners = [0, 1, 2].map(|k| mesh.indices[3 * t + k] as usize);
        let centroid_x: f32 = corners.iter().map(|&v| mesh.positions[v].x).sum::<f32>() / 3.0;
        if centroid_x <= 0.0 {
            continue;
        }
        for (k, v) in corners.into_iter().enumerate() {
            if copy_of[v] == u32::MAX {
                copy_of[v] = mesh.positions.len() as u32;
                mesh.positions.push(mesh.positions[v]);
                uvs.push(uvs[v] + Vec2::new(SEAM_SHIFT, 0.0));
            }
            mesh.indices[3 * t + k] = copy_of[v];
        }
    }
    mesh.remove_unreferenced_vertices();
    mesh
}

/// 0 for chart A (u = (x + 1) / 2), 1 for chart B (shifted by `SEAM_SHIFT`). meshoptimizer updates the
/// UVs of moved vertices, so the chart is the closer of the two.
fn chart_of(p: Vec3, uv: Vec2) -> u8 {
    let offset = uv.x - (p.x + 1.0) / 2.0;
    u8::from((offset - SEAM_SHIFT).abs() < offset.abs())
}

#[test]
fn tiny_and_degenerate_meshes_are_errors_not_panics_or_empty_meshes() {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    let tetrahedron = Mesh::new(p, vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
    // One collapse leaves two triangles on the same three vertices, back to back: a zero-volume pair
    // that the repair removes, leaving nothing; without the repair they are the result.
    let error = simplify(&tetrahedron, Target::Triangles(3), &SimplifyOptions::default()).unwrap_err();
    assert!(matches!(error, SimplifyError::NothingLeft(_)), "{error}");
    let unrepaired = SimplifyExtras { repair: false, ..Default::default() };
    let (out, report) =
        simplify_with(&tetrahedron, Target::Triangles(3), &SimplifyOptions::default(), &unrepaired).unwrap();
    assert_eq!(out.triangle_count(), 2, "{report:?}");
    // meshoptimizer collapses a closed piece below 4 triangles to nothing.
    let error = simplify(&tetrahedron, Target::Triangles(1), &SimplifyOptions::default()).unwrap_err();
    assert!(
        matches!(error, SimplifyError::NothingLeft(_)) && error.to_string().contains("1 triangles"),
        "{error}"
    );
    let line = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::X * 3.0], vec![0, 1, 2, 1, 2, 3]);
    let error = simplify(&line, Target::Triangles(1), &SimplifyOptions::default()).unwrap_err();
    assert!(matches!(error, SimplifyError::NothingLeft(_)), "{error}");
}

#[test]
fn fitting_passes_bring_the_result_closer_to_the_input() {
    let sphere = BumpySphere::default();
    let high = sphere.mesh(50_000);
    let fitted = SimplifyExtras { fit_passes: 3, ..Default::default() };
    let (plain, _) = run(&high, Target::Triangles(300), &SimplifyOptions::default());
    let (low, report) =
        simplify_with(&high, Target::Triangles(300), &SimplifyOptions::default(), &fitted).unwrap();
    assert!(report.fit_rms_after_rel < 0.8 * report.fit_rms_before_rel, "{report:?}");
    assert_eq!(low.triangle_count(), plain.triangle_count());
    assert!(low.topology().is_closed_manifold());
    assert_clean(&low);
    // Measured independently: a sample of the input's vertices to their nearest point of the result,
    // by brute force.
    let rms = |m: &Mesh| {
        let samples: Vec<Vec3> = high.positions.iter().step_by(13).copied().collect();
        let d: f64 = samples
            .iter()
            .map(|&p| {
                (0..m.triangle_count())
                    .map(|t| distance_to_triangle(p, m.triangle_positions(t)))
                    .fold(f64::MAX, f64::min)
                    .powi(2)
            })
            .sum();
        (d / samples.len() as f64).sqrt()
    };
    assert!(rms(&low) < 0.8 * rms(&plain), "{} vs {}", rms(&low), rms(&plain));
}

/// Closest points handed in (here an index that counts its queries) fit exactly as the index the passes
/// build themselves, and are used; an index of another mesh is not.
#[test]
fn a_given_surface_is_searched_by_the_fitting_passes_with_the_same_result() {
    use lodbake_mesh::{ClosestPoint, ClosestPoints, SearchScratch, SurfaceIndex};
    use std::sync::atomic::{AtomicUsize, Ordering};
    struct Counted(SurfaceIndex, AtomicUsize);
    impl ClosestPoints for Counted {
        fn mesh_triangle_count(&self) -> usize {
            ClosestPoints::mesh_triangle_count(&self.0)
        }
        fn closest_point(
            &self,
            p: Vec3,
            max_distance_squared: f32,
            scratch: &mut SearchScratch,
        ) -> ClosestPoint {
            self.1.fetch_add(1, Ordering::Relaxed);
            self.0.closest_point(p, max_distance_squared, scratch)
        }
    }
    let high = BumpySphere::default().mesh(20_000);
    let other = BumpySphere::default().mesh(5_000);
    let (target, options) = (Target::Triangles(300), SimplifyOptions::default());
    let fitted = SimplifyExtras { fit_passes: 3, ..Default::default() };
    let (own, own_report) = simplify_with(&high, target, &options, &fitted).unwrap();
    assert!(own_report.fit_rms_after_rel < own_report.fit_rms_before_rel, "{own_report:?}");
    let given = Counted(SurfaceIndex::new((&high).into()).unwrap(), AtomicUsize::new(0));
    let (low, report) = simplify_with_surface(&high, &given, target, &options, &fitted).unwrap();
    assert_eq!(low, own);
    assert_eq!(report.fit_rms_after_rel, own_report.fit_rms_after_rel);
    // 16 samples a result triangle (at least 4,000), matched once a pass and once after the last.
    assert!(given.1.load(Ordering::Relaxed) >= 4 * 4_000, "{} queries", given.1.load(Ordering::Relaxed));
    let elsewhere = Counted(SurfaceIndex::new((&other).into()).unwrap(), AtomicUsize::new(0));
    assert_eq!(simplify_with_surface(&high, &elsewhere, target, &options, &fitted).unwrap().0, own);
    assert_eq!(elsewhere.1.load(Ordering::Relaxed), 0);
}

/// Distance from `p` to triangle abc: to its plane when the projection falls inside, else to the
/// nearest edge.
fn distance_to_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> f64 {
    let to_segment = |a: Vec3, b: Vec3| {
        let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        (p - (a + (b - a) * t)).length()
    };
    let n = (b - a).cross(c - a);
    let inside = [(a, b), (b, c), (c, a)].iter().all(|&(u, v)| (v - u).cross(p - u).dot(n) >= 0.0);
    let d = if inside {
        (p - a).dot(n).abs() / n.length()
    } else {
        to_segment(a, b).min(to_segment(b, c)).min(to_segment(c, a))
    };
    d as f64
}

/// `simplify_traced` names the input vertex of every output vertex, through the weld, the parallel
/// partitions and the final compaction: with the input positions kept, each output vertex is its
/// source's position and UV, bit for bit.
#[test]
fn traced_sources_name_the_input_vertex_of_every_output_vertex() {
    let high = ReliefPlane::default().mesh(20_000);
    let options = SimplifyOptions { keep_input_positions: true, ..Default::default() };
    for partitions in [1, 4] {
        let extras = SimplifyExtras { partitions, ..Default::default() };
        let traced = simplify_traced(&high, None, Target::Triangles(400), &options, &extras).unwrap();
        let low = &traced.mesh;
        assert_eq!(traced.sources.len(), low.vertex_count());
        for (v, &s) in traced.sources.iter().enumerate() {
            let (uv, source_uv) = (low.uvs.as_ref().unwrap()[v], high.uvs.as_ref().unwrap()[s as usize]);
            assert_eq!(
                vertex_bits(low.positions[v], uv),
                vertex_bits(high.positions[s as usize], source_uv),
                "{partitions} partitions: vertex {v}"
            );
        }
    }
}

/// Seam keys keep apart two vertices that the mesh alone would weld: a colour seam survives as a UV
/// seam does.
#[test]
fn seam_keys_keep_a_seam_the_mesh_does_not_show() {
    let mut high = ReliefPlane::default().mesh(2_000);
    (high.uvs, high.normals) = (None, None);
    // Every vertex gets a copy of key 1 that the triangles right of x = 0 use: along x = 0, two vertices
    // of different keys share each position.
    let n = high.vertex_count() as u32;
    high.positions.extend_from_within(..);
    let mut keys = vec![0u32; n as usize];
    keys.extend(std::iter::repeat_n(1, n as usize));
    let positions = high.positions.clone();
    for t in high.indices.chunks_exact_mut(3) {
        let centroid = (positions[t[0] as usize] + positions[t[1] as usize] + positions[t[2] as usize]) / 3.0;
        if centroid.x > 0.0 {
            t.iter_mut().for_each(|i| *i += n);
        }
    }
    let extras = SimplifyExtras::default();
    let options = SimplifyOptions::default();
    let plain = simplify_traced(&high, None, Target::Triangles(200), &options, &extras).unwrap();
    let keyed = simplify_traced(&high, Some(&keys), Target::Triangles(200), &options, &extras).unwrap();
    let welded = plain.report.weld.as_ref().unwrap().vertices_after;
    let kept_apart = keyed.report.weld.as_ref().unwrap().vertices_after;
    assert!(kept_apart > welded, "{kept_apart} vs {welded}");
    // Both sides of the seam are still there, each output vertex from its own side.
    let sides: std::collections::BTreeSet<u32> = keyed.sources.iter().map(|&s| keys[s as usize]).collect();
    assert_eq!(sides.len(), 2);
    let short = simplify_traced(&high, Some(&keys[1..]), Target::Triangles(200), &options, &extras);
    assert!(short.unwrap_err().to_string().contains("seam keys"));
}

/// The cube [-1, 1]^3 with each face an `n` by `n` grid of quads (faces not welded to each other).
fn tessellated_cube(n: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for side in [-1.0f32, 1.0] {
            let base = positions.len() as u32;
            for j in 0..=n {
                for i in 0..=n {
                    let (u, v) = (2.0 * i as f32 / n as f32 - 1.0, 2.0 * j as f32 / n as f32 - 1.0);
                    let mut p = [0.0; 3];
                    p[axis] = side;
                    p[(axis + 1) % 3] = u;
                    p[(axis + 2) % 3] = v * side;
                    positions.push(Vec3::from(p));
                }
            }
            let at = |i: u32, j: u32| base + j * (n + 1) + i;
            for j in 0..n {
                for i in 0..n {
                    indices.extend([
                        at(i, j),
                        at(i + 1, j),
                        at(i + 1, j + 1),
                        at(i, j),
                        at(i + 1, j + 1),
                        at(i, j + 1),
                    ]);
                }
            }
        }
    }
    Mesh::new(positions, indices)
}

#[test]
fn adaptive_regularization_keeps_sharp_creases_and_regularizes_smooth_surfaces() {
    let options = |regularize| SimplifyOptions { regularize, ..Default::default() };
    let cube = tessellated_cube(24);
    let sphere = BumpySphere::default().mesh(50_000);
    for (name, mesh, target, expected) in
        [("cube", &cube, 60, Regularization::Off), ("sphere", &sphere, 500, Regularization::Light)]
    {
        let error =
            |regularize| run(mesh, Target::Triangles(target), &options(regularize)).1.error_object_units;
        let (low, report) = run(mesh, Target::Triangles(target), &options(Regularization::Adaptive));
        assert_eq!(report.regularization, Some(expected), "{name}");
        let (off, light) = (error(Regularization::Off), error(Regularization::Light));
        assert_eq!(
            report.error_object_units,
            if expected == Regularization::Off { off } else { light },
            "{name}"
        );
        assert_eq!(
            expected == Regularization::Off,
            light > ADAPTIVE_MAX_ERROR_RATIO * off,
            "{name}: {light} vs {off}"
        );
        assert!(low.triangle_count() <= target, "{name}: {}", low.triangle_count());
    }
    // Off keeps the cube's faces flat: every vertex stays on the surface of the cube.
    let (low, _) = run(&cube, Target::Triangles(60), &options(Regularization::Adaptive));
    for p in &low.positions {
        assert!((p.abs().max_element() - 1.0).abs() < 1e-4, "{p}");
    }
}
