//! One world-space mesh from a scene: what the single-mesh stages (bake, metrics, the pipeline's
//! levels) take.

use crate::{Mat4, Primitive, Scene, SceneError, Vec3, Vec4};
use glam::Mat3;
use lodbake_mesh::Mesh;

/// How one mesh is placed in a scene: what a triangle of it costs and how large its errors look.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Placement {
    /// Nodes placing the mesh (0: not drawn by the scene).
    pub nodes: usize,
    /// The largest factor by which a placing node's world matrix stretches a length (1 for an
    /// unplaced mesh): an error of e object units is at most `max_scale * e` in world units.
    pub max_scale: f32,
}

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

    /// [`Scene::placed_primitives`] as a glTF viewer draws them with no animation playing: a skinned
    /// primitive (its node has a skin, it has JOINTS_0 and WEIGHTS_0) deformed by its joints' world
    /// matrices times their inverse bind matrices, in world space (glTF ignores the skinned node's own
    /// transform, so its matrix is the identity); normals and tangents turned with the same blend.
    /// Other primitives are borrowed as they are. A joint outside `scene` leaves its primitive in the
    /// bind pose.
    pub fn posed_primitives(
        &self,
        scene: Option<usize>,
    ) -> Result<Vec<(std::borrow::Cow<'_, Primitive>, Mat4)>, SceneError> {
        let world = self.world_transforms(scene)?;
        let mut posed = Vec::new();
        for (n, w) in world.iter().enumerate() {
            let (Some(m), Some(w)) = (self.nodes[n].mesh, *w) else { continue };
            let skin = self.nodes[n].skin.and_then(|s| self.skins.get(s));
            let joints: Option<Vec<Mat4>> = skin.and_then(|skin| {
                (skin.joints.iter().enumerate())
                    .map(|(k, &joint)| {
                        let inverse_bind = (skin.inverse_bind_matrices.as_ref())
                            .and_then(|m| m.get(k).copied())
                            .unwrap_or(Mat4::IDENTITY);
                        Some(world.get(joint).copied().flatten()? * inverse_bind)
                    })
                    .collect()
            });
            for primitive in &self.meshes[m].primitives {
                match (&joints, primitive.joints.as_deref(), primitive.weights.as_deref()) {
                    (Some(matrices), Some(indices), Some(weights)) => posed.push((
                        std::borrow::Cow::Owned(skinned(primitive, matrices, indices, weights)),
                        Mat4::IDENTITY,
                    )),
                    _ => posed.push((std::borrow::Cow::Borrowed(primitive), w)),
                }
            }
        }
        Ok(posed)
    }

    /// How each mesh is placed by the nodes of `scene` (`None`: the default scene, see
    /// [`Scene::roots`]), mesh by mesh.
    pub fn mesh_placements(&self, scene: Option<usize>) -> Result<Vec<Placement>, SceneError> {
        let mut placements = vec![Placement { nodes: 0, max_scale: 1.0 }; self.meshes.len()];
        for (n, world) in self.world_transforms(scene)?.iter().enumerate() {
            let (Some(m), Some(world)) = (self.nodes[n].mesh, world) else { continue };
            // The largest column length bounds the stretch of a shear-free matrix, and glTF's
            // matrices are TRS.
            let scale = [world.x_axis, world.y_axis, world.z_axis]
                .iter()
                .map(|axis| axis.truncate().length())
                .fold(0.0f32, f32::max);
            let placement = &mut placements[m];
            placement.max_scale = if placement.nodes == 0 { scale } else { placement.max_scale.max(scale) };
            placement.nodes += 1;
        }
        Ok(placements)
    }

    /// Every primitive placed by the nodes of `scene` (`None`: the default scene, see
    /// [`Scene::roots`]) as a viewer draws it with no animation playing ([`Scene::posed_primitives`]:
    /// skinned ones posed by their joints), transformed to world space and merged, in node then
    /// primitive order. NORMAL, TEXCOORD_0 and TANGENT are kept when every primitive has them
    /// (TANGENT only with NORMAL); normals transform by the inverse transpose and are renormalised; a
    /// mirroring transform flips tangent handedness and triangle winding, so faces keep facing
    /// outwards.
    pub fn flatten(&self, scene: Option<usize>) -> Result<Flattened, SceneError> {
        let posed = self.posed_primitives(scene)?;
        let primitives = || posed.iter().map(|(p, w)| (p.as_ref(), *w));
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
            out.dropped.push("skins (the pose drawn with no animation playing is kept)".into());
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
    // The identity leaves the values as read, not renormalised: the streaming reader does the same,
    // so that both give an unplaced mesh bit for bit alike.
    let identity = world == Mat4::IDENTITY;
    let base = out.positions.len() as u32;
    let linear = Mat3::from_mat4(world);
    let normal_matrix = linear.inverse().transpose();
    let mirrored = linear.determinant() < 0.0;
    out.positions
        .extend(mesh.positions.iter().map(|&p| if identity { p } else { world.transform_point3(p) }));
    if let (Some(dst), Some(src)) = (&mut out.normals, &mesh.normals) {
        dst.extend(src.iter().map(|&n| if identity { n } else { (normal_matrix * n).normalize_or_zero() }));
    }
    if let (Some(dst), Some(src)) = (&mut out.uvs, &mesh.uvs) {
        dst.extend_from_slice(src);
    }
    if let (Some(dst), Some(src)) = (&mut out.tangents, &mesh.tangents) {
        let sign = if mirrored { -1.0 } else { 1.0 };
        dst.extend(src.iter().map(|&t| {
            if identity { t } else { (linear * t.truncate()).normalize_or_zero().extend(t.w * sign) }
        }));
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

/// `primitive` with every vertex moved by the blend of its joints' matrices ([`skin_vertices`]).
fn skinned(primitive: &Primitive, matrices: &[Mat4], indices: &[[u16; 4]], weights: &[Vec4]) -> Primitive {
    let mut out = primitive.clone();
    let mesh = &mut out.mesh;
    skin_vertices(
        &mut mesh.positions,
        mesh.normals.as_deref_mut(),
        mesh.tangents.as_deref_mut(),
        matrices,
        indices,
        weights,
    );
    out
}

/// Moves each vertex by the blend of its joints' matrices (linear blend skinning, glTF's): its
/// position, its normal (by the blend's inverse transpose, renormalised) and its tangent's direction.
/// `matrices` are the skin's joints' world matrices times their inverse bind matrices; vertex `i`
/// takes `joints[i]` (indices into `matrices`) with `weights[i]`. A joint index outside `matrices`
/// counts as the identity, as a renderer's unset joint would, and a vertex of zero weights stays
/// where it is. Every slice has one value per vertex.
pub fn skin_vertices(
    positions: &mut [Vec3],
    normals: Option<&mut [Vec3]>,
    tangents: Option<&mut [Vec4]>,
    matrices: &[Mat4],
    joints: &[[u16; 4]],
    weights: &[Vec4],
) {
    let blends: Vec<Mat4> = (joints.iter().zip(weights))
        .map(|(joints, weight)| {
            if *weight == Vec4::ZERO {
                return Mat4::IDENTITY;
            }
            (joints.iter().zip(weight.to_array()))
                .filter(|&(_, w)| w != 0.0)
                .map(|(&j, w)| matrices.get(j as usize).copied().unwrap_or(Mat4::IDENTITY) * w)
                .fold(Mat4::ZERO, |sum, m| sum + m)
        })
        .collect();
    for (p, blend) in positions.iter_mut().zip(&blends) {
        *p = blend.transform_point3(*p);
    }
    if let Some(normals) = normals {
        for (n, blend) in normals.iter_mut().zip(&blends) {
            *n = Mat3::from_mat4(*blend).inverse().transpose().mul_vec3(*n).normalize_or_zero();
        }
    }
    if let Some(tangents) = tangents {
        for (t, blend) in tangents.iter_mut().zip(&blends) {
            let turned = Mat3::from_mat4(*blend).mul_vec3(t.truncate()).normalize_or_zero();
            *t = turned.extend(t.w);
        }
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
