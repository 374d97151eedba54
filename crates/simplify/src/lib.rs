//! lodbake-simplify: a million-triangle mesh down to a few hundred triangles with meshoptimizer, and
//! error-bounded LOD chains.
//!
//! In: a [`Mesh`] (positions and indices; UVs, normals and tangents optional) and a [`Target`]: a
//! triangle count, a ratio of the input, or an error bound. Out: the simplified [`Mesh`] (compact
//! vertices, no zero-area triangles, UV seams kept, normals recomputed smooth across seams or carried)
//! and a [`SimplifyReport`]: counts, meshoptimizer's error in its relative unit, in object units and
//! relative to the bounding-box diagonal, the welding done, and why a target was not reached.
//!
//! The stage welds first (meshoptimizer cannot collapse across split vertices), then runs
//! `meshopt_simplifyWithUpdate` with no error bound for count targets (small bounds stall meshoptimizer
//! far above a few hundred triangles), which also moves the kept vertices to where the quadric error is
//! least. Measured by `cargo bench -p lodbake-simplify` on the 4M-triangle bumpy sphere at 500
//! triangles: RMS distance from the input's vertices to the result 0.272% of the diagonal, against
//! 0.308% when the input positions are kept and 0.440% when normals are weighed in the metric. So
//! positions drive the metric; UVs are attributes (their seams and distortion matter to the bake),
//! normals are not by default: the baked normal map carries the shading, and they are recomputed.
//!
//! Large inputs (1M triangles and up, [`SimplifyExtras::partitions`]) are first cut into spatial
//! partitions simplified in parallel with their shared vertices locked, then finished in one pass:
//! meshoptimizer is single-threaded, this keeps every core busy. The partition count comes from the
//! triangle count, not the thread count, and each partition is sequential inside, so the output is
//! byte-identical whatever the thread count; with one partition it is the single pass of before.
//!
//! For hard-surface and multi-part input ([`SimplifyExtras`], [`simplify_parts`]): welding by position
//! alone (UV and normal seams no longer stop the collapses, for LODs that get a new atlas), parts
//! under a size pruned before simplifying with the count and area reported, parts placed by
//! transforms merged into one world-space mesh, and a repair after simplifying that removes
//! coincident opposite-wound pairs, repeated triangles and zero-area triangles. Open borders are
//! weighed by meshoptimizer's own border quadrics, and edge collapses never join separate shells.
//! Optional fitting passes ([`SimplifyExtras::fit_passes`]) move the result's vertices towards the
//! input's surface after meshoptimizer; [`fit_simplified`] runs them on a mesh simplified from
//! something else (a remeshing proxy of the input).

mod fit;
mod lod_chain;
mod normals;
mod partition;
mod parts;
mod repair;
mod report;
mod simplify;
mod target;

pub use fit::fit_simplified;
pub use lod_chain::{simplify_lod_chain, simplify_lod_chain_with};
pub use lodbake_mesh::Mesh;
pub use parts::{Part, merge_parts, simplify_parts};
pub use report::{SimplifyError, SimplifyReport};
pub use simplify::{Traced, simplify, simplify_traced, simplify_with, simplify_with_surface};
pub use target::Target;

use serde::Serialize;

/// What the output's vertex normals are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalMode {
    /// Angle-weighted normals of the simplified surface, one per position (smooth across UV seams).
    /// Right when a normal map will carry the shading.
    #[default]
    Recompute,
    /// The input's normals, weighed in the error metric with `normal_weight` and updated by
    /// meshoptimizer, then renormalised; hard edges (split normals) are kept as seams. Computed as for
    /// `Recompute` when the input has none.
    Carry,
}

/// meshoptimizer's trade of geometric error for evenly sized, well-shaped triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regularization {
    /// Smallest error, long thin triangles allowed.
    Off,
    /// `meshopt_SimplifyRegularizeLight`: a small cost in error for triangles a bake and a UV atlas
    /// handle better.
    Light,
    /// `meshopt_SimplifyRegularize`: more regular still, at a larger cost.
    Full,
    /// `Light`, unless it costs more than [`ADAPTIVE_MAX_ERROR_RATIO`] times the error of `Off` at
    /// the same target, then `Off`: the sharp creases of CAD parts, which evenly shaped triangles
    /// cut. Measured at 500 triangles with 3 fitting passes (meshoptimizer's error, % of the
    /// diagonal): fandisk 0.56 light against 0.09 off, so off, which takes its Hausdorff distance
    /// from 0.36% to 0.19% and its RMS from 0.037% to 0.016%; the scans 1.1 to 1.3 times, so light,
    /// whose evenly shaped triangles the fitting passes bring closer (rocker-arm's Hausdorff 0.82%
    /// light, 1.21% off). Both are tried on inputs simplified in one pass (under
    /// [`SimplifyExtras::partitions`]' 1M triangles); partitioned ones get `Light`.
    #[default]
    Adaptive,
}

/// How much more error `Light` may cost than `Off` and still be kept by [`Regularization::Adaptive`].
pub const ADAPTIVE_MAX_ERROR_RATIO: f32 = 2.0;

/// How [`simplify`] and [`simplify_lod_chain`] work. `Default` is what `lodbake simplify` does without
/// flags.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimplifyOptions {
    /// Weld grid cell, relative to the bounding-box diagonal (default 1e-6: float noise of exported
    /// meshes, far below any triangle's size). 0 welds exactly equal positions only. Vertices whose UVs
    /// (or, with [`NormalMode::Carry`], normals) differ stay split: those are seams.
    pub weld_tolerance_rel: f32,
    /// Keep the vertices of open borders exactly where they are (default false), so that neighbouring
    /// pieces (terrain tiles) still meet.
    pub lock_border: bool,
    /// Let meshoptimizer remove small disconnected pieces once collapsing them would cost more error
    /// than removing them (default false).
    pub prune: bool,
    /// When the topology-preserving simplifier stalls above a triangle-count target, finish with
    /// meshoptimizer's sloppy simplifier, which may merge pieces and open holes (default false).
    pub allow_sloppy: bool,
    pub normals: NormalMode,
    /// Weight of u and v in the error metric (default 1.0): a UV change of 0.01 costs as much as moving
    /// a vertex by 1% of the extent. 0 leaves UVs out of the metric; seams are kept either way.
    pub uv_weight: f32,
    /// Weight of each normal component with [`NormalMode::Carry`] (default 0.5, meshoptimizer's
    /// suggestion for unit normals); unused with `Recompute`.
    pub normal_weight: f32,
    pub regularize: Regularization,
    /// Keep the input's vertex positions (the output vertices are a subset of the input's) instead of
    /// letting meshoptimizer move them to lower the error (default false).
    pub keep_input_positions: bool,
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            weld_tolerance_rel: 1e-6,
            lock_border: false,
            prune: false,
            allow_sloppy: false,
            normals: NormalMode::Recompute,
            uv_weight: 1.0,
            normal_weight: 0.5,
            regularize: Regularization::Adaptive,
            keep_input_positions: false,
        }
    }
}

/// The stage's settings for large inputs (parallel partitions) and for hard-surface and multi-part
/// input (welding by position, pruning small parts, output repair). Apart from [`SimplifyOptions`] so
/// that code building that struct field by field keeps compiling; [`simplify`] and
/// [`simplify_lod_chain`] use `SimplifyExtras::default()`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimplifyExtras {
    /// Spatial partitions simplified in parallel (each with the vertices it shares with the others
    /// locked) before one final pass over the stitched result. 0 (default): chosen from the triangle
    /// count after welding, 1 below 1M triangles, then a power of two leaving at least 500k triangles
    /// per partition, at most 16 (4 for the demo's bumpy sphere, 3,995,148 triangles once welded).
    /// 1: a single pass, the stage as it was before partitions, byte for byte. Never depends on the
    /// thread count, so the output does not either; `RAYON_NUM_THREADS` only changes how many
    /// partitions run at once. On that sphere to 500 triangles the 4 partitions gave an RMS distance
    /// of 0.248% of the diagonal against the single pass's 0.272% (`cargo bench -p lodbake-simplify`).
    pub partitions: usize,
    /// Weld by position alone before simplifying (default false), dropping the input's UVs and
    /// normals, so that UV and normal seams no longer hold collapses back: for LODs that get a new
    /// atlas and a baked normal map. Normals are recomputed; `NormalMode::Carry` is ignored.
    pub geometry_only: bool,
    /// Before simplifying, remove every connected part (connected through shared positions) whose
    /// bounding-box diagonal is under this size, in object units (default 0: none; the report gives
    /// the count and area removed). Lets the triangle budget go to the parts that are seen.
    pub prune_smaller_than: f32,
    /// After simplifying, remove triangle pairs on the same three positions with opposite winding
    /// (both: a zero-volume fin that viewers draw differently), repeated same-winding copies (all but
    /// one) and triangles of zero area (under 1e-12 of the squared diagonal). Default true; no
    /// manifold surface has any of these, so results on clean input are unchanged.
    pub repair: bool,
    /// Gauss-Newton passes after meshoptimizer that move the result's vertices towards the input's
    /// surface, lowering the RMS distance between the input and the result both ways (0: none, the
    /// default; 2 to 4 are enough, each costs about one closest-point query per sampled input vertex,
    /// at most 100k, and 16 per result triangle). On the 4M bumpy sphere to 500 triangles 3 passes took the RMS from 0.248% to
    /// 0.150% of the diagonal and the max from 1.53% to 0.74% (MeshLab's quadric decimation: 0.202%
    /// and 0.997%); off by default until measured on more inputs. Borders stay put with `lock_border`; nothing moves with
    /// `keep_input_positions`. The report gives the RMS before and after.
    pub fit_passes: usize,
    /// With recomputed normals ([`NormalMode::Recompute`], or `Carry` on an input without normals):
    /// where the faces around a vertex meet at more than this angle, in degrees (0 to 180), the vertex
    /// is split and each side gets its own normal, so a hard edge stays hard. 0 (the default): smooth
    /// everywhere, one normal per position. What a CAD part or a hard-surface asset needs when its own
    /// hard edges (split normals) cannot be kept as seams.
    pub crease_angle_deg: f32,
    /// Input vertices that must neither move nor collapse away (default none), matched by position
    /// after welding; other vertices may still collapse onto them. Honoured by the single pass of
    /// inputs under [`SimplifyExtras::partitions`]' 1M triangles. What lodbake-proxy locks around the
    /// places where a simplification pinched its surface, to run it again without the pinch.
    #[serde(skip)]
    pub locked_vertices: Vec<u32>,
}

impl Default for SimplifyExtras {
    fn default() -> Self {
        SimplifyExtras {
            partitions: 0,
            geometry_only: false,
            prune_smaller_than: 0.0,
            repair: true,
            fit_passes: 0,
            crease_angle_deg: 0.0,
            locked_vertices: Vec::new(),
        }
    }
}

impl SimplifyExtras {
    /// Rejects a prune size that is negative or not finite, and a crease angle outside 0 to 180.
    pub fn check(&self) -> Result<(), SimplifyError> {
        let size = self.prune_smaller_than;
        if !(size.is_finite() && size >= 0.0) {
            return Err(SimplifyError::InvalidOptions(format!(
                "prune size must be a finite number of at least 0 (got {size})"
            )));
        }
        let crease = self.crease_angle_deg;
        if !(0.0..=180.0).contains(&crease) {
            return Err(SimplifyError::InvalidOptions(format!(
                "crease angle must be 0 to 180 degrees (got {crease})"
            )));
        }
        Ok(())
    }
}

impl SimplifyOptions {
    /// Rejects weights and tolerances that are negative or not finite.
    pub fn check(&self) -> Result<(), SimplifyError> {
        for (name, value) in [
            ("weld tolerance", self.weld_tolerance_rel),
            ("UV weight", self.uv_weight),
            ("normal weight", self.normal_weight),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimplifyError::InvalidOptions(format!(
                    "{name} must be a finite number of at least 0 (got {value})"
                )));
            }
        }
        Ok(())
    }
}
