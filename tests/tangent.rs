//! End-to-end tests of `lodbake tangents`: the built binary on files, its report, its errors.

use lodbake_procedural::{BumpySphere, ReliefPlane};
use std::path::{Path, PathBuf};

use crate::common::{lodbake, lodbake_threads, path, scratch};

/// The 800-triangle relief plane (UVs, normals) written as PLY.
fn relief_plane_file(dir: &Path) -> PathBuf {
    let input = dir.join("plane.ply");
    lodbake_io::save(&input, &ReliefPlane::default().mesh(800)).unwrap();
    input
}

#[test]
fn mikktspace_tangents_are_written_to_glb_with_a_json_report() {
    let dir = scratch("glb");
    let input = relief_plane_file(&dir);
    let output = dir.join("out.glb");
    let run = lodbake(&["tangents", path(&input), "-o", path(&output), "--json"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let t = &report["tangents"];
    assert_eq!(t["mode"], "mikktspace");
    assert_eq!((t["triangles"].as_u64(), t["vertices_split"].as_u64()), (Some(800), Some(0)));
    assert_eq!(t["fallback_frame_vertices"], 0);
    assert!(t["seconds"].as_f64().unwrap() >= 0.0);

    let mesh = lodbake_io::load(&output).unwrap().mesh;
    let (tangents, normals) = (mesh.tangents.unwrap(), mesh.normals.unwrap());
    assert_eq!(tangents.len(), mesh.positions.len());
    for (t, n) in tangents.iter().zip(&normals) {
        // u = (x + 1) / 2, N up, right-handed: T along +x, w = +1 (glTF's convention).
        assert!(t.w == 1.0 && t.x > 0.8 && t.truncate().dot(*n).abs() < 1e-5, "{t}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn per_vertex_output_is_byte_identical_on_one_and_two_threads() {
    let dir = scratch("threads");
    let input = relief_plane_file(&dir);
    let outputs = ["1", "2"].map(|threads| {
        let output = dir.join(format!("out-{threads}.ply"));
        let run = lodbake_threads(
            &["tangents", path(&input), "-o", path(&output), "--mode", "per-vertex"],
            threads,
        );
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        assert!(String::from_utf8_lossy(&run.stderr).contains("per-vertex tangents, 800 triangles"));
        std::fs::read(&output).unwrap()
    });
    assert_eq!(outputs[0], outputs[1]);
    let mesh = lodbake_io::load(&dir.join("out-1.ply")).unwrap().mesh;
    assert!(mesh.tangents.unwrap().iter().all(|t| t.w == 1.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_mesh_without_uvs_is_refused_naming_the_file() {
    let dir = scratch("no-uvs");
    let input = dir.join("sphere.ply");
    lodbake_io::save(&input, &BumpySphere::default().mesh(500)).unwrap();
    let output = dir.join("out.glb");
    let run = lodbake(&["tangents", path(&input), "-o", path(&output)]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("sphere.ply") && stderr.contains("no UVs"), "{stderr}");
    assert!(!output.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn obj_output_is_refused_before_any_work() {
    let dir = scratch("obj");
    let input = relief_plane_file(&dir);
    let output = dir.join("out.obj");
    let run = lodbake(&["tangents", path(&input), "-o", path(&output)]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("out.obj") && stderr.contains("cannot store tangents"), "{stderr}");
    assert!(!output.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
