//! What the window shows: the original mesh and the LOD levels, read from files or from a pipeline
//! output folder's `report.json`.

use crate::{Inputs, ViewerError};
use image::DynamicImage;
use lodbake_io::{Asset, GltfOptions};
use lodbake_mesh::Mesh;
use std::path::{Path, PathBuf};

/// One LOD level with its baked maps.
pub(crate) struct Lod {
    /// Shown in the status line: the file name, with the scene index for a multi-scene GLB.
    pub name: String,
    pub mesh: Mesh,
    pub normal_map: Option<DynamicImage>,
    /// The height map and its range in object units (material extras `height_min`, `height_max`).
    pub height_map: Option<(DynamicImage, f32, f32)>,
}

/// The original and its levels, finest level first.
pub(crate) struct Scene {
    pub original: Mesh,
    pub lods: Vec<Lod>,
}

/// Reads `inputs`. Every error names the file and the problem.
pub(crate) fn load(inputs: &Inputs) -> Result<Scene, ViewerError> {
    match inputs {
        Inputs::Files { high, lods } => {
            let original = load_original(high)?;
            let mut levels = Vec::new();
            for path in lods {
                levels.extend(load_levels(path, None)?);
            }
            if levels.is_empty() {
                // Nothing to compare with: the original on both sides, its modes side by side.
                let name = high.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                levels.push(Lod { name, mesh: original.clone(), normal_map: None, height_map: None });
            }
            Ok(Scene { original, lods: levels })
        }
        Inputs::Folder(dir) => load_folder(dir),
    }
}

fn bad(path: &Path, problem: impl std::fmt::Display) -> ViewerError {
    ViewerError::BadInput(format!("{}: {problem}", path.display()))
}

fn load_original(path: &Path) -> Result<Mesh, ViewerError> {
    Ok(lodbake_io::load(path).map_err(|e| ViewerError::BadInput(e.to_string()))?.mesh)
}

/// Every scene of a GLB (a LOD chain is written one scene per level), or the one mesh of another
/// format; `count` when the caller knows how many scenes there are.
fn load_levels(path: &Path, count: Option<usize>) -> Result<Vec<Lod>, ViewerError> {
    let file_name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let is_gltf =
        matches!(lodbake_io::Format::from_path(path), Ok(lodbake_io::Format::Glb | lodbake_io::Format::Gltf));
    if !is_gltf {
        return Ok(vec![lod(
            path,
            file_name,
            lodbake_io::load_asset(path).map_err(|e| ViewerError::BadInput(e.to_string()))?,
        )?]);
    }
    let mut levels = Vec::new();
    for scene in 0.. {
        if count.is_some_and(|n| scene >= n) {
            break;
        }
        match lodbake_io::load_asset_with(path, &GltfOptions { scene: Some(scene), textures: true }) {
            Ok(asset) => levels.push(lod(path, format!("{file_name}#{scene}"), asset)?),
            // The loader names a scene index past the end this way: that is where the chain stops.
            Err(e)
                if count.is_none()
                    && scene > 0
                    && e.to_string().contains(&format!("scene {scene} requested")) =>
            {
                break;
            }
            Err(e) => return Err(ViewerError::BadInput(e.to_string())),
        }
    }
    if levels.len() == 1 {
        levels[0].name = file_name;
    }
    Ok(levels)
}

fn lod(path: &Path, name: String, asset: Asset) -> Result<Lod, ViewerError> {
    let height_map = match asset.height_map {
        Some(image) => {
            let range = |key: &str| asset.extras.get(key).and_then(serde_json::Value::as_f64);
            let (Some(min), Some(max)) = (range("height_min"), range("height_max")) else {
                return Err(bad(path, "the height map has no range (material extras height_min/height_max)"));
            };
            Some((image, min as f32, max as f32))
        }
        None => None,
    };
    Ok(Lod { name, mesh: asset.mesh, normal_map: asset.normal_map, height_map })
}

/// A folder written by `lodbake demo` or `lodbake run`: `report.json` gives the original (a file, or
/// the generator that made it, which is run again) and the number of levels; the levels are the scenes
/// of the folder's GLB (`report.json`'s `glb` when present, else the folder's only `.glb`).
fn load_folder(dir: &Path) -> Result<Scene, ViewerError> {
    let report_path = dir.join("report.json");
    let text = std::fs::read_to_string(&report_path).map_err(|e| bad(&report_path, e))?;
    let report: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(&report_path, e))?;
    let source = report["input"]["source"]
        .as_str()
        .ok_or_else(|| bad(&report_path, "no input.source (the original mesh)"))?;
    let levels = report["levels"].as_array().map(Vec::len).unwrap_or(0);
    if levels == 0 {
        return Err(bad(&report_path, "no levels"));
    }
    let original = match generated(source) {
        Some(mesh) => mesh,
        None => {
            let path = [PathBuf::from(source), dir.join(source)]
                .into_iter()
                .find(|p| p.is_file())
                .ok_or_else(|| {
                    bad(
                        &report_path,
                        format!("the original `{source}` is not a file here: pass HIGH and the LODs instead"),
                    )
                })?;
            load_original(&path)?
        }
    };
    let glb = match report["glb"].as_str() {
        Some(name) => dir.join(name),
        None => only_glb(dir)?,
    };
    Ok(Scene { original, lods: load_levels(&glb, Some(levels))? })
}

/// The mesh a pipeline generator made, from the report's `"<generator>, <N> triangles asked"`.
fn generated(source: &str) -> Option<Mesh> {
    let (kind, rest) = source.split_once(", ")?;
    let triangles: usize = rest.strip_suffix(" triangles asked")?.parse().ok()?;
    match kind {
        "bumpy-sphere" => Some(lodbake_procedural::BumpySphere::default().mesh(triangles)),
        "relief-plane" => Some(lodbake_procedural::ReliefPlane::default().mesh(triangles)),
        _ => None,
    }
}

fn only_glb(dir: &Path) -> Result<PathBuf, ViewerError> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| bad(dir, e))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb")))
        .collect();
    found.sort();
    match found.len() {
        1 => Ok(found.remove(0)),
        n => {
            Err(bad(dir, format!("{n} .glb files and report.json names none: pass HIGH and the LOD instead")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generator_sources_are_regenerated() {
        let mesh = generated("bumpy-sphere, 1200 triangles asked").expect("a generator source");
        assert_eq!(mesh.triangle_count(), 1200);
        assert!(generated("assets/spot.obj").is_none());
        assert!(generated("teapot, 100 triangles asked").is_none());
    }
}
