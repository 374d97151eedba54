//! The real window under Xvfb (software Vulkan, lavapipe): a scripted session orbits 90 degrees,
//! turns the normal map off, switches to bump shading and moves the light, writing a screenshot after
//! each step; every panel of every screenshot must match the headless renderer's image of the same
//! view and mode within FLIP 0.02, and differ from the image of the previous step (so the step did
//! something). Needs `Xvfb` (Debian `xvfb`): without it the test fails, it does not skip.
//!
//! The LOD is `tests/data/bumpy-500.glb` (see `tests/data/README.md`), baked from the 20k-triangle
//! bumpy sphere the test generates as the original.

use glam::Quat;
use image::RgbaImage;
use lodbake_render::{GpuMaterial, GpuMesh, HeightMap, Material, RenderOptions, Renderer, Shading, View};
use lodbake_viewer::{Geometry, Inputs, START_AZIMUTH_DEG, START_ELEVATION_DEG, START_LIGHT, ViewerConfig};
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

const WIDTH: u32 = 800;
const HEIGHT: u32 = 500;
const ORIGINAL_TRIANGLES: usize = 20_000;

/// An Xvfb server on a free display number, killed when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Xvfb {
        let number = (0..100)
            .map(|k| 90 + (std::process::id() as usize + k) % 400)
            .find(|n| {
                !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
                    && !Path::new(&format!("/tmp/.X{n}-lock")).exists()
            })
            .expect("a free X display number");
        let display = format!(":{number}");
        let child = Command::new("Xvfb")
            .args([&display, "-screen", "0", "1280x800x24", "-nolisten", "tcp"])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start Xvfb ({e}): apt-get install xvfb"));
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{number}"));
        let start = Instant::now();
        while !socket.exists() {
            assert!(start.elapsed() < Duration::from_secs(20), "Xvfb {display} did not come up");
            std::thread::sleep(Duration::from_millis(50));
        }
        Xvfb { child, display }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One screenshot of the session and the state it shows.
#[derive(Clone, Copy)]
struct Step {
    name: &'static str,
    azimuth_deg: f32,
    light: glam::Vec3,
    original: Shading,
    lod: Shading,
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// The panel at column `left`, `width` wide, of `screenshot`, and the headless `reference` of that
/// panel over the viewer's background; both with the reference's foreground as alpha, so FLIP counts
/// the object's pixels.
fn masked_pair(screenshot: &RgbaImage, left: u32, reference: &RgbaImage) -> (RgbaImage, RgbaImage) {
    let mut panel = RgbaImage::new(reference.width(), reference.height());
    let mut expected = panel.clone();
    for (x, y, p) in reference.enumerate_pixels() {
        let alpha = if p[3] > 0 { 255 } else { 0 };
        let mut shown = *screenshot.get_pixel(left + x, y);
        shown[3] = alpha;
        panel.put_pixel(x, y, shown);
        let mut want = lodbake_viewer::over_background(*p);
        want[3] = alpha;
        expected.put_pixel(x, y, want);
    }
    (panel, expected)
}

fn flip(a: &RgbaImage, b: &RgbaImage) -> f64 {
    lodbake_metrics::compare_images(a, b, &Default::default()).unwrap().metrics.flip_mean
}

#[test]
fn scripted_session_matches_the_headless_renders() {
    let xvfb = Xvfb::start();
    // SAFETY: the only test of this binary: no other thread reads the environment.
    unsafe { std::env::set_var("DISPLAY", &xvfb.display) };
    let dir = std::env::temp_dir().join(format!("lodbake-viewer-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let high_mesh = lodbake_procedural::BumpySphere::default().mesh(ORIGINAL_TRIANGLES);
    let high = dir.join("high.ply");
    lodbake_io::save(&high, &high_mesh).unwrap();
    let lod_path = data("bumpy-500.glb");

    // 180 pixels of left drag: 90 degrees of orbit (the object turns right, the camera goes left).
    // 60 pixels of right drag: the light turns 30 degrees to the right about the camera's up axis.
    let script = format!(
        "1 drag left 300 200 480 200 3\n\
         4 screenshot {0}/orbit.png\n\
         5 key n\n\
         6 screenshot {0}/map-off.png\n\
         7 key 5\n\
         8 screenshot {0}/bump.png\n\
         9 drag right 500 200 560 200 2\n\
         11 screenshot {0}/light.png\n\
         12 quit\n",
        dir.display()
    );
    let script_path = dir.join("keys.txt");
    std::fs::write(&script_path, script).unwrap();
    let mut config = ViewerConfig::new(Inputs::Files { high: high.clone(), lods: vec![lod_path.clone()] });
    config.width = WIDTH;
    config.height = HEIGHT;
    config.script = Some(script_path);
    let report = lodbake_viewer::run(&config).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.frames, 12);
    assert_eq!(report.screenshots.len(), 4);
    // lavapipe's X11 swapchain images can be copied from: the screenshots are the window's pixels.
    assert!(report.screenshots_from_surface);

    let orbited = START_AZIMUTH_DEG - 90.0;
    let start_light = START_LIGHT.normalize();
    let moved_light = Quat::from_rotation_y(30f32.to_radians()) * start_light;
    let steps = [
        Step {
            name: "orbit",
            azimuth_deg: orbited,
            light: start_light,
            original: Shading::Phong,
            lod: Shading::NormalMap,
        },
        Step {
            name: "map-off",
            azimuth_deg: orbited,
            light: start_light,
            original: Shading::Phong,
            lod: Shading::Phong,
        },
        Step {
            name: "bump",
            azimuth_deg: orbited,
            light: start_light,
            original: Shading::Phong,
            lod: Shading::Bump,
        },
        Step {
            name: "light",
            azimuth_deg: orbited,
            light: moved_light,
            original: Shading::Phong,
            lod: Shading::Bump,
        },
    ];

    let renderer = Renderer::new().unwrap();
    let original = renderer.upload_mesh(&high_mesh).unwrap();
    let no_material = renderer.upload_material(&Material::default()).unwrap();
    let asset = lodbake_io::load_asset(&lod_path).unwrap();
    let height = asset.height_map.as_ref().expect("the test LOD has a height map");
    let range = |key: &str| asset.extras[key].as_f64().unwrap() as f32;
    let material = Material {
        normal_map: Some(asset.normal_map.as_ref().expect("the test LOD has a normal map")),
        height_map: Some(HeightMap { image: height, min: range("height_min"), max: range("height_max") }),
        ..Default::default()
    };
    let lod = renderer.upload_mesh(&asset.mesh).unwrap();
    let lod_material = renderer.upload_material(&material).unwrap();

    let geometry = Geometry::new(WIDTH, HEIGHT);
    let [(left, left_width), (right, right_width)] = geometry.side_by_side();
    let bounds = high_mesh.bounds();
    let reference = |mesh: &GpuMesh, material: &GpuMaterial, step: &Step, shading: Shading, width: u32| {
        let options = RenderOptions {
            shading,
            width,
            height: geometry.view_height(),
            light_dir: step.light,
            ..RenderOptions::new(View::orbit(bounds, step.azimuth_deg, START_ELEVATION_DEG))
        };
        renderer.render(mesh, material, &options).unwrap()
    };
    let mut previous: Option<(RgbaImage, RgbaImage)> = None;
    for step in &steps {
        let shot = image::open(dir.join(format!("{}.png", step.name))).unwrap().to_rgba8();
        assert_eq!(shot.dimensions(), (WIDTH, HEIGHT));
        let original_ref = reference(&original, &no_material, step, step.original, left_width);
        let lod_ref = reference(&lod, &lod_material, step, step.lod, right_width);
        let (shown, expected) = masked_pair(&shot, left, &original_ref);
        let original_flip = flip(&expected, &shown);
        let (shown_lod, expected_lod) = masked_pair(&shot, right, &lod_ref);
        let lod_flip = flip(&expected_lod, &shown_lod);
        eprintln!("{}: FLIP original {original_flip:.4}, LOD {lod_flip:.4}", step.name);
        assert!(original_flip < 0.02, "{}: original panel FLIP {original_flip}", step.name);
        assert!(lod_flip < 0.02, "{}: LOD panel FLIP {lod_flip}", step.name);
        // The step changed what the LOD panel (or, for the orbit, both panels) shows.
        let (before_original, before_lod) = previous.take().unwrap_or_else(|| {
            let start = Step { azimuth_deg: START_AZIMUTH_DEG, ..*step };
            (
                reference(&original, &no_material, &start, start.original, left_width),
                reference(&lod, &lod_material, &start, start.lod, right_width),
            )
        });
        let changed = flip(&masked_pair(&shot, right, &before_lod).1, &shown_lod)
            .max(flip(&masked_pair(&shot, left, &before_original).1, &shown));
        assert!(
            changed > 0.03,
            "{}: the screenshot is no different from the previous step's ({changed})",
            step.name
        );
        previous = Some((original_ref, lod_ref));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
