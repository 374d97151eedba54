//! The bake itself: coverage and rays tile by tile in parallel, then dilation and encoding.

use crate::ambient::AmbientOcclusion;
use crate::coverage::UvRaster;
use crate::distances::Window;
use crate::material::{HighHit, HighMaterial, MaterialSum, TexelMaterial};
use crate::sampling::TexelSampler;
use crate::surface::{LowTriangle, SamplePoint, low_triangles};
use crate::tracer::{HighMesh, Hit, bake_ray};
use crate::{
    BakeError, BakeOptions, BakeReport, BakeTimings, ChartMisses, Progress, Space, TexelCoverage, dilate,
    distances, encode,
};
use glam::{Vec2, Vec3};
use image::DynamicImage;
use lodbake_mesh::Mesh;
use rayon::prelude::*;
use std::time::Instant;

/// The baked maps and what the bake measured.
#[derive(Clone, Debug)]
pub struct BakeOutput {
    /// `size` x `size` Rgb8 or Rgb16 (per [`BakeOptions::bits`]), if asked for.
    pub normal_map: Option<DynamicImage>,
    /// `size` x `size` Luma16: 0 at `height_range.0`, 65535 at `height_range.1`, if asked for.
    pub height_map: Option<DynamicImage>,
    /// `size` x `size` Rgba8, sRGB colour and linear alpha, if [`crate::MapSet::base_color`].
    pub base_color_map: Option<DynamicImage>,
    /// `size` x `size` Rgb8, linear: R occlusion (the material's times ambient occlusion), G roughness,
    /// B metallic (glTF's ORM packing), if any of those maps was asked for; channels not asked for hold
    /// the values of glTF's default material (1, 1, 1).
    pub orm_map: Option<DynamicImage>,
    /// `size` x `size` Rgb8, sRGB, if [`crate::MapSet::emissive`].
    pub emissive_map: Option<DynamicImage>,
    /// (min, max) signed distance from low to high surface along the low normal, object units, positive
    /// outwards, over covered texels. `max > min` always (widened when the high surface is flat).
    pub height_range: (f32, f32),
    /// Per texel, row-major, row 0 at the top of the image.
    pub coverage: Vec<TexelCoverage>,
    pub report: BakeReport,
}

impl BakeOutput {
    /// The images baked, named as [`crate::MapSet::image_names`] names them, in that order.
    pub fn images(&self) -> Vec<(&'static str, &DynamicImage)> {
        [
            ("normal", &self.normal_map),
            ("height", &self.height_map),
            ("base_color", &self.base_color_map),
            ("orm", &self.orm_map),
            ("emissive", &self.emissive_map),
        ]
        .into_iter()
        .filter_map(|(name, map)| map.as_ref().map(|m| (name, m)))
        .collect()
    }
}

/// Bakes `high`'s detail into `low`'s UV space: normal map and/or height map, as [`BakeOptions`] says.
///
/// `low` needs UVs (glTF convention), unit normals and tangents (xyz + w, B = w * cross(N, T)); `high`
/// needs only positions (its normals are computed, angle-weighted, when absent). Rays start at the cage
/// (`cage` outside the low surface along its interpolated normal) and look inwards down to `max_distance`
/// below it; the first high surface they meet wins, unless it faces away from the low surface (the ray
/// started inside a part that stands out of the low surface): then the first one behind it that faces
/// the low surface does, if the ray meets one (Substance's "ignore backface"). Unless given, both
/// distances are measured, the cage chart by chart, so that a chart lying close to its part does not
/// start its rays beyond a neighbouring part because another chart lies deep inside its own. A miss
/// falls back to a ray outwards from the low surface, beyond the cage; a miss of both (a proxy's
/// surface over a gap between parts, farther from every part than the max distance) takes the closest
/// point of the high surface; a high surface of zero area keeps the low normal, counted as
/// unresolved. Each sample casts from its own surface point; a texel's samples are summed in object
/// space, taken into the (T, B, N) frame of the texel centre (see [`crate::texel_centre_points`]) and
/// renormalised.
///
/// `progress` is told each phase and every 16 x 16 tile traced ([`Progress`]; [`crate::NoProgress`] for
/// none).
/// The output is byte-identical whatever the rayon thread count.
pub fn bake_maps(
    high: &Mesh,
    low: &Mesh,
    options: &BakeOptions,
    progress: &dyn Progress,
) -> Result<BakeOutput, BakeError> {
    bake_maps_with_material(high, None, low, options, progress)
}

/// [`bake_maps`] with the high asset's material: every sample's hit is looked up in `material`
/// (its triangle and barycentrics, see [`HighHit`]), the material maps (base colour, metallic-roughness,
/// occlusion, emissive) average what it returns, and the normal map takes its shading normal when it
/// has one (the high's own normal map). Ambient occlusion (`ao`) needs no material. Asking for a
/// material map without a material is a [`BakeError::BadOption`].
pub fn bake_maps_with_material(
    high: &Mesh,
    material: Option<&dyn HighMaterial>,
    low: &Mesh,
    options: &BakeOptions,
    progress: &dyn Progress,
) -> Result<BakeOutput, BakeError> {
    bake(high, None, material, low, options, progress)
}

/// [`bake_maps_with_material`] through a [`BakeTracer`] the caller built from `high` before, so that one
/// BVH serves several bakes of the same high mesh (a LOD chain) and whatever else casts rays at it (the
/// pipeline's renders of the original). The output is the one [`bake_maps_with_material`] gives; the
/// report's `bvh_build_seconds` is 0. A tracer built from another mesh (its triangle or vertex count
/// differs from `high`'s) is a [`BakeError::BadOption`].
pub fn bake_maps_traced(
    tracer: &BakeTracer,
    high: &Mesh,
    material: Option<&dyn HighMaterial>,
    low: &Mesh,
    options: &BakeOptions,
    progress: &dyn Progress,
) -> Result<BakeOutput, BakeError> {
    if !tracer.0.built_from(high) {
        return Err(BakeError::BadOption(format!(
            "the tracer was built from a mesh of {} triangles and {} vertices, not from this high mesh \
             ({} triangles, {} vertices)",
            tracer.0.triangle_count(),
            tracer.0.vertex_count(),
            high.triangle_count(),
            high.vertex_count()
        )));
    }
    bake(high, Some(&tracer.0), material, low, options, progress)
}

/// The bake, through `high_mesh` when the caller built it (else built here).
fn bake(
    high: &Mesh,
    high_mesh: Option<&HighMesh<'_>>,
    material: Option<&dyn HighMaterial>,
    low: &Mesh,
    options: &BakeOptions,
    progress: &dyn Progress,
) -> Result<BakeOutput, BakeError> {
    let start = Instant::now();
    options.check()?;
    if options.maps.needs_material() && material.is_none() {
        return Err(BakeError::BadOption(
            "base colour, metallic-roughness, occlusion and emissive maps need the high mesh's material, \
             and it has none"
                .into(),
        ));
    }
    // The per-texel buffers first, fallibly: a size the memory cannot hold fails now, not after the rays.
    let texel_count = (options.size as usize).pow(2);
    let mut normals = texel_buffer(texel_count, Vec3::Z, options.size, "normals")?;
    let mut heights = texel_buffer(texel_count, 0.0f32, options.size, "heights")?;
    let mut coverage = texel_buffer(texel_count, TexelCoverage::Empty, options.size, "coverage")?;
    let setup = Setup::new(high, high_mesh, low, options, progress)?;
    let Setup {
        ref raster,
        bvh_build_seconds,
        window: Window { cage, max_distance },
        ref chart_cages,
        distances_measured,
        distances_seconds,
        charts,
        ..
    } = setup;
    let diagonal = low.bounds().diagonal();

    let tiles = raster.tiles_per_side() * raster.tiles_per_side();
    progress.tiles(tiles as u64);
    progress.phase("casting rays");
    let phase = Instant::now();
    let tracer = setup.tracer(high, low, options, material);
    let results: Vec<TileResult> = (0..tiles)
        .into_par_iter()
        .map(|tile| {
            let result = tracer.trace_tile(tile);
            progress.tile_done();
            result
        })
        .collect();
    let rays_seconds = phase.elapsed().as_secs_f64();

    let mut materials = if tracer.texel_materials {
        texel_buffer(texel_count, TexelMaterial::default(), options.size, "materials")?
    } else {
        Vec::new()
    };
    let (mut rays, mut misses, mut nearest, mut unresolved, mut ao_rays) = (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut height_range = (f32::INFINITY, f32::NEG_INFINITY);
    let mut by_chart: std::collections::BTreeMap<u32, [u64; 3]> = Default::default();
    for result in &results {
        rays += result.rays;
        misses += result.misses;
        nearest += result.nearest;
        for &(chart, counts) in &result.by_chart {
            let sums = by_chart.entry(chart).or_insert([0; 3]);
            (0..3).for_each(|k| sums[k] += counts[k]);
        }
        unresolved += result.unresolved;
        ao_rays += result.ao_rays;
        for texel in &result.texels {
            let t = texel.index as usize;
            normals[t] = texel.normal;
            heights[t] = texel.height;
            if let Some(material) = texel.material {
                materials[t] = material;
            }
            coverage[t] = TexelCoverage::Covered;
            height_range = (height_range.0.min(texel.height), height_range.1.max(texel.height));
        }
    }
    drop(results);
    let texels_covered = coverage.iter().filter(|&&c| c == TexelCoverage::Covered).count() as u64;
    if texels_covered == 0 {
        height_range = (0.0, 0.0);
    }
    if height_range.1 <= height_range.0 {
        // A flat high surface: widen symmetrically so that its height encodes mid-grey.
        let pad = (diagonal * 1e-6).max(f32::MIN_POSITIVE);
        height_range = (height_range.0 - pad, height_range.1 + pad);
    }

    progress.phase("dilating");
    let phase = Instant::now();
    let padded = dilate::padding_sources(&mut coverage, options.size, options.padding);
    for &(texel, source) in &padded {
        normals[texel as usize] = normals[source as usize];
        heights[texel as usize] = heights[source as usize];
        if !materials.is_empty() {
            materials[texel as usize] = materials[source as usize];
        }
    }
    // Outside the padding: the flat tangent normal, and zero height (clamped into the range).
    let dilation_seconds = phase.elapsed().as_secs_f64();

    progress.phase("encoding");
    let phase = Instant::now();
    let normal_map =
        options.maps.normal.then(|| encode::normal_map(&normals, options.size, options.bits, options.green));
    let height_map = options.maps.height.then(|| encode::height_map(&heights, options.size, height_range));
    let base_color_map = options.maps.base_color.then(|| encode::base_color_map(&materials, options.size));
    let orm_map = options.maps.orm().then(|| encode::orm_map(&materials, options.size));
    let emissive_map = options.maps.emissive.then(|| encode::emissive_map(&materials, options.size));
    let encode_seconds = phase.elapsed().as_secs_f64();
    progress.finished();

    let samples = texels_covered * options.samples as u64;
    let fraction = |n: u64| if samples == 0 { 0.0 } else { n as f64 / samples as f64 };
    let report = BakeReport {
        size: options.size,
        samples_per_texel: options.samples,
        space: options.space,
        maps: options.maps,
        bits: options.bits,
        green: options.green,
        padding_texels: options.padding,
        high_triangles: high.triangle_count(),
        low_triangles: low.triangle_count(),
        low_triangles_without_uv_area: raster.triangles_without_uv_area(),
        high_normals_computed: setup.high_mesh.normals_computed,
        texels_covered,
        texels_padded: padded.len() as u64,
        coverage_fraction: texels_covered as f64 / texel_count as f64,
        samples,
        rays,
        misses,
        miss_fraction: fraction(misses),
        nearest_point_fallbacks: nearest,
        nearest_point_fallback_fraction: fraction(nearest),
        charts,
        misses_by_chart: by_chart
            .into_iter()
            .filter(|(_, [_, misses, _])| *misses > 0)
            .map(|(chart, [samples, misses, nearest])| ChartMisses {
                chart,
                samples,
                misses,
                miss_fraction: misses as f64 / samples as f64,
                nearest_point_fallbacks: nearest,
                cage_distance: chart_cages[chart as usize],
                cage_distance_rel: chart_cages[chart as usize] / diagonal,
            })
            .collect(),
        unresolved,
        unresolved_fraction: fraction(unresolved),
        material_sampled: material.is_some(),
        ao_rays_per_sample: options.maps.ao.then_some(options.ao_rays),
        ao_rays,
        cage_distance: cage,
        cage_distance_rel: cage / diagonal,
        max_distance,
        max_distance_rel: max_distance / diagonal,
        distances_measured,
        height_min: height_range.0,
        height_max: height_range.1,
        timings: BakeTimings {
            bvh_build_seconds,
            distances_seconds,
            rays_seconds,
            dilation_seconds,
            encode_seconds,
            total_seconds: start.elapsed().as_secs_f64(),
            mrays_per_second: rays as f64 / rays_seconds.max(1e-9) / 1e6,
        },
    };
    Ok(BakeOutput {
        normal_map,
        height_map,
        base_color_map,
        orm_map,
        emissive_map,
        height_range,
        coverage,
        report,
    })
}

/// What the rays need, made before any is cast: the low triangles and their UV raster, the high
/// mesh's BVH, and the cage and reach (given, or measured).
struct Setup<'h> {
    low_triangles: Vec<LowTriangle>,
    chart_of_triangle: Vec<u32>,
    charts: usize,
    raster: UvRaster,
    high_mesh: HighBvh<'h>,
    bvh_build_seconds: f64,
    /// The whole mesh's cage and max distance: what the report gives.
    window: Window,
    /// Each chart's cage (measured per chart, see `distances::measure`, unless given).
    chart_cages: Vec<f32>,
    distances_measured: bool,
    distances_seconds: f64,
}

/// The high mesh's BVH: built by the bake, or the caller's ([`bake_maps_traced`]).
enum HighBvh<'h> {
    Built(Box<HighMesh<'h>>),
    Given(&'h HighMesh<'h>),
}

impl<'h> std::ops::Deref for HighBvh<'h> {
    type Target = HighMesh<'h>;
    fn deref(&self) -> &HighMesh<'h> {
        match self {
            HighBvh::Built(high) => high,
            HighBvh::Given(high) => high,
        }
    }
}

impl<'h> Setup<'h> {
    fn new(
        high: &'h Mesh,
        high_mesh: Option<&'h HighMesh<'h>>,
        low: &Mesh,
        options: &BakeOptions,
        progress: &dyn Progress,
    ) -> Result<Setup<'h>, BakeError> {
        let low_triangles = low_triangles(low)?;
        let raster = UvRaster::new(&low_triangles, options.size);
        if raster.triangles_without_uv_area() == low_triangles.len() {
            return Err(BakeError::NoUvArea(low_triangles.len()));
        }

        let (high_mesh, bvh_build_seconds) = match high_mesh {
            Some(given) => (HighBvh::Given(given), 0.0),
            None => {
                progress.phase("building BVH");
                let phase = Instant::now();
                (HighBvh::Built(Box::new(HighMesh::build(high)?)), phase.elapsed().as_secs_f64())
            }
        };

        let (chart_of_vertex, charts) = low.connected_components();
        let chart_of_triangle: Vec<u32> =
            low.triangles().map(|[a, _, _]| chart_of_vertex[a as usize]).collect();
        let phase = Instant::now();
        let (window, chart_cages, distances_measured) = match (options.cage, options.max_distance) {
            (Some(cage), Some(max_distance)) => (Window { cage, max_distance }, vec![cage; charts], false),
            (cage, max_distance) => {
                let (whole, chart_cages) = distances::measure(
                    &low_triangles,
                    &chart_of_triangle,
                    charts,
                    &high_mesh,
                    low.bounds().diagonal(),
                );
                let window = Window {
                    cage: cage.unwrap_or(whole.cage),
                    max_distance: max_distance.unwrap_or(whole.max_distance),
                };
                let chart_cages = match cage {
                    Some(cage) => vec![cage; charts],
                    None => chart_cages,
                };
                (window, chart_cages, true)
            }
        };
        let distances_seconds = phase.elapsed().as_secs_f64();
        Ok(Setup {
            low_triangles,
            chart_of_triangle,
            charts,
            raster,
            high_mesh,
            bvh_build_seconds,
            window,
            chart_cages,
            distances_measured,
            distances_seconds,
        })
    }

    fn tracer<'a>(
        &'a self,
        high: &'a Mesh,
        low: &Mesh,
        options: &BakeOptions,
        material: Option<&'a dyn HighMaterial>,
    ) -> TileTracer<'a> {
        let high_diagonal = high.bounds().diagonal();
        TileTracer {
            raster: &self.raster,
            low: &self.low_triangles,
            high: &self.high_mesh,
            high_source: high,
            chart_of_triangle: &self.chart_of_triangle,
            sampler: TexelSampler::new(options.samples, options.seed),
            samples: options.samples,
            size: options.size,
            space: options.space,
            chart_cages: &self.chart_cages,
            max_distance: self.window.max_distance,
            fallback_reach: high_diagonal.max(low.bounds().diagonal()) * 2.0,
            material,
            ambient: options.maps.ao.then(|| {
                let distance = options.ao_distance.unwrap_or(high_diagonal);
                AmbientOcclusion::new(options.ao_rays, distance, options.seed)
            }),
            texel_materials: options.maps.needs_material() || options.maps.ao,
        }
    }
}

/// How [`BakeTracer::nearest_hits`] walks the tree: the same hits either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayWalk {
    /// Each ray on its own.
    Alone,
    /// Four consecutive rays together, as the bake walks a texel's samples: fewer node visits a ray
    /// when the four are close together (4.7 against 14.6 on the bake's rays).
    InFours,
}

/// Rays as three parallel lists: each from `origins[k]` along the unit `directions[k]`, from distance 0
/// to `t_max[k]` (object units).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rays {
    pub origins: Vec<Vec3>,
    pub directions: Vec<Vec3>,
    pub t_max: Vec<f32>,
}

/// The first ray of every sample that [`bake_maps`] casts with these arguments, tile by tile in its
/// order: from the cage along the low surface's inverted normal (the rays that find the high surface;
/// the bake casts an outward fallback ray only for those that miss). For comparing the bake's tracer
/// ([`BakeTracer`]) with other ray tracers on the bake's own rays.
pub fn primary_rays(high: &Mesh, low: &Mesh, options: &BakeOptions) -> Result<Rays, BakeError> {
    options.check()?;
    let setup = Setup::new(high, None, low, options, &crate::NoProgress)?;
    let tracer = setup.tracer(high, low, options, None);
    let mut rays = Rays::default();
    let tiles = setup.raster.tiles_per_side() * setup.raster.tiles_per_side();
    for tile in 0..tiles {
        setup.raster.for_each_covered_texel(tile, options.size, |i, j, texel_triangles| {
            let (index, corner) = (j * options.size + i, Vec2::new(i as f32, j as f32));
            for s in 0..options.samples {
                let (origin, direction, t_max) =
                    tracer.primary_ray(&tracer.sample_point(texel_triangles, index, corner, s));
                rays.origins.push(origin);
                rays.directions.push(direction);
                rays.t_max.push(t_max);
            }
        });
    }
    Ok(rays)
}

/// The bake's tracer on its own: the high mesh's BVH as [`bake_maps`] builds it, for
/// [`bake_maps_traced`], for casting other rays at the high mesh ([`BakeTracer::hit`]), and for
/// closest points on it ([`lodbake_mesh::closest_in_tree`]: the same points as a `SurfaceIndex` of the
/// high mesh gives, without building one). It borrows the high mesh's vertex normals, which it
/// interpolates at each hit, rather than copying them (96 MB at 16M triangles), so it lives no longer
/// than the mesh.
pub struct BakeTracer<'a>(HighMesh<'a>);

impl lodbake_mesh::BoxTree for BakeTracer<'_> {
    type Children = [Option<u64>; 4];

    fn mesh_triangle_count(&self) -> usize {
        self.0.mesh_triangle_count()
    }

    fn root(&self) -> u64 {
        self.0.root()
    }

    fn bounds(&self, node: u64) -> lodbake_mesh::Aabb {
        self.0.bounds(node)
    }

    fn visit(&self, node: u64, triangle: impl FnMut(u32, [lodbake_mesh::Vec3; 3])) -> Self::Children {
        self.0.visit(node, triangle)
    }
}

/// A ray's nearest hit on the high surface ([`BakeTracer::hit`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TracedHit {
    /// Distance from the ray's origin, object units.
    pub distance: f32,
    /// The high mesh's vertex normals interpolated at the hit, unit (computed, angle-weighted, when
    /// the mesh has none).
    pub normal: Vec3,
    /// The hit triangle's unit geometric normal (counter-clockwise winding).
    pub face_normal: Vec3,
    /// The hit triangle's index in the high mesh (`indices` / 3).
    pub triangle: u32,
    /// Its place in the BVH's order, for [`BakeTracer::on_plane`].
    slot: u32,
}

impl From<Hit> for TracedHit {
    fn from(hit: Hit) -> TracedHit {
        TracedHit {
            distance: hit.t,
            normal: hit.normal,
            face_normal: hit.face_normal,
            triangle: hit.triangle,
            slot: hit.slot.expect("a traced hit has its triangle's place in the BVH"),
        }
    }
}

impl<'a> BakeTracer<'a> {
    /// Checks `high` as the bake does and builds its BVH.
    pub fn build(high: &'a Mesh) -> Result<BakeTracer<'a>, BakeError> {
        HighMesh::build(high).map(BakeTracer)
    }

    /// The nearest hit along `origin + t * direction`, t in [0, `t_max`] (`direction` unit), as the
    /// bake finds it.
    pub fn hit(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<TracedHit> {
        self.0.trace(origin, direction, t_max).map(TracedHit::from)
    }

    /// Where `origin + t * direction` (`direction` unit) meets the plane of `hit`'s triangle, inside the
    /// triangle or not: the distance t and the vertex normals interpolated there (extrapolated outside),
    /// unit. What a rasteriser's centroid interpolation evaluates for a pixel the triangle covers only
    /// in part. `None` for a ray parallel to the plane.
    pub fn on_plane(&self, hit: &TracedHit, origin: Vec3, direction: Vec3) -> Option<(f32, Vec3)> {
        self.0.on_plane(hit.slot, origin, direction)
    }

    /// The distance to the nearest hit of every ray (`f32::INFINITY` for a miss), in parallel in
    /// chunks of consecutive rays as the bake casts its tiles: the distances of [`BakeTracer::hit`],
    /// bit for bit, either way `walk` says, without the normals and barycentrics that it makes of each
    /// hit (what Embree's `rtcIntersect1` gives: a distance and a triangle).
    pub fn nearest_hits(&self, rays: &Rays, walk: RayWalk) -> Vec<f32> {
        const CHUNK_RAYS: usize = 4096;
        let ray = |r: usize| bake_ray(rays.origins[r], rays.directions[r], rays.t_max[r]);
        let mut distances = vec![f32::INFINITY; rays.origins.len()];
        (distances.par_chunks_mut(CHUNK_RAYS).enumerate()).for_each(|(c, chunk)| match walk {
            RayWalk::Alone => {
                for (k, distance) in chunk.iter_mut().enumerate() {
                    *distance = self.0.nearest1(&ray(c * CHUNK_RAYS + k)).map_or(f32::INFINITY, |(_, t)| t);
                }
            }
            RayWalk::InFours => {
                for (f, four) in chunk.chunks_mut(4).enumerate() {
                    let first = c * CHUNK_RAYS + f * 4;
                    let rays = std::array::from_fn(|k| (k < four.len()).then(|| ray(first + k)));
                    for (distance, nearest) in four.iter_mut().zip(self.0.nearest4(&rays)) {
                        *distance = nearest.map_or(f32::INFINITY, |(_, t)| t);
                    }
                }
            }
        });
        distances
    }
}

/// `len` copies of `value` for the `size` x `size` map's `what`, or a one-line error naming the buffer
/// and its size in bytes when the memory is not there (`try_reserve`, not an abort).
fn texel_buffer<T: Clone>(len: usize, value: T, size: u32, what: &str) -> Result<Vec<T>, BakeError> {
    let mut buffer = Vec::new();
    buffer.try_reserve_exact(len).map_err(|_| {
        let bytes = len as u64 * size_of::<T>() as u64;
        BakeError::OutOfMemory { what: what.to_string(), bytes, size }
    })?;
    buffer.resize(len, value);
    Ok(buffer)
}

/// One covered texel's averaged result.
struct TexelValue {
    index: u32,
    /// Unit normal in the map's space.
    normal: Vec3,
    /// Mean signed low-to-high distance.
    height: f32,
    /// Mean material and ambient occlusion, when a material or ambient-occlusion map is baked.
    material: Option<TexelMaterial>,
}

#[derive(Default)]
struct TileResult {
    texels: Vec<TexelValue>,
    rays: u64,
    misses: u64,
    nearest: u64,
    /// (chart, [samples, misses, nearest]) for the charts the tile's texels lie on.
    by_chart: Vec<(u32, [u64; 3])>,
    unresolved: u64,
    ao_rays: u64,
}

/// Everything a tile needs, shared read-only by all threads.
struct TileTracer<'a> {
    raster: &'a UvRaster,
    low: &'a [LowTriangle],
    high: &'a HighMesh<'a>,
    /// The mesh `high` was built from, for its closest points.
    high_source: &'a Mesh,
    /// Each low triangle's chart ([`crate::BakeReport::charts`]).
    chart_of_triangle: &'a [u32],
    sampler: TexelSampler,
    samples: u32,
    size: u32,
    space: Space,
    /// Each chart's cage.
    chart_cages: &'a [f32],
    max_distance: f32,
    /// How far the fallback ray looks: past anything in either mesh.
    fallback_reach: f32,
    material: Option<&'a dyn HighMaterial>,
    ambient: Option<AmbientOcclusion>,
    /// Whether texels carry a [`TexelMaterial`] (a material or ambient-occlusion map is baked).
    texel_materials: bool,
}

impl TileTracer<'_> {
    /// Covers and traces the texels of tile `tile` in row-major order: neighbouring texels are
    /// neighbouring surface points, so consecutive rays walk the same BVH nodes.
    fn trace_tile(&self, tile: u32) -> TileResult {
        let mut result = TileResult::default();
        self.raster.for_each_covered_texel(tile, self.size, |i, j, texel_triangles| {
            let index = j * self.size + i;
            let corner = Vec2::new(i as f32, j as f32);
            // One frame per texel, at its centre: the frame a renderer reconstructs there, so that a
            // texel's tangent-space normal is exactly its object-space normal rotated.
            let (triangle, barycentrics) = self.raster.locate(texel_triangles, corner + 0.5);
            let frame = self.low[triangle as usize].point(barycentrics);
            let (mut normal_sum, mut height_sum) = (Vec3::ZERO, 0.0f32);
            let mut material_sum = MaterialSum::default();
            let before = (result.misses, result.nearest);
            // The samples' first rays four at a time, walked together (`HighMesh::trace4`): they start
            // within one texel and walk nearly the same nodes.
            let mut points = [None; 4];
            let mut primary = [None; 4];
            for s in 0..self.samples {
                let k = (s % 4) as usize;
                if k == 0 {
                    points = std::array::from_fn(|k| {
                        let s = s + k as u32;
                        (s < self.samples).then(|| self.sample_point(texel_triangles, index, corner, s))
                    });
                    primary = self.high.trace4(points.map(|p| p.as_ref().map(|p| self.primary_ray(p))));
                }
                let point = points[k].as_ref().expect("a point for every sample");
                let seen = self.sample(point, primary[k], &mut result);
                let mut normal = seen.normal;
                if let Some((hit, position)) = &seen.hit {
                    let looked_up = self.material.map(|material| {
                        material.sample(&HighHit {
                            triangle: hit.triangle,
                            barycentrics: hit.barycentrics,
                            position: *position,
                            normal: hit.normal,
                        })
                    });
                    // The high's own normal map is part of its surface: the normal map bakes it too.
                    if let Some(shading) = looked_up.and_then(|m| m.normal) {
                        normal = shading;
                    }
                    if self.texel_materials {
                        let ambient = self.ambient.as_ref().map_or(1.0, |ambient| {
                            result.ao_rays += u64::from(ambient.rays());
                            let key = index as u64 * u64::from(self.samples) + u64::from(s);
                            ambient.at(self.high, hit, *position, key)
                        });
                        material_sum.add(&looked_up.unwrap_or_default(), ambient);
                    }
                }
                normal_sum += normal;
                height_sum += seen.height;
            }
            let chart = self.chart_of_triangle[triangle as usize];
            let counts = [u64::from(self.samples), result.misses - before.0, result.nearest - before.1];
            match result.by_chart.iter_mut().find(|(c, _)| *c == chart) {
                Some((_, sums)) => (0..3).for_each(|k| sums[k] += counts[k]),
                None => result.by_chart.push((chart, counts)),
            }
            let normal = match self.space {
                Space::Tangent => frame.to_tangent_space(normal_sum),
                Space::Object => normal_sum,
            };
            result.texels.push(TexelValue {
                index,
                normal: normal.try_normalize().unwrap_or(Vec3::Z),
                height: height_sum / self.samples as f32,
                material: self.texel_materials.then(|| material_sum.mean()),
            });
        });
        result
    }

    /// The low surface point of sample `s` of texel `index`, whose top-left corner is `corner`.
    fn sample_point(&self, texel_triangles: &[u32], index: u32, corner: Vec2, s: u32) -> LowSample {
        let at = corner + self.sampler.offset(index as u64, s);
        let (triangle, barycentrics) = self.raster.locate(texel_triangles, at);
        LowSample {
            point: self.low[triangle as usize].sample(barycentrics),
            cage: self.chart_cages[self.chart_of_triangle[triangle as usize] as usize],
        }
    }

    /// The ray that looks for the high surface from `sample`: origin, unit direction and reach.
    fn primary_ray(&self, sample: &LowSample) -> (Vec3, Vec3, f32) {
        let LowSample { point, cage } = sample;
        (point.position + point.normal * *cage, -point.normal, cage + self.max_distance)
    }

    /// `hit`, or where it is a surface facing away from the low one (the ray started inside a part
    /// that stands out of the low surface, and met that part's inner side), the first surface beyond
    /// it along the ray, up to `reach`, that faces the low one, if there is one.
    fn facing(
        &self,
        point: &SamplePoint,
        origin: Vec3,
        hit: Hit,
        reach: f32,
        counts: &mut TileResult,
    ) -> Hit {
        if hit.normal.dot(point.normal) >= 0.0 {
            return hit;
        }
        counts.rays += 1;
        // Past the hit by a little more than its rounding, so that the ray does not meet it again.
        let skip = hit.t + (hit.t.abs() + origin.abs().max_element()) * 1e-5;
        match self.high.trace(origin - point.normal * skip, -point.normal, reach - skip) {
            Some(next) if next.normal.dot(point.normal) >= 0.0 => Hit { t: next.t + skip, ..next },
            _ => hit,
        }
    }

    /// What one low surface point sees of the high surface, given what its first ray
    /// ([`TileTracer::primary_ray`]) hit.
    fn sample(&self, sample: &LowSample, primary: Option<Hit>, counts: &mut TileResult) -> Seen {
        counts.rays += 1;
        let (origin, _, _) = self.primary_ray(sample);
        let point = &sample.point;
        let seen = match primary {
            Some(hit) => {
                let hit = self.facing(point, origin, hit, sample.cage + self.max_distance, counts);
                Some((hit, origin - point.normal * hit.t, sample.cage - hit.t))
            }
            None => {
                counts.misses += 1;
                counts.rays += 1;
                self.high
                    .trace(point.position, point.normal, self.fallback_reach)
                    .map(|hit| (hit, point.position + point.normal * hit.t, hit.t))
                    .or_else(|| {
                        let (hit, position) = self.high.nearest(self.high_source, point.position)?;
                        counts.nearest += 1;
                        Some((hit, position, point.normal.dot(position - point.position)))
                    })
            }
        };
        match seen {
            Some((hit, position, height)) => Seen { normal: hit.normal, height, hit: Some((hit, position)) },
            None => {
                counts.unresolved += 1;
                Seen { normal: point.normal, height: 0.0, hit: None }
            }
        }
    }
}

/// A sample point on the low surface and the cage of its chart.
#[derive(Clone, Copy)]
struct LowSample {
    point: SamplePoint,
    cage: f32,
}

/// One sample's view of the high surface.
struct Seen {
    /// The interpolated high normal at the hit, object space (the low normal when nothing was hit).
    normal: Vec3,
    /// Signed low-to-high distance along the low normal (0 when nothing was hit).
    height: f32,
    /// The hit and its position, when there was one.
    hit: Option<(Hit, Vec3)>,
}
