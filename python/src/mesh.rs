//! The Python `Mesh`: NumPy arrays held as given, and the stage crates' [`lodbake_mesh::MeshRef`] seen
//! through them without a copy ([`MeshView`]); files in and out; the procedural meshes.

use crate::arrays::{as_values, rows, to_rows};
use crate::report::{bad_input, to_dict};
use glam::{Vec2, Vec3, Vec4};
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// An indexed triangle mesh as NumPy arrays, in glTF's conventions (right-handed, +Y up,
/// counter-clockwise front faces, UV origin top-left with v downwards, bitangent = w * cross(N, T)).
///
/// The arrays are kept as given (no copy): positions (n, 3) float32 in object units, indices (m, 3)
/// uint32, and optional per-vertex normals (n, 3) float32 (unit, outwards), uvs (n, 2) float32
/// (TEXCOORD_0), colors (n, 3) or (n, 4) float32 in [0, 1] (carried along; no stage reads or writes
/// them) and tangents (n, 4) float32 (unit xyz along +u, handedness w = +1 or -1). The constructor
/// raises ValueError for a wrong dtype or shape, a non-contiguous array, a NaN or infinite value or an
/// index out of range.
#[pyclass(module = "lodbake", frozen)]
pub(crate) struct Mesh {
    positions: Py<PyArray2<f32>>,
    indices: Py<PyArray2<u32>>,
    normals: Option<Py<PyArray2<f32>>>,
    uvs: Option<Py<PyArray2<f32>>>,
    colors: Option<Py<PyArray2<f32>>>,
    tangents: Option<Py<PyArray2<f32>>>,
}

/// A [`lodbake_mesh::MeshRef`] over a [`Mesh`]'s NumPy arrays, borrowed read-only (no copy) for as
/// long as the view lives: [`MeshView::mesh`]. The stages that only read their input (simplify,
/// render) take it as it is; the others take an owned [`lodbake_mesh::Mesh`] ([`MeshView::to_mesh`],
/// one copy).
pub(crate) struct MeshView<'py> {
    positions: PyReadonlyArray2<'py, f32>,
    indices: PyReadonlyArray2<'py, u32>,
    normals: Option<PyReadonlyArray2<'py, f32>>,
    uvs: Option<PyReadonlyArray2<'py, f32>>,
    tangents: Option<PyReadonlyArray2<'py, f32>>,
}

/// A point (x, y, z) as Python receives it: a tuple.
type Point = (f32, f32, f32);

/// Reads an optional (n, k) float32 attribute.
fn optional<'py>(
    value: Option<&Bound<'py, PyAny>>,
    name: &str,
    widths: &[usize],
) -> PyResult<Option<PyReadonlyArray2<'py, f32>>> {
    match value {
        Some(v) if !v.is_none() => rows::<f32>(v, name, widths).map(Some),
        _ => Ok(None),
    }
}

impl<'py> MeshView<'py> {
    /// The arrays seen as a stage mesh, checked by [`lodbake_mesh::MeshRef::check_structure`] (lengths,
    /// finite values, index range: O(n), no allocation); `name` prefixes the error.
    fn new(
        name: &str,
        positions: PyReadonlyArray2<'py, f32>,
        indices: PyReadonlyArray2<'py, u32>,
        normals: Option<PyReadonlyArray2<'py, f32>>,
        uvs: Option<PyReadonlyArray2<'py, f32>>,
        tangents: Option<PyReadonlyArray2<'py, f32>>,
    ) -> PyResult<MeshView<'py>> {
        let py = positions.py();
        // The element types' alignment (glam's Vec4 needs 16 bytes) is checked here, once.
        as_values::<f32, Vec3>(&positions, "positions")?;
        normals.as_ref().map(|a| as_values::<f32, Vec3>(a, "normals")).transpose()?;
        uvs.as_ref().map(|a| as_values::<f32, Vec2>(a, "uvs")).transpose()?;
        tangents.as_ref().map(|a| as_values::<f32, Vec4>(a, "tangents")).transpose()?;
        as_values::<u32, u32>(&indices, "indices")?;
        let view = MeshView { positions, indices, normals, uvs, tangents };
        let mesh = view.mesh();
        py.detach(|| mesh.check_structure()).map_err(|e| bad_input(format!("{name}: {e}")))?;
        Ok(view)
    }

    /// The arrays as a borrowed stage mesh.
    pub(crate) fn mesh(&self) -> lodbake_mesh::MeshRef<'_> {
        fn values<'a, T: numpy::Element + bytemuck::Pod, V: bytemuck::Pod>(
            array: &'a PyReadonlyArray2<'_, T>,
        ) -> &'a [V] {
            as_values(array, "").expect("shape and alignment checked by MeshView::new")
        }
        lodbake_mesh::MeshRef {
            positions: values(&self.positions),
            normals: self.normals.as_ref().map(values),
            uvs: self.uvs.as_ref().map(values),
            tangents: self.tangents.as_ref().map(values),
            indices: values(&self.indices),
        }
    }

    /// An owned copy of the arrays, for the stages that take a [`lodbake_mesh::Mesh`].
    pub(crate) fn to_mesh(&self) -> lodbake_mesh::Mesh {
        self.mesh().to_mesh()
    }
}

impl Mesh {
    /// The arrays seen as a stage mesh, checked again (NumPy arrays can be written after the `Mesh` was
    /// made, and a stage must never see an index out of range).
    pub(crate) fn view<'py>(&self, py: Python<'py>, name: &str) -> PyResult<MeshView<'py>> {
        let read = |a: &Py<PyArray2<f32>>| a.bind(py).try_readonly();
        let borrow = |e: numpy::BorrowError| bad_input(format!("{name}: {e}"));
        let optional = |a: &Option<Py<PyArray2<f32>>>| a.as_ref().map(read).transpose().map_err(borrow);
        MeshView::new(
            name,
            read(&self.positions).map_err(borrow)?,
            self.indices.bind(py).try_readonly().map_err(borrow)?,
            optional(&self.normals)?,
            optional(&self.uvs)?,
            optional(&self.tangents)?,
        )
    }

    /// A stage's mesh as arrays that own its buffers (no copy). Stage meshes have no colours: every
    /// stage that changes the vertices drops them.
    pub(crate) fn from_stage(py: Python<'_>, mesh: lodbake_mesh::Mesh) -> Mesh {
        Mesh {
            positions: to_rows::<f32, Vec3>(py, mesh.positions, 3).unbind(),
            indices: to_rows::<u32, u32>(py, mesh.indices, 3).unbind(),
            normals: mesh.normals.map(|v| to_rows::<f32, Vec3>(py, v, 3).unbind()),
            uvs: mesh.uvs.map(|v| to_rows::<f32, Vec2>(py, v, 2).unbind()),
            colors: None,
            tangents: mesh.tangents.map(|v| to_rows::<f32, Vec4>(py, v, 4).unbind()),
        }
    }
}

/// The colours' values must be finite, one row per vertex.
fn check_colors(colors: &PyReadonlyArray2<'_, f32>, vertices: usize) -> PyResult<()> {
    let rows = colors.shape()[0];
    if rows != vertices {
        return Err(bad_input(format!("mesh: colors has {rows} values for {vertices} vertices")));
    }
    let flat = colors.as_slice().expect("checked C-contiguous");
    if let Some(k) = flat.iter().position(|c| !c.is_finite()) {
        let width = colors.shape()[1];
        return Err(bad_input(format!("mesh: colors of vertex {} is not finite ({})", k / width, flat[k])));
    }
    Ok(())
}

#[pymethods]
impl Mesh {
    #[new]
    #[pyo3(signature = (positions, indices, normals = None, uvs = None, colors = None, tangents = None))]
    fn py_new(
        positions: &Bound<'_, PyAny>,
        indices: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        tangents: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Mesh> {
        let positions = rows::<f32>(positions, "positions", &[3])?;
        let indices = rows::<u32>(indices, "indices", &[3])?;
        let normals = optional(normals, "normals", &[3])?;
        let uvs = optional(uvs, "uvs", &[2])?;
        let colors = optional(colors, "colors", &[3, 4])?;
        let tangents = optional(tangents, "tangents", &[4])?;
        if let Some(c) = &colors {
            check_colors(c, positions.shape()[0])?;
        }
        let keep = |a: &PyReadonlyArray2<'_, f32>| (**a).clone().unbind();
        let mesh = Mesh {
            positions: keep(&positions),
            indices: (*indices).clone().unbind(),
            normals: normals.as_ref().map(keep),
            uvs: uvs.as_ref().map(keep),
            colors: colors.as_ref().map(keep),
            tangents: tangents.as_ref().map(keep),
        };
        MeshView::new("mesh", positions, indices, normals, uvs, tangents)?;
        Ok(mesh)
    }

    /// (n, 3) float32, object units.
    #[getter]
    fn positions(&self, py: Python<'_>) -> Py<PyArray2<f32>> {
        self.positions.clone_ref(py)
    }

    /// (m, 3) uint32: three vertex indices per triangle, counter-clockwise seen from the front.
    #[getter]
    fn indices(&self, py: Python<'_>) -> Py<PyArray2<u32>> {
        self.indices.clone_ref(py)
    }

    /// (n, 3) float32 unit normals, or None.
    #[getter]
    fn normals(&self, py: Python<'_>) -> Option<Py<PyArray2<f32>>> {
        self.normals.as_ref().map(|a| a.clone_ref(py))
    }

    /// (n, 2) float32 TEXCOORD_0 (origin top-left, v downwards), or None.
    #[getter]
    fn uvs(&self, py: Python<'_>) -> Option<Py<PyArray2<f32>>> {
        self.uvs.as_ref().map(|a| a.clone_ref(py))
    }

    /// (n, 3) or (n, 4) float32 colours in [0, 1], or None. Carried, not used by any stage.
    #[getter]
    fn colors(&self, py: Python<'_>) -> Option<Py<PyArray2<f32>>> {
        self.colors.as_ref().map(|a| a.clone_ref(py))
    }

    /// (n, 4) float32 tangents: unit xyz along +u, handedness w (bitangent = w * cross(N, T)), or None.
    #[getter]
    fn tangents(&self, py: Python<'_>) -> Option<Py<PyArray2<f32>>> {
        self.tangents.as_ref().map(|a| a.clone_ref(py))
    }

    #[getter]
    fn vertex_count(&self, py: Python<'_>) -> usize {
        self.positions.bind(py).shape()[0]
    }

    #[getter]
    fn triangle_count(&self, py: Python<'_>) -> usize {
        self.indices.bind(py).shape()[0]
    }

    /// Axis-aligned bounding box ((min x, y, z), (max x, y, z)), object units.
    fn bounds(&self, py: Python<'_>) -> PyResult<(Point, Point)> {
        let b = self.view(py, "mesh")?.mesh().bounds();
        Ok((b.min.into(), b.max.into()))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let mut attributes = vec![];
        for (name, present) in [
            ("normals", self.normals.is_some()),
            ("uvs", self.uvs.is_some()),
            ("colors", self.colors.is_some()),
            ("tangents", self.tangents.is_some()),
        ] {
            if present {
                attributes.push(name);
            }
        }
        format!(
            "Mesh({} vertices, {} triangles{}{})",
            self.vertex_count(py),
            self.triangle_count(py),
            if attributes.is_empty() { "" } else { ", " },
            attributes.join(", ")
        )
    }
}

/// Reads a mesh file (.glb, .gltf, .obj or .ply, by extension): polygons triangulated, glTF node
/// transforms applied and primitives merged, validated. Raises ValueError with the CLI's one-line
/// message (`PATH: PROBLEM`) for a missing, unreadable or invalid file.
#[pyfunction]
pub(crate) fn load(py: Python<'_>, path: PathBuf) -> PyResult<Mesh> {
    let loaded = py.detach(|| lodbake_io::load(&path)).map_err(bad_input)?;
    Ok(Mesh::from_stage(py, loaded.mesh))
}

/// Writes `mesh` to `path` (.glb, binary little-endian .ply or .obj, by extension) through a temporary
/// file renamed into place. Returns the save report (bytes written, attributes the format cannot hold).
/// ValueError for an unsupported extension or an invalid mesh, OSError when the file cannot be written.
#[pyfunction]
pub(crate) fn save<'py>(
    py: Python<'py>,
    path: PathBuf,
    mesh: &Bound<'py, Mesh>,
) -> PyResult<Bound<'py, PyDict>> {
    lodbake_io::Format::from_path(&path).map_err(bad_input)?;
    let stage = mesh.get().view(py, "mesh")?.to_mesh();
    let report = py
        .detach(|| lodbake_io::save(&path, &stage))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
    to_dict(py, &report)
}

/// Largest procedural triangle budget, as `lodbake generate --triangles` allows.
const MAX_GENERATED_TRIANGLES: u64 = 100_000_000;

fn triangle_budget(triangles: i64) -> PyResult<usize> {
    if !(2..=MAX_GENERATED_TRIANGLES as i64).contains(&triangles) {
        return Err(bad_input(format!(
            "triangles must be in 2..={MAX_GENERATED_TRIANGLES}, got {triangles}"
        )));
    }
    Ok(triangles as usize)
}

/// The procedural bumpy sphere (`lodbake generate bumpy-sphere`): closed, welded, 2-manifold, with its
/// analytic vertex normals; the tessellation closest to `triangles` (2 to 100 million).
#[pyfunction]
pub(crate) fn generate_bumpy_sphere(py: Python<'_>, triangles: i64) -> PyResult<Mesh> {
    let triangles = triangle_budget(triangles)?;
    let mesh = py.detach(|| lodbake_procedural::BumpySphere::default().mesh(triangles));
    Ok(Mesh::from_stage(py, mesh))
}

/// The procedural relief plane (`lodbake generate relief-plane`): an open height field over x, z in
/// [-1, 1], +Y up, with UVs and analytic normals; the tessellation closest to `triangles`.
#[pyfunction]
pub(crate) fn generate_relief_plane(py: Python<'_>, triangles: i64) -> PyResult<Mesh> {
    let triangles = triangle_budget(triangles)?;
    let mesh = py.detach(|| lodbake_procedural::ReliefPlane::default().mesh(triangles));
    Ok(Mesh::from_stage(py, mesh))
}

/// The mesh a stage function was given: a [`Mesh`] (with `indices` None), or a positions array and an
/// indices array.
pub(crate) fn mesh_argument<'py>(
    value: &Bound<'py, PyAny>,
    indices: Option<&Bound<'py, PyAny>>,
) -> PyResult<MeshView<'py>> {
    let py = value.py();
    if let Ok(mesh) = value.cast::<Mesh>() {
        if indices.is_some_and(|i| !i.is_none()) {
            return Err(bad_input("indices: give either a Mesh or positions and indices, not both"));
        }
        return mesh.get().view(py, "mesh");
    }
    let Some(indices) = indices.filter(|i| !i.is_none()) else {
        return Err(bad_input("indices: missing (give a Mesh, or positions and indices)"));
    };
    MeshView::new(
        "mesh",
        rows::<f32>(value, "positions", &[3])?,
        rows::<u32>(indices, "indices", &[3])?,
        None,
        None,
        None,
    )
}
