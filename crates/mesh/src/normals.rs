//! Vertex normals from face normals, for meshes that come without them (scans, most OBJ and PLY files)
//! and for meshes whose geometry a stage changed.

use crate::{Mesh, Vec3};

/// How the faces around a vertex are weighted when their normals are averaged.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum NormalWeighting {
    /// By triangle area: cheap, and right for uniformly tessellated surfaces.
    Area,
    /// By the corner angle at the vertex (Thürmer & Wüthrich 1998): independent of how the surface
    /// around the vertex is triangulated, which matters on simplified meshes with long thin triangles.
    #[default]
    Angle,
}

impl Mesh {
    /// Sets `normals` to the weighted average of the adjacent face normals. A vertex whose faces all have
    /// zero area gets +Z, so every normal is unit length; returns how many vertices needed that fallback.
    pub fn compute_normals(&mut self, weighting: NormalWeighting) -> usize {
        let mut sum = vec![Vec3::ZERO; self.positions.len()];
        for t in 0..self.triangle_count() {
            let tri = self.triangle(t);
            let p = self.triangle_positions(t);
            let cross = (p[1] - p[0]).cross(p[2] - p[0]);
            match weighting {
                NormalWeighting::Area => {
                    for &v in &tri {
                        sum[v as usize] += cross;
                    }
                }
                NormalWeighting::Angle => {
                    let Some(n) = cross.try_normalize() else {
                        continue;
                    };
                    for k in 0..3 {
                        let e1 = p[(k + 1) % 3] - p[k];
                        let e2 = p[(k + 2) % 3] - p[k];
                        sum[tri[k] as usize] += n * e1.angle_between(e2);
                    }
                }
            }
        }
        let mut fallbacks = 0;
        let normals = sum
            .into_iter()
            .map(|s| {
                s.try_normalize().unwrap_or_else(|| {
                    fallbacks += 1;
                    Vec3::Z
                })
            })
            .collect();
        self.normals = Some(normals);
        fallbacks
    }
}

#[cfg(test)]
mod tests {
    use crate::{Mesh, NormalWeighting, Vec3};

    /// A corner of a cube: three faces meeting at the origin, one of them split into two triangles.
    fn cube_corner() -> Mesh {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(1.0, 1.0, 0.0)];
        // z=0 face split in two (normal -Z), x=0 face (normal -X), y=0 face (normal -Y).
        Mesh::new(p, vec![0, 2, 4, 0, 4, 1, 0, 3, 2, 0, 1, 3])
    }

    #[test]
    fn angle_weighting_ignores_how_a_face_is_split() {
        let mut m = cube_corner();
        m.compute_normals(NormalWeighting::Angle);
        let n = m.normals.as_ref().unwrap()[0];
        assert!((n - Vec3::splat(-1.0).normalize()).length() < 1e-6, "{n}");
        // Area weighting counts the split face twice its area.
        m.compute_normals(NormalWeighting::Area);
        let n = m.normals.unwrap()[0];
        assert!((n - Vec3::new(-1.0, -1.0, -2.0).normalize()).length() < 1e-6, "{n}");
    }

    #[test]
    fn vertex_of_only_degenerate_faces_falls_back_to_z() {
        let mut m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], vec![0, 1, 2]);
        assert_eq!(m.compute_normals(NormalWeighting::Angle), 3);
        assert_eq!(m.normals.unwrap(), vec![Vec3::Z; 3]);
    }
}
