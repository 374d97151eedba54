//! `lodbake uv IN -o OUT`: gives a mesh without UVs (or any mesh, with `--force`) a texture atlas laid
//! out for `--resolution` texels with `--padding` empty texels between charts, and reports its quality.
//! `--preview atlas.png` also draws the layout.

use crate::cli::{CliError, Output};
use crate::{limits, stages};
use lodbake_io::{LoadReport, SaveReport};
use lodbake_uv::{AtlasOptions, AtlasReport, draw_preview};
use std::path::PathBuf;

/// Largest preview image side, in pixels: beyond it the PNG grows without showing more.
const MAX_PREVIEW_SIZE: u32 = 4096;

#[derive(clap::Args)]
pub struct Args {
    /// Mesh to unwrap (.glb, .gltf, .obj or .ply).
    pub input: PathBuf,
    /// Where to write the mesh with its atlas (.glb, .obj or .ply).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Width and height of the texture the atlas is laid out for, in texels (16 to 16384).
    #[arg(long, default_value_t = AtlasOptions::default().resolution)]
    pub resolution: u32,
    /// Empty texels kept between charts and between a chart and the border (less than resolution / 4).
    #[arg(long, default_value_t = AtlasOptions::default().padding_texels)]
    pub padding: u32,
    /// Replace the UVs of an input that already has some (by default they are kept).
    #[arg(long)]
    pub force: bool,
    /// Also write a PNG of the layout: each chart in a colour, outlines white, mirrored triangles red
    /// (at the atlas resolution, at most 4096 pixels).
    #[arg(long, value_name = "PNG")]
    pub preview: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    input: &'a std::path::Path,
    output: &'a std::path::Path,
    preview: Option<&'a std::path::Path>,
    load: LoadReport,
    atlas: AtlasReport,
    save: SaveReport,
}

impl Args {
    /// The atlas options, with the output formats checked, before the input is read.
    pub fn options(&self, out: &Output) -> Result<AtlasOptions, CliError> {
        stages::mesh_output_format(&self.output)?;
        if let Some(preview) = &self.preview {
            stages::check_png_output(preview)?;
        }
        limits::MAP_SIZE.check("--resolution", self.resolution).map_err(CliError::bad_input)?;
        out.limits.check_texture_size("--resolution", self.resolution)?;
        if self.padding >= self.resolution / 4 {
            return Err(CliError::bad_input(format!(
                "--padding = {} must be less than --resolution / 4 = {}",
                self.padding,
                self.resolution / 4
            )));
        }
        Ok(AtlasOptions {
            resolution: self.resolution,
            padding_texels: self.padding,
            force: self.force,
            ..AtlasOptions::default()
        })
    }
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let options = args.options(out)?;
    let loaded = stages::load(&args.input, &out.limits.load())?;
    // The atlas is of one mesh: what else the input had is said.
    crate::scene_stages::check_dropped(&args.input, &loaded.report.ignored, false)?;
    let (mesh, atlas) = stages::atlas(&loaded.mesh, &options).map_err(|e| e.about(args.input.display()))?;
    let save = stages::save(&args.output, &mesh)?;
    if let Some(path) = &args.preview {
        stages::write_png(path, &draw_preview(&mesh, args.resolution.min(MAX_PREVIEW_SIZE)))?;
    }
    let report = Report {
        input: &args.input,
        output: &args.output,
        preview: args.preview.as_deref(),
        load: loaded.report,
        atlas,
        save,
    };
    out.report(&report, || human_summary(&report))
}

fn human_summary(r: &Report) -> String {
    let a = &r.atlas;
    let q = &a.quality;
    let mut text = if a.passed_through {
        format!(
            "{}: already has UVs, kept (--force rebuilds them): {} charts, utilisation {:.3}",
            r.output.display(),
            q.charts,
            q.utilisation
        )
    } else {
        format!(
            "{}: {} triangles, {} charts ({} -> {} vertices), {}x{} texels, utilisation {:.3}, \
             L2 stretch mean {:.3} max {:.2}, {} flipped, {} overlapping chart pairs, \
             min gap {} texels (border {:.1}), {:.3} s",
            r.output.display(),
            a.triangles,
            q.charts,
            a.vertices_before,
            a.vertices_after,
            a.resolution,
            a.resolution,
            q.utilisation,
            q.mean_l2_stretch,
            q.max_l2_stretch,
            q.flipped_triangles,
            q.overlapping_chart_pairs,
            q.min_chart_gap_texels.map_or("-".to_string(), |g| format!("{g:.1}")),
            q.min_border_gap_texels,
            a.seconds
        )
    };
    if a.replaced_existing_uvs {
        text.push_str("\nreplaced the input's UVs (--force)");
    }
    if a.tangents_dropped {
        text.push_str("\ndropped the input's tangents: they belonged to the old UVs");
    }
    if !r.save.dropped_attributes.is_empty() {
        text.push_str(&format!("\nnot stored by this format: {}", r.save.dropped_attributes.join(", ")));
    }
    if let Some(p) = r.preview {
        text.push_str(&format!("\npreview: {}", p.display()));
    }
    text
}
