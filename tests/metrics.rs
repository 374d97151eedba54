//! End-to-end tests of `lodbake compare` through the binary: image metrics and heat map of two PNG
//! renders, geometric error of two mesh files, one-line errors naming the files (exit status 2, nothing
//! written), and outputs identical on one and two threads.

use crate::common::{path as s, run_threads, scratch};
use image::{Rgba, RgbaImage};
use lodbake_mesh::{Mesh, Vec3};
use std::path::Path;

/// A 64x64 render stand-in: a colour ramp in a 40x40 square, transparent elsewhere, every foreground
/// channel raised by `offset`.
fn render(offset: u8) -> RgbaImage {
    RgbaImage::from_fn(64, 64, |x, y| {
        if (12..52).contains(&x) && (12..52).contains(&y) {
            Rgba([(x * 3) as u8 + offset, (y * 3) as u8 + offset, 100 + offset, 255])
        } else {
            Rgba([0, 0, 0, 0])
        }
    })
}

fn json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

#[test]
fn compare_renders_reports_metrics_and_writes_the_heatmap() {
    let dir = scratch("renders");
    let (a, b, heat) = (dir.join("a.png"), dir.join("b.png"), dir.join("heat.png"));
    render(0).save(&a).unwrap();
    render(10).save(&b).unwrap();
    let (code, stdout, stderr) =
        run_threads(&["compare", s(&a), s(&b), "--heatmap", s(&heat), "--json"], "2");
    assert_eq!(code, 0, "{stderr}");
    let report = json(&stdout);
    // +10 on every channel of every foreground pixel: PSNR = 20 log10(255 / 10).
    let psnr = report["psnr_db"].as_f64().unwrap();
    assert!((psnr - 20.0 * 25.5f64.log10()).abs() < 1e-9, "{report}");
    assert_eq!(report["foreground_pixels"], 40 * 40);
    let ssim = report["ssim"].as_f64().unwrap();
    assert!(ssim > 0.9 && ssim < 1.0, "{report}");
    assert!(report["flip_mean"].as_f64().unwrap() > 0.0, "{report}");
    assert_eq!(report["heatmap"], s(&heat));
    let heatmap = image::open(&heat).unwrap().into_rgb8();
    assert_eq!(heatmap.dimensions(), (64, 64));

    // Identical renders: PSNR is infinite, which JSON writes as null.
    let (code, stdout, stderr) = run_threads(&["compare", s(&a), s(&a), "--json"], "2");
    assert_eq!(code, 0, "{stderr}");
    let report = json(&stdout);
    assert!(report["psnr_db"].is_null() && report["ssim"] == 1.0 && report["flip_mean"] == 0.0, "{report}");

    // The human summary goes to stderr.
    let (code, stdout, stderr) = run_threads(&["compare", s(&a), s(&b)], "2");
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.is_empty() && stderr.contains("PSNR 28.13 dB") && stderr.contains("FLIP mean"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_inputs_are_one_line_errors_naming_the_files() {
    let dir = scratch("bad");
    let (a, heat) = (dir.join("a.png"), dir.join("heat.png"));
    render(0).save(&a).unwrap();
    let small = dir.join("small.png");
    RgbaImage::new(32, 16).save(&small).unwrap();
    let not_png = dir.join("text.png");
    std::fs::write(&not_png, b"not an image").unwrap();
    let missing = dir.join("missing.png");
    let cases: [(&Path, &Path, &str); 4] = [
        (&a, &small, "image sizes differ: 64x64 vs 32x16"),
        (&small, &small, "no foreground pixel"),
        (&a, &not_png, "text.png: cannot read image"),
        (&missing, &a, "missing.png: cannot read image"),
    ];
    for (reference, test, problem) in cases {
        let (code, _, stderr) = run_threads(&["compare", s(reference), s(test), "--heatmap", s(&heat)], "2");
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains(problem) && stderr.trim().lines().count() == 1, "{stderr}");
        assert!(!heat.exists(), "no heat map after a failed comparison");
    }
    let (code, _, stderr) = run_threads(&["compare", "--meshes", s(&a), s(&a)], "2");
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("a.png") && stderr.trim().lines().count() == 1, "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The square [-1, 1]² of the plane y = `height` as a 10 x 10 grid.
fn plane(height: f32) -> Mesh {
    let n = 10u32;
    let positions = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| Vec3::new(i as f32 / 5.0 - 1.0, height, j as f32 / 5.0 - 1.0)))
        .collect();
    let indices = (0..n)
        .flat_map(|j| {
            (0..n).flat_map(move |i| {
                let a = j * (n + 1) + i;
                [a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2]
            })
        })
        .collect();
    Mesh::new(positions, indices)
}

#[test]
fn compare_meshes_reports_the_distance_between_parallel_planes() {
    let dir = scratch("meshes");
    let (a, b) = (dir.join("a.obj"), dir.join("b.ply"));
    lodbake_io::save(&a, &plane(0.0)).unwrap();
    lodbake_io::save(&b, &plane(0.25)).unwrap();
    let args = ["compare", "--meshes", s(&a), s(&b), "--samples", "5000", "--json"];
    let (code, stdout, stderr) = run_threads(&args, "2");
    assert_eq!(code, 0, "{stderr}");
    let report = json(&stdout);
    for key in ["hausdorff", "mean", "rms"] {
        let value = report[key].as_f64().unwrap();
        assert!((value - 0.25).abs() < 1e-6, "{key}: {report}");
    }
    assert!((report["hausdorff_rel"].as_f64().unwrap() - 0.25 / 8f64.sqrt()).abs() < 1e-6, "{report}");
    assert_eq!(report["reference_triangles"], 200);
    assert_eq!(report["reference_to_test"]["samples"], 5000);
    assert!(report["normal_angle_mean_deg"].as_f64().unwrap() < 1e-3, "{report}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn outputs_are_identical_on_one_and_two_threads() {
    let dir = scratch("threads");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    render(0).save(&a).unwrap();
    let mut shifted = render(3);
    shifted.put_pixel(5, 5, Rgba([200, 10, 10, 255]));
    shifted.save(&b).unwrap();
    let run = |threads| {
        let heat = dir.join(format!("heat-{threads}.png"));
        let (code, stdout, stderr) =
            run_threads(&["compare", s(&a), s(&b), "--heatmap", s(&heat), "--json"], threads);
        assert_eq!(code, 0, "{stderr}");
        let mut report = json(&stdout);
        report["seconds"] = serde_json::Value::Null;
        report["heatmap"] = serde_json::Value::Null;
        (report, std::fs::read(&heat).unwrap())
    };
    assert_eq!(run("1"), run("2"));

    let (m1, m2) = (dir.join("m1.ply"), dir.join("m2.ply"));
    let mut tilted = plane(0.0);
    for p in &mut tilted.positions {
        p.y = 0.1 * p.x + 0.05 * p.z * p.z;
    }
    lodbake_io::save(&m1, &plane(0.0)).unwrap();
    lodbake_io::save(&m2, &tilted).unwrap();
    let run = |threads| {
        let (code, stdout, stderr) =
            run_threads(&["compare", "--meshes", s(&m1), s(&m2), "--samples", "4000", "--json"], threads);
        assert_eq!(code, 0, "{stderr}");
        let mut report = json(&stdout);
        report["seconds"] = serde_json::Value::Null;
        report["load_seconds"] = serde_json::Value::Null;
        report
    };
    let one = run("1");
    assert!(one["hausdorff"].as_f64().unwrap() > 0.1, "{one}");
    assert_eq!(one, run("2"));
    std::fs::remove_dir_all(&dir).unwrap();
}
