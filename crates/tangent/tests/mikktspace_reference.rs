//! MikkTSpace mode against bare bevy_mikktspace, corner by corner: the tangent and handedness every
//! triangle corner ends up with must be bevy_mikktspace's (fed the same positions, normals and
//! (u, 1 - v)), bit for bit, and vertices must be split exactly where those differ.

mod common;

use common::{
    assert_frames_orthonormal, asset_mesh, bend, bevy_mikktspace_corners, plane,
    plane_with_degenerate_triangles,
};
use glam::{Vec2, Vec4};
use lodbake_mesh::{Mesh, NormalWeighting};
use lodbake_tangent::{TangentMode, TangentReport, fallback_tangent, generate_tangents};
use std::collections::HashSet;

/// Runs MikkTSpace mode on `input` (which has normals) and checks it against the oracle. Returns the
/// report and how many corners bevy_mikktspace left without a tangent.
fn assert_equals_bevy_mikktspace(name: &str, input: &Mesh) -> (TangentReport, usize) {
    let expected = bevy_mikktspace_corners(input);
    let mut out = input.clone();
    let report = generate_tangents(&mut out, TangentMode::MikkTSpace).unwrap();
    assert_frames_orthonormal(name, &out);
    let tangents = out.tangents.as_ref().unwrap();
    let normals = input.normals.as_ref().unwrap();
    let mut distinct = HashSet::new();
    let mut missing = 0;
    for (c, (&old, &new)) in input.indices.iter().zip(&out.indices).enumerate() {
        let (old, new) = (old as usize, new as usize);
        assert_eq!(out.positions[new], input.positions[old], "{name}: corner {c} moved");
        assert_eq!(out.uvs.as_ref().unwrap()[new], input.uvs.as_ref().unwrap()[old], "{name}: corner {c}");
        assert_eq!(out.normals.as_ref().unwrap()[new], normals[old], "{name}: corner {c}");
        let want = expected[c].unwrap_or_else(|| {
            missing += 1;
            fallback_tangent(normals[old])
        });
        // Exact equality (-0.0 == 0.0): nothing is recomputed, only moved.
        assert_eq!(tangents[new], want, "{name}: corner {c} (vertex {old})");
        distinct.insert((old, (want + Vec4::ZERO).to_array().map(f32::to_bits)));
    }
    // Split exactly where frames differ: one output vertex per distinct (input vertex, tangent).
    let unreferenced = input.vertex_count() - distinct.iter().map(|&(v, _)| v).collect::<HashSet<_>>().len();
    assert_eq!(out.vertex_count(), distinct.len() + unreferenced, "{name}");
    assert_eq!(report.vertices_split, out.vertex_count() - input.vertex_count(), "{name}");
    eprintln!(
        "{name}: {} triangles, {} -> {} vertices, {} corners without a MikkTSpace tangent, {report:?}",
        input.triangle_count(),
        input.vertex_count(),
        out.vertex_count(),
        missing
    );
    (report, missing)
}

#[test]
fn bumpy_sphere_after_simplification_and_atlas() {
    let high = lodbake_procedural::BumpySphere::default().mesh(20_000);
    let target = lodbake_simplify::Target::Triangles(500);
    let (low, _) = lodbake_simplify::simplify(&high, target, &Default::default()).unwrap();
    let (atlas, _) = lodbake_uv::build_atlas(&low, &Default::default()).unwrap();
    assert!(atlas.normals.is_some() && atlas.triangle_count() <= 500);
    let (report, missing) = assert_equals_bevy_mikktspace("bumpy sphere 500 + atlas", &atlas);
    // The atlas never mirrors (lodbake-uv's contract), and welds nothing MikkTSpace needs to split.
    assert_eq!((report.mirrored_triangles, report.zero_uv_area_triangles, missing), (0, 0, 0));
}

#[test]
fn mirrored_uvs() {
    // A mirror seam on shared vertices (u = |x|) on a bent plane, so frames vary.
    let mesh = bend(plane(12, |x, y| Vec2::new(x.abs(), 0.5 - 0.5 * y)));
    let (report, missing) = assert_equals_bevy_mikktspace("mirror seam", &mesh);
    assert_eq!((report.mirrored_triangles, report.vertices_split, missing), (144, 13, 0));
}

#[test]
fn degenerate_uv_triangles() {
    let mesh = bend(plane_with_degenerate_triangles());
    let (report, missing) = assert_equals_bevy_mikktspace("degenerate UVs", &mesh);
    assert_eq!((report.zero_uv_area_triangles, report.zero_position_area_triangles), (3, 1));
    // The separate zero-UV-area triangle's three corners have no tangent to borrow.
    assert!(missing >= 3, "{missing}");
    assert_eq!(report.fallback_frame_vertices, missing);
}

#[test]
fn relief_plane() {
    let mesh = lodbake_procedural::ReliefPlane::default().mesh(2_000);
    let (report, missing) = assert_equals_bevy_mikktspace("relief plane", &mesh);
    assert_eq!((report.vertices_split, missing), (0, 0));
}

#[test]
fn spot_with_its_own_uv_seams() {
    let path = asset_mesh("spot.obj");
    let mut mesh = lodbake_io::load(&path).unwrap().mesh;
    assert!(mesh.uvs.is_some(), "spot.obj has UVs");
    mesh.compute_normals(NormalWeighting::Angle);
    assert_equals_bevy_mikktspace("spot.obj", &mesh);
}
