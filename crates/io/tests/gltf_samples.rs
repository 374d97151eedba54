//! Every bundled Khronos sample (assets/gltf-samples) read into a scene, written as `.glb` and as
//! `.gltf` + `.bin` + images, and read back: the same counts of every list, the same vertex data bit
//! for bit, the same materials, skins, animations, images byte for byte, and 0 errors from the Khronos
//! glTF validator. Prints each sample's load and write times (`--nocapture`).

mod support;

use lodbake_io::{SceneOptions, load_scene, load_scene_with, save_scene};
use lodbake_scene::{Scene, Vec4};
use std::time::Instant;
use support::{sample, sample_names, temp_dir, validate_gltf};

/// Counts of every list, to compare and to print.
fn counts(s: &Scene) -> [usize; 10] {
    [
        s.scenes.len(),
        s.nodes.len(),
        s.meshes.len(),
        s.primitive_count(),
        s.materials.len(),
        s.textures.len(),
        s.images.len(),
        s.skins.len(),
        s.animations.len(),
        s.cameras.len(),
    ]
}

/// The weights the writer stores: rescaled to sum to 1 where they are off by more than 5e-4 (glTF
/// requires normalized weights; Monster has four vertices that are not).
fn normalized(weights: &[Vec4]) -> Vec<Vec4> {
    weights
        .iter()
        .map(|w| if (w.element_sum() - 1.0).abs() > 5e-4 { *w / w.element_sum() } else { *w })
        .collect()
}

/// `back` holds what `original` holds; `what` names the file in failures.
fn assert_same_scene(original: &Scene, back: &Scene, what: &str) {
    assert_eq!(counts(back), counts(original), "{what}: counts");
    assert_eq!(back.nodes, original.nodes, "{what}: nodes");
    assert_eq!(back.scenes, original.scenes, "{what}: scenes");
    assert_eq!(back.default_scene, original.default_scene, "{what}: default scene");
    assert_eq!(back.materials, original.materials, "{what}: materials");
    assert_eq!(back.skins, original.skins, "{what}: skins");
    assert_eq!(back.animations, original.animations, "{what}: animations");
    assert_eq!(back.cameras, original.cameras, "{what}: cameras");
    assert_eq!(back.textures, original.textures, "{what}: textures");
    for (i, (a, b)) in original.images.iter().zip(&back.images).enumerate() {
        assert_eq!((&a.mime, &a.name), (&b.mime, &b.name), "{what}: image {i}");
        assert!(a.encoded == b.encoded, "{what}: image {i} bytes differ");
        assert!(a.pixels == b.pixels, "{what}: image {i} pixels differ");
    }
    for (m, (a, b)) in original.meshes.iter().zip(&back.meshes).enumerate() {
        assert_eq!((&a.name, &a.weights, &a.extras), (&b.name, &b.weights, &b.extras), "{what}: mesh {m}");
        for (p, (pa, pb)) in a.primitives.iter().zip(&b.primitives).enumerate() {
            let at = format!("{what}: meshes[{m}].primitives[{p}]");
            // Bit-exact through the float bits: -0.0 and NaN payloads would differ too.
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
            let flat = |m: &lodbake_scene::Mesh| {
                let mut v: Vec<f32> = m.positions.iter().flat_map(|p| p.to_array()).collect();
                v.extend(m.normals.iter().flatten().flat_map(|n| n.to_array()));
                v.extend(m.uvs.iter().flatten().flat_map(|n| n.to_array()));
                v.extend(m.tangents.iter().flatten().flat_map(|n| n.to_array()));
                v
            };
            assert_eq!(pb.mesh.attribute_names(), pa.mesh.attribute_names(), "{at}");
            assert_eq!(bits(&flat(&pb.mesh)), bits(&flat(&pa.mesh)), "{at}: vertex data");
            assert_eq!(pb.mesh.indices, pa.mesh.indices, "{at}: indices");
            assert_eq!((&pb.uvs1, &pb.colors, &pb.joints), (&pa.uvs1, &pa.colors, &pa.joints), "{at}");
            assert_eq!(pb.weights, pa.weights.as_deref().map(normalized), "{at}: weights");
            assert_eq!(pb.targets, pa.targets, "{at}: morph targets");
            assert_eq!((pb.material, &pb.extras), (pa.material, &pa.extras), "{at}");
        }
    }
}

#[test]
fn every_sample_round_trips_through_glb_and_gltf_with_zero_validator_errors() {
    let dir = temp_dir("samples");
    let names = sample_names();
    assert_eq!(names.len(), 13, "the bundled samples: {names:?}");
    let mut written = Vec::new();
    eprintln!(
        "{:<22} {:>9} {:>9} {:>9}  scenes nodes meshes prims mats texs imgs skins anims cams",
        "sample", "load s", "glb s", "gltf s"
    );
    for name in &names {
        let input = sample(name);
        let start = Instant::now();
        let original = load_scene(&input).unwrap_or_else(|e| panic!("{e}"));
        let load_s = start.elapsed().as_secs_f64();
        let glb = dir.join(format!("{name}.glb"));
        let start = Instant::now();
        let glb_report = save_scene(&glb, &original).unwrap_or_else(|e| panic!("{e}"));
        let glb_s = start.elapsed().as_secs_f64();
        let folder = dir.join(name);
        std::fs::create_dir_all(&folder).unwrap();
        let gltf = folder.join(format!("{name}.gltf"));
        let start = Instant::now();
        save_scene(&gltf, &original).unwrap_or_else(|e| panic!("{e}"));
        let gltf_s = start.elapsed().as_secs_f64();
        eprintln!("{name:<22} {load_s:>9.4} {glb_s:>9.4} {gltf_s:>9.4}  {:?}", counts(&original));
        if !glb_report.adjusted.is_empty() {
            eprintln!("  adjusted: {:?}", glb_report.adjusted);
        }
        assert!(glb_report.dropped_attributes.is_empty(), "{name}: {:?}", glb_report.dropped_attributes);
        for path in [&glb, &gltf] {
            let back = load_scene(path).unwrap_or_else(|e| panic!("{e}"));
            assert_same_scene(&original, &back, &path.display().to_string());
            // Written once more, the file is the same: the writer is deterministic and stable.
            let again = dir.join(format!("again-{}", path.file_name().unwrap().to_string_lossy()));
            save_scene(&again, &back).unwrap();
            if path == &glb {
                assert!(
                    std::fs::read(&again).unwrap() == std::fs::read(path).unwrap(),
                    "{name}: GLB not stable"
                );
            }
        }
        written.push(glb);
        written.push(gltf);
    }
    let text = validate_gltf(&written);
    for path in &written {
        assert!(text.contains(&format!("{}: 0 errors", path.display())), "{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn known_sample_contents_are_read() {
    let truck = load_scene(&sample("CesiumMilkTruck")).unwrap();
    // Two wheel nodes place the same mesh: instancing is kept, not expanded.
    let users = |m: usize| truck.nodes.iter().filter(|n| n.mesh == Some(m)).count();
    assert!((0..truck.meshes.len()).any(|m| users(m) == 2), "{:?}", truck.nodes);
    assert_eq!(
        (truck.nodes.len(), truck.meshes.len(), truck.primitive_count(), truck.materials.len()),
        (5, 2, 4, 4)
    );
    assert_eq!(truck.animations.len(), 1);

    let monster = load_scene(&sample("Monster")).unwrap();
    assert_eq!(monster.images[0].mime, "image/jpeg");
    let pixels = monster.images[0].pixels.as_ref().unwrap();
    assert_eq!((pixels.width(), pixels.height()), (512, 512));
    assert_eq!(monster.skins.len(), 1);
    let skinned = &monster.meshes[0].primitives[0];
    assert!(skinned.joints.is_some() && skinned.weights.is_some());

    let transform = load_scene(&sample("TextureTransformTest")).unwrap();
    let with_transform = transform
        .materials
        .iter()
        .filter_map(|m| m.base_color_texture.and_then(|t| t.transform))
        .collect::<Vec<_>>();
    assert!(!with_transform.is_empty());
    assert!(
        with_transform.iter().any(|t| t.rotation != 0.0) && with_transform.iter().any(|t| t.offset.x != 0.0)
    );

    let multi = load_scene(&sample("MultiUVTest")).unwrap();
    assert!(multi.meshes[0].primitives[0].uvs1.is_some());
    assert!(multi.materials.iter().flat_map(|m| m.texture_refs()).any(|(_, r)| r.tex_coord == 1));

    let two_sided = load_scene(&sample("TwoSidedPlane")).unwrap();
    assert!(two_sided.materials[0].double_sided);
    let colors = load_scene(&sample("VertexColorTest")).unwrap();
    assert!(colors.meshes.iter().flat_map(|m| &m.primitives).any(|p| p.colors.is_some()));

    // Without decoding, images keep their bytes only.
    let lazy =
        load_scene_with(&sample("Duck"), &SceneOptions { decode_images: false, ..SceneOptions::default() })
            .unwrap();
    assert!(lazy.images[0].pixels.is_none() && lazy.images[0].encoded.starts_with(b"\x89PNG"));
}

/// The values SimpleSparseAccessor's README shows: a 7 x 2 grid of vertices at x = 0..6, y = 0 and
/// y = 1, where the sparse accessor moves vertex 8 to (1, 2, 0), 10 to (3, 3, 0) and 12 to (5, 4, 0).
#[test]
fn sparse_accessor_values_are_substituted() {
    let scene = load_scene(&sample("SimpleSparseAccessor")).unwrap();
    let positions = &scene.meshes[0].primitives[0].mesh.positions;
    let expected: Vec<[f32; 3]> = (0..14)
        .map(|i| match i {
            8 => [1.0, 2.0, 0.0],
            10 => [3.0, 3.0, 0.0],
            12 => [5.0, 4.0, 0.0],
            i if i < 7 => [i as f32, 0.0, 0.0],
            i => [(i - 7) as f32, 1.0, 0.0],
        })
        .collect();
    assert_eq!(positions.iter().map(|p| p.to_array()).collect::<Vec<_>>(), expected);
    assert_eq!(scene.meshes[0].primitives[0].mesh.triangle_count(), 12);
}

/// The Monster's skeleton in the file is not in its bind pose: a viewer, and the renderer, draw the
/// mesh posed by its joints. Both ways of reading it as one mesh (the streaming reader, and the scene
/// flattened) give that pose, so that a LOD made from it looks like the asset it is drawn beside.
#[test]
fn a_skinned_mesh_is_read_as_one_mesh_in_the_pose_it_is_drawn_in() {
    let path = sample("Monster");
    let scene = load_scene(&path).unwrap();
    let loaded = lodbake_io::load(&path).unwrap();
    let flattened = scene.flatten(None).unwrap();
    let posed = scene.posed_primitives(None).unwrap();
    assert_eq!(posed.len(), 1);
    let (primitive, matrix) = &posed[0];
    let drawn: Vec<_> = primitive.mesh.positions.iter().map(|&p| matrix.transform_point3(p)).collect();
    let bind = &scene.meshes[0].primitives[0].mesh.positions;
    let diagonal = flattened.mesh.bounds().diagonal();
    let farthest = |a: &[lodbake_scene::Vec3], b: &[lodbake_scene::Vec3]| {
        assert_eq!(a.len(), b.len());
        a.iter().zip(b).map(|(p, q)| p.distance(*q)).fold(0.0f32, f32::max) / diagonal
    };
    // The pose is far from the bind pose (a third of the size), and both readers are on it.
    assert!(farthest(&drawn, bind) > 0.3, "{}", farthest(&drawn, bind));
    assert!(farthest(&flattened.mesh.positions, &drawn) < 1e-5);
    assert!(farthest(&loaded.mesh.positions, &drawn) < 1e-5);
    assert_eq!(loaded.mesh.indices, flattened.mesh.indices);
    // What a single mesh does not keep is said, once, the same way by both.
    let skins = "skins (the pose drawn with no animation playing is kept)";
    assert!(loaded.report.ignored.iter().any(|i| i == skins), "{:?}", loaded.report.ignored);
    assert!(!loaded.report.ignored.iter().any(|i| i.contains("JOINTS") || i.contains("WEIGHTS")));
    assert!(flattened.dropped.iter().any(|i| i == skins), "{:?}", flattened.dropped);
}
