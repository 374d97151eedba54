//! MikkTSpace tangents through `bevy_mikktspace` (a byte-identical port of Mikkelsen's reference code,
//! which glTF viewers, Blender and engines decode with), one per triangle corner.
//!
//! MikkTSpace builds its bitangent along +v of the UVs it is given, with v upwards; glTF's v grows
//! downwards, so it is fed (u, 1 - v): B then points to decreasing glTF v and w has glTF's sign
//! (fed raw glTF UVs, every w would flip: CONVENTIONS.md).

use crate::TangentError;
use crate::frame::fallback_tangent;
use crate::split::CornerTangents;
use glam::{Vec2, Vec3, Vec4};

/// The mesh as bevy_mikktspace reads it, and where it writes back.
struct MikkGeometry<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    uvs: &'a [Vec2],
    indices: &'a [u32],
    corners: CornerTangents,
}

impl MikkGeometry<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.indices[3 * face + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for MikkGeometry<'_> {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.vertex(face, vert)].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let uv = self.uvs[self.vertex(face, vert)];
        [uv.x, 1.0 - uv.y]
    }

    /// MikkTSpace leaves no tangent (`None`), or a zero one, at the corners of zero-area triangles that
    /// have no usable neighbour: those get the fallback frame.
    fn set_tangent(&mut self, tangent: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        let corner = 3 * face + vert;
        let encoded = tangent.map(|t| Vec4::from_array(t.tangent_encoded()));
        match encoded.filter(|t| t.truncate().length_squared() > 0.0) {
            Some(t) => self.corners.tangents[corner] = t,
            None => {
                self.corners.tangents[corner] = fallback_tangent(self.normals[self.vertex(face, vert)]);
                self.corners.fallback[corner] = true;
            }
        }
    }
}

/// bevy_mikktspace's tangent (xyz) and handedness (w = +1 / -1) of every corner `3 t + k`.
pub(crate) fn mikktspace_corner_tangents(
    positions: &[Vec3],
    normals: &[Vec3],
    uvs: &[Vec2],
    indices: &[u32],
) -> Result<CornerTangents, TangentError> {
    let corners =
        CornerTangents { tangents: vec![Vec4::ZERO; indices.len()], fallback: vec![false; indices.len()] };
    let mut geometry = MikkGeometry { positions, normals, uvs, indices, corners };
    bevy_mikktspace::generate_tangents(&mut geometry)
        .map_err(|e| TangentError::MikkTSpace(format!("{e:?}")))?;
    Ok(geometry.corners)
}
