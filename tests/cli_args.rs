//! Every subcommand refuses a bad argument with exit status 2 and one line naming the option, BEFORE
//! any work: the inputs named here do not exist (so an error about the argument, not the missing file,
//! shows the argument was checked first) and no output appears. Also: stderr that cannot be written
//! (`2>/dev/full`) loses the messages, never the run.

use crate::common::{command, lodbake, path, scratch};
use std::path::Path;
use std::process::Stdio;

/// Asserts that `lodbake args` exited 2 with one `lodbake: error:` line containing `expected`, and
/// that none of `outputs` exists.
pub(crate) fn refused(args: &[&str], expected: &str, outputs: &[&Path]) {
    let run = lodbake(args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "lodbake {args:?}: {stderr}");
    let line = stderr.trim_end();
    assert!(!line.contains('\n') && !line.contains("panicked"), "lodbake {args:?}: {stderr}");
    assert!(line.contains(expected), "lodbake {args:?}: expected {expected:?} in {line}");
    for output in outputs {
        assert!(!output.exists(), "lodbake {args:?} wrote {}", output.display());
    }
}

#[test]
fn generate_checks_the_count_and_the_format_first() {
    let dir = scratch("args-generate");
    let out = dir.join("g.ply");
    refused(&["generate", "bumpy-sphere", "--triangles", "1", "-o", path(&out)], "--triangles = 1", &[&out]);
    let stl = dir.join("g.stl");
    refused(
        &["generate", "bumpy-sphere", "--triangles", "100", "-o", path(&stl)],
        "unsupported extension",
        &[&stl],
    );
    let gltf = dir.join("g.gltf");
    refused(&["generate", "relief-plane", "-o", path(&gltf)], "writing .gltf is not supported", &[&gltf]);
}

#[test]
fn info_names_a_file_it_cannot_read() {
    let dir = scratch("args-info");
    refused(&["info", path(&dir.join("none.ply"))], "none.ply", &[]);
    refused(&["info", path(&dir.join("mesh.stl"))], "unsupported extension .stl", &[]);
}

#[test]
fn simplify_checks_targets_and_the_format_first() {
    let dir = scratch("args-simplify");
    let (input, out) = (dir.join("none.ply"), dir.join("out.ply"));
    let (i, o) = (path(&input), path(&out));
    refused(
        &["simplify", i, "-o", o, "--lods", "1e30"],
        "--lods = 1000000000000000000000000000000 is outside",
        &[&out],
    );
    refused(&["simplify", i, "-o", o, "--target", "1e30"], "--target", &[&out]);
    refused(&["simplify", i, "-o", o, "--target", "200000000"], "--target = 200000000 is outside", &[&out]);
    refused(&["simplify", i, "-o", o, "--ratio", "nan"], "--ratio", &[&out]);
    let lods = vec!["0.5"; 17].join(",");
    refused(&["simplify", i, "-o", o, "--lods", &lods], "--lods (levels) = 17", &[&out]);
    refused(&["simplify", i, "-o", o, "--target", "500", "--uv-weight", "inf"], "UV weight", &[&out]);
    let stl = dir.join("out.stl");
    refused(&["simplify", i, "-o", path(&stl), "--target", "500"], "unsupported extension", &[&stl]);
}

#[test]
fn uv_checks_its_output_formats_and_resolution_first() {
    let dir = scratch("args-uv");
    let input = path_of(&dir, "none.ply");
    let stl = dir.join("out.stl");
    refused(&["uv", &input, "-o", path(&stl)], "out.stl: unsupported extension .stl", &[&stl]);
    let (out, preview) = (dir.join("out.glb"), dir.join("atlas.jpg"));
    refused(&["uv", &input, "-o", path(&out), "--preview", path(&preview)], "name the file .png", &[&out]);
    refused(&["uv", &input, "-o", path(&out), "--resolution", "0"], "--resolution = 0 is outside", &[&out]);
    refused(&["uv", &input, "-o", path(&out), "--padding", "600"], "--padding = 600", &[&out]);
}

#[test]
fn tangents_refuse_obj_output_first() {
    let dir = scratch("args-tangents");
    let out = dir.join("out.obj");
    refused(
        &["tangents", &path_of(&dir, "none.glb"), "-o", path(&out)],
        "OBJ cannot store tangents",
        &[&out],
    );
}

#[test]
fn bake_checks_sizes_samples_and_distances_first() {
    let dir = scratch("args-bake");
    let (high, low, out) = (path_of(&dir, "none.ply"), path_of(&dir, "none.glb"), dir.join("out.glb"));
    let base = ["bake", "--high", high.as_str(), "--low", low.as_str(), "-o", path(&out)];
    let with = |extra: &[&'static str]| [&base[..], extra].concat();
    refused(&with(&["--samples", "65"]), "--samples = 65 is outside [1, 64]", &[&out]);
    refused(&with(&["--size", "0"]), "--size = 0 is outside", &[&out]);
    refused(&with(&["--cage", "nan"]), "--cage = NaN is not a finite number", &[&out]);
    refused(&with(&["--max-distance", "inf"]), "--max-distance = inf", &[&out]);
    let png = dir.join("out.png");
    refused(
        &["bake", "--high", &high, "--low", &low, "-o", path(&png)],
        "unsupported extension .png",
        &[&png],
    );
    let obj = dir.join("out.obj");
    refused(&["bake", "--high", &high, "--low", &low, "-o", path(&obj)], "the bake writes a .glb", &[&obj]);
}

/// `--cage 1e30` is finite, but far beyond the mesh: refused once the low mesh's size is known, before
/// the bake and before any file is written.
#[test]
fn bake_refuses_a_cage_beyond_the_low_mesh() {
    let dir = scratch("args-bake-cage");
    let (high, low) = crate::bake::relief_files(&dir);
    let out = dir.join("out.glb");
    let normal = dir.join("out_normal.png");
    let args = ["bake", "--high", path(&high), "--low", path(&low), "-o", path(&out), "--size", "64"];
    refused(&[&args[..], &["--cage", "1e30"]].concat(), "--cage", &[&out, &normal]);
    refused(&[&args[..], &["--max-distance", "100"]].concat(), "--max-distance", &[&out, &normal]);
}

#[test]
fn render_and_figure_check_angles_shininess_sizes_and_views_first() {
    let dir = scratch("args-render");
    let input = path_of(&dir, "none.glb");
    let out = dir.join("r.png");
    let view0 = dir.join("r_view0.png");
    let o = path(&out);
    for (option, value, expected) in [
        ("--elevation", "90", "--elevation = 90 is outside [-89, 89]"),
        ("--elevation", "nan", "--elevation = NaN"),
        ("--azimuth", "inf", "--azimuth = inf"),
        ("--shininess", "nan", "--shininess = NaN"),
        ("--shininess", "0", "--shininess = 0"),
        ("--size", "16384", "--size = 16384 is outside [16, 8192]"),
        ("--views", "100000", "--views = 100000 is outside [1, 360]"),
        ("--views", "0", "--views = 0"),
    ] {
        refused(&["render", &input, "-o", o, option, value], expected, &[&out, &view0]);
    }
    // A light direction is parsed by clap, whose usage error spans several lines: exit 2 all the same.
    let run = lodbake(&["render", &input, "-o", o, "--light", "1e30,1e30,1e30"]);
    assert_eq!(run.status.code(), Some(2), "{}", String::from_utf8_lossy(&run.stderr));
    refused(
        &["render", &input, "-o", o, "--views", "5", "--size", "8192"],
        "over the limit",
        &[&out, &view0],
    );
    let jpg = dir.join("r.jpg");
    refused(&["render", &input, "-o", path(&jpg)], "name the file .png", &[&jpg]);
    let fig = dir.join("fig.png");
    refused(
        &["figure", &input, &input, "-o", path(&fig), "--elevation", "-90"],
        "--elevation = -90",
        &[&fig],
    );
    refused(&["figure", &input, &input, "-o", path(&fig), "--azimuth", "nan"], "--azimuth = NaN", &[&fig]);
}

#[test]
fn compare_checks_its_numbers_and_heat_map_name_first() {
    let dir = scratch("args-compare");
    let (a, b) = (path_of(&dir, "a.png"), path_of(&dir, "b.png"));
    let heat = dir.join("heat.png");
    refused(
        &["compare", &a, &b, "--pixels-per-degree", "nan", "--heatmap", path(&heat)],
        "--pixels-per-degree",
        &[&heat],
    );
    let heat_bmp = dir.join("heat.bmp");
    refused(&["compare", &a, &b, "--heatmap", path(&heat_bmp)], "name the file .png", &[&heat_bmp]);
    let (m1, m2) = (path_of(&dir, "a.ply"), path_of(&dir, "b.ply"));
    refused(
        &["compare", "--meshes", &m1, &m2, "--samples", "100000000"],
        "--samples = 100000000 is outside",
        &[],
    );
    refused(&["compare", "--meshes", &m1, &m2, "--samples", "0"], "--samples = 0", &[]);
}

#[test]
fn demo_refuses_bad_numbers_before_writing_anything() {
    let dir = scratch("args-demo");
    let out = dir.join("demo");
    let o = path(&out);
    refused(&["demo", "-o", o, "--samples", "100000"], "--samples = 100000 is outside [1, 64]", &[&out]);
    refused(&["demo", "-o", o, "--render-size", "0"], "--render-size = 0", &[&out]);
    refused(&["demo", "-o", o, "--size", "20000"], "--size = 20000", &[&out]);
    refused(&["demo", "-o", o, "--target", "0"], "--target = 0", &[&out]);
    refused(&["demo", "-o", o, "--input", &path_of(&dir, "none.ply")], "none.ply", &[&out]);
}

#[test]
fn run_refuses_a_recipe_out_of_the_limits_naming_its_line() {
    let dir = scratch("args-run");
    let recipe = dir.join("r.toml");
    let out = dir.join("out");
    let text = |extra: &str| {
        format!(
            "[input]\ngenerator = \"bumpy-sphere\"\ntriangles = 5000\n{extra}\n[[level]]\ntriangles = 100\n\
             map_size = 64\n[output]\ndir = \"out\"\n"
        )
    };
    for (extra, expected) in [
        ("[bake]\nsamples = 65", "r.toml:5:11: `samples` = 65 is outside [1, 64]"),
        ("[render]\nelevation_deg = 90", "r.toml:5:17: `elevation_deg` = 90 is outside [-89, 89]"),
        ("[render]\nazimuths_deg = [0, nan]", "r.toml:5:16: `azimuths_deg` = NaN"),
        ("[render]\nsize = 8", "r.toml:5:8: `size` = 8 is outside [16, 8192]"),
    ] {
        std::fs::write(&recipe, text(extra)).unwrap();
        refused(&["run", path(&recipe)], expected, &[&out]);
    }
}

#[test]
fn sweep_refuses_zero_samples_and_render_size_first() {
    let dir = scratch("args-sweep");
    let input = path_of(&dir, "none.ply");
    let out = dir.join("sweep");
    let o = path(&out);
    refused(&["sweep", "--input", &input, "-o", o, "--samples", "0"], "--samples = 0 is outside", &[&out]);
    refused(&["sweep", "--input", &input, "-o", o, "--render-size", "0"], "--render-size = 0", &[&out]);
    refused(&["sweep", "--input", &input, "-o", o, "--sizes", "8"], "--sizes = 8", &[&out]);
    refused(&["sweep", "--input", &input, "-o", o, "--targets", "0"], "--targets", &[&out]);
}

/// `2>/dev/full`: a failed write to stderr is ignored (no panic, exit 101): the output is written and
/// the exit status is the run's own, 0 for success and 2 for a bad argument.
#[test]
fn a_full_stderr_loses_messages_not_the_run() {
    let dir = scratch("args-dev-full");
    let out = dir.join("g.ply");
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let status = command()
        .args(["generate", "relief-plane", "--triangles", "200", "-o", path(&out)])
        .stderr(Stdio::from(full()))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    assert!(out.is_file());
    let status = command()
        .args(["generate", "relief-plane", "--triangles", "1", "-o", path(&dir.join("h.ply"))])
        .stderr(Stdio::from(full()))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(2));
    let status = command().args(["info", path(&out)]).stderr(Stdio::from(full())).status().unwrap();
    assert_eq!(status.code(), Some(0));
}

/// `dir/name` as a string, for a file that is never created.
fn path_of(dir: &Path, name: &str) -> String {
    dir.join(name).to_str().unwrap().to_string()
}

#[test]
fn batch_cache_and_run_depfile_check_their_arguments_first() {
    let dir = scratch("args-batch");
    let manifest = path_of(&dir, "none.toml");
    refused(&["batch", &manifest, "--jobs", "0"], "--jobs = 0 is outside [1, 1024]", &[]);
    refused(&["batch", &manifest, "--max-memory", "lots"], "--max-memory: \"lots\" is not a size", &[]);
    refused(&["batch", &manifest], "none.toml: cannot read", &[]);
    let cache = path_of(&dir, "cache");
    refused(
        &["cache", "prune", "--cache", &cache, "--max-size", "1X"],
        "--max-size: \"1X\" is not a size",
        &[],
    );
    // A depfile that is a folder is refused before the recipe is read.
    refused(&["run", &manifest, "--depfile", path(&dir)], "not a regular file", &[]);
}

#[test]
fn view_checks_the_window_size_then_the_display_first() {
    let dir = scratch("args-view");
    let high = dir.join("none.ply");
    refused(&["view", path(&high), "--size", "10x720"], "window width 10 is outside 64..=8192", &[]);
    // Without a display: one line, exit 2, before the (missing) input is read.
    let run = command()
        .args(["view", path(&high)])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run lodbake");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    let line = stderr.trim_end();
    assert!(!line.contains('\n') && line.contains("view: no display") && line.contains("xvfb-run"), "{line}");
}
