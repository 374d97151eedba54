//! End-to-end tests of `lodbake simplify`: the built binary on generated and real meshes.

use crate::common::{gltf_sample, json, lodbake, lodbake_ok, lodbake_threads, path, scratch, test_mesh};
use lodbake_procedural::{BumpySphere, ReliefPlane};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Runs `lodbake --json simplify ARGS`, expects success and returns the report.
fn simplify_json(args: &[&str]) -> Value {
    let mut all = vec!["--json", "simplify"];
    all.extend_from_slice(args);
    let output = lodbake_threads(&all, "2");
    assert!(output.status.success(), "{args:?}: {}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).unwrap()
}

fn sphere_file(dir: &Path, triangles: usize) -> PathBuf {
    let path = dir.join("sphere.glb");
    lodbake_io::save(&path, &BumpySphere::default().mesh(triangles)).unwrap();
    path
}

fn load(path: &Path) -> lodbake_mesh::Mesh {
    lodbake_io::load(path).unwrap().mesh
}

#[test]
fn sphere_simplifies_to_500_triangles_with_a_full_report() {
    let dir = scratch("target");
    let input = sphere_file(&dir, 100_000);
    let output = dir.join("low.glb");
    let report = simplify_json(&[input.to_str().unwrap(), "-o", output.to_str().unwrap(), "--target", "500"]);
    let level = &report["levels"][0]["simplify"];
    let triangles = level["output_triangles"].as_u64().unwrap();
    assert!((450..=500).contains(&triangles), "{level}");
    assert_eq!(level["input_triangles"], BumpySphere::default().mesh(100_000).triangle_count());
    assert_eq!(level["target_reached"], true);
    assert_eq!(level["sloppy_used"], false);
    let error_rel = level["error_rel"].as_f64().unwrap();
    let error_units = level["error_object_units"].as_f64().unwrap();
    assert!(error_rel > 1e-4 && error_rel < 0.05, "{level}");
    assert!(level["error_rel_meshopt"].as_f64().unwrap() > error_rel);
    assert!(error_units > 0.0 && level["seconds"].as_f64().unwrap() > 0.0);
    assert!(level["weld"]["tolerance_object_units"].as_f64().unwrap() > 0.0);
    let mesh = load(&output);
    assert_eq!(mesh.triangle_count() as u64, triangles);
    assert!(mesh.topology().is_closed_manifold());
    assert!(mesh.normals.is_some());
}

#[test]
fn output_is_byte_identical_across_runs_and_thread_counts() {
    let dir = scratch("determinism");
    let input = dir.join("plane.obj");
    lodbake_io::save(&input, &ReliefPlane::default().mesh(50_000)).unwrap();
    let mut files = Vec::new();
    for (run, threads) in [(0, "1"), (1, "2"), (2, "2")] {
        let output = dir.join(format!("out{run}.glb"));
        let args = ["simplify", input.to_str().unwrap(), "-o", output.to_str().unwrap(), "--ratio", "0.01"];
        assert!(lodbake_threads(&args, threads).status.success());
        files.push(std::fs::read(&output).unwrap());
    }
    assert!(files[0].len() > 1000);
    assert!(files[0] == files[1] && files[1] == files[2]);
}

#[test]
fn bad_targets_are_one_line_errors_and_write_nothing() {
    let dir = scratch("bad");
    let input = sphere_file(&dir, 2_000);
    let output = dir.join("never.glb");
    let (i, o) = (input.to_str().unwrap(), output.to_str().unwrap());
    for (flag, value, expected) in [
        ("--target", "0", "at least 1"),
        ("--target", "-5", "at least 1"),
        ("--target", "12.5", "whole number"),
        ("--ratio", "0", "ratio"),
        ("--ratio", "NaN", "ratio"),
        ("--ratio", "-0.1", "ratio"),
        ("--max-error", "-1", "maximum error"),
        ("--max-error", "inf", "maximum error"),
        ("--lods", "0.5,0", "at least 1"),
        ("--lods", "0.5,x", "whole number"),
    ] {
        crate::cli_args::refused(&["simplify", i, "-o", o, flag, value], expected, &[&output]);
    }
    let result = lodbake_threads(&["simplify", i, "-o", o, "--target", "5", "--ratio", "0.5"], "2");
    assert_eq!(result.status.code(), Some(2));
    let missing = dir.join("missing.obj");
    let result = lodbake_threads(&["simplify", missing.to_str().unwrap(), "-o", o, "--target", "5"], "2");
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("missing.obj"));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "only the input is there");
}

#[test]
fn a_target_above_the_input_passes_it_through_with_a_warning() {
    let dir = scratch("pass");
    let input = sphere_file(&dir, 2_000);
    let output = dir.join("same.glb");
    let report =
        simplify_json(&[input.to_str().unwrap(), "-o", output.to_str().unwrap(), "--target", "999999"]);
    let level = &report["levels"][0]["simplify"];
    assert_eq!(level["passed_through"], true);
    assert!(level["warnings"][0].as_str().unwrap().contains("passed through unchanged"));
    assert_eq!(load(&output), load(&input));
}

#[test]
fn lod_chains_write_one_file_per_level_or_one_glb() {
    let dir = scratch("lods");
    let input = sphere_file(&dir, 50_000);
    let obj = dir.join("chain.obj");
    let report =
        simplify_json(&[input.to_str().unwrap(), "-o", obj.to_str().unwrap(), "--lods", "0.25,0.05,500"]);
    let levels = report["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 3);
    let mut previous = usize::MAX;
    let mut accumulated = 0.0;
    for (k, level) in levels.iter().enumerate() {
        let path = dir.join(format!("chain_lod{k}.obj"));
        assert_eq!(level["output"].as_str().unwrap(), path.to_str().unwrap());
        let triangles = load(&path).triangle_count();
        assert!(triangles < previous);
        previous = triangles;
        let level_accumulated = level["simplify"]["accumulated_error_object_units"].as_f64().unwrap();
        assert!(level_accumulated > accumulated);
        accumulated = level_accumulated;
    }
    assert!((450..=500).contains(&previous));
    assert!(!obj.exists());

    let glb = dir.join("chain.glb");
    let report = simplify_json(&[input.to_str().unwrap(), "-o", glb.to_str().unwrap(), "--lods", "0.1,200"]);
    assert_eq!(report["levels"].as_array().unwrap().len(), 2);
    // The nodes of the scene a viewer opens place LOD0 (the finest); the others are MSFT_lod levels.
    assert_eq!(
        load(&glb).triangle_count() as u64,
        report["levels"][0]["simplify"]["output_triangles"].as_u64().unwrap()
    );
}

#[test]
fn real_and_creased_meshes_simplify_to_500_triangles() {
    let dir = scratch("real");
    for name in ["nefertiti-10k.ply", "spot.obj", "square-torus.ply"] {
        let input = test_mesh(name);
        let output = dir.join(format!("{name}.glb"));
        let report =
            simplify_json(&[input.to_str().unwrap(), "-o", output.to_str().unwrap(), "--target", "500"]);
        let level = &report["levels"][0]["simplify"];
        let triangles = level["output_triangles"].as_u64().unwrap();
        assert!((450..=500).contains(&triangles), "{name}: {level}");
        assert!(level["error_rel"].as_f64().unwrap() < 0.05, "{name}: {level}");
        let mesh = load(&output);
        assert_eq!(mesh.validate().unwrap().degenerate_triangles, 0);
    }
}

/// `--geometry-only` welds the Duck's UV seams away: the LOD (for a new atlas) is one closed shell with
/// fewer vertices than the seam-keeping one at the same count, and has no UVs; a `.glb` output, which
/// keeps every primitive with its material, is refused with both named.
#[test]
fn geometry_only_welds_seams_away_and_is_refused_for_a_glb() {
    let dir = scratch("geometry-only");
    let input = gltf_sample("Duck");
    let input = input.to_str().unwrap();
    let info = |file: &Path| json(&lodbake_ok(&["--json", "info", file.to_str().unwrap()]));
    let (seams, welded) = (dir.join("seams.ply"), dir.join("welded.ply"));
    simplify_json(&[input, "-o", seams.to_str().unwrap(), "--target", "100"]);
    let report =
        simplify_json(&[input, "-o", welded.to_str().unwrap(), "--target", "100", "--geometry-only"]);
    assert_eq!(report["extras"]["geometry_only"], true);
    let (kept, weld) = (info(&seams), info(&welded));
    assert_eq!((kept["triangles"].as_u64(), weld["triangles"].as_u64()), (Some(100), Some(100)));
    assert!(
        weld["vertices"].as_u64() < kept["vertices"].as_u64(),
        "{} vs {}",
        weld["vertices"],
        kept["vertices"]
    );
    assert_eq!(weld["attributes"], serde_json::json!(["POSITION", "NORMAL"]));
    let topology = &weld["topology"];
    assert_eq!(
        (topology["boundary_edges"].as_u64(), topology["connected_components"].as_u64()),
        (Some(0), Some(1))
    );

    let glb = dir.join("refused.glb");
    let run =
        lodbake(&["simplify", input, "-o", glb.to_str().unwrap(), "--target", "100", "--geometry-only"]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("refused.glb") && stderr.contains("--geometry-only"), "{stderr}");
    assert!(!glb.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A glTF written as one mesh (PLY) by `simplify`, `tangents` or `uv` loses what a PLY cannot hold: a
/// warning names each thing, and `--strict` refuses, writing nothing. The Duck loses its material (its
/// textured colour) and nothing else, and is warned of that once.
#[test]
fn single_mesh_outputs_warn_of_what_they_do_not_hold() {
    let dir = scratch("simplify-dropped");
    let output = dir.join("out.ply");
    let (colours, monster, duck) =
        (gltf_sample("BoxVertexColors"), gltf_sample("Monster"), gltf_sample("Duck"));
    let warnings = |run: &std::process::Output| -> Vec<String> {
        let stderr = String::from_utf8_lossy(&run.stderr);
        stderr.lines().filter(|l| l.starts_with("lodbake: warning: ")).map(str::to_string).collect()
    };
    let run = lodbake(&["simplify", path(&colours), "-o", path(&output), "--ratio", "1"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let said = warnings(&run);
    assert!(
        said.len() == 2
            && said.iter().all(|w| w.contains("BoxVertexColors.gltf"))
            && said[0].contains("COLOR_0")
            && said[1].contains("materials"),
        "{said:?}"
    );
    std::fs::remove_file(&output).unwrap();
    let run = lodbake(&["simplify", path(&monster), "-o", path(&output), "--ratio", "0.5", "--strict"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.trim().lines().count() == 1 && stderr.contains("--strict") && stderr.contains("skins"),
        "{stderr}"
    );
    assert!(!output.exists(), "nothing written");
    let run = lodbake(&["simplify", path(&duck), "-o", path(&output), "--ratio", "0.5"]);
    let said = warnings(&run);
    assert!(run.status.success() && said.len() == 1 && said[0].contains("materials"), "{said:?}");
    std::fs::remove_file(&output).unwrap();
    let run = lodbake(&["uv", path(&duck), "-o", path(&output)]);
    let said = warnings(&run);
    assert!(run.status.success() && said.len() == 1 && said[0].contains("materials"), "{said:?}");
    std::fs::remove_file(&output).unwrap();
    let run = lodbake(&["tangents", path(&monster), "-o", path(&output), "--strict"]);
    assert_eq!(run.status.code(), Some(2), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(!output.exists(), "nothing written");
    let run = lodbake(&["uv", path(&colours), "-o", path(&output), "--force"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(warnings(&run).iter().any(|w| w.contains("COLOR_0")), "{:?}", warnings(&run));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The Monster (884 triangles, skinned, read in the pose a viewer draws) taken to 500: its kept
/// topology shortens one thin spike, which puts it past the 5% bound by its largest distance, but it
/// is one closed piece and nearer than any proxy everywhere else, so the rule keeps it (the proxy's
/// blocks for legs drew at twice the FLIP). The proxies it built to weigh that are listed, none taken.
#[test]
fn auto_proxy_keeps_a_closed_topology_that_no_proxy_is_nearer_than_overall() {
    let dir = scratch("auto-proxy-monster");
    let output = dir.join("monster.ply");
    let report = simplify_json(&[
        gltf_sample("Monster").to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--target",
        "500",
        "--auto-proxy",
    ]);
    let source = &report["lod_source"];
    assert_eq!(source["source"], "keep_topology", "{source}");
    assert!(report["proxy"].is_null());
    let measured = |which: &str| source[which].as_f64().unwrap_or_else(|| panic!("no {which} in {source}"));
    let (kept, proxy) = (measured("keep_topology_hausdorff_rel"), measured("proxy_hausdorff_rel"));
    let (kept_rms, proxy_rms) = (measured("keep_topology_rms_rel"), measured("proxy_rms_rel"));
    // The case the rule is for: past the bound and farther at most, nearer by the RMS distance.
    assert!(kept > 0.05 && proxy < kept, "kept {kept}, proxy {proxy}");
    assert!(kept_rms < proxy_rms, "kept RMS {kept_rms}, proxy {proxy_rms}");
    assert!(source["reason"].as_str().unwrap().contains("one closed piece"), "{source}");
    let candidates = source["proxy_candidates"].as_array().unwrap();
    assert_eq!(candidates.len(), 4, "{candidates:?}");
    assert!(candidates.iter().all(|c| c["chosen"] == false), "{candidates:?}");
    let info = json(&lodbake_ok(&["--json", "info", output.to_str().unwrap()]));
    let triangles = info["triangles"].as_u64().unwrap();
    assert!((450..=550).contains(&triangles), "{triangles} triangles");
    assert_eq!(info["topology"]["boundary_edges"], 0, "{}", info["topology"]);
    assert_eq!(info["topology"]["connected_components"], 1, "{}", info["topology"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 14: the 2CylinderEngine's parts stop the topology-keeping simplifier far above 500 triangles;
/// `--auto-proxy` (the pipeline's rule) then simplifies the remeshing proxy, which reaches the target
/// within 10% as one closed shell, and says why. The Duck keeps its own topology. A proxy resolution out
/// of range is refused before the input is read, and so are options that the rule or the proxy would
/// not honour.
#[test]
fn auto_proxy_remeshes_the_engine_and_keeps_the_duck() {
    let dir = scratch("auto-proxy");
    // BrainStem's kept topology reaches 500 triangles with an error estimate under the 5% bound, but
    // its many small parts collapse away: the measured Hausdorff distance sends it to the proxy.
    for (name, source) in [("2CylinderEngine", "proxy"), ("Duck", "keep_topology"), ("BrainStem", "proxy")] {
        let output = dir.join(format!("{name}.ply"));
        let input = gltf_sample(name);
        let report = simplify_json(&[
            input.to_str().unwrap(),
            "-o",
            output.to_str().unwrap(),
            "--target",
            "500",
            "--auto-proxy",
        ]);
        assert_eq!(report["lod_source"]["source"], source, "{name}: {}", report["lod_source"]);
        assert_eq!(report["proxy"].is_object(), source == "proxy");
        let info = json(&lodbake_ok(&["--json", "info", output.to_str().unwrap()]));
        let triangles = info["triangles"].as_u64().unwrap();
        assert!((450..=550).contains(&triangles), "{name}: {triangles} triangles");
        let measured = |which: &str| report["lod_source"][which].as_f64();
        let compared = json(&lodbake_ok(&[
            "--json",
            "compare",
            "--meshes",
            input.to_str().unwrap(),
            output.to_str().unwrap(),
        ]));
        let chosen =
            measured(if source == "proxy" { "proxy_hausdorff_rel" } else { "keep_topology_hausdorff_rel" })
                .unwrap_or_else(|| panic!("{name}: no measured distance in {}", report["lod_source"]));
        // The choice's 20 000 samples a side against compare's 200 000, drawn apart (not a subset of
        // them): mostly under, by up to 15%, and over by a little where its samples land nearer a
        // tip than compare's do (the engine's proxy once: 0.0881 against 0.0877).
        let hausdorff = compared["hausdorff_rel"].as_f64().unwrap();
        assert!(chosen <= hausdorff * 1.02 && chosen > 0.85 * hausdorff, "{name}: {chosen} vs {hausdorff}");
        if name == "BrainStem" {
            let kept = measured("keep_topology_hausdorff_rel").unwrap();
            assert!(kept > 0.2 && chosen < 0.5 * kept, "{name}: kept {kept}, proxy {chosen}");
        }
        let candidates = report["lod_source"]["proxy_candidates"].as_array().unwrap();
        if source == "proxy" {
            // Every resolution is built and listed in order; the one taken is the closest of those that
            // reached the target by the geometric mean of its largest and RMS distances, and its
            // distances are the choice's.
            let resolutions: Vec<u64> =
                candidates.iter().map(|c| c["resolution"].as_u64().unwrap()).collect();
            assert_eq!(resolutions, [128, 64, 48, 32], "{name}");
            let reached: Vec<&Value> = candidates.iter().filter(|c| c["target_reached"] == true).collect();
            let taken: Vec<&Value> = candidates.iter().filter(|c| c["chosen"] == true).collect();
            assert_eq!(taken.len(), 1, "{name}: {candidates:?}");
            assert_eq!(taken[0]["hausdorff_rel"].as_f64(), Some(chosen), "{name}");
            assert_eq!(taken[0]["rms_rel"].as_f64(), measured("proxy_rms_rel"), "{name}");
            assert_eq!(taken[0]["resolution"], report["proxy"]["resolution"], "{name}");
            let rank =
                |c: &Value| (c["hausdorff_rel"].as_f64().unwrap() * c["rms_rel"].as_f64().unwrap()).sqrt();
            for c in &reached {
                assert!(rank(c) >= rank(taken[0]), "{name}: {c} closer than {}", taken[0]);
            }
            for c in candidates.iter().filter(|c| c["target_reached"] == false) {
                assert!(
                    c["triangles"].as_u64().unwrap() > 550
                        && c["hausdorff_rel"].is_null()
                        && c["rms_rel"].is_null(),
                    "{name}: {c}"
                );
            }
        } else {
            assert!(candidates.is_empty(), "{name}: {candidates:?}");
        }
        if source == "proxy" {
            // Fitted from the shell onto the parts: without the fit the engine's proxy was 13.2% of
            // the diagonal away and BrainStem's 7.6%.
            let fit = &report["levels"][0]["simplify"];
            let (before, after) =
                (fit["fit_rms_before_rel"].as_f64().unwrap(), fit["fit_rms_after_rel"].as_f64().unwrap());
            assert!(after > 0.0 && after < 0.6 * before, "{name}: fit RMS {before} -> {after}");
            let bound = if name == "BrainStem" { 0.045 } else { 0.10 };
            assert!(chosen < bound, "{name}: the proxy {chosen} of the diagonal away");
            let topology = &info["topology"];
            assert_eq!(topology["boundary_edges"], 0, "{name}: {topology}");
            assert_eq!(topology["non_manifold_edges"], 0, "{name}: {topology}");
            assert_eq!(topology["connected_components"], 1, "{name}: {topology}");
        }
    }
    let input = gltf_sample("Duck");
    let refused = dir.join("refused.ply");
    let run = lodbake(&[
        "simplify",
        input.to_str().unwrap(),
        "-o",
        refused.to_str().unwrap(),
        "--target",
        "500",
        "--proxy",
        "--proxy-resolution",
        "4",
    ]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--proxy-resolution"));
    assert!(!refused.exists());
    // --proxy fits its shell onto the input with the pipeline's 3 passes unless told otherwise.
    let proxied = dir.join("proxied.ply");
    for (passes, fitted) in [(None, true), (Some("0"), false), (Some("1"), true)] {
        let mut args =
            vec![input.to_str().unwrap(), "-o", proxied.to_str().unwrap(), "--target", "500", "--proxy"];
        args.extend(passes.map(|n| ["--fit-passes", n]).into_iter().flatten());
        let report = simplify_json(&args);
        let expected_passes = passes.map_or(3, |n| n.parse().unwrap());
        assert_eq!(report["extras"]["fit_passes"], expected_passes, "{passes:?}");
        let fit = &report["levels"][0]["simplify"];
        let after = fit["fit_rms_after_rel"].as_f64().unwrap();
        assert_eq!(
            after > 0.0 && after < fit["fit_rms_before_rel"].as_f64().unwrap(),
            fitted,
            "{passes:?}: {fit}"
        );
    }
    // The rule and the proxy run with settings of their own: an option they would not honour is
    // refused, not dropped, even when it is given its default value.
    let i = input.to_str().unwrap();
    let o = refused.to_str().unwrap();
    for (rule, option) in [
        ("--auto-proxy", &["--fit-passes", "0"][..]),
        ("--auto-proxy", &["--keep-positions"][..]),
        ("--auto-proxy", &["--regularize", "adaptive"][..]),
        ("--auto-proxy", &["--uv-weight", "2"][..]),
        ("--auto-proxy", &["--prune"][..]),
        ("--proxy", &["--prune-smaller-than", "0.1"][..]),
    ] {
        let run = lodbake(&[&["simplify", i, "-o", o, "--target", "500", rule][..], option].concat());
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{rule} {option:?}: {stderr}");
        assert!(
            stderr.contains("cannot be used with") && stderr.contains(option[0]),
            "{rule} {option:?}: {stderr}"
        );
        assert!(!refused.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
