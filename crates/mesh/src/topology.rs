//! Edge and component statistics: whether a surface is closed, manifold and in one piece decides what
//! the simplifier may do with its border and whether a bake can see it from both sides.

use crate::Mesh;

/// Counts over the undirected edges and the connected pieces of a mesh.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct TopologyStats {
    pub edges: usize,
    /// Edges used by exactly one triangle: the border of an open surface.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges used twice in the same direction: the two triangles disagree on orientation.
    pub inconsistently_oriented_edges: usize,
    /// Pieces connected through shared vertices.
    pub connected_components: usize,
}

impl TopologyStats {
    /// Closed and 2-manifold: every edge has exactly two triangles.
    pub fn is_closed_manifold(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0
    }
}

impl Mesh {
    /// Edge and component statistics. Sorts the 3T directed edges once, so it is O(T log T) with no hashing.
    pub fn topology(&self) -> TopologyStats {
        // Each directed edge packed as (min << 32 | max) << 1 | reversed, so one sort groups an edge's uses.
        let mut edges: Vec<u64> = Vec::with_capacity(self.indices.len());
        for t in self.triangles() {
            for k in 0..3 {
                let (a, b) = (t[k] as u64, t[(k + 1) % 3] as u64);
                if a != b {
                    edges.push(((a.min(b) << 32 | a.max(b)) << 1) | (a > b) as u64);
                }
            }
        }
        edges.sort_unstable();
        let mut stats = TopologyStats::default();
        let mut start = 0;
        while start < edges.len() {
            let key = edges[start] >> 1;
            let mut end = start;
            while end < edges.len() && edges[end] >> 1 == key {
                end += 1;
            }
            let uses = end - start;
            stats.edges += 1;
            match uses {
                1 => stats.boundary_edges += 1,
                2 if edges[start] & 1 == edges[start + 1] & 1 => stats.inconsistently_oriented_edges += 1,
                2 => {}
                _ => stats.non_manifold_edges += 1,
            }
            start = end;
        }
        stats.connected_components = self.connected_components().1;
        stats
    }

    /// The component of every vertex (`u32::MAX` for vertices no triangle uses) and the number of
    /// components, numbered in order of their first triangle.
    pub fn connected_components(&self) -> (Vec<u32>, usize) {
        let n = self.positions.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn find(parent: &mut [u32], mut v: u32) -> u32 {
            while parent[v as usize] != v {
                parent[v as usize] = parent[parent[v as usize] as usize];
                v = parent[v as usize];
            }
            v
        }
        for t in self.triangles() {
            for &v in &t[1..] {
                let (a, b) = (find(&mut parent, t[0]), find(&mut parent, v));
                // Linking the larger root under the smaller keeps the labels independent of edge order.
                parent[a.max(b) as usize] = a.min(b);
            }
        }
        let mut component = vec![u32::MAX; n];
        let mut label_of_root = vec![u32::MAX; n];
        let mut count = 0u32;
        for t in self.triangles() {
            for &v in &t {
                let root = find(&mut parent, v) as usize;
                if label_of_root[root] == u32::MAX {
                    label_of_root[root] = count;
                    count += 1;
                }
                component[v as usize] = label_of_root[root];
            }
        }
        (component, count as usize)
    }
}

#[cfg(test)]
mod tests {
    use crate::{Mesh, Vec3};

    fn tetrahedron() -> Mesh {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        Mesh::new(p, vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3])
    }

    #[test]
    fn tetrahedron_is_closed_and_manifold() {
        let s = tetrahedron().topology();
        assert_eq!((s.edges, s.boundary_edges, s.non_manifold_edges, s.connected_components), (6, 0, 0, 1));
        assert_eq!(s.inconsistently_oriented_edges, 0);
        assert!(s.is_closed_manifold());
    }

    #[test]
    fn open_fin_and_flipped_faces_are_counted() {
        let mut m = tetrahedron();
        m.indices.truncate(9); // remove a face: 3 boundary edges
        assert_eq!(m.topology().boundary_edges, 3);
        let mut m = tetrahedron();
        m.positions.push(Vec3::ONE);
        m.indices.extend_from_slice(&[0, 1, 4]); // a third face on edge 0-1
        assert_eq!(m.topology().non_manifold_edges, 1);
        let mut m = tetrahedron();
        m.indices.swap(0, 1); // flip one face
        assert_eq!(m.topology().inconsistently_oriented_edges, 3);
    }

    #[test]
    fn separate_pieces_are_separate_components() {
        let mut m = tetrahedron();
        let offset = m.positions.len() as u32;
        m.positions.extend([Vec3::ZERO, Vec3::X, Vec3::Y].map(|p| p + 5.0));
        m.indices.extend_from_slice(&[offset, offset + 1, offset + 2]);
        let (labels, count) = m.connected_components();
        assert_eq!(count, 2);
        assert_eq!(labels[0], 0);
        assert_eq!(labels[offset as usize], 1);
    }
}
