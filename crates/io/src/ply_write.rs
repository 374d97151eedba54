//! PLY writing: binary little-endian, float32 positions/normals/tangents, float64 texture coordinates
//! (so that the `v = 1 - v` flip to PLY's bottom-left origin is exact both ways), faces as
//! `list uchar uint vertex_indices`.

use lodbake_mesh::Mesh;
use std::io::Write;

/// The header for `mesh`'s attributes; tangents use lodbake's own `tx ty tz tw` properties.
fn header(mesh: &Mesh) -> String {
    let mut h = String::from("ply\nformat binary_little_endian 1.0\ncomment written by lodbake\n");
    h += &format!("element vertex {}\n", mesh.vertex_count());
    let mut properties = |ty: &str, names: &[&str]| {
        for name in names {
            h += &format!("property {ty} {name}\n");
        }
    };
    properties("float", &["x", "y", "z"]);
    if mesh.normals.is_some() {
        properties("float", &["nx", "ny", "nz"]);
    }
    if mesh.uvs.is_some() {
        properties("double", &["s", "t"]);
    }
    if mesh.tangents.is_some() {
        properties("float", &["tx", "ty", "tz", "tw"]);
    }
    h += &format!(
        "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.triangle_count()
    );
    h
}

/// Writes `mesh` as binary little-endian PLY to `w`.
pub(crate) fn write(w: &mut impl Write, mesh: &Mesh) -> std::io::Result<()> {
    w.write_all(header(mesh).as_bytes())?;
    // One vertex at a time into a small buffer: one write call per vertex, not per value.
    let mut vertex: Vec<u8> = Vec::with_capacity(64);
    for v in 0..mesh.vertex_count() {
        vertex.clear();
        push_f32s(&mut vertex, &mesh.positions[v].to_array());
        if let Some(n) = &mesh.normals {
            push_f32s(&mut vertex, &n[v].to_array());
        }
        if let Some(uv) = &mesh.uvs {
            vertex.extend_from_slice(&(uv[v].x as f64).to_le_bytes());
            vertex.extend_from_slice(&(1.0 - uv[v].y as f64).to_le_bytes());
        }
        if let Some(t) = &mesh.tangents {
            push_f32s(&mut vertex, &t[v].to_array());
        }
        w.write_all(&vertex)?;
    }
    let mut face = [3u8; 13];
    for t in mesh.triangles() {
        for (k, i) in t.iter().enumerate() {
            face[1 + 4 * k..5 + 4 * k].copy_from_slice(&i.to_le_bytes());
        }
        w.write_all(&face)?;
    }
    Ok(())
}

fn push_f32s(out: &mut Vec<u8>, values: &[f32]) {
    for x in values {
        out.extend_from_slice(&x.to_le_bytes());
    }
}
