//! `lodbake info FILE`: what a mesh file holds (counts, bounds, attributes), what the loader had to
//! convert or drop, and what is wrong with it (degenerate and duplicate triangles, unused vertices,
//! non-manifold or inconsistently oriented edges). A file that cannot be loaded is a one-line error
//! naming it, exit status 2.

use crate::cli::{CliError, Output};
use crate::stages;
use lodbake_io::LoadReport;
use lodbake_mesh::{TopologyStats, ValidationReport, WeldOptions};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Mesh file to describe (.glb, .gltf, .obj or .ply).
    pub file: PathBuf,
}

#[derive(serde::Serialize)]
struct Report {
    file: PathBuf,
    format: String,
    vertices: usize,
    triangles: usize,
    /// glTF attribute names present: POSITION, NORMAL, TEXCOORD_0, TANGENT.
    attributes: Vec<&'static str>,
    bounds_min: [f32; 3],
    bounds_max: [f32; 3],
    /// Object units; the unit of every `_rel` figure elsewhere.
    diagonal: f32,
    surface_area: f64,
    validation: ValidationReport,
    /// Over the vertices as stored: split vertices (UV seams, hard edges) show up as boundary edges.
    topology: TopologyStats,
    /// Vertices left after merging bit-identical positions, and the topology of that welded surface:
    /// the shape's own boundary, non-manifold edges and components.
    vertices_position_welded: usize,
    topology_position_welded: TopologyStats,
    /// What the loader converted or dropped (skipped primitives, triangulated polygons, ignored data).
    load: LoadReport,
    load_seconds: f64,
    /// Everything above that a later stage may trip over, one sentence each; empty for a clean mesh.
    problems: Vec<String>,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let start = Instant::now();
    let loaded = stages::load(&args.file, &out.limits.load())?;
    let load_seconds = start.elapsed().as_secs_f64();
    let mesh = loaded.mesh;
    let bounds = mesh.bounds();
    let topology = mesh.topology();
    let mut welded = mesh.clone();
    let weld = welded.weld(WeldOptions { tolerance: 0.0, keep_attribute_seams: false });
    let topology_position_welded =
        if weld.vertices_after == weld.vertices_before { topology.clone() } else { welded.topology() };
    drop(welded);
    let mut report = Report {
        file: args.file.clone(),
        format: loaded.report.format.clone(),
        vertices: mesh.vertex_count(),
        triangles: mesh.triangle_count(),
        attributes: mesh.attribute_names(),
        bounds_min: bounds.min.to_array(),
        bounds_max: bounds.max.to_array(),
        diagonal: bounds.diagonal(),
        surface_area: mesh.surface_area(),
        validation: loaded.report.validation.clone(),
        topology,
        vertices_position_welded: weld.vertices_after,
        topology_position_welded,
        load: loaded.report,
        load_seconds,
        problems: Vec::new(),
    };
    report.problems = problems(&report);
    out.report(&report, || human(&report))
}

fn problems(r: &Report) -> Vec<String> {
    let v = &r.validation;
    let t = &r.topology_position_welded;
    let l = &r.load;
    let mut problems = Vec::new();
    let mut say = |count: usize, what: &str| {
        if count > 0 {
            problems.push(format!("{count} {what}"));
        }
    };
    say(v.degenerate_triangles, "degenerate triangles (repeated vertex or zero area)");
    say(v.duplicate_triangles, "duplicate triangles (same three vertices as another)");
    say(v.unreferenced_vertices, "vertices used by no triangle");
    say(t.non_manifold_edges, "non-manifold edges (more than two triangles), after welding positions");
    say(
        t.inconsistently_oriented_edges,
        "inconsistently oriented edges (neighbours disagree on the front side)",
    );
    say(l.skipped_primitives.len(), "glTF primitives skipped (not triangles)");
    say(l.degenerate_faces_dropped, "faces with fewer than 3 corners dropped");
    for ignored in &l.ignored {
        problems.push(format!("ignored: {ignored}"));
    }
    problems
}

fn human(r: &Report) -> String {
    let t = &r.topology;
    let w = &r.topology_position_welded;
    let mut text = format!(
        "{}: {} ({:.3} s)\n  {} vertices, {} triangles, attributes {}\n  bounds [{:.6}, {:.6}, {:.6}] .. [{:.6}, {:.6}, {:.6}], \
         diagonal {:.6}, area {:.6}\n  edges {}: {} boundary, {} non-manifold, {} inconsistently oriented; {} components\n",
        r.file.display(),
        r.format,
        r.load_seconds,
        r.vertices,
        r.triangles,
        r.attributes.join(" "),
        r.bounds_min[0],
        r.bounds_min[1],
        r.bounds_min[2],
        r.bounds_max[0],
        r.bounds_max[1],
        r.bounds_max[2],
        r.diagonal,
        r.surface_area,
        t.edges,
        t.boundary_edges,
        t.non_manifold_edges,
        t.inconsistently_oriented_edges,
        t.connected_components,
    );
    if r.vertices_position_welded != r.vertices {
        text += &format!(
            "  welding positions: {} vertices; {} boundary, {} non-manifold edges; {} components\n",
            r.vertices_position_welded, w.boundary_edges, w.non_manifold_edges, w.connected_components
        );
    }
    if r.load.polygons_triangulated > 0 {
        text += &format!("  {} polygons triangulated\n", r.load.polygons_triangulated);
    }
    if r.problems.is_empty() {
        text += "  no problems found";
    } else {
        text += &format!("  problems:\n    {}", r.problems.join("\n    "));
    }
    text
}
