//! End-to-end tests of `lodbake render` and `lodbake figure` on small generated .glb files. Without a GPU
//! adapter they skip with a message, except in CI (`CI` set), where lavapipe is installed and they must run.

use crate::common::{lodbake, scratch};
use lodbake_io::{GlbMaterial, GlbMesh, SceneLayout, save_glb_scene};
use lodbake_mesh::{Mesh, Vec2, Vec3};
use std::path::Path;
use std::process::Output;

/// Whether `out` failed for want of an adapter, which skips the test outside CI.
fn no_adapter(out: &Output) -> bool {
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(1) && stderr.contains("no GPU adapter") {
        assert!(std::env::var_os("CI").is_none(), "CI must render: {stderr}");
        eprintln!("skipping: {stderr}");
        return true;
    }
    false
}

/// The cube [-1, 1]^3, four vertices per face, with UVs (u along the face's first axis, v down its second)
/// and tangents (T = first axis, w = +1 since cross(N, T) is the second axis, the image's top).
fn cube() -> Mesh {
    let mut m = Mesh::default();
    let (mut normals, mut uvs, mut tangents) = (Vec::new(), Vec::new(), Vec::new());
    for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
        let a = if n.x.abs() > 0.5 { Vec3::Y } else { Vec3::X };
        let b = n.cross(a);
        let a = b.cross(n);
        let base = m.positions.len() as u32;
        for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.positions.push(n + sa * a + sb * b);
            normals.push(n);
            uvs.push(Vec2::new((1.0 + sa) / 2.0, (1.0 - sb) / 2.0));
            tangents.push(a.extend(1.0));
        }
        m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m.normals = Some(normals);
    m.uvs = Some(uvs);
    m.tangents = Some(tangents);
    m
}

/// A .glb of the cube with a flat tangent-space normal map in its material.
fn cube_with_normal_map(path: &Path) {
    let map = image::RgbImage::from_pixel(4, 4, image::Rgb([128, 128, 255]));
    let mut png = std::io::Cursor::new(Vec::new());
    map.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let mesh = cube();
    let material = GlbMaterial { name: "baked", normal_png: Some(png.get_ref()), ..Default::default() };
    save_glb_scene(
        path,
        &[GlbMesh { name: "low", mesh: &mesh, material: Some(material) }],
        SceneLayout::OneScene,
    )
    .unwrap();
}

fn png(path: &Path) -> image::RgbaImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8()
}

#[test]
fn renders_views_with_a_transparent_background() {
    let dir = scratch("views");
    let input = dir.join("cube.glb");
    cube_with_normal_map(&input);
    let output = dir.join("cube.png");
    let out = lodbake(&[
        "--json",
        "render",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--size",
        "64",
        "--views",
        "2",
    ]);
    if no_adapter(&out) {
        return;
    }
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["triangles"], 12);
    assert_eq!(report["shading"], "normal-map", "a file with a normal map renders with it by default");
    assert_eq!(report["views"].as_array().unwrap().len(), 2);
    assert_eq!(report["views"][1]["azimuth_deg"], 210.0);
    for k in 0..2 {
        let image = png(&dir.join(format!("cube_view{k}.png")));
        assert_eq!(image.dimensions(), (64, 64));
        assert_eq!(image.get_pixel(0, 0)[3], 0, "corner is background");
        assert_eq!(image.get_pixel(32, 32)[3], 255, "centre is the cube");
    }
    assert!(!output.exists(), "with --views, only the numbered files are written");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_map_is_a_bad_input_naming_the_file() {
    let dir = scratch("missing");
    let input = dir.join("plain.glb");
    lodbake_io::save(&input, &cube()).unwrap();
    let output = dir.join("out.png");
    let out =
        lodbake(&["render", input.to_str().unwrap(), "-o", output.to_str().unwrap(), "--shading", "bump"]);
    if no_adapter(&out) {
        return;
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("plain.glb") && stderr.contains("height map"), "{stderr}");
    assert!(!output.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figure_has_three_captioned_panels() {
    let dir = scratch("figure");
    let (original, low) = (dir.join("original.glb"), dir.join("low.glb"));
    lodbake_io::save(&original, &cube()).unwrap();
    cube_with_normal_map(&low);
    let output = dir.join("figure.png");
    let out = lodbake(&[
        "figure",
        original.to_str().unwrap(),
        low.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--size",
        "320",
    ]);
    if no_adapter(&out) {
        return;
    }
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let figure = png(&output);
    // Captions of up to 39 glyphs fit 320 pixels at scale 1: a 12-pixel strip.
    assert_eq!(figure.dimensions(), (3 * 320, 320 + 12));
    // Each panel's centre shows the cube on the white background; each caption strip has black text.
    for k in 0..3 {
        let centre = figure.get_pixel(k * 320 + 160, 12 + 160);
        assert!(centre[0] < 250, "panel {k} centre is shaded, not background: {centre:?}");
        let caption = (k * 320..(k + 1) * 320).any(|x| (0..12).any(|y| figure.get_pixel(x, y)[0] == 0));
        assert!(caption, "panel {k} has a caption");
    }
    // The same geometry with a flat normal map: panels 2 and 3 agree.
    let differs = (0..320).flat_map(|x| (12..332).map(move |y| (x, y))).filter(|&(x, y)| {
        let (a, b) = (figure.get_pixel(320 + x, y), figure.get_pixel(640 + x, y));
        (0..3).any(|c| (a[c] as i32 - b[c] as i32).abs() > 2)
    });
    assert_eq!(differs.count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}
