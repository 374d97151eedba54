//! Scene load and write times of the glTF samples: the 13 bundled ones (assets/gltf-samples) and the
//! three large ones read from ../shared/gltf-samples (WaterBottle, Avocado, ReciprocatingSaw), said
//! when missing. Prints, per model, seconds to load (images decoded and not), to write `.glb` and
//! `.gltf`, and the input's size. Run: `cargo bench -p lodbake-io --bench scene_io`.

use lodbake_io::{SceneOptions, load_scene_with, save_scene};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The best of `runs` timings of `f`, in seconds: the least disturbed by other processes.
fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..runs {
        let start = Instant::now();
        last = Some(f());
        best = best.min(start.elapsed().as_secs_f64());
    }
    (best, last.expect("at least one run"))
}

fn folder_size(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .map_or(0, |d| d.filter_map(|e| e.ok()).filter_map(|e| e.metadata().ok()).map(|m| m.len()).sum())
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut models: Vec<PathBuf> = std::fs::read_dir(root.join("assets/gltf-samples"))
        .expect("assets/gltf-samples exists")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.join("glTF").is_dir())
        .collect();
    models.sort();
    for large in ["WaterBottle", "Avocado", "ReciprocatingSaw"] {
        let path = root.join("../shared/gltf-samples").join(large);
        if path.is_dir() {
            models.push(path);
        } else {
            println!("{large}: missing ({} is absent), not measured", path.display());
        }
    }
    let out = std::env::temp_dir().join(format!("lodbake-scene-bench-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    println!(
        "{:<22} {:>8} {:>10} {:>10} {:>9} {:>9} {:>9}",
        "model", "MB", "load s", "no-img s", "glb s", "gltf s", "triangles"
    );
    for model in models {
        let name = model.file_name().unwrap().to_string_lossy().into_owned();
        let input = model.join("glTF").join(format!("{name}.gltf"));
        let decode = SceneOptions::default();
        let lazy = SceneOptions { decode_images: false, ..SceneOptions::default() };
        let (load_s, scene) = best_of(3, || load_scene_with(&input, &decode).unwrap());
        let (lazy_s, _) = best_of(3, || load_scene_with(&input, &lazy).unwrap());
        let (glb_s, _) = best_of(3, || save_scene(&out.join(format!("{name}.glb")), &scene).unwrap());
        let (gltf_s, _) = best_of(3, || save_scene(&out.join(format!("{name}.gltf")), &scene).unwrap());
        let mb = folder_size(&model.join("glTF")) as f64 / 1e6;
        println!(
            "{name:<22} {mb:>8.2} {load_s:>10.4} {lazy_s:>10.4} {glb_s:>9.4} {gltf_s:>9.4} {:>9}",
            scene.triangle_count()
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}
