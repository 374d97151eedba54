//! End-to-end tests of mesh I/O through the `lodbake` binary: bad inputs give a one-line error naming
//! the file and the problem (exit status 2, no panic), generated meshes round-trip through every format,
//! and a saved GLB with normal map, height map and tangents passes the Khronos glTF validator.

use crate::common::{gltf_sample, run, scratch, test_mesh, validate_gltf};
use lodbake_io::{GlbMaterial, GlbMesh, SceneLayout, load, load_asset, save, save_glb_scene};
use lodbake_mesh::{Mesh, Vec3, Vec4};
use std::path::{Path, PathBuf};

fn generate(shape: &str, triangles: u32, path: &Path) {
    let (code, _, stderr) =
        run(&["generate", shape, "--triangles", &triangles.to_string(), "-o", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
}

/// Bad inputs: (file name, bytes or None for "do not create", expected problem text).
fn bad_inputs(dir: &Path) -> Vec<(PathBuf, &'static str)> {
    let good_glb = dir.join("good.glb");
    let good_ply = dir.join("good.ply");
    generate("relief-plane", 200, &good_glb);
    generate("relief-plane", 200, &good_ply);
    let glb = std::fs::read(&good_glb).unwrap();
    let ply = std::fs::read(&good_ply).unwrap();
    let ply_text = String::from_utf8_lossy(&ply).into_owned();
    let header_end = ply_text.find("end_header\n").unwrap() + "end_header\n".len();
    let mut cases: Vec<(PathBuf, &'static str)> = Vec::new();
    let mut case = |name: &str, bytes: Option<Vec<u8>>, problem: &'static str| {
        let path = dir.join(name);
        if let Some(bytes) = bytes {
            std::fs::write(&path, bytes).unwrap();
        }
        cases.push((path, problem));
    };
    case("truncated.glb", Some(glb[..glb.len() / 2].to_vec()), "truncated GLB: header declares");
    let mut wrong_magic = glb.clone();
    wrong_magic[..4].copy_from_slice(b"GLTF");
    case("magic.glb", Some(wrong_magic), "not a GLB file: magic \"GLTF\"");
    let mut bad_json = glb.clone();
    bad_json[20] = b'[';
    case("json.glb", Some(bad_json), "invalid glTF JSON");
    case(
        "index.obj",
        Some(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n".to_vec()),
        "a face uses v 4 but the file has 3 `v` lines",
    );
    case(
        "nan.obj",
        Some(b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n".to_vec()),
        "POSITION of vertex 1 is not finite",
    );
    case("number.obj", Some(b"v 0 0 0\nv 1 0 O\n".to_vec()), "line 2: invalid number \"O\"");
    case(
        "degenerate.obj",
        Some(b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n".to_vec()),
        "all 1 triangles are degenerate",
    );
    let lying = ply_text.replacen("element face 200", "element face 2000000", 1);
    case("lying.ply", Some(lying.into_bytes()), "the header declares 2000000 face elements");
    case("cut.ply", Some(ply[..ply.len() - 5].to_vec()), "the data ends early (truncated file)");
    case("header.ply", Some(ply[..header_end - 12].to_vec()), "truncated header: no end_header line");
    let mut bad_index = ply.clone();
    // The first face's first index (after the count byte) set to 0xFFFFFFFF.
    let faces = bad_index.len() - 200 * 13;
    bad_index[faces + 1..faces + 5].copy_from_slice(&[0xFF; 4]);
    case("index.ply", Some(bad_index), "vertex index 4294967295 is out of range");
    case("empty.ply", Some(Vec::new()), "empty file");
    case("missing.glb", None, "cannot read: No such file or directory");
    std::fs::create_dir_all(dir.join("folder.obj")).unwrap();
    case("folder.obj", None, "is a directory, not a mesh file");
    case("mesh.stl", Some(b"solid x\nendsolid x\n".to_vec()), "unsupported extension .stl");
    case("text.glb", Some(b"hello, world".to_vec()), "not a GLB file");
    cases
}

#[test]
fn bad_inputs_give_one_line_errors_naming_the_file() {
    let dir = scratch("bad");
    let cases = bad_inputs(&dir);
    assert!(cases.len() >= 12);
    for (path, problem) in &cases {
        let (code, stdout, stderr) = run(&["info", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{}: exit {code}, stderr {stderr}", path.display());
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "not one line: {stderr}");
        let expected_start = format!("lodbake: error: {}: ", path.display());
        assert!(stderr.starts_with(&expected_start), "does not name the file: {stderr}");
        assert!(stderr.contains(problem), "{}: expected {problem:?} in {stderr}", path.display());
        assert!(stdout.is_empty(), "{stdout}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn generated_sphere_is_closed_manifold_and_info_reports_it() {
    let dir = scratch("info");
    let path = dir.join("sphere.ply");
    generate("bumpy-sphere", 3000, &path);
    let (code, stdout, stderr) = run(&["info", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // 12 n^2 triangles closest to 3000: n = 16.
    assert_eq!(report["triangles"], 3072);
    assert_eq!(report["format"], "ply-binary-little-endian");
    assert_eq!(report["attributes"], serde_json::json!(["POSITION", "NORMAL"]));
    assert_eq!(report["topology"]["boundary_edges"], 0);
    assert_eq!(report["topology"]["non_manifold_edges"], 0);
    assert_eq!(report["topology"]["connected_components"], 1);
    assert_eq!(report["problems"], serde_json::json!([]));
    // Euler: a closed genus-0 surface has V - E + F = 2.
    let (v, e, f) =
        (report["vertices"].as_i64().unwrap(), report["topology"]["edges"].as_i64().unwrap(), 3072);
    assert_eq!(v - e + f, 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every float of the mesh as bits, so that equality is bit-exact.
fn bits(mesh: &Mesh) -> Vec<u32> {
    let mut out: Vec<u32> = mesh.positions.iter().flat_map(|p| p.to_array()).map(f32::to_bits).collect();
    out.extend(mesh.normals.iter().flatten().flat_map(|p| p.to_array()).map(f32::to_bits));
    out.extend(mesh.uvs.iter().flatten().flat_map(|p| p.to_array()).map(f32::to_bits));
    out.extend(mesh.tangents.iter().flatten().flat_map(|p| p.to_array()).map(f32::to_bits));
    out
}

#[test]
fn generated_meshes_round_trip_bit_exact_through_every_format() {
    let dir = scratch("round-trip");
    for (shape, source) in
        [("relief-plane", "plane.glb"), ("bumpy-sphere", "sphere.ply"), ("relief-plane", "plane.obj")]
    {
        let source = dir.join(source);
        generate(shape, 2000, &source);
        let original = load(&source).unwrap().mesh;
        for ext in ["glb", "ply", "obj"] {
            let copy = dir.join(format!("copy-{shape}.{ext}"));
            save(&copy, &original).unwrap();
            let back = load(&copy).unwrap().mesh;
            assert_eq!(back.indices, original.indices, "{shape} -> {ext}");
            assert_eq!(back.attribute_names(), original.attribute_names(), "{shape} -> {ext}");
            assert_eq!(bits(&back), bits(&original), "{shape} -> {ext}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn png(image: image::DynamicImage) -> Vec<u8> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    image.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
    bytes.into_inner()
}

/// A relief plane with unit tangents along +x projected off the normal, w = +1 (the plane's UVs grow
/// with x, and the bitangent points to -z, the top of the image: CONVENTIONS.md).
fn plane_with_tangents() -> Mesh {
    let mut mesh = lodbake_procedural::ReliefPlane::default().mesh(800);
    let normals = mesh.normals.as_ref().unwrap();
    let tangents =
        normals.iter().map(|n| (Vec3::X - *n * n.x).normalize().extend(1.0)).collect::<Vec<Vec4>>();
    mesh.tangents = Some(tangents);
    mesh
}

#[test]
fn saved_glb_with_textures_and_tangents_passes_the_gltf_validator() {
    let dir = scratch("validator");
    let lod0 = plane_with_tangents();
    let lod1 = lodbake_procedural::ReliefPlane::default().mesh(50);
    let normal = png(image::RgbImage::from_pixel(8, 8, image::Rgb([128, 128, 255])).into());
    let height =
        png(image::ImageBuffer::<image::Luma<u16>, _>::from_pixel(8, 8, image::Luma([30000])).into());
    let material = GlbMaterial {
        name: "baked",
        normal_png: Some(&normal),
        height_png: Some(&height),
        extras: serde_json::json!({ "height_min": -0.01, "height_max": 0.02 }),
        ..GlbMaterial::default()
    };
    let meshes = [
        GlbMesh { name: "LOD0", mesh: &lod0, material: Some(material.clone()) },
        GlbMesh { name: "LOD1", mesh: &lod1, material: Some(material) },
    ];
    let lods = dir.join("lods.glb");
    save_glb_scene(&lods, &meshes, SceneLayout::ScenePerMesh).unwrap();
    let plain = dir.join("sphere.glb");
    generate("bumpy-sphere", 500, &plain);

    // What the validator checks, the loader gives back.
    let asset = load_asset(&lods).unwrap();
    assert_eq!(bits(&asset.mesh), bits(&lod0));
    assert_eq!(asset.normal_map.unwrap().to_rgb8().get_pixel(3, 3).0, [128, 128, 255]);
    assert_eq!(asset.height_map.unwrap().to_luma16().get_pixel(7, 0).0, [30000]);
    assert_eq!(asset.extras["height_max"], serde_json::json!(0.02));

    if let Some(text) = validate_gltf(&[&lods, &plain]) {
        eprintln!("{text}");
        assert!(text.contains("lods.glb: 0 errors"), "{text}");
        assert!(text.contains("sphere.glb: 0 errors, 0 warnings"), "{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The test meshes kept in the repository load, and `info` sees what their READMEs say: closed after
/// welding positions.
/// `info` of a skinned, textured glTF: the scene reader carries its skin and material, so they are no
/// problem of the file; they are listed as what a one-mesh stage loses, once each.
#[test]
fn info_tells_what_one_mesh_loses_apart_from_the_files_problems() {
    let (code, stdout, stderr) = run(&["info", gltf_sample("Monster").to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["problems"], serde_json::json!([]), "{}", report["problems"]);
    let lost: Vec<&str> =
        report["lost_as_one_mesh"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    assert_eq!(lost.len(), 2, "{lost:?}");
    assert!(lost[0].starts_with("skins") && lost[1].starts_with("materials"), "{lost:?}");
    // The summary (on stderr, as for every command without --json).
    let (code, _, summary) = run(&["info", gltf_sample("Monster").to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(summary.contains("no problems found") && summary.contains("it loses: skins"), "{summary}");
}

/// A glTF mesh of a triangle and a line: `info` names the line primitive among its problems once (it
/// was counted by the mesh reader and named again by the scene reader).
#[test]
fn info_names_a_left_out_lines_primitive_once() {
    let dir = scratch("info-lines");
    let mut bin: Vec<u8> = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0, 0, 1].iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("mixed.bin"), &bin).unwrap();
    let gltf = serde_json::json!({
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "mixed.bin", "byteLength": 48}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
            {"buffer": 0, "byteOffset": 44, "byteLength": 4}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5123, "count": 2, "type": "SCALAR"}
        ],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0}, "indices": 1, "mode": 4},
            {"attributes": {"POSITION": 0}, "indices": 2, "mode": 1}
        ]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    });
    let path = dir.join("mixed.gltf");
    std::fs::write(&path, gltf.to_string()).unwrap();
    let (code, stdout, stderr) = run(&["info", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["triangles"], 1);
    let problems: Vec<&str> =
        report["problems"].as_array().unwrap().iter().map(|p| p.as_str().unwrap()).collect();
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].contains("primitives[1]") && problems[0].contains("Lines"), "{problems:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn test_meshes_load_with_their_documented_triangle_counts() {
    for (name, triangles) in [
        ("spot.obj", 5856),
        ("square-torus.ply", 7680),
        ("nefertiti-10k.ply", 9998),
        ("bumpy-sphere-20k.ply", 20172),
    ] {
        let (code, stdout, stderr) = run(&["info", test_mesh(name).to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{name}: {stderr}");
        let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(report["triangles"], triangles, "{name}");
        assert_eq!(report["topology_position_welded"]["boundary_edges"], 0, "{name} is closed");
    }
}
