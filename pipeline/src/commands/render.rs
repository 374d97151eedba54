//! `lodbake render IN -o OUT.png`: a headless preview of a mesh in one of the five shading modes, from one
//! or several orbit views (`--views N` writes OUT_view0.png ... for the metrics stage). Normal and height
//! maps come from the `.glb` material (`normalTexture`, `extras.height_texture` with `height_min`/
//! `height_max`).

use crate::cli::{CliError, Output};
use lodbake_io::Asset;
use lodbake_mesh::{Aabb, Vec3};
use lodbake_render::{
    GpuMaterial, GpuMesh, HeightMap, Material, NormalMapSpace, RenderError, RenderOptions, Renderer, Shading,
    View,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
    NormalMap,
    Bump,
}

impl From<ShadingArg> for Shading {
    fn from(s: ShadingArg) -> Shading {
        match s {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
            ShadingArg::NormalMap => Shading::NormalMap,
            ShadingArg::Bump => Shading::Bump,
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
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 1024)]
    pub size: u32,
    /// Orbit angle around +Y, degrees: 0 looks from +Z (the front), 90 from +X.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub azimuth: f32,
    /// Orbit angle above the horizon, degrees (-89 to 89).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub elevation: f32,
    /// Direction towards the light in camera space, "x,y,z" (x right, y up, z towards the viewer).
    #[arg(long, default_value = "-0.4,0.5,1", value_parser = parse_direction, allow_hyphen_values = true)]
    pub light: Vec3,
    /// Blinn-Phong specular exponent.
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
    /// Shading mode [default: normal-map if the file has a normal map, else phong].
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Frame of the normal map.
    #[arg(long, value_enum, default_value = "tangent")]
    pub normal_space: SpaceArg,
    /// Number of views, evenly spaced in azimuth from --azimuth.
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

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    if args.views == 0 {
        return Err(CliError::bad_input("--views must be at least 1"));
    }
    out.limits.check_texture_size("--size", args.view.size)?;
    let start = Instant::now();
    let asset = lodbake_io::load_asset_with_limits(
        &args.input,
        &lodbake_io::GltfOptions { scene: None, textures: true },
        &out.limits.load(),
    )
    .map_err(CliError::bad_input)?;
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
    let renderer = Renderer::new().map_err(|e| render_error(&args.input, e))?;
    let start = Instant::now();
    let (mesh, material) = upload(&renderer, &args.input, &asset, space)?;
    let upload_seconds = start.elapsed().as_secs_f64();

    let views = View::orbits(bounds, args.views, args.view.azimuth, args.view.elevation);
    let mut reports = Vec::new();
    for (k, view) in views.into_iter().enumerate() {
        let output = if args.views == 1 { args.output.clone() } else { view_path(&args.output, k) };
        let start = Instant::now();
        let options = RenderOptions { shading, ..render_options(&args.view, view) };
        let image = renderer.render(&mesh, &material, &options).map_err(|e| render_error(&args.input, e))?;
        let render_seconds = start.elapsed().as_secs_f64();
        write_png(&output, &image)?;
        let azimuth_deg = args.view.azimuth + 360.0 * k as f32 / args.views as f32;
        reports.push(ViewReport { output, azimuth_deg, elevation_deg: args.view.elevation, render_seconds });
    }
    let report = Report {
        input: args.input.clone(),
        adapter: renderer.adapter_name(),
        shading,
        triangles: mesh.triangle_count,
        normals_computed: mesh.normals_computed,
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

/// The box the camera frames: `--frame-from`'s mesh, else the asset's own.
pub(crate) fn framing_bounds(view: &ViewArgs, asset: &Asset, out: &Output) -> Result<Aabb, CliError> {
    match &view.frame_from {
        Some(path) => Ok(lodbake_io::load_with_limits(path, &out.limits.load())
            .map_err(CliError::bad_input)?
            .mesh
            .bounds()),
        None => Ok(asset.mesh.bounds()),
    }
}

/// Uploads the asset's mesh and its maps; the height map's range comes from the material's extras.
pub(crate) fn upload(
    renderer: &Renderer,
    path: &Path,
    asset: &Asset,
    space: NormalMapSpace,
) -> Result<(GpuMesh, GpuMaterial), CliError> {
    let height_map = match &asset.height_map {
        Some(image) => {
            let range = |key: &str| asset.extras.get(key).and_then(serde_json::Value::as_f64);
            let (Some(min), Some(max)) = (range("height_min"), range("height_max")) else {
                return Err(CliError::bad_input(format!(
                    "{}: the height map has no range (material extras height_min/height_max)",
                    path.display()
                )));
            };
            Some(HeightMap { image, min: min as f32, max: max as f32 })
        }
        None => None,
    };
    let material = Material { normal_map: asset.normal_map.as_ref(), normal_map_space: space, height_map };
    let mesh = renderer.upload_mesh(&asset.mesh).map_err(|e| render_error(path, e))?;
    let material = renderer.upload_material(&material).map_err(|e| render_error(path, e))?;
    Ok((mesh, material))
}

pub(crate) fn render_options(args: &ViewArgs, view: View) -> RenderOptions {
    RenderOptions {
        width: args.size,
        height: args.size,
        msaa: args.msaa,
        light_dir: args.light,
        shininess: args.shininess,
        ..RenderOptions::new(view)
    }
}

/// Input problems (a missing map or attribute) are the input's fault; the rest is the machine's.
pub(crate) fn render_error(path: &Path, e: RenderError) -> CliError {
    match e {
        RenderError::BadInput(problem) => CliError::bad_input(format!("{}: {problem}", path.display())),
        other => CliError::internal(other),
    }
}

pub(crate) fn write_png(path: &Path, image: &image::RgbaImage) -> Result<(), CliError> {
    lodbake_io::write_atomically(path, |w| {
        image.write_to(w, image::ImageFormat::Png).map_err(std::io::Error::other)
    })
    .map_err(CliError::internal)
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
        [x, y, z] if Vec3::new(x, y, z).length() > 0.0 && Vec3::new(x, y, z).is_finite() => {
            Ok(Vec3::new(x, y, z))
        }
        _ => Err(format!("expected three numbers x,y,z not all zero, got {text:?}")),
    }
}
