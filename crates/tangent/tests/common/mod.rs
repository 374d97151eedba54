//! Test meshes, checks and the bare bevy_mikktspace oracle shared by the integration tests and the
//! benchmark.
// Each test binary uses only some of these helpers.
#![allow(dead_code)]

use glam::{Vec2, Vec3, Vec4};
use lodbake_mesh::Mesh;
use lodbake_tangent::frame_from_vertex;

/// An n x n grid of squares (two triangles each, counter-clockwise seen from +Z) over [-1, 1]^2 in the
/// z = 0 plane, normals +Z, UVs from `uv_of(x, y)`.
pub fn plane(n: u32, uv_of: impl Fn(f32, f32) -> Vec2) -> Mesh {
    let side = n + 1;
    let mut mesh = Mesh::default();
    for j in 0..side {
        for i in 0..side {
            let (x, y) = (2.0 * i as f32 / n as f32 - 1.0, 2.0 * j as f32 / n as f32 - 1.0);
            mesh.positions.push(Vec3::new(x, y, 0.0));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let v = |di: u32, dj: u32| (j + dj) * side + i + di;
            mesh.indices.extend_from_slice(&[v(0, 0), v(1, 0), v(1, 1), v(0, 0), v(1, 1), v(0, 1)]);
        }
    }
    mesh.normals = Some(vec![Vec3::Z; mesh.positions.len()]);
    mesh.uvs = Some(mesh.positions.iter().map(|p| uv_of(p.x, p.y)).collect());
    mesh
}

/// A 4 x 4 plane with two zero-UV-area triangles inside (one UV moved onto its neighbour's), plus two
/// separate triangles: one whose UVs coincide and one whose corners are collinear.
pub fn plane_with_degenerate_triangles() -> Mesh {
    let mut mesh = plane(4, |x, y| Vec2::new(0.5 + 0.5 * x, 0.5 - 0.5 * y));
    // Vertex 6 (x = -0.5, y = -0.5) takes the UV of vertex 7: the two triangles with edge 6-7 collapse.
    let uvs = mesh.uvs.as_mut().unwrap();
    uvs[6] = uvs[7];
    let base = mesh.positions.len() as u32;
    mesh.positions.extend([Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0)]);
    mesh.positions.extend([Vec3::new(4.0, 0.0, 0.0), Vec3::new(5.0, 0.0, 0.0), Vec3::new(6.0, 0.0, 0.0)]);
    mesh.uvs.as_mut().unwrap().extend([Vec2::splat(0.25); 3]);
    mesh.uvs.as_mut().unwrap().extend([Vec2::ZERO, Vec2::X, Vec2::Y]);
    mesh.normals.as_mut().unwrap().extend([Vec3::Z; 6]);
    mesh.indices.extend((base..base + 6).collect::<Vec<_>>());
    mesh
}

/// `mesh` (a [`plane`]) bent into z = 0.3 sin(2x) y with its exact normals, so that normals, hence
/// frames, vary from vertex to vertex.
pub fn bend(mut mesh: Mesh) -> Mesh {
    for (p, n) in mesh.positions.iter_mut().zip(mesh.normals.as_mut().unwrap()) {
        p.z = 0.3 * (2.0 * p.x).sin() * p.y;
        *n = Vec3::new(-0.6 * (2.0 * p.x).cos() * p.y, -0.3 * (2.0 * p.x).sin(), 1.0).normalize();
    }
    mesh
}

/// Every TANGENT is unit, orthogonal to its normal and has w = +1 or -1, and the frame rebuilt from
/// it is orthonormal and changes basis both ways without loss (within 1e-5).
pub fn assert_frames_orthonormal(name: &str, mesh: &Mesh) {
    let normals = mesh.normals.as_ref().expect("normals");
    let tangents = mesh.tangents.as_ref().expect("tangents");
    assert_eq!(tangents.len(), mesh.positions.len(), "{name}");
    let probes = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.36, -0.48, 0.8)];
    for (v, (&n, &t)) in normals.iter().zip(tangents).enumerate() {
        let t3 = t.truncate();
        assert!((t3.length() - 1.0).abs() < 1e-5, "{name}: vertex {v}: |T| = {}", t3.length());
        assert!(t3.dot(n).abs() < 1e-5, "{name}: vertex {v}: T.N = {}", t3.dot(n));
        assert!(t.w == 1.0 || t.w == -1.0, "{name}: vertex {v}: w = {}", t.w);
        let f = frame_from_vertex(n, t);
        let (tb, tn, bn) = (f.t.dot(f.b), f.t.dot(f.n), f.b.dot(f.n));
        assert!(tb.abs().max(tn.abs()).max(bn.abs()) < 1e-5, "{name}: vertex {v}: {f:?}");
        assert!((f.b - t.w * n.cross(t3)).length() < 1e-5, "{name}: vertex {v}: B != w N x T");
        for p in probes {
            assert!((f.to_tangent_space(f.to_object_space(p)) - p).length() < 1e-5, "{name}: vertex {v}");
            assert!((f.to_object_space(f.to_tangent_space(p)) - p).length() < 1e-5, "{name}: vertex {v}");
        }
    }
}

/// The oracle: bevy_mikktspace's per-corner output on `mesh`, `None` where it gives no (or a zero)
/// tangent.
struct Reference<'a> {
    mesh: &'a Mesh,
    corners: Vec<Option<Vec4>>,
}

impl Reference<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.indices[3 * face + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Reference<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.triangle_count()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.vertex(face, vert)].to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals.as_ref().unwrap()[self.vertex(face, vert)].to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let uv = self.mesh.uvs.as_ref().unwrap()[self.vertex(face, vert)];
        [uv.x, 1.0 - uv.y]
    }
    fn set_tangent(&mut self, tangent: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        let t = tangent.map(|t| Vec4::from_array(t.tangent_encoded()));
        self.corners[3 * face + vert] = t.filter(|t| t.truncate() != glam::Vec3::ZERO);
    }
}

pub fn bevy_mikktspace_corners(mesh: &Mesh) -> Vec<Option<Vec4>> {
    let mut reference = Reference { mesh, corners: vec![None; mesh.indices.len()] };
    bevy_mikktspace::generate_tangents(&mut reference).unwrap();
    reference.corners
}

/// A sample mesh of the repository's `assets/` (see its README); a missing one fails the test.
pub fn asset_mesh(name: &str) -> std::path::PathBuf {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets").join(name);
    assert!(path.is_file(), "{} is missing", path.display());
    path
}
