//! What an atlas is worth, measured on the mesh alone (so it applies equally to UVs that came with the
//! input): charts, utilisation, stretch, flips, overlaps, padding.

use crate::gaps::chart_gaps;
use crate::raster::{EMPTY, rasterise_bands};
use crate::stretch::l2_stretch;
use lodbake_mesh::Mesh;

/// Quality figures of a mesh's UVs at a texture resolution (see [`measure_atlas`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AtlasQuality {
    /// Charts: connected pieces of the index buffer (seam vertices are split, so these are the UV islands).
    pub charts: usize,
    /// Fraction of the resolution² texels whose centre is covered by a triangle.
    pub utilisation: f64,
    /// Texels whose centre more than one triangle covers: charts overlapping or folding onto themselves.
    pub overlapping_texels: u64,
    /// Pairs of charts with triangles that intersect or touch.
    pub overlapping_chart_pairs: usize,
    /// Triangles with surface area whose UV winding is mirrored: clockwise in the upright image (u, 1 − v)
    /// while counter-clockwise seen from the front.
    pub flipped_triangles: usize,
    /// Triangles with surface area but zero UV area (left out of the stretch figures).
    pub degenerate_uv_triangles: usize,
    /// Sander et al.'s mesh L2 stretch: area-weighted RMS over triangles, normalised by the global scale
    /// so that 1.0 = every triangle isometric at one texel density.
    pub mean_l2_stretch: f64,
    /// Largest per-triangle L2 stretch, same normalisation.
    pub max_l2_stretch: f64,
    /// Smallest distance between triangles of two different charts, in texels (null with one chart).
    pub min_chart_gap_texels: Option<f64>,
    /// Smallest distance from a UV to the atlas border, in texels (negative when a UV is outside [0, 1]).
    pub min_border_gap_texels: f64,
}

/// What [`crate::build_atlas`] did and how good the result is.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AtlasReport {
    /// The input had UVs and no `force`: returned unchanged, only measured.
    pub passed_through: bool,
    /// The input's UVs were replaced (`force`).
    pub replaced_existing_uvs: bool,
    /// The input's tangents were removed: they belonged to the old UVs.
    pub tangents_dropped: bool,
    pub resolution: u32,
    pub padding_texels: u32,
    pub triangles: usize,
    pub vertices_before: usize,
    /// More than before by the seam vertices that were split.
    pub vertices_after: usize,
    /// The chart count uvunwrap reports (null when passed through); equals `quality.charts` unless a
    /// chart came out in several pieces.
    pub charts_reported_by_unwrapper: Option<usize>,
    pub quality: AtlasQuality,
    /// Wall time of `build_atlas`, measuring included.
    pub seconds: f64,
}

/// Measures the UVs of `mesh` as an atlas for a `resolution`² texture. A mesh without UVs measures as
/// all zeros. Deterministic: counts are integers and sums run in triangle order.
pub fn measure_atlas(mesh: &Mesh, resolution: u32) -> AtlasQuality {
    let Some(uvs) = mesh.uvs.as_deref() else {
        return AtlasQuality {
            charts: 0,
            utilisation: 0.0,
            overlapping_texels: 0,
            overlapping_chart_pairs: 0,
            flipped_triangles: 0,
            degenerate_uv_triangles: 0,
            mean_l2_stretch: 0.0,
            max_l2_stretch: 0.0,
            min_chart_gap_texels: None,
            min_border_gap_texels: 0.0,
        };
    };
    let (component_of_vertex, charts) = mesh.connected_components();
    let chart_of_triangle: Vec<u32> = mesh.triangles().map(|t| component_of_vertex[t[0] as usize]).collect();

    let bands = rasterise_bands(uvs, &mesh.indices, &chart_of_triangle, resolution, |band| {
        (band.labels.iter().filter(|&&l| l != EMPTY).count() as u64, band.overlapping_texels)
    });
    let (covered, overlapping_texels) = bands.into_iter().fold((0, 0), |s, b| (s.0 + b.0, s.1 + b.1));
    let gaps = chart_gaps(uvs, &mesh.indices, &chart_of_triangle, resolution);
    let stretch = l2_stretch(mesh, uvs);

    let flipped_triangles = mesh
        .triangles()
        .filter(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let [p, q, r] = t.map(|i| uvs[i as usize].as_dvec2());
            // With v down, counter-clockwise in the upright image is a negative (u, v) signed area.
            (b - a).cross(c - a) != glam::Vec3::ZERO && (q - p).perp_dot(r - p) > 0.0
        })
        .count();
    AtlasQuality {
        charts,
        utilisation: covered as f64 / (resolution as f64 * resolution as f64),
        overlapping_texels,
        overlapping_chart_pairs: gaps.overlapping_chart_pairs,
        flipped_triangles,
        degenerate_uv_triangles: stretch.degenerate_uv_triangles,
        mean_l2_stretch: stretch.mean_l2,
        max_l2_stretch: stretch.max_l2,
        min_chart_gap_texels: gaps.min_chart_gap_texels,
        min_border_gap_texels: gaps.min_border_gap_texels,
    }
}
