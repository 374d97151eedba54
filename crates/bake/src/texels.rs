//! Per-texel views of the low mesh that other stages and tests need besides the maps.

use crate::coverage::UvRaster;
use crate::surface::low_triangles;
use crate::{BakeError, SurfacePoint};
use glam::Vec2;
use lodbake_mesh::Mesh;

/// What a texel of a baked map holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[repr(u8)]
pub enum TexelCoverage {
    /// Beyond the padding: the clear value, flat normal (0.5, 0.5, 1.0) and zero height.
    Empty = 0,
    /// Outside every chart, within the padding: a copy of the nearest covered texel.
    Padding = 1,
    /// Overlapped by a low triangle in UV space: baked.
    Covered = 2,
}

/// For each texel of a `size` x `size` map (row-major, row 0 at the top), the low surface point and frame
/// at the texel centre ((i + 0.5) / size, (j + 0.5) / size), clamped onto the nearest triangle overlapping
/// the texel, or `None` where no triangle does. This is exactly where a 1-sample bake casts its ray, and
/// the frame that converts its tangent-space normals to object space.
pub fn texel_centre_points(low: &Mesh, size: u32) -> Result<Vec<Option<SurfacePoint>>, BakeError> {
    if size == 0 {
        return Err(BakeError::BadOption("size must be at least 1 texel".into()));
    }
    let triangles = low_triangles(low)?;
    let raster = UvRaster::new(&triangles, size);
    let mut points = vec![None; (size as usize).pow(2)];
    for tile in 0..raster.tiles_per_side().pow(2) {
        raster.for_each_covered_texel(tile, size, |i, j, texel_triangles| {
            let (t, b) = raster.locate(texel_triangles, Vec2::new(i as f32 + 0.5, j as f32 + 0.5));
            points[(j * size + i) as usize] = Some(triangles[t as usize].point(b));
        });
    }
    Ok(points)
}
