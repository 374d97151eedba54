//! lodbake-metrics: how far a simplified, normal-mapped LOD is from its original.
//!
//! Two families of measures, both deterministic whatever the thread count:
//!
//! - **Image metrics** ([`compare_images`]): in, two renders of the same view as [`image::RgbaImage`]
//!   (alpha = 0 marks background); out, [`ImageMetrics`] (PSNR, SSIM on luma, FLIP mean / p95 / max),
//!   each over the union of the two foreground masks, and a FLIP heat map
//!   ([`ImageComparison::heatmap`]).
//! - **Geometric error** ([`geometric_error`]), Metro-style (Cignoni, Rocchini & Scopigno 1998): in, two
//!   [`lodbake_mesh::Mesh`]es; out, [`GeometricError`]: area-uniform samples on each surface, the closest
//!   point on the other surface through a BVH, one-sided and symmetric Hausdorff, mean and RMS distance in
//!   object units and relative to the bounding-box diagonal of the reference mesh, and the mean angle
//!   between interpolated normals at corresponding points.

mod error;
mod flip;
mod geometric;
mod image_metrics;
mod psnr;
mod sampling;
mod ssim;

pub use error::MetricsError;
pub use geometric::{
    GeometricError, GeometricErrorOptions, OneSidedError, geometric_error, geometric_error_in_tree,
};
pub use image_metrics::{ImageComparison, ImageMetrics, ImageMetricsOptions, compare_images};
pub use nv_flip::DEFAULT_PIXELS_PER_DEGREE;
