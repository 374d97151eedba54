//! lodbake-python: the `lodbake` Python module (`lodbake._lodbake`, wrapped by `python/lodbake`), the
//! stage crates over NumPy arrays.
//!
//! In: meshes as float32 (n, 3) positions and uint32 (m, 3) triangles (optional normals, UVs, colours,
//! tangents), images as uint8 / uint16 / float32 arrays, file paths. Out: meshes as arrays that own the
//! stages' buffers, maps and renders as image arrays, reports as dicts with the CLI's `--json` keys.
//! Arrays are read in place (no copy; the stages that take an owned mesh get one copy while they work)
//! and must already be C-contiguous and of the exact dtype; every
//! bad input is a `ValueError` with a one-line message (the CLI's, where the CLI has one), never a
//! crash. The GIL is released while a stage works.

mod arrays;
mod images;
mod mesh;
mod report;
mod stages;

use pyo3::prelude::*;

#[pymodule]
fn _lodbake(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<mesh::Mesh>()?;
    m.add_function(wrap_pyfunction!(mesh::load, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::save, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::generate_bumpy_sphere, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::generate_relief_plane, m)?)?;
    m.add_function(wrap_pyfunction!(stages::simplify, m)?)?;
    m.add_function(wrap_pyfunction!(stages::atlas, m)?)?;
    m.add_function(wrap_pyfunction!(stages::tangents, m)?)?;
    m.add_function(wrap_pyfunction!(stages::bake, m)?)?;
    m.add_function(wrap_pyfunction!(images::render, m)?)?;
    m.add_function(wrap_pyfunction!(images::compare_images, m)?)?;
    m.add_function(wrap_pyfunction!(images::flip, m)?)?;
    m.add_function(wrap_pyfunction!(images::ssim, m)?)?;
    m.add_function(wrap_pyfunction!(images::geometric_error, m)?)?;
    m.add_function(wrap_pyfunction!(images::encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(images::load_image, m)?)?;
    Ok(())
}
