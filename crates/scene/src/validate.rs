//! Structural checks of a [`Scene`]: what would make a reader, a stage or a writer go wrong (an index
//! pointing nowhere, a hierarchy that is not a forest, an attribute of the wrong length) is one error
//! line, found before anything walks the data.

use crate::Scene;

/// A scene no stage can use. Each displays as one line naming the object, glTF-style
/// (`materials[2].normalTexture`), for the caller to prefix with the file name.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SceneError {
    #[error("node {node} is its own ancestor: the node hierarchy has a cycle")]
    NodeCycle { node: usize },
    #[error("node {node} is a child of both node {first} and node {second} (a node has one parent)")]
    SharedChild { node: usize, first: usize, second: usize },
    #[error("{at}: {kind} {index} does not exist (the scene has {count})")]
    IndexOutOfRange { at: String, kind: &'static str, index: usize, count: usize },
    #[error("{at}: {attribute} has {len} values for {vertices} vertices")]
    AttributeLength { at: String, attribute: &'static str, len: usize, vertices: usize },
    #[error("{at}: {problem}")]
    Invalid { at: String, problem: String },
    #[error("scene {scene} requested, the file has {count}")]
    NoSuchScene { scene: usize, count: usize },
}

/// An error when `index` is not below `count`.
fn check_index(
    at: impl FnOnce() -> String,
    kind: &'static str,
    index: usize,
    count: usize,
) -> Result<(), SceneError> {
    if index < count { Ok(()) } else { Err(SceneError::IndexOutOfRange { at: at(), kind, index, count }) }
}

impl Scene {
    /// Checks every index between objects, the node hierarchy (a forest: one parent at most, no
    /// cycle), and that every primitive attribute has one value per vertex. The mesh data itself
    /// (finite values, index ranges) is [`lodbake_mesh::Mesh::check_structure`]'s job.
    pub fn validate(&self) -> Result<(), SceneError> {
        let nodes = self.nodes.len();
        for (s, scene) in self.scenes.iter().enumerate() {
            for (i, &n) in scene.nodes.iter().enumerate() {
                check_index(|| format!("scenes[{s}].nodes[{i}]"), "node", n, nodes)?;
            }
        }
        if let Some(s) = self.default_scene {
            check_index(|| "scene".into(), "scene", s, self.scenes.len())?;
        }
        self.check_hierarchy()?;
        for (n, node) in self.nodes.iter().enumerate() {
            if let Some(m) = node.mesh {
                check_index(|| format!("nodes[{n}].mesh"), "mesh", m, self.meshes.len())?;
            }
            if let Some(s) = node.skin {
                check_index(|| format!("nodes[{n}].skin"), "skin", s, self.skins.len())?;
            }
            if let Some(c) = node.camera {
                check_index(|| format!("nodes[{n}].camera"), "camera", c, self.cameras.len())?;
            }
            if let Some(lod) = &node.lod {
                for (i, &id) in lod.ids.iter().enumerate() {
                    check_index(|| format!("nodes[{n}].extensions.MSFT_lod.ids[{i}]"), "node", id, nodes)?;
                }
            }
        }
        for (m, mesh) in self.meshes.iter().enumerate() {
            for (p, primitive) in mesh.primitives.iter().enumerate() {
                let at = || format!("meshes[{m}].primitives[{p}]");
                if let Some(material) = primitive.material {
                    check_index(|| format!("{}.material", at()), "material", material, self.materials.len())?;
                }
                let vertices = primitive.mesh.vertex_count();
                let lengths = [
                    ("TEXCOORD_1", primitive.uvs1.as_ref().map(Vec::len)),
                    ("COLOR_0", primitive.colors.as_ref().map(Vec::len)),
                    ("JOINTS_0", primitive.joints.as_ref().map(Vec::len)),
                    ("WEIGHTS_0", primitive.weights.as_ref().map(Vec::len)),
                ];
                let targets = primitive.targets.iter().flat_map(|t| {
                    [
                        ("target POSITION", t.positions.as_ref().map(Vec::len)),
                        ("target NORMAL", t.normals.as_ref().map(Vec::len)),
                        ("target TANGENT", t.tangents.as_ref().map(Vec::len)),
                    ]
                });
                for (attribute, len) in lengths.into_iter().chain(targets) {
                    if let Some(len) = len.filter(|&l| l != vertices) {
                        return Err(SceneError::AttributeLength { at: at(), attribute, len, vertices });
                    }
                }
                if primitive.joints.is_some() != primitive.weights.is_some() {
                    return Err(SceneError::Invalid {
                        at: at(),
                        problem: "JOINTS_0 and WEIGHTS_0 come together".into(),
                    });
                }
            }
        }
        for (m, material) in self.materials.iter().enumerate() {
            for (slot, r) in material.texture_refs() {
                check_index(|| format!("materials[{m}].{slot}"), "texture", r.texture, self.textures.len())?;
            }
        }
        for (t, texture) in self.textures.iter().enumerate() {
            check_index(|| format!("textures[{t}].source"), "image", texture.image, self.images.len())?;
        }
        for (s, skin) in self.skins.iter().enumerate() {
            for (j, &joint) in skin.joints.iter().enumerate() {
                check_index(|| format!("skins[{s}].joints[{j}]"), "node", joint, nodes)?;
            }
            if let Some(root) = skin.skeleton {
                check_index(|| format!("skins[{s}].skeleton"), "node", root, nodes)?;
            }
            if let Some(ibm) = &skin.inverse_bind_matrices
                && ibm.len() != skin.joints.len()
            {
                return Err(SceneError::Invalid {
                    at: format!("skins[{s}].inverseBindMatrices"),
                    problem: format!("{} matrices for {} joints", ibm.len(), skin.joints.len()),
                });
            }
        }
        for (a, animation) in self.animations.iter().enumerate() {
            for (c, channel) in animation.channels.iter().enumerate() {
                let at = || format!("animations[{a}].channels[{c}]");
                check_index(
                    || format!("{}.sampler", at()),
                    "sampler",
                    channel.sampler,
                    animation.samplers.len(),
                )?;
                if let Some(node) = channel.node {
                    check_index(|| format!("{}.target.node", at()), "node", node, nodes)?;
                }
            }
        }
        Ok(())
    }

    /// One parent per node, and no node its own ancestor.
    fn check_hierarchy(&self) -> Result<(), SceneError> {
        let count = self.nodes.len();
        let mut parent: Vec<Option<usize>> = vec![None; count];
        for (p, node) in self.nodes.iter().enumerate() {
            for (i, &c) in node.children.iter().enumerate() {
                check_index(|| format!("nodes[{p}].children[{i}]"), "node", c, count)?;
                if let Some(first) = parent[c].replace(p) {
                    return Err(SceneError::SharedChild { node: c, first, second: p });
                }
            }
        }
        // With one parent each, a cycle is a parent chain that comes back: walk each chain once,
        // marking nodes with the walk that reached them (0: not yet reached).
        let mut walk = vec![0usize; count];
        for start in 0..count {
            if walk[start] != 0 {
                continue;
            }
            let mut n = start;
            loop {
                walk[n] = start + 1;
                match parent[n] {
                    None => break,
                    Some(p) if walk[p] == start + 1 => return Err(SceneError::NodeCycle { node: p }),
                    Some(p) if walk[p] != 0 => break,
                    Some(p) => n = p,
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::*;

    fn scene_with(nodes: Vec<Node>) -> Scene {
        Scene {
            scenes: vec![SceneRoot { nodes: vec![0], ..SceneRoot::default() }],
            nodes,
            ..Scene::default()
        }
    }

    fn parent_of(children: &[usize]) -> Node {
        Node { children: children.to_vec(), ..Node::default() }
    }

    #[test]
    fn a_cycle_and_a_shared_child_are_one_line_each() {
        let cycle = scene_with(vec![parent_of(&[1]), parent_of(&[2]), parent_of(&[1])]);
        assert_eq!(
            cycle.validate().unwrap_err().to_string(),
            "node 1 is a child of both node 0 and node 2 (a node has one parent)"
        );
        let cycle = scene_with(vec![parent_of(&[]), parent_of(&[2]), parent_of(&[1])]);
        assert_eq!(
            cycle.validate().unwrap_err().to_string(),
            "node 1 is its own ancestor: the node hierarchy has a cycle"
        );
        let own_child = scene_with(vec![parent_of(&[0])]);
        assert_eq!(own_child.validate().unwrap_err(), SceneError::NodeCycle { node: 0 });
        let fine = scene_with(vec![parent_of(&[1, 2]), parent_of(&[3]), parent_of(&[]), parent_of(&[])]);
        assert_eq!(fine.validate(), Ok(()));
    }

    #[test]
    fn indices_out_of_range_name_the_object() {
        let mut scene = scene_with(vec![Node::default()]);
        scene.materials.push(Material {
            normal_texture: Some(TextureRef { texture: 3, ..TextureRef::default() }),
            ..Material::default()
        });
        assert_eq!(
            scene.validate().unwrap_err().to_string(),
            "materials[0].normalTexture: texture 3 does not exist (the scene has 0)"
        );
        scene.materials.clear();
        scene.skins.push(Skin { joints: vec![0, 5], ..Skin::default() });
        assert_eq!(
            scene.validate().unwrap_err().to_string(),
            "skins[0].joints[1]: node 5 does not exist (the scene has 1)"
        );
    }

    #[test]
    fn attribute_lengths_must_match_the_vertices() {
        let mut scene = scene_with(vec![Node { mesh: Some(0), ..Node::default() }]);
        let mut p = Primitive::new(Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]));
        p.colors = Some(vec![Vec4::ONE; 2]);
        scene.meshes.push(SceneMesh { primitives: vec![p], ..SceneMesh::default() });
        assert_eq!(
            scene.validate().unwrap_err().to_string(),
            "meshes[0].primitives[0]: COLOR_0 has 2 values for 3 vertices"
        );
    }
}
