//! What a bake did and how long each phase took: the `--json` report of `lodbake bake`.

use crate::{Bits, Green, MapSet, Space};

/// Counts, distances and timings of one bake. Distances in object units, `_rel` relative to the low
/// mesh's bounding-box diagonal.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BakeReport {
    pub size: u32,
    pub samples_per_texel: u32,
    pub space: Space,
    pub maps: MapSet,
    pub bits: Bits,
    pub green: Green,
    pub padding_texels: u32,
    pub high_triangles: usize,
    pub low_triangles: usize,
    /// Low triangles with zero UV area: nothing is baked for them.
    pub low_triangles_without_uv_area: usize,
    /// Whether the high mesh had no normals and angle-weighted ones were computed.
    pub high_normals_computed: bool,
    /// Texels overlapped by a UV triangle.
    pub texels_covered: u64,
    /// Empty texels filled from their nearest covered texel by dilation.
    pub texels_padded: u64,
    /// Fraction of the map covered by charts.
    pub coverage_fraction: f64,
    /// Samples traced: covered texels x samples per texel.
    pub samples: u64,
    /// Rays cast: one per sample, plus one per fallback and one per first hit on a surface facing away
    /// from the low one.
    pub rays: u64,
    /// Samples whose primary ray (from the cage inwards to the max distance) saw no high surface, and
    /// which fell back to a ray outwards beyond the cage.
    pub misses: u64,
    pub miss_fraction: f64,
    /// Samples whose fallback ray missed too, which took the closest point of the high surface
    /// instead: the low surface spans a gap between parts (a remeshing proxy's), farther from them
    /// than the max distance.
    pub nearest_point_fallbacks: u64,
    pub nearest_point_fallback_fraction: f64,
    /// The low mesh's charts: its pieces connected through shared vertices (the atlas splits vertices
    /// at its seams), numbered in the order of their first triangle.
    pub charts: usize,
    /// The charts whose primary rays missed, in chart order, with their counts: where a cage or a
    /// reach is too short, or the low surface spans a gap between parts.
    pub misses_by_chart: Vec<ChartMisses>,
    /// Samples that found no high surface at all (it has no area): they keep the low normal and zero
    /// height.
    pub unresolved: u64,
    pub unresolved_fraction: f64,
    /// Whether the high material was looked up at the hits (material maps, the high's own normal map).
    pub material_sampled: bool,
    /// Ambient-occlusion rays per sample, when the `ao` map was baked.
    pub ao_rays_per_sample: Option<u32>,
    /// Ambient-occlusion rays cast in all (not counted in `rays`).
    pub ao_rays: u64,
    /// Where rays start, outside the low surface along its normal: the largest of the charts' cages
    /// (each chart's own is in [`BakeReport::misses_by_chart`] for the charts that missed).
    pub cage_distance: f32,
    pub cage_distance_rel: f32,
    /// How deep below the low surface rays look, on every chart.
    pub max_distance: f32,
    pub max_distance_rel: f32,
    /// Whether the distances were measured between the meshes (true; each chart's cage from its own
    /// triangles) or given (the same on every chart).
    pub distances_measured: bool,
    /// Range of the signed low-to-high distances over covered texels, mapped to [0, 1] in the height map.
    pub height_min: f32,
    pub height_max: f32,
    /// Wall-clock times of the phases: the only fields that differ between two runs of one bake.
    #[serde(flatten)]
    pub timings: BakeTimings,
}

/// Wall-clock seconds of each phase of a bake, and its ray rate: clock readings, kept apart from the
/// counts so that a caller writing a reproducible report can leave exactly these out. Serialised flat
/// into [`BakeReport`] (`bvh_build_seconds`, ...).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct BakeTimings {
    /// The high mesh's BVH (0 when the caller built it: [`crate::bake_maps_traced`]).
    pub bvh_build_seconds: f64,
    /// Distance probes (0 when both distances were given).
    pub distances_seconds: f64,
    /// Rasterisation, interpolation and ray casting, all tiles.
    pub rays_seconds: f64,
    pub dilation_seconds: f64,
    pub encode_seconds: f64,
    pub total_seconds: f64,
    /// Rays per second in the ray phase, in millions.
    pub mrays_per_second: f64,
}

/// One chart's share of a bake's misses ([`BakeReport::misses_by_chart`]). A texel's samples count for
/// the chart of the triangle at its centre.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ChartMisses {
    pub chart: u32,
    pub samples: u64,
    /// Samples whose primary ray missed ([`BakeReport::misses`]).
    pub misses: u64,
    pub miss_fraction: f64,
    /// Of those, the samples that took the closest point ([`BakeReport::nearest_point_fallbacks`]).
    pub nearest_point_fallbacks: u64,
    /// The chart's own cage ([`BakeReport::cage_distance`]).
    pub cage_distance: f32,
    pub cage_distance_rel: f32,
}
