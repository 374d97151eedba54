//! Charting, flattening and packing, by `uvunwrap` (xatlas-like: region growing in a normal cone,
//! LSCM + ARAP with split-and-retry until no triangle flips or overlaps, rasterised shape packing with
//! 90° rotations), fitted to lodbake's atlas frame.
//!
//! uvunwrap keeps `2 q` texels between charts and `q` from its page border. With q = ⌈p / 2⌉ and its page
//! inset by ⌊p / 2⌋ texels into ours, charts end up ≥ p apart and ≥ p from our border without spending
//! 2 p between charts.
//!
//! uvunwrap packs on a texel grid and bisects the density, re-rasterising every chart at each trial, so
//! packing time grows with the page area. It packs on a grid of `cell` × `cell` texels instead, with
//! `cell` a power of two that divides q (so the padding stays exact in texels) while the page keeps at
//! least [`MIN_PACKING_CELLS`] cells: on the 500-triangle bumpy sphere at 2048 texels, packing in 4-texel
//! cells took the unwrap from 165 ms to 45 ms with utilisation 0.620 → 0.621 (release, `cargo bench`).

use crate::{AtlasError, AtlasOptions};
use lodbake_mesh::{Mesh, Vec2};

/// Fewest packing cells across the page: below this the cell rounding of chart outlines costs
/// utilisation.
const MIN_PACKING_CELLS: u32 = 256;

/// The mesh with its atlas (seam vertices split) and uvunwrap's own chart count.
pub(crate) fn unwrap(mesh: &Mesh, options: &AtlasOptions) -> Result<(Mesh, usize), AtlasError> {
    let resolution = options.resolution;
    let half_padding = options.padding_texels.div_ceil(2);
    let inset = options.padding_texels / 2;
    let page_size = resolution - 2 * inset;
    let mut cell = 1;
    while half_padding.is_multiple_of(2 * cell) && page_size / (2 * cell) >= MIN_PACKING_CELLS {
        cell *= 2;
    }

    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let input = uvunwrap::MeshInput::new(&positions, &mesh.indices);
    let unwrap_options = uvunwrap::Options {
        max_chart_angle: options.max_chart_angle_deg,
        density: uvunwrap::Density::Auto { page_size: page_size / cell },
        padding: half_padding / cell,
        ..Default::default()
    };
    let atlas =
        uvunwrap::generate(&[input], &unwrap_options).map_err(|e| AtlasError::Unwrap(e.to_string()))?;
    if atlas.page_count != 1 {
        return Err(AtlasError::DoesNotFit { resolution, padding: options.padding_texels });
    }
    let unwrapped = &atlas.meshes[0];

    // uvunwrap's page may be cropped below its width; its v is relative to the cropped height. Its
    // triangles have positive area in (u, v), i.e. are counter-clockwise with v up: flipping v inside the
    // page makes them counter-clockwise in the upright image with glTF's v down (see the crate docs).
    let (width, height) = ((atlas.width * cell) as f32, (atlas.height * cell) as f32);
    let to_atlas = |uv: [f32; 2]| {
        let x = inset as f32 + uv[0] * width;
        let y = inset as f32 + (1.0 - uv[1]) * height;
        Vec2::new(x, y) / resolution as f32
    };
    let sources: Vec<usize> = unwrapped.vertices.iter().map(|v| v.xref as usize).collect();
    let out = Mesh {
        positions: sources.iter().map(|&s| mesh.positions[s]).collect(),
        normals: mesh.normals.as_ref().map(|n| sources.iter().map(|&s| n[s]).collect()),
        uvs: Some(unwrapped.vertices.iter().map(|v| to_atlas(v.uv)).collect()),
        tangents: None,
        indices: unwrapped.indices.clone(),
    };
    Ok((out, atlas.chart_count as usize))
}
