//! A scene's placed primitives merged in world space, one primitive per material: what `simplify
//! --merge` simplifies, so that an assembly's triangle budget is shared across its parts and
//! instances, and parts that touch are simplified as one surface.

use crate::flatten::append_transformed;
use crate::{AnimationPath, Node, Primitive, Scene, SceneError, SceneMesh};

/// [`Scene::merged_by_material`]'s result.
#[derive(Clone, Debug, Default)]
pub struct Merged {
    /// The asset with the merged primitives in one new mesh, placed by one new root node.
    pub scene: Scene,
    /// The merged mesh, by index in `scene.meshes` (`None`: nothing could be merged).
    pub mesh: Option<usize>,
    /// One entry per primitive of the merged mesh, in its order.
    pub groups: Vec<MergedGroup>,
    /// Meshes still placed as they were, by index in the input: those that deform (a skinned
    /// primitive, morph targets; merging would bake their bind pose) and those of animated nodes.
    pub meshes_kept: Vec<usize>,
    /// What the file said that the merged asset no longer does, one line each.
    pub dropped: Vec<String>,
}

/// One primitive of the merged mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct MergedGroup {
    /// By index in the scene's materials; `None`: glTF's default material.
    pub material: Option<usize>,
    /// Placed primitives merged into it (a mesh placed by two nodes counts twice).
    pub primitives_merged: usize,
    pub triangles: usize,
}

/// Primitives merge when their material and their set of attributes are the same.
#[derive(Clone, Copy, PartialEq)]
struct GroupKey {
    material: Option<usize>,
    attributes: [bool; 5],
}

fn key(primitive: &Primitive) -> GroupKey {
    let m = &primitive.mesh;
    GroupKey {
        material: primitive.material,
        attributes: [
            m.normals.is_some(),
            m.uvs.is_some(),
            m.tangents.is_some(),
            primitive.uvs1.is_some(),
            primitive.colors.is_some(),
        ],
    }
}

impl Scene {
    /// Every primitive placed by the default scene's nodes, transformed to world space and merged into
    /// one primitive per material (and set of attributes): positions, normals, tangents, both UV sets
    /// and colours carried, mirrored instances turned outwards as [`Scene::flatten`] does. The merged
    /// primitives are one new mesh placed by one new root node, `merged`; the nodes that placed them
    /// stay (names, hierarchy, cameras, joints) without their mesh, and meshes no node places any more
    /// are removed. Left as they are ([`Merged::meshes_kept`]): skinned and morphing meshes, and the
    /// meshes of nodes that an animation moves (the node or one of its ancestors), so that every
    /// animation still moves what it moved. An MSFT_lod chain of a merged node no longer applies: a
    /// line in [`Merged::dropped`].
    ///
    /// An asset with more than one scene is an error: a node may be shared between scenes, and the
    /// merged geometry of one would be missing from, or added to, the others.
    pub fn merged_by_material(&self) -> Result<Merged, SceneError> {
        if self.scenes.len() > 1 {
            return Err(SceneError::Invalid {
                at: "the asset".into(),
                problem: format!(
                    "{} scenes: merging needs one (each scene would need its own merge)",
                    self.scenes.len()
                ),
            });
        }
        let world = self.world_transforms(None)?;
        let deforms =
            |m: &SceneMesh| m.primitives.iter().any(|p| p.joints.is_some() || !p.targets.is_empty());
        let mut keys: Vec<GroupKey> = Vec::new();
        let mut merged: Vec<Primitive> = Vec::new();
        let mut groups: Vec<MergedGroup> = Vec::new();
        let mut out = self.clone();
        let mut dropped = Vec::new();
        let animated = animated_nodes(self)?;
        let mut meshes_kept = Vec::new();
        for (n, node) in self.nodes.iter().enumerate() {
            let (Some(m), Some(matrix)) = (node.mesh, world[n]) else { continue };
            if deforms(&self.meshes[m]) || animated[n] {
                meshes_kept.push(m);
                continue;
            }
            for primitive in &self.meshes[m].primitives {
                let k = key(primitive);
                let g = match keys.iter().position(|&known| known == k) {
                    Some(g) => g,
                    None => {
                        keys.push(k);
                        merged.push(primitive.empty_like());
                        groups.push(MergedGroup { material: k.material, primitives_merged: 0, triangles: 0 });
                        keys.len() - 1
                    }
                };
                let into = &mut merged[g];
                append_transformed(&mut into.mesh, &primitive.mesh, matrix);
                if let (Some(to), Some(from)) = (&mut into.uvs1, &primitive.uvs1) {
                    to.extend_from_slice(from);
                }
                if let (Some(to), Some(from)) = (&mut into.colors, &primitive.colors) {
                    to.extend_from_slice(from);
                }
                groups[g].primitives_merged += 1;
                groups[g].triangles += primitive.mesh.triangle_count();
            }
            out.nodes[n].mesh = None;
            if out.nodes[n].lod.take().is_some() {
                dropped.push(format!("the MSFT_lod chain of node {n} (its mesh was merged)"));
            }
        }
        meshes_kept.sort_unstable();
        meshes_kept.dedup();
        if merged.is_empty() {
            return Ok(Merged { scene: out, mesh: None, groups, meshes_kept, dropped });
        }
        let merged_mesh = out.meshes.len();
        out.meshes.push(SceneMesh {
            name: Some("merged".into()),
            primitives: merged,
            ..SceneMesh::default()
        });
        let root = out.nodes.len();
        out.nodes.push(Node { name: Some("merged".into()), mesh: Some(merged_mesh), ..Node::default() });
        // With no scene at all the parentless nodes are the roots, and the new node is one of them.
        if let Some(s) = out.default_scene_index() {
            out.scenes[s].nodes.push(root);
        }
        // The meshes only merged nodes placed go (one placed by no node in the input stays, as read);
        // the others keep their order.
        let placed_before = self.placed_meshes();
        let keep: Vec<bool> = (out.placed_meshes().into_iter().enumerate())
            .map(|(m, placed)| placed || !placed_before.get(m).copied().unwrap_or(true))
            .collect();
        let mesh = keep[..merged_mesh].iter().filter(|&&k| k).count();
        out.retain_meshes(&keep);
        Ok(Merged { scene: out, mesh: Some(mesh), groups, meshes_kept, dropped })
    }
}

/// Whether an animation moves each node of the default scene: a translation, rotation or scale
/// channel drives the node or one of its ancestors.
fn animated_nodes(scene: &Scene) -> Result<Vec<bool>, SceneError> {
    let mut driven = vec![false; scene.nodes.len()];
    for channel in scene.animations.iter().flat_map(|a| &a.channels) {
        if let (Some(n), false) = (channel.node, channel.path == AnimationPath::Weights) {
            driven[n] = true;
        }
    }
    let mut animated = vec![false; scene.nodes.len()];
    let mut stack: Vec<(usize, bool)> = scene.roots(None)?.into_iter().map(|n| (n, false)).collect();
    while let Some((n, above)) = stack.pop() {
        animated[n] = above || driven[n];
        stack.extend(scene.nodes[n].children.iter().map(|&c| (c, animated[n])));
    }
    Ok(animated)
}
