//! A [`Scene`] written as glTF 2.0: one `.glb` (images in the BIN chunk) or a `.gltf` with a `.bin`
//! buffer and one file per image beside it. Every list keeps its order and length, so indices (and
//! the counts a test compares) survive; images are written as their original encoded bytes.
//!
//! Written so that the Khronos validator reports no error: POSITION (base and morph target) and
//! animation input accessors carry min/max computed from the data, every buffer view is 4-byte
//! aligned and tightly packed, vertex data has ARRAY_BUFFER targets and indices ELEMENT_ARRAY_BUFFER,
//! normals and tangents are made unit length where they are not (reported), TANGENT is dropped from
//! a primitive without NORMAL (reported), KHR_texture_transform and MSFT_lod are declared in
//! `extensionsUsed` when used.

use crate::glb_write::{
    ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, FLOAT, Layout, pod_bytes, unit_normals, unit_tangents,
};
use crate::{FileError, SaveReport, glb_container, write_atomically, write_file_atomically};
use glam::{Quat, Vec3, Vec4};
use lodbake_scene::*;
use serde_json::{Map, Value, json};
use std::borrow::Cow;
use std::io::Write;
use std::path::{Path, PathBuf};

const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

/// Writes `scene` to `path` as GLB (`binary`) or as `.gltf` + `.bin` + image files.
pub(crate) fn save(path: &Path, scene: &Scene, binary: bool) -> Result<SaveReport, FileError> {
    let err = |problem: String| FileError::new(path, problem);
    scene.validate().map_err(|e| err(format!("refusing to write an invalid scene: {e}")))?;
    for (m, mesh) in scene.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            primitive
                .mesh
                .check_structure()
                .map_err(|e| err(format!("refusing to write meshes[{m}].primitives[{p}]: {e}")))?;
        }
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene").to_string();
    let prepared: Vec<Vec<Prepared>> =
        scene.meshes.iter().map(|m| m.primitives.iter().map(Prepared::of).collect()).collect();
    let mut writer = Writer { bin: Layout::new(), report: SaveReport::default(), extensions: Vec::new() };
    let mut root = writer.document(scene, &prepared);

    let image_files = if binary { Vec::new() } else { image_file_names(scene, &stem) };
    let images: Vec<Value> = scene
        .images
        .iter()
        .enumerate()
        .map(|(i, image)| {
            let mut json = match binary {
                true => json!({ "bufferView": writer.bin.view(Cow::Borrowed(&image.encoded), None), "mimeType": image.mime }),
                false => json!({ "uri": urlencoding::encode(&image_files[i]) }),
            };
            if let Some(name) = &image.name {
                json["name"] = json!(name);
            }
            json
        })
        .collect();
    put(&mut root, "images", images);
    let bin_name = format!("{stem}.bin");
    if writer.bin.offset > 0 {
        let mut buffer = json!({ "byteLength": writer.bin.offset });
        if !binary {
            buffer["uri"] = json!(urlencoding::encode(&bin_name));
        }
        root["buffers"] = json!([buffer]);
        root["bufferViews"] = json!(std::mem::take(&mut writer.bin.views));
    }
    put(&mut root, "accessors", std::mem::take(&mut writer.bin.accessors));
    if !writer.extensions.is_empty() {
        root["extensionsUsed"] = json!(writer.extensions);
    }

    let mut report = writer.report;
    if binary {
        let json_text = serde_json::to_vec(&root).map_err(|e| err(e.to_string()))?;
        write_atomically(path, |w| glb_container::write(w, &json_text, &writer.bin.slices()))?;
        report.bytes_written = file_size(path)?;
    } else {
        let folder = path.parent().unwrap_or(Path::new("."));
        let mut files: Vec<PathBuf> = Vec::new();
        if writer.bin.offset > 0 {
            let bin_path = folder.join(&bin_name);
            write_atomically(&bin_path, |w| {
                for section in &writer.bin.sections {
                    w.write_all(section)?;
                    w.write_all(&[0u8; 3][..section.len().next_multiple_of(4) - section.len()])?;
                }
                Ok(())
            })?;
            files.push(bin_path);
        }
        for (image, name) in scene.images.iter().zip(&image_files) {
            let image_path = folder.join(name);
            write_file_atomically(&image_path, &image.encoded)?;
            files.push(image_path);
        }
        let json_text = serde_json::to_vec_pretty(&root).map_err(|e| err(e.to_string()))?;
        write_file_atomically(path, &json_text)?;
        files.push(path.to_path_buf());
        report.bytes_written = files.iter().map(|f| file_size(f)).sum::<Result<u64, _>>()?;
    }
    Ok(report)
}

fn file_size(path: &Path) -> Result<u64, FileError> {
    Ok(std::fs::metadata(path).map_err(|e| FileError::new(path, e))?.len())
}

/// Sets `root[key]` to `list` unless it is empty (glTF forbids empty arrays).
fn put(root: &mut Value, key: &str, list: Vec<Value>) {
    if !list.is_empty() {
        root[key] = Value::Array(list);
    }
}

/// The file name of every image of a `.gltf` output: the input's name when it is a plain file name
/// (no folder, no `..`) not used by another image, else `{stem}_image{i}.{png|jpg}`.
fn image_file_names(scene: &Scene, stem: &str) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for (i, image) in scene.images.iter().enumerate() {
        let original = image
            .uri
            .as_deref()
            .and_then(|u| urlencoding::decode(u).ok())
            .map(|u| u.into_owned())
            .filter(|u| !u.is_empty() && !u.contains(['/', '\\', ':']) && !u.starts_with('.'))
            .filter(|u| !names.contains(u) && u != &format!("{stem}.bin"));
        let extension = match image.mime.as_str() {
            "image/png" => "png",
            "image/jpeg" => "jpg",
            _ => "bin",
        };
        names.push(original.unwrap_or_else(|| format!("{stem}_image{i}.{extension}")));
    }
    names
}

/// The vertex data of a primitive that has to be converted before writing (owned), so that the
/// layout can borrow it.
struct Prepared {
    normals: Option<(Vec<Vec3>, usize)>,
    tangents: Option<(Vec<Vec4>, usize)>,
    /// WEIGHTS_0 made to sum to 1 where they do not (with how many changed).
    weights: Option<(Vec<Vec4>, usize)>,
    /// Indices as u16 when every vertex index fits (half the bytes).
    short_indices: Option<Vec<u16>>,
}

/// How far a sum of skin weights may be from 1 before the writer rescales it (the validator's error
/// ACCESSOR_WEIGHTS_NON_NORMALIZED; Monster.gltf itself has four such vertices).
const WEIGHT_SUM_TOLERANCE: f32 = 5e-4;

/// Weights rescaled to sum to 1 where their sum is off (all-zero ones become (1, 0, 0, 0)), with how
/// many changed; `None` when all are fine, so that good data is written bit for bit.
fn normalized_weights(weights: &[Vec4]) -> Option<(Vec<Vec4>, usize)> {
    let bad = |w: &Vec4| (w.element_sum() - 1.0).abs() > WEIGHT_SUM_TOLERANCE;
    let count = weights.iter().filter(|w| bad(w)).count();
    let fix = |w: &Vec4| if w.element_sum() > 0.0 { *w / w.element_sum() } else { Vec4::X };
    (count > 0).then(|| (weights.iter().map(|w| if bad(w) { fix(w) } else { *w }).collect(), count))
}

impl Prepared {
    fn of(primitive: &Primitive) -> Prepared {
        let mesh = &primitive.mesh;
        Prepared {
            normals: mesh.normals.as_deref().and_then(unit_normals),
            tangents: mesh.tangents.as_deref().and_then(|t| unit_tangents(t, mesh.normals.as_deref())),
            weights: primitive.weights.as_deref().and_then(normalized_weights),
            short_indices: (mesh.vertex_count() <= u16::MAX as usize)
                .then(|| mesh.indices.iter().map(|&i| i as u16).collect()),
        }
    }
}

struct Writer<'a> {
    bin: Layout<'a>,
    report: SaveReport,
    extensions: Vec<&'static str>,
}

/// Per-component min and max of `values` of `N` floats, as JSON arrays.
fn bounds<const N: usize>(values: impl Iterator<Item = [f32; N]>) -> (Value, Value) {
    let mut min = [f32::INFINITY; N];
    let mut max = [f32::NEG_INFINITY; N];
    for v in values {
        for c in 0..N {
            min[c] = min[c].min(v[c]);
            max[c] = max[c].max(v[c]);
        }
    }
    (json!(min.as_slice()), json!(max.as_slice()))
}

/// `value` unless it is `Null`.
fn with_extras(mut object: Value, extras: &Value) -> Value {
    if !extras.is_null() {
        object["extras"] = extras.clone();
    }
    object
}

/// Sets `object[key]` to `name` when there is one.
fn named(mut object: Value, name: &Option<String>) -> Value {
    if let Some(name) = name {
        object["name"] = json!(name);
    }
    object
}

impl<'a> Writer<'a> {
    fn use_extension(&mut self, name: &'static str) {
        if !self.extensions.contains(&name) {
            self.extensions.push(name);
        }
    }

    /// Every list of the glTF JSON but images, buffers, views and accessors (which depend on the
    /// container), laying the data out in `self.bin`.
    fn document(&mut self, scene: &'a Scene, prepared: &'a [Vec<Prepared>]) -> Value {
        let mut root = json!({ "asset": { "version": "2.0", "generator": "lodbake" } });
        if !scene.extras.is_null() {
            root["extras"] = scene.extras.clone();
        }
        let meshes: Vec<Value> = scene
            .meshes
            .iter()
            .zip(prepared)
            .enumerate()
            .map(|(m, (mesh, prep))| self.mesh(m, mesh, prep))
            .collect();
        let nodes: Vec<Value> = scene.nodes.iter().map(|n| self.node(n)).collect();
        let skins: Vec<Value> = scene.skins.iter().map(|s| self.skin(s)).collect();
        let animations: Vec<Value> = scene.animations.iter().map(|a| self.animation(a)).collect();
        let materials: Vec<Value> = scene.materials.iter().map(|m| self.material(m)).collect();
        let mut samplers: Vec<Sampler> = Vec::new();
        let textures: Vec<Value> = scene
            .textures
            .iter()
            .map(|t| {
                let s = samplers.iter().position(|s| *s == t.sampler).unwrap_or_else(|| {
                    samplers.push(t.sampler);
                    samplers.len() - 1
                });
                with_extras(named(json!({ "source": t.image, "sampler": s }), &t.name), &t.extras)
            })
            .collect();
        let cameras: Vec<Value> = scene.cameras.iter().map(camera).collect();
        let scenes: Vec<Value> = scene
            .scenes
            .iter()
            .map(|s| with_extras(named(json!({ "nodes": s.nodes }), &s.name), &s.extras))
            .map(|mut s| {
                if s["nodes"].as_array().is_some_and(Vec::is_empty) {
                    s.as_object_mut().expect("an object").remove("nodes");
                }
                s
            })
            .collect();
        if let Some(s) = scene.default_scene {
            root["scene"] = json!(s);
        }
        put(&mut root, "scenes", scenes);
        put(&mut root, "nodes", nodes);
        put(&mut root, "meshes", meshes);
        put(&mut root, "materials", materials);
        put(&mut root, "textures", textures);
        put(&mut root, "samplers", samplers.iter().map(sampler).collect());
        put(&mut root, "skins", skins);
        put(&mut root, "animations", animations);
        put(&mut root, "cameras", cameras);
        root
    }

    fn mesh(&mut self, m: usize, mesh: &'a SceneMesh, prepared: &'a [Prepared]) -> Value {
        let primitives: Vec<Value> = mesh
            .primitives
            .iter()
            .zip(prepared)
            .enumerate()
            .map(|(p, (primitive, prep))| {
                self.primitive(&format!("meshes[{m}].primitives[{p}]"), primitive, prep)
            })
            .collect();
        let mut json = with_extras(named(json!({ "primitives": primitives }), &mesh.name), &mesh.extras);
        if !mesh.weights.is_empty() {
            json["weights"] = json!(mesh.weights);
        }
        json
    }

    fn primitive(&mut self, at: &str, primitive: &'a Primitive, prep: &'a Prepared) -> Value {
        let mesh = &primitive.mesh;
        let n = mesh.vertex_count();
        let bin = &mut self.bin;
        let position = bin.float_accessor(pod_bytes(&mesh.positions), n, "VEC3");
        let (min, max) = bounds(mesh.positions.iter().map(|p| p.to_array()));
        bin.accessors[position]["min"] = min;
        bin.accessors[position]["max"] = max;
        let mut attributes = json!({ "POSITION": position });
        let normals = prep.normals.as_ref().map(|n| &n.0).or(mesh.normals.as_ref());
        if let Some(normals) = normals {
            attributes["NORMAL"] = json!(bin.float_accessor(pod_bytes(normals), n, "VEC3"));
        }
        if let Some(uvs) = &mesh.uvs {
            attributes["TEXCOORD_0"] = json!(bin.float_accessor(pod_bytes(uvs), n, "VEC2"));
        }
        match (prep.tangents.as_ref().map(|t| &t.0).or(mesh.tangents.as_ref()), normals) {
            (Some(tangents), Some(_)) => {
                attributes["TANGENT"] = json!(bin.float_accessor(pod_bytes(tangents), n, "VEC4"));
            }
            (Some(_), None) => {
                self.report.dropped_attributes.push(format!("TANGENT of {at} (it has no NORMAL)"))
            }
            _ => {}
        }
        for (what, count) in
            [("NORMAL", prep.normals.as_ref().map(|n| n.1)), ("TANGENT", prep.tangents.as_ref().map(|t| t.1))]
        {
            if let Some(count) = count {
                self.report
                    .adjusted
                    .push(format!("{count} {what} values of {at} made unit length (glTF requires it)"));
            }
        }
        if let Some((_, count)) = &prep.weights {
            self.report
                .adjusted
                .push(format!("{count} WEIGHTS_0 values of {at} rescaled to sum to 1 (glTF requires it)"));
        }
        let bin = &mut self.bin;
        if let Some(uvs1) = &primitive.uvs1 {
            attributes["TEXCOORD_1"] = json!(bin.float_accessor(pod_bytes(uvs1), n, "VEC2"));
        }
        if let Some(colors) = &primitive.colors {
            attributes["COLOR_0"] = json!(bin.float_accessor(pod_bytes(colors), n, "VEC4"));
        }
        if let Some(joints) = &primitive.joints {
            attributes["JOINTS_0"] =
                json!(bin.accessor(pod_bytes(joints), n, UNSIGNED_SHORT, "VEC4", Some(ARRAY_BUFFER)));
        }
        if let Some(weights) = prep.weights.as_ref().map(|w| &w.0).or(primitive.weights.as_ref()) {
            attributes["WEIGHTS_0"] = json!(bin.float_accessor(pod_bytes(weights), n, "VEC4"));
        }
        let indices = match &prep.short_indices {
            Some(short) => bin.accessor(
                pod_bytes(short),
                short.len(),
                UNSIGNED_SHORT,
                "SCALAR",
                Some(ELEMENT_ARRAY_BUFFER),
            ),
            None => bin.accessor(
                pod_bytes(&mesh.indices),
                mesh.indices.len(),
                UNSIGNED_INT,
                "SCALAR",
                Some(ELEMENT_ARRAY_BUFFER),
            ),
        };
        let mut json = json!({ "attributes": attributes, "indices": indices, "mode": 4 });
        if let Some(material) = primitive.material {
            json["material"] = json!(material);
        }
        let targets: Vec<Value> = primitive
            .targets
            .iter()
            .map(|t| {
                let mut target = json!({});
                if let Some(positions) = &t.positions {
                    let a = bin.float_accessor(pod_bytes(positions), n, "VEC3");
                    let (min, max) = bounds(positions.iter().map(|p| p.to_array()));
                    bin.accessors[a]["min"] = min;
                    bin.accessors[a]["max"] = max;
                    target["POSITION"] = json!(a);
                }
                if let Some(normals) = &t.normals {
                    target["NORMAL"] = json!(bin.float_accessor(pod_bytes(normals), n, "VEC3"));
                }
                if let Some(tangents) = &t.tangents {
                    target["TANGENT"] = json!(bin.float_accessor(pod_bytes(tangents), n, "VEC3"));
                }
                target
            })
            .collect();
        put(&mut json, "targets", targets);
        with_extras(json, &primitive.extras)
    }

    fn node(&mut self, node: &Node) -> Value {
        let mut json = named(json!({}), &node.name);
        if !node.children.is_empty() {
            json["children"] = json!(node.children);
        }
        for (key, value) in [("mesh", node.mesh), ("skin", node.skin), ("camera", node.camera)] {
            if let Some(v) = value {
                json[key] = json!(v);
            }
        }
        match node.transform {
            // Written even when it is the identity, so that the node reads back in the same form.
            Transform::Matrix(m) => json["matrix"] = json!(m.to_cols_array()),
            Transform::Trs { translation, rotation, scale } => {
                if translation != Vec3::ZERO {
                    json["translation"] = json!(translation.to_array());
                }
                if rotation != Quat::IDENTITY {
                    json["rotation"] = json!(rotation.to_array());
                }
                if scale != Vec3::ONE {
                    json["scale"] = json!(scale.to_array());
                }
            }
        }
        if !node.weights.is_empty() {
            json["weights"] = json!(node.weights);
        }
        let mut extras = node.extras.clone();
        if let Some(lod) = &node.lod {
            self.use_extension("MSFT_lod");
            json["extensions"] = json!({ "MSFT_lod": { "ids": lod.ids } });
            if !lod.screen_coverage.is_empty() {
                if !extras.is_object() {
                    extras = Value::Object(Map::new());
                }
                extras["MSFT_screencoverage"] = json!(lod.screen_coverage);
            }
        }
        with_extras(json, &extras)
    }

    fn skin(&mut self, skin: &'a Skin) -> Value {
        let mut json = with_extras(named(json!({ "joints": skin.joints }), &skin.name), &skin.extras);
        if let Some(ibm) = &skin.inverse_bind_matrices {
            json["inverseBindMatrices"] =
                json!(self.bin.accessor(pod_bytes(ibm), ibm.len(), FLOAT, "MAT4", None));
        }
        if let Some(root) = skin.skeleton {
            json["skeleton"] = json!(root);
        }
        json
    }

    fn animation(&mut self, animation: &'a Animation) -> Value {
        let samplers: Vec<Value> = animation
            .samplers
            .iter()
            .enumerate()
            .map(|(s, sampler)| {
                let input =
                    self.bin.accessor(pod_bytes(&sampler.input), sampler.input.len(), FLOAT, "SCALAR", None);
                let (min, max) = bounds(sampler.input.iter().map(|&t| [t]));
                self.bin.accessors[input]["min"] = min;
                self.bin.accessors[input]["max"] = max;
                // The output's element type follows the property its channels drive.
                let path = animation.channels.iter().find(|c| c.sampler == s).map(|c| c.path);
                let (kind, components) = match path {
                    Some(AnimationPath::Translation | AnimationPath::Scale) => ("VEC3", 3),
                    Some(AnimationPath::Rotation) => ("VEC4", 4),
                    Some(AnimationPath::Weights) | None => ("SCALAR", 1),
                };
                let output = self.bin.accessor(
                    pod_bytes(&sampler.output),
                    sampler.output.len() / components,
                    FLOAT,
                    kind,
                    None,
                );
                let interpolation = match sampler.interpolation {
                    Interpolation::Linear => "LINEAR",
                    Interpolation::Step => "STEP",
                    Interpolation::CubicSpline => "CUBICSPLINE",
                };
                json!({ "input": input, "output": output, "interpolation": interpolation })
            })
            .collect();
        let channels: Vec<Value> = animation
            .channels
            .iter()
            .map(|c| {
                let mut target = json!({ "path": c.path.name() });
                if let Some(node) = c.node {
                    target["node"] = json!(node);
                }
                json!({ "sampler": c.sampler, "target": target })
            })
            .collect();
        with_extras(
            named(json!({ "channels": channels, "samplers": samplers }), &animation.name),
            &animation.extras,
        )
    }

    fn texture_ref(&mut self, r: &TextureRef) -> Value {
        let mut json = json!({ "index": r.texture });
        if r.tex_coord != 0 {
            json["texCoord"] = json!(r.tex_coord);
        }
        if let Some(t) = &r.transform {
            self.use_extension("KHR_texture_transform");
            let mut transform =
                json!({ "offset": t.offset.to_array(), "rotation": t.rotation, "scale": t.scale.to_array() });
            if let Some(tex_coord) = t.tex_coord {
                transform["texCoord"] = json!(tex_coord);
            }
            json["extensions"] = json!({ "KHR_texture_transform": transform });
        }
        json
    }

    fn material(&mut self, m: &Material) -> Value {
        let mut pbr = json!({
            "baseColorFactor": m.base_color_factor.to_array(),
            "metallicFactor": m.metallic_factor,
            "roughnessFactor": m.roughness_factor,
        });
        if let Some(t) = &m.base_color_texture {
            pbr["baseColorTexture"] = self.texture_ref(t);
        }
        if let Some(t) = &m.metallic_roughness_texture {
            pbr["metallicRoughnessTexture"] = self.texture_ref(t);
        }
        let mut json = named(json!({ "pbrMetallicRoughness": pbr }), &m.name);
        if let Some(t) = &m.normal_texture {
            json["normalTexture"] = self.texture_ref(t);
            if m.normal_scale != 1.0 {
                json["normalTexture"]["scale"] = json!(m.normal_scale);
            }
        }
        if let Some(t) = &m.occlusion_texture {
            json["occlusionTexture"] = self.texture_ref(t);
            if m.occlusion_strength != 1.0 {
                json["occlusionTexture"]["strength"] = json!(m.occlusion_strength);
            }
        }
        if let Some(t) = &m.emissive_texture {
            json["emissiveTexture"] = self.texture_ref(t);
        }
        if m.emissive_factor != Vec3::ZERO {
            json["emissiveFactor"] = json!(m.emissive_factor.to_array());
        }
        match m.alpha_mode {
            AlphaMode::Opaque => {}
            AlphaMode::Mask => {
                json["alphaMode"] = json!("MASK");
                json["alphaCutoff"] = json!(m.alpha_cutoff);
            }
            AlphaMode::Blend => json["alphaMode"] = json!("BLEND"),
        }
        if m.double_sided {
            json["doubleSided"] = json!(true);
        }
        with_extras(json, &m.extras)
    }
}

fn sampler(s: &Sampler) -> Value {
    let mut json = json!({});
    if let Some(f) = s.mag_filter {
        json["magFilter"] = json!(match f {
            MagFilter::Nearest => 9728,
            MagFilter::Linear => 9729,
        });
    }
    if let Some(f) = s.min_filter {
        json["minFilter"] = json!(match f {
            MinFilter::Nearest => 9728,
            MinFilter::Linear => 9729,
            MinFilter::NearestMipmapNearest => 9984,
            MinFilter::LinearMipmapNearest => 9985,
            MinFilter::NearestMipmapLinear => 9986,
            MinFilter::LinearMipmapLinear => 9987,
        });
    }
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => 10497,
        Wrap::MirroredRepeat => 33648,
        Wrap::ClampToEdge => 33071,
    };
    for (key, w) in [("wrapS", s.wrap_s), ("wrapT", s.wrap_t)] {
        if w != Wrap::Repeat {
            json[key] = json!(wrap(w));
        }
    }
    json
}

fn camera(c: &Camera) -> Value {
    let json = match c.projection {
        Projection::Perspective { aspect_ratio, yfov, znear, zfar } => {
            let mut p = json!({ "yfov": yfov, "znear": znear });
            if let Some(a) = aspect_ratio {
                p["aspectRatio"] = json!(a);
            }
            if let Some(f) = zfar {
                p["zfar"] = json!(f);
            }
            json!({ "type": "perspective", "perspective": p })
        }
        Projection::Orthographic { xmag, ymag, znear, zfar } => {
            json!({ "type": "orthographic", "orthographic": { "xmag": xmag, "ymag": ymag, "znear": znear, "zfar": zfar } })
        }
    };
    with_extras(named(json, &c.name), &c.extras)
}
