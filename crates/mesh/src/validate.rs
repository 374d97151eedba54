//! Structural checks: what makes a mesh unusable is an error, what a stage can live with is counted.

use crate::{Mesh, MeshRef};
use rayon::prelude::*;

/// A mesh no stage can work on. Messages are one line and say what is wrong, for the caller to prefix
/// with the file name.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshError {
    #[error("index count {0} is not a multiple of 3")]
    IndexCountNotTriangles(usize),
    #[error("triangle {triangle} uses vertex {index}, but there are only {vertex_count} vertices")]
    IndexOutOfRange { triangle: usize, index: u32, vertex_count: usize },
    #[error("{attribute} has {len} values for {vertex_count} vertices")]
    AttributeLength { attribute: &'static str, len: usize, vertex_count: usize },
    #[error("{attribute} of vertex {vertex} is not finite ({value})")]
    NonFinite { attribute: &'static str, vertex: usize, value: String },
    #[error("the mesh has no triangles")]
    Empty,
    #[error("all {0} triangles are degenerate (zero area)")]
    AllDegenerate(usize),
}

/// What [`Mesh::validate`] counted on a usable mesh.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ValidationReport {
    pub vertices: usize,
    pub triangles: usize,
    /// Triangles with a repeated index or zero area.
    pub degenerate_triangles: usize,
    /// Triangles using the same three vertices as an earlier one, in any order.
    pub duplicate_triangles: usize,
    /// Vertices no triangle uses.
    pub unreferenced_vertices: usize,
}

impl MeshRef<'_> {
    /// [`Mesh::check_structure`] of a borrowed mesh.
    pub fn check_structure(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        if !self.indices.len().is_multiple_of(3) {
            return Err(MeshError::IndexCountNotTriangles(self.indices.len()));
        }
        if self.indices.is_empty() {
            return Err(MeshError::Empty);
        }
        let check_len = |attribute, len| {
            if len != n {
                Err(MeshError::AttributeLength { attribute, len, vertex_count: n })
            } else {
                Ok(())
            }
        };
        if let Some(v) = self.normals {
            check_len("NORMAL", v.len())?;
        }
        if let Some(v) = self.uvs {
            check_len("TEXCOORD_0", v.len())?;
        }
        if let Some(v) = self.tangents {
            check_len("TANGENT", v.len())?;
        }
        check_finite("POSITION", self.positions, |p| p.is_finite())?;
        if let Some(v) = self.normals {
            check_finite("NORMAL", v, |n| n.is_finite())?;
        }
        if let Some(v) = self.uvs {
            check_finite("TEXCOORD_0", v, |uv| uv.is_finite())?;
        }
        if let Some(v) = self.tangents {
            check_finite("TANGENT", v, |t| t.is_finite())?;
        }
        if let Some(corner) = self.indices.iter().position(|&i| i as usize >= n) {
            let index = self.indices[corner];
            return Err(MeshError::IndexOutOfRange { triangle: corner / 3, index, vertex_count: n });
        }
        Ok(())
    }
}

impl Mesh {
    /// The O(n) part of [`Mesh::validate`]: index count and range, attribute lengths, finite values.
    /// For stages that need a usable mesh but not the counts (which cost a sort of every triangle).
    pub fn check_structure(&self) -> Result<(), MeshError> {
        MeshRef::from(self).check_structure()
    }

    /// [`Mesh::check_structure`], then that some triangle has an area (what [`Mesh::validate`] refuses
    /// as [`MeshError::AllDegenerate`]), without its counts: for stages that need a surface. On every
    /// core, and stops at the first such triangle.
    pub fn check_surface(&self) -> Result<(), MeshError> {
        self.check_structure()?;
        let triangles = self.triangle_count();
        if (0..triangles).into_par_iter().all(|t| self.is_degenerate(t)) {
            return Err(MeshError::AllDegenerate(triangles));
        }
        Ok(())
    }

    /// Whether triangle `t` repeats a vertex or has zero area.
    fn is_degenerate(&self, t: usize) -> bool {
        let tri = self.triangle(t);
        let [a, b, c] = self.triangle_positions(t);
        tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || (b - a).cross(c - a) == glam::Vec3::ZERO
    }

    /// [`Mesh::check_structure`], then counts degenerate and duplicate triangles and unused vertices.
    /// A mesh whose triangles are all degenerate is an error: nothing downstream can use it.
    pub fn validate(&self) -> Result<ValidationReport, MeshError> {
        self.check_structure()?;
        let n = self.positions.len();
        let mut report =
            ValidationReport { vertices: n, triangles: self.triangle_count(), ..Default::default() };
        let mut used = vec![false; n];
        let mut sorted_triangles = Vec::with_capacity(self.triangle_count());
        for (t, tri) in self.triangles().enumerate() {
            for &i in &tri {
                used[i as usize] = true;
            }
            if self.is_degenerate(t) {
                report.degenerate_triangles += 1;
            }
            let mut key = tri;
            key.sort_unstable();
            sorted_triangles.push((key[0] as u128) << 64 | (key[1] as u128) << 32 | key[2] as u128);
        }
        // On every core: at 16M triangles the sort was a third of reading the file.
        sorted_triangles.par_sort_unstable();
        report.duplicate_triangles = sorted_triangles.windows(2).filter(|w| w[0] == w[1]).count();
        report.unreferenced_vertices = used.iter().filter(|&&u| !u).count();
        if report.degenerate_triangles == report.triangles {
            return Err(MeshError::AllDegenerate(report.triangles));
        }
        Ok(report)
    }

    /// Removes triangles with a repeated index or zero area. Returns how many were removed.
    pub fn remove_degenerate_triangles(&mut self) -> usize {
        let before = self.triangle_count();
        let positions = &self.positions;
        let mut kept = Vec::with_capacity(self.indices.len());
        for tri in self.indices.chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| positions[i as usize]);
            let repeated = tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
            if !repeated && (b - a).cross(c - a) != glam::Vec3::ZERO {
                kept.extend_from_slice(tri);
            }
        }
        self.indices = kept;
        before - self.triangle_count()
    }
}

fn check_finite<T: std::fmt::Debug>(
    attribute: &'static str,
    values: &[T],
    is_finite: impl Fn(&T) -> bool,
) -> Result<(), MeshError> {
    match values.iter().position(|v| !is_finite(v)) {
        Some(vertex) => {
            Err(MeshError::NonFinite { attribute, vertex, value: format!("{:?}", values[vertex]) })
        }
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use crate::{Mesh, MeshError, Vec3};

    fn quad() -> Mesh {
        Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y], vec![0, 1, 2, 0, 2, 3])
    }

    #[test]
    fn valid_quad_has_nothing_to_report() {
        let r = quad().validate().unwrap();
        assert_eq!((r.vertices, r.triangles, r.degenerate_triangles, r.duplicate_triangles), (4, 2, 0, 0));
    }

    #[test]
    fn degenerate_and_duplicate_triangles_are_counted() {
        let mut m = quad();
        m.indices.extend_from_slice(&[0, 0, 1, 2, 0, 1, 0, 1, 3]);
        m.positions[3] = Vec3::new(2.0, 0.0, 0.0); // 0,1,3 collinear now
        let r = m.validate().unwrap();
        assert_eq!(r.degenerate_triangles, 2); // 0,0,1 repeats an index; 0,1,3 is collinear
        assert_eq!(r.duplicate_triangles, 1); // 2,0,1 repeats 0,1,2
        assert_eq!(m.remove_degenerate_triangles(), 2);
        assert_eq!(m.triangle_count(), 3);
    }

    #[test]
    fn errors_name_the_problem() {
        let mut m = quad();
        m.indices[4] = 9;
        assert_eq!(m.validate(), Err(MeshError::IndexOutOfRange { triangle: 1, index: 9, vertex_count: 4 }));
        let mut m = quad();
        m.positions[2].y = f32::NAN;
        assert!(matches!(m.validate(), Err(MeshError::NonFinite { attribute: "POSITION", vertex: 2, .. })));
        let mut m = quad();
        m.indices.pop();
        assert_eq!(m.validate(), Err(MeshError::IndexCountNotTriangles(5)));
        let mut m = quad();
        m.uvs = Some(vec![]);
        assert!(matches!(m.validate(), Err(MeshError::AttributeLength { attribute: "TEXCOORD_0", .. })));
        assert_eq!(Mesh::default().validate(), Err(MeshError::Empty));
        let m = Mesh::new(vec![Vec3::ZERO; 3], vec![0, 1, 2]);
        assert_eq!(m.validate(), Err(MeshError::AllDegenerate(1)));
    }

    /// `check_surface` refuses what `validate` refuses, without counting.
    #[test]
    fn check_surface_needs_one_triangle_with_an_area() {
        let mut m = quad();
        m.positions[3] = Vec3::new(2.0, 0.0, 0.0);
        m.indices = vec![0, 0, 1, 0, 1, 3];
        assert_eq!(m.check_surface(), Err(MeshError::AllDegenerate(2)));
        assert_eq!(m.check_surface(), m.validate().map(|_| ()));
        m.indices.extend([0, 1, 2]);
        assert_eq!(m.check_surface(), Ok(()));
        m.indices[7] = 9;
        assert_eq!(
            m.check_surface(),
            Err(MeshError::IndexOutOfRange { triangle: 2, index: 9, vertex_count: 4 })
        );
    }
}
