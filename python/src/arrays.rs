//! NumPy arrays in and out.
//!
//! In: an array is accepted only as it is, C-contiguous, aligned, of exactly the expected dtype and shape,
//! and read in place; anything else is a `ValueError` that names the argument and says how to convert
//! it (`np.ascontiguousarray(a, dtype=np.float32)`), so that no copy is ever made behind the caller's
//! back. Out: a `Vec` the stages produced becomes the array's own buffer (moved, not copied).

use numpy::{
    Element, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArray2,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The NumPy name of an element type, for messages.
pub(crate) trait Named: Element {
    const NAME: &'static str;
}

impl Named for f32 {
    const NAME: &'static str = "float32";
}

impl Named for u32 {
    const NAME: &'static str = "uint32";
}

impl Named for u8 {
    const NAME: &'static str = "uint8";
}

impl Named for u16 {
    const NAME: &'static str = "uint16";
}

/// `value` as an array of `T` with `ndim` dimensions, C-contiguous and aligned, or a `ValueError` saying
/// which of these `name` is not.
pub(crate) fn checked_array<'py, T: Named>(
    value: &Bound<'py, PyAny>,
    name: &str,
    ndim: usize,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let py = value.py();
    let fix = format!("convert it with np.ascontiguousarray({name}, dtype=np.{})", T::NAME);
    let array = value.cast::<PyUntypedArray>().map_err(|_| {
        let type_name = value.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
        PyValueError::new_err(format!("{name}: expected a NumPy array of {}, got {type_name}", T::NAME))
    })?;
    let dtype = array.dtype();
    if !dtype.is_equiv_to(&numpy::dtype::<T>(py)) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected dtype {}, got {}: {fix}",
            T::NAME,
            dtype.as_any().str().map(|s| s.to_string()).unwrap_or_default()
        )));
    }
    if array.ndim() != ndim {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {ndim} dimensions, got shape {:?}",
            array.shape()
        )));
    }
    if !array.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name}: the array is not C-contiguous (a slice or a transpose?): {fix}"
        )));
    }
    if !array.is_aligned() {
        return Err(PyValueError::new_err(format!("{name}: the array's data is not aligned: {fix}")));
    }
    Ok(array.cast::<PyArrayDyn<T>>().expect("dtype checked above").clone())
}

/// `value` as a C-contiguous (n, k) array of `T` with k one of `widths`, read-only borrowed.
pub(crate) fn rows<'py, T: Named>(
    value: &Bound<'py, PyAny>,
    name: &str,
    widths: &[usize],
) -> PyResult<PyReadonlyArray2<'py, T>> {
    let array = checked_array::<T>(value, name, 2)?;
    let columns = array.shape()[1];
    if !widths.contains(&columns) {
        let expected: Vec<String> = widths.iter().map(|w| format!("(n, {w})")).collect();
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {}, got {:?}",
            expected.join(" or "),
            array.shape()
        )));
    }
    let array = array.cast_into::<PyArray2<T>>().expect("2 dimensions checked above");
    array.try_readonly().map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

/// The rows of a checked (n, k) array as `n` values of `V` (a `#[repr(C)]` group of k `T`s, e.g.
/// `Vec3` for k = 3 floats). `V` may need more alignment than `T` (glam's `Vec4` is a 16-byte SIMD
/// type): a buffer that does not have it is a `ValueError`, not a copy.
pub(crate) fn as_values<'a, T: Element + bytemuck::Pod, V: bytemuck::Pod>(
    array: &'a PyReadonlyArray2<'_, T>,
    name: &str,
) -> PyResult<&'a [V]> {
    let flat = array.as_slice().expect("checked C-contiguous");
    bytemuck::try_cast_slice(flat).map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: the array's data is not aligned to {} bytes: copy it with np.array({name})",
            std::mem::align_of::<V>()
        ))
    })
}

/// `values` (`V`s of whole numbers of `T`s, e.g. `Vec3` or `u32`), as an (n, columns) array of `T` that
/// owns their buffer.
pub(crate) fn to_rows<'py, T: Element + bytemuck::Pod, V: bytemuck::Pod>(
    py: Python<'py>,
    values: Vec<V>,
    columns: usize,
) -> Bound<'py, PyArray2<T>> {
    // Same alignment, a whole number of T per V: the buffer is reinterpreted, not copied.
    let flat: Vec<T> = bytemuck::allocation::try_cast_vec(values)
        .unwrap_or_else(|(_, values)| bytemuck::cast_slice(&values).to_vec());
    let n = flat.len() / columns;
    PyArray1::from_vec(py, flat).reshape([n, columns]).expect("n * columns elements")
}

/// Pixels row-major, `channels` per pixel (1: an (h, w) array), as an array that owns them.
pub(crate) fn to_image<'py, T: Element>(
    py: Python<'py>,
    pixels: Vec<T>,
    width: u32,
    height: u32,
    channels: usize,
) -> Bound<'py, PyAny> {
    let flat = PyArray1::from_vec(py, pixels);
    let (h, w) = (height as usize, width as usize);
    let shaped = if channels == 1 { flat.reshape(vec![h, w]) } else { flat.reshape(vec![h, w, channels]) };
    shaped.expect("width * height * channels elements").into_any()
}
