//! What loading and saving converted or dropped: a valid input never loses data silently.

use lodbake_mesh::ValidationReport;

/// What a loader did besides copying values.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct LoadReport {
    /// `"glb"`, `"gltf"`, `"obj"`, `"ply-ascii"`, `"ply-binary-little-endian"` or `"ply-binary-big-endian"`.
    pub format: String,
    /// glTF: triangle primitives merged (one per node instance).
    pub primitives_merged: usize,
    /// glTF: primitives that are not triangles (points, lines) and were left out.
    pub skipped_primitives: Vec<SkippedPrimitive>,
    /// glTF: TRIANGLE_STRIP and TRIANGLE_FAN primitives converted to triangle lists.
    pub strips_and_fans_converted: usize,
    /// OBJ/PLY: faces with more than three corners, split into triangles (a fan from the first corner).
    pub polygons_triangulated: usize,
    /// OBJ/PLY: faces with fewer than three corners (points, lines), dropped.
    pub degenerate_faces_dropped: usize,
    /// OBJ: the vertices created because one position is used with several `vt`/`vn` (UV seams, hard
    /// edges): vertices in the mesh minus `v` lines referenced.
    pub vertices_split_for_attributes: usize,
    /// Data that is in the file but has no place in a [`lodbake_mesh::Mesh`] (extra PLY properties and
    /// elements, OBJ lines, glTF attributes such as COLOR_0 or JOINTS_0, extra UV sets, ...).
    pub ignored: Vec<String>,
    /// Counts of the loaded mesh (degenerate and duplicate triangles, unreferenced vertices).
    pub validation: ValidationReport,
}

/// A glTF primitive left out: not triangles (points, lines), or without positions.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct SkippedPrimitive {
    /// Index of the glTF mesh.
    pub mesh: usize,
    /// Index of the primitive within the mesh.
    pub primitive: usize,
    /// Why, e.g. `mode Lines is not triangles`.
    pub reason: String,
}

/// What a writer could not store.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct SaveReport {
    pub bytes_written: u64,
    /// Attributes of the mesh the format cannot hold (glTF spelling), e.g. `TANGENT` in an OBJ.
    pub dropped_attributes: Vec<String>,
    /// Values changed to what the format requires, e.g. non-unit normals normalized for glTF.
    pub adjusted: Vec<String>,
    /// What else the format could not hold, one line each (materials of a scene flattened into an
    /// OBJ, COLOR_0, skins, ...).
    pub dropped: Vec<String>,
}

impl SaveReport {
    /// The report of a file just written.
    pub(crate) fn of_file(
        path: &std::path::Path,
        dropped_attributes: Vec<String>,
    ) -> Result<SaveReport, crate::FileError> {
        let bytes_written = std::fs::metadata(path).map_err(|e| crate::FileError::new(path, e))?.len();
        Ok(SaveReport { bytes_written, dropped_attributes, ..SaveReport::default() })
    }
}

impl LoadReport {
    pub(crate) fn new(format: &str) -> LoadReport {
        LoadReport { format: format.to_string(), ..LoadReport::default() }
    }

    /// Records an ignored item once.
    pub(crate) fn ignore(&mut self, what: impl Into<String>) {
        // Bounded, so a garbage file cannot grow the report without limit.
        const MAX_ITEMS: usize = 32;
        let what = what.into();
        if self.ignored.len() < MAX_ITEMS && !self.ignored.contains(&what) {
            self.ignored.push(what);
        }
    }
}
