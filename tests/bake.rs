//! End-to-end tests of `lodbake bake`: the built binary on files, its outputs, report and errors.

use lodbake_mesh::{Mesh, Vec2, Vec3, Vec4};
use lodbake_procedural::ReliefPlane;
use std::path::{Path, PathBuf};

use crate::common::{lodbake, lodbake_threads, path, scratch};

/// The relief plane (20k triangles) as PLY, and a 2-triangle quad over the same square at y = 0 with
/// UVs u = (x + 1) / 2, v = (z + 1) / 2, normal +Y and tangent +X, w = +1 (B = -Z, decreasing v), as GLB.
pub(crate) fn relief_files(dir: &Path) -> (PathBuf, PathBuf) {
    let high = dir.join("high.ply");
    lodbake_io::save(&high, &ReliefPlane::default().mesh(20_000)).unwrap();
    let positions = vec![
        Vec3::new(-1.0, 0.0, -1.0),
        Vec3::new(1.0, 0.0, -1.0),
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 1.0),
    ];
    let mut quad = Mesh::new(positions, vec![0, 2, 1, 1, 2, 3]);
    quad.uvs = Some(quad.positions.iter().map(|p| Vec2::new(p.x + 1.0, p.z + 1.0) * 0.5).collect());
    quad.normals = Some(vec![Vec3::Y; 4]);
    quad.tangents = Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]);
    let low = dir.join("low.glb");
    lodbake_io::save(&low, &quad).unwrap();
    (high, low)
}

#[test]
fn bake_writes_a_glb_with_its_maps_and_a_json_report() {
    let dir = scratch("glb");
    let (high, low) = relief_files(&dir);
    let output = dir.join("out.glb");
    let args =
        ["bake", "--high", path(&high), "--low", path(&low), "-o", path(&output), "--size", "64", "--json"];
    let run = lodbake(&args);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let b = &report["bake"];
    assert_eq!((b["size"].as_u64(), b["texels_covered"].as_u64()), (Some(64), Some(64 * 64)));
    assert_eq!(b["samples"].as_u64(), Some(4 * 64 * 64));
    assert_eq!(b["misses"], 0);
    assert_eq!(b["distances_measured"], true);
    assert_eq!(report["glb_normal_texture"], true);

    let asset = lodbake_io::load_asset(&output).unwrap();
    assert!(asset.mesh.tangents.is_some() && asset.mesh.triangle_count() == 2);
    let normal = asset.normal_map.expect("normalTexture");
    assert_eq!((normal.width(), normal.height()), (64, 64));
    let height = asset.height_map.expect("height map");
    assert!(matches!(height, image::DynamicImage::ImageLuma16(_)));
    let (lo, hi) =
        (asset.extras["height_min"].as_f64().unwrap(), asset.extras["height_max"].as_f64().unwrap());
    assert!((lo - b["height_min"].as_f64().unwrap()).abs() < 1e-6 && hi > lo);

    // The ridges reach about +-0.09: the baked height range spans most of that.
    assert!(lo < -0.05 && hi > 0.05, "{lo} .. {hi}");
    let png = image::open(dir.join("out_normal.png")).unwrap();
    assert_eq!(png.as_bytes(), normal.as_bytes());
    assert!(dir.join("out_height.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn directx_png_flips_green_and_the_glb_keeps_gltf_green() {
    let dir = scratch("directx");
    let (high, low) = relief_files(&dir);
    let output = dir.join("dx.glb");
    let args = [
        "bake",
        "--high",
        path(&high),
        "--low",
        path(&low),
        "-o",
        path(&output),
        "--size",
        "32",
        "--maps",
        "normal",
        "--green",
        "-y",
        "--bits",
        "16",
    ];
    let run = lodbake(&args);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let directx = image::open(dir.join("dx_normal.png")).unwrap().into_rgb16();
    let gltf = lodbake_io::load_asset(&output).unwrap().normal_map.unwrap().into_rgb16();
    for (d, g) in directx.pixels().zip(gltf.pixels()) {
        assert_eq!((d[0], d[1], d[2]), (g[0], u16::MAX - g[1], g[2]));
    }
    assert!(!dir.join("dx_height.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn output_is_byte_identical_on_one_and_two_threads() {
    let dir = scratch("threads");
    let (high, low) = relief_files(&dir);
    let bytes = |threads: &str| {
        let output = dir.join(format!("t{threads}.glb"));
        let args = ["bake", "--high", path(&high), "--low", path(&low), "-o", path(&output), "--size", "48"];
        assert!(lodbake_threads(&args, threads).status.success());
        std::fs::read(output).unwrap()
    };
    assert_eq!(bytes("1"), bytes("2"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_fails_with_one_line_naming_the_file_and_writes_nothing() {
    let dir = scratch("bad");
    let (high, low) = relief_files(&dir);
    let output = dir.join("out.glb");
    let mut no_tangents = lodbake_io::load(&low).unwrap().mesh;
    no_tangents.tangents = None;
    let bare = dir.join("bare.ply");
    lodbake_io::save(&bare, &no_tangents).unwrap();
    let missing = dir.join("missing.obj");
    for (args, expected) in [
        (
            vec!["--high", path(&high), "--low", path(&bare)],
            format!("{}: bake: low mesh has no tangents", bare.display()),
        ),
        (vec!["--high", path(&missing), "--low", path(&low)], format!("{}:", missing.display())),
        (
            vec!["--high", path(&high), "--low", path(&low), "--samples", "0"],
            "--samples = 0 is outside".to_string(),
        ),
        (
            vec!["--high", path(&high), "--low", path(&low), "--size", "0"],
            "--size = 0 is outside".to_string(),
        ),
    ] {
        let mut full = vec!["bake", "-o", path(&output)];
        full.extend(args);
        let run = lodbake(&full);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(&expected) && stderr.trim().lines().count() == 1, "{stderr}");
        assert!(!output.exists() && !dir.join("out_normal.png").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
