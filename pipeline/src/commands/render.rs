//! `lodbake render IN -o OUT.png`: a headless preview of a mesh in one of the five shading modes, from one
//! or several orbit views (`--views N` writes OUT_view0.png ... for the metrics stage). Normal and height
//! maps come from the `.glb` material (`normalTexture`, `extras.height_texture` with `height_min`/
//! `height_max`).

use crate::cli::{CliError, Output};
use crate::limits;
use crate::stages::{self, Renderer, Uploaded};
use lodbake_io::Asset;
use lodbake_mesh::{Aabb, Vec3};
use lodbake_render::{HeightMap, Material, NormalMapSpace, RenderOptions, Shading, View};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
    NormalMap,
    Bump,
    /// glTF metallic-roughness with the file's materials, textures and vertex colours.
    Pbr,
}

impl From<ShadingArg> for Shading {
    fn from(s: ShadingArg) -> Shading {
        match s {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
            ShadingArg::NormalMap => Shading::NormalMap,
            ShadingArg::Bump => Shading::Bump,
            ShadingArg::Pbr => Shading::Pbr,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SpaceArg {
    Tangent,
    Object,
}

/// Camera, light and image options shared by `render` and `figure`.
#[derive(clap::Args, Clone, Debug)]
pub struct ViewArgs {
    /// Image width and height in pixels (16 to 8192).
    #[arg(long, default_value_t = 1024)]
    pub size: u32,
    /// Orbit angle around +Y, degrees (-360 to 360): 0 looks from +Z (the front), 90 from +X.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub azimuth: f32,
    /// Orbit angle above the horizon, degrees (-89 to 89).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub elevation: f32,
    /// Direction towards the light in camera space, "x,y,z" (x right, y up, z towards the viewer).
    #[arg(long, default_value = "-0.4,0.5,1", value_parser = parse_direction, allow_hyphen_values = true)]
    pub light: Vec3,
    /// Blinn-Phong specular exponent (1 to 4096).
    #[arg(long, default_value_t = 32.0)]
    pub shininess: f32,
    /// Samples per pixel (1 turns antialiasing off).
    #[arg(long, default_value_t = 4)]
    pub msaa: u32,
    /// Frame the camera from this mesh's bounding box instead of the input's (pass the original when
    /// rendering a simplified mesh, so both are seen from exactly the same place).
    #[arg(long)]
    pub frame_from: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct Args {
    /// Mesh to render (.glb with its material's maps, or .gltf, .obj, .ply).
    pub input: PathBuf,
    /// Output PNG; with --views N, OUT_view0.png ... OUT_view{N-1}.png.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Shading mode [default: pbr for a glTF whose materials have colour, metal-roughness, occlusion or
    /// emissive (textures or factors) or vertex colours; else normal-map if the file has a normal map;
    /// else phong].
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Frame of the normal map.
    #[arg(long, value_enum, default_value = "tangent")]
    pub normal_space: SpaceArg,
    /// Number of views, evenly spaced in azimuth from --azimuth (1 to 360, and views x size^2 at most
    /// 2^28 pixels).
    #[arg(long, default_value_t = 1)]
    pub views: usize,
    #[command(flatten)]
    pub view: ViewArgs,
}

#[derive(serde::Serialize)]
struct ViewReport {
    output: PathBuf,
    azimuth_deg: f32,
    elevation_deg: f32,
    render_seconds: f64,
}

#[derive(serde::Serialize)]
struct Report {
    input: PathBuf,
    adapter: String,
    shading: Shading,
    triangles: usize,
    /// The mesh had no normals: area-weighted ones were computed for the render.
    normals_computed: bool,
    width: u32,
    height: u32,
    msaa: u32,
    load_seconds: f64,
    upload_seconds: f64,
    views: Vec<ViewReport>,
}

impl ViewArgs {
    /// Checks every camera, light and image option against the limits, before any work.
    pub fn check(&self, out: &Output) -> Result<(), CliError> {
        let bad = CliError::bad_input;
        limits::RENDER_SIZE.check("--size", self.size).map_err(bad)?;
        out.limits.check_texture_size("--size", self.size)?;
        limits::AZIMUTH_DEG.check("--azimuth", self.azimuth).map_err(bad)?;
        limits::ELEVATION_DEG.check("--elevation", self.elevation).map_err(bad)?;
        limits::SHININESS.check("--shininess", self.shininess).map_err(bad)?;
        Ok(())
    }

    /// The render options of one view (shading is the uploaded scene's).
    pub fn render_options(&self, view: View) -> RenderOptions {
        RenderOptions {
            width: self.size,
            height: self.size,
            msaa: self.msaa,
            light_dir: self.light,
            shininess: self.shininess,
            ..RenderOptions::new(view)
        }
    }
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    stages::check_png_output(&args.output)?;
    args.view.check(out)?;
    limits::check_views("--views", args.views, args.view.size).map_err(CliError::bad_input)?;
    if args.views > 1 {
        for k in 0..args.views {
            stages::check_png_output(&view_path(&args.output, k))?;
        }
    }
    let start = Instant::now();
    let about = |e: CliError| e.about(args.input.display());
    let (scene, bounds, load_seconds, upload_seconds, renderer) = match pbr_scene(args, out)? {
        Some(asset) => {
            let load_seconds = start.elapsed().as_secs_f64();
            let renderer = Renderer::new().map_err(about)?;
            let start = Instant::now();
            let scene = renderer.upload_scene(&asset, None).map_err(about)?;
            let bounds = match &args.view.frame_from {
                Some(path) => stages::load(path, &out.limits.load())?.mesh.bounds(),
                None => scene.scene_bounds().expect("a scene upload has its bounds"),
            };
            (scene, bounds, load_seconds, start.elapsed().as_secs_f64(), renderer)
        }
        None => {
            let asset = stages::load_asset(&args.input, &out.limits.load())?;
            let bounds = framing_bounds(&args.view, &asset, out)?;
            let load_seconds = start.elapsed().as_secs_f64();
            let shading = match args.shading {
                Some(s) => s.into(),
                None if asset.normal_map.is_some() => Shading::NormalMap,
                None => Shading::Phong,
            };
            let space = match args.normal_space {
                SpaceArg::Tangent => NormalMapSpace::Tangent,
                SpaceArg::Object => NormalMapSpace::Object,
            };
            let renderer = Renderer::new().map_err(about)?;
            let start = Instant::now();
            let scene = upload(&renderer, &args.input, &asset, space, shading)?;
            (scene, bounds, load_seconds, start.elapsed().as_secs_f64(), renderer)
        }
    };
    let shading = scene.shading();

    let views = View::orbits(bounds, args.views, args.view.azimuth, args.view.elevation);
    // Several views are one output set: all of them are replaced, or none.
    let mut set = if args.views > 1 { Some(stages::output_files_beside(&args.output)?) } else { None };
    let mut reports = Vec::new();
    for (k, view) in views.into_iter().enumerate() {
        let output = if args.views == 1 { args.output.clone() } else { view_path(&args.output, k) };
        let start = Instant::now();
        let image = renderer.render_with(&scene, &args.view.render_options(view)).map_err(about)?;
        let render_seconds = start.elapsed().as_secs_f64();
        match &mut set {
            Some(set) => stages::add_png(set, &stages::file_name(&output)?, &image)?,
            None => stages::write_png(&output, &image)?,
        }
        let azimuth_deg = args.view.azimuth + 360.0 * k as f32 / args.views as f32;
        reports.push(ViewReport { output, azimuth_deg, elevation_deg: args.view.elevation, render_seconds });
    }
    if let Some(set) = set {
        set.commit()?;
    }
    let report = Report {
        input: args.input.clone(),
        adapter: renderer.adapter_name(),
        shading,
        triangles: scene.triangle_count(),
        normals_computed: scene.normals_computed(),
        width: args.view.size,
        height: args.view.size,
        msaa: args.view.msaa,
        load_seconds,
        upload_seconds,
        views: reports,
    };
    out.report(&report, || {
        let files: Vec<String> = report.views.iter().map(|v| v.output.display().to_string()).collect();
        let seconds: f64 = report.views.iter().map(|v| v.render_seconds).sum();
        format!(
            "rendered {} ({} triangles{}, {:?}) on {} in {:.2} s: {}",
            report.input.display(),
            report.triangles,
            if report.normals_computed { ", normals computed" } else { "" },
            report.shading,
            report.adapter,
            seconds,
            files.join(", ")
        )
    })
}

/// The input as a whole asset with its images decoded, when it is drawn with its materials: with
/// `--shading pbr`, and by default for a glTF whose materials say more than a normal map (lodbake's own
/// baked files, a normal map on a default material, keep the normal-map mode of the seed).
fn pbr_scene(args: &Args, out: &Output) -> Result<Option<lodbake_io::Scene>, CliError> {
    let gltf = matches!(
        lodbake_io::Format::from_path(&args.input),
        Ok(lodbake_io::Format::Glb | lodbake_io::Format::Gltf)
    );
    let load = || stages::load_scene_decoded(&args.input, &out.limits.load());
    match args.shading {
        Some(ShadingArg::Pbr) => load().map(Some),
        None if gltf => {
            let scene = load()?;
            Ok(stages::has_a_look(&scene).then_some(scene))
        }
        _ => Ok(None),
    }
}

/// The box the camera frames: `--frame-from`'s mesh, else the asset's own.
pub(crate) fn framing_bounds(view: &ViewArgs, asset: &Asset, out: &Output) -> Result<Aabb, CliError> {
    match &view.frame_from {
        Some(path) => Ok(stages::load(path, &out.limits.load())?.mesh.bounds()),
        None => Ok(asset.mesh.bounds()),
    }
}

/// Uploads the asset's mesh and its maps, to be drawn with `shading`; the height map's range comes from
/// the material's extras.
pub(crate) fn upload(
    renderer: &Renderer,
    path: &Path,
    asset: &Asset,
    space: NormalMapSpace,
    shading: Shading,
) -> Result<Uploaded, CliError> {
    let height_map = match &asset.height_map {
        Some(image) => {
            let Some(range) = asset.height_range() else {
                return Err(CliError::bad_input(format!(
                    "{}: the height map has no range (material extras {}/{})",
                    path.display(),
                    lodbake_io::HeightRange::MIN_KEY,
                    lodbake_io::HeightRange::MAX_KEY
                )));
            };
            Some(HeightMap { image, min: range.min, max: range.max })
        }
        None => None,
    };
    let material = Material { normal_map: asset.normal_map.as_ref(), normal_map_space: space, height_map };
    renderer.upload_with(&asset.mesh, &material, shading).map_err(|e| e.about(path.display()))
}

/// OUT.png -> OUT_view{k}.png.
fn view_path(output: &Path, k: usize) -> PathBuf {
    let stem = output.file_stem().unwrap_or_default().to_string_lossy();
    let ext = output.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    output.with_file_name(format!("{stem}_view{k}{ext}"))
}

fn parse_direction(text: &str) -> Result<Vec3, String> {
    let values: Vec<f32> = text
        .split(',')
        .map(|v| v.trim().parse::<f32>().map_err(|e| format!("{v:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match values[..] {
        // The length too must be finite: the light direction is normalised.
        [x, y, z] if Vec3::new(x, y, z).length() > 0.0 && Vec3::new(x, y, z).length().is_finite() => {
            Ok(Vec3::new(x, y, z))
        }
        _ => Err(format!("expected three numbers x,y,z not all zero, got {text:?}")),
    }
}
