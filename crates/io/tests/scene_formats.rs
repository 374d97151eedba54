//! Scenes from small hand-written files with exactly known contents: OBJ materials and vertex colours,
//! PLY vertex colours and triangle strips, bad glTF scenes (one line each), and MSFT_lod chains.

mod support;

use lodbake_io::{load, load_scene, save_scene};
use lodbake_scene::{AlphaMode, Mesh, Primitive, Scene, SceneMesh, Vec2, Vec3, Vec4};
use serde_json::json;
use std::path::Path;
use support::{temp_dir, validate_gltf};

fn png_2x2() -> Vec<u8> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    image::RgbImage::from_fn(2, 2, |x, y| image::Rgb([x as u8 * 255, y as u8 * 255, 7]))
        .write_to(&mut bytes, image::ImageFormat::Png)
        .unwrap();
    bytes.into_inner()
}

#[test]
fn obj_materials_become_primitives_with_colours_and_textures() {
    let dir = temp_dir("obj-mtl");
    let obj = "mtllib m.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 0.5 0.5 0.5\n\
               vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl red\nf 1/1 2/2 3/3\nusemtl textured\nf 1/1 3/3 4/4\n\
               usemtl red\nf 2/2 3/3 4/4\n";
    let mtl = "newmtl red\nKd 1 0 0\nd 0.5\nillum 2\nnewmtl textured\nKd 1 1 1\nmap_Kd tex.png\nmap_Bump -bm 2 tex.png\n";
    std::fs::write(dir.join("m.obj"), obj).unwrap();
    std::fs::write(dir.join("m.mtl"), mtl).unwrap();
    std::fs::write(dir.join("tex.png"), png_2x2()).unwrap();
    let scene = load_scene(&dir.join("m.obj")).unwrap();
    assert_eq!((scene.nodes.len(), scene.meshes.len(), scene.primitive_count()), (1, 1, 2));
    assert_eq!((scene.materials.len(), scene.textures.len(), scene.images.len()), (2, 1, 1));
    let red = &scene.materials[0];
    assert_eq!(red.name.as_deref(), Some("red"));
    assert_eq!(red.base_color_factor, Vec4::new(1.0, 0.0, 0.0, 0.5));
    assert_eq!(red.alpha_mode, AlphaMode::Blend);
    let textured = &scene.materials[1];
    assert_eq!(textured.base_color_texture.unwrap().texture, 0);
    assert_eq!(textured.normal_texture.unwrap().texture, 0);
    assert_eq!(textured.normal_scale, 2.0);
    assert_eq!(scene.images[0].pixels.as_ref().unwrap().to_rgb8().get_pixel(1, 1).0, [255, 255, 7]);
    assert!(
        scene.dropped.contains(&"MTL statement `illum` is not carried".to_string()),
        "{:?}",
        scene.dropped
    );

    // Faces 1 and 3 use `red`: vertices (v, vt) 1/1 2/2 3/3 4/4, numbered in that order.
    let p0 = &scene.meshes[0].primitives[0];
    assert_eq!(p0.material, Some(0));
    assert_eq!(p0.mesh.indices, vec![0, 1, 2, 1, 2, 3]);
    let rgb = |r, g, b| Vec4::new(r, g, b, 1.0);
    assert_eq!(
        p0.colors.as_ref().unwrap(),
        &vec![rgb(1.0, 0.0, 0.0), rgb(0.0, 1.0, 0.0), rgb(0.0, 0.0, 1.0), rgb(0.5, 0.5, 0.5)]
    );
    // vt 0 0 is the bottom-left: glTF's v = 1.
    assert_eq!(p0.mesh.uvs.as_ref().unwrap()[0], Vec2::new(0.0, 1.0));
    // Face 2 uses `textured`: vertices 1, 3, 4 only.
    let p1 = &scene.meshes[0].primitives[1];
    assert_eq!(p1.material, Some(1));
    assert_eq!(p1.mesh.positions, vec![Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]);
    assert_eq!(p1.mesh.indices, vec![0, 1, 2]);
    assert_eq!(
        p1.colors.as_ref().unwrap(),
        &vec![rgb(1.0, 0.0, 0.0), rgb(0.0, 0.0, 1.0), rgb(0.5, 0.5, 0.5)]
    );

    // The single-mesh reader still merges everything, and says what it left out.
    let merged = load(&dir.join("m.obj")).unwrap();
    assert_eq!(merged.mesh.triangle_count(), 3);
    assert!(
        merged.report.ignored.iter().any(|i| i.contains("vertex colours")),
        "{:?}",
        merged.report.ignored
    );

    // Written as glTF, it passes the validator and reads back the same.
    let glb = dir.join("m.glb");
    save_scene(&glb, &scene).unwrap();
    let back = load_scene(&glb).unwrap();
    assert_eq!(back.meshes, scene.meshes);
    assert_eq!(back.materials, scene.materials);
    assert!(back.images[0].encoded == scene.images[0].encoded);
    let text = validate_gltf(std::slice::from_ref(&glb));
    assert!(text.contains("m.glb: 0 errors"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ply_vertex_colours_in_uchar_and_float() {
    let dir = temp_dir("ply-colours");
    let ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                 property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n\
                 element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                 0 0 0 255 0 0 128\n1 0 0 0 255 0 255\n0 1 0 0 0 51 0\n3 0 1 2\n";
    std::fs::write(dir.join("a.ply"), ascii).unwrap();
    let scene = load_scene(&dir.join("a.ply")).unwrap();
    let colors = scene.meshes[0].primitives[0].colors.clone().unwrap();
    assert_eq!(
        colors,
        vec![
            Vec4::new(1.0, 0.0, 0.0, 128.0 / 255.0),
            Vec4::new(0.0, 1.0, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 0.2, 0.0)
        ]
    );

    let mut binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
        property float z\nproperty float red\nproperty float green\nproperty float blue\nproperty float s\nproperty float t\n\
        element face 1\nproperty list uchar uint vertex_indices\nend_header\n"
        .to_vec();
    for v in [
        [0f32, 0., 0., 0.25, 0.5, 0.75, 0.0, 0.0],
        [1., 0., 0., 1., 1., 1., 1.0, 0.0],
        [0., 1., 0., 0., 0., 0., 0.0, 0.25],
    ] {
        v.iter().for_each(|x| binary.extend_from_slice(&x.to_le_bytes()));
    }
    binary.push(3);
    [0u32, 1, 2].iter().for_each(|i| binary.extend_from_slice(&i.to_le_bytes()));
    std::fs::write(dir.join("b.ply"), &binary).unwrap();
    let scene = load_scene(&dir.join("b.ply")).unwrap();
    let p = &scene.meshes[0].primitives[0];
    assert_eq!(p.colors.as_ref().unwrap()[0], Vec4::new(0.25, 0.5, 0.75, 1.0));
    // s/t are texture coordinates, v flipped to glTF's top-left origin.
    assert_eq!(p.mesh.uvs.as_ref().unwrap()[2], Vec2::new(0.0, 0.75));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ply_triangle_strips_with_restarts() {
    let dir = temp_dir("ply-strips");
    // Two strips (0 1 2 3) and (1 4 3 5), separated by -1, over a 3 x 2 grid; the last strip has a
    // stitching repeat (5 5) that makes no triangle.
    let ply = "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n\
               element tristrips 1\nproperty list int int vertex_indices\nend_header\n\
               0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 0 0\n2 1 0\n10 0 1 2 3 -1 1 4 3 5 5\n";
    std::fs::write(dir.join("s.ply"), ply).unwrap();
    let loaded = load(&dir.join("s.ply")).unwrap();
    // Every other triangle of a strip has two corners swapped: all four face +z.
    assert_eq!(loaded.mesh.indices, vec![0, 1, 2, 1, 3, 2, 1, 4, 3, 4, 5, 3]);
    for t in 0..4 {
        let [a, b, c] = loaded.mesh.triangle_positions(t);
        assert!((b - a).cross(c - a).z > 0.0, "triangle {t} faces away");
    }
    let scene = load_scene(&dir.join("s.ply")).unwrap();
    assert_eq!(scene.triangle_count(), 4);
    let bad = ply.replace("3 5 5", "3 5 -2");
    std::fs::write(dir.join("bad.ply"), bad).unwrap();
    let e = load(&dir.join("bad.ply")).unwrap_err().to_string();
    assert!(e.ends_with("face 0 of 1: vertex index -2 is out of range (6 vertices)"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A `.gltf` with the given JSON members over the asset header; returns the load error.
fn load_error(dir: &Path, name: &str, members: serde_json::Value) -> String {
    let mut gltf = json!({ "asset": { "version": "2.0" } });
    for (k, v) in members.as_object().unwrap() {
        gltf[k] = v.clone();
    }
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_vec(&gltf).unwrap()).unwrap();
    let e = load_scene(&path).unwrap_err().to_string();
    assert!(!e.contains('\n'), "{e}");
    assert!(e.starts_with(&path.display().to_string()), "{e}");
    e
}

#[test]
fn bad_scenes_are_one_clear_line_each() {
    let dir = temp_dir("bad-scenes");
    let e = load_error(
        &dir,
        "cycle.gltf",
        json!({ "scenes": [{ "nodes": [0] }], "nodes": [{ "children": [1] }, { "children": [0] }] }),
    );
    assert!(e.ends_with(": node 0 is its own ancestor: the node hierarchy has a cycle"), "{e}");
    let e = load_error(
        &dir,
        "shared.gltf",
        json!({ "scenes": [{ "nodes": [0, 1] }], "nodes": [{ "children": [2] }, { "children": [2] }, {}] }),
    );
    assert!(e.ends_with(": node 2 is a child of both node 0 and node 1 (a node has one parent)"), "{e}");
    let e = load_error(
        &dir,
        "texture.gltf",
        json!({ "materials": [{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 5 } } }] }),
    );
    assert!(
        e.ends_with(
            ": invalid glTF: materials[0].pbrMetallicRoughness.baseColorTexture.index: Index out of bounds"
        ),
        "{e}"
    );
    let e = load_error(&dir, "joint.gltf", json!({ "nodes": [{}], "skins": [{ "joints": [0, 7] }] }));
    assert!(e.ends_with(": invalid glTF: skins[0].joints[1]: Index out of bounds"), "{e}");

    let mut jpeg = std::io::Cursor::new(Vec::new());
    image::RgbImage::from_fn(16, 16, |x, y| image::Rgb([x as u8 * 16, y as u8 * 16, 0]))
        .write_to(&mut jpeg, image::ImageFormat::Jpeg)
        .unwrap();
    let jpeg = jpeg.into_inner();
    let truncated = &jpeg[..jpeg.len() / 2];
    let uri = |bytes: &[u8]| format!("data:image/jpeg;base64,{}", base64::encode(bytes));
    let e = load_error(&dir, "jpeg.gltf", json!({ "images": [{ "uri": uri(truncated) }] }));
    assert!(e.contains(": images[0]: invalid JPEG: "), "{e}");
    // The whole JPEG decodes.
    let path = dir.join("whole.gltf");
    std::fs::write(
        &path,
        serde_json::to_vec(&json!({ "asset": { "version": "2.0" }, "images": [{ "uri": uri(&jpeg) }] }))
            .unwrap(),
    )
    .unwrap();
    let scene = load_scene(&path).unwrap();
    assert_eq!(scene.images[0].size(), Some((16, 16)));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn grid(n: u32) -> Mesh {
    let mut positions = Vec::new();
    for y in 0..=n {
        for x in 0..=n {
            positions.push(Vec3::new(x as f32, y as f32, 0.0));
        }
    }
    let mut indices = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let i = y * (n + 1) + x;
            indices.extend_from_slice(&[i, i + 1, i + n + 2, i, i + n + 2, i + n + 1]);
        }
    }
    let mut mesh = Mesh::new(positions, indices);
    mesh.normals = Some(vec![Vec3::Z; mesh.vertex_count()]);
    mesh
}

#[test]
fn lod_chains_are_written_as_msft_lod_and_read_back() {
    let dir = temp_dir("msft-lod");
    let mut scene = Scene::single_mesh("rock", vec![Primitive::new(grid(8))], Vec::new());
    let level = |n| SceneMesh {
        name: Some(format!("grid{n}")),
        primitives: vec![Primitive::new(grid(n))],
        ..SceneMesh::default()
    };
    let ids = scene.add_lod_chain(0, vec![level(4), level(2)], vec![0.5, 0.25, 0.1]).unwrap();
    assert_eq!(ids, vec![1, 2]);
    let path = dir.join("lods.glb");
    save_scene(&path, &scene).unwrap();
    let back = load_scene(&path).unwrap();
    assert_eq!(back.nodes, scene.nodes);
    assert_eq!(back.nodes[0].lod.as_ref().unwrap().screen_coverage, vec![0.5, 0.25, 0.1]);
    assert_eq!(back.meshes.len(), 3);
    assert_eq!(back.extensions_used, vec!["MSFT_lod"]);
    // The default scene shows LOD0 only: the levels are outside the hierarchy.
    assert_eq!(back.flatten(None).unwrap().mesh.triangle_count(), 128);
    // A plain mesh saved as .gltf goes through the scene writer.
    let gltf = dir.join("plain.gltf");
    lodbake_io::save(&gltf, &grid(2)).unwrap();
    assert_eq!(load(&gltf).unwrap().mesh.triangle_count(), 8);
    let text = validate_gltf(&[path.clone(), gltf.clone()]);
    assert!(text.contains("lods.glb: 0 errors") && text.contains("plain.gltf: 0 errors"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An unplaced mesh (no node transform) read as a scene and flattened is, bit for bit, what the
/// streaming reader reads: its normals as stored, not renormalised (the pipeline takes a glTF without
/// a look from its scene, and must get the same mesh it always got). A 20,000-triangle bumpy sphere
/// with normals, and every bundled sample that is a single unskinned mesh at the identity.
#[test]
fn an_unplaced_mesh_flattens_as_the_mesh_reader_reads_it() {
    let dir = temp_dir("flatten-as-read");
    let mut sphere = lodbake_procedural::BumpySphere::default().mesh(20_000);
    sphere.compute_normals(lodbake_mesh::NormalWeighting::Angle);
    let file = dir.join("sphere.glb");
    lodbake_io::save(&file, &sphere).unwrap();
    let mut files = vec![file];
    files.extend(["SimpleSparseAccessor", "TwoSidedPlane"].map(support::sample));
    for file in &files {
        let flattened = load_scene(file).unwrap().flatten(None).unwrap().mesh;
        let read = load(file).unwrap().mesh;
        assert_eq!(flattened.positions, read.positions, "{}", file.display());
        assert_eq!(flattened.normals, read.normals, "{}", file.display());
        assert_eq!(flattened.uvs, read.uvs, "{}", file.display());
        assert_eq!(flattened.indices, read.indices, "{}", file.display());
    }
    assert!(load(&files[0]).unwrap().mesh.normals.is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}
