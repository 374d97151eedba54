//! lodbake-proxy: a closed, manifold, single-shell remeshing proxy of any triangle soup, for the lowest
//! LODs (what Simplygon's remeshing, InstaLOD's remesh and Blender's voxel remesh make).
//!
//! In: a [`Mesh`] in object space, possibly many disconnected, open, intersecting parts (CAD assemblies,
//! game assets with open shells, scans with holes); only positions and indices are read. Out
//! ([`build_proxy`]): a new mesh that is closed, 2-manifold (every edge has two triangles, every
//! vertex one fan), one connected piece, wound counter-clockwise seen from outside (positive volume),
//! with no zero-area triangle and no attributes, lying about [`ProxyOptions::offset_voxels`] outside
//! the input; and a [`ProxyReport`]. [`proxy_lod`] also simplifies it to a target with
//! lodbake-simplify, which keeps its topology; [`fit_proxy_lod`] then moves that LOD's vertices from
//! the shell onto the input's surface; [`choose_lod`] is the rule for when to use it.
//!
//! How, and why this way:
//! - **Inside and outside** come from a shrink-wrap, not from a winding number: an unsigned distance
//!   field on a grid, the outside flooded in from the grid's faces through points farther than
//!   [`ProxyOptions::closing_voxels`] from the input and then brought down to the shell at
//!   [`ProxyOptions::offset_voxels`]. It needs no orientation, closedness or consistency of the input,
//!   so open shells, lone planes, fins and interpenetrating parts all get a solid around them: a lone
//!   open surface becomes a slab `2 * offset` thick, gaps and openings narrower than about
//!   `2 * closing` are capped, wider openings (an open box's missing side) are wrapped around, so the
//!   proxy of an open box is its walls thickened. Enclosed empty space (inside closed parts, between
//!   parts) is solid: the proxy has no interior shells.
//! - **The surface** is fast-surface-nets' naive surface nets on that field, after the labelling is
//!   made well composed (see `manifold.rs`), which is what makes surface nets' output 2-manifold.
//! - **One piece**: enclosed outside pockets are filled, pieces smaller than
//!   [`ProxyOptions::min_island_points`] are dropped and the others joined by thin bridges (tubes
//!   about half a voxel across along shortest grid paths), all reported.
//!
//! Everything is sequential except the distance field, whose per-point minimum does not depend on the
//! order of the triangles, so the output is byte-identical whatever the thread count.

mod distance;
mod extract;
mod grid;
mod label;
mod manifold;

use grid::Grid;
use lodbake_mesh::{ClosestPoints, Mesh};
use lodbake_simplify::{SimplifyError, SimplifyExtras, SimplifyOptions, SimplifyReport, Target};
use serde::Serialize;
use std::time::Instant;

/// How [`build_proxy`] works. `Default` is what `--proxy` without other flags does.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProxyOptions {
    /// Grid cells along the longest side of the input's bounding box (`--proxy-resolution`); the voxel
    /// size is that side divided by this. Default 128, range 8 to 512 (memory up to about 30 bytes per
    /// grid point: 80 MB at 128, 4 GB at 512 for a cube-shaped input); 0 is refused, like any value out
    /// of range.
    pub resolution: u32,
    /// Distance of the proxy surface outside the input, in voxels (default 0.75, range 0.5 to
    /// `closing_voxels`). Under half a voxel a thin open surface could fall between grid points.
    pub offset_voxels: f32,
    /// Gap-closing radius, in voxels (default 2.0, range `offset_voxels` to 8): the outside does not
    /// enter gaps and openings narrower than about twice this, which are capped instead.
    pub closing_voxels: f32,
    /// Solid pieces with fewer grid points than this are dropped instead of bridged to the rest
    /// (default 8: pieces under about two voxels across); the largest piece always stays. 0 keeps all.
    pub min_island_points: usize,
}

impl Default for ProxyOptions {
    fn default() -> Self {
        ProxyOptions { resolution: 128, offset_voxels: 0.75, closing_voxels: 2.0, min_island_points: 8 }
    }
}

impl ProxyOptions {
    pub const MIN_RESOLUTION: u32 = 8;
    pub const MAX_RESOLUTION: u32 = 512;
    const MAX_CLOSING_VOXELS: f32 = 8.0;

    /// Rejects values out of their documented range, with the value in the message.
    pub fn check(&self) -> Result<(), ProxyError> {
        let bad = |message: String| Err(ProxyError::InvalidOptions(message));
        if !(Self::MIN_RESOLUTION..=Self::MAX_RESOLUTION).contains(&self.resolution) {
            return bad(format!(
                "proxy resolution must be {} to {} cells along the longest side (got {})",
                Self::MIN_RESOLUTION,
                Self::MAX_RESOLUTION,
                self.resolution
            ));
        }
        if !(self.offset_voxels >= 0.5 && self.offset_voxels <= self.closing_voxels) {
            return bad(format!(
                "proxy offset must be 0.5 voxels to the closing radius of {} (got {})",
                self.closing_voxels, self.offset_voxels
            ));
        }
        if self.closing_voxels.is_nan() || self.closing_voxels > Self::MAX_CLOSING_VOXELS {
            return bad(format!(
                "proxy closing radius must be at most {} voxels (got {})",
                Self::MAX_CLOSING_VOXELS,
                self.closing_voxels
            ));
        }
        Ok(())
    }
}

/// Input the proxy cannot be built from. Messages are one line, for the caller to prefix with the file.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ProxyError {
    #[error("{0}")]
    InvalidOptions(String),
    #[error("{0}")]
    InvalidMesh(String),
    #[error("{0}")]
    Simplify(#[from] SimplifyError),
}

/// What [`build_proxy`] did. `_rel` figures are relative to the input's bounding-box diagonal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProxyReport {
    pub resolution: u32,
    /// Grid points along x, y and z, margins included.
    pub grid_points: [usize; 3],
    pub voxel_size_object_units: f32,
    pub voxel_size_rel: f32,
    /// How far outside the input the proxy lies (`offset_voxels` in object units).
    pub offset_object_units: f32,
    pub offset_rel: f32,
    /// Gap-closing radius in object units.
    pub closing_object_units: f32,
    pub input_triangles: usize,
    pub output_triangles: usize,
    pub output_vertices: usize,
    /// Enclosed empty regions (interior bubbles: the inside of closed parts, cavities) made solid.
    pub interior_cavities_filled: usize,
    /// Outside pockets cut off by the manifold repair or the bridges and filled.
    pub pockets_filled: usize,
    /// Solid pieces before joining them.
    pub pieces: usize,
    /// Pieces under `min_island_points` dropped.
    pub islands_dropped: usize,
    /// Bridges added to join the remaining pieces into one.
    pub bridges: usize,
    /// Grid points along the bridges, times the voxel size: their total length in object units.
    pub bridge_length_object_units: f32,
    /// Grid points turned solid so that the surface is manifold.
    pub manifold_repair_points: usize,
    pub distance_seconds: f64,
    /// Surface nets and the mesh conversion.
    pub extract_seconds: f64,
    /// The whole build.
    pub seconds: f64,
}

/// The proxy of `mesh` (see the crate documentation for what it is). Errors for bad options, a mesh
/// with invalid indices, non-finite positions or no extent, and a grid too small to hold any of it.
pub fn build_proxy(mesh: &Mesh, options: &ProxyOptions) -> Result<(Mesh, ProxyReport), ProxyError> {
    let start = Instant::now();
    options.check()?;
    mesh.check_structure().map_err(|e| ProxyError::InvalidMesh(e.to_string()))?;
    if mesh.indices.is_empty() {
        return Err(ProxyError::InvalidMesh("mesh has no triangles to build a proxy around".into()));
    }
    let bounds = mesh.bounds();
    let diagonal = bounds.diagonal();
    if !(diagonal > 0.0 && diagonal.is_finite()) {
        return Err(ProxyError::InvalidMesh(format!(
            "mesh has no extent to build a proxy around (bounding-box diagonal {diagonal})"
        )));
    }
    // Margin: the closing radius plus two cells, so the faces of the grid are outside and the outside
    // surrounds the asset.
    let margin = options.closing_voxels.ceil() as usize + 2;
    let grid = Grid::around(bounds, options.resolution, margin);
    // Exact distances are needed where the flood decides (up to `closing`) and where the surface is
    // interpolated (up to two cells, a cube's diagonal and a bit, beyond the offset).
    let band = options.closing_voxels.max(options.offset_voxels + 2.0) + 0.5;
    let distance = distance::unsigned_distance(mesh, &grid, band);
    let distance_seconds = start.elapsed().as_secs_f64();

    let (mut phi, interior_cavities_filled) =
        label::shrink_wrap(&distance, &grid, options.offset_voxels, options.closing_voxels);
    drop(distance);
    let mut manifold_repair_points = manifold::make_well_composed(&mut phi, &grid, label::FILLED);
    let mut pockets_filled = label::fill_pockets(&mut phi, &grid);
    let union = label::unite(&mut phi, &grid, options.min_island_points);
    if union.bridges > 0 {
        // Bridges can touch other solid points diagonally and enclose outside space.
        manifold_repair_points += manifold::make_well_composed(&mut phi, &grid, label::FILLED);
        pockets_filled += label::fill_pockets(&mut phi, &grid);
    }

    let extract_start = Instant::now();
    let proxy = extract::surface(&phi, &grid);
    let extract_seconds = extract_start.elapsed().as_secs_f64();
    if proxy.indices.is_empty() {
        return Err(ProxyError::InvalidMesh(format!(
            "mesh is too thin to fill any grid point at proxy resolution {}",
            options.resolution
        )));
    }
    let voxel = grid.voxel;
    let report = ProxyReport {
        resolution: options.resolution,
        grid_points: grid.dims,
        voxel_size_object_units: voxel,
        voxel_size_rel: voxel / diagonal,
        offset_object_units: options.offset_voxels * voxel,
        offset_rel: options.offset_voxels * voxel / diagonal,
        closing_object_units: options.closing_voxels * voxel,
        input_triangles: mesh.triangle_count(),
        output_triangles: proxy.triangle_count(),
        output_vertices: proxy.vertex_count(),
        interior_cavities_filled,
        pockets_filled,
        pieces: union.pieces,
        islands_dropped: union.islands_dropped,
        bridges: union.bridges,
        bridge_length_object_units: union.bridge_points as f32 * voxel,
        manifold_repair_points,
        distance_seconds,
        extract_seconds,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok((proxy, report))
}

/// [`build_proxy`], then lodbake-simplify's [`lodbake_simplify::simplify`] to `target` with `simplify`
/// (its defaults suit: without `allow_sloppy` meshoptimizer keeps the topology, so the LOD is still
/// closed, manifold and one piece), except that welding is turned off: the proxy's vertices are
/// already shared, and welding two that are merely close could pinch the surface. The proxy has no
/// UVs, so nothing stops the simplifier before the target but the 4 triangles a closed piece needs.
pub fn proxy_lod(
    mesh: &Mesh,
    target: Target,
    proxy: &ProxyOptions,
    simplify: &SimplifyOptions,
) -> Result<(Mesh, ProxyReport, SimplifyReport), ProxyError> {
    let (surface, proxy_report) = build_proxy(mesh, proxy)?;
    let (low, simplify_report) = simplify_proxy(&surface, target, simplify)?;
    Ok((low, proxy_report, simplify_report))
}

/// Moves the vertices of `low`, an LOD of the proxy that `proxy` reports on, over `passes` fitting
/// passes from the shell onto `input`'s surface ([`lodbake_simplify::fit_simplified`], which puts the
/// RMS distance before and after in `report`; `input_surface` gives closest points on `input` where
/// the caller has them). The shell stands off every part by the proxy's offset, and over a gap it
/// capped by up to its closing radius more: samples within that reach of the other surface are
/// matched, farther ones are inner parts the shell does not come near and stay out. The topology is
/// not touched, so the LOD stays closed, manifold and one piece.
///
/// Measured at 500 triangles, 3 passes (`lodbake demo`, Hausdorff distance to the input, % of the
/// diagonal): the 2CylinderEngine's proxy 13.2 -> 9.1, the ReciprocatingSaw's 8.4 -> 4.1, BrainStem's
/// 7.6 -> 3.1, and the FLIP of their renders with the baked maps 0.322 -> 0.314, 0.365 -> 0.263,
/// 0.632 -> 0.427. Tried: a fixed reach of 2.5% of the diagonal left them about 10.5, 5.5 and 3.9%
/// away; one of 10% about 6.9, 3.9 and 3.0%, but the saw's renders farther from the original (FLIP
/// 0.293). More passes bring the shells closer still but their renders farther (8 passes: 5.2, 4.3
/// and 2.8%, mapped FLIP 0.341, 0.274, 0.423), so the pipeline keeps 3; the looks decide, as for the
/// fitting of a kept topology.
pub fn fit_proxy_lod(
    low: &mut Mesh,
    report: &mut SimplifyReport,
    input: &Mesh,
    input_surface: Option<&dyn ClosestPoints>,
    proxy: &ProxyReport,
    passes: usize,
) {
    let reach = proxy.offset_object_units + proxy.closing_object_units;
    lodbake_simplify::fit_simplified(low, report, input, input_surface, passes, reach);
}

/// Simplifications [`simplify_proxy`] runs at most: locking the places where the previous one pinched
/// the surface, then, where locking finds nothing to lock, with the target eased a little.
const SIMPLIFY_TRIES: usize = 24;
/// How many rings of the proxy's vertices around a pinch [`simplify_proxy`] locks at most.
const MAX_LOCK_RINGS: usize = 4;

/// Each vertex's neighbours along the mesh's edges.
struct Adjacency {
    starts: Vec<u32>,
    neighbours: Vec<u32>,
}

impl Adjacency {
    fn of(mesh: &Mesh) -> Adjacency {
        let mut edges: Vec<(u32, u32)> =
            mesh.triangles().flat_map(|[a, b, c]| [(a, b), (b, a), (b, c), (c, b), (c, a), (a, c)]).collect();
        edges.sort_unstable();
        edges.dedup();
        let mut starts = vec![0u32; mesh.vertex_count() + 1];
        for &(a, _) in &edges {
            starts[a as usize + 1] += 1;
        }
        for v in 0..mesh.vertex_count() {
            starts[v + 1] += starts[v];
        }
        Adjacency { starts, neighbours: edges.into_iter().map(|(_, b)| b).collect() }
    }

    /// `vertices` and their neighbours, sorted, once each.
    fn grow(&self, vertices: &[u32]) -> Vec<u32> {
        let mut grown: Vec<u32> = vertices
            .iter()
            .flat_map(|&v| {
                &self.neighbours[self.starts[v as usize] as usize..self.starts[v as usize + 1] as usize]
            })
            .chain(vertices)
            .copied()
            .collect();
        grown.sort_unstable();
        grown.dedup();
        grown
    }
}

/// The simplification step of [`proxy_lod`] alone, for a proxy built once and simplified to several
/// targets (an LOD chain). meshoptimizer keeps the topology in the sense of borders and seams, but
/// may still collapse a thin tube or slab (a bridge, the two sides of a thin wall) into edges of more
/// than two triangles or vertices where two sheets touch: it has no link-condition check. So the
/// result is checked, and while it is not a closed, manifold single shell the simplification is run
/// again from the proxy with the pinched vertices and their neighbours locked (the proxy's vertices
/// they came from: meshoptimizer then spends its collapses elsewhere, and the thin part keeps enough
/// vertices to stay a tube); a result with nothing to lock (two pieces) eases the target by a
/// quarter instead (more triangles, or a smaller error bound). After [`SIMPLIFY_TRIES`] the proxy
/// itself is given back. The report's warnings say when locks or easing were needed, its seconds are
/// every run's together, and `target_reached` is false after easing. Measured (release, 500 triangles): the 2CylinderEngine's
/// and the ReciprocatingSaw's proxies at 64 cells reach 498 after 2 locking runs (easing alone
/// stopped them at 622 and 612); at 128 cells the locks pile up until meshoptimizer stalls (1,882 and
/// 3,988 triangles), and BrainStem's at 64 stalls at 810: the pipeline then takes a coarser grid.
pub fn simplify_proxy(
    proxy: &Mesh,
    target: Target,
    simplify: &SimplifyOptions,
) -> Result<(Mesh, SimplifyReport), ProxyError> {
    let options = SimplifyOptions { weld_tolerance_rel: 0.0, ..simplify.clone() };
    let mut extras = SimplifyExtras::default();
    let mut tried = target;
    let mut locking_runs = 0;
    let adjacency = Adjacency::of(proxy);
    let mut rings = 0;
    // The report's seconds are the whole step's, every run and check; its meshoptimizer seconds every
    // run's.
    let start = std::time::Instant::now();
    let mut meshopt_seconds = 0.0;
    let mut with_earlier_runs = |report: &mut SimplifyReport| {
        meshopt_seconds += report.meshopt_seconds;
        (report.seconds, report.meshopt_seconds) = (start.elapsed().as_secs_f64(), meshopt_seconds);
    };
    for attempt in 0..SIMPLIFY_TRIES {
        let traced = lodbake_simplify::simplify_traced(proxy, None, tried, &options, &extras)?;
        let (low, mut report) = (traced.mesh, traced.report);
        with_earlier_runs(&mut report);
        if is_closed_single_shell(&low) {
            if locking_runs > 0 {
                report.warnings.push(format!(
                    "simplifying the proxy pinched its surface; {} vertices locked around the pinches over \
                     {locking_runs} more runs",
                    extras.locked_vertices.len()
                ));
            }
            if tried != target {
                let warning = format!(
                    "simplifying the proxy to {target} pinched its surface; eased to {tried} ({} triangles) \
                     after {attempt} tries",
                    low.triangle_count()
                );
                report.warnings.push(warning.clone());
                report.stop_reason = Some(warning);
                report.target_reached = false;
            }
            return Ok((low, report));
        }
        let around_pinches = pinched_neighbourhoods(&low);
        let before = extras.locked_vertices.len();
        let mut seeds: Vec<u32> = around_pinches.iter().map(|&v| traced.sources[v as usize]).collect();
        // Collapses onto locked vertices can pinch again: each time locking adds nothing, the locks
        // reach one ring further around the pinches, in the proxy.
        while extras.locked_vertices.len() == before && !seeds.is_empty() && rings <= MAX_LOCK_RINGS {
            for _ in 0..rings {
                seeds = adjacency.grow(&seeds);
            }
            extras.locked_vertices.extend(&seeds);
            extras.locked_vertices.sort_unstable();
            extras.locked_vertices.dedup();
            if extras.locked_vertices.len() == before {
                rings += 1;
            }
        }
        if extras.locked_vertices.len() > before {
            locking_runs += 1;
        } else {
            tried = match tried {
                Target::Triangles(n) => Target::Triangles(n + n.div_ceil(4)),
                Target::Ratio(r) => Target::Ratio(r * 1.25),
                Target::MaxError { value, absolute } => Target::MaxError { value: value * 0.75, absolute },
            };
        }
    }
    let (low, mut report) = lodbake_simplify::simplify(proxy, Target::Ratio(1.0), &options)?;
    with_earlier_runs(&mut report);
    let warning = format!(
        "simplifying the proxy to {target} pinched its surface even with {} vertices locked and eased to \
         {tried}: the proxy is given unsimplified",
        extras.locked_vertices.len()
    );
    report.target = target;
    report.warnings.push(warning.clone());
    report.stop_reason = Some(warning);
    report.target_reached = false;
    Ok((low, report))
}

/// The vertices of `mesh`'s non-manifold edges (more than two triangles), of its open edges, its
/// pinched vertices ([`pinched_vertices`]) and its needles, with their neighbours: what
/// [`simplify_proxy`] locks.
fn pinched_neighbourhoods(mesh: &Mesh) -> Vec<u32> {
    let mut edges: Vec<(u32, u32)> = mesh
        .triangles()
        .flat_map(|[a, b, c]| [(a, b), (b, c), (c, a)].map(|(x, y)| (x.min(y), x.max(y))))
        .collect();
    edges.sort_unstable();
    let mut pinched: Vec<u32> = pinched_vertices(mesh);
    pinched.extend(needles(mesh).into_iter().flatten());
    for run in edges.chunk_by(|x, y| x == y) {
        if run.len() != 2 {
            pinched.extend([run[0].0, run[0].1]);
        }
    }
    pinched.sort_unstable();
    pinched.dedup();
    let mut around: Vec<u32> = edges
        .iter()
        .flat_map(|&(a, b)| [(a, b), (b, a)])
        .filter(|(a, _)| pinched.binary_search(a).is_ok())
        .map(|(_, b)| b)
        .chain(pinched.iter().copied())
        .collect();
    around.sort_unstable();
    around.dedup();
    around
}

/// Triangles under this area, relative to the squared bounding-box diagonal, count as collapsed: the
/// needles a simplification can leave next to locked vertices.
const MIN_TRIANGLE_AREA_REL: f32 = 1e-9;

/// Closed, 2-manifold at edges and vertices, consistently wound, in one piece, no needle.
fn is_closed_single_shell(mesh: &Mesh) -> bool {
    let topology = mesh.topology();
    topology.is_closed_manifold()
        && topology.inconsistently_oriented_edges == 0
        && topology.connected_components == 1
        && non_manifold_vertices(mesh) == 0
        && needles(mesh).is_empty()
}

/// The triangles of `mesh` under [`MIN_TRIANGLE_AREA_REL`].
fn needles(mesh: &Mesh) -> Vec<[u32; 3]> {
    let diagonal = mesh.bounds().diagonal();
    let min_area = MIN_TRIANGLE_AREA_REL * diagonal * diagonal;
    mesh.triangles()
        .filter(|t| {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
            0.5 * (b - a).cross(c - a).length() <= min_area
        })
        .collect()
}

/// Which mesh an LOD is made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LodSource {
    /// The input simplified with its own topology.
    KeepTopology,
    /// The remeshing proxy simplified.
    Proxy,
}

/// [`choose_lod`]'s answer and its reason, for the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LodChoice {
    pub source: LodSource,
    pub reason: String,
    /// The Hausdorff and RMS distances of the two candidates to the input, relative to the diagonal,
    /// where the caller measured them ([`with_distances`]), side by side; `None` where a candidate was
    /// not built or not measured.
    pub keep_topology_hausdorff_rel: Option<f64>,
    pub proxy_hausdorff_rel: Option<f64>,
    pub keep_topology_rms_rel: Option<f64>,
    pub proxy_rms_rel: Option<f64>,
    /// The proxy resolutions the caller built before choosing one, in the order tried (empty where
    /// the topology was kept, or the caller did not say).
    pub proxy_candidates: Vec<ProxyCandidate>,
}

/// One proxy resolution built for a [`LodChoice`]: what its LOD reached, and how far it is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProxyCandidate {
    /// Grid cells along the input's longest side ([`ProxyOptions::resolution`]).
    pub resolution: u32,
    /// Triangles its simplification reached.
    pub triangles: usize,
    /// Whether that is within [`TARGET_SLACK`] of the target ([`target_limit`]).
    pub target_reached: bool,
    /// Its Hausdorff and RMS distances to the input after fitting, relative to the diagonal; `None`
    /// where it was not measured.
    pub hausdorff_rel: Option<f64>,
    pub rms_rel: Option<f64>,
    /// Whether it is the LOD taken.
    pub chosen: bool,
}

/// How far above a triangle target the keep-topology LOD may stop and still be used (10%).
pub const TARGET_SLACK: f64 = 0.1;

/// The most triangles an LOD may have and still count as reaching `target_triangles`
/// ([`TARGET_SLACK`] above it).
pub fn target_limit(target_triangles: usize) -> usize {
    (target_triangles as f64 * (1.0 + TARGET_SLACK)).floor() as usize
}

/// The rule of issue 14: keep the topology when its simplification reached `target_triangles` within
/// [`TARGET_SLACK`] and its error (`error_rel`, relative to the diagonal: meshoptimizer's estimate from
/// [`SimplifyReport::error_rel`] or a measured Hausdorff distance) is at most `max_error_rel`; else
/// build the proxy (its distances added by [`with_distances`] where both are measured).
pub fn choose_lod(
    target_triangles: usize,
    reached_triangles: usize,
    error_rel: f64,
    max_error_rel: f64,
) -> LodChoice {
    let limit = target_limit(target_triangles);
    let (source, reason) = if reached_triangles > limit {
        (
            LodSource::Proxy,
            format!(
                "keeping the topology stops at {reached_triangles} triangles, over {limit} (target \
                 {target_triangles} + 10%)"
            ),
        )
    } else if error_rel.is_nan() || error_rel > max_error_rel {
        (
            LodSource::Proxy,
            format!(
                "keeping the topology costs an error of {error_rel:.4} of the diagonal, over {max_error_rel}"
            ),
        )
    } else {
        (
            LodSource::KeepTopology,
            format!(
                "keeping the topology reaches {reached_triangles} triangles (target {target_triangles}) \
                 with an error of {error_rel:.4} of the diagonal, at most {max_error_rel}"
            ),
        )
    };
    LodChoice {
        source,
        reason,
        keep_topology_hausdorff_rel: None,
        proxy_hausdorff_rel: None,
        keep_topology_rms_rel: None,
        proxy_rms_rel: None,
        proxy_candidates: Vec::new(),
    }
}

/// An LOD's measured distance to the input, both ways, relative to the input's diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredDistance {
    /// The largest (Hausdorff) distance.
    pub hausdorff_rel: f64,
    /// The root mean square distance.
    pub rms_rel: f64,
}

impl MeasuredDistance {
    /// What proxies of different resolutions are ranked by, lower first: the geometric mean of the
    /// largest and the RMS distance. Either alone ranks by noise where two candidates are close: at
    /// 500 triangles the largest alone took BrainStem's 32-cell proxy (2.93% of the diagonal, RMS 0.69%)
    /// over the 48-cell one (3.07%, RMS 0.59%, its mapped FLIP lower), and the RMS alone would take the
    /// engine's 32-cell proxy (9.03%, RMS 1.285%) over the 48-cell one (8.55%, 1.289%, its FLIP lower).
    pub fn rank(&self) -> f64 {
        (self.hausdorff_rel * self.rms_rel).sqrt()
    }
}

/// What the caller measured of the kept topology's LOD, for [`with_distances`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeptMeasure {
    pub distance: MeasuredDistance,
    /// Whether it reached the target within [`TARGET_SLACK`] ([`target_limit`]).
    pub target_reached: bool,
    /// Whether it is one closed, manifold piece.
    pub closed_single_piece: bool,
}

/// [`choose_lod`]'s choice of the proxy, made again with both candidates' measured distances to the
/// input, which it reports side by side. Where the kept topology reached the target in one closed
/// piece, past the error bound, the proxy is taken only if it is closer by the RMS distance as well as
/// by the largest one: a kept topology that lost one thin feature has a large Hausdorff distance and
/// is still nearer everywhere else, and a proxy that is not nearer overall loses what that topology
/// has, the parts apart and the silhouette's other features (the skinned Monster at 500 of its 884
/// triangles: kept 6.9% of the diagonal at most, 0.18% RMS; its proxies 4.5 to 6.3% and 0.29 to
/// 0.86%; the demo's FLIP with the maps 0.055 kept, 0.124 the 32-cell proxy, its legs and claws
/// merged into blocks). A kept topology
/// in open or several pieces stays refused however near it measures: past the bound it can be shreds
/// of open shells that the distances do not see (the ReciprocatingSaw kept at 426 triangles: 7.9% of
/// the diagonal, its proxy 8.4%, one closed shell that looks like the saw).
pub fn with_distances(choice: LodChoice, kept: KeptMeasure, proxy: MeasuredDistance) -> LodChoice {
    let distances = format!(
        "the proxy's Hausdorff distance is {:.4} of the diagonal (RMS {:.4}), keeping the topology's \
         {:.4} (RMS {:.4})",
        proxy.hausdorff_rel, proxy.rms_rel, kept.distance.hausdorff_rel, kept.distance.rms_rel
    );
    let proxy_closer =
        proxy.hausdorff_rel < kept.distance.hausdorff_rel && proxy.rms_rel < kept.distance.rms_rel;
    let (source, reason) = if choice.source == LodSource::Proxy
        && kept.target_reached
        && kept.closed_single_piece
        && !proxy_closer
    {
        (
            LodSource::KeepTopology,
            format!(
                "{}; {distances}: the kept topology is one closed piece and the proxy is not closer by \
                 both, so the topology is kept",
                choice.reason
            ),
        )
    } else {
        (choice.source, format!("{}; {distances}", choice.reason))
    };
    LodChoice {
        source,
        reason,
        keep_topology_hausdorff_rel: Some(kept.distance.hausdorff_rel),
        proxy_hausdorff_rel: Some(proxy.hausdorff_rel),
        keep_topology_rms_rel: Some(kept.distance.rms_rel),
        proxy_rms_rel: Some(proxy.rms_rel),
        ..choice
    }
}

/// Vertices whose triangles do not form one fan (one cycle of neighbours, or one open path on a
/// border): a pinch where two sheets of surface touch at a point. lodbake-mesh's
/// [`lodbake_mesh::TopologyStats`] counts non-manifold edges but not these, which surface nets can make.
pub fn non_manifold_vertices(mesh: &Mesh) -> usize {
    pinched_vertices(mesh).len()
}

/// The vertices [`non_manifold_vertices`] counts.
pub fn pinched_vertices(mesh: &Mesh) -> Vec<u32> {
    // (vertex, link edge from, link edge to) for each corner: the edge opposite the corner, in the
    // triangle's direction.
    let mut links: Vec<(u32, u32, u32)> = Vec::with_capacity(mesh.indices.len());
    for [a, b, c] in mesh.triangles() {
        links.extend([(a, b, c), (b, c, a), (c, a, b)]);
    }
    links.sort_unstable();
    links
        .chunk_by(|x, y| x.0 == y.0)
        .filter(|fan| {
            let next = |from: u32| fan.binary_search_by_key(&from, |l| l.1).ok().map(|k| fan[k].2);
            if fan.windows(2).any(|w| w[0].1 == w[1].1) {
                return true;
            }
            let mut targets: Vec<u32> = fan.iter().map(|l| l.2).collect();
            targets.sort_unstable();
            if targets.windows(2).any(|w| w[0] == w[1]) {
                return true;
            }
            // A border vertex's fan starts where no link edge arrives; an inner one anywhere.
            let start =
                fan.iter().map(|l| l.1).find(|f| targets.binary_search(f).is_err()).unwrap_or(fan[0].1);
            let (mut at, mut visited) = (start, 0);
            while let Some(to) = next(at) {
                visited += 1;
                at = to;
                if at == start {
                    break;
                }
            }
            visited != fan.len()
        })
        .map(|fan| fan[0].0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pinched_vertices_are_counted() {
        use lodbake_mesh::Vec3;
        // Two triangles sharing only vertex 0: a bow tie.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y];
        let bow_tie = Mesh::new(p.clone(), vec![0, 1, 2, 0, 3, 4]);
        assert_eq!(non_manifold_vertices(&bow_tie), 1);
        // A fan of two triangles is one open path around vertex 0.
        assert_eq!(non_manifold_vertices(&Mesh::new(p, vec![0, 1, 2, 0, 2, 3])), 0);
        // A closed tetrahedron has none.
        let tetrahedron =
            Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z], vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
        assert_eq!(non_manifold_vertices(&tetrahedron), 0);
    }

    #[test]
    fn options_out_of_range_are_refused_with_the_value() {
        assert!(ProxyOptions::default().check().is_ok());
        for resolution in [0, 7, 513] {
            let message = ProxyOptions { resolution, ..Default::default() }.check().unwrap_err().to_string();
            assert!(message.contains(&format!("got {resolution}")), "{message}");
        }
        for offset in [0.4, f32::NAN, 2.5] {
            assert!(
                ProxyOptions { offset_voxels: offset, ..Default::default() }.check().is_err(),
                "{offset}"
            );
        }
        assert!(ProxyOptions { closing_voxels: 9.0, ..Default::default() }.check().is_err());
    }

    #[test]
    fn choice_keeps_the_topology_only_near_the_target_and_under_the_bound() {
        assert_eq!(choose_lod(500, 550, 0.01, 0.02).source, LodSource::KeepTopology);
        let over = choose_lod(500, 551, 0.01, 0.02);
        assert_eq!(over.source, LodSource::Proxy);
        assert!(over.reason.contains("551") && over.reason.contains("550"), "{}", over.reason);
        assert_eq!(choose_lod(500, 400, 0.03, 0.02).source, LodSource::Proxy);
        assert_eq!(choose_lod(500, 400, f64::NAN, 0.02).source, LodSource::Proxy);
    }

    #[test]
    fn measured_past_the_bound_a_closed_kept_topology_stays_unless_the_proxy_is_closer_by_both() {
        let past_the_bound = choose_lod(500, 498, 0.072, 0.05);
        assert_eq!(past_the_bound.source, LodSource::Proxy);
        let distance = |hausdorff_rel, rms_rel| MeasuredDistance { hausdorff_rel, rms_rel };
        let kept = KeptMeasure {
            distance: distance(0.072, 0.0018),
            target_reached: true,
            closed_single_piece: true,
        };
        // The proxy nearer at most but farther overall: kept, the reason saying why, all reported.
        let choice = with_distances(past_the_bound.clone(), kept, distance(0.046, 0.0077));
        assert_eq!(choice.source, LodSource::KeepTopology, "{}", choice.reason);
        assert!(choice.reason.contains("0.0460") && choice.reason.contains("kept"), "{}", choice.reason);
        assert_eq!(
            [
                choice.keep_topology_hausdorff_rel,
                choice.proxy_hausdorff_rel,
                choice.keep_topology_rms_rel,
                choice.proxy_rms_rel
            ],
            [Some(0.072), Some(0.046), Some(0.0018), Some(0.0077)]
        );
        // Closer by both: the proxy. In open pieces, or short of the target: the proxy whatever it measures.
        assert_eq!(
            with_distances(past_the_bound.clone(), kept, distance(0.046, 0.0017)).source,
            LodSource::Proxy
        );
        let open = KeptMeasure { closed_single_piece: false, ..kept };
        assert_eq!(
            with_distances(past_the_bound.clone(), open, distance(0.08, 0.01)).source,
            LodSource::Proxy
        );
        let stalled = choose_lod(500, 900, 0.01, 0.05);
        let short = KeptMeasure { target_reached: false, ..kept };
        assert_eq!(with_distances(stalled, short, distance(0.08, 0.01)).source, LodSource::Proxy);
    }
}
