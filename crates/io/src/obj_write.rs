//! OBJ writing: `v`, `vt` (flipped to OBJ's bottom-left origin), `vn` and `f i/i/i` lines, numbers in
//! Rust's shortest round-trip formatting so that reading the file back gives the same bits.

use lodbake_mesh::Mesh;
use std::io::Write;

/// The attributes of `mesh` an OBJ cannot hold.
pub(crate) fn dropped_attributes(mesh: &Mesh) -> Vec<String> {
    if mesh.tangents.is_some() { vec!["TANGENT".to_string()] } else { Vec::new() }
}

/// Writes `mesh` as OBJ text to `w`.
pub(crate) fn write(w: &mut impl Write, mesh: &Mesh) -> std::io::Result<()> {
    writeln!(
        w,
        "# written by lodbake: {} vertices, {} triangles",
        mesh.vertex_count(),
        mesh.triangle_count()
    )?;
    for p in &mesh.positions {
        writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
    }
    if let Some(uvs) = &mesh.uvs {
        for uv in uvs {
            // The flip is done in f64, printed with f64's shortest round trip: the reader's flip in
            // f64 then gives back this exact f32.
            writeln!(w, "vt {} {}", uv.x, 1.0 - uv.y as f64)?;
        }
    }
    if let Some(normals) = &mesh.normals {
        for n in normals {
            writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
        }
    }
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| i + 1);
        match (mesh.uvs.is_some(), mesh.normals.is_some()) {
            (true, true) => writeln!(w, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}")?,
            (true, false) => writeln!(w, "f {a}/{a} {b}/{b} {c}/{c}")?,
            (false, true) => writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?,
            (false, false) => writeln!(w, "f {a} {b} {c}")?,
        }
    }
    Ok(())
}
