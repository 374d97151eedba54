//! lodbake-scene: a whole asset (what a glTF file holds) independent of any file format.
//!
//! In: what a reader (`lodbake-io`) decoded, or what a stage builds: scenes, a node hierarchy, meshes
//! of several primitives, metallic-roughness materials, textures with their samplers, images (decoded
//! pixels plus the original encoded bytes), skins, animations, cameras, and the `extras` of each object.
//! Out: the same data checked ([`Scene::validate`]), with world transforms
//! ([`Scene::world_transforms`]), flattened to one world-space [`Mesh`] ([`Scene::flatten`], what a
//! single-mesh stage takes) or merged into one world-space primitive per material
//! ([`Scene::merged_by_material`]), its textures read at a UV as a renderer reads them ([`TextureLookup`]), and
//! with LOD chains attached to nodes ([`Scene::add_lod_chain`], written
//! as glTF's `MSFT_lod`).
//!
//! Conventions are glTF 2.0's (`shared/CONVENTIONS.md`): right-handed, +Y up, metres by glTF's
//! definition but in practice whatever unit the input used (lodbake never rescales), counter-clockwise
//! front faces, UV origin at the top-left of the image, colours linear (COLOR_0 and factors; texture
//! bytes stay in their own encoding, base colour and emissive images being sRGB), angles in radians,
//! rotations as unit quaternions (x, y, z, w), matrices column-major.
//!
//! Indices between objects (a node's mesh, a material's texture) are positions in the [`Scene`]'s
//! vectors, as in glTF, so a writer keeps the order and counts of every list. Whatever a reader found
//! but could not carry is one line in [`Scene::dropped`]; nothing is lost in silence.

mod flatten;
mod lod;
mod merge;
mod sample;
mod validate;

pub use flatten::{Flattened, Placement, skin_vertices};
pub use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
pub use lod::LodChain;
pub use lodbake_mesh::Mesh;
pub use merge::{Merged, MergedGroup};
pub use sample::TextureLookup;
pub use validate::SceneError;

use serde_json::Value;

/// A whole asset: every list of a glTF file, each object referring to the others by index.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The scenes (sets of root nodes); glTF files may have several.
    pub scenes: Vec<SceneRoot>,
    /// The scene to show, by index in [`Scene::scenes`]; `None` when the file names none (then the
    /// first scene is used, see [`Scene::default_scene_index`]).
    pub default_scene: Option<usize>,
    pub nodes: Vec<Node>,
    pub meshes: Vec<SceneMesh>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub images: Vec<Image>,
    pub skins: Vec<Skin>,
    pub animations: Vec<Animation>,
    pub cameras: Vec<Camera>,
    /// The input's `extensionsUsed`, for reporting; writers derive their own list from what they write.
    pub extensions_used: Vec<String>,
    /// The asset's top-level `extras` (`Null` when absent).
    pub extras: Value,
    /// What a reader could not carry (an unknown extension, a second UV set beyond TEXCOORD_1, a point
    /// primitive, ...), one line each, in the order found; stages append what they drop.
    pub dropped: Vec<String>,
}

/// One scene: the nodes at the root of its hierarchy.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneRoot {
    pub name: Option<String>,
    /// Root nodes, by index in [`Scene::nodes`].
    pub nodes: Vec<usize>,
    pub extras: Value,
}

/// A node's local transform, as the file gave it (a writer keeps the form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transform {
    /// Translation, then rotation (unit quaternion), then scale applied first: `T * R * S`.
    Trs { translation: Vec3, rotation: Quat, scale: Vec3 },
    /// A column-major affine matrix.
    Matrix(Mat4),
}

impl Default for Transform {
    fn default() -> Transform {
        Transform::Trs { translation: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3::ONE }
    }
}

impl Transform {
    /// The local-to-parent matrix.
    pub fn matrix(&self) -> Mat4 {
        match *self {
            Transform::Trs { translation, rotation, scale } => {
                Mat4::from_scale_rotation_translation(scale, rotation, translation)
            }
            Transform::Matrix(m) => m,
        }
    }
}

/// A node of the hierarchy: a transform, children, and what it places (mesh, camera) or drives (skin).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Node {
    pub name: Option<String>,
    pub transform: Transform,
    /// Child nodes, by index in [`Scene::nodes`]; a node has at most one parent.
    pub children: Vec<usize>,
    /// The mesh this node places, by index in [`Scene::meshes`]; several nodes may place the same mesh
    /// (instancing).
    pub mesh: Option<usize>,
    /// The skin deforming the node's mesh, by index in [`Scene::skins`].
    pub skin: Option<usize>,
    pub camera: Option<usize>,
    /// Morph target weights overriding the mesh's (empty: the mesh's).
    pub weights: Vec<f32>,
    /// Lower levels of detail of this node (glTF `MSFT_lod`).
    pub lod: Option<LodChain>,
    pub extras: Value,
}

/// A mesh: primitives drawn together, each with its own material.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneMesh {
    pub name: Option<String>,
    pub primitives: Vec<Primitive>,
    /// Default morph target weights, one per target (empty when there are no targets).
    pub weights: Vec<f32>,
    pub extras: Value,
}

/// One primitive: triangles over a vertex array, with one material.
///
/// The attributes every stage handles are in [`Primitive::mesh`] (POSITION, NORMAL, TEXCOORD_0,
/// TANGENT, indices); the others are here, each with one value per vertex of the mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Primitive {
    pub mesh: Mesh,
    /// TEXCOORD_1, in the same convention as TEXCOORD_0 (origin top-left).
    pub uvs1: Option<Vec<Vec2>>,
    /// COLOR_0 as linear RGBA in [0, 1]; RGB inputs get alpha 1.
    pub colors: Option<Vec<Vec4>>,
    /// JOINTS_0: four indices into the skin's `joints` per vertex.
    pub joints: Option<Vec<[u16; 4]>>,
    /// WEIGHTS_0: the four joints' weights, summing to 1.
    pub weights: Option<Vec<Vec4>>,
    /// Morph targets: per-vertex displacements, in the mesh's space.
    pub targets: Vec<MorphTarget>,
    /// By index in [`Scene::materials`]; `None` is glTF's default material (white, metallic 1,
    /// roughness 1).
    pub material: Option<usize>,
    pub extras: Value,
}

/// One morph target: displacements added, times its weight, to the base attributes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphTarget {
    pub positions: Option<Vec<Vec3>>,
    pub normals: Option<Vec<Vec3>>,
    /// Tangent displacements (xyz only: the handedness does not morph).
    pub tangents: Option<Vec<Vec3>>,
}

impl Primitive {
    /// A primitive over `mesh` with no other attribute and the default material.
    pub fn new(mesh: Mesh) -> Primitive {
        Primitive { mesh, ..Primitive::default() }
    }

    /// A primitive with no vertices, this one's material and the same set of attributes (each empty):
    /// what primitives of one kind are appended to.
    pub fn empty_like(&self) -> Primitive {
        let m = &self.mesh;
        Primitive {
            mesh: Mesh {
                positions: Vec::new(),
                normals: m.normals.as_ref().map(|_| Vec::new()),
                uvs: m.uvs.as_ref().map(|_| Vec::new()),
                tangents: m.tangents.as_ref().map(|_| Vec::new()),
                indices: Vec::new(),
            },
            uvs1: self.uvs1.as_ref().map(|_| Vec::new()),
            colors: self.colors.as_ref().map(|_| Vec::new()),
            material: self.material,
            ..Primitive::default()
        }
    }

    /// The names of its attributes besides POSITION and indices, in glTF's spelling.
    pub fn attribute_names(&self) -> Vec<&'static str> {
        let mut names = self.mesh.attribute_names();
        for (present, name) in [
            (self.uvs1.is_some(), "TEXCOORD_1"),
            (self.colors.is_some(), "COLOR_0"),
            (self.joints.is_some(), "JOINTS_0"),
            (self.weights.is_some(), "WEIGHTS_0"),
        ] {
            if present {
                names.push(name);
            }
        }
        names
    }

    /// The attributes outside [`Primitive::mesh`] for a new vertex array whose vertex `i` is the old
    /// vertex `sources[i]` (what a simplifier or welder that keeps a subset of the vertices reports):
    /// the values are copied, not interpolated. Morph targets are gathered the same way.
    /// `sources` must index existing vertices.
    pub fn gather_extra_attributes(&self, sources: &[u32]) -> Primitive {
        fn gather<T: Copy>(values: &Option<Vec<T>>, sources: &[u32]) -> Option<Vec<T>> {
            values.as_ref().map(|v| sources.iter().map(|&s| v[s as usize]).collect())
        }
        Primitive {
            mesh: Mesh::default(),
            uvs1: gather(&self.uvs1, sources),
            colors: gather(&self.colors, sources),
            joints: gather(&self.joints, sources),
            weights: gather(&self.weights, sources),
            targets: self
                .targets
                .iter()
                .map(|t| MorphTarget {
                    positions: gather(&t.positions, sources),
                    normals: gather(&t.normals, sources),
                    tangents: gather(&t.tangents, sources),
                })
                .collect(),
            material: self.material,
            extras: self.extras.clone(),
        }
    }

    /// One key per vertex telling apart the vertices whose attributes outside [`Primitive::mesh`]
    /// differ (TEXCOORD_1, COLOR_0, JOINTS_0, WEIGHTS_0, compared bit for bit): equal keys, equal
    /// values. What a welder or simplifier that only sees the mesh needs to keep those seams (a colour
    /// change along an edge) as it keeps UV seams. `None` when the primitive has none of them. Keys are
    /// numbered in order of first appearance, so they do not depend on hashing.
    pub fn extra_attribute_keys(&self) -> Option<Vec<u32>> {
        if self.uvs1.is_none() && self.colors.is_none() && self.joints.is_none() && self.weights.is_none() {
            return None;
        }
        let mut ids = std::collections::HashMap::new();
        let keys = (0..self.mesh.vertex_count())
            .map(|v| {
                let mut bits = Vec::with_capacity(14);
                bits.extend(self.uvs1.iter().flat_map(|uvs| uvs[v].to_array().map(f32::to_bits)));
                bits.extend(self.colors.iter().flat_map(|c| c[v].to_array().map(f32::to_bits)));
                bits.extend(self.joints.iter().flat_map(|j| j[v].map(u32::from)));
                bits.extend(self.weights.iter().flat_map(|w| w[v].to_array().map(f32::to_bits)));
                let next = ids.len() as u32;
                *ids.entry(bits).or_insert(next)
            })
            .collect();
        Some(keys)
    }
}

/// How a material's alpha is used (glTF `alphaMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AlphaMode {
    /// Alpha ignored: fully opaque.
    #[default]
    Opaque,
    /// Alpha below [`Material::alpha_cutoff`] is fully transparent, the rest opaque.
    Mask,
    /// Alpha blended over what is behind.
    Blend,
}

/// A glTF metallic-roughness material. Factors multiply their texture (or stand alone without one).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: Option<String>,
    /// Linear RGBA; default white.
    pub base_color_factor: Vec4,
    /// sRGB RGBA texture.
    pub base_color_texture: Option<TextureRef>,
    /// 0 (dielectric) to 1 (metal); default 1.
    pub metallic_factor: f32,
    /// 0 (mirror) to 1 (rough); default 1.
    pub roughness_factor: f32,
    /// Roughness in green, metalness in blue (linear).
    pub metallic_roughness_texture: Option<TextureRef>,
    /// Tangent-space normal map (CONVENTIONS.md).
    pub normal_texture: Option<TextureRef>,
    /// Scales the map's x and y; default 1.
    pub normal_scale: f32,
    /// Ambient occlusion in red (linear).
    pub occlusion_texture: Option<TextureRef>,
    /// 0 (no occlusion) to 1 (full); default 1.
    pub occlusion_strength: f32,
    /// Linear RGB; default black (no emission).
    pub emissive_factor: Vec3,
    /// sRGB RGB texture.
    pub emissive_texture: Option<TextureRef>,
    pub alpha_mode: AlphaMode,
    /// With [`AlphaMode::Mask`]: alpha below it is transparent; default 0.5.
    pub alpha_cutoff: f32,
    /// Back faces drawn (with flipped normals) instead of culled.
    pub double_sided: bool,
    pub extras: Value,
}

impl Default for Material {
    /// glTF's defaults.
    fn default() -> Material {
        Material {
            name: None,
            base_color_factor: Vec4::ONE,
            base_color_texture: None,
            metallic_factor: 1.0,
            roughness_factor: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_factor: Vec3::ZERO,
            emissive_texture: None,
            alpha_mode: AlphaMode::Opaque,
            alpha_cutoff: 0.5,
            double_sided: false,
            extras: Value::Null,
        }
    }
}

impl Material {
    /// Every texture slot that is set, with its glTF name.
    pub fn texture_refs(&self) -> impl Iterator<Item = (&'static str, &TextureRef)> {
        [
            ("baseColorTexture", &self.base_color_texture),
            ("metallicRoughnessTexture", &self.metallic_roughness_texture),
            ("normalTexture", &self.normal_texture),
            ("occlusionTexture", &self.occlusion_texture),
            ("emissiveTexture", &self.emissive_texture),
        ]
        .into_iter()
        .filter_map(|(name, r)| r.as_ref().map(|r| (name, r)))
    }
}

/// A material's use of a texture.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TextureRef {
    /// By index in [`Scene::textures`].
    pub texture: usize,
    /// The UV set: 0 is TEXCOORD_0, 1 is TEXCOORD_1.
    pub tex_coord: u32,
    /// KHR_texture_transform, applied to the UVs before sampling.
    pub transform: Option<TextureTransform>,
}

/// KHR_texture_transform: `uv' = T(offset) * R(rotation) * S(scale) * uv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    /// In UV units; default 0.
    pub offset: Vec2,
    /// Counter-clockwise in UV space, radians; default 0.
    pub rotation: f32,
    /// Default 1.
    pub scale: Vec2,
    /// Overrides [`TextureRef::tex_coord`] when set.
    pub tex_coord: Option<u32>,
}

impl Default for TextureTransform {
    fn default() -> TextureTransform {
        TextureTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::ONE, tex_coord: None }
    }
}

impl TextureTransform {
    /// The transformed UV of `uv`, as the extension's shader code computes it.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let (s, c) = self.rotation.sin_cos();
        let scaled = uv * self.scale;
        Vec2::new(c * scaled.x + s * scaled.y, -s * scaled.x + c * scaled.y) + self.offset
    }
}

/// An image sampled through a sampler.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Texture {
    pub name: Option<String>,
    /// By index in [`Scene::images`].
    pub image: usize,
    pub sampler: Sampler,
    pub extras: Value,
}

/// Texture wrapping (glTF's WebGL enums).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// Magnification filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MagFilter {
    Nearest,
    Linear,
}

/// Minification filter, with the mipmap choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MinFilter {
    Nearest,
    Linear,
    NearestMipmapNearest,
    LinearMipmapNearest,
    NearestMipmapLinear,
    LinearMipmapLinear,
}

/// How a texture is filtered and wrapped; `None` filters leave the choice to the viewer.
// Hash: the renderer shares one GPU sampler between the textures that use the same one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Sampler {
    pub mag_filter: Option<MagFilter>,
    pub min_filter: Option<MinFilter>,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
}

/// An image: the encoded file bytes, which writers store unchanged, and optionally the decoded pixels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Image {
    pub name: Option<String>,
    /// `image/png` or `image/jpeg`.
    pub mime: String,
    /// The PNG or JPEG file as read: written back byte for byte.
    pub encoded: Vec<u8>,
    /// The decoded pixels (`None` when the reader was asked not to decode). A stage that changes them
    /// builds a new image with [`Image::from_pixels`].
    pub pixels: Option<image::DynamicImage>,
    /// The image's relative file URI in the input (`None` when embedded), kept as a name hint.
    pub uri: Option<String>,
}

impl Image {
    /// An image encoded as PNG from `pixels` (what a stage producing textures, such as the baker, gives).
    pub fn from_pixels(name: Option<String>, pixels: image::DynamicImage) -> Result<Image, String> {
        let mut encoded = std::io::Cursor::new(Vec::new());
        pixels.write_to(&mut encoded, image::ImageFormat::Png).map_err(|e| format!("PNG encoding: {e}"))?;
        Ok(Image {
            name,
            mime: "image/png".into(),
            encoded: encoded.into_inner(),
            pixels: Some(pixels),
            uri: None,
        })
    }

    /// Width and height of the decoded pixels, if decoded.
    pub fn size(&self) -> Option<(u32, u32)> {
        self.pixels.as_ref().map(|p| (p.width(), p.height()))
    }

    /// Width and height as the encoded file's header gives them (no decoding: what a reader that
    /// left the pixels undecoded can still tell); `None` when the header cannot be read.
    pub fn encoded_size(&self) -> Option<(u32, u32)> {
        image::ImageReader::new(std::io::Cursor::new(&self.encoded))
            .with_guessed_format()
            .ok()?
            .into_dimensions()
            .ok()
    }
}

/// A skin: the joints deforming a skinned mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skin {
    pub name: Option<String>,
    /// Joint nodes, by index in [`Scene::nodes`]; JOINTS_0 values index this list.
    pub joints: Vec<usize>,
    /// One per joint (`None`: identity matrices).
    pub inverse_bind_matrices: Option<Vec<Mat4>>,
    /// The common root of the joints, by node index.
    pub skeleton: Option<usize>,
    pub extras: Value,
}

/// An animation, kept as data: keyframes that drive node properties.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Animation {
    pub name: Option<String>,
    pub channels: Vec<Channel>,
    pub samplers: Vec<AnimationSampler>,
    pub extras: Value,
}

/// Which node property a channel drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimationPath {
    /// VEC3 values.
    Translation,
    /// VEC4 unit quaternions (x, y, z, w).
    Rotation,
    /// VEC3 values.
    Scale,
    /// One value per morph target.
    Weights,
}

impl AnimationPath {
    /// The glTF name of the path.
    pub fn name(self) -> &'static str {
        match self {
            AnimationPath::Translation => "translation",
            AnimationPath::Rotation => "rotation",
            AnimationPath::Scale => "scale",
            AnimationPath::Weights => "weights",
        }
    }
}

/// A channel: one sampler driving one property of one node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel {
    /// By index in the animation's `samplers`.
    pub sampler: usize,
    /// The driven node (`None`: the file names none, allowed for extensions).
    pub node: Option<usize>,
    pub path: AnimationPath,
}

/// Keyframe interpolation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    #[default]
    Linear,
    Step,
    /// Each output keyframe is (in-tangent, value, out-tangent).
    CubicSpline,
}

/// Keyframe times and values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnimationSampler {
    /// Keyframe times in seconds, increasing.
    pub input: Vec<f32>,
    /// The values, flattened: `input.len()` keyframes (times 3 for cubic spline) of the channel path's
    /// component count (3, 4, or the number of morph targets).
    pub output: Vec<f32>,
    pub interpolation: Interpolation,
}

/// A camera's projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// `yfov` in radians; `aspect_ratio` width / height (`None`: the viewport's); `zfar` `None` is an
    /// infinite projection.
    Perspective { aspect_ratio: Option<f32>, yfov: f32, znear: f32, zfar: Option<f32> },
    /// Half extents `xmag`, `ymag` of the view volume, in scene units.
    Orthographic { xmag: f32, ymag: f32, znear: f32, zfar: f32 },
}

/// A camera placed by a node, looking down the node's -Z with +Y up.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub name: Option<String>,
    pub projection: Projection,
    pub extras: Value,
}

impl Scene {
    /// A scene of one node placing one mesh of `primitives`, both named `name`, with `materials`
    /// (what an OBJ or PLY file, or a generated mesh, gives).
    pub fn single_mesh(name: &str, primitives: Vec<Primitive>, materials: Vec<Material>) -> Scene {
        Scene {
            scenes: vec![SceneRoot { nodes: vec![0], ..SceneRoot::default() }],
            default_scene: Some(0),
            nodes: vec![Node { name: Some(name.to_string()), mesh: Some(0), ..Node::default() }],
            meshes: vec![SceneMesh { name: Some(name.to_string()), primitives, ..SceneMesh::default() }],
            materials,
            ..Scene::default()
        }
    }

    /// The scene to show: [`Scene::default_scene`], else the first, else `None` (no scene at all).
    pub fn default_scene_index(&self) -> Option<usize> {
        self.default_scene.or(if self.scenes.is_empty() { None } else { Some(0) })
    }

    /// Records something a reader or stage could not carry, once (a garbage file repeating one
    /// problem a million times must not grow the list without bound: at most 64 distinct lines).
    pub fn report_dropped(&mut self, what: impl Into<String>) {
        const MAX_LINES: usize = 64;
        let what = what.into();
        if self.dropped.len() < MAX_LINES && !self.dropped.contains(&what) {
            self.dropped.push(what);
        }
    }

    /// Total triangles of every primitive of every mesh (each mesh counted once, not per instance).
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().flat_map(|m| &m.primitives).map(|p| p.mesh.triangle_count()).sum()
    }

    /// Total primitives of every mesh.
    pub fn primitive_count(&self) -> usize {
        self.meshes.iter().map(|m| m.primitives.len()).sum()
    }

    /// Keeps the meshes whose `keep` entry is set, in order, and renumbers the nodes' references to
    /// them; a node placing a removed mesh places none.
    pub fn retain_meshes(&mut self, keep: &[bool]) {
        let renumbered = retain_renumbered(&mut self.meshes, keep);
        for node in &mut self.nodes {
            node.mesh = node.mesh.filter(|&m| keep[m]).map(|m| renumbered[m]);
        }
    }

    /// Whether some node places each mesh.
    pub fn placed_meshes(&self) -> Vec<bool> {
        let mut placed = vec![false; self.meshes.len()];
        for m in self.nodes.iter().filter_map(|n| n.mesh) {
            placed[m] = true;
        }
        placed
    }

    /// The nodes with no parent, in index order: the roots when the file has no scene.
    pub fn parentless_nodes(&self) -> Vec<usize> {
        let mut has_parent = vec![false; self.nodes.len()];
        for node in &self.nodes {
            for &c in &node.children {
                if let Some(flag) = has_parent.get_mut(c) {
                    *flag = true;
                }
            }
        }
        (0..self.nodes.len()).filter(|&n| !has_parent[n]).collect()
    }

    /// The roots of scene `scene` (`None`: the default scene; with no scene at all, the parentless
    /// nodes).
    pub fn roots(&self, scene: Option<usize>) -> Result<Vec<usize>, SceneError> {
        match scene.or(self.default_scene_index()) {
            Some(s) => self
                .scenes
                .get(s)
                .map(|s| s.nodes.clone())
                .ok_or(SceneError::NoSuchScene { scene: s, count: self.scenes.len() }),
            None => Ok(self.parentless_nodes()),
        }
    }

    /// The world matrix of every node reachable from the roots of `scene` (see [`Scene::roots`]),
    /// `None` for the others. Iterative, so a deep hierarchy cannot overflow the stack.
    pub fn world_transforms(&self, scene: Option<usize>) -> Result<Vec<Option<Mat4>>, SceneError> {
        self.validate()?;
        let mut world = vec![None; self.nodes.len()];
        let mut stack: Vec<(usize, Mat4)> =
            self.roots(scene)?.into_iter().map(|n| (n, Mat4::IDENTITY)).collect();
        while let Some((n, parent)) = stack.pop() {
            let matrix = parent * self.nodes[n].transform.matrix();
            world[n] = Some(matrix);
            stack.extend(self.nodes[n].children.iter().map(|&c| (c, matrix)));
        }
        Ok(world)
    }
}

/// Keeps the items whose `keep` entry is set, in order; returns each old index's new one (meaningful
/// for the kept items only).
pub fn retain_renumbered<T>(items: &mut Vec<T>, keep: &[bool]) -> Vec<usize> {
    let renumbered = (keep.iter())
        .scan(0, |next, &k| {
            let n = *next;
            *next += usize::from(k);
            Some(n)
        })
        .collect();
    let mut i = 0;
    items.retain(|_| {
        i += 1;
        keep[i - 1]
    });
    renumbered
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trs_matrix_applies_scale_then_rotation_then_translation() {
        let t = Transform::Trs {
            translation: Vec3::new(1.0, 2.0, 3.0),
            rotation: Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            scale: Vec3::new(2.0, 1.0, 1.0),
        };
        // x (1, 0, 0) scaled to (2, 0, 0), rotated a quarter turn about z to (0, 2, 0), moved.
        let p = t.matrix().transform_point3(Vec3::X);
        assert!((p - Vec3::new(1.0, 4.0, 3.0)).length() < 1e-6, "{p}");
    }

    #[test]
    fn texture_transform_matches_the_extension_formula() {
        // The extension's example: rotate a quarter turn, then offset (0.5, 0).
        let t = TextureTransform {
            offset: Vec2::new(0.5, 0.0),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::new(2.0, 2.0),
            tex_coord: None,
        };
        // uv (1, 0) scaled to (2, 0); rotation matrix [c s; -s c] gives (0, -2); plus offset.
        let uv = t.apply(Vec2::new(1.0, 0.0));
        assert!((uv - Vec2::new(0.5, -2.0)).length() < 1e-6, "{uv}");
    }

    #[test]
    fn world_transforms_compose_down_the_hierarchy() {
        let translate = |x: f32| Transform::Trs {
            translation: Vec3::new(x, 0.0, 0.0),
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
        };
        let scene = Scene {
            scenes: vec![SceneRoot { nodes: vec![0], ..SceneRoot::default() }],
            nodes: vec![
                Node { transform: translate(1.0), children: vec![1], ..Node::default() },
                Node { transform: translate(10.0), ..Node::default() },
                Node { transform: translate(100.0), ..Node::default() },
            ],
            ..Scene::default()
        };
        let world = scene.world_transforms(None).unwrap();
        assert_eq!(world[1].unwrap().transform_point3(Vec3::ZERO), Vec3::new(11.0, 0.0, 0.0));
        assert_eq!(world[2], None, "node 2 is in no scene");
        assert_eq!(scene.parentless_nodes(), vec![0, 2]);
        assert_eq!(scene.roots(Some(4)).unwrap_err().to_string(), "scene 4 requested, the file has 1");
    }

    #[test]
    fn placements_count_the_nodes_and_keep_the_largest_scale() {
        let placed = |mesh: usize, scale: f32, children: Vec<usize>| Node {
            mesh: Some(mesh),
            transform: Transform::Trs {
                translation: Vec3::new(5.0, 0.0, 0.0),
                rotation: Quat::from_rotation_y(0.7),
                scale: Vec3::new(1.0, scale, 1.0),
            },
            children,
            ..Node::default()
        };
        let scene = Scene {
            scenes: vec![SceneRoot { nodes: vec![0, 2], ..SceneRoot::default() }],
            // Mesh 0 at scale 2, then under it at 2 x 1.5 = 3 along y; mesh 1 once; mesh 2 by no node.
            nodes: vec![placed(0, 2.0, vec![1]), placed(0, 1.5, Vec::new()), placed(1, 1.0, Vec::new())],
            meshes: vec![SceneMesh::default(); 3],
            ..Scene::default()
        };
        let placements = scene.mesh_placements(None).unwrap();
        assert_eq!(placements.iter().map(|p| p.nodes).collect::<Vec<_>>(), vec![2, 1, 0]);
        assert!((placements[0].max_scale - 3.0).abs() < 1e-5, "{placements:?}");
        assert!((placements[1].max_scale - 1.0).abs() < 1e-5 && placements[2].max_scale == 1.0);
    }

    #[test]
    fn skinned_primitives_are_posed_by_their_joints_and_the_rest_placed() {
        let trs =
            |translation: Vec3, rotation: Quat| Transform::Trs { translation, rotation, scale: Vec3::ONE };
        let mut skinned = Primitive::new(Mesh::new(vec![Vec3::X, Vec3::Y, Vec3::Z], vec![0, 1, 2]));
        skinned.mesh.normals = Some(vec![Vec3::X; 3]);
        skinned.joints = Some(vec![[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0]]);
        skinned.weights = Some(vec![Vec4::X, Vec4::X, Vec4::new(0.5, 0.5, 0.0, 0.0)]);
        let scene = Scene {
            scenes: vec![SceneRoot { nodes: vec![0, 1, 2], ..SceneRoot::default() }],
            nodes: vec![
                // The skinned node's own transform is ignored (glTF).
                Node {
                    mesh: Some(0),
                    skin: Some(0),
                    transform: trs(Vec3::splat(100.0), Quat::IDENTITY),
                    ..Node::default()
                },
                // Joint 0: a quarter turn about z.
                Node {
                    transform: trs(Vec3::ZERO, Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
                    ..Node::default()
                },
                // Joint 1: moved 4 along x, with an inverse bind matrix moving back 2.
                Node { transform: trs(Vec3::new(4.0, 0.0, 0.0), Quat::IDENTITY), ..Node::default() },
            ],
            meshes: vec![SceneMesh { primitives: vec![skinned], ..SceneMesh::default() }],
            skins: vec![Skin {
                joints: vec![1, 2],
                inverse_bind_matrices: Some(vec![
                    Mat4::IDENTITY,
                    Mat4::from_translation(Vec3::new(-2.0, 0.0, 0.0)),
                ]),
                ..Skin::default()
            }],
            ..Scene::default()
        };
        let posed = scene.posed_primitives(None).unwrap();
        assert_eq!(posed.len(), 1);
        let (primitive, matrix) = &posed[0];
        assert_eq!(*matrix, Mat4::IDENTITY);
        let expected = [Vec3::Y, Vec3::new(2.0, 1.0, 0.0), Vec3::new(1.0, 0.0, 1.0)];
        for (p, e) in primitive.mesh.positions.iter().zip(expected) {
            assert!((*p - e).length() < 1e-5, "{p} instead of {e}");
        }
        let normals = primitive.mesh.normals.as_ref().unwrap();
        assert!(
            (normals[0] - Vec3::Y).length() < 1e-5 && (normals[1] - Vec3::X).length() < 1e-5,
            "{normals:?}"
        );
        // Without the skin, the mesh is placed by its node as before.
        let mut unskinned = scene.clone();
        unskinned.nodes[0].skin = None;
        let placed = unskinned.posed_primitives(None).unwrap();
        assert_eq!(placed[0].1, Mat4::from_translation(Vec3::splat(100.0)));
        assert_eq!(placed[0].0.mesh.positions, vec![Vec3::X, Vec3::Y, Vec3::Z]);
    }

    #[test]
    fn gathered_attributes_follow_the_source_vertices() {
        let mut p = Primitive::new(Mesh::default());
        p.colors = Some(vec![Vec4::X, Vec4::Y, Vec4::Z]);
        p.joints = Some(vec![[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]]);
        p.targets =
            vec![MorphTarget { positions: Some(vec![Vec3::X, Vec3::Y, Vec3::Z]), ..Default::default() }];
        let g = p.gather_extra_attributes(&[2, 0]);
        assert_eq!(g.colors.unwrap(), vec![Vec4::Z, Vec4::X]);
        assert_eq!(g.joints.unwrap(), vec![[8, 9, 10, 11], [0, 1, 2, 3]]);
        assert_eq!(g.targets[0].positions.as_ref().unwrap(), &vec![Vec3::Z, Vec3::X]);
        assert!(g.uvs1.is_none() && g.weights.is_none());
    }

    #[test]
    fn extra_attribute_keys_are_equal_exactly_where_the_values_are() {
        let mut p = Primitive::new(Mesh::new(vec![Vec3::ZERO; 4], Vec::new()));
        assert_eq!(p.extra_attribute_keys(), None);
        p.colors = Some(vec![Vec4::X, Vec4::Y, Vec4::X, Vec4::X]);
        p.joints = Some(vec![[0; 4], [0; 4], [0; 4], [1, 0, 0, 0]]);
        assert_eq!(p.extra_attribute_keys().unwrap(), vec![0, 1, 0, 2]);
    }
}
