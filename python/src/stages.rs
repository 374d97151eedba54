//! The geometry stages over NumPy meshes: simplify, atlas, tangents, bake. Each releases the GIL while
//! its stage crate works and returns the CLI's stage report as a dict.

use crate::arrays::to_image;
use crate::mesh::{Mesh, mesh_argument};
use crate::report::{bad_input, to_dict};
use image::DynamicImage;
use lodbake_bake::{BakeError, BakeOptions, BakeOutput, Bits, Green, MapSet, Space, Which};
use lodbake_simplify::{NormalMode, Regularization, SimplifyOptions, Target};
use lodbake_tangent::{TangentError, TangentMode};
use lodbake_uv::AtlasOptions;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// Exactly one target, parsed by the same functions as the CLI's `--target`, `--ratio` and
/// `--max-error` (so the messages are the same).
fn target(
    triangles: Option<i64>,
    ratio: Option<f64>,
    max_error: Option<f64>,
    absolute: bool,
) -> PyResult<Target> {
    let parsed = match (triangles, ratio, max_error) {
        (Some(t), None, None) => Target::parse_triangles(&t.to_string()),
        (None, Some(r), None) => Target::parse_ratio(&r.to_string()),
        (None, None, Some(e)) => Target::parse_max_error(&e.to_string(), absolute),
        _ => return Err(bad_input("give exactly one of target, ratio and max_error")),
    };
    parsed.map_err(bad_input)
}

/// Simplifies a mesh with meshoptimizer after welding it, as `lodbake simplify` does.
#[pyfunction]
#[pyo3(signature = (
    positions, indices = None, *, target = None, ratio = None, max_error = None, absolute = false,
    lock_border = false, prune = false, allow_sloppy = false, carry_normals = false,
    uv_weight = SimplifyOptions::default().uv_weight, normal_weight = SimplifyOptions::default().normal_weight,
    weld_tolerance = SimplifyOptions::default().weld_tolerance_rel, regularize = String::from("adaptive"), keep_positions = false,
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simplify<'py>(
    positions: &Bound<'py, PyAny>,
    indices: Option<&Bound<'py, PyAny>>,
    target: Option<i64>,
    ratio: Option<f64>,
    max_error: Option<f64>,
    absolute: bool,
    lock_border: bool,
    prune: bool,
    allow_sloppy: bool,
    carry_normals: bool,
    uv_weight: f32,
    normal_weight: f32,
    weld_tolerance: f32,
    regularize: String,
    keep_positions: bool,
) -> PyResult<(Mesh, Bound<'py, PyDict>)> {
    let py = positions.py();
    let target = self::target(target, ratio, max_error, absolute)?;
    let options = SimplifyOptions {
        weld_tolerance_rel: weld_tolerance,
        lock_border,
        prune,
        allow_sloppy,
        normals: if carry_normals { NormalMode::Carry } else { NormalMode::Recompute },
        uv_weight,
        normal_weight,
        regularize: match regularize.as_str() {
            "off" => Regularization::Off,
            "light" => Regularization::Light,
            "full" => Regularization::Full,
            "adaptive" => Regularization::Adaptive,
            other => {
                return Err(bad_input(format!("regularize: expected off, light, full or adaptive, got {other:?}")));
            }
        },
        keep_input_positions: keep_positions,
    };
    options.check().map_err(bad_input)?;
    let view = mesh_argument(positions, indices)?;
    // Read in place: simplify takes a borrowed mesh.
    let mesh = view.mesh();
    let (low, report) = py
        .detach(|| lodbake_simplify::simplify(mesh, target, &options))
        .map_err(|e| bad_input(format!("mesh: {e}")))?;
    Ok((Mesh::from_stage(py, low), to_dict(py, &report)?))
}

/// Gives a mesh a UV atlas, as `lodbake uv` does.
#[pyfunction]
#[pyo3(signature = (mesh, *, resolution = 2048, padding = 8, force = false, max_chart_angle = 70.0))]
pub(crate) fn atlas<'py>(
    mesh: &Bound<'py, Mesh>,
    resolution: u32,
    padding: u32,
    force: bool,
    max_chart_angle: f32,
) -> PyResult<(Mesh, Bound<'py, PyDict>)> {
    let py = mesh.py();
    let options =
        AtlasOptions { resolution, padding_texels: padding, force, max_chart_angle_deg: max_chart_angle };
    let view = mesh.get().view(py, "mesh")?;
    let input = view.mesh();
    let (out, report) = py
        .detach(|| lodbake_uv::build_atlas(&input.to_mesh(), &options))
        .map_err(|e| bad_input(format!("mesh: {e}")))?;
    Ok((Mesh::from_stage(py, out), to_dict(py, &report)?))
}

/// Computes tangent frames, as `lodbake tangents` does.
#[pyfunction]
#[pyo3(signature = (mesh, *, mode = String::from("mikktspace")))]
pub(crate) fn tangents<'py>(mesh: &Bound<'py, Mesh>, mode: String) -> PyResult<(Mesh, Bound<'py, PyDict>)> {
    let py = mesh.py();
    let mode = match mode.as_str() {
        "mikktspace" => TangentMode::MikkTSpace,
        "per-vertex" => TangentMode::PerVertex,
        other => return Err(bad_input(format!("mode: expected mikktspace or per-vertex, got {other:?}"))),
    };
    let view = mesh.get().view(py, "mesh")?;
    let input = view.mesh();
    let (out, report) = py
        .detach(|| {
            // The stage writes tangents into the mesh and splits vertices: it works on a copy.
            let mut out = input.to_mesh();
            lodbake_tangent::generate_tangents(&mut out, mode).map(|report| (out, report))
        })
        .map_err(|e| {
            let hint = if matches!(e, TangentError::MissingUvs) { " with `lodbake.atlas`" } else { "" };
            bad_input(format!("mesh: {e}{hint}"))
        })?;
    Ok((Mesh::from_stage(py, out), to_dict(py, &report)?))
}

/// How often a bake's progress callback is called, at most.
const PROGRESS_INTERVAL: Duration = Duration::from_millis(100);

/// Bakes normal and height maps from `high` onto `low`, as `lodbake bake` does; the maps are returned
/// as arrays (the PNGs the CLI writes hold the same pixels).
#[pyfunction]
#[pyo3(signature = (
    high, low, *, size = 2048, samples = 4, maps = vec!["normal".to_string(), "height".to_string()],
    space = String::from("tangent"), cage = None, max_distance = None, padding = 16, bits = 8, green = String::from("+y"), progress = None,
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bake<'py>(
    high: &Bound<'py, Mesh>,
    low: &Bound<'py, Mesh>,
    size: u32,
    samples: u32,
    maps: Vec<String>,
    space: String,
    cage: Option<f32>,
    max_distance: Option<f32>,
    padding: u32,
    bits: u32,
    green: String,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let py = high.py();
    for name in &maps {
        if name != "normal" && name != "height" {
            return Err(bad_input(format!("maps: unknown map {name:?} (expected normal or height)")));
        }
    }
    let options = BakeOptions {
        size,
        samples,
        space: match space.as_str() {
            "tangent" => Space::Tangent,
            "object" => Space::Object,
            other => return Err(bad_input(format!("space: expected tangent or object, got {other:?}"))),
        },
        maps: MapSet {
            normal: maps.iter().any(|m| m == "normal"),
            height: maps.iter().any(|m| m == "height"),
            ..MapSet::NONE
        },
        cage,
        max_distance,
        padding,
        bits: match bits {
            8 => Bits::Eight,
            16 => Bits::Sixteen,
            other => return Err(bad_input(format!("bits: expected 8 or 16, got {other}"))),
        },
        green: match green.as_str() {
            "+y" => Green::Up,
            "-y" => Green::Down,
            other => return Err(bad_input(format!("green: expected +y or -y, got {other:?}"))),
        },
        ..BakeOptions::default()
    };
    let high_view = high.get().view(py, "high")?;
    let low_view = low.get().view(py, "low")?;
    let (high_mesh, low_mesh) = (high_view.mesh(), low_view.mesh());
    let state = BakeProgress::default();
    let work = || lodbake_bake::bake_maps(&high_mesh.to_mesh(), &low_mesh.to_mesh(), &options, &state);
    let baked = match progress.filter(|p| !p.is_none()) {
        None => py.detach(work),
        Some(callback) => baked_with_progress(py, &callback, &state, work)?,
    }
    .map_err(|e| match &e {
        BakeError::BadOption(_) => bad_input(e),
        BakeError::OutOfMemory { .. } => crate::report::internal(e),
        BakeError::InvalidMesh { mesh: Which::High, .. } => bad_input(format!("high: {e}")),
        _ => bad_input(format!("low: {e}")),
    })?;
    maps_and_report(py, baked)
}

/// What a bake has reported so far: the phase, the tiles traced and their total (0 until the ray phase
/// starts). Written by the bake's threads, read by the progress callback's.
#[derive(Default)]
struct BakeProgress {
    phase: Mutex<String>,
    done: AtomicU64,
    total: AtomicU64,
}

impl lodbake_bake::Progress for BakeProgress {
    fn phase(&self, name: &str) {
        *self.phase.lock().unwrap_or_else(|p| p.into_inner()) = name.to_string();
    }
    fn tiles(&self, total: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(0, Ordering::Relaxed);
    }
    fn tile_done(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
}

impl BakeProgress {
    /// (tiles done, total or None before the ray phase, phase name).
    fn snapshot(&self) -> (u64, Option<u64>, String) {
        let total = self.total.load(Ordering::Relaxed);
        let phase = self.phase.lock().unwrap_or_else(|p| p.into_inner()).clone();
        (self.done.load(Ordering::Relaxed), (total > 0).then_some(total), phase)
    }
}

/// Runs `work` on another thread, calling `callback(done, total, phase)` from this one (with the GIL)
/// every [`PROGRESS_INTERVAL`] with the state of `progress`, the GIL released in between. An exception in
/// the callback stops the calls and is raised once the work is done (a bake cannot be interrupted).
fn baked_with_progress<T: Send>(
    py: Python<'_>,
    callback: &Bound<'_, PyAny>,
    progress: &BakeProgress,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    /// Sets the flag when dropped: at the end of the work, or when it panics.
    struct Finished<'a>(&'a AtomicBool);
    impl Drop for Finished<'_> {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
    let finished = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let _finished = Finished(&finished);
            work()
        });
        let mut failure = None;
        loop {
            let done = py.detach(|| {
                let start = std::time::Instant::now();
                while !finished.load(Ordering::Acquire) && start.elapsed() < PROGRESS_INTERVAL {
                    std::thread::sleep(Duration::from_millis(5));
                }
                finished.load(Ordering::Acquire)
            });
            if failure.is_none()
                && let Err(e) = callback.call1(progress.snapshot())
            {
                failure = Some(e);
            }
            if done {
                break;
            }
        }
        let result = worker.join().map_err(|_| crate::report::internal("the bake thread panicked"))?;
        match failure {
            Some(e) => Err(e),
            None => Ok(result),
        }
    })
}

/// The baked maps as arrays (normal (size, size, 3) uint8 or uint16, height (size, size) uint16) with
/// the height range, and the report.
fn maps_and_report(py: Python<'_>, baked: BakeOutput) -> PyResult<(Bound<'_, PyDict>, Bound<'_, PyDict>)> {
    let maps = PyDict::new(py);
    if let Some(normal) = baked.normal_map {
        maps.set_item("normal", image_array(py, normal)?)?;
    }
    if let Some(height) = baked.height_map {
        maps.set_item("height", image_array(py, height)?)?;
        maps.set_item("height_range", baked.height_range)?;
    }
    Ok((maps, to_dict(py, &baked.report)?))
}

/// An image as an (h, w) or (h, w, channels) array of its own sample type (uint8 or uint16), without
/// converting its values.
pub(crate) fn image_array(py: Python<'_>, image: DynamicImage) -> PyResult<Bound<'_, PyAny>> {
    let (w, h) = (image.width(), image.height());
    Ok(match image {
        DynamicImage::ImageLuma8(i) => to_image(py, i.into_raw(), w, h, 1),
        DynamicImage::ImageRgb8(i) => to_image(py, i.into_raw(), w, h, 3),
        DynamicImage::ImageRgba8(i) => to_image(py, i.into_raw(), w, h, 4),
        DynamicImage::ImageLuma16(i) => to_image(py, i.into_raw(), w, h, 1),
        DynamicImage::ImageRgb16(i) => to_image(py, i.into_raw(), w, h, 3),
        DynamicImage::ImageRgba16(i) => to_image(py, i.into_raw(), w, h, 4),
        other => to_image(py, other.into_rgba8().into_raw(), w, h, 4),
    })
}
