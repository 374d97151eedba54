//! End-to-end tests of the commands on whole glTF assets (the bundled Khronos samples,
//! `assets/gltf-samples`): `simplify` and `tangents` keep every list they do not change, `info` counts
//! them, the outputs pass the Khronos validator, and what cannot be carried is a warning or, with
//! `--strict`, a refusal.

use crate::common::{
    gltf_sample, json, lodbake, lodbake_ok, lodbake_threads, outcome, path, scratch, validate_gltf,
};
use serde_json::Value;
use std::path::Path;

/// Each sample with its counts of nodes, meshes, primitives, materials, textures, skins, animations
/// (from the files themselves).
const SAMPLES: [(&str, [u64; 7]); 13] = [
    ("2CylinderEngine", [82, 29, 34, 34, 0, 0, 0]),
    ("BoxVertexColors", [4, 1, 1, 1, 0, 0, 0]),
    ("BrainStem", [22, 1, 59, 59, 0, 1, 1]),
    ("CesiumMilkTruck", [5, 2, 4, 4, 2, 0, 1]),
    ("Duck", [3, 1, 1, 1, 1, 0, 0]),
    ("Monster", [35, 1, 1, 1, 1, 1, 1]),
    ("MultiUVTest", [3, 1, 1, 1, 2, 0, 0]),
    ("OrientationTest", [13, 13, 13, 7, 0, 0, 0]),
    ("SimpleSparseAccessor", [1, 1, 1, 0, 0, 0, 0]),
    ("TextureCoordinateTest", [5, 5, 5, 5, 1, 0, 0]),
    ("TextureTransformTest", [12, 9, 9, 9, 5, 0, 0]),
    ("TwoSidedPlane", [1, 1, 1, 1, 3, 0, 0]),
    ("VertexColorTest", [2, 2, 2, 2, 2, 0, 0]),
];

/// The `scene` part of `lodbake info --json FILE`.
fn scene_info(file: &Path) -> Value {
    let report = json(&lodbake_ok(&["info", path(file), "--json"]));
    report["scene"].clone()
}

fn counts(scene: &Value) -> [u64; 7] {
    let c = &scene["counts"];
    ["nodes", "meshes", "primitives", "materials", "textures", "skins", "animations"]
        .map(|k| c[k].as_u64().unwrap_or_else(|| panic!("no count {k} in {c}")))
}

/// Each primitive's attribute names, mesh by mesh.
fn attributes(scene: &Value) -> Vec<Vec<Value>> {
    let meshes = scene["meshes"].as_array().unwrap();
    meshes
        .iter()
        .flat_map(|m| m["primitives"].as_array().unwrap())
        .map(|p| p["attributes"].as_array().unwrap().clone())
        .collect()
}

/// Each mesh's instance count and each material (its texture slots): instancing and materials.
fn instances_and_materials(scene: &Value) -> (Vec<Value>, Value, Value) {
    let instances = scene["meshes"].as_array().unwrap().iter().map(|m| m["instances"].clone()).collect();
    (instances, scene["materials"].clone(), scene["textures"].clone())
}

#[test]
fn every_sample_keeps_its_lists_through_simplify_and_passes_the_validator() {
    let dir = scratch("scene-simplify");
    let mut outputs = Vec::new();
    for (name, expected) in SAMPLES {
        let input = gltf_sample(name);
        let before = scene_info(&input);
        assert_eq!(counts(&before), expected, "{name}: info on the input");
        for ratio in ["1", "0.25"] {
            let output = dir.join(format!("{name}-{ratio}.glb"));
            let report = json(&lodbake_ok(&[
                "--json",
                "simplify",
                path(&input),
                "-o",
                path(&output),
                "--ratio",
                ratio,
            ]));
            let after = scene_info(&output);
            let what = format!("{name} at ratio {ratio}");
            assert_eq!(counts(&after), expected, "{what}: counts");
            assert_eq!(instances_and_materials(&after), instances_and_materials(&before), "{what}");
            // Every attribute kept: UVs, COLOR_0, TEXCOORD_1, JOINTS/WEIGHTS, TANGENT (recomputed).
            assert_eq!(attributes(&after), attributes(&before), "{what}: attributes");
            assert_eq!(report["dropped"], Value::Array(Vec::new()), "{what}");
            let level = &report["levels"][0]["simplify"];
            let (reached, target) =
                (level["output_triangles"].as_u64().unwrap(), level["target_triangles"].as_u64().unwrap());
            if ratio == "1" {
                assert_eq!(level["passed_through"], true, "{what}: {level}");
                // What the asset draws, instances counted, as the report counts.
                let drawn = json(&lodbake_ok(&["--json", "info", path(&output)]))["triangles"].as_u64();
                assert_eq!(Some(reached), drawn, "{what}");
            }
            outputs.push((what, reached, target));
            validate_output(&output);
        }
    }
    // Where the meshes allow it (more than a few triangles a primitive), a quarter within 10%.
    for (what, reached, target) in &outputs {
        let allows = ["2CylinderEngine", "CesiumMilkTruck", "Duck", "Monster", "BrainStem"];
        if what.ends_with("0.25") && allows.iter().any(|m| what.starts_with(m)) {
            let off = (*reached as f64 - *target as f64).abs() / *target as f64;
            assert!(off <= 0.10, "{what}: {reached} triangles for a target of {target}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// 0 errors from the Khronos validator (when installed; always in CI).
fn validate_output(file: &Path) {
    if let Some(text) = validate_gltf(&[file]) {
        let name = file.file_name().unwrap().to_string_lossy();
        assert!(text.contains(&format!("{name}: 0 errors")), "{text}");
    }
}

#[test]
fn a_quarter_of_the_engine_and_the_truck_reach_their_counts() {
    let dir = scratch("scene-counts");
    for (name, input_triangles, reached) in
        [("2CylinderEngine", 121_496, 30_374), ("CesiumMilkTruck", 3_624, 906)]
    {
        let output = dir.join(format!("{name}.glb"));
        let input = gltf_sample(name);
        let report =
            json(&lodbake_ok(&["--json", "simplify", path(&input), "-o", path(&output), "--ratio", "0.25"]));
        let level = &report["levels"][0]["simplify"];
        assert_eq!(level["input_triangles"], input_triangles, "{name}");
        let out = level["output_triangles"].as_u64().unwrap();
        assert!(out.abs_diff(reached) * 10 <= reached, "{name}: {out}");
        assert_eq!(
            report["levels"][0]["primitives"].as_array().unwrap().len() as u64,
            SAMPLES.iter().find(|s| s.0 == name).unwrap().1[2]
        );
    }
    // The counts are of what the asset draws, instances counted (the engine's 29 meshes hold 75,730
    // triangles, its 82 nodes draw 121,496). A count is shared among the primitives by error: the
    // total stays at the count.
    let output = dir.join("engine-target.glb");
    let report = json(&lodbake_ok(&[
        "--json",
        "simplify",
        path(&gltf_sample("2CylinderEngine")),
        "-o",
        path(&output),
        "--target",
        "15000",
    ]));
    let level = &report["levels"][0]["simplify"];
    assert_eq!(level["target_triangles"], 15_000);
    let out = level["output_triangles"].as_u64().unwrap();
    assert!((13_500..=15_000).contains(&out), "{level}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn skinned_samples_keep_joints_weights_skin_and_animation() {
    let dir = scratch("scene-skins");
    for name in ["Monster", "BrainStem"] {
        let output = dir.join(format!("{name}.glb"));
        lodbake_ok(&["simplify", path(&gltf_sample(name)), "-o", path(&output), "--ratio", "0.25"]);
        let after = scene_info(&output);
        for attributes in attributes(&after) {
            for needed in ["JOINTS_0", "WEIGHTS_0"] {
                assert!(attributes.contains(&Value::from(needed)), "{name}: {attributes:?}");
            }
        }
        assert_eq!(
            (after["counts"]["skins"].as_u64(), after["counts"]["animations"].as_u64()),
            (Some(1), Some(1))
        );
        assert_eq!(after["skins"], scene_info(&gltf_sample(name))["skins"], "{name}: the same joints");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tangents_keep_the_scene_and_the_normal_map() {
    let dir = scratch("scene-tangents");
    for name in ["TwoSidedPlane", "Duck"] {
        let input = gltf_sample(name);
        let output = dir.join(format!("{name}.glb"));
        let report = json(&lodbake_ok(&["--json", "tangents", path(&input), "-o", path(&output)]));
        assert_eq!(report["primitives"].as_array().unwrap().len(), 1);
        let (before, after) = (scene_info(&input), scene_info(&output));
        assert_eq!(counts(&after), counts(&before), "{name}");
        assert_eq!(after["materials"], before["materials"], "{name}: materials and their texture slots");
        assert!(attributes(&after)[0].contains(&Value::from("TANGENT")), "{name}");
        validate_output(&output);
    }
    let plane = scene_info(&dir.join("TwoSidedPlane.glb"));
    let slots = plane["materials"][0]["textures"].as_array().unwrap();
    assert!(slots.iter().any(|s| s[0] == "normalTexture"), "{slots:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn info_lists_texture_formats_and_sizes() {
    let duck = scene_info(&gltf_sample("Duck"));
    let texture = &duck["textures"][0];
    assert_eq!((texture["mime"].as_str(), texture["width_texels"].as_u64()), (Some("image/png"), Some(512)));
    assert_eq!(texture["height_texels"], 512);
    let monster = scene_info(&gltf_sample("Monster"));
    assert_eq!(monster["textures"][0]["mime"], "image/jpeg");
    assert_eq!(monster["skins"][0]["joints"], 32);
    let human = outcome(lodbake(&["info", path(&gltf_sample("CesiumMilkTruck"))]));
    assert_eq!(human.0, 0);
    assert!(human.2.contains("scene: 1 scenes, 5 nodes, 2 meshes (4 primitives"), "{}", human.2);
}

/// Duck with a morph target on its primitive: what `simplify` cannot carry.
fn duck_with_a_morph_target(dir: &Path) -> std::path::PathBuf {
    let mut scene = lodbake_io::load_scene(&gltf_sample("Duck")).unwrap();
    let mesh = &mut scene.meshes[0];
    let vertices = mesh.primitives[0].mesh.vertex_count();
    mesh.primitives[0].targets = vec![lodbake_scene::MorphTarget {
        positions: Some(vec![lodbake_scene::Vec3::Y; vertices]),
        ..Default::default()
    }];
    mesh.weights = vec![0.5];
    let file = dir.join("morph.glb");
    lodbake_io::save_scene(&file, &scene).unwrap();
    file
}

#[test]
fn a_dropped_morph_target_is_a_warning_and_with_strict_a_refusal() {
    let dir = scratch("scene-strict");
    let input = duck_with_a_morph_target(&dir);
    let output = dir.join("out.glb");
    let args = ["simplify", path(&input), "-o", path(&output), "--ratio", "0.25"];
    let (code, _, stderr) = outcome(lodbake(&[&args[..], &["--strict"]].concat()));
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("lodbake: error: ")
            && stderr.contains("morph.glb: --strict")
            && stderr.contains("morph targets"),
        "{stderr}"
    );
    assert!(!output.exists(), "nothing written");

    let run = lodbake_ok(&[&["--json"], &args[..]].concat());
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    let warnings: Vec<&str> = stderr.lines().filter(|l| l.starts_with("lodbake: warning: ")).collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    assert!(warnings[0].contains("1 morph targets of mesh 0"), "{stderr}");
    assert_eq!(json(&run)["dropped"].as_array().unwrap().len(), 1);
    assert_eq!(scene_info(&output)["meshes"][0]["primitives"][0]["morph_targets"], 0);
    validate_output(&output);
    // At a ratio of 1 nothing is simplified, so the morph target is kept even with --strict.
    lodbake_ok(&["simplify", path(&input), "-o", path(&output), "--ratio", "1", "--strict"]);
    assert_eq!(scene_info(&output)["meshes"][0]["primitives"][0]["morph_targets"], 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scene_output_is_byte_identical_on_one_and_two_threads() {
    let dir = scratch("scene-threads");
    let outputs = ["1", "2"].map(|threads| {
        let output = dir.join(format!("brainstem-{threads}.glb"));
        let run = lodbake_threads(
            &["simplify", path(&gltf_sample("BrainStem")), "-o", path(&output), "--ratio", "0.25"],
            threads,
        );
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        std::fs::read(&output).unwrap()
    });
    assert!(outputs[0].len() > 100_000);
    assert!(outputs[0] == outputs[1], "the outputs differ");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A 20x20-quad grid in OBJ, its left half in material `red` and its right half in `blue` (from an
/// `.mtl` beside it), every vertex coloured (`v x y z r g b`).
fn two_material_obj(dir: &Path) -> std::path::PathBuf {
    let n = 20;
    let mut obj = String::from("mtllib grid.mtl\n");
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            obj += &format!("v {x} {y} {} {x} {y} 0.5\n", 0.05 * (7.0 * x).sin() * (5.0 * y).cos());
        }
    }
    let vertex = |i: usize, j: usize| j * (n + 1) + i + 1;
    for (material, columns) in [("red", 0..n / 2), ("blue", n / 2..n)] {
        obj += &format!("usemtl {material}\n");
        for j in 0..n {
            for i in columns.clone() {
                let (a, b, c, d) = (vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1));
                obj += &format!("f {a} {b} {c}\nf {a} {c} {d}\n");
            }
        }
    }
    std::fs::write(dir.join("grid.mtl"), "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n").unwrap();
    let file = dir.join("grid.obj");
    std::fs::write(&file, obj).unwrap();
    file
}

#[test]
fn an_obj_written_as_glb_keeps_its_materials_and_colours() {
    let dir = scratch("scene-obj");
    let input = two_material_obj(&dir);
    let output = dir.join("grid.glb");
    let report =
        json(&lodbake_ok(&["--json", "simplify", path(&input), "-o", path(&output), "--target", "200"]));
    let level = &report["levels"][0]["simplify"];
    assert_eq!(
        (level["input_triangles"].as_u64(), level["target_triangles"].as_u64()),
        (Some(800), Some(200))
    );
    assert!((180..=200).contains(&level["output_triangles"].as_u64().unwrap()), "{level}");
    let after = scene_info(&output);
    assert_eq!(after["counts"]["materials"], 2);
    assert_eq!(after["counts"]["primitives"], 2);
    for attributes in attributes(&after) {
        assert!(attributes.contains(&Value::from("COLOR_0")), "{attributes:?}");
    }
    validate_output(&output);
    // An OBJ output is the merged mesh, as before.
    let flat = dir.join("flat.obj");
    lodbake_ok(&["simplify", path(&input), "-o", path(&flat), "--target", "200"]);
    assert!(flat.is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn lods_are_an_msft_lod_chain_with_instancing_kept_at_every_level() {
    let dir = scratch("scene-lods");
    let output = dir.join("truck-lods.glb");
    let input = gltf_sample("CesiumMilkTruck");
    let args = ["--json", "simplify", path(&input), "-o", path(&output), "--lods", "0.5,0.25"];
    let report = json(&lodbake_ok(&args));
    let levels = report["levels"].as_array().unwrap();
    let reached: Vec<u64> =
        levels.iter().map(|l| l["simplify"]["output_triangles"].as_u64().unwrap()).collect();
    assert_eq!(levels.len(), 2);
    // Of the 3,624 triangles drawn (the wheels' twice).
    assert!(reached[0].abs_diff(1812) * 10 <= 1812 && reached[1].abs_diff(906) * 10 <= 906, "{reached:?}");
    let after = scene_info(&output);
    // 2 meshes a level (the wheels placed by two nodes at each), a level node for each of the 3 nodes
    // placing a mesh.
    assert_eq!((after["counts"]["meshes"].as_u64(), after["counts"]["nodes"].as_u64()), (Some(4), Some(8)));
    let instances: Vec<u64> =
        after["meshes"].as_array().unwrap().iter().map(|m| m["instances"].as_u64().unwrap()).collect();
    assert_eq!(instances, vec![1, 2, 1, 2]);
    assert_eq!(after["meshes"][3]["name"], "Wheels_LOD1");
    assert_eq!(after["extensions_used"], serde_json::json!(["MSFT_lod"]));
    let base = scene_info(&input);
    assert_eq!(after["materials"], base["materials"]);
    validate_output(&output);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// FLIP between the `--shading pbr` renders of `a` and `b`, both framed on `a` (files written into
/// `dir`).
fn pbr_flip(dir: &Path, a: &Path, b: &Path) -> f64 {
    let (a_png, b_png) = (dir.join("flip-a.png"), dir.join("flip-b.png"));
    render_pbr(a, &a_png);
    lodbake_ok(&[
        "render",
        path(b),
        "--shading",
        "pbr",
        "--size",
        "128",
        "--frame-from",
        path(a),
        "-o",
        path(&b_png),
    ]);
    json(&lodbake_ok(&["--json", "compare", path(&a_png), path(&b_png)]))["flip_mean"].as_f64().unwrap()
}

/// Issue 12's `--merge`: the engine's 115 placed primitives (29 meshes, instanced, under 82 nodes)
/// become one mesh of one primitive per material in world space, placed by one new node, drawn as the
/// input is; a count target is then shared by error across the parts, which at 1,500 triangles more
/// than halves the Hausdorff distance (9.3% of the diagonal part by part, 5.2% merged, measured).
/// The truck's animated wheels and BrainStem's skinned mesh stay as they are.
#[test]
fn merge_unions_the_parts_per_material_in_world_space() {
    let dir = scratch("scene-merge");
    let engine = gltf_sample("2CylinderEngine");
    let merged = dir.join("engine-merged.glb");
    let report = json(&lodbake_ok(&[
        "--json",
        "simplify",
        path(&engine),
        "-o",
        path(&merged),
        "--ratio",
        "1",
        "--merge",
    ]));
    let groups = report["merge"]["primitives"].as_array().unwrap();
    assert_eq!(groups.len(), 34, "one primitive per material");
    let sum = |key: &str| groups.iter().map(|g| g[key].as_u64().unwrap()).sum::<u64>();
    // Every instance placed: more triangles than the meshes hold (75,730).
    assert_eq!((sum("primitives_merged"), sum("triangles")), (115, 121_496));
    let after = scene_info(&merged);
    let c = counts(&after);
    assert_eq!((c[0], c[1], c[2], c[3]), (83, 1, 34, 34), "nodes, meshes, primitives, materials");
    assert_eq!(after["meshes"][0]["instances"], 1);
    let flip = pbr_flip(&dir, &engine, &merged);
    assert!(flip < 0.01, "the merged engine draws as the input: FLIP {flip}");
    validate_output(&merged);

    let hausdorff = |extra: &[&str]| {
        let out = dir.join("engine-1500.glb");
        let mut args = vec!["--json", "simplify", path(&engine), "-o", path(&out), "--target", "1500"];
        args.extend(extra);
        lodbake_ok(&args);
        let error = json(&lodbake_ok(&["--json", "compare", "--meshes", path(&engine), path(&out)]));
        error["hausdorff_rel"].as_f64().unwrap()
    };
    let (apart, together) = (hausdorff(&[]), hausdorff(&["--merge"]));
    assert!(together < 0.7 * apart, "Hausdorff {together} merged, {apart} part by part");

    let truck = gltf_sample("CesiumMilkTruck");
    let merged_truck = dir.join("truck-merged.glb");
    let report = json(&lodbake_ok(&[
        "--json",
        "simplify",
        path(&truck),
        "-o",
        path(&merged_truck),
        "--ratio",
        "1",
        "--merge",
    ]));
    // The wheels' mesh (1), placed by the two animated wheel nodes, is kept; the body's 3 primitives
    // are merged.
    assert_eq!(report["merge"]["meshes_kept"], serde_json::json!([1]));
    assert_eq!(report["merge"]["primitives"].as_array().unwrap().len(), 3);
    let after = scene_info(&merged_truck);
    assert_eq!(counts(&after), [6, 2, 4, 4, 2, 0, 1]);
    let flip = pbr_flip(&dir, &truck, &merged_truck);
    assert!(flip < 0.01, "the merged truck draws as the input: FLIP {flip}");
    validate_output(&merged_truck);

    let brain = gltf_sample("BrainStem");
    let report = json(&lodbake_ok(&[
        "--json",
        "simplify",
        path(&brain),
        "-o",
        path(&dir.join("brain.glb")),
        "--ratio",
        "0.5",
        "--merge",
    ]));
    assert_eq!(report["merge"]["meshes_kept"], serde_json::json!([0]), "the skinned mesh is kept");
    assert!(report["merge"]["primitives"].as_array().unwrap().is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A `.glb` output carries the normals (the asset keeps its shading); where their hard edges stop the
/// simplifier above a count, that primitive is simplified again with normals recomputed and split at
/// 30-degree creases. The engine at 15,000 of the 121,496 triangles it draws: the count within 10%,
/// and a render closer to the input's than with `--recompute-normals`, which smooths the hard edges
/// away.
#[test]
fn a_glb_keeps_its_hard_edges_and_reaches_its_count() {
    let dir = scratch("scene-normals");
    let engine = gltf_sample("2CylinderEngine");
    let simplified = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec!["--json", "simplify", path(&engine), "-o", path(&out), "--target", "15000"];
        args.extend(extra);
        let report = json(&lodbake_ok(&args));
        (out, report["levels"][0]["simplify"].clone())
    };
    let (kept, report) = simplified("kept.glb", &[]);
    let reached = report["output_triangles"].as_u64().unwrap();
    assert!(reached.abs_diff(15_000) * 10 <= 15_000, "{reached}");
    assert!(report["warnings"].to_string().contains("split at creases over 30 degrees"), "{report}");
    let (smoothed, _) = simplified("smoothed.glb", &["--recompute-normals"]);
    let (kept_flip, smoothed_flip) = (pbr_flip(&dir, &engine, &kept), pbr_flip(&dir, &engine, &smoothed));
    assert!(kept_flip < 0.75 * smoothed_flip, "FLIP {kept_flip} carried, {smoothed_flip} recomputed");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A count target on a whole asset is shared by error, not in proportion to each primitive's size
/// (issue 12's gltfpack benchmark: the truck's FLIP went from 1.77x gltfpack's to 0.75x). At 1,512 of
/// the truck's 3,624 drawn triangles (gltfpack's count), the window frame (288 triangles over large
/// flat panels, each needed) keeps nearly all of them with its carried normals, and the densely
/// tessellated wheels, drawn twice, give up more than three quarters. At a quarter, where the frame's
/// carried normals would have left the wheels 24 triangles (32% of the diagonal away), the frame's
/// normals are recomputed instead and no primitive but the body (its UV seams stop it near 508
/// triangles) is more than 5% of the diagonal away.
#[test]
fn a_count_goes_where_the_error_is() {
    let dir = scratch("scene-balance");
    let (input, output) = (gltf_sample("CesiumMilkTruck"), dir.join("truck.glb"));
    let simplified = |target: &[&str]| {
        let mut args = vec!["--json", "simplify", path(&input), "-o", path(&output)];
        args.extend(target);
        json(&lodbake_ok(&args))["levels"][0].clone()
    };
    let primitive = |level: &Value, mesh: u64, primitive: u64| {
        (level["primitives"].as_array().unwrap().iter())
            .find(|p| p["mesh"] == mesh && p["primitive"] == primitive)
            .unwrap()
            .clone()
    };
    let level = simplified(&["--target", "1512"]);
    let reached = level["simplify"]["output_triangles"].as_u64().unwrap();
    assert!(reached <= 1512 && reached * 10 >= 1512 * 9, "{reached}");
    let (frame, wheels) = (primitive(&level, 0, 2), primitive(&level, 1, 0));
    let triangles = |p: &Value| p["simplify"]["output_triangles"].as_u64().unwrap();
    assert!(triangles(&frame) * 10 >= 288 * 9 && frame["instances"] == 1, "window frame: {frame}");
    assert!(triangles(&wheels) * 4 < 768 && wheels["instances"] == 2, "wheels: {wheels}");

    let level = simplified(&["--ratio", "0.25"]);
    let reached = level["simplify"]["output_triangles"].as_u64().unwrap();
    assert!(reached <= 906 && reached * 10 >= 906 * 9, "{reached}");
    for p in level["primitives"].as_array().unwrap() {
        let error = p["simplify"]["error_rel"].as_f64().unwrap();
        assert!(error < 0.05 || p["mesh"] == 0 && p["primitive"] == 0, "{p}");
    }
    assert!(primitive(&level, 0, 2)["simplify"]["warnings"].to_string().contains("normals recomputed"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Renders `file` with its materials (`--shading pbr`) at 128 px from one view into `png`.
fn render_pbr(file: &Path, png: &Path) {
    lodbake_ok(&["render", path(file), "--shading", "pbr", "--size", "128", "-o", path(png)]);
}

#[test]
fn every_sample_renders_the_same_after_a_round_trip_through_simplify() {
    let dir = scratch("scene-render");
    let mut worst = (0.0, "");
    for (name, _) in SAMPLES {
        let input = gltf_sample(name);
        let output = dir.join(format!("{name}.glb"));
        lodbake_ok(&["simplify", path(&input), "-o", path(&output), "--ratio", "1"]);
        let (before, after) = (dir.join(format!("{name}-in.png")), dir.join(format!("{name}-out.png")));
        render_pbr(&input, &before);
        render_pbr(&output, &after);
        let report = json(&lodbake_ok(&["--json", "compare", path(&before), path(&after)]));
        let flip = report["flip_mean"].as_f64().unwrap();
        assert!(flip < 0.01, "{name}: FLIP {flip} between the renders of the input and of the output");
        if flip >= worst.0 {
            worst = (flip, name);
        }
    }
    eprintln!("largest FLIP after the round trip: {:.5} ({})", worst.0, worst.1);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// TextureCoordinateTest seen from the front draws as its screenshot in the Khronos repository shows
/// (checked by eye): yellow "Top Left", orange "Top Right", blue "Bottom Left", green "Bottom Right"
/// quadrants, which pins the UV origin (top-left) and the texture's orientation.
#[test]
fn texture_coordinate_test_draws_its_quadrants_where_its_screenshot_has_them() {
    let dir = scratch("texture-coordinates");
    let png = dir.join("front.png");
    let input = gltf_sample("TextureCoordinateTest");
    let args =
        ["render", path(&input), "--size", "256", "--azimuth", "0", "--elevation", "0", "-o", path(&png)];
    let report = json(&lodbake_ok(&[&["--json"][..], &args].concat()));
    assert_eq!(report["shading"], "pbr", "a textured glTF is drawn with its materials by default");
    let image = image::open(&png).unwrap().into_rgba8();
    let colour = |x, y| image.get_pixel(x, y).0;
    let is = |[r, g, b, a]: [u8; 4], want: [std::ops::RangeInclusive<u8>; 3]| {
        a == 255 && want[0].contains(&r) && want[1].contains(&g) && want[2].contains(&b)
    };
    let quadrants = [
        ("top left, yellow", (75, 75), [180..=255, 180..=255, 0..=90]),
        ("top right, orange", (175, 75), [180..=255, 50..=150, 0..=80]),
        ("bottom left, blue", (75, 185), [0..=90, 60..=170, 180..=255]),
        ("bottom right, green", (175, 185), [0..=110, 130..=255, 0..=90]),
    ];
    for (what, (x, y), want) in quadrants {
        assert!(is(colour(x, y), want), "{what}: {:?} at ({x}, {y})", colour(x, y));
    }
    assert_eq!(colour(2, 2)[3], 0, "the corner is background");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// OrientationTest from the front right and above draws as its screenshot in the Khronos repository shows
/// (checked by eye): the blue arrow on the left face, the red one on the right face, the green one on
/// top, which pins node rotations and the handedness of the camera.
#[test]
fn orientation_test_draws_its_arrows_where_its_screenshot_has_them() {
    let dir = scratch("orientation");
    let png = dir.join("view.png");
    let input = gltf_sample("OrientationTest");
    let args = ["render", path(&input), "--size", "256", "--azimuth", "45", "--elevation", "30"];
    lodbake_ok(&[&args[..], &["-o", path(&png)]].concat());
    let image = image::open(&png).unwrap().into_rgba8();
    let dominant = |x: u32, y: u32| {
        let [r, g, b, _] = image.get_pixel(x, y).0.map(i32::from);
        if b > r + 60 && b > g + 60 {
            "blue"
        } else if r > g + 60 && r > b + 60 {
            "red"
        } else if g > r + 60 && g > b + 60 {
            "green"
        } else {
            "none"
        }
    };
    for (what, (x, y)) in [("blue", (75, 140)), ("red", (183, 140)), ("green", (145, 72))] {
        assert_eq!(dominant(x, y), what, "({x}, {y}) is {:?}", image.get_pixel(x, y));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
