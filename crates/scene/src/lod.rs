//! LOD chains in glTF's convention (the `MSFT_lod` node extension): a node (LOD0) lists the nodes that
//! replace it at lower detail, and its `extras.MSFT_screencoverage` gives, per level, the smallest
//! fraction of the screen height the object must cover for that level to be shown.

use crate::{Node, Scene, SceneError, SceneMesh};

/// The lower levels of detail of a node.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LodChain {
    /// The nodes of LOD1, LOD2, ... (coarser each time), by index in [`Scene::nodes`]. They are in no
    /// scene's hierarchy: a viewer swaps them for the node that lists them.
    pub ids: Vec<usize>,
    /// Screen coverage thresholds, in (0, 1], decreasing: entry `i` is the least coverage at which
    /// level `i` (0: the node itself) is shown; one more entry than `ids` may follow (below it, nothing
    /// is drawn). Empty: the viewer decides.
    pub screen_coverage: Vec<f32>,
}

impl Scene {
    /// Makes `levels` (LOD1, LOD2, ..., coarser each time) the lower levels of detail of `node`: each
    /// becomes a new mesh placed by a new node with `node`'s transform, skin and name plus `_LOD{i}`,
    /// outside every scene's hierarchy. `screen_coverage` as in [`LodChain::screen_coverage`]: empty,
    /// or `levels.len() + 1` or `+ 2` decreasing values in (0, 1]. Returns the new nodes' indices.
    pub fn add_lod_chain(
        &mut self,
        node: usize,
        levels: Vec<SceneMesh>,
        screen_coverage: Vec<f32>,
    ) -> Result<Vec<usize>, SceneError> {
        let at = || format!("nodes[{node}].extensions.MSFT_lod");
        let base = self.nodes.get(node).cloned().ok_or(SceneError::IndexOutOfRange {
            at: at(),
            kind: "node",
            index: node,
            count: self.nodes.len(),
        })?;
        let levels_with_base = levels.len() + 1;
        let bad_coverage = !screen_coverage.is_empty()
            && (!(levels_with_base..=levels_with_base + 1).contains(&screen_coverage.len())
                || screen_coverage.iter().any(|c| !(*c > 0.0 && *c <= 1.0))
                || screen_coverage.windows(2).any(|w| w[1] >= w[0]));
        if bad_coverage {
            return Err(SceneError::Invalid {
                at: at(),
                problem: format!(
                    "screen coverage {screen_coverage:?} must be {levels_with_base} (or one more) decreasing values in (0, 1]"
                ),
            });
        }
        let mut ids = Vec::with_capacity(levels.len());
        for (i, mesh) in levels.into_iter().enumerate() {
            self.meshes.push(mesh);
            self.nodes.push(Node {
                name: Some(format!("{}_LOD{}", base.name.as_deref().unwrap_or("node"), i + 1)),
                transform: base.transform,
                mesh: Some(self.meshes.len() - 1),
                skin: base.skin,
                ..Node::default()
            });
            ids.push(self.nodes.len() - 1);
        }
        self.nodes[node].lod = Some(LodChain { ids: ids.clone(), screen_coverage });
        Ok(ids)
    }
}

#[cfg(test)]
mod tests {
    use crate::*;

    #[test]
    fn a_chain_adds_nodes_outside_the_hierarchy() {
        let mut scene = Scene {
            scenes: vec![SceneRoot { nodes: vec![0], ..SceneRoot::default() }],
            nodes: vec![Node { name: Some("rock".into()), mesh: Some(0), ..Node::default() }],
            meshes: vec![SceneMesh::default()],
            ..Scene::default()
        };
        let ids = scene
            .add_lod_chain(0, vec![SceneMesh::default(), SceneMesh::default()], vec![0.5, 0.2, 0.05])
            .unwrap();
        assert_eq!(ids, vec![1, 2]);
        assert_eq!(scene.nodes[2].name.as_deref(), Some("rock_LOD2"));
        assert_eq!(scene.nodes[2].mesh, Some(2));
        assert_eq!(scene.nodes[0].lod.as_ref().unwrap().ids, vec![1, 2]);
        assert_eq!(scene.roots(None).unwrap(), vec![0]);
        scene.validate().unwrap();
        let e = scene.add_lod_chain(0, vec![SceneMesh::default()], vec![0.1, 0.5]).unwrap_err();
        assert!(e.to_string().contains("decreasing"), "{e}");
    }
}
