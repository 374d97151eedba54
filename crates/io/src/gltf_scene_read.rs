//! glTF 2.0 (`.glb`, `.gltf`) into a [`Scene`]: every scene, node, mesh and primitive, material,
//! texture, image, skin, animation and camera, in the file's order and with the file's indices, so a
//! writer gives the same lists back.
//!
//! The `gltf` crate parses the JSON and checks every index; the raw JSON is kept beside it for what
//! that crate only exposes behind features (extensions, `extras`). Accessor data goes through
//! [`crate::gltf_accessor`] (ranges checked, sparse accessors applied). Extensions lodbake carries
//! (KHR_texture_transform, MSFT_lod, KHR_mesh_quantization's integer attributes) are read; any other,
//! and any attribute without a place in the scene model, is a line in [`Scene::dropped`].

use crate::glb_container::{self, GlbChunks};
use crate::gltf_accessor::{
    check_position_accessors, declared_triangles, decode_image, image_bytes, read_floats_into,
    read_indices_into, read_joints, resolve_buffers, strip_or_fan_triangles,
};
use crate::{FileError, LoadLimits, read_gltf_input};
use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use gltf::mesh::{Mode, Semantic};
use lodbake_mesh::Mesh;
use lodbake_scene::*;
use serde_json::Value;
use std::borrow::Cow;
use std::path::Path;

/// What [`crate::load_scene_with`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneOptions {
    /// Decode every image's pixels ([`Image::pixels`]); off, images keep only their encoded bytes
    /// (enough to write them back), and only their headers are read (size checked against the limits).
    pub decode_images: bool,
    pub limits: LoadLimits,
}

impl Default for SceneOptions {
    fn default() -> SceneOptions {
        SceneOptions { decode_images: true, limits: LoadLimits::default() }
    }
}

/// Extensions whose content the scene model carries (or, for quantization, decodes).
const CARRIED_EXTENSIONS: [&str; 3] = ["KHR_texture_transform", "MSFT_lod", "KHR_mesh_quantization"];

/// Reads the scene of the `.glb` or `.gltf` file at `path`.
pub(crate) fn load(path: &Path, options: &SceneOptions) -> Result<Scene, FileError> {
    let bytes = read_gltf_input(path, &options.limits)?;
    parse(path, &bytes, options)
}

/// Reads a scene from the bytes of a `.glb` or `.gltf` file; `path` names it in errors and is where
/// relative URIs are looked up.
pub(crate) fn parse(path: &Path, bytes: &[u8], options: &SceneOptions) -> Result<Scene, FileError> {
    let err = |problem: String| FileError::new(path, problem);
    let GlbChunks { json, bin } = glb_container::json_and_bin(path, bytes).map_err(err)?;
    let raw: Value = serde_json::from_slice(json).map_err(|e| err(format!("invalid glTF JSON: {e}")))?;
    let mut root = gltf::json::Root::from_slice(json).map_err(|e| err(format!("invalid glTF JSON: {e}")))?;
    check_position_accessors(&root).map_err(err)?;
    // gltf-json refuses every required extension it was not built with; the ones read here are allowed.
    if let Some(unknown) = root.extensions_required.iter().find(|e| !CARRIED_EXTENSIONS.contains(&e.as_str()))
    {
        return Err(err(format!("the file requires extension {unknown}, which lodbake cannot read")));
    }
    root.extensions_required.clear();
    let document = gltf::Document::from_json(root).map_err(|e| err(validation_line(e)))?;
    let buffers = resolve_buffers(path, &document, bin).map_err(err)?;
    let mut reader =
        Reader { path, document: &document, raw: &raw, buffers: &buffers, options, scene: Scene::default() };
    reader.read().map_err(err)?;
    let scene = reader.scene;
    scene.validate().map_err(|e| err(e.to_string()))?;
    Ok(scene)
}

/// The first of gltf-json's validation errors as one line, with how many others there are.
fn validation_line(error: gltf::Error) -> String {
    match error {
        gltf::Error::Validation(errors) if !errors.is_empty() => {
            let (path, problem) = &errors[0];
            let more = match errors.len() {
                1 => String::new(),
                n => format!(" (and {} more)", n - 1),
            };
            format!("invalid glTF: {path}: {problem}{more}")
        }
        other => other.to_string(),
    }
}

struct Reader<'a> {
    path: &'a Path,
    document: &'a gltf::Document,
    raw: &'a Value,
    buffers: &'a [Cow<'a, [u8]>],
    options: &'a SceneOptions,
    scene: Scene,
}

/// The `extras` of `raw[list][index]`, `Null` when absent.
fn extras_of(raw: &Value, list: &str, index: usize) -> Value {
    raw[list][index].get("extras").cloned().unwrap_or(Value::Null)
}

impl Reader<'_> {
    fn read(&mut self) -> Result<(), String> {
        let document = self.document;
        self.scene.extensions_used = document.extensions_used().map(str::to_string).collect();
        self.scene.extras = self.raw.get("extras").cloned().unwrap_or(Value::Null);
        self.report_extensions(self.raw, String::new());
        self.check_limits()?;
        for image in document.images() {
            let image = self.image(&image).map_err(|e| format!("images[{}]: {e}", image.index()))?;
            self.scene.images.push(image);
        }
        self.scene.textures = document.textures().map(|t| self.texture(&t)).collect();
        for material in document.materials() {
            let m = self
                .material(&material)
                .map_err(|e| format!("materials[{}]: {e}", material.index().unwrap_or(0)))?;
            self.scene.materials.push(m);
        }
        for mesh in document.meshes() {
            let m = self.mesh(&mesh)?;
            self.scene.meshes.push(m);
        }
        for node in document.nodes() {
            let n = self.node(&node)?;
            self.scene.nodes.push(n);
        }
        for skin in document.skins() {
            let s = self.skin(&skin).map_err(|e| format!("skins[{}]: {e}", skin.index()))?;
            self.scene.skins.push(s);
        }
        for animation in document.animations() {
            let a =
                self.animation(&animation).map_err(|e| format!("animations[{}]: {e}", animation.index()))?;
            self.scene.animations.push(a);
        }
        self.scene.cameras = document.cameras().map(|c| self.camera(&c)).collect();
        self.scene.scenes = document
            .scenes()
            .map(|s| SceneRoot {
                name: s.name().map(str::to_string),
                nodes: s.nodes().map(|n| n.index()).collect(),
                extras: extras_of(self.raw, "scenes", s.index()),
            })
            .collect();
        self.scene.default_scene = self.raw.get("scene").and_then(Value::as_u64).map(|s| s as usize);
        Ok(())
    }

    /// Every extension object in the file that is not carried, once per name with its first place.
    fn report_extensions(&mut self, value: &Value, at: String) {
        match value {
            Value::Object(map) => {
                for (key, child) in map {
                    if key == "extensions" {
                        for name in child.as_object().into_iter().flat_map(|o| o.keys()) {
                            let known = CARRIED_EXTENSIONS.contains(&name.as_str());
                            let seen = self
                                .scene
                                .dropped
                                .iter()
                                .any(|d| d.starts_with(&format!("extension {name} ")));
                            if !known && !seen {
                                let place = if at.is_empty() { "the asset".to_string() } else { at.clone() };
                                self.scene.report_dropped(format!(
                                    "extension {name} (first on {place}) is not carried"
                                ));
                            }
                        }
                    }
                    if key != "extras" {
                        let place = if at.is_empty() { key.clone() } else { format!("{at}.{key}") };
                        self.report_extensions(child, place);
                    }
                }
            }
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    self.report_extensions(item, format!("{at}[{i}]"));
                }
            }
            _ => {}
        }
    }

    /// The triangle limit, from the index (or vertex) counts the file declares, before any read.
    fn check_limits(&self) -> Result<(), String> {
        self.options.limits.check_triangles(declared_triangles(self.document), "the primitives declare")
    }

    fn image(&mut self, image: &gltf::Image) -> Result<Image, String> {
        let (bytes, mime) = image_bytes(self.path, image, self.buffers)?;
        let uri = match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => Some(uri.to_string()),
            _ => None,
        };
        let pixels = if self.options.decode_images {
            Some(decode_image(&bytes, &mime, &self.options.limits)?)
        } else {
            None
        };
        Ok(Image { name: image.name().map(str::to_string), mime, encoded: bytes.into_owned(), pixels, uri })
    }

    fn texture(&self, texture: &gltf::Texture) -> Texture {
        use gltf::texture::{MagFilter as GMag, MinFilter as GMin, WrappingMode};
        let sampler = texture.sampler();
        let wrap = |w: WrappingMode| match w {
            WrappingMode::Repeat => Wrap::Repeat,
            WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
            WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        };
        Texture {
            name: texture.name().map(str::to_string),
            image: texture.source().index(),
            sampler: Sampler {
                mag_filter: sampler.mag_filter().map(|f| match f {
                    GMag::Nearest => MagFilter::Nearest,
                    GMag::Linear => MagFilter::Linear,
                }),
                min_filter: sampler.min_filter().map(|f| match f {
                    GMin::Nearest => MinFilter::Nearest,
                    GMin::Linear => MinFilter::Linear,
                    GMin::NearestMipmapNearest => MinFilter::NearestMipmapNearest,
                    GMin::LinearMipmapNearest => MinFilter::LinearMipmapNearest,
                    GMin::NearestMipmapLinear => MinFilter::NearestMipmapLinear,
                    GMin::LinearMipmapLinear => MinFilter::LinearMipmapLinear,
                }),
                wrap_s: wrap(sampler.wrap_s()),
                wrap_t: wrap(sampler.wrap_t()),
            },
            extras: extras_of(self.raw, "textures", texture.index()),
        }
    }

    fn material(&self, material: &gltf::Material) -> Result<Material, String> {
        let raw = material.index().map_or(&Value::Null, |i| &self.raw["materials"][i]);
        let pbr = material.pbr_metallic_roughness();
        let texture_ref = |texture: usize, tex_coord: u32, raw_info: &Value| -> Result<TextureRef, String> {
            let transform = match raw_info.pointer("/extensions/KHR_texture_transform") {
                None => None,
                Some(t) => Some(texture_transform(t)?),
            };
            Ok(TextureRef { texture, tex_coord, transform })
        };
        let raw_pbr = &raw["pbrMetallicRoughness"];
        let info = |i: Option<gltf::texture::Info>, raw_info: &Value| -> Result<Option<TextureRef>, String> {
            i.map(|i| texture_ref(i.texture().index(), i.tex_coord(), raw_info)).transpose()
        };
        Ok(Material {
            name: material.name().map(str::to_string),
            base_color_factor: Vec4::from(pbr.base_color_factor()),
            base_color_texture: info(pbr.base_color_texture(), &raw_pbr["baseColorTexture"])?,
            metallic_factor: pbr.metallic_factor(),
            roughness_factor: pbr.roughness_factor(),
            metallic_roughness_texture: info(
                pbr.metallic_roughness_texture(),
                &raw_pbr["metallicRoughnessTexture"],
            )?,
            normal_texture: material
                .normal_texture()
                .map(|t| texture_ref(t.texture().index(), t.tex_coord(), &raw["normalTexture"]))
                .transpose()?,
            normal_scale: material.normal_texture().map_or(1.0, |t| t.scale()),
            occlusion_texture: material
                .occlusion_texture()
                .map(|t| texture_ref(t.texture().index(), t.tex_coord(), &raw["occlusionTexture"]))
                .transpose()?,
            occlusion_strength: material.occlusion_texture().map_or(1.0, |t| t.strength()),
            emissive_factor: Vec3::from(material.emissive_factor()),
            emissive_texture: info(material.emissive_texture(), &raw["emissiveTexture"])?,
            alpha_mode: match material.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask,
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            },
            alpha_cutoff: material.alpha_cutoff().unwrap_or(0.5),
            double_sided: material.double_sided(),
            extras: raw.get("extras").cloned().unwrap_or(Value::Null),
        })
    }

    fn mesh(&mut self, mesh: &gltf::Mesh) -> Result<SceneMesh, String> {
        let m = mesh.index();
        let mut primitives = Vec::new();
        for primitive in mesh.primitives() {
            let p = primitive.index();
            let at = format!("meshes[{m}].primitives[{p}]");
            if !matches!(primitive.mode(), Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                self.scene.report_dropped(format!(
                    "{at}: mode {:?} is not triangles (primitive left out)",
                    primitive.mode()
                ));
                continue;
            }
            let read = self.primitive(&primitive, m, &at).map_err(|e| format!("{at}: {e}"))?;
            primitives.push(read);
        }
        Ok(SceneMesh {
            name: mesh.name().map(str::to_string),
            primitives,
            weights: mesh.weights().map(<[f32]>::to_vec).unwrap_or_default(),
            extras: extras_of(self.raw, "meshes", m),
        })
    }

    fn primitive(&mut self, primitive: &gltf::Primitive, m: usize, at: &str) -> Result<Primitive, String> {
        let buffers = self.buffers;
        let positions = primitive.get(&Semantic::Positions).ok_or("no POSITION attribute")?;
        let count = positions.count();
        if count > u32::MAX as usize {
            return Err(format!("{count} vertices do not fit 32-bit indices"));
        }
        // Every attribute has one value per position, checked before reading.
        let attribute = |semantic: Semantic| -> Result<Option<gltf::Accessor>, String> {
            match primitive.get(&semantic) {
                Some(a) if a.count() != count => {
                    Err(format!("{} has {} values for {count} positions", semantic.to_string(), a.count()))
                }
                a => Ok(a),
            }
        };
        fn read<const N: usize, T>(
            accessor: Option<gltf::Accessor>,
            buffers: &[Cow<[u8]>],
            map: impl Fn([f32; N]) -> T,
        ) -> Result<Option<Vec<T>>, String> {
            accessor
                .map(|a| {
                    let mut out = Vec::with_capacity(a.count());
                    read_floats_into::<N, T>(&a, buffers, &mut out, &map).map(|()| out)
                })
                .transpose()
        }
        let mut mesh = Mesh::default();
        read_floats_into::<3, _>(&positions, buffers, &mut mesh.positions, Vec3::from)?;
        mesh.normals = read::<3, _>(attribute(Semantic::Normals)?, buffers, Vec3::from)?;
        mesh.uvs = read::<2, _>(attribute(Semantic::TexCoords(0))?, buffers, Vec2::from)?;
        mesh.tangents = read::<4, _>(attribute(Semantic::Tangents)?, buffers, Vec4::from)?;
        let uvs1 = read::<2, _>(attribute(Semantic::TexCoords(1))?, buffers, Vec2::from)?;
        let colors = match attribute(Semantic::Colors(0))? {
            Some(a) if a.dimensions() == gltf::accessor::Dimensions::Vec3 => {
                read::<3, _>(Some(a), buffers, |c| Vec3::from(c).extend(1.0))?
            }
            a => read::<4, _>(a, buffers, Vec4::from)?,
        };
        let joints = attribute(Semantic::Joints(0))?.map(|a| read_joints(&a, buffers)).transpose()?;
        let weights = read::<4, _>(attribute(Semantic::Weights(0))?, buffers, Vec4::from)?;
        for (semantic, _) in primitive.attributes() {
            let carried = matches!(
                semantic,
                Semantic::Positions
                    | Semantic::Normals
                    | Semantic::Tangents
                    | Semantic::TexCoords(0 | 1)
                    | Semantic::Colors(0)
                    | Semantic::Joints(0)
                    | Semantic::Weights(0)
            );
            if !carried {
                self.scene.report_dropped(format!("{at}: attribute {} is not carried", semantic.to_string()));
            }
        }

        match (primitive.indices(), primitive.mode()) {
            (Some(indices), Mode::Triangles) => {
                read_indices_into(&indices, buffers, count, 0, &mut mesh.indices)?
            }
            (None, Mode::Triangles) => mesh.indices.extend(0..count as u32),
            (indices, mode) => {
                let mut local = Vec::new();
                match indices {
                    Some(indices) => read_indices_into(&indices, buffers, count, 0, &mut local)?,
                    None => local.extend(0..count as u32),
                }
                self.scene.report_dropped(format!("{at}: {mode:?} converted to a triangle list"));
                mesh.indices = strip_or_fan_triangles(&local, mode);
            }
        }
        if !mesh.indices.len().is_multiple_of(3) {
            self.scene.report_dropped(format!(
                "{at}: trailing indices of a triangle list that is not a multiple of 3"
            ));
            mesh.indices.truncate(mesh.indices.len() / 3 * 3);
        }
        if !mesh.indices.is_empty() {
            mesh.check_structure().map_err(|e| e.to_string())?;
        }

        let mut targets = Vec::new();
        fn same_count<'d>(
            a: Option<gltf::Accessor<'d>>,
            count: usize,
            what: &str,
        ) -> Result<Option<gltf::Accessor<'d>>, String> {
            match a {
                Some(a) if a.count() != count => {
                    Err(format!("morph target {what} has {} values for {count} positions", a.count()))
                }
                a => Ok(a),
            }
        }
        for target in primitive.morph_targets() {
            targets.push(MorphTarget {
                positions: read::<3, _>(
                    same_count(target.positions(), count, "POSITION")?,
                    buffers,
                    Vec3::from,
                )?,
                normals: read::<3, _>(same_count(target.normals(), count, "NORMAL")?, buffers, Vec3::from)?,
                tangents: read::<3, _>(
                    same_count(target.tangents(), count, "TANGENT")?,
                    buffers,
                    Vec3::from,
                )?,
            });
        }
        let raw = &self.raw["meshes"][m]["primitives"][primitive.index()];
        Ok(Primitive {
            mesh,
            uvs1,
            colors,
            joints,
            weights,
            targets,
            material: primitive.material().index(),
            extras: raw.get("extras").cloned().unwrap_or(Value::Null),
        })
    }

    fn node(&self, node: &gltf::Node) -> Result<Node, String> {
        let n = node.index();
        let raw = &self.raw["nodes"][n];
        let transform = if raw.get("matrix").is_some() {
            Transform::Matrix(Mat4::from_cols_array_2d(&node.transform().matrix()))
        } else {
            let (translation, rotation, scale) = node.transform().decomposed();
            Transform::Trs {
                translation: Vec3::from(translation),
                rotation: Quat::from_array(rotation),
                scale: Vec3::from(scale),
            }
        };
        let mut extras = raw.get("extras").cloned().unwrap_or(Value::Null);
        let lod = match raw.pointer("/extensions/MSFT_lod") {
            None => None,
            Some(lod) => {
                let ids = lod["ids"]
                    .as_array()
                    .ok_or(format!("nodes[{n}].extensions.MSFT_lod has no ids array"))?
                    .iter()
                    .map(|id| {
                        id.as_u64()
                            .map(|i| i as usize)
                            .ok_or(format!("nodes[{n}].extensions.MSFT_lod.ids: {id} is not a node index"))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                // The coverage lives in the node's extras by the extension's definition: moved into the
                // chain so that a writer puts it back in one place.
                let coverage = extras.as_object_mut().and_then(|o| o.remove("MSFT_screencoverage"));
                let screen_coverage = coverage
                    .and_then(|c| {
                        c.as_array().map(|a| a.iter().filter_map(Value::as_f64).map(|c| c as f32).collect())
                    })
                    .unwrap_or_default();
                if extras.as_object().is_some_and(|o| o.is_empty()) {
                    extras = Value::Null;
                }
                Some(LodChain { ids, screen_coverage })
            }
        };
        Ok(Node {
            name: node.name().map(str::to_string),
            transform,
            children: node.children().map(|c| c.index()).collect(),
            mesh: node.mesh().map(|m| m.index()),
            skin: node.skin().map(|s| s.index()),
            camera: node.camera().map(|c| c.index()),
            weights: node.weights().map(<[f32]>::to_vec).unwrap_or_default(),
            lod,
            extras,
        })
    }

    fn skin(&self, skin: &gltf::Skin) -> Result<Skin, String> {
        let inverse_bind_matrices = match skin.inverse_bind_matrices() {
            None => None,
            Some(a) => {
                let mut out = Vec::with_capacity(a.count());
                read_floats_into::<16, _>(&a, self.buffers, &mut out, |m| Mat4::from_cols_array(&m))?;
                Some(out)
            }
        };
        Ok(Skin {
            name: skin.name().map(str::to_string),
            joints: skin.joints().map(|j| j.index()).collect(),
            inverse_bind_matrices,
            skeleton: skin.skeleton().map(|s| s.index()),
            extras: extras_of(self.raw, "skins", skin.index()),
        })
    }

    fn animation(&self, animation: &gltf::Animation) -> Result<Animation, String> {
        let json = &self.document.as_json().animations[animation.index()];
        let mut samplers = Vec::new();
        for sampler in animation.samplers() {
            let mut input = Vec::new();
            read_floats_into::<1, _>(&sampler.input(), self.buffers, &mut input, |[t]| t)?;
            let output_accessor = sampler.output();
            let mut output = Vec::new();
            let buffers = self.buffers;
            let flat = |out: &mut Vec<f32>, v: &[f32]| out.extend_from_slice(v);
            match output_accessor.dimensions() {
                gltf::accessor::Dimensions::Scalar => {
                    read_floats_into::<1, _>(&output_accessor, buffers, &mut output, |v| v[0])?
                }
                gltf::accessor::Dimensions::Vec3 => {
                    let mut v3: Vec<[f32; 3]> = Vec::new();
                    read_floats_into::<3, _>(&output_accessor, buffers, &mut v3, |v| v)?;
                    v3.iter().for_each(|v| flat(&mut output, v));
                }
                gltf::accessor::Dimensions::Vec4 => {
                    let mut v4: Vec<[f32; 4]> = Vec::new();
                    read_floats_into::<4, _>(&output_accessor, buffers, &mut v4, |v| v)?;
                    v4.iter().for_each(|v| flat(&mut output, v));
                }
                other => return Err(format!("sampler {}: output accessor is {other:?}", sampler.index())),
            }
            samplers.push(AnimationSampler {
                input,
                output,
                interpolation: match sampler.interpolation() {
                    gltf::animation::Interpolation::Linear => Interpolation::Linear,
                    gltf::animation::Interpolation::Step => Interpolation::Step,
                    gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
                },
            });
        }
        let channels = json
            .channels
            .iter()
            .map(|c| Channel {
                sampler: c.sampler.value(),
                node: Some(c.target.node.value()),
                path: match c.target.path {
                    gltf::json::validation::Checked::Valid(gltf::json::animation::Property::Translation) => {
                        AnimationPath::Translation
                    }
                    gltf::json::validation::Checked::Valid(gltf::json::animation::Property::Rotation) => {
                        AnimationPath::Rotation
                    }
                    gltf::json::validation::Checked::Valid(gltf::json::animation::Property::Scale) => {
                        AnimationPath::Scale
                    }
                    _ => AnimationPath::Weights,
                },
            })
            .collect();
        Ok(Animation {
            name: animation.name().map(str::to_string),
            channels,
            samplers,
            extras: extras_of(self.raw, "animations", animation.index()),
        })
    }

    fn camera(&self, camera: &gltf::Camera) -> Camera {
        let projection = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => Projection::Perspective {
                aspect_ratio: p.aspect_ratio(),
                yfov: p.yfov(),
                znear: p.znear(),
                zfar: p.zfar(),
            },
            gltf::camera::Projection::Orthographic(o) => {
                Projection::Orthographic { xmag: o.xmag(), ymag: o.ymag(), znear: o.znear(), zfar: o.zfar() }
            }
        };
        Camera {
            name: camera.name().map(str::to_string),
            projection,
            extras: extras_of(self.raw, "cameras", camera.index()),
        }
    }
}

/// KHR_texture_transform's object.
fn texture_transform(value: &Value) -> Result<TextureTransform, String> {
    let pair = |key: &str, default: Vec2| -> Result<Vec2, String> {
        match value.get(key) {
            None => Ok(default),
            Some(v) => match v.as_array().map(|a| a.iter().filter_map(Value::as_f64).collect::<Vec<_>>()) {
                Some(a) if a.len() == 2 => Ok(Vec2::new(a[0] as f32, a[1] as f32)),
                _ => Err(format!("KHR_texture_transform {key} {v} is not two numbers")),
            },
        }
    };
    Ok(TextureTransform {
        offset: pair("offset", Vec2::ZERO)?,
        rotation: value.get("rotation").and_then(Value::as_f64).unwrap_or(0.0) as f32,
        scale: pair("scale", Vec2::ONE)?,
        tex_coord: value.get("texCoord").and_then(Value::as_u64).map(|t| t as u32),
    })
}
