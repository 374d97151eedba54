//! Both modes on meshes whose frames are known exactly: rotated and mirrored UVs, a mirror seam on
//! shared vertices, degenerate triangles, missing attributes, thread-count independence.

mod common;

use common::{assert_frames_orthonormal, bend, plane, plane_with_degenerate_triangles};
use glam::{Vec2, Vec3, Vec4};
use lodbake_mesh::Mesh;
use lodbake_tangent::{TangentError, TangentMode, fallback_tangent, generate_tangents};

const MODES: [TangentMode; 2] = [TangentMode::PerVertex, TangentMode::MikkTSpace];

/// UVs rotated by `angle` (radians) and scaled differently along the two rotated axes: +u runs along
/// (cos, sin) in the plane and the top of the image (decreasing v) along (-sin, cos).
fn rotated_uv(angle: f32) -> impl Fn(f32, f32) -> Vec2 {
    let (s, c) = angle.sin_cos();
    move |x, y| {
        let along = c * x + s * y;
        let across = -s * x + c * y;
        Vec2::new(0.5 + 0.4 * along, 0.5 - 0.2 * across)
    }
}

#[test]
fn rotated_uvs_give_t_along_u_and_b_towards_decreasing_v() {
    for angle_deg in [0.0f32, 30.0, 135.0, 250.0] {
        let (s, c) = angle_deg.to_radians().sin_cos();
        let u_direction = Vec3::new(c, s, 0.0);
        let top_direction = Vec3::new(-s, c, 0.0);
        for mode in MODES {
            let mut mesh = plane(4, rotated_uv(angle_deg.to_radians()));
            let report = generate_tangents(&mut mesh, mode).unwrap();
            let name = format!("{mode:?} at {angle_deg} deg");
            assert_eq!(
                (report.vertices_split, report.mirrored_triangles, report.fallback_frame_vertices),
                (0, 0, 0)
            );
            assert_frames_orthonormal(&name, &mesh);
            let uvs = mesh.uvs.as_ref().unwrap();
            for (v, &t) in mesh.tangents.as_ref().unwrap().iter().enumerate() {
                assert!((t.truncate() - u_direction).length() < 1e-5, "{name}: vertex {v}: T = {t}");
                assert_eq!(t.w, 1.0, "{name}: vertex {v}");
                let b = t.w * Vec3::Z.cross(t.truncate());
                assert!((b - top_direction).length() < 1e-5, "{name}: vertex {v}: B = {b}");
            }
            // B points where v decreases: a step along B from the centre lowers v.
            let centre = mesh.positions.iter().position(|p| p.length() < 1e-6).unwrap();
            let uv_of = rotated_uv(angle_deg.to_radians());
            let step = mesh.positions[centre] + top_direction * 0.1;
            assert!(uv_of(step.x, step.y).y < uvs[centre].y, "{name}");
        }
    }
}

#[test]
fn mirrored_uvs_give_w_minus_one() {
    for mode in MODES {
        // u decreases along +x: mirrored; the image top is still +y.
        let mut mesh = plane(4, |x, y| Vec2::new(0.5 - 0.5 * x, 0.5 - 0.5 * y));
        let report = generate_tangents(&mut mesh, mode).unwrap();
        assert_eq!(report.mirrored_triangles, 32, "{mode:?}");
        assert_eq!(report.vertices_split, 0, "{mode:?}");
        assert_frames_orthonormal(&format!("{mode:?} mirrored"), &mesh);
        for &t in mesh.tangents.as_ref().unwrap() {
            assert!((t - Vec4::new(-1.0, 0.0, 0.0, -1.0)).length() < 1e-5, "{mode:?}: {t}");
            // B = w N x T = -(Z x -X) = +Y: towards the top of the image.
            assert!((t.w * Vec3::Z.cross(t.truncate()) - Vec3::Y).length() < 1e-5);
        }
    }
}

#[test]
fn a_mirror_seam_on_shared_vertices_is_split_not_averaged() {
    // A symmetric model's UVs: u = |x|, so the left half is mirrored and the column x = 0 is shared.
    for mode in MODES {
        let n = 6;
        let mut mesh = plane(n, |x, y| Vec2::new(x.abs(), 0.5 - 0.5 * y));
        let before = mesh.clone();
        let report = generate_tangents(&mut mesh, mode).unwrap();
        assert_eq!(report.mirrored_triangles, (n * n) as usize, "{mode:?}");
        assert_eq!(report.vertices_split, (n + 1) as usize, "{mode:?}: one copy per seam vertex");
        assert_eq!(report.vertices_after, before.vertex_count() + n as usize + 1);
        assert_frames_orthonormal(&format!("{mode:?} mirror seam"), &mesh);
        let tangents = mesh.tangents.as_ref().unwrap();
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = before.triangle_positions(t);
            assert_eq!(mesh.triangle_positions(t), [a, b, c], "split vertices keep their positions");
            let left = (a.x + b.x + c.x) < 0.0;
            let expected = if left { Vec4::new(-1.0, 0.0, 0.0, -1.0) } else { Vec4::new(1.0, 0.0, 0.0, 1.0) };
            for v in mesh.triangle(t) {
                let got = tangents[v as usize];
                assert!((got - expected).length() < 1e-5, "{mode:?}: triangle {t}: {got} != {expected}");
            }
        }
    }
}

#[test]
fn degenerate_triangles_get_fallback_frames_and_are_counted() {
    for mode in MODES {
        let mut mesh = plane_with_degenerate_triangles();
        let report = generate_tangents(&mut mesh, mode).unwrap();
        assert_eq!(report.zero_uv_area_triangles, 3, "{mode:?}");
        assert_eq!(report.zero_position_area_triangles, 1, "{mode:?}");
        assert_frames_orthonormal(&format!("{mode:?} degenerate"), &mesh);
        let tangents = mesh.tangents.as_ref().unwrap();
        // The corners of the two separate triangles have no usable neighbour. MikkTSpace still solves
        // the collinear triangle (its UVs have area) and keeps a tangent at one of its corners: that
        // mode is bevy_mikktspace's result wherever it gives one (see tests/mikktspace_reference.rs).
        let fallback_vertices = match mode {
            TangentMode::PerVertex => 25..31,
            TangentMode::MikkTSpace => 25..28,
        };
        assert!(report.fallback_frame_vertices >= fallback_vertices.len(), "{mode:?}: {report:?}");
        if mode == TangentMode::PerVertex {
            assert_eq!(report.fallback_frame_vertices, 6);
        }
        for v in fallback_vertices {
            assert_eq!(tangents[v], fallback_tangent(Vec3::Z), "{mode:?}: vertex {v}");
        }
        // Vertices of the collapsed UV triangles take their good neighbours' frames: along +x.
        for v in [6, 7] {
            assert!(tangents[v].truncate().dot(Vec3::X) > 0.7, "{mode:?}: vertex {v}: {}", tangents[v]);
        }
    }
}

#[test]
fn missing_uvs_are_an_error_and_missing_normals_are_computed() {
    let mut mesh = plane(2, Vec2::new);
    mesh.uvs = None;
    let err = generate_tangents(&mut mesh, TangentMode::MikkTSpace).unwrap_err();
    assert!(matches!(err, TangentError::MissingUvs));
    assert!(err.to_string().contains("no UVs"), "{err}");
    assert!(mesh.tangents.is_none() && mesh.normals.is_some(), "the mesh is left as it was");

    let mut mesh = plane(2, |x, y| Vec2::new(0.5 + 0.5 * x, 0.5 - 0.5 * y));
    mesh.normals = None;
    let report = generate_tangents(&mut mesh, TangentMode::PerVertex).unwrap();
    assert!(report.normals_computed && report.normal_fallback_vertices == 0);
    assert!(mesh.normals.as_ref().unwrap().iter().all(|&n| (n - Vec3::Z).length() < 1e-6));
    assert_frames_orthonormal("computed normals", &mesh);

    let mut bad = plane(2, Vec2::new);
    bad.indices[4] = 99;
    let err = generate_tangents(&mut bad, TangentMode::PerVertex).unwrap_err();
    assert_eq!(err.to_string(), "triangle 1 uses vertex 99, but there are only 9 vertices");
    let mut nan = plane(2, Vec2::new);
    nan.uvs.as_mut().unwrap()[3].y = f32::NAN;
    let err = generate_tangents(&mut nan, TangentMode::MikkTSpace).unwrap_err();
    assert!(err.to_string().starts_with("TEXCOORD_0 of vertex 3 is not finite"), "{err}");
    assert!(nan.tangents.is_none());
}

#[test]
fn spot_per_vertex_frames_are_orthonormal_and_split_at_mirrored_uvs() {
    let path = common::asset_mesh("spot.obj");
    let mut mesh = lodbake_io::load(&path).unwrap().mesh;
    let vertices = mesh.vertex_count();
    let report = generate_tangents(&mut mesh, TangentMode::PerVertex).unwrap();
    assert!(report.normals_computed, "spot.obj has no normals");
    assert_frames_orthonormal("spot.obj per-vertex", &mesh);
    assert_eq!(report.vertices_after, vertices + report.vertices_split);
    // Some of spot's UV triangles are mirrored; where they share vertices with regular ones, the
    // vertices are split, and every corner's w is its triangle's handedness.
    assert!(report.mirrored_triangles > 0 && report.vertices_split > 0, "{report:?}");
    let (uvs, tangents) = (mesh.uvs.as_ref().unwrap(), mesh.tangents.as_ref().unwrap());
    let mut mirrored = 0;
    for tri in mesh.triangles() {
        let [a, b, c] = tri.map(|v| uvs[v as usize]);
        // Signed area in (u, 1 - v): negative when mirrored.
        let area = (b.x - a.x) * (a.y - c.y) - (a.y - b.y) * (c.x - a.x);
        let w = if area < 0.0 { -1.0 } else { 1.0 };
        mirrored += (area < 0.0) as usize;
        assert!(tri.iter().all(|&v| tangents[v as usize].w == w), "triangle {tri:?}");
    }
    assert_eq!(mirrored, report.mirrored_triangles);
    eprintln!("spot.obj per-vertex: {report:?}");
}

#[test]
fn relief_plane_frames_follow_u_and_agree_between_modes() {
    let input = lodbake_procedural::ReliefPlane::default().mesh(5_000);
    let mut per_vertex = input.clone();
    let mut mikk = input.clone();
    let report = generate_tangents(&mut per_vertex, TangentMode::PerVertex).unwrap();
    generate_tangents(&mut mikk, TangentMode::MikkTSpace).unwrap();
    assert_eq!((report.vertices_split, report.mirrored_triangles), (0, 0));
    assert_frames_orthonormal("relief plane per-vertex", &per_vertex);
    assert_frames_orthonormal("relief plane mikktspace", &mikk);
    let (a, b) = (per_vertex.tangents.unwrap(), mikk.tangents.unwrap());
    let plane = lodbake_procedural::ReliefPlane::default();
    let (mut worst_analytic_deg, mut worst_between_modes_deg) = (0.0f32, 0.0f32);
    for (v, p) in input.positions.iter().enumerate() {
        // u = (x + 1) / 2 on y = h(x, z): dp/du is along (1, dh/dx, 0), and the frame is right-handed
        // with N up (w = +1).
        let h = 1e-3;
        let slope = (plane.height_at(p.x + h, p.z) - plane.height_at(p.x - h, p.z)) / (2.0 * h);
        let analytic = Vec3::new(1.0, slope, 0.0);
        assert_eq!((a[v].w, b[v].w), (1.0, 1.0), "vertex {v}");
        worst_analytic_deg = worst_analytic_deg.max(a[v].truncate().angle_between(analytic).to_degrees());
        worst_between_modes_deg =
            worst_between_modes_deg.max(a[v].truncate().angle_between(b[v].truncate()).to_degrees());
    }
    assert!(worst_analytic_deg < 2.0, "per-vertex T is up to {worst_analytic_deg} deg from dp/du");
    // Same weighting (corner angle), projection before or after normalising: close, not equal.
    assert!(worst_between_modes_deg < 0.1, "modes differ by up to {worst_between_modes_deg} deg");
    eprintln!(
        "relief plane: T within {worst_analytic_deg} deg of dp/du, modes within {worst_between_modes_deg} deg"
    );
}

#[test]
fn per_vertex_mode_is_identical_on_one_and_two_threads() {
    let input = bend(plane(24, |x, y| Vec2::new(x.abs() * (1.0 + 0.3 * y), 0.5 - 0.5 * y + 0.1 * x * x)));
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut mesh = input.clone();
        pool.install(|| generate_tangents(&mut mesh, TangentMode::PerVertex).unwrap());
        mesh
    };
    let (one, two) = (run(1), run(2));
    let bits = |m: &Mesh| {
        m.tangents.as_ref().unwrap().iter().map(|t| t.to_array().map(f32::to_bits)).collect::<Vec<_>>()
    };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!((&one.indices, &one.positions), (&two.indices, &two.positions));
    assert_eq!(one.vertex_count(), input.vertex_count() + 25, "the mirror seam x = 0 is split");
}
