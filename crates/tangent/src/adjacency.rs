//! Vertex -> corner adjacency in compressed rows, the order every per-vertex sum and comparison follows:
//! the corners of a vertex in ascending corner order (corner `3 t + k` is corner k of triangle t), so
//! results do not depend on how rayon splits the work.

/// The corners of vertex `v` are `corners[offsets[v]..offsets[v + 1]]`, ascending.
pub(crate) struct CornersByVertex {
    offsets: Vec<usize>,
    corners: Vec<u32>,
}

impl CornersByVertex {
    /// Counting sort of the corners by vertex (two sequential passes over `indices`: at 1M triangles
    /// they cost less than the thread start-up of a parallel version would save). Corner ids are u32:
    /// meshes up to 1.4 billion triangles.
    pub(crate) fn new(vertex_count: usize, indices: &[u32]) -> CornersByVertex {
        let mut offsets = vec![0usize; vertex_count + 1];
        for &v in indices {
            offsets[v as usize + 1] += 1;
        }
        for v in 0..vertex_count {
            offsets[v + 1] += offsets[v];
        }
        let mut next = offsets[..vertex_count].to_vec();
        let mut corners = vec![0u32; indices.len()];
        for (corner, &v) in indices.iter().enumerate() {
            corners[next[v as usize]] = corner as u32;
            next[v as usize] += 1;
        }
        CornersByVertex { offsets, corners }
    }

    /// The corners of vertex `v`, ascending.
    pub(crate) fn of(&self, v: usize) -> &[u32] {
        &self.corners[self.offsets[v]..self.offsets[v + 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_are_grouped_by_vertex_in_ascending_order() {
        let adjacency = CornersByVertex::new(5, &[0, 1, 2, 2, 1, 3]);
        assert_eq!(adjacency.of(0), &[0]);
        assert_eq!(adjacency.of(1), &[1, 4]);
        assert_eq!(adjacency.of(2), &[2, 3]);
        assert_eq!(adjacency.of(3), &[5]);
        assert!(adjacency.of(4).is_empty());
    }
}
