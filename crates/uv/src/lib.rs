//! lodbake-uv: a texture atlas for a low-poly mesh that has no UVs.
//!
//! In: a [`Mesh`] (positions and triangles; normals optional), usually the few hundred to few thousand
//! triangles the simplifier produced, and [`AtlasOptions`] (texture resolution, padding). Out: the same
//! surface with `uvs` set, cut into charts that are flattened with low distortion and packed into
//! [0, 1]² so that charts are at least `padding_texels` apart and from the border, plus an
//! [`AtlasReport`] that measures the result (chart count, texel utilisation, L2 stretch, flipped
//! triangles, overlaps, padding achieved).
//!
//! Charting (region growing in a normal cone), flattening (LSCM then as-rigid-as-possible) and shape
//! packing are done by the `uvunwrap` crate ([`unwrap`]); this crate fits its output to lodbake's
//! conventions and measures it independently ([`measure_atlas`]): the goals are checked on our own
//! figures, not on the ones the unwrapper reports about itself.
//!
//! Conventions (`docs/CONVENTIONS.md`): UV (0, 0) is the top-left of the image, v grows downwards.
//! **Orientation**: every triangle that is counter-clockwise seen from its front is counter-clockwise in
//! the upright image, i.e. in (u, 1 − v). So UVs are never mirrored: ∂p/∂u × ∂p/∂(−v) points along the
//! front normal and MikkTSpace fed (u, 1 − v) gives handedness w = +1 everywhere. In raw glTF (u, v),
//! with v down, such a triangle has negative signed area.
//!
//! Vertices on chart seams are split (one vertex per chart; position and normal copied), so each chart
//! is a connected component of the output's index buffer. Tangents of the input are dropped when UVs are
//! rebuilt, since they no longer match (the report says so).

mod gaps;
mod preview;
mod raster;
mod report;
mod stretch;
mod unwrap;

pub use lodbake_mesh::{Mesh, MeshError, Vec2, Vec3};
pub use preview::draw_preview;
pub use report::{AtlasQuality, AtlasReport, measure_atlas};

/// How [`build_atlas`] sizes and spaces the charts.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct AtlasOptions {
    /// Width and height of the texture the atlas is laid out for, in texels. Padding and utilisation are
    /// measured at this resolution. Default 2048.
    pub resolution: u32,
    /// Empty texels kept between any two charts and between a chart and the atlas border, so that
    /// bilinear filtering, mip levels and the baker's dilation do not bleed one chart into another.
    /// Must be less than `resolution / 4`. Default 8.
    pub padding_texels: u32,
    /// Rebuild the UVs of a mesh that already has some. Default false: such a mesh passes through
    /// unchanged (its UVs are still measured).
    pub force: bool,
    /// Largest angle between a triangle's normal and its chart's mean normal, in degrees, in (0, 90).
    /// Smaller gives flatter charts (less stretch) but more seams. Default 70 (uvunwrap's and xatlas's
    /// default).
    pub max_chart_angle_deg: f32,
}

impl Default for AtlasOptions {
    fn default() -> Self {
        AtlasOptions { resolution: 2048, padding_texels: 8, force: false, max_chart_angle_deg: 70.0 }
    }
}

/// Input [`build_atlas`] cannot work with. Messages are one line, for the caller to prefix with a file
/// name.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AtlasError {
    #[error(transparent)]
    InvalidMesh(#[from] MeshError),
    #[error("resolution must be at least 1 texel")]
    ZeroResolution,
    #[error(
        "padding of {padding} texels is too large for a {resolution}-texel atlas (must be < resolution / 4)"
    )]
    PaddingTooLarge { padding: u32, resolution: u32 },
    #[error("max chart angle {0} deg is not in (0, 90)")]
    ChartAngle(f32),
    #[error("the charts do not fit one {resolution}x{resolution} atlas with {padding}-texel padding")]
    DoesNotFit { resolution: u32, padding: u32 },
    #[error("unwrapping failed: {0}")]
    Unwrap(String),
}

/// Gives `mesh` an atlas: charts, flattened and packed into [0, 1]² for `options.resolution`.
///
/// A mesh with UVs is returned unchanged unless `options.force`. The output has the input's triangles in
/// the input's order; seam vertices are duplicated with their position and normal.
pub fn build_atlas(mesh: &Mesh, options: &AtlasOptions) -> Result<(Mesh, AtlasReport), AtlasError> {
    let started = std::time::Instant::now();
    mesh.validate()?;
    if options.resolution == 0 {
        return Err(AtlasError::ZeroResolution);
    }
    if options.padding_texels as u64 * 4 >= options.resolution as u64 {
        return Err(AtlasError::PaddingTooLarge {
            padding: options.padding_texels,
            resolution: options.resolution,
        });
    }
    if !(options.max_chart_angle_deg > 0.0 && options.max_chart_angle_deg < 90.0) {
        return Err(AtlasError::ChartAngle(options.max_chart_angle_deg));
    }
    let passed_through = mesh.uvs.is_some() && !options.force;
    let (out, charts_reported_by_unwrapper) = if passed_through {
        (mesh.clone(), None)
    } else {
        let (out, charts) = unwrap::unwrap(mesh, options)?;
        (out, Some(charts))
    };
    let quality = measure_atlas(&out, options.resolution);
    let report = AtlasReport {
        passed_through,
        replaced_existing_uvs: !passed_through && mesh.uvs.is_some(),
        tangents_dropped: !passed_through && mesh.tangents.is_some(),
        resolution: options.resolution,
        padding_texels: options.padding_texels,
        triangles: out.triangle_count(),
        vertices_before: mesh.vertex_count(),
        vertices_after: out.vertex_count(),
        charts_reported_by_unwrapper,
        quality,
        seconds: started.elapsed().as_secs_f64(),
    };
    Ok((out, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> Mesh {
        Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y], vec![0, 1, 2, 0, 2, 3])
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let o = AtlasOptions::default();
        assert_eq!(build_atlas(&Mesh::default(), &o).unwrap_err(), AtlasError::InvalidMesh(MeshError::Empty));
        let mut nan = quad();
        nan.positions[1].x = f32::NAN;
        assert!(matches!(build_atlas(&nan, &o), Err(AtlasError::InvalidMesh(MeshError::NonFinite { .. }))));
        let zero = AtlasOptions { resolution: 0, ..o };
        assert_eq!(build_atlas(&quad(), &zero).unwrap_err(), AtlasError::ZeroResolution);
        let padded = AtlasOptions { resolution: 64, padding_texels: 16, ..o };
        let err = build_atlas(&quad(), &padded).unwrap_err();
        assert_eq!(err, AtlasError::PaddingTooLarge { padding: 16, resolution: 64 });
        assert!(err.to_string().contains("16 texels"), "{err}");
        let angle = AtlasOptions { max_chart_angle_deg: 90.0, ..o };
        assert_eq!(build_atlas(&quad(), &angle).unwrap_err(), AtlasError::ChartAngle(90.0));
    }

    #[test]
    fn existing_uvs_pass_through_unless_forced() {
        let mut m = quad();
        m.uvs =
            Some(vec![Vec2::new(0.1, 0.9), Vec2::new(0.9, 0.9), Vec2::new(0.9, 0.1), Vec2::new(0.1, 0.1)]);
        let (out, report) = build_atlas(&m, &AtlasOptions::default()).unwrap();
        assert_eq!(out, m);
        assert!(report.passed_through && !report.replaced_existing_uvs);
        assert_eq!(report.quality.charts, 1);
        let (out, report) = build_atlas(&m, &AtlasOptions { force: true, ..Default::default() }).unwrap();
        assert!(!report.passed_through && report.replaced_existing_uvs);
        assert_ne!(out.uvs, m.uvs);
    }

    /// A flat unit square is one chart and maps isometrically: the whole atlas, less the padding.
    #[test]
    fn flat_square_is_one_unstretched_chart_inside_the_padding() {
        let o = AtlasOptions { resolution: 256, padding_texels: 8, ..Default::default() };
        let (out, r) = build_atlas(&quad(), &o).unwrap();
        let q = &r.quality;
        assert_eq!((q.charts, r.charts_reported_by_unwrapper, q.flipped_triangles), (1, Some(1), 0));
        assert!((q.mean_l2_stretch - 1.0).abs() < 1e-4 && (q.max_l2_stretch - 1.0).abs() < 1e-4, "{q:?}");
        assert!(q.min_border_gap_texels >= 8.0 - 1e-3, "{q:?}");
        // A square fits the square atlas: about (256 - 16)² of 256² texels.
        assert!(q.utilisation > 0.8 && q.utilisation <= (240.0f64 / 256.0).powi(2) + 0.01, "{q:?}");
        assert_eq!(out.positions.len(), 4);
    }
}
