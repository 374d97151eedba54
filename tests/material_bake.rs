//! End-to-end tests of `lodbake bake --maps` with material maps (issue 13): a textured asset simplified
//! to a few hundred triangles with a new atlas gets its look back from the baked base colour, ORM and
//! normal maps, in one material of the baked `.glb`. The bake's own ground truth (ramps, checkers, tilts,
//! view factors) is in `crates/bake/tests/material.rs`; these tests check what reaches the user's file.

use crate::common::{gltf_sample, json, lodbake_ok, path, scratch, validate_gltf};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// `input` simplified to `target` triangles as the demo does (`--auto-proxy`: welded by position, or the
/// remeshing proxy where the topology stops the simplifier), given a new atlas (`--force`: the
/// original's UVs interpolated over welded seams are no atlas) and MikkTSpace tangents: the LOD a material
/// bake is for.
fn lod_with_a_new_atlas(input: &Path, target: usize, dir: &Path) -> PathBuf {
    let (simplified, atlas, low) = (dir.join("low.ply"), dir.join("low-uv.glb"), dir.join("low.glb"));
    let target = target.to_string();
    lodbake_ok(&["simplify", path(input), "-o", path(&simplified), "--target", &target, "--auto-proxy"]);
    lodbake_ok(&["uv", path(&simplified), "-o", path(&atlas), "--resolution", "512", "--force"]);
    lodbake_ok(&["tangents", path(&atlas), "-o", path(&low)]);
    low
}

/// The glTF JSON of a `.glb` file.
fn glb_json(file: &Path) -> Value {
    let bytes = std::fs::read(file).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let length = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + length]).unwrap()
}

#[test]
fn every_map_asked_for_is_a_png_beside_the_glb_and_a_slot_of_its_one_material() {
    let dir = scratch("material-slots");
    let high = gltf_sample("CesiumMilkTruck");
    let low = lod_with_a_new_atlas(&high, 500, &dir);
    let output = dir.join("baked.glb");
    let maps = "normal,height,base-color,metallic-roughness,occlusion,emissive,ao";
    let args = ["--json", "bake", "--high", path(&high), "--low", path(&low), "-o", path(&output)];
    let report =
        json(&lodbake_ok(&[&args[..], &["--maps", maps, "--size", "128", "--ao-rays", "4"]].concat()));

    // The truck's five primitive instances (a wheel placed twice) and four materials were sampled.
    let scene = &report["high_load"]["scene"];
    assert_eq!((scene["primitives"].as_u64(), scene["materials"].as_u64()), (Some(5), Some(4)), "{report}");
    assert_eq!(report["bake"]["material_sampled"], true);
    assert!(report["bake"]["ao_rays"].as_u64().unwrap() > 0);
    let written: Vec<&str> = report["maps"].as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(written, ["base_color", "emissive", "height", "normal", "orm"]);

    let root = glb_json(&output);
    let materials = root["materials"].as_array().unwrap();
    assert_eq!(materials.len(), 1, "a multi-material high becomes one material");
    let material = &materials[0];
    let pbr = &material["pbrMetallicRoughness"];
    let index = |slot: &Value| slot["index"].as_u64().unwrap() as usize;
    let image_of = |slot: &Value| root["textures"][index(slot)]["source"].as_u64().unwrap();
    // ORM: one image in both slots, as glTF allows; factors 1 so the textures are the values.
    assert_eq!(image_of(&pbr["metallicRoughnessTexture"]), image_of(&material["occlusionTexture"]));
    assert_eq!((pbr["metallicFactor"].as_f64(), pbr["roughnessFactor"].as_f64()), (Some(1.0), Some(1.0)));
    assert_eq!(material["emissiveFactor"], serde_json::json!([1.0, 1.0, 1.0]));
    let distinct: std::collections::BTreeSet<u64> = [
        &pbr["baseColorTexture"],
        &pbr["metallicRoughnessTexture"],
        &material["normalTexture"],
        &material["emissiveTexture"],
        &material["extras"]["height_texture"],
    ]
    .into_iter()
    .map(image_of)
    .collect();
    assert_eq!(distinct.len(), 5, "{material}");

    // The PNG beside the .glb is the image inside it, and its covered texels are the truck's colours:
    // not one flat value.
    let base = image::open(dir.join("baked_base_color.png")).unwrap().to_rgba8();
    assert_eq!(base.dimensions(), (128, 128));
    let colours: std::collections::BTreeSet<[u8; 3]> =
        base.pixels().filter(|p| p[3] == 255).map(|p| [p[0] >> 4, p[1] >> 4, p[2] >> 4]).collect();
    assert!(colours.len() > 20, "{} distinct colours in the base colour map", colours.len());
    let orm = image::open(dir.join("baked_orm.png")).unwrap().to_rgb8();
    assert!(orm.pixels().any(|p| p[0] < 200), "ambient occlusion darkens part of the truck");
    validate_gltf(&[&output]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `compare`'s mean FLIP between `reference`'s and `test`'s renders with their materials from 3 views
/// (framed on `reference`), summed over the views.
fn flip_over_three_views(reference: &Path, test: &Path, dir: &Path) -> f64 {
    let render = |file: &Path, name: &str| {
        let png = dir.join(format!("{name}.png"));
        let common = ["--shading", "pbr", "--size", "128", "--views", "3", "--frame-from", path(reference)];
        lodbake_ok(&[&["render", path(file), "-o", path(&png)][..], &common].concat());
        png
    };
    let (a, b) = (render(reference, "reference"), render(test, "test"));
    (0..3)
        .map(|view| {
            let view_of = |png: &Path| png.with_file_name(format!("{}_view{view}.png", stem(png)));
            let report = json(&lodbake_ok(&["--json", "compare", path(&view_of(&a)), path(&view_of(&b))]));
            report["flip_mean"].as_f64().unwrap()
        })
        .sum()
}

fn stem(file: &Path) -> String {
    file.file_stem().unwrap().to_string_lossy().into_owned()
}

/// `low` with its baked normal map and, as its only colour, the mean of the baked base colour over its
/// covered texels (the original's mean colour, area-weighted): the LOD a normal-only bake gives.
fn with_a_flat_base_colour(baked: &Path, dir: &Path) -> PathBuf {
    let base =
        image::open(baked.with_file_name(format!("{}_base_color.png", stem(baked)))).unwrap().to_rgba8();
    let covered: Vec<_> = base.pixels().filter(|p| p[3] == 255).collect();
    let mean =
        |c: usize| (covered.iter().map(|p| p[c] as f64).sum::<f64>() / covered.len() as f64).round() as u8;
    let flat = image::RgbaImage::from_pixel(1, 1, image::Rgba([mean(0), mean(1), mean(2), 255]));
    let mut flat_png = Vec::new();
    flat.write_to(&mut std::io::Cursor::new(&mut flat_png), image::ImageFormat::Png).unwrap();
    let normal_png = std::fs::read(baked.with_file_name(format!("{}_normal.png", stem(baked)))).unwrap();
    let mesh = lodbake_io::load(baked).unwrap().mesh;
    let material = lodbake_io::GlbMaterial {
        name: "flat",
        normal_png: Some(&normal_png),
        base_color_png: Some(&flat_png),
        ..lodbake_io::GlbMaterial::default()
    };
    let output = dir.join("flat.glb");
    let meshes = [lodbake_io::GlbMesh { name: "low", mesh: &mesh, material: Some(material) }];
    lodbake_io::save_glb_scene(&output, &meshes, lodbake_io::SceneLayout::OneScene).unwrap();
    output
}

/// Issue 13's goal on the bundled textured samples: at 500 triangles with a new atlas, the LOD drawn with
/// its baked maps is at most 0.6x as far (FLIP, 3 views) from the original drawn with its materials as
/// the same LOD with only the original's mean colour and the baked normal map. The 2CylinderEngine's LOD
/// is its remeshing proxy, 34 materials baked into one.
#[test]
fn baked_colour_maps_bring_a_500_triangle_lod_closer_to_the_textured_original() {
    for name in ["Duck", "CesiumMilkTruck", "2CylinderEngine"] {
        let dir = scratch(&format!("material-flip-{name}"));
        let high = gltf_sample(name);
        let low = lod_with_a_new_atlas(&high, 500, &dir);
        let baked = dir.join("baked.glb");
        let args = ["bake", "--high", path(&high), "--low", path(&low), "-o", path(&baked), "--size", "512"];
        lodbake_ok(&[&args[..], &["--maps", "normal,base-color,metallic-roughness"]].concat());
        let flat = with_a_flat_base_colour(&baked, &dir);
        let textured_flip = flip_over_three_views(&high, &baked, &dir);
        let flat_flip = flip_over_three_views(&high, &flat, &dir);
        eprintln!("{name}: FLIP over 3 views {textured_flip:.4} baked, {flat_flip:.4} flat colour");
        assert!(
            textured_flip <= 0.6 * flat_flip,
            "{name}: FLIP {textured_flip:.4} with the baked maps, {flat_flip:.4} with a flat colour"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// Issue 13: `demo --input` of a textured asset bakes its look by default (the Duck: base colour, and
/// metallic-roughness for its factors), the LOD's one material uses the maps, and the figure's three
/// panels are drawn with their materials: the Duck's yellow in each.
#[test]
fn a_demo_of_a_textured_asset_bakes_its_look_and_draws_a_textured_figure() {
    let dir = scratch("material-demo");
    let out = dir.join("demo");
    let input = gltf_sample("Duck");
    let args = ["--target", "500", "--size", "256", "--render-size", "96", "-o", path(&out)];
    lodbake_ok(&[&["--quiet", "demo", "--input", path(&input)][..], &args].concat());
    let report: Value = serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let level = &report["levels"][0];
    let maps = serde_json::json!({ "base_color": "lod0_base_color.png", "orm": "lod0_orm.png" });
    assert_eq!(level["material_maps"], maps);
    assert_eq!(level["triangles"], 500);
    // Drawn with its colours but not its normal map, then with both: the map still helps.
    let summary = &level["summary"];
    let (without, with) =
        (summary["flip_mean_without_map"].as_f64().unwrap(), summary["flip_mean_with_map"].as_f64().unwrap());
    assert!(with < 0.8 * without && with < 0.15, "FLIP {with} with the normal map, {without} without");

    let root = glb_json(&out.join("low.glb"));
    let material = &root["materials"][0];
    for slot in [&material["pbrMetallicRoughness"]["baseColorTexture"], &material["normalTexture"]] {
        assert!(slot["index"].is_u64(), "{material}");
    }
    let figure = image::open(out.join("figure.png")).unwrap().to_rgba8();
    let panel = figure.width() / 3;
    for k in 0..3 {
        let yellow = (k * panel..(k + 1) * panel)
            .flat_map(|x| (0..figure.height()).map(move |y| (x, y)))
            .filter(
                |&(x, y)| matches!(figure.get_pixel(x, y).0, [r, g, b, _] if r > 200 && g > 150 && b < 80),
            )
            .count();
        assert!(yellow > 500, "panel {k} has {yellow} yellow pixels: not drawn with the Duck's colours");
    }
    validate_gltf(&[&out.join("low.glb")]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// TextureCoordinateTest's materials are double-sided, and its grey backing plane faces away from the
/// front view: the demo's LOD material is double-sided too, so that the plane is drawn (single-sided,
/// it was culled: FLIP 0.31 for a LOD of the same ten triangles, 0.10 drawn). The Duck's stays
/// single-sided.
#[test]
fn a_demo_lod_is_double_sided_where_the_input_is() {
    let dir = scratch("material-double-sided");
    for (name, double_sided) in [("TextureCoordinateTest", true), ("Duck", false)] {
        let out = dir.join(name);
        let args = ["--target", "500", "--size", "128", "--render-size", "96", "-o", path(&out)];
        lodbake_ok(&[&["--quiet", "demo", "--input", path(&gltf_sample(name))][..], &args].concat());
        let root = glb_json(&out.join("low.glb"));
        assert_eq!(root["materials"][0]["doubleSided"].as_bool().unwrap_or(false), double_sided, "{name}");
        if double_sided {
            let report: Value =
                serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
            let summary = &report["levels"][0]["summary"];
            let flip = summary["flip_mean_without_map"].as_f64().unwrap();
            assert!(flip < 0.2, "{name}: FLIP {flip}: the backing plane is not drawn");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A recipe chooses what is baked beside the normal map: `material = false` leaves a textured input's
/// look out, `ao = true` adds ambient occlusion of the input, alone in the ORM map's red channel.
#[test]
fn a_recipe_turns_the_look_off_and_ambient_occlusion_on() {
    let dir = scratch("material-recipe");
    let recipe = format!(
        "[input]\nfile = {:?}\n[bake]\nsamples = 1\nmaterial = false\nao = true\n[render]\nsize = 64\n\
         azimuths_deg = [0]\n[[level]]\ntriangles = 300\nmap_size = 128\n[output]\ndir = \"out\"\nglb = \"low.glb\"\n",
        gltf_sample("Duck")
    );
    let file = dir.join("recipe.toml");
    std::fs::write(&file, recipe).unwrap();
    lodbake_ok(&["--quiet", "run", path(&file)]);
    let out = dir.join("out");
    let report: Value = serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let level = &report["levels"][0];
    assert_eq!(level["material_maps"], serde_json::json!({ "orm": "lod0_orm.png" }));
    let maps = &level["bake"]["maps"];
    assert_eq!((maps["ao"].as_bool(), maps["base_color"].as_bool()), (Some(true), Some(false)), "{maps}");
    let material = &glb_json(&out.join("low.glb"))["materials"][0];
    assert!(material["occlusionTexture"]["index"].is_u64(), "{material}");
    assert!(material["pbrMetallicRoughness"].get("metallicRoughnessTexture").is_none(), "{material}");
    // The Duck's neck and tail fold over its body: some texels are occluded, none beyond black.
    let orm = image::open(out.join("lod0_orm.png")).unwrap().to_rgb8();
    let darkest = orm.pixels().map(|p| p[0]).min().unwrap();
    assert!(darkest < 160, "the darkest occlusion texel is {darkest}");
    std::fs::remove_dir_all(&dir).unwrap();
}
