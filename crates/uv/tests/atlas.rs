//! The atlas on the meshes it is made for: low-poly simplifications of a closed bumpy sphere, an open
//! relief plane, a cube with 90° creases and real scans. Every test prints its figures and fails when
//! a goal of the issue is not met.

mod common;

use common::{bumpy_sphere_500, low_poly};
use lodbake_mesh::{Mesh, Vec3};
use lodbake_uv::{AtlasOptions, AtlasReport, build_atlas};
use std::path::PathBuf;

/// A test mesh of the repository (`tests/data/README.md`, `assets/README.md`); a missing one fails.
fn repo_mesh(folder: &str, name: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(folder).join(name);
    assert!(path.is_file(), "{} is missing", path.display());
    path
}

/// Checks what every atlas must satisfy, whatever the mesh: nothing mirrored, nothing overlapping,
/// the padding kept, the surface unchanged apart from seam vertices.
fn assert_valid_atlas(name: &str, input: &Mesh, out: &Mesh, report: &AtlasReport, options: &AtlasOptions) {
    let q = &report.quality;
    eprintln!(
        "{name}: {} triangles, {} -> {} vertices, {} charts, utilisation {:.3}, L2 stretch mean {:.4} max {:.3}, \
         flipped {}, overlapping chart pairs {} / texels {}, min gap {:.2} texels between charts, \
         {:.2} to the border, {:.1} ms",
        report.triangles,
        report.vertices_before,
        report.vertices_after,
        q.charts,
        q.utilisation,
        q.mean_l2_stretch,
        q.max_l2_stretch,
        q.flipped_triangles,
        q.overlapping_chart_pairs,
        q.overlapping_texels,
        q.min_chart_gap_texels.unwrap_or(f64::NAN),
        q.min_border_gap_texels,
        report.seconds * 1e3,
    );
    assert_eq!(q.flipped_triangles, 0, "{name}: flipped triangles");
    assert_eq!(q.degenerate_uv_triangles, 0, "{name}: triangles with no UV area");
    assert_eq!((q.overlapping_chart_pairs, q.overlapping_texels), (0, 0), "{name}: overlaps");
    // UVs are f32: a gap of exactly `padding` texels at 2048 may measure 1e-4 texel short.
    let padding = options.padding_texels as f64 - 1e-3;
    assert!(q.min_chart_gap_texels.is_none_or(|g| g >= padding), "{name}: chart gap {q:?}");
    assert!(q.min_border_gap_texels >= padding, "{name}: border gap {q:?}");
    assert_eq!(Some(q.charts), report.charts_reported_by_unwrapper, "{name}: a chart in several pieces");

    // Same triangles in the same order, each corner at its old position with its old normal.
    assert_eq!(out.triangle_count(), input.triangle_count());
    for t in 0..input.triangle_count() {
        assert_eq!(out.triangle_positions(t), input.triangle_positions(t), "{name}: triangle {t}");
        if let (Some(a), Some(b)) = (&input.normals, &out.normals) {
            let (ta, tb) = (input.triangle(t), out.triangle(t));
            assert!((0..3).all(|k| a[ta[k] as usize] == b[tb[k] as usize]), "{name}: normals of {t}");
        }
    }
    // The documented orientation, checked on the geometry rather than on signed areas: dp/du and
    // dp/d(-v) (image up) span the front side, so MikkTSpace-style frames get w = +1.
    let uvs = out.uvs.as_ref().unwrap();
    for (t, tri) in out.triangles().enumerate() {
        let [p0, p1, p2] = out.triangle_positions(t);
        let [a, b, c] = tri.map(|i| uvs[i as usize]);
        let (e1, e2, d1, d2) = (p1 - p0, p2 - p0, b - a, c - a);
        let det = d1.perp_dot(d2);
        let dp_du = (e1 * d2.y - e2 * d1.y) / det;
        let dp_dv = (e2 * d1.x - e1 * d2.x) / det;
        assert!(dp_du.cross(-dp_dv).dot(e1.cross(e2)) > 0.0, "{name}: triangle {t} mirrored");
    }
    assert!(uvs.iter().all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
}

#[test]
fn bumpy_sphere_500_meets_the_atlas_goals() {
    let input = bumpy_sphere_500();
    assert!((450..=550).contains(&input.triangle_count()), "{}", input.triangle_count());
    let options = AtlasOptions::default();
    let (out, report) = build_atlas(&input, &options).unwrap();
    assert_valid_atlas("bumpy sphere 500", &input, &out, &report, &options);
    let q = &report.quality;
    // The goals.
    assert!(q.utilisation >= 0.6, "utilisation {} < 0.6", q.utilisation);
    assert!(q.mean_l2_stretch < 1.2, "mean L2 stretch {} >= 1.2", q.mean_l2_stretch);
    assert!(!report.passed_through && !report.tangents_dropped);
    // A closed surface needs seams: more vertices than before, and more than one chart.
    assert!(report.vertices_after > report.vertices_before && q.charts > 1);
}

#[test]
fn atlas_is_identical_on_one_and_two_threads() {
    let input = bumpy_sphere_500();
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| build_atlas(&input, &AtlasOptions::default()).unwrap())
    };
    let ((one, mut report_one), (two, mut report_two)) = (run(1), run(2));
    let bits = |m: &Mesh| {
        m.uvs.as_ref().unwrap().iter().flat_map(|uv| uv.to_array().map(f32::to_bits)).collect::<Vec<_>>()
    };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!((&one.indices, &one.positions), (&two.indices, &two.positions));
    (report_one.seconds, report_two.seconds) = (0.0, 0.0);
    assert_eq!(report_one, report_two);
}

#[test]
fn relief_plane_with_an_open_border() {
    let mut input = low_poly(&lodbake_procedural::ReliefPlane::default().mesh(20_000), 800);
    assert!(input.topology().boundary_edges > 0);
    input.uvs = None;
    let options = AtlasOptions { resolution: 1024, padding_texels: 4, ..Default::default() };
    let (out, report) = build_atlas(&input, &options).unwrap();
    assert_valid_atlas("relief plane 800", &input, &out, &report, &options);
    // A height field with gentle slopes, all within 70° of +Y: one or two charts (uvunwrap may split a
    // chart whose boundary grows long), nearly isometric.
    assert!(report.quality.charts <= 2, "{:?}", report.quality);
    assert!(report.quality.mean_l2_stretch < 1.05, "{:?}", report.quality);
    assert!(report.quality.utilisation >= 0.6, "{:?}", report.quality);
}

#[test]
fn cube_is_cut_at_its_creases_into_six_unstretched_charts() {
    let input = lodbake_procedural::unit_cube();
    let options = AtlasOptions { resolution: 512, padding_texels: 8, ..Default::default() };
    let (out, report) = build_atlas(&input, &options).unwrap();
    assert_valid_atlas("cube", &input, &out, &report, &options);
    // Each corner belongs to three faces, each face is its own chart: 8 corners become 24 vertices.
    assert_eq!((report.quality.charts, out.vertex_count()), (6, 24));
    assert!((report.quality.max_l2_stretch - 1.0).abs() < 1e-4, "{:?}", report.quality);
}

#[test]
fn twenty_thousand_triangles_unwrap_too() {
    let input = lodbake_procedural::BumpySphere::default().mesh(20_000);
    let options = AtlasOptions::default();
    let (out, report) = build_atlas(&input, &options).unwrap();
    assert_valid_atlas("bumpy sphere 20k", &input, &out, &report, &options);
    assert!(report.quality.mean_l2_stretch < 1.2, "{:?}", report.quality);
}

#[test]
fn real_meshes_simplified_to_low_poly() {
    for (folder, file, triangles) in [
        ("tests/data", "square-torus.ply", 1000),
        ("assets", "spot.obj", 800),
        ("tests/data", "nefertiti-10k.ply", 2000),
    ] {
        let path = repo_mesh(folder, file);
        let mut input = low_poly(&lodbake_io::load(&path).unwrap().mesh, triangles);
        input.uvs = None;
        let options = AtlasOptions::default();
        let (out, report) = build_atlas(&input, &options).unwrap();
        assert_valid_atlas(file, &input, &out, &report, &options);
        assert!(report.quality.mean_l2_stretch < 1.2, "{file}: {:?}", report.quality);
        assert!(report.quality.utilisation >= 0.5, "{file}: {:?}", report.quality);
    }
}

#[test]
fn vertices_are_split_only_on_seams() {
    // Two triangles folded to 149° between their normals: each is 75° from the mean, over the 70° limit,
    // so they make two charts and the shared edge's two vertices are split.
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(0.5, 1.0, 0.0), Vec3::new(0.5, 1.0, 0.6)];
    let input = Mesh::new(p, vec![0, 1, 2, 1, 0, 3]);
    let (out, report) = build_atlas(&input, &AtlasOptions { resolution: 256, ..Default::default() }).unwrap();
    assert_eq!((report.quality.charts, out.vertex_count()), (2, 6));
    // Flat enough (30°) and it stays one chart with its 4 vertices.
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(0.5, 1.0, 0.0), Vec3::new(0.5, -0.87, 0.5)];
    let input = Mesh::new(p, vec![0, 1, 2, 1, 0, 3]);
    let (out, report) = build_atlas(&input, &AtlasOptions { resolution: 256, ..Default::default() }).unwrap();
    assert_eq!((report.quality.charts, out.vertex_count()), (1, 4));
}
