//! Renders and the metrics: headless wgpu renders of a mesh with its maps, FLIP / SSIM / PSNR between
//! two images, Metro geometric error between two meshes, and PNG bytes in and out.

use crate::arrays::{Named, checked_array};
use crate::mesh::Mesh;
use crate::report::{bad_input, internal, to_dict};
use crate::stages::image_array;
use image::{DynamicImage, ImageBuffer, RgbaImage};
use lodbake_metrics::{DEFAULT_PIXELS_PER_DEGREE, GeometricErrorOptions, ImageMetricsOptions};
use lodbake_render::{
    HeightMap, Material, NormalMapSpace, RenderError, RenderOptions, Renderer, Shading, View,
};
use numpy::{PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;
use std::sync::Mutex;

/// One wgpu device for the whole process: opening an adapter costs more than a small render.
static RENDERER: Mutex<Option<Renderer>> = Mutex::new(None);

/// The samples of a C-contiguous array of `T` with 2 or 3 dimensions: (h, w) or (h, w, channels).
fn samples<T: Named + Copy>(value: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<T>, u32, u32, usize)> {
    let ndim = value.cast::<PyUntypedArray>().map(|a| a.ndim()).unwrap_or(0);
    let array: Bound<'_, PyArrayDyn<T>> = checked_array::<T>(value, name, if ndim == 2 { 2 } else { 3 })?;
    let shape = array.shape().to_vec();
    let channels = if shape.len() == 2 { 1 } else { shape[2] };
    let too_big = |n: usize| u32::try_from(n).map_err(|_| bad_input(format!("{name}: image too large")));
    let (h, w) = (too_big(shape[0])?, too_big(shape[1])?);
    let readonly = array.try_readonly().map_err(|e| bad_input(format!("{name}: {e}")))?;
    Ok((readonly.as_slice().expect("checked C-contiguous").to_vec(), w, h, channels))
}

fn dtype_is<T: Named>(value: &Bound<'_, PyAny>) -> bool {
    value.cast::<PyUntypedArray>().is_ok_and(|a| a.dtype().is_equiv_to(&numpy::dtype::<T>(value.py())))
}

/// An (h, w) grey, (h, w, 3) RGB or (h, w, 4) RGBA uint8 or uint16 array as an image (a copy: images
/// own their pixels).
pub(crate) fn array_image(value: &Bound<'_, PyAny>, name: &str) -> PyResult<DynamicImage> {
    fn build<P: image::Pixel>(pixels: Vec<P::Subpixel>, w: u32, h: u32) -> ImageBuffer<P, Vec<P::Subpixel>> {
        ImageBuffer::from_raw(w, h, pixels).expect("w * h * channels samples")
    }
    let wrong = |channels: usize| {
        bad_input(format!("{name}: expected (h, w), (h, w, 3) or (h, w, 4), got {channels} channels"))
    };
    if dtype_is::<u16>(value) {
        let (p, w, h, c) = samples::<u16>(value, name)?;
        return Ok(match c {
            1 => DynamicImage::ImageLuma16(build(p, w, h)),
            3 => DynamicImage::ImageRgb16(build(p, w, h)),
            4 => DynamicImage::ImageRgba16(build(p, w, h)),
            c => return Err(wrong(c)),
        });
    }
    let (p, w, h, c) = samples::<u8>(value, name)?;
    Ok(match c {
        1 => DynamicImage::ImageLuma8(build(p, w, h)),
        3 => DynamicImage::ImageRgb8(build(p, w, h)),
        4 => DynamicImage::ImageRgba8(build(p, w, h)),
        c => return Err(wrong(c)),
    })
}

/// An image to compare: (h, w, 3) or (h, w, 4) uint8, or float32 in [0, 1] (sRGB-encoded values, as
/// renders and PNGs hold them), rounded to 8 bits. Without alpha, every pixel is foreground.
fn metric_image(value: &Bound<'_, PyAny>, name: &str) -> PyResult<RgbaImage> {
    let (bytes, w, h, c) = if dtype_is::<f32>(value) {
        let (p, w, h, c) = samples::<f32>(value, name)?;
        if let Some(k) = p.iter().position(|v| !(0.0..=1.0).contains(v)) {
            return Err(bad_input(format!(
                "{name}: float32 values must be in [0, 1], got {} at pixel {}",
                p[k],
                k / c.max(1)
            )));
        }
        (p.iter().map(|v| (v * 255.0).round() as u8).collect(), w, h, c)
    } else if dtype_is::<u8>(value) {
        samples::<u8>(value, name)?
    } else {
        return Err(bad_input(format!(
            "{name}: expected an (h, w, 3) or (h, w, 4) array of float32 in [0, 1] or uint8"
        )));
    };
    match c {
        4 => Ok(RgbaImage::from_raw(w, h, bytes).expect("w * h * 4 samples")),
        3 => Ok(RgbaImage::from_fn(w, h, |x, y| {
            let i = 3 * (y as usize * w as usize + x as usize);
            image::Rgba([bytes[i], bytes[i + 1], bytes[i + 2], u8::MAX])
        })),
        c => Err(bad_input(format!("{name}: expected (h, w, 3) or (h, w, 4), got {c} channels"))),
    }
}

/// The metrics of `test` against `reference`, as `lodbake compare` computes them.
fn comparison(
    py: Python<'_>,
    reference: &Bound<'_, PyAny>,
    test: &Bound<'_, PyAny>,
    pixels_per_degree: f32,
) -> PyResult<lodbake_metrics::ImageComparison> {
    if !(pixels_per_degree > 0.0 && pixels_per_degree.is_finite()) {
        return Err(bad_input(format!(
            "pixels_per_degree must be a positive number, not {pixels_per_degree}"
        )));
    }
    let (a, b) = (metric_image(reference, "reference")?, metric_image(test, "test")?);
    let options = ImageMetricsOptions { pixels_per_degree };
    py.detach(|| lodbake_metrics::compare_images(&a, &b, &options))
        .map_err(|e| bad_input(format!("reference vs test: {e}")))
}

/// PSNR, SSIM and FLIP (mean, 95th percentile, max) of `test` against `reference` over the pixels where
/// either has alpha > 0, as `lodbake compare`; with `heatmap`, also the FLIP heat map (magma colours).
#[pyfunction]
#[pyo3(signature = (reference, test, *, pixels_per_degree = DEFAULT_PIXELS_PER_DEGREE, heatmap = false))]
pub(crate) fn compare_images<'py>(
    reference: &Bound<'py, PyAny>,
    test: &Bound<'py, PyAny>,
    pixels_per_degree: f32,
    heatmap: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let py = reference.py();
    let c = comparison(py, reference, test, pixels_per_degree)?;
    let dict = to_dict(py, &c.metrics)?;
    // JSON has no infinity (the CLI writes null for identical images); Python does.
    dict.set_item("psnr_db", c.metrics.psnr_db)?;
    if heatmap {
        dict.set_item("heatmap", image_array(py, DynamicImage::ImageRgb8(c.heatmap()))?)?;
    }
    Ok(dict)
}

/// Mean FLIP error of `test` against `reference`, in [0, 1] (0 = identical).
#[pyfunction]
#[pyo3(signature = (reference, test, *, pixels_per_degree = DEFAULT_PIXELS_PER_DEGREE))]
pub(crate) fn flip(
    reference: &Bound<'_, PyAny>,
    test: &Bound<'_, PyAny>,
    pixels_per_degree: f32,
) -> PyResult<f64> {
    Ok(comparison(reference.py(), reference, test, pixels_per_degree)?.metrics.flip_mean)
}

/// Mean SSIM of luma of `test` against `reference`, in [-1, 1] (1 = identical).
#[pyfunction]
pub(crate) fn ssim(reference: &Bound<'_, PyAny>, test: &Bound<'_, PyAny>) -> PyResult<f64> {
    Ok(comparison(reference.py(), reference, test, DEFAULT_PIXELS_PER_DEGREE)?.metrics.ssim)
}

/// Metro-style geometric error between two meshes, as `lodbake compare --meshes`.
#[pyfunction]
#[pyo3(signature = (reference, test, *, samples = GeometricErrorOptions::default().samples_per_side, seed = GeometricErrorOptions::DEFAULT_SEED))]
pub(crate) fn geometric_error<'py>(
    reference: &Bound<'py, Mesh>,
    test: &Bound<'py, Mesh>,
    samples: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let py = reference.py();
    let (a, b) = (reference.get().view(py, "reference")?, test.get().view(py, "test")?);
    let (a, b) = (a.mesh(), b.mesh());
    let options = GeometricErrorOptions { samples_per_side: samples, seed };
    let error = py
        .detach(|| lodbake_metrics::geometric_error(&a.to_mesh(), &b.to_mesh(), &options))
        .map_err(|e| bad_input(format!("reference vs test: {e}")))?;
    to_dict(py, &error)
}

/// The PNG bytes of an image array, encoded as the CLI encodes its maps and renders.
#[pyfunction]
pub(crate) fn encode_png<'py>(image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyBytes>> {
    let py = image.py();
    let image = array_image(image, "image")?;
    // The CLI's one PNG writer (lodbake_io::encode_png), so that the bytes are those of its files.
    let bytes = py.detach(|| lodbake_io::encode_png(std::path::Path::new("image"), &image));
    Ok(PyBytes::new(py, &bytes.map_err(internal)?))
}

/// An image file (PNG, JPEG) as an array of its own sample type: (h, w) grey, (h, w, 3) or (h, w, 4),
/// uint8 or uint16.
#[pyfunction]
pub(crate) fn load_image(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let image = py
        .detach(|| image::open(&path))
        .map_err(|e| bad_input(format!("{}: cannot read image: {e}", path.display())))?;
    image_array(py, image)
}

/// Renders `mesh` headlessly, as `lodbake render`: an (size, size, 4) uint8 sRGB image, alpha 0 on the
/// background.
#[pyfunction]
#[pyo3(signature = (
    mesh, maps = None, *, shading = None, view = (30.0, 20.0), size = 1024, msaa = 4,
    light = (-0.4, 0.5, 1.0), shininess = 32.0, normal_space = String::from("tangent"), frame = None,
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn render<'py>(
    mesh: &Bound<'py, Mesh>,
    maps: Option<&Bound<'py, PyDict>>,
    shading: Option<String>,
    view: (f32, f32),
    size: u32,
    msaa: u32,
    light: (f32, f32, f32),
    shininess: f32,
    normal_space: String,
    frame: Option<&Bound<'py, Mesh>>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = mesh.py();
    let map = |key: &str| -> PyResult<Option<DynamicImage>> {
        match maps.map(|m| m.get_item(key)).transpose()?.flatten() {
            Some(v) if !v.is_none() => array_image(&v, &format!("maps[{key:?}]")).map(Some),
            _ => Ok(None),
        }
    };
    let normal_map = map("normal")?;
    let height_image = map("height")?;
    let height_range: Option<(f32, f32)> =
        match maps.map(|m| m.get_item("height_range")).transpose()?.flatten() {
            Some(v) if !v.is_none() => Some(v.extract()?),
            _ => None,
        };
    if height_image.is_some() && height_range.is_none() {
        return Err(bad_input("maps: the height map has no height_range (min, max)"));
    }
    let shading = match shading.as_deref() {
        None if normal_map.is_some() => Shading::NormalMap,
        None | Some("phong") => Shading::Phong,
        Some("flat") => Shading::Flat,
        Some("gouraud") => Shading::Gouraud,
        Some("normal-map") => Shading::NormalMap,
        Some("bump") => Shading::Bump,
        Some(other) => {
            return Err(bad_input(format!(
                "shading: expected flat, gouraud, phong, normal-map or bump, got {other:?}"
            )));
        }
    };
    let normal_map_space = match normal_space.as_str() {
        "tangent" => NormalMapSpace::Tangent,
        "object" => NormalMapSpace::Object,
        other => return Err(bad_input(format!("normal_space: expected tangent or object, got {other:?}"))),
    };
    let light = glam::Vec3::from(light);
    if !(light.is_finite() && light.length() > 0.0) {
        return Err(bad_input(format!("light: expected three numbers x,y,z not all zero, got {light}")));
    }
    let view_mesh = mesh.get().view(py, "mesh")?;
    let bounds = match frame {
        Some(f) => f.get().view(py, "frame")?.mesh().bounds(),
        None => view_mesh.mesh().bounds(),
    };
    let stage_mesh = view_mesh.mesh();
    let options = RenderOptions {
        shading,
        width: size,
        height: size,
        msaa,
        light_dir: light,
        shininess,
        ..RenderOptions::new(View::orbit(bounds, view.0, view.1))
    };
    let image = py.detach(|| {
        let mut renderer = RENDERER.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if renderer.is_none() {
            *renderer = Some(Renderer::new()?);
        }
        let renderer = renderer.as_ref().expect("opened above");
        let height_map =
            height_image.as_ref().zip(height_range).map(|(image, (min, max))| HeightMap { image, min, max });
        let material = Material { normal_map: normal_map.as_ref(), normal_map_space, height_map };
        renderer.render_mesh(stage_mesh, &material, &options)
    });
    let image = image.map_err(|e| match e {
        RenderError::BadInput(problem) => bad_input(format!("mesh: {problem}")),
        other => internal(other),
    })?;
    image_array(py, DynamicImage::ImageRgba8(image))
}
