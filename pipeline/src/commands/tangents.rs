//! `lodbake tangents IN -o OUT [--mode mikktspace|per-vertex]`: gives a mesh with UVs tangent frames
//! (TANGENT: xyz along +u, w = handedness), splitting vertices where frames differ, and reports what was
//! split, mirrored, degenerate or given a fallback frame. Normals are computed when the input has none.
//!
//! A `.glb` output keeps the whole asset ([`scene_stages::tangents_scene`]): every primitive with UVs
//! gets its tangents, and materials (their normal maps still referenced), textures, nodes, skins,
//! animations and per-vertex colours and weights are written back. What the reader could not carry
//! is a warning (with `--strict`, an error), and so is what a `.ply` output cannot hold.

use crate::cli::{CliError, Output};
use crate::scene_stages::{self, PrimitiveIndex, PrimitiveTangents};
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
    /// Refuse (exit 2, nothing written) instead of warning when something of the input cannot be
    /// carried to the output.
    #[arg(long)]
    pub strict: bool,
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

/// The report of a whole glTF asset.
#[derive(serde::Serialize)]
struct SceneReport<'a> {
    input: &'a Path,
    output: &'a Path,
    /// Every primitive's figures together ([`scene_stages::tangent_totals`]).
    tangents: TangentReport,
    primitives: Vec<PrimitiveTangents>,
    /// Primitives left without tangents: they have no UVs.
    primitives_without_uvs: Vec<PrimitiveIndex>,
    /// What the input had and the output does not, one line each (also warned on stderr).
    dropped: Vec<String>,
    save: SaveReport,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    // Refuse before any work an output that would silently lose what this command computes.
    let format = stages::mesh_output_format(&args.output)?;
    if format == Format::Obj {
        return Err(CliError::bad_input(format!(
            "{}: OBJ cannot store tangents: write .glb or .ply",
            args.output.display()
        )));
    }
    if scene_stages::whole_scene(format) {
        return run_on_scene(args, out);
    }
    let loaded = stages::load(&args.input, &out.limits.load())?;
    scene_stages::check_dropped(&args.input, &loaded.report.ignored, args.strict)?;
    let (mesh, tangents) =
        stages::tangents(&loaded.mesh, args.mode.into()).map_err(|e| e.about(args.input.display()))?;
    let save = stages::save(&args.output, &mesh)?;
    let report = Report { input: &args.input, output: &args.output, load: loaded.report, tangents, save };
    out.report(&report, || human_summary(&report.tangents, report.output, &report.save))
}

/// `tangents` of a whole asset written as `.glb`: every primitive with UVs, everything else kept.
fn run_on_scene(args: &Args, out: &Output) -> Result<(), CliError> {
    let mut scene = stages::load_scene(&args.input, &out.limits.load())?;
    scene_stages::check_primitives(&args.input, &scene)?;
    let mode = args.mode.into();
    let (primitives, primitives_without_uvs) =
        scene_stages::tangents_scene(&mut scene, mode).map_err(|e| e.about(args.input.display()))?;
    let dropped = std::mem::take(&mut scene.dropped);
    scene_stages::check_dropped(&args.input, &dropped, args.strict)?;
    let save = stages::save_scene(&args.output, &scene)?;
    let report = SceneReport {
        input: &args.input,
        output: &args.output,
        tangents: scene_stages::tangent_totals(mode, &primitives),
        primitives,
        primitives_without_uvs,
        dropped,
        save,
    };
    out.report(&report, || {
        let mut text = format!(
            "{} primitives: {}",
            report.primitives.len(),
            human_summary(&report.tangents, report.output, &report.save)
        );
        if !report.primitives_without_uvs.is_empty() {
            text += &format!(
                "\n{} primitives without UVs left without tangents",
                report.primitives_without_uvs.len()
            );
        }
        text
    })
}

fn human_summary(t: &TangentReport, output: &Path, save: &SaveReport) -> String {
    let mode = match t.mode {
        TangentMode::MikkTSpace => "MikkTSpace",
        TangentMode::PerVertex => "per-vertex",
    };
    let mut text = format!(
        "{}: {mode} tangents, {} triangles ({} mirrored), {} -> {} vertices ({} split), {:.3} s",
        output.display(),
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
    if !save.dropped_attributes.is_empty() {
        text.push_str(&format!("\nnot stored by this format: {}", save.dropped_attributes.join(", ")));
    }
    text
}
