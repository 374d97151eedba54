//! lodbake-mesh: the one indexed triangle mesh type every lodbake stage passes along.
//!
//! In: positions, u32 triangle indices and optional per-vertex attributes (normals, glTF TEXCOORD_0 UVs,
//! tangents as xyz + handedness w), as loaded or generated, owned ([`Mesh`]) or borrowed ([`MeshRef`]). Out: the same mesh checked ([`Mesh::validate`]),
//! welded ([`Mesh::weld`]), with vertex normals ([`Mesh::compute_normals`]) and topology statistics
//! ([`Mesh::topology`]); and the exact closest point of a surface to a query ([`SurfaceIndex`]), which
//! the simplifier's fitting passes and the metrics' distances both measure with.
//!
//! Conventions are those of `docs/CONVENTIONS.md` (glTF's): right-handed, +Y up, counter-clockwise
//! front faces, UV origin at the top-left of the image, `B = w * cross(N, T)`.

mod borrowed;
mod closest_point;
mod normals;
mod point_triangle;
mod topology;
mod validate;
mod weld;

pub use borrowed::MeshRef;
pub use closest_point::{
    BoxTree, ClosestPoint, ClosestPoints, SearchScratch, SurfaceIndex, closest_in_tree,
    closest_in_tree_within,
};
pub use glam::{Vec2, Vec3, Vec4};
pub use normals::NormalWeighting;
pub use point_triangle::closest_point_barycentric;
pub use topology::TopologyStats;
pub use validate::{MeshError, ValidationReport};
pub use weld::{WeldOptions, WeldReport};

/// An indexed triangle mesh. Attribute vectors, when present, have one entry per position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, outwards.
    pub normals: Option<Vec<Vec3>>,
    /// TEXCOORD_0 in glTF's convention: (0, 0) is the top-left of the image, v grows downwards.
    pub uvs: Option<Vec<Vec2>>,
    /// Unit tangent along +u in xyz, handedness in w (+1 or -1): bitangent = w * cross(N, T).
    pub tangents: Option<Vec<Vec4>>,
    /// Three indices per triangle, counter-clockwise seen from the front.
    pub indices: Vec<u32>,
}

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// An empty box that any point grows.
    pub const EMPTY: Aabb = Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    pub fn from_points(points: &[Vec3]) -> Aabb {
        points.iter().fold(Aabb::EMPTY, |b, &p| Aabb { min: b.min.min(p), max: b.max.max(p) })
    }

    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// Length of the diagonal: the unit of every `_rel` figure in reports. 0 for an empty box.
    pub fn diagonal(&self) -> f32 {
        if self.is_empty() { 0.0 } else { (self.max - self.min).length() }
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
}

impl Mesh {
    /// A mesh with positions and indices only.
    pub fn new(positions: Vec<Vec3>, indices: Vec<u32>) -> Mesh {
        Mesh { positions, indices, ..Mesh::default() }
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The three vertex indices of triangle `t`.
    pub fn triangle(&self, t: usize) -> [u32; 3] {
        [self.indices[3 * t], self.indices[3 * t + 1], self.indices[3 * t + 2]]
    }

    /// The three corner positions of triangle `t`.
    pub fn triangle_positions(&self, t: usize) -> [Vec3; 3] {
        self.triangle(t).map(|i| self.positions[i as usize])
    }

    pub fn triangles(&self) -> impl ExactSizeIterator<Item = [u32; 3]> + '_ {
        self.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]])
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(&self.positions)
    }

    /// Total surface area.
    pub fn surface_area(&self) -> f64 {
        (0..self.triangle_count())
            .map(|t| {
                let [a, b, c] = self.triangle_positions(t);
                0.5 * (b - a).cross(c - a).length() as f64
            })
            .sum()
    }

    /// Names of the attributes present besides positions, in glTF's spelling.
    pub fn attribute_names(&self) -> Vec<&'static str> {
        let mut names = vec!["POSITION"];
        if self.normals.is_some() {
            names.push("NORMAL");
        }
        if self.uvs.is_some() {
            names.push("TEXCOORD_0");
        }
        if self.tangents.is_some() {
            names.push("TANGENT");
        }
        names
    }

    /// Keeps only the vertices that `keep` selects, renumbering indices. `keep[v]` must hold for every
    /// vertex a triangle uses.
    pub fn retain_vertices(&mut self, keep: &[bool]) {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut next = 0u32;
        for (v, &k) in keep.iter().enumerate() {
            if k {
                remap[v] = next;
                next += 1;
            }
        }
        compact(&mut self.positions, keep);
        if let Some(n) = &mut self.normals {
            compact(n, keep);
        }
        if let Some(uv) = &mut self.uvs {
            compact(uv, keep);
        }
        if let Some(t) = &mut self.tangents {
            compact(t, keep);
        }
        for i in &mut self.indices {
            *i = remap[*i as usize];
        }
    }

    /// Drops the vertices no triangle references. Returns how many were dropped.
    pub fn remove_unreferenced_vertices(&mut self) -> usize {
        let used = self.referenced_vertices();
        let dropped = used.iter().filter(|&&u| !u).count();
        if dropped > 0 {
            self.retain_vertices(&used);
        }
        dropped
    }

    /// [`Mesh::remove_unreferenced_vertices`], dropping the same entries of `origins` (one value per
    /// vertex, such as the input vertex each came from), so that they still match the vertices.
    pub fn remove_unreferenced_vertices_traced(&mut self, origins: &mut Vec<u32>) -> usize {
        let used = self.referenced_vertices();
        let dropped = used.iter().filter(|&&u| !u).count();
        if dropped > 0 {
            self.retain_vertices(&used);
            compact(origins, &used);
        }
        dropped
    }

    /// Whether each vertex is used by a triangle.
    fn referenced_vertices(&self) -> Vec<bool> {
        let mut used = vec![false; self.positions.len()];
        for &i in &self.indices {
            used[i as usize] = true;
        }
        used
    }
}

/// Keeps the values whose `keep` entry is set, in order.
pub(crate) fn compact<T: Copy>(values: &mut Vec<T>, keep: &[bool]) {
    let mut i = 0;
    values.retain(|_| {
        i += 1;
        keep[i - 1]
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_and_counts_of_a_triangle() {
        let m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.bounds().max, Vec3::new(1.0, 1.0, 0.0));
        assert!((m.bounds().diagonal() - 2f32.sqrt()).abs() < 1e-6);
        assert!((m.surface_area() - 0.5).abs() < 1e-9);
        assert!(Aabb::EMPTY.is_empty());
        assert_eq!(Aabb::EMPTY.diagonal(), 0.0);
    }

    #[test]
    fn unreferenced_vertices_are_dropped_and_indices_renumbered() {
        let mut m = Mesh::new(vec![Vec3::Z, Vec3::ZERO, Vec3::X, Vec3::Y], vec![1, 2, 3]);
        m.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE]);
        assert_eq!(m.remove_unreferenced_vertices(), 1);
        assert_eq!(m.indices, vec![0, 1, 2]);
        assert_eq!(m.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(m.uvs.unwrap(), vec![Vec2::X, Vec2::Y, Vec2::ONE]);
    }
}
