//! `lodbake info FILE`: what a mesh file holds (counts, bounds, attributes), what the loader had to
//! convert or drop, and what is wrong with it (degenerate and duplicate triangles, unused vertices,
//! non-manifold or inconsistently oriented edges). A file that cannot be loaded is a one-line error
//! naming it, exit status 2.
//!
//! Also the whole asset as the scene model reads it (`scene`): scenes, nodes, meshes with
//! their primitives (triangles, vertices, attributes), materials, textures (format and size), skins,
//! animations, cameras, and what the reader could not carry. The mesh figures are of the default
//! scene merged into one mesh, as the other commands saw it before they kept scenes.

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
    /// The whole asset as the scene model reads it (an OBJ or PLY file is one node placing one mesh).
    scene: SceneSummary,
    /// Everything above that a later stage may trip over, one sentence each; empty for a clean mesh.
    problems: Vec<String>,
    /// What the file holds that a stage working on one mesh (`uv`, and `simplify` or `tangents` to
    /// .ply or .obj) leaves behind and the scene keeps (materials, skins, vertex colours, ...): the
    /// mesh reader's ignored lines that the scene reader carries.
    lost_as_one_mesh: Vec<String>,
}

/// What a glTF file holds, list by list, in the file's order (indices are positions in these lists).
#[derive(serde::Serialize)]
struct SceneSummary {
    counts: SceneCounts,
    default_scene: Option<usize>,
    scenes: Vec<SceneEntry>,
    nodes: Vec<NodeEntry>,
    meshes: Vec<MeshEntry>,
    materials: Vec<MaterialEntry>,
    textures: Vec<TextureEntry>,
    skins: Vec<SkinEntry>,
    animations: Vec<AnimationEntry>,
    cameras: Vec<CameraEntry>,
    extensions_used: Vec<String>,
    /// What the reader found but could not carry, one line each.
    dropped: Vec<String>,
}

#[derive(serde::Serialize)]
struct SceneCounts {
    scenes: usize,
    nodes: usize,
    meshes: usize,
    primitives: usize,
    materials: usize,
    textures: usize,
    images: usize,
    skins: usize,
    animations: usize,
    cameras: usize,
    /// Triangles of every primitive, each mesh counted once however many nodes place it.
    triangles: usize,
}

#[derive(serde::Serialize)]
struct SceneEntry {
    name: Option<String>,
    root_nodes: Vec<usize>,
}

#[derive(serde::Serialize)]
struct NodeEntry {
    name: Option<String>,
    children: Vec<usize>,
    mesh: Option<usize>,
    skin: Option<usize>,
    camera: Option<usize>,
}

#[derive(serde::Serialize)]
struct MeshEntry {
    name: Option<String>,
    /// Nodes placing the mesh (above 1: instancing).
    instances: usize,
    primitives: Vec<PrimitiveEntry>,
}

#[derive(serde::Serialize)]
struct PrimitiveEntry {
    triangles: usize,
    vertices: usize,
    /// glTF attribute names: POSITION, NORMAL, TEXCOORD_0/1, TANGENT, COLOR_0, JOINTS_0, WEIGHTS_0.
    attributes: Vec<&'static str>,
    material: Option<usize>,
    morph_targets: usize,
}

#[derive(serde::Serialize)]
struct MaterialEntry {
    name: Option<String>,
    /// The texture slots used, glTF names (`baseColorTexture`, `normalTexture`, ...), with the texture.
    textures: Vec<(&'static str, usize)>,
    alpha_mode: &'static str,
    double_sided: bool,
}

#[derive(serde::Serialize)]
struct TextureEntry {
    name: Option<String>,
    image: usize,
    /// `image/png` or `image/jpeg`.
    mime: String,
    /// From the image file's header; `None` when it cannot be read.
    width_texels: Option<u32>,
    height_texels: Option<u32>,
    encoded_bytes: usize,
}

#[derive(serde::Serialize)]
struct SkinEntry {
    name: Option<String>,
    joints: usize,
}

#[derive(serde::Serialize)]
struct AnimationEntry {
    name: Option<String>,
    channels: usize,
    /// The last keyframe time of any sampler.
    duration_seconds: f32,
}

#[derive(serde::Serialize)]
struct CameraEntry {
    name: Option<String>,
    /// `perspective` or `orthographic`.
    projection: &'static str,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let start = Instant::now();
    // Standard input can be read once only: both views of the asset are parsed from its bytes.
    let stdin = match lodbake_io::is_stdin(&args.file) {
        true => Some(lodbake_io::read_stdin()?),
        false => None,
    };
    let loaded = match &stdin {
        Some((bytes, format)) => stages::load_bytes(bytes, *format, &out.limits.load())?,
        None => stages::load(&args.file, &out.limits.load())?,
    };
    let load_seconds = start.elapsed().as_secs_f64();
    let mesh = loaded.mesh;
    let bounds = mesh.bounds();
    let topology = mesh.topology();
    let mut welded = mesh.clone();
    let weld = welded.weld(WeldOptions { tolerance: 0.0, keep_attribute_seams: false });
    let topology_position_welded =
        if weld.vertices_after == weld.vertices_before { topology.clone() } else { welded.topology() };
    drop(welded);
    let scene = match &stdin {
        Some((bytes, format)) => stages::load_scene_bytes(bytes, *format, &out.limits.load())?,
        None => stages::load_scene(&args.file, &out.limits.load())?,
    };
    let scene = scene_summary(&scene);
    let lost_as_one_mesh =
        loaded.report.ignored.iter().filter(|i| !scene.dropped.contains(i)).cloned().collect();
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
        scene,
        problems: Vec::new(),
        lost_as_one_mesh,
    };
    report.problems = problems(&report);
    out.report(&report, || human(&report))
}

fn scene_summary(scene: &lodbake_io::Scene) -> SceneSummary {
    use lodbake_scene::{AlphaMode, Projection};
    let instances = |m: usize| scene.nodes.iter().filter(|n| n.mesh == Some(m)).count();
    SceneSummary {
        counts: SceneCounts {
            scenes: scene.scenes.len(),
            nodes: scene.nodes.len(),
            meshes: scene.meshes.len(),
            primitives: scene.primitive_count(),
            materials: scene.materials.len(),
            textures: scene.textures.len(),
            images: scene.images.len(),
            skins: scene.skins.len(),
            animations: scene.animations.len(),
            cameras: scene.cameras.len(),
            triangles: scene.triangle_count(),
        },
        default_scene: scene.default_scene,
        scenes: (scene.scenes.iter())
            .map(|s| SceneEntry { name: s.name.clone(), root_nodes: s.nodes.clone() })
            .collect(),
        nodes: (scene.nodes.iter())
            .map(|n| NodeEntry {
                name: n.name.clone(),
                children: n.children.clone(),
                mesh: n.mesh,
                skin: n.skin,
                camera: n.camera,
            })
            .collect(),
        meshes: (scene.meshes.iter().enumerate())
            .map(|(m, mesh)| MeshEntry {
                name: mesh.name.clone(),
                instances: instances(m),
                primitives: (mesh.primitives.iter())
                    .map(|p| PrimitiveEntry {
                        triangles: p.mesh.triangle_count(),
                        vertices: p.mesh.vertex_count(),
                        attributes: p.attribute_names(),
                        material: p.material,
                        morph_targets: p.targets.len(),
                    })
                    .collect(),
            })
            .collect(),
        materials: (scene.materials.iter())
            .map(|m| MaterialEntry {
                name: m.name.clone(),
                textures: m.texture_refs().map(|(slot, r)| (slot, r.texture)).collect(),
                alpha_mode: match m.alpha_mode {
                    AlphaMode::Opaque => "OPAQUE",
                    AlphaMode::Mask => "MASK",
                    AlphaMode::Blend => "BLEND",
                },
                double_sided: m.double_sided,
            })
            .collect(),
        textures: (scene.textures.iter())
            .map(|t| {
                let image = scene.images.get(t.image);
                let size = image.and_then(|i| i.encoded_size());
                TextureEntry {
                    name: t.name.clone(),
                    image: t.image,
                    mime: image.map(|i| i.mime.clone()).unwrap_or_default(),
                    width_texels: size.map(|(w, _)| w),
                    height_texels: size.map(|(_, h)| h),
                    encoded_bytes: image.map_or(0, |i| i.encoded.len()),
                }
            })
            .collect(),
        skins: (scene.skins.iter())
            .map(|s| SkinEntry { name: s.name.clone(), joints: s.joints.len() })
            .collect(),
        animations: (scene.animations.iter())
            .map(|a| AnimationEntry {
                name: a.name.clone(),
                channels: a.channels.len(),
                duration_seconds: (a.samplers.iter())
                    .filter_map(|s| s.input.last().copied())
                    .fold(0.0, f32::max),
            })
            .collect(),
        cameras: (scene.cameras.iter())
            .map(|c| CameraEntry {
                name: c.name.clone(),
                projection: match c.projection {
                    Projection::Perspective { .. } => "perspective",
                    Projection::Orthographic { .. } => "orthographic",
                },
            })
            .collect(),
        extensions_used: scene.extensions_used.clone(),
        dropped: scene.dropped.clone(),
    }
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
    say(l.degenerate_faces_dropped, "faces with fewer than 3 corners dropped");
    // What even the scene reader, which carries the whole asset, leaves out (points and lines
    // primitives among them, one line each). What only the mesh reader leaves out is no defect of the
    // file ([`Report::lost_as_one_mesh`]).
    for dropped in &r.scene.dropped {
        problems.push(format!("ignored: {dropped}"));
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
    text += &scene_lines(&r.scene);
    if !r.lost_as_one_mesh.is_empty() {
        text += &format!(
            "  as one mesh (uv, simplify or tangents to .ply/.obj) it loses: {}\n",
            r.lost_as_one_mesh.join("; ")
        );
    }
    if r.problems.is_empty() {
        text += "  no problems found";
    } else {
        text += &format!("  problems:\n    {}", r.problems.join("\n    "));
    }
    text
}

/// The scene part of the human summary: the counts, then one line per mesh and per texture.
fn scene_lines(s: &SceneSummary) -> String {
    let c = &s.counts;
    let mut text = format!(
        "  scene: {} scenes, {} nodes, {} meshes ({} primitives, {} triangles), {} materials, {} textures, \
         {} images, {} skins, {} animations, {} cameras\n",
        c.scenes,
        c.nodes,
        c.meshes,
        c.primitives,
        c.triangles,
        c.materials,
        c.textures,
        c.images,
        c.skins,
        c.animations,
        c.cameras
    );
    for (m, mesh) in s.meshes.iter().enumerate() {
        let name = mesh.name.as_deref().unwrap_or("");
        text += &format!("    mesh {m} {name:?}, {} instances:\n", mesh.instances);
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            text += &format!(
                "      primitive {p}: {} triangles, {} vertices, {}, material {}{}\n",
                primitive.triangles,
                primitive.vertices,
                primitive.attributes.join(" "),
                primitive.material.map_or("default".into(), |m| m.to_string()),
                match primitive.morph_targets {
                    0 => String::new(),
                    n => format!(", {n} morph targets"),
                }
            );
        }
    }
    for (t, texture) in s.textures.iter().enumerate() {
        let size = match (texture.width_texels, texture.height_texels) {
            (Some(w), Some(h)) => format!("{w}x{h}"),
            _ => "unknown size".into(),
        };
        text += &format!("    texture {t}: image {} {} {size}\n", texture.image, texture.mime);
    }
    text
}
