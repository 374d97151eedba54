//! One small function per stage, each calling its stage crate with the options the pipeline uses and
//! turning its errors into [`CliError`]s: invalid input (a file that does not load, a mesh a stage
//! rejects) is a bad-input error (exit 2), anything else an internal one (exit 1).

use super::recipe::{BakePlan, Generator, InputSource, RenderPlan};
use crate::cli::CliError;
use image::DynamicImage;
use lodbake_mesh::{Aabb, Mesh};
use serde::Serialize;
use std::path::Path;

/// A stage's mesh output and its own report, serialised.
pub struct Staged {
    pub mesh: Mesh,
    pub report: serde_json::Value,
}

fn to_json(report: &impl Serialize) -> serde_json::Value {
    // The stage reports are plain structs of numbers and strings: serialising them cannot fail.
    serde_json::to_value(report).unwrap_or(serde_json::Value::Null)
}

/// The high-poly mesh with a description of where it came from.
pub struct Input {
    pub mesh: Mesh,
    pub source: String,
    pub report: serde_json::Value,
}

/// Loads the input file or runs the generator.
pub fn input(source: &InputSource, limits: &lodbake_io::LoadLimits) -> Result<Input, CliError> {
    match source {
        InputSource::File { path, shown } => {
            let loaded = lodbake_io::load_with_limits(path, limits).map_err(CliError::bad_input)?;
            Ok(Input { mesh: loaded.mesh, source: shown.clone(), report: to_json(&loaded.report) })
        }
        InputSource::Generator { kind, triangles } => {
            let mesh = match kind {
                Generator::BumpySphere => lodbake_procedural::BumpySphere::default().mesh(*triangles),
                Generator::ReliefPlane => lodbake_procedural::ReliefPlane::default().mesh(*triangles),
            };
            let report = serde_json::json!({
                "generator": kind.name(),
                "triangles_asked": triangles,
                "triangles": mesh.triangle_count(),
                "vertices": mesh.vertex_count(),
            });
            Ok(Input { mesh, source: format!("{}, {triangles} triangles asked", kind.name()), report })
        }
    }
}

/// Simplifies to at most `target_triangles` with the simplifier's defaults: normals recomputed on the
/// result (the normal map carries the detail), light regularisation (better triangles for atlas and
/// bake).
pub fn simplify(high: &Mesh, target_triangles: usize) -> Result<Staged, CliError> {
    let options = lodbake_simplify::SimplifyOptions::default();
    let (mesh, report) =
        lodbake_simplify::simplify(high, lodbake_simplify::Target::Triangles(target_triangles), &options)
            .map_err(|e| CliError::bad_input(format!("simplify: {e}")))?;
    Ok(Staged { mesh, report: to_json(&report) })
}

/// A fresh atlas laid out for a `map_size`^2 map (the simplifier's output has no usable UVs).
pub fn atlas(low: &Mesh, map_size: u32) -> Result<Staged, CliError> {
    let options = lodbake_uv::AtlasOptions {
        resolution: map_size,
        // 8 texels at 2048, never under 2: the bake's dilation and bilinear filtering need a gap.
        padding_texels: (map_size / 256).clamp(2, 8),
        force: true,
        ..lodbake_uv::AtlasOptions::default()
    };
    let (mesh, report) = lodbake_uv::build_atlas(low, &options).map_err(|e| match e {
        lodbake_uv::AtlasError::InvalidMesh(_) => CliError::bad_input(format!("atlas: {e}")),
        _ => CliError::internal(format!("atlas: {e}")),
    })?;
    Ok(Staged { mesh, report: to_json(&report) })
}

/// MikkTSpace tangents, what glTF viewers decode normal maps with.
pub fn tangents(mesh: &Mesh) -> Result<Staged, CliError> {
    let mut mesh = mesh.clone();
    let report = lodbake_tangent::generate_tangents(&mut mesh, lodbake_tangent::TangentMode::MikkTSpace)
        .map_err(|e| CliError::internal(format!("tangents: {e}")))?;
    Ok(Staged { mesh, report: to_json(&report) })
}

/// The baked maps of one level.
pub struct Maps {
    pub normal: DynamicImage,
    pub height: Option<DynamicImage>,
    /// Object units of height-map values 0 and 1.
    pub height_range: (f32, f32),
    pub report: serde_json::Value,
}

/// Bakes `high` onto `low` (which has UVs and tangents): tangent-space normal map, +Y green (glTF).
/// `progress` shows the bake's tiles.
pub fn bake(
    high: &Mesh,
    low: &Mesh,
    map_size: u32,
    plan: &BakePlan,
    progress: &indicatif::ProgressBar,
) -> Result<Maps, CliError> {
    let options = lodbake_bake::BakeOptions {
        size: map_size,
        samples: plan.samples,
        maps: lodbake_bake::MapSet { normal: true, height: plan.height_map, ..lodbake_bake::MapSet::NONE },
        ..lodbake_bake::BakeOptions::default()
    };
    let baked = lodbake_bake::bake_maps(high, low, &options, progress)
        .map_err(|e| CliError::internal(format!("bake: {e}")))?;
    let normal = baked.normal_map.ok_or_else(|| CliError::internal("bake: no normal map came back"))?;
    Ok(Maps {
        normal,
        height: baked.height_map,
        height_range: baked.height_range,
        report: to_json(&baked.report),
    })
}

/// A level ready to be written.
pub struct BuiltLevel {
    pub name: String,
    pub mesh: Mesh,
    pub maps: Maps,
    pub simplify: serde_json::Value,
    pub atlas: serde_json::Value,
    pub tangents: serde_json::Value,
}

/// The file names a level's maps were written under.
pub struct MapNames {
    pub normal: String,
    pub height: Option<String>,
}

/// Writes the maps of every level as PNG files beside the GLB, then the GLB: one scene per level
/// (scene `i` holds `LODi`, scene 0 is the default), each mesh with a material embedding the very PNG
/// bytes written beside it and the height range in its `extras`.
pub fn write_levels(dir: &Path, glb: &Path, levels: &[BuiltLevel]) -> Result<Vec<MapNames>, CliError> {
    let mut names = Vec::new();
    let mut pngs = Vec::new();
    for (i, level) in levels.iter().enumerate() {
        let normal = format!("lod{i}_normal.png");
        let normal_png = png_bytes(&level.maps.normal)?;
        lodbake_io::write_file_atomically(&dir.join(&normal), &normal_png).map_err(CliError::internal)?;
        let (height, height_png) = match &level.maps.height {
            Some(h) => {
                let name = format!("lod{i}_height.png");
                let bytes = png_bytes(h)?;
                lodbake_io::write_file_atomically(&dir.join(&name), &bytes).map_err(CliError::internal)?;
                (Some(name), Some(bytes))
            }
            None => (None, None),
        };
        names.push(MapNames { normal, height });
        pngs.push((normal_png, height_png));
    }
    let meshes: Vec<lodbake_io::GlbMesh> = levels
        .iter()
        .zip(&pngs)
        .map(|(l, (normal_png, height_png))| lodbake_io::GlbMesh {
            name: &l.name,
            mesh: &l.mesh,
            material: Some(lodbake_io::GlbMaterial {
                name: &l.name,
                normal_png: Some(normal_png),
                height_png: height_png.as_deref(),
                extras: match height_png {
                    Some(_) => serde_json::json!({
                        "height_min": l.maps.height_range.0,
                        "height_max": l.maps.height_range.1,
                    }),
                    None => serde_json::Value::Null,
                },
            }),
        })
        .collect();
    lodbake_io::save_glb_scene(glb, &meshes, lodbake_io::SceneLayout::ScenePerMesh)
        .map_err(CliError::internal)?;
    Ok(names)
}

/// A level as read back from the GLB.
pub struct Reloaded {
    pub mesh: Mesh,
    pub normal_map: DynamicImage,
}

/// Reads the `count` levels back from the GLB the run wrote: what is rendered and scored is the file.
pub fn reload_levels(glb: &Path, count: usize) -> Result<Vec<Reloaded>, CliError> {
    (0..count)
        .map(|i| {
            let asset =
                lodbake_io::load_asset_with(glb, &lodbake_io::GltfOptions { scene: Some(i), textures: true })
                    .map_err(CliError::internal)?;
            let normal_map = asset.normal_map.ok_or_else(|| {
                CliError::internal(format!("{}: level {i} has no normal map", glb.display()))
            })?;
            Ok(Reloaded { mesh: asset.mesh, normal_map })
        })
        .collect()
}

/// The camera of every view, framed on the ORIGINAL mesh's bounds so all renders of a view align.
pub fn views(bounds: Aabb, plan: &RenderPlan) -> Vec<lodbake_render::View> {
    plan.azimuths_deg.iter().map(|&a| lodbake_render::View::orbit(bounds, a, plan.elevation_deg)).collect()
}

/// The GPU (or lavapipe) renderer, opened once per run.
pub struct Renderer(lodbake_render::Renderer);

/// A mesh and its material on the GPU, rendered from as many views as needed.
pub struct Uploaded {
    mesh: lodbake_render::GpuMesh,
    material: lodbake_render::GpuMaterial,
    shading: lodbake_render::Shading,
}

fn render_error(e: lodbake_render::RenderError) -> CliError {
    CliError::internal(format!("render: {e}"))
}

impl Renderer {
    pub fn new() -> Result<Renderer, CliError> {
        lodbake_render::Renderer::new().map(Renderer).map_err(render_error)
    }

    /// Uploads `mesh`, to be Phong-shaded with its vertex normals or, given a tangent-space normal map,
    /// shaded with that.
    pub fn upload(&self, mesh: &Mesh, normal_map: Option<&DynamicImage>) -> Result<Uploaded, CliError> {
        let material = lodbake_render::Material { normal_map, ..Default::default() };
        Ok(Uploaded {
            mesh: self.0.upload_mesh(mesh).map_err(render_error)?,
            material: self.0.upload_material(&material).map_err(render_error)?,
            shading: if normal_map.is_some() {
                lodbake_render::Shading::NormalMap
            } else {
                lodbake_render::Shading::Phong
            },
        })
    }

    /// `scene` from `view`, `size`^2 pixels, with the renderer's default light and MSAA.
    pub fn render(
        &self,
        scene: &Uploaded,
        view: &lodbake_render::View,
        size: u32,
    ) -> Result<image::RgbaImage, CliError> {
        let mut options = lodbake_render::RenderOptions::new(*view);
        options.width = size;
        options.height = size;
        options.shading = scene.shading;
        self.0.render(&scene.mesh, &scene.material, &options).map_err(render_error)
    }

    /// [`Renderer::render`] of one uploaded scene from every view.
    pub fn render_views(
        &self,
        scene: &Uploaded,
        views: &[lodbake_render::View],
        size: u32,
    ) -> Result<Vec<image::RgbaImage>, CliError> {
        views.iter().map(|v| self.render(scene, v, size)).collect()
    }
}

/// FLIP, SSIM and PSNR of `test` against `reference`, with FLIP's default viewing condition.
pub fn compare(
    reference: &image::RgbaImage,
    test: &image::RgbaImage,
) -> Result<lodbake_metrics::ImageComparison, CliError> {
    lodbake_metrics::compare_images(reference, test, &lodbake_metrics::ImageMetricsOptions::default())
        .map_err(|e| CliError::internal(format!("compare: {e}")))
}

/// The geometric error between the original and a level.
pub struct Distances {
    pub hausdorff_rel: f64,
    pub rms_distance_rel: f64,
    pub report: serde_json::Value,
}

pub fn geometric_error(high: &Mesh, low: &Mesh) -> Result<Distances, CliError> {
    let e = lodbake_metrics::geometric_error(high, low, &lodbake_metrics::GeometricErrorOptions::default())
        .map_err(|e| CliError::internal(format!("geometric error: {e}")))?;
    Ok(Distances { hausdorff_rel: e.hausdorff_rel, rms_distance_rel: e.rms_rel, report: to_json(&e) })
}

/// The seed's three panels side by side, labelled.
pub fn figure(
    original: (&image::RgbaImage, usize),
    simplified: &image::RgbaImage,
    mapped: &image::RgbaImage,
    simplified_triangles: usize,
) -> image::RgbaImage {
    lodbake_render::seed_figure(
        (original.0.clone(), original.1),
        simplified.clone(),
        mapped.clone(),
        simplified_triangles,
    )
}

/// The PNG encoding of `image` (deterministic: same pixels, same bytes).
pub fn png_bytes<I>(image: &I) -> Result<Vec<u8>, CliError>
where
    I: Clone + Into<DynamicImage>,
{
    let image: DynamicImage = image.clone().into();
    let mut bytes = Vec::new();
    image
        .write_with_encoder(image::codecs::png::PngEncoder::new(&mut bytes))
        .map_err(|e| CliError::internal(format!("PNG encoding: {e}")))?;
    Ok(bytes)
}

/// Writes an image as PNG through a temporary file.
pub fn write_png<I>(path: &Path, image: &I) -> Result<(), CliError>
where
    I: Clone + Into<DynamicImage>,
{
    lodbake_io::write_file_atomically(path, &png_bytes(image)?).map_err(CliError::internal)
}

/// Removes every key that holds a clock reading (names containing `seconds`, e.g. `total_seconds`,
/// `mrays_per_second`) from a stage report, for runs whose report must be the same bytes every time.
pub fn strip_clock_readings(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(map) => {
            map.retain(|key, _| !key.contains("second"));
            map.values_mut().for_each(strip_clock_readings);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(strip_clock_readings),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_readings_are_stripped_at_every_depth_and_nothing_else() {
        let mut v = serde_json::json!({
            "size": 2048, "total_seconds": 1.5, "mrays_per_second": 4.2,
            "inner": [{"seconds": 0.1, "rays": 7}], "weld": {"vertices": 3}
        });
        strip_clock_readings(&mut v);
        assert_eq!(v, serde_json::json!({"size": 2048, "inner": [{"rays": 7}], "weld": {"vertices": 3}}));
    }
}
