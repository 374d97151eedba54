//! Welding: merging vertices that sit at the same place, so that a mesh exported with split vertices
//! becomes one connected surface (meshoptimizer's simplifier cannot collapse across a split).
//!
//! Equality is decided by meshoptimizer's `generateVertexRemapMulti` over a key stream, so the first
//! occurrence of each group survives and the result does not depend on hash order.

use crate::{Mesh, compact};
use meshopt::VertexStream;

/// How [`Mesh::weld`] decides that two vertices are one.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WeldOptions {
    /// Positions are snapped to a grid of this cell size (object units) before comparison; 0 compares
    /// them exactly. Two points closer than `tolerance` but in neighbouring cells stay apart: the grid
    /// keeps welding a single deterministic pass.
    pub tolerance: f32,
    /// Merge only vertices whose normals, UVs and tangents are also bit-identical (keeps UV seams and
    /// hard edges). When false, positions alone decide and the first vertex's attributes win; the
    /// report counts the vertices whose attributes were lost that way.
    pub keep_attribute_seams: bool,
}

impl Default for WeldOptions {
    fn default() -> Self {
        WeldOptions { tolerance: 0.0, keep_attribute_seams: true }
    }
}

/// What [`Mesh::weld`] did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct WeldReport {
    pub tolerance_object_units: f32,
    pub vertices_before: usize,
    pub vertices_after: usize,
    /// Merged vertices whose attributes differed from the survivor's (only with
    /// `keep_attribute_seams: false`).
    pub attributes_discarded: usize,
    /// Triangles that collapsed to a repeated index and were removed.
    pub triangles_collapsed: usize,
}

impl Mesh {
    /// Merges coincident vertices, removes the triangles that collapse and the vertices left unused.
    pub fn weld(&mut self, options: WeldOptions) -> WeldReport {
        self.weld_traced(options, None).0
    }

    /// [`Mesh::weld`] that also keeps apart vertices whose `seam_keys` differ (one per vertex: what a
    /// caller holds outside the mesh, such as colours or skin weights, reduced to a key, so that its
    /// seams survive as UV seams do), and returns for each vertex left the index it had before.
    /// `seam_keys` must have one entry per vertex.
    pub fn weld_traced(&mut self, options: WeldOptions, seam_keys: Option<&[u32]>) -> (WeldReport, Vec<u32>) {
        let vertices_before = self.positions.len();
        let mut origins: Vec<u32> = (0..vertices_before as u32).collect();
        let keys: Vec<[u32; 3]> = if options.tolerance > 0.0 {
            let inv = 1.0 / options.tolerance as f64;
            self.positions
                .iter()
                .map(|p| p.to_array().map(|x| ((x as f64 * inv).round() as i64) as u32))
                .collect()
        } else {
            // +0.0 turns -0.0 into 0.0, which compares equal but has other bits.
            self.positions.iter().map(|p| p.to_array().map(|x| (x + 0.0).to_bits())).collect()
        };
        let mut streams = vec![VertexStream::new(keys.as_ptr())];
        if options.keep_attribute_seams {
            if let Some(n) = &self.normals {
                streams.push(VertexStream::new(n.as_ptr()));
            }
            if let Some(uv) = &self.uvs {
                streams.push(VertexStream::new(uv.as_ptr()));
            }
            if let Some(t) = &self.tangents {
                streams.push(VertexStream::new(t.as_ptr()));
            }
        }
        if let Some(seams) = seam_keys {
            assert_eq!(seams.len(), vertices_before, "one seam key per vertex");
            streams.push(VertexStream::new(seams.as_ptr()));
        }
        let (unique, remap) = meshopt::generate_vertex_remap_multi(vertices_before, &streams, None);
        if unique == vertices_before {
            // Nothing merges, so no index changes and no triangle can collapse: skip the rewrite, which
            // is most of the cost on a 4M-triangle mesh that is already welded.
            self.remove_unreferenced_vertices_traced(&mut origins);
            let report = WeldReport {
                tolerance_object_units: options.tolerance,
                vertices_before,
                vertices_after: self.positions.len(),
                ..WeldReport::default()
            };
            return (report, origins);
        }

        let mut first = vec![u32::MAX; unique];
        let mut attributes_discarded = 0;
        for (v, &r) in remap.iter().enumerate() {
            let survivor = &mut first[r as usize];
            if *survivor == u32::MAX {
                *survivor = v as u32;
            } else if !options.keep_attribute_seams && !self.same_attributes(*survivor as usize, v) {
                attributes_discarded += 1;
            }
        }
        let keep: Vec<bool> = remap.iter().enumerate().map(|(v, &r)| first[r as usize] == v as u32).collect();
        for i in &mut self.indices {
            *i = first[remap[*i as usize] as usize];
        }
        let triangles_before = self.triangle_count();
        let mut kept = Vec::with_capacity(self.indices.len());
        for t in self.indices.chunks_exact(3) {
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                kept.extend_from_slice(t);
            }
        }
        self.indices = kept;
        self.retain_vertices(&keep);
        compact(&mut origins, &keep);
        self.remove_unreferenced_vertices_traced(&mut origins);
        let report = WeldReport {
            tolerance_object_units: options.tolerance,
            vertices_before,
            vertices_after: self.positions.len(),
            attributes_discarded,
            triangles_collapsed: triangles_before - self.triangle_count(),
        };
        (report, origins)
    }

    fn same_attributes(&self, a: usize, b: usize) -> bool {
        self.normals.as_ref().is_none_or(|n| n[a] == n[b])
            && self.uvs.as_ref().is_none_or(|uv| uv[a] == uv[b])
            && self.tangents.as_ref().is_none_or(|t| t[a] == t[b])
    }
}

#[cfg(test)]
mod tests {
    use crate::{Mesh, Vec2, Vec3, WeldOptions};

    /// Two triangles of a quad, exported with split vertices along the shared diagonal.
    fn split_quad() -> Mesh {
        let p =
            [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let mut m = Mesh::new(p.to_vec(), vec![0, 1, 2, 3, 4, 5]);
        m.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::ZERO, Vec2::new(0.5, 0.5), Vec2::Y]);
        m
    }

    #[test]
    fn exact_weld_keeps_uv_seams() {
        let mut m = split_quad();
        let r = m.weld(WeldOptions::default());
        // (0,0,0) shares its UV and merges; (1,1,0) has two UVs and stays split.
        assert_eq!((r.vertices_before, r.vertices_after, r.attributes_discarded), (6, 5, 0));
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.indices[3], 0);
    }

    #[test]
    fn position_weld_reports_lost_attributes() {
        let mut m = split_quad();
        let r = m.weld(WeldOptions { keep_attribute_seams: false, ..Default::default() });
        assert_eq!((r.vertices_after, r.attributes_discarded), (4, 1));
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
    }

    #[test]
    fn tolerance_merges_near_vertices_and_drops_collapsed_triangles() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1e-5, 0.0, 0.0), Vec3::new(0.0, 1.0, 1e-5)];
        let mut m = Mesh::new(p, vec![0, 1, 2, 3, 1, 4, 0, 3, 2]);
        let exact = m.clone().weld(WeldOptions::default());
        assert_eq!(exact.vertices_after, 5);
        let r = m.weld(WeldOptions { tolerance: 1e-3, keep_attribute_seams: true });
        assert_eq!((r.vertices_after, r.triangles_collapsed), (3, 1));
        assert_eq!(m.indices, vec![0, 1, 2, 0, 1, 2]);
    }

    #[test]
    fn seam_keys_keep_vertices_apart_and_origins_name_the_survivors() {
        let mut m = split_quad();
        m.uvs = None;
        // Positions alone merge (0,0,0) and (1,1,0); the key keeps vertex 4 (at (1,1,0)) apart.
        let (r, origins) = m.weld_traced(WeldOptions::default(), Some(&[0, 0, 0, 0, 1, 0]));
        assert_eq!(r.vertices_after, 5);
        assert_eq!(origins, vec![0, 1, 2, 4, 5]);
        assert_eq!(m.indices, vec![0, 1, 2, 0, 3, 4]);
    }

    #[test]
    fn negative_zero_welds_with_zero() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(-0.0, 0.0, 0.0), Vec3::Z];
        let mut m = Mesh::new(p, vec![0, 1, 2, 3, 2, 4]);
        assert_eq!(m.weld(WeldOptions::default()).vertices_after, 4);
    }
}
