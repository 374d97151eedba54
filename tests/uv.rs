//! End-to-end tests of `lodbake uv`: the built binary on generated meshes, its JSON report, the file it
//! writes, its preview, and its errors.

use crate::common::{json, lodbake, scratch};
use std::path::Path;

fn write_mesh(path: &Path, mesh: &lodbake_mesh::Mesh) {
    lodbake_io::save(path, mesh).unwrap();
}

#[test]
fn sphere_gets_a_valid_atlas_a_report_and_a_preview() {
    let dir = scratch("sphere");
    let (input, output, preview) = (dir.join("in.glb"), dir.join("out.glb"), dir.join("atlas.png"));
    let sphere = lodbake_procedural::BumpySphere::default().mesh(500);
    write_mesh(&input, &sphere);
    let p = |p: &Path| p.to_str().unwrap().to_string();
    let report = json(&lodbake(&[
        "uv",
        &p(&input),
        "-o",
        &p(&output),
        "--resolution",
        "1024",
        "--padding",
        "4",
        "--preview",
        &p(&preview),
        "--json",
    ]));
    let atlas = &report["atlas"];
    let q = &atlas["quality"];
    assert_eq!(atlas["passed_through"], false);
    assert_eq!((q["flipped_triangles"].as_u64(), q["overlapping_chart_pairs"].as_u64()), (Some(0), Some(0)));
    assert!(q["utilisation"].as_f64().unwrap() >= 0.6, "{q}");
    assert!(q["mean_l2_stretch"].as_f64().unwrap() < 1.2, "{q}");
    assert!(q["min_border_gap_texels"].as_f64().unwrap() >= 4.0 - 1e-3, "{q}");

    let written = lodbake_io::load(&output).unwrap().mesh;
    assert_eq!(written.triangle_count(), sphere.triangle_count());
    assert_eq!(written.vertex_count() as u64, atlas["vertices_after"].as_u64().unwrap());
    assert!(written.vertex_count() > sphere.vertex_count(), "seam vertices are split");
    assert!(written.uvs.is_some() && written.normals.is_some());
    let image = image::open(&preview).unwrap();
    assert_eq!((image.width(), image.height()), (1024, 1024));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn existing_uvs_pass_through_unless_forced() {
    let dir = scratch("pass");
    let (input, output) = (dir.join("plane.glb"), dir.join("out.glb"));
    let plane = lodbake_procedural::ReliefPlane::default().mesh(200);
    write_mesh(&input, &plane);
    let p = |p: &Path| p.to_str().unwrap().to_string();
    let report = json(&lodbake(&["uv", &p(&input), "-o", &p(&output), "--json"]));
    assert_eq!(report["atlas"]["passed_through"], true);
    assert_eq!(lodbake_io::load(&output).unwrap().mesh.uvs, plane.uvs);

    let report = json(&lodbake(&["uv", &p(&input), "-o", &p(&output), "--force", "--json"]));
    assert_eq!(
        (report["atlas"]["passed_through"].as_bool(), report["atlas"]["replaced_existing_uvs"].as_bool()),
        (Some(false), Some(true))
    );
    assert_ne!(lodbake_io::load(&output).unwrap().mesh.uvs, plane.uvs);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_fails_with_one_line_and_writes_nothing() {
    let dir = scratch("bad");
    let (input, output) = (dir.join("in.glb"), dir.join("out.glb"));
    write_mesh(&input, &lodbake_procedural::BumpySphere::default().mesh(100));
    let p = |p: &Path| p.to_str().unwrap().to_string();
    // Options are checked before the input is read: the message names the option.
    for (args, expected) in [
        (vec!["--padding", "600"], "--padding = 600 must be less than --resolution / 4 = 512"),
        (vec!["--resolution", "0"], "--resolution = 0 is outside [16, 16384]"),
    ] {
        let out = lodbake(&[&["uv", &p(&input), "-o", &p(&output)], args.as_slice()].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(!output.exists());
    }
    let missing = dir.join("missing.obj");
    let out = lodbake(&["uv", &p(&missing), "-o", &p(&output)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.obj"));
    assert!(!output.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn output_is_byte_identical_on_one_and_two_threads() {
    let dir = scratch("threads");
    let input = dir.join("in.glb");
    write_mesh(&input, &lodbake_procedural::BumpySphere::default().mesh(2000));
    let outputs: Vec<Vec<u8>> = ["1", "2"]
        .iter()
        .map(|threads| {
            let output = dir.join(format!("out-{threads}.glb"));
            let status = crate::common::command()
                .args(["uv", input.to_str().unwrap(), "-o", output.to_str().unwrap(), "--quiet"])
                .env("RAYON_NUM_THREADS", threads)
                .status()
                .unwrap();
            assert!(status.success());
            std::fs::read(&output).unwrap()
        })
        .collect();
    assert!(outputs[0] == outputs[1], "outputs differ between 1 and 2 threads");
    std::fs::remove_dir_all(&dir).unwrap();
}
