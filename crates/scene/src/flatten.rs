//! One world-space mesh from a scene: what the single-mesh stages (bake, metrics, the pipeline's
//! levels) take.

use crate::{Mat4, Primitive, Scene, SceneError};
use glam::Mat3;
use lodbake_mesh::Mesh;

/// A scene merged into one mesh, with what the merge could not keep.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flattened {
    pub mesh: Mesh,
    /// Primitive instances merged (a mesh placed by two nodes counts twice).
    pub primitives_merged: usize,
    /// What a single mesh cannot hold, one line each (materials beyond one, COLOR_0, skins, ...).
    pub dropped: Vec<String>,
}

impl Scene {
    /// Every primitive placed by the nodes of `scene` (`None`: the default scene) with its node's world
    /// matrix, in the order [`Scene::flatten`] merges them (node index, then primitive): the i-th
    /// flattened triangle belongs to the primitive that contributes it in this order.
    pub fn placed_primitives(&self, scene: Option<usize>) -> Result<Vec<(&Primitive, Mat4)>, SceneError> {
        let world = self.world_transforms(scene)?;
        Ok(world
            .iter()
            .enumerate()
            .filter_map(|(n, w)| Some((self.nodes[n].mesh?, (*w)?)))
            .flat_map(|(m, w)| self.meshes[m].primitives.iter().map(move |p| (p, w)))
            .collect())
    }

    /// Every primitive placed by the nodes of `scene` (`None`: the default scene, see
    /// [`Scene::roots`]), transformed to world space and merged, in node then primitive order.
    /// NORMAL, TEXCOORD_0 and TANGENT are kept when every primitive has them (TANGENT only with
    /// NORMAL); normals transform by the inverse transpose and are renormalised; a mirroring
    /// transform flips tangent handedness and triangle winding, so faces keep facing outwards.
    pub fn flatten(&self, scene: Option<usize>) -> Result<Flattened, SceneError> {
        let placed = self.placed_primitives(scene)?;
        let primitives = || placed.iter().copied();
        let all = |has: fn(&Mesh) -> bool| primitives().all(|(p, _)| has(&p.mesh));
        let normals = all(|m| m.normals.is_some());
        let uvs = all(|m| m.uvs.is_some());
        let tangents = normals && all(|m| m.tangents.is_some());
        let mut out = Flattened {
            mesh: Mesh {
                normals: normals.then(Vec::new),
                uvs: uvs.then(Vec::new),
                tangents: tangents.then(Vec::new),
                ..Mesh::default()
            },
            ..Flattened::default()
        };
        let mut materials = Vec::new();
        for (primitive, world) in primitives() {
            append_transformed(&mut out.mesh, &primitive.mesh, world);
            out.primitives_merged += 1;
            if !materials.contains(&primitive.material) {
                materials.push(primitive.material);
            }
            for name in primitive.attribute_names() {
                if !out.mesh.attribute_names().contains(&name) {
                    push_once(&mut out.dropped, format!("attribute {name}"));
                }
            }
            if !primitive.targets.is_empty() {
                push_once(&mut out.dropped, "morph targets (the base shape is kept)".into());
            }
        }
        if materials.len() > 1 {
            out.dropped.push(format!("{} materials merged into one mesh", materials.len()));
        }
        if !self.skins.is_empty() {
            out.dropped.push("skins (the bind pose is kept)".into());
        }
        if !self.animations.is_empty() {
            out.dropped.push(format!("{} animations", self.animations.len()));
        }
        Ok(out)
    }
}

/// Appends `mesh`, transformed by `world`, to `out`: positions, and each of normals, UVs and tangents
/// that `out` has (`mesh` must have them too). Normals transform by the inverse transpose and are
/// renormalised; a mirroring `world` flips tangent handedness and triangle winding, so faces keep
/// facing outwards.
pub(crate) fn append_transformed(out: &mut Mesh, mesh: &Mesh, world: Mat4) {
    let base = out.positions.len() as u32;
    let linear = Mat3::from_mat4(world);
    let normal_matrix = linear.inverse().transpose();
    let mirrored = linear.determinant() < 0.0;
    out.positions.extend(mesh.positions.iter().map(|&p| world.transform_point3(p)));
    if let (Some(dst), Some(src)) = (&mut out.normals, &mesh.normals) {
        dst.extend(src.iter().map(|&n| (normal_matrix * n).normalize_or_zero()));
    }
    if let (Some(dst), Some(src)) = (&mut out.uvs, &mesh.uvs) {
        dst.extend_from_slice(src);
    }
    if let (Some(dst), Some(src)) = (&mut out.tangents, &mesh.tangents) {
        let sign = if mirrored { -1.0 } else { 1.0 };
        dst.extend(src.iter().map(|t| (linear * t.truncate()).normalize_or_zero().extend(t.w * sign)));
    }
    let first = out.indices.len();
    out.indices.extend(mesh.indices.iter().map(|&i| i + base));
    if mirrored {
        for t in out.indices[first..].chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
}

fn push_once(list: &mut Vec<String>, line: String) {
    if !list.contains(&line) {
        list.push(line);
    }
}

#[cfg(test)]
mod tests {
    use crate::*;

    #[test]
    fn instances_are_placed_and_a_mirror_keeps_the_winding_outwards() {
        let mut triangle = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        triangle.normals = Some(vec![Vec3::Z; 3]);
        let mut colored = Primitive::new(triangle);
        colored.colors = Some(vec![Vec4::ONE; 3]);
        let node = |translation: Vec3, scale: Vec3| Node {
            mesh: Some(0),
            transform: Transform::Trs { translation, rotation: Quat::IDENTITY, scale },
            ..Node::default()
        };
        let scene = Scene {
            scenes: vec![SceneRoot { nodes: vec![0, 1], ..SceneRoot::default() }],
            nodes: vec![
                node(Vec3::ZERO, Vec3::ONE),
                node(Vec3::new(5.0, 0.0, 0.0), Vec3::new(1.0, 1.0, -1.0)),
            ],
            meshes: vec![SceneMesh { primitives: vec![colored], ..SceneMesh::default() }],
            ..Scene::default()
        };
        let flat = scene.flatten(None).unwrap();
        assert_eq!(flat.primitives_merged, 2);
        assert_eq!(
            flat.mesh.positions[3..],
            [Vec3::new(5.0, 0.0, 0.0), Vec3::new(6.0, 0.0, 0.0), Vec3::new(5.0, 1.0, 0.0)]
        );
        assert_eq!(flat.mesh.indices, vec![0, 1, 2, 3, 5, 4]);
        assert_eq!(flat.mesh.normals.as_ref().unwrap()[3], Vec3::NEG_Z);
        assert_eq!(flat.dropped, vec!["attribute COLOR_0"]);
    }
}
