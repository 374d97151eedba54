//! `lodbake tangents IN -o OUT [--mode mikktspace|per-vertex]`: gives a mesh with UVs tangent frames
//! (TANGENT: xyz along +u, w = handedness), splitting vertices where frames differ, and reports what was
//! split, mirrored, degenerate or given a fallback frame. Normals are computed when the input has none.

use crate::cli::{CliError, Output};
use crate::stages;
use lodbake_io::{Format, LoadReport, SaveReport};
use lodbake_tangent::{TangentMode, TangentReport};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Mesh with UVs (.glb, .gltf, .obj or .ply).
    pub input: PathBuf,
    /// Where to write the mesh with tangents (.glb or .ply; OBJ cannot store tangents).
    #[arg(short, long)]
    pub output: PathBuf,
    /// `mikktspace`: what glTF viewers, Blender and engines decode normal maps with (use it for glTF
    /// output). `per-vertex`: averaged per-vertex frames (the classic per-triangle TBN, parallel, faster).
    #[arg(long, value_enum, default_value_t = Mode::Mikktspace)]
    pub mode: Mode,
}

/// [`TangentMode`] as typed on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Mode {
    Mikktspace,
    PerVertex,
}

impl From<Mode> for TangentMode {
    fn from(mode: Mode) -> TangentMode {
        match mode {
            Mode::Mikktspace => TangentMode::MikkTSpace,
            Mode::PerVertex => TangentMode::PerVertex,
        }
    }
}

#[derive(serde::Serialize)]
struct Report<'a> {
    input: &'a Path,
    output: &'a Path,
    load: LoadReport,
    tangents: TangentReport,
    save: SaveReport,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    // Refuse before any work an output that would silently lose what this command computes.
    if stages::mesh_output_format(&args.output)? == Format::Obj {
        return Err(CliError::bad_input(format!(
            "{}: OBJ cannot store tangents: write .glb or .ply",
            args.output.display()
        )));
    }
    let loaded = stages::load(&args.input, &out.limits.load())?;
    let (mesh, tangents) =
        stages::tangents(&loaded.mesh, args.mode.into()).map_err(|e| e.about(args.input.display()))?;
    let save = stages::save(&args.output, &mesh)?;
    let report = Report { input: &args.input, output: &args.output, load: loaded.report, tangents, save };
    out.report(&report, || human_summary(&report))
}

fn human_summary(r: &Report) -> String {
    let t = &r.tangents;
    let mode = match t.mode {
        TangentMode::MikkTSpace => "MikkTSpace",
        TangentMode::PerVertex => "per-vertex",
    };
    let mut text = format!(
        "{}: {mode} tangents, {} triangles ({} mirrored), {} -> {} vertices ({} split), {:.3} s",
        r.output.display(),
        t.triangles,
        t.mirrored_triangles,
        t.vertices_before,
        t.vertices_after,
        t.vertices_split,
        t.seconds
    );
    if t.normals_computed {
        text.push_str("\nthe input had no normals: computed them (angle-weighted)");
        if t.normal_fallback_vertices > 0 {
            text.push_str(&format!(
                ", +Z at {} vertices of only zero-area faces",
                t.normal_fallback_vertices
            ));
        }
    }
    if t.zero_uv_area_triangles + t.zero_position_area_triangles + t.fallback_frame_vertices > 0 {
        text.push_str(&format!(
            "\n{} triangles with zero UV area, {} with zero area; {} vertices got a fallback frame",
            t.zero_uv_area_triangles, t.zero_position_area_triangles, t.fallback_frame_vertices
        ));
    }
    if !r.save.dropped_attributes.is_empty() {
        text.push_str(&format!("\nnot stored by this format: {}", r.save.dropped_attributes.join(", ")));
    }
    text
}
