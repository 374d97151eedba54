//! glTF 2.0 reading (`.glb` and `.gltf`): the triangle primitives of one scene, with their node
//! transforms applied, merged into one mesh; plus the first primitive's material (normal map, height
//! map, `extras`).
//!
//! The `gltf` crate parses and validates the JSON (every index points at something that exists); the
//! accessor data is read here, with every byte range checked against its buffer view and buffer, so a
//! file that lies about its sizes is an error, never a panic or an out-of-bounds read. Reading accessors
//! directly out of the BIN chunk (no copy of the chunk) keeps peak memory at file + mesh.

use crate::glb_container::{self, GlbChunks};
use crate::gltf_accessor::{
    check_position_accessors, declared_triangles, decode_image, image_bytes, read_floats_into,
    read_indices_into, read_joints, resolve_buffers, strip_or_fan_triangles,
};
use crate::{Asset, FileError, LoadLimits, LoadReport, SkippedPrimitive, read_gltf_input};
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use gltf::mesh::{Mode, Semantic};
use image::DynamicImage;
use lodbake_mesh::Mesh;
use std::borrow::Cow;
use std::path::Path;

/// What to read from a glTF file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GltfOptions {
    /// The scene to read; `None` reads the file's default scene (`scene`), else its first scene, else
    /// the nodes that have no parent.
    pub scene: Option<usize>,
    /// Decode the material's normal and height maps (PNG). Off, the asset's maps are `None`.
    pub textures: bool,
}

/// Reads the mesh (and, with `options.textures`, the maps) of a `.glb` or `.gltf` file.
pub(crate) fn load(path: &Path, options: &GltfOptions, limits: &LoadLimits) -> Result<Asset, FileError> {
    let bytes = read_gltf_input(path, limits)?;
    let mut asset = parse(path, &bytes, options, limits)?;
    // The file bytes are not needed any more: free them before validation allocates.
    drop(bytes);
    let (mesh, report) = crate::validated(path, asset.mesh, asset.report)?;
    asset.mesh = mesh;
    asset.report = report;
    Ok(asset)
}

/// Reads the bytes of a `.glb` or `.gltf` file; `path` names it in errors and is where relative buffer
/// and image URIs are looked up. The mesh is not yet validated.
pub(crate) fn parse(
    path: &Path,
    bytes: &[u8],
    options: &GltfOptions,
    limits: &LoadLimits,
) -> Result<Asset, FileError> {
    let err = |problem: String| FileError::new(path, problem);
    let is_glb = glb_container::is_glb(path, bytes);
    let GlbChunks { json, bin } = glb_container::json_and_bin(path, bytes).map_err(err)?;
    let root = gltf::json::Root::from_slice(json).map_err(|e| err(format!("invalid glTF JSON: {e}")))?;
    check_position_accessors(&root).map_err(err)?;
    let document = gltf::Document::from_json(root).map_err(|e| err(e.to_string()))?;
    // Before an external buffer is read.
    limits.check_triangles(declared_triangles(&document), "the primitives declare").map_err(err)?;
    let buffers = resolve_buffers(path, &document, bin).map_err(err)?;

    let mut report = LoadReport::new(if is_glb { "glb" } else { "gltf" });
    let instances = scene_instances(&document, options.scene, &buffers).map_err(err)?;
    let mesh = merge_primitives(&buffers, &instances, options, limits, &mut report).map_err(err)?;
    let mut asset =
        Asset { mesh, normal_map: None, height_map: None, extras: serde_json::Value::Null, report };
    if let Some(material) = first_material(&instances) {
        asset.extras = match material.extras() {
            Some(raw) => serde_json::from_str(raw.get()).map_err(|e| err(format!("material extras: {e}")))?,
            None => serde_json::Value::Null,
        };
        if options.textures {
            read_maps(path, &document, &material, &buffers, limits, &mut asset).map_err(err)?;
        }
    }
    Ok(asset)
}

/// A mesh placed in the scene by a node, with the node's world transform.
struct Instance<'a> {
    mesh: gltf::Mesh<'a>,
    world: Mat4,
    /// For a node with a skin whose joints are all in the scene: each joint's world matrix times its
    /// inverse bind matrix. Its primitives with JOINTS_0 and WEIGHTS_0 are posed by them, as a viewer
    /// draws them with no animation playing (the node's own transform is ignored, as glTF says), the
    /// same pose as [`lodbake_scene::Scene::flatten`]'s.
    joint_matrices: Option<Vec<Mat4>>,
}

/// Walks the node hierarchy of the chosen scene. Iterative, so a deep chain cannot overflow the stack;
/// a node reached twice (a cycle, or a node with two parents, both invalid glTF) is an error.
fn scene_instances<'a>(
    document: &'a gltf::Document,
    scene: Option<usize>,
    buffers: &[Cow<[u8]>],
) -> Result<Vec<Instance<'a>>, String> {
    let roots: Vec<gltf::Node> = match scene {
        Some(s) => document
            .scenes()
            .nth(s)
            .ok_or(format!("scene {s} requested, the file has {}", document.scenes().len()))?
            .nodes()
            .collect(),
        None => match document.default_scene().or_else(|| document.scenes().next()) {
            Some(s) => s.nodes().collect(),
            None => {
                let mut has_parent = vec![false; document.nodes().len()];
                for node in document.nodes() {
                    for child in node.children() {
                        has_parent[child.index()] = true;
                    }
                }
                document.nodes().filter(|n| !has_parent[n.index()]).collect()
            }
        },
    };
    // The world matrix of each node of the scene (`None`: not in it).
    let mut worlds: Vec<Option<Mat4>> = vec![None; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, Mat4)> = roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY)).collect();
    let mut placed = Vec::new();
    while let Some((node, parent)) = stack.pop() {
        if worlds[node.index()].is_some() {
            return Err(format!(
                "node {} is reached twice: the node graph has a cycle or shared child",
                node.index()
            ));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        worlds[node.index()] = Some(world);
        if let Some(mesh) = node.mesh() {
            placed.push((node.clone(), mesh, world));
        }
        // Reversed so that children are visited in file order.
        let children: Vec<_> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    let mut instances = Vec::with_capacity(placed.len());
    // Joint matrices once every node's world matrix is known: a joint may come after its mesh.
    for (node, mesh, world) in placed {
        let joint_matrices = match node.skin() {
            Some(skin) => joint_matrices(&skin, &worlds, buffers)
                .map_err(|e| format!("skins[{}]: {e}", skin.index()))?,
            None => None,
        };
        instances.push(Instance { mesh, world, joint_matrices });
    }
    Ok(instances)
}

/// Each joint's world matrix times its inverse bind matrix (the identity where the skin has none);
/// `None` if a joint is not in the scene, whose primitives then stay in the bind pose, placed by their
/// node.
fn joint_matrices(
    skin: &gltf::Skin,
    worlds: &[Option<Mat4>],
    buffers: &[Cow<[u8]>],
) -> Result<Option<Vec<Mat4>>, String> {
    let mut inverse_binds = Vec::new();
    if let Some(accessor) = skin.inverse_bind_matrices() {
        read_floats_into::<16, _>(&accessor, buffers, &mut inverse_binds, |m| Mat4::from_cols_array(&m))?;
    }
    Ok(skin
        .joints()
        .enumerate()
        .map(|(k, joint)| {
            Some(worlds[joint.index()]? * inverse_binds.get(k).copied().unwrap_or(Mat4::IDENTITY))
        })
        .collect())
}

/// The attributes that every triangle primitive has, so the merged mesh can carry them.
struct Shared {
    normals: bool,
    uvs: bool,
    tangents: bool,
}

fn is_triangles(mode: Mode) -> bool {
    matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)
}

fn merge_primitives(
    buffers: &[Cow<[u8]>],
    instances: &[Instance],
    options: &GltfOptions,
    limits: &LoadLimits,
    report: &mut LoadReport,
) -> Result<Mesh, String> {
    let mut shared = Shared { normals: true, uvs: true, tangents: true };
    let (mut vertices, mut corners) = (0usize, 0usize);
    for instance in instances {
        for primitive in instance.mesh.primitives() {
            if !is_triangles(primitive.mode()) || primitive.get(&Semantic::Positions).is_none() {
                continue;
            }
            shared.normals &= primitive.get(&Semantic::Normals).is_some();
            shared.uvs &= primitive.get(&Semantic::TexCoords(0)).is_some();
            shared.tangents &= primitive.get(&Semantic::Tangents).is_some() && shared.normals;
            let count = primitive.get(&Semantic::Positions).map_or(0, |a| a.count());
            vertices += count;
            corners += primitive.indices().map_or(count, |a| a.count());
        }
    }
    limits.check_triangles(corners as u64 / 3, "the triangle primitives declare")?;
    // Counts come from accessors whose byte ranges are checked only when read: cap the reservation by
    // what the buffers could possibly hold (at least 1 byte per value).
    let total_bytes: usize = buffers.iter().map(|b| b.len()).sum();
    let mut mesh = Mesh {
        positions: Vec::with_capacity(vertices.min(total_bytes / 3)),
        normals: shared.normals.then(Vec::new),
        uvs: shared.uvs.then(Vec::new),
        tangents: shared.tangents.then(Vec::new),
        indices: Vec::with_capacity(corners.min(total_bytes)),
    };
    let mut first_material = None;
    let mut other_materials = false;
    // Primitives of one instance that share their vertex accessors (one primitive per material over
    // one vertex array is common) share their vertices too, instead of each appending a copy.
    let mut appended: Vec<(usize, [Option<usize>; 4], usize)> = Vec::new();
    for (i, instance) in instances.iter().enumerate() {
        for primitive in instance.mesh.primitives() {
            let (m, p) = (instance.mesh.index(), primitive.index());
            let skip = |reason: String| SkippedPrimitive { mesh: m, primitive: p, reason };
            if !is_triangles(primitive.mode()) {
                report.skipped_primitives.push(skip(format!("mode {:?} is not triangles", primitive.mode())));
                continue;
            }
            if primitive.get(&Semantic::Positions).is_none() {
                report.skipped_primitives.push(skip("no POSITION attribute".to_string()));
                continue;
            }
            let semantics =
                [Semantic::Positions, Semantic::Normals, Semantic::TexCoords(0), Semantic::Tangents];
            let key = semantics.map(|s| primitive.get(&s).map(|a| a.index()));
            let shared_base =
                appended.iter().find(|(j, k, _)| *j == i && *k == key).map(|&(_, _, base)| base);
            let context = |e: String| format!("mesh {m} primitive {p}: {e}");
            let base = match shared_base {
                Some(base) => base,
                None => {
                    let base = append_vertices(&primitive, instance, buffers, &shared, &mut mesh, report)
                        .map_err(context)?;
                    appended.push((i, key, base));
                    base
                }
            };
            append_triangles(&primitive, placing(instance, &primitive), base, buffers, &mut mesh, report)
                .map_err(context)?;
            report.primitives_merged += 1;
            let material = primitive.material().index();
            if first_material.is_none() {
                first_material = Some(material);
            } else if first_material != Some(material) {
                other_materials = true;
            }
        }
    }
    // A mesh has no material. Only the first primitive's normal and height maps are read with it,
    // and only when the caller asks for the maps: everything else of the materials is dropped.
    let explicit_material = first_material.flatten().is_some() || other_materials;
    if options.textures && other_materials {
        report.ignore("materials other than the first primitive's");
    } else if !options.textures && explicit_material {
        report.ignore("materials (read by load_scene)");
    }
    Ok(mesh)
}

/// The joint matrices posing `primitive` of `instance`, if it is skinned (its node has a skin whose
/// joints are in the scene, and it has JOINTS_0 and WEIGHTS_0).
fn skin_of<'i>(instance: &'i Instance, primitive: &gltf::Primitive) -> Option<&'i [Mat4]> {
    let weighted =
        primitive.get(&Semantic::Joints(0)).is_some() && primitive.get(&Semantic::Weights(0)).is_some();
    instance.joint_matrices.as_deref().filter(|_| weighted)
}

/// The matrix placing `primitive` of `instance` in world space: its node's, or for a skinned one the
/// identity (its joints place it).
fn placing(instance: &Instance, primitive: &gltf::Primitive) -> Mat4 {
    if skin_of(instance, primitive).is_some() { Mat4::IDENTITY } else { instance.world }
}

/// Appends a primitive's vertex attributes, transformed to world space (posed by its joints if it is
/// skinned); returns its first vertex.
fn append_vertices(
    primitive: &gltf::Primitive,
    instance: &Instance,
    buffers: &[Cow<[u8]>],
    shared: &Shared,
    mesh: &mut Mesh,
    report: &mut LoadReport,
) -> Result<usize, String> {
    let skin = skin_of(instance, primitive);
    let world = placing(instance, primitive);
    if skin.is_some() {
        report.ignore("skins (the pose drawn with no animation playing is kept)");
    }
    for (semantic, _) in primitive.attributes() {
        let kept = match semantic {
            Semantic::Positions => true,
            Semantic::Normals => shared.normals,
            Semantic::TexCoords(0) => shared.uvs,
            Semantic::Tangents => shared.tangents,
            Semantic::Joints(0) | Semantic::Weights(0) => skin.is_some(),
            _ => false,
        };
        if !kept {
            report.ignore(format!("attribute {}", semantic.to_string()));
        }
    }
    if primitive.morph_targets().len() > 0 {
        report.ignore("morph targets (the base shape is read)");
    }

    let base = mesh.positions.len();
    let positions = primitive.get(&Semantic::Positions).ok_or("no POSITION")?;
    let count = positions.count();
    if base + count > u32::MAX as usize {
        return Err("more than 2^32 vertices".to_string());
    }
    // Every attribute has one value per position; checked before reading so nothing is half-appended.
    let accessor = |semantic: Semantic| -> Result<gltf::Accessor, String> {
        let a = primitive.get(&semantic).ok_or(format!("{semantic:?} missing"))?;
        match a.count() {
            n if n == count => Ok(a),
            n => Err(format!("{} has {n} values for {count} positions", semantic.to_string())),
        }
    };

    // Values are read straight into the mesh's vectors, transformed on the way: no temporary copies.
    let identity = world == Mat4::IDENTITY;
    let linear = Mat3::from_mat4(world);
    let mirrored = linear.determinant() < 0.0;
    read_floats_into::<3, _>(&positions, buffers, &mut mesh.positions, |p| {
        let p = Vec3::from(p);
        if identity { p } else { world.transform_point3(p) }
    })?;
    if let Some(normals) = &mut mesh.normals {
        // Normals transform by the inverse transpose, so they stay perpendicular under non-uniform scale.
        let normal_matrix = linear.inverse().transpose();
        read_floats_into::<3, _>(&accessor(Semantic::Normals)?, buffers, normals, |n| {
            let n = Vec3::from(n);
            if identity { n } else { (normal_matrix * n).normalize_or_zero() }
        })?;
    }
    if let Some(uvs) = &mut mesh.uvs {
        read_floats_into::<2, _>(&accessor(Semantic::TexCoords(0))?, buffers, uvs, Vec2::from)?;
    }
    if let Some(tangents) = &mut mesh.tangents {
        // A mirroring transform flips cross(N, T), so the handedness flips to keep the same bitangent.
        let sign = if mirrored { -1.0 } else { 1.0 };
        read_floats_into::<4, _>(&accessor(Semantic::Tangents)?, buffers, tangents, |t| {
            let t = Vec4::from(t);
            if identity { t } else { (linear * t.truncate()).normalize_or_zero().extend(t.w * sign) }
        })?;
    }
    if let Some(matrices) = skin {
        let joints = read_joints(&accessor(Semantic::Joints(0))?, buffers)?;
        let mut weights = Vec::with_capacity(count);
        read_floats_into::<4, _>(&accessor(Semantic::Weights(0))?, buffers, &mut weights, Vec4::from)?;
        lodbake_scene::skin_vertices(
            &mut mesh.positions[base..],
            mesh.normals.as_mut().map(|n| &mut n[base..]),
            mesh.tangents.as_mut().map(|t| &mut t[base..]),
            matrices,
            &joints,
            &weights,
        );
    }

    Ok(base)
}

/// Appends a primitive's triangles over its vertices, which start at `base`.
fn append_triangles(
    primitive: &gltf::Primitive,
    world: Mat4,
    base: usize,
    buffers: &[Cow<[u8]>],
    mesh: &mut Mesh,
    report: &mut LoadReport,
) -> Result<(), String> {
    let count = primitive.get(&Semantic::Positions).map_or(0, |a| a.count());
    let mirrored = Mat3::from_mat4(world).determinant() < 0.0;
    let first_corner = mesh.indices.len();
    match (primitive.indices(), primitive.mode()) {
        (Some(indices), Mode::Triangles) => {
            read_indices_into(&indices, buffers, count, base as u32, &mut mesh.indices)?;
            // A list's leftover indices (not a multiple of 3) form no triangle.
            let whole = first_corner + (mesh.indices.len() - first_corner) / 3 * 3;
            if whole != mesh.indices.len() {
                report.ignore("trailing indices of a triangle list that is not a multiple of 3");
                mesh.indices.truncate(whole);
            }
        }
        (None, Mode::Triangles) => mesh.indices.extend(base as u32..(base + count / 3 * 3) as u32),
        (indices, mode) => {
            let mut local = Vec::new();
            match indices {
                Some(indices) => read_indices_into(&indices, buffers, count, 0, &mut local)?,
                None => local.extend(0..count as u32),
            }
            report.strips_and_fans_converted += 1;
            mesh.indices.extend(strip_or_fan_triangles(&local, mode).into_iter().map(|i| i + base as u32));
        }
    }
    if mirrored {
        // A mirroring transform turns counter-clockwise into clockwise: swap two corners to restore it.
        for t in mesh.indices[first_corner..].chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    Ok(())
}

/// The material of the first triangle primitive, the one [`merge_primitives`] reports as kept.
fn first_material<'a>(instances: &[Instance<'a>]) -> Option<gltf::Material<'a>> {
    instances
        .iter()
        .flat_map(|i| i.mesh.primitives())
        .find(|p| is_triangles(p.mode()) && p.get(&Semantic::Positions).is_some())
        .map(|p| p.material())
}

/// Decodes the normal map and the height map that `extras.height_texture.index` names.
fn read_maps(
    path: &Path,
    document: &gltf::Document,
    material: &gltf::Material,
    buffers: &[Cow<[u8]>],
    limits: &LoadLimits,
    asset: &mut Asset,
) -> Result<(), String> {
    if let Some(normal) = material.normal_texture() {
        if normal.tex_coord() != 0 {
            asset.report.ignore("normalTexture uses a texCoord other than 0");
        }
        let map = decode_texture(path, &normal.texture(), buffers, limits)
            .map_err(|e| format!("normalTexture: {e}"))?;
        asset.normal_map = Some(map);
    }
    if let Some(index) = asset.extras.pointer("/height_texture/index") {
        let texture = index
            .as_u64()
            .and_then(|i| document.textures().nth(i as usize))
            .ok_or(format!("material extras height_texture.index {index} names no texture"))?;
        asset.height_map = Some(
            decode_texture(path, &texture, buffers, limits).map_err(|e| format!("height texture: {e}"))?,
        );
    }
    Ok(())
}

fn decode_texture(
    path: &Path,
    texture: &gltf::Texture,
    buffers: &[Cow<[u8]>],
    limits: &LoadLimits,
) -> Result<DynamicImage, String> {
    let image = texture.source();
    let (bytes, mime) = image_bytes(path, &image, buffers)?;
    decode_image(&bytes, &mime, limits).map_err(|e| format!("image {}: {e}", image.index()))
}

#[cfg(test)]
mod tests {
    use crate::test_util::temp_dir;
    use crate::{GltfOptions, load, load_asset_with};
    use glam::Vec3;
    use serde_json::json;

    /// A .gltf with one buffer in a data: URI: three positions, three normals (+Z), three tangents
    /// (+X, w = 1), indices 0 1 2 1, and the given nodes, scenes and primitives.
    fn write_gltf(
        dir: &std::path::Path,
        name: &str,
        nodes: serde_json::Value,
        primitives: serde_json::Value,
    ) -> std::path::PathBuf {
        let mut bin: Vec<u8> = Vec::new();
        for v in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
            v.iter().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
        }
        for _ in 0..3 {
            [0f32, 0., 1.].iter().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
        }
        for _ in 0..3 {
            [1f32, 0., 0., 1.].iter().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
        }
        for i in [0u16, 1, 2, 1] {
            bin.extend_from_slice(&i.to_le_bytes());
        }
        let gltf = json!({
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": [0]}],
            "nodes": nodes,
            "meshes": [{"primitives": primitives}],
            "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::encode(&bin))}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 120}, {"buffer": 0, "byteOffset": 120, "byteLength": 8}],
            "accessors": [
                {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
                {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3, "type": "VEC3"},
                {"bufferView": 0, "byteOffset": 72, "componentType": 5126, "count": 3, "type": "VEC4"},
                {"bufferView": 1, "componentType": 5123, "count": 4, "type": "SCALAR"},
                {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
            ]
        });
        let path = dir.join(name);
        std::fs::write(&path, serde_json::to_vec(&gltf).unwrap()).unwrap();
        path
    }

    fn triangle_primitive() -> serde_json::Value {
        json!({"attributes": {"POSITION": 0, "NORMAL": 1, "TANGENT": 2}, "indices": 4})
    }

    #[test]
    fn node_transforms_apply_to_positions_normals_tangents_and_winding() {
        let dir = temp_dir("gltf-transforms");
        // Parent translates by (10, 0, 0); child mirrors z and stretches x by 2.
        let nodes = json!([
            {"translation": [10, 0, 0], "children": [1]},
            {"scale": [2, 1, -1], "mesh": 0}
        ]);
        let path = write_gltf(&dir, "t.gltf", nodes, json!([triangle_primitive()]));
        let m = load(&path).unwrap().mesh;
        assert_eq!(
            m.positions,
            vec![Vec3::new(10.0, 0.0, 0.0), Vec3::new(12.0, 0.0, 0.0), Vec3::new(10.0, 1.0, 0.0)]
        );
        // The inverse transpose of diag(2, 1, -1) maps +Z to -Z.
        assert_eq!(m.normals.as_ref().unwrap()[0], Vec3::NEG_Z);
        // Mirrored: two corners swapped, so the triangle still faces along its (flipped) normal.
        assert_eq!(m.indices, vec![0, 2, 1]);
        let [a, b, c] = m.triangle_positions(0);
        assert!((b - a).cross(c - a).dot(m.normals.as_ref().unwrap()[0]) > 0.0);
        let t = m.tangents.as_ref().unwrap()[0];
        assert_eq!((t.truncate(), t.w), (Vec3::X, -1.0));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn strips_are_converted_and_lines_are_reported_not_merged() {
        let dir = temp_dir("gltf-modes");
        let strip = json!({"attributes": {"POSITION": 0}, "indices": 3, "mode": 5});
        let lines = json!({"attributes": {"POSITION": 0}, "indices": 3, "mode": 1});
        let path =
            write_gltf(&dir, "s.gltf", json!([{"mesh": 0}]), json!([strip, lines, triangle_primitive()]));
        let loaded = load(&path).unwrap();
        // Strip 0 1 2 1: triangles (v0 v1 v2) and (v1 v3 v2) = (1 1 2) (glTF order for odd i keeps the
        // winding); then the list, offset by the strip's 3 vertices.
        assert_eq!(loaded.mesh.indices, vec![0, 1, 2, 1, 1, 2, 3, 4, 5]);
        assert_eq!(loaded.report.strips_and_fans_converted, 1);
        assert_eq!(loaded.report.skipped_primitives.len(), 1);
        assert_eq!(loaded.report.skipped_primitives[0].primitive, 1);
        // NORMAL is not on every primitive: dropped from the merged mesh, and said so.
        assert!(loaded.mesh.normals.is_none());
        assert!(loaded.report.ignored.iter().any(|i| i.contains("NORMAL")), "{:?}", loaded.report.ignored);
        assert_eq!(loaded.report.validation.degenerate_triangles, 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn primitives_over_the_same_vertices_share_them() {
        let dir = temp_dir("gltf-shared");
        let primitives = json!([triangle_primitive(), triangle_primitive()]);
        let path = write_gltf(&dir, "p.gltf", json!([{"mesh": 0}]), primitives);
        let loaded = load(&path).unwrap();
        assert_eq!(loaded.mesh.vertex_count(), 3);
        assert_eq!(loaded.mesh.indices, vec![0, 1, 2, 0, 1, 2]);
        assert_eq!(loaded.report.primitives_merged, 2);
        assert_eq!(loaded.report.validation.duplicate_triangles, 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn external_buffer_files_are_read_next_to_the_gltf() {
        let dir = temp_dir("gltf-external");
        let path = write_gltf(&dir, "e.gltf", json!([{"mesh": 0}]), json!([triangle_primitive()]));
        let mut gltf: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let uri = gltf["buffers"][0]["uri"].as_str().unwrap().to_string();
        let bin = base64::decode(uri.split_once(";base64,").unwrap().1).unwrap();
        std::fs::write(dir.join("my buffer.bin"), &bin).unwrap();
        gltf["buffers"][0]["uri"] = json!("my%20buffer.bin");
        std::fs::write(&path, serde_json::to_vec(&gltf).unwrap()).unwrap();
        assert_eq!(load(&path).unwrap().mesh.triangle_count(), 1);
        std::fs::write(dir.join("my buffer.bin"), &bin[..100]).unwrap();
        let e = load(&path).unwrap_err().to_string();
        assert!(e.ends_with("buffer 0 declares 128 bytes but has 100 (truncated file?)"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Fuzz regression: gltf-json's own validation panicked on this.
    #[test]
    fn position_naming_a_missing_accessor_is_an_error_not_a_panic() {
        let text =
            r#"{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]}"#;
        let path = std::path::Path::new("no-accessor.gltf");
        let e = crate::load_from_bytes(text.as_bytes(), crate::Format::Gltf, path, &Default::default())
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "no-accessor.gltf: mesh 0 primitive 0: POSITION names accessor 0, the file has 0 accessors"
        );
    }

    #[test]
    fn cyclic_node_graph_is_an_error() {
        let dir = temp_dir("gltf-cycle");
        let nodes = json!([{"children": [1]}, {"children": [0], "mesh": 0}]);
        let path = write_gltf(&dir, "c.gltf", nodes, json!([triangle_primitive()]));
        let e = load(&path).unwrap_err().to_string();
        assert!(e.contains("node 0 is reached twice"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn lying_accessor_and_out_of_range_index_are_errors() {
        let dir = temp_dir("gltf-lies");
        let path = write_gltf(&dir, "l.gltf", json!([{"mesh": 0}]), json!([triangle_primitive()]));
        let mut gltf: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        gltf["accessors"][0]["count"] = json!(1000);
        std::fs::write(&path, serde_json::to_vec(&gltf).unwrap()).unwrap();
        let e = load(&path).unwrap_err().to_string();
        assert!(
            e.contains("accessor 0 (1000 elements of 12 bytes, stride 12) runs past buffer view 0"),
            "{e}"
        );
        gltf["accessors"][0]["count"] = json!(2);
        gltf["accessors"][1]["count"] = json!(2);
        gltf["accessors"][2]["count"] = json!(2);
        std::fs::write(&path, serde_json::to_vec(&gltf).unwrap()).unwrap();
        let e = load(&path).unwrap_err().to_string();
        assert!(e.contains("mesh 0 primitive 0: index 2 at corner 2 is out of range (2 vertices)"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn scene_option_picks_a_scene() {
        let dir = temp_dir("gltf-scenes");
        let path = write_gltf(&dir, "s.gltf", json!([{"mesh": 0}]), json!([triangle_primitive()]));
        let e = load_asset_with(&path, &GltfOptions { scene: Some(3), textures: false }).unwrap_err();
        assert!(e.to_string().ends_with("scene 3 requested, the file has 1"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
