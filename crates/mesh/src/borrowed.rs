//! [`MeshRef`]: a mesh whose arrays belong to someone else (a caller's buffers, NumPy arrays), for the
//! stages that only read their input and so need not take a copy of it.

use crate::{Aabb, Mesh, Vec2, Vec3, Vec4};

/// A [`Mesh`] borrowed: the same fields, as slices. `From<&Mesh>` makes one of any mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshRef<'a> {
    pub positions: &'a [Vec3],
    /// Unit vertex normals, outwards.
    pub normals: Option<&'a [Vec3]>,
    /// TEXCOORD_0 in glTF's convention: (0, 0) is the top-left of the image, v grows downwards.
    pub uvs: Option<&'a [Vec2]>,
    /// Unit tangent along +u in xyz, handedness in w (+1 or -1): bitangent = w * cross(N, T).
    pub tangents: Option<&'a [Vec4]>,
    /// Three indices per triangle, counter-clockwise seen from the front.
    pub indices: &'a [u32],
}

impl<'a> From<&'a Mesh> for MeshRef<'a> {
    fn from(mesh: &'a Mesh) -> MeshRef<'a> {
        MeshRef {
            positions: &mesh.positions,
            normals: mesh.normals.as_deref(),
            uvs: mesh.uvs.as_deref(),
            tangents: mesh.tangents.as_deref(),
            indices: &mesh.indices,
        }
    }
}

impl MeshRef<'_> {
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions)
    }

    /// An owned copy.
    pub fn to_mesh(&self) -> Mesh {
        Mesh {
            positions: self.positions.to_vec(),
            normals: self.normals.map(<[Vec3]>::to_vec),
            uvs: self.uvs.map(<[Vec2]>::to_vec),
            tangents: self.tangents.map(<[Vec4]>::to_vec),
            indices: self.indices.to_vec(),
        }
    }
}
