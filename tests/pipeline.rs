//! End-to-end tests of `lodbake run`: a small recipe (a 50k-triangle bumpy sphere to 500 triangles with
//! a 256^2 map) writes every output, each parses, the normal map brings the detail back (FLIP at most
//! half, SSIM higher), two runs with 1 and 2 threads write the same bytes, and bad recipes exit 2 with
//! the line of the problem.

use crate::common::{command, files, kill_points, leftovers, scratch, test_mesh};
use std::path::Path;

const SMALL_RECIPE: &str = r#"
[input]
generator = "bumpy-sphere"
triangles = 50000

[bake]
samples = 4

[render]
size = 192
azimuths_deg = [0, 120, 240]

[[level]]
triangles = 500
map_size = 256

[output]
dir = "out"
glb = "low.glb"
"#;

/// Runs `lodbake run` on `recipe` (written into `dir`) with `threads` rayon threads.
fn run_recipe(dir: &Path, recipe: &str, threads: &str) -> std::process::Output {
    let path = dir.join("recipe.toml");
    std::fs::write(&path, recipe).unwrap();
    command().args(["--quiet", "run"]).arg(&path).env("RAYON_NUM_THREADS", threads).output().unwrap()
}

#[test]
fn a_small_recipe_writes_every_output_the_map_halves_flip_and_runs_are_byte_identical() {
    let first = scratch("first");
    let result = run_recipe(&first, SMALL_RECIPE, "2");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "lodbake run failed: {stderr}");
    let out = first.join("out");

    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["recipe"], "recipe");
    assert!(report.get("timings").is_none(), "timings are off by default");
    let input_triangles = report["input"]["triangles"].as_u64().unwrap();
    assert!((49_000..=51_000).contains(&input_triangles), "{input_triangles}");
    let level = &report["levels"][0];
    let triangles = level["triangles"].as_u64().unwrap();
    assert!((450..=500).contains(&triangles), "{triangles} triangles for a target of 500");
    for key in ["simplify", "atlas", "tangents", "bake", "geometric_error", "views", "summary"] {
        assert!(!level[key].is_null(), "levels[0].{key} missing");
    }
    assert_eq!(level["views"].as_array().unwrap().len(), 3);

    // The normal map must bring the detail back.
    let s = &level["summary"];
    let (flip_plain, flip_mapped) =
        (s["flip_mean_without_map"].as_f64().unwrap(), s["flip_mean_with_map"].as_f64().unwrap());
    let (ssim_plain, ssim_mapped) =
        (s["ssim_without_map"].as_f64().unwrap(), s["ssim_with_map"].as_f64().unwrap());
    assert!(flip_mapped <= 0.5 * flip_plain, "FLIP with map {flip_mapped} vs without {flip_plain}");
    assert!(ssim_mapped > ssim_plain, "SSIM with map {ssim_mapped} vs without {ssim_plain}");
    let hausdorff = s["hausdorff_rel"].as_f64().unwrap();
    assert!(hausdorff > 0.0 && hausdorff < 0.05, "Hausdorff {hausdorff} of the diagonal");

    // Every file the report names exists and decodes; the GLB holds the level with its normal map.
    let mut pngs: Vec<String> = report["original_renders"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    pngs.push(report["figure"].as_str().unwrap().to_string());
    pngs.push(level["normal_map"].as_str().unwrap().to_string());
    pngs.push(level["height_map"].as_str().unwrap().to_string());
    for view in level["views"].as_array().unwrap() {
        for side in ["without_map", "with_map"] {
            for key in ["render", "flip_heat_map"] {
                pngs.push(view[side][key].as_str().unwrap().to_string());
            }
        }
    }
    for name in &pngs {
        let image = image::open(out.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(image.width() >= 16 && image.height() >= 16, "{name}");
    }
    let normal = image::open(out.join(level["normal_map"].as_str().unwrap())).unwrap();
    assert_eq!((normal.width(), normal.height()), (256, 256));
    let asset = lodbake_io::load_asset(&out.join("low.glb")).unwrap();
    assert_eq!(asset.mesh.triangle_count() as u64, triangles);
    assert!(asset.mesh.tangents.is_some() && asset.mesh.uvs.is_some());
    assert_eq!(
        asset.normal_map.unwrap().to_rgb8(),
        normal.to_rgb8(),
        "the GLB embeds the normal map written"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("data:image/png;base64,").count(), pngs.len(), "report.html inlines every image");

    // Same recipe, one thread instead of two: the same files, byte for byte.
    let second = scratch("second");
    let result = run_recipe(&second, SMALL_RECIPE, "1");
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let (a, b) = (files(&out), files(&second.join("out")));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{name} differs between RAYON_NUM_THREADS=2 and 1");
    }
    assert!(!a.keys().any(|n| n.contains(".tmp")), "no temporary file left: {:?}", a.keys());
    std::fs::remove_dir_all(&first).unwrap();
    std::fs::remove_dir_all(&second).unwrap();
}

#[test]
fn a_recipe_with_an_unknown_key_exits_2_naming_its_line_and_writes_nothing() {
    let dir = scratch("unknown-key");
    let recipe = SMALL_RECIPE.replace("samples = 4", "samples = 4\nsmooth = true");
    let result = run_recipe(&dir, &recipe, "2");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("recipe.toml:8:1: unknown field `smooth`"), "{stderr}");
    assert!(!dir.join("out").exists(), "nothing is written for a bad recipe");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_input_file_exits_2_naming_the_file() {
    let dir = scratch("missing-input");
    let recipe =
        SMALL_RECIPE.replace("generator = \"bumpy-sphere\"\ntriangles = 50000", "file = \"nowhere.obj\"");
    let result = run_recipe(&dir, &recipe, "2");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("nowhere.obj"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A demo small enough to be killed 20 times in CI: the 10k-triangle Nefertiti to 200 triangles, a 256^2
/// map, 64 px renders.
fn small_demo(out: &Path, samples: &str) -> std::process::Command {
    let mut command = command();
    command
        .args(["--quiet", "demo", "--input"])
        .arg(test_mesh("nefertiti-10k.ply"))
        .args(["--target", "200", "--size", "256", "--samples", samples, "--render-size", "64", "-o"])
        .arg(out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    command
}

#[test]
fn a_demo_killed_at_20_points_leaves_the_old_folder_or_the_new_one_each_complete() {
    const TRIES: u32 = 20;
    let dir = scratch("killed");
    let out = dir.join("demo");
    let start = std::time::Instant::now();
    assert!(small_demo(&out, "1").status().unwrap().success());
    let full = start.elapsed();
    // The folder is one set: its manifest lists every file, the report lists the others.
    let current = lodbake_io::verify_folder(&out).unwrap_or_else(|e| panic!("after a full demo: {e}"));
    let listed: Vec<&str> = current.files.iter().map(|f| f.name.as_str()).collect();
    for name in ["low.glb", "lod0_normal.png", "figure.png", "report.json", "report.html"] {
        assert!(listed.contains(&name), "{name} not in the manifest {listed:?}");
    }
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(
        report["files"].as_array().unwrap().len(),
        listed.len() - 2,
        "report.json lists all but itself and report.html"
    );

    // The other set (2 samples), made once in full, then the first again: each try writes the set the
    // folder does not hold, so a kill that lands after the swap but before the process exits (which leaves
    // the new set, complete too) is told apart from a mix. A set is known by its files but the reports,
    // which hold the demo's clock readings (verify_folder has checked them against the manifest).
    let set_of = |manifest: &lodbake_io::Manifest| -> Vec<(String, String)> {
        let with_clock = ["report.json", "report.html"];
        let files = manifest.files.iter().filter(|f| !with_clock.contains(&f.name.as_str()));
        files.map(|f| (f.name.clone(), f.sha256.clone())).collect()
    };
    let mut current = set_of(&current);
    assert!(small_demo(&out, "2").status().unwrap().success());
    let other =
        set_of(&lodbake_io::verify_folder(&out).unwrap_or_else(|e| panic!("after the second demo: {e}")));
    assert!(other != current, "both demos wrote the same set: a kill after the swap would go unseen");
    assert!(small_demo(&out, "1").status().unwrap().success());
    assert!(
        set_of(&lodbake_io::verify_folder(&out).unwrap()) == current,
        "the first demo is not reproducible"
    );
    let sets = [(current.clone(), "1"), (other, "2")];

    let mut killed = 0;
    for at in kill_points(TRIES, full) {
        let (new, samples) = sets.iter().find(|(set, _)| *set != current).unwrap();
        let mut child = small_demo(&out, samples).spawn().unwrap();
        std::thread::sleep(at);
        let finished = match child.try_wait().unwrap() {
            Some(status) => {
                assert!(status.success(), "the demo failed on its own");
                true
            }
            None => {
                child.kill().unwrap();
                child.wait().unwrap();
                killed += 1;
                false
            }
        };
        // Whatever the instant, the folder is a complete set: the old one, or the new one when the demo had
        // finished or was killed after its swap.
        let now = set_of(
            &lodbake_io::verify_folder(&out).unwrap_or_else(|e| panic!("killed at {at:?} of {full:?}: {e}")),
        );
        if finished {
            assert!(now == *new, "finished at {at:?} of {full:?}: not the new set");
        } else {
            assert!(
                now == current || now == *new,
                "killed at {at:?} of {full:?}: neither the old set nor the new"
            );
        }
        current = now;
    }
    assert!(killed >= TRIES / 2, "only {killed} of {TRIES} kills landed on a running demo");
    // The next run removes what the killed ones staged.
    assert!(small_demo(&out, "1").status().unwrap().success());
    assert_eq!(leftovers(&dir), Vec::<String>::new(), "staging left by killed demos");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A flat asset seen edge-on shows nothing in either render (TextureTransformTest's quads from the side):
/// the demo still completes, such a view scores as identical with no foreground, and the level's means
/// are over the views that show something.
#[test]
fn a_flat_asset_seen_edge_on_is_left_out_of_the_means() {
    let dir = scratch("edge-on");
    let out = dir.join("demo");
    let input = crate::common::gltf_sample("TextureTransformTest");
    let status = command()
        .args(["--quiet", "demo", "--input"])
        .arg(&input)
        .args(["--target", "500", "--size", "128", "--samples", "1", "--render-size", "64", "-o"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let level = &report["levels"][0];
    let views = level["views"].as_array().unwrap();
    let (empty, seen): (Vec<_>, Vec<_>) =
        views.iter().partition(|v| v["with_map"]["detail"]["foreground_pixels"] == 0);
    assert!(
        !empty.is_empty() && !seen.is_empty(),
        "{} empty, {} seen of {}",
        empty.len(),
        seen.len(),
        views.len()
    );
    let mean =
        seen.iter().map(|v| v["with_map"]["flip_mean"].as_f64().unwrap()).sum::<f64>() / seen.len() as f64;
    let summary = level["summary"]["flip_mean_with_map"].as_f64().unwrap();
    assert!((summary - mean).abs() < 1e-12, "summary {summary}, mean of the seen views {mean}");
    std::fs::remove_dir_all(&dir).unwrap();
}
