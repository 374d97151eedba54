//! What a simplification did, and what stops one.

use crate::{NormalMode, Regularization, Target};
use lodbake_mesh::WeldReport;
use serde::Serialize;

/// Input the simplifier cannot work on. Messages are one line, for the caller to prefix with the file.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimplifyError {
    #[error("{0}")]
    InvalidTarget(String),
    #[error("{0}")]
    InvalidOptions(String),
    #[error("{0}")]
    InvalidMesh(String),
    /// Every triangle collapsed or was degenerate: nothing a later stage could use.
    #[error("{0}")]
    NothingLeft(String),
}

/// The figures of one simplification (one LOD level). Errors are meshoptimizer's estimate of how far the
/// result strays from its input (a quadric-based distance, close to the Hausdorff distance for smooth
/// surfaces), given three ways.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimplifyReport {
    pub target: Target,
    /// The triangle count asked for, once a ratio is resolved; `None` for an error bound.
    pub target_triangles: Option<usize>,
    pub input_triangles: usize,
    pub input_vertices: usize,
    pub output_triangles: usize,
    pub output_vertices: usize,
    /// Whether the result meets the target: at most `target_triangles` triangles (an error bound is
    /// always met).
    pub target_reached: bool,
    /// Why the triangle count stayed above the target, when it did.
    pub stop_reason: Option<String>,
    /// The target was at or above the input's size: the output is the input, unchanged.
    pub passed_through: bool,
    /// The topology-preserving simplifier stalled and `allow_sloppy` let the sloppy one finish (holes
    /// and merged pieces are possible).
    pub sloppy_used: bool,
    /// The regularization meshoptimizer ran with: what was asked, `Adaptive` resolved to `Off` or
    /// `Light`; `None` where it did not run (a pass-through). For a whole asset, what every primitive
    /// ran with, `Adaptive` where they differ.
    pub regularization: Option<Regularization>,
    /// The welding done first; `None` when the mesh passed through.
    pub weld: Option<WeldReport>,
    /// meshoptimizer's unit of relative error: the largest side of the input's bounding box.
    pub meshopt_extent_object_units: f32,
    /// meshoptimizer's error relative to `meshopt_extent_object_units`.
    pub error_rel_meshopt: f32,
    pub error_object_units: f32,
    /// Error relative to the input's bounding-box diagonal.
    pub error_rel: f32,
    /// Error since the first input of an LOD chain (the sum of the levels' errors, an upper bound by
    /// the triangle inequality); equals `error_object_units` for a single simplification.
    pub accumulated_error_object_units: f32,
    /// `accumulated_error_object_units` relative to the first input's bounding-box diagonal.
    pub accumulated_error_rel: f32,
    /// How the output's normals were made; `None` when the mesh passed through unchanged.
    pub normals: Option<NormalMode>,
    /// Attributes of the input the output does not have (tangents: recompute them on the result).
    pub dropped_attributes: Vec<&'static str>,
    /// Disconnected pieces removed by `prune`; `None` without it.
    pub pruned_components: Option<usize>,
    /// Zero-area triangles left by the collapses and removed.
    pub degenerate_triangles_removed: usize,
    /// Parts under `SimplifyExtras::prune_smaller_than` removed before simplifying.
    pub pruned_small_parts: usize,
    /// Their surface area, in squared object units.
    pub pruned_area: f32,
    /// Their share of the input's surface area (0 to 1).
    pub pruned_area_fraction: f32,
    /// Pairs of coincident, oppositely wound triangles removed after simplifying (both of each pair).
    pub coincident_pairs_removed: usize,
    /// Repeated copies of a triangle (same positions, same winding) removed after simplifying.
    pub duplicate_triangles_removed: usize,
    /// Spatial partitions simplified in parallel before the final pass (1: a single pass).
    pub partitions: usize,
    /// Vertices locked because two partitions share them (0 with one partition).
    pub partition_shared_vertices: usize,
    /// Seconds spent on the partitions (included in `meshopt_seconds`).
    pub partition_seconds: f64,
    /// RMS distance between the input and the result before and after the fitting passes
    /// (`SimplifyExtras::fit_passes`, [`crate::fit_simplified`]), relative to the input's diagonal:
    /// the mean squares of the two directions' matched samples averaged; 0 without them.
    pub fit_rms_before_rel: f32,
    pub fit_rms_after_rel: f32,
    /// Seconds spent fitting.
    pub fit_seconds: f64,
    /// Everything a build log should show: pass-through, stalls, sloppy fallback, dropped data.
    pub warnings: Vec<String>,
    /// Whole stage: checks, welding, simplification, compaction, normals.
    pub seconds: f64,
    /// The part spent inside meshoptimizer's simplifier.
    pub meshopt_seconds: f64,
}
