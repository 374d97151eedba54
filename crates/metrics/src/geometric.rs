//! Metro-style geometric error between two surfaces (Cignoni, Rocchini & Scopigno 1998): distances from
//! points sampled on each surface to the closest point of the other one.

use crate::MetricsError;
use crate::sampling::{SurfacePoint, sample_surface};
use lodbake_mesh::{
    BoxTree, Mesh, MeshError, MeshRef, NormalWeighting, SearchScratch, SurfaceIndex, Vec3, closest_in_tree,
};
use rayon::prelude::*;
use serde::Serialize;
use std::borrow::Cow;

/// Options of [`geometric_error`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GeometricErrorOptions {
    /// Points sampled on each of the two surfaces. Default 200 000, 20 times the 10 000 with which the
    /// tests see the mean move by under 2% between seeds. The sampled Hausdorff distance is a lower bound
    /// of the exact one that tightens as this grows.
    pub samples_per_side: usize,
    /// Seed of the sampling; the same seed gives the same samples, hence the same figures. Default
    /// [`GeometricErrorOptions::DEFAULT_SEED`].
    pub seed: u64,
}

impl GeometricErrorOptions {
    pub const DEFAULT_SEED: u64 = 0x6c6f_6462_616b_6531;
}

impl Default for GeometricErrorOptions {
    fn default() -> Self {
        GeometricErrorOptions { samples_per_side: 200_000, seed: GeometricErrorOptions::DEFAULT_SEED }
    }
}

/// Distances from the samples of one surface to the other surface. Distances are in the meshes' units;
/// `_rel` figures are divided by the reference mesh's bounding-box diagonal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OneSidedError {
    pub samples: usize,
    /// Largest sampled distance: the one-sided Hausdorff distance as far as the samples see it (a lower
    /// bound of the exact one).
    pub hausdorff: f64,
    pub hausdorff_rel: f64,
    pub mean: f64,
    pub mean_rel: f64,
    /// Root mean square distance.
    pub rms: f64,
    pub rms_rel: f64,
    /// Mean angle between the interpolated vertex normal at each sample and the one at its closest point.
    pub normal_angle_mean_deg: f64,
}

/// Both one-sided errors and their symmetric combination.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GeometricError {
    /// Bounding-box diagonal of the reference mesh: the unit of every `_rel` figure.
    pub reference_diagonal: f64,
    /// Samples on the reference, distances to the test surface: detail the test mesh lost.
    pub reference_to_test: OneSidedError,
    /// Samples on the test mesh, distances to the reference surface: where the test mesh strays.
    pub test_to_reference: OneSidedError,
    /// Symmetric Hausdorff distance: the larger one-sided one.
    pub hausdorff: f64,
    pub hausdorff_rel: f64,
    /// Mean over the samples of both sides.
    pub mean: f64,
    pub mean_rel: f64,
    /// RMS over the samples of both sides.
    pub rms: f64,
    pub rms_rel: f64,
    /// Mean normal angle over the samples of both sides.
    pub normal_angle_mean_deg: f64,
}

/// Measures how far `test` (e.g. a simplified LOD) is from `reference` (the original). Meshes without
/// normals get angle-weighted vertex normals for the angle figures. Triangles of zero area are neither
/// sampled nor measured against. The result is the same for any number of threads.
pub fn geometric_error(
    reference: &Mesh,
    test: &Mesh,
    options: &GeometricErrorOptions,
) -> Result<GeometricError, MetricsError> {
    measure(reference, test, options, |reference| SurfaceIndex::new(MeshRef::from(reference)))
}

/// [`geometric_error`] with the closest points on `reference` searched in `reference_tree`, a tree
/// already built over its triangles (such as the bake's BVH, `lodbake_bake::BakeTracer`), instead of an
/// index of its own: the same figures, without building one (about 45 bytes and a sort per reference
/// triangle). A tree of another triangle count is refused as [`MetricsError::TreeMismatch`].
pub fn geometric_error_in_tree(
    reference: &Mesh,
    reference_tree: &(impl BoxTree + Sync),
    test: &Mesh,
    options: &GeometricErrorOptions,
) -> Result<GeometricError, MetricsError> {
    if reference_tree.mesh_triangle_count() != reference.triangle_count() {
        return Err(MetricsError::TreeMismatch {
            tree_triangles: reference_tree.mesh_triangle_count(),
            reference_triangles: reference.triangle_count(),
        });
    }
    measure(reference, test, options, |_| Some(reference_tree))
}

/// Both sides, the reference's closest points through what `reference_index` gives for it (`None`: no
/// triangle of non-zero area).
fn measure<T: BoxTree + Sync>(
    reference: &Mesh,
    test: &Mesh,
    options: &GeometricErrorOptions,
    reference_index: impl FnOnce(&Mesh) -> Option<T>,
) -> Result<GeometricError, MetricsError> {
    if options.samples_per_side == 0 {
        return Err(MetricsError::NoSamples);
    }
    // The large buffers first, fallibly: a sample count the memory cannot hold fails now, not after
    // the surface indices are built.
    let samples = options.samples_per_side;
    let mut reference_samples = buffer(samples, "the reference surface's samples")?;
    let mut test_samples = buffer(samples, "the test surface's samples")?;
    let mut distances = buffer(samples, "the per-sample distances")?;
    let reference = with_normals(reference, "reference")?;
    let test = with_normals(test, "test")?;
    let no_surface = |which, mesh: &Mesh| MetricsError::InvalidMesh {
        which,
        problem: MeshError::AllDegenerate(mesh.triangle_count()),
    };
    let reference_index = reference_index(&reference).ok_or_else(|| no_surface("reference", &reference))?;
    let test_index = SurfaceIndex::new(MeshRef::from(&*test)).ok_or_else(|| no_surface("test", &test))?;
    let diagonal = f64::from(reference.bounds().diagonal());

    if !sample_surface(&reference, samples, options.seed, &mut reference_samples) {
        return Err(no_surface("reference", &reference));
    }
    if !sample_surface(&test, samples, options.seed.wrapping_add(1), &mut test_samples) {
        return Err(no_surface("test", &test));
    }
    let forward = SideSums::measure(&reference, &reference_samples, &test, &test_index, &mut distances);
    let backward = SideSums::measure(&test, &test_samples, &reference, &reference_index, &mut distances);

    let both = SideSums {
        samples: forward.samples + backward.samples,
        max: forward.max.max(backward.max),
        sum: forward.sum + backward.sum,
        sum_squares: forward.sum_squares + backward.sum_squares,
        angle_sum_deg: forward.angle_sum_deg + backward.angle_sum_deg,
    };
    let symmetric = both.summary(diagonal);
    Ok(GeometricError {
        reference_diagonal: diagonal,
        reference_to_test: forward.summary(diagonal),
        test_to_reference: backward.summary(diagonal),
        hausdorff: symmetric.hausdorff,
        hausdorff_rel: symmetric.hausdorff_rel,
        mean: symmetric.mean,
        mean_rel: symmetric.mean_rel,
        rms: symmetric.rms,
        rms_rel: symmetric.rms_rel,
        normal_angle_mean_deg: symmetric.normal_angle_mean_deg,
    })
}

/// An empty vector with room for `len` items, or [`MetricsError::OutOfMemory`] naming `what`.
fn buffer<T>(len: usize, what: &'static str) -> Result<Vec<T>, MetricsError> {
    let mut buffer = Vec::new();
    buffer.try_reserve_exact(len).map_err(|_| MetricsError::OutOfMemory {
        what,
        bytes: (len as u64).saturating_mul(size_of::<T>() as u64),
    })?;
    Ok(buffer)
}

/// The mesh with vertex normals: itself if it has them, else a copy of its geometry with computed ones.
/// Also checks what the queries read (indices, finite positions and normals), so that a broken mesh is
/// an error and not a panic or a NaN figure. Cheaper than [`Mesh::validate`], which also sorts every
/// triangle to count duplicates.
fn with_normals<'a>(mesh: &'a Mesh, which: &'static str) -> Result<Cow<'a, Mesh>, MetricsError> {
    let invalid = |problem| MetricsError::InvalidMesh { which, problem };
    if !mesh.indices.len().is_multiple_of(3) {
        return Err(invalid(MeshError::IndexCountNotTriangles(mesh.indices.len())));
    }
    if mesh.indices.is_empty() {
        return Err(invalid(MeshError::Empty));
    }
    let vertex_count = mesh.vertex_count();
    if let Some(position) = mesh.indices.iter().position(|&i| i as usize >= vertex_count) {
        let index = mesh.indices[position];
        return Err(invalid(MeshError::IndexOutOfRange { triangle: position / 3, index, vertex_count }));
    }
    let non_finite = |attribute, values: &[Vec3]| {
        values.iter().position(|v| !v.is_finite()).map(|vertex| {
            invalid(MeshError::NonFinite { attribute, vertex, value: values[vertex].to_string() })
        })
    };
    if let Some(error) = non_finite("POSITION", &mesh.positions) {
        return Err(error);
    }
    let Some(normals) = &mesh.normals else {
        let mut copy = Mesh::new(mesh.positions.clone(), mesh.indices.clone());
        copy.compute_normals(NormalWeighting::Angle);
        return Ok(Cow::Owned(copy));
    };
    if normals.len() != vertex_count {
        let len = normals.len();
        return Err(invalid(MeshError::AttributeLength { attribute: "NORMAL", len, vertex_count }));
    }
    match non_finite("NORMAL", normals) {
        Some(error) => Err(error),
        None => Ok(Cow::Borrowed(mesh)),
    }
}

/// Running sums of one or both sides, in f64 and added in sample order.
struct SideSums {
    samples: usize,
    max: f64,
    sum: f64,
    sum_squares: f64,
    angle_sum_deg: f64,
}

impl SideSums {
    /// Distances and normal angles from the `samples` of `from` to the surface `to` (indexed by `index`),
    /// through `per_sample`, a buffer with room for one (distance, angle) pair per sample.
    fn measure(
        from: &Mesh,
        samples: &[SurfacePoint],
        to: &Mesh,
        index: &(impl BoxTree + Sync),
        per_sample: &mut Vec<(f32, f32)>,
    ) -> SideSums {
        samples
            .par_iter()
            .map_init(SearchScratch::default, |scratch, sample| {
                let p = point_on(from, sample.triangle, sample.barycentric);
                let closest = closest_in_tree(index, p, scratch);
                let n_from = normal_on(from, sample.triangle, sample.barycentric);
                let n_to = normal_on(to, closest.triangle, closest.barycentric);
                // atan2 of |cross| and dot stays accurate near 0 degrees, where acos(dot) does not.
                let angle = n_from.cross(n_to).length().atan2(n_from.dot(n_to)).to_degrees();
                (closest.distance_squared.sqrt(), angle)
            })
            .collect_into_vec(per_sample);
        let mut sums =
            SideSums { samples: samples.len(), max: 0.0, sum: 0.0, sum_squares: 0.0, angle_sum_deg: 0.0 };
        for &(distance, angle) in per_sample.iter() {
            let d = f64::from(distance);
            sums.max = sums.max.max(d);
            sums.sum += d;
            sums.sum_squares += d * d;
            sums.angle_sum_deg += f64::from(angle);
        }
        sums
    }

    fn summary(&self, diagonal: f64) -> OneSidedError {
        let n = self.samples as f64;
        let (mean, rms) = (self.sum / n, (self.sum_squares / n).sqrt());
        OneSidedError {
            samples: self.samples,
            hausdorff: self.max,
            hausdorff_rel: self.max / diagonal,
            mean,
            mean_rel: mean / diagonal,
            rms,
            rms_rel: rms / diagonal,
            normal_angle_mean_deg: self.angle_sum_deg / n,
        }
    }
}

fn point_on(mesh: &Mesh, triangle: u32, barycentric: Vec3) -> Vec3 {
    let [a, b, c] = mesh.triangle_positions(triangle as usize);
    a * barycentric.x + b * barycentric.y + c * barycentric.z
}

/// The interpolated vertex normal, or the face normal where the vertex normals cancel out.
fn normal_on(mesh: &Mesh, triangle: u32, barycentric: Vec3) -> Vec3 {
    let normals = mesh.normals.as_ref().expect("with_normals gave every mesh normals");
    let [i, j, k] = mesh.triangle(triangle as usize).map(|v| normals[v as usize]);
    let interpolated = i * barycentric.x + j * barycentric.y + k * barycentric.z;
    interpolated.try_normalize().unwrap_or_else(|| {
        let [a, b, c] = mesh.triangle_positions(triangle as usize);
        (b - a).cross(c - a).normalize()
    })
}
