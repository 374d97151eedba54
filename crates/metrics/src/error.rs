/// Why two images or two meshes could not be compared. Displays as one line.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// The two renders are not of the same view: every metric compares pixel with pixel.
    #[error("image sizes differ: {reference_width}x{reference_height} vs {test_width}x{test_height}")]
    SizeMismatch { reference_width: u32, reference_height: u32, test_width: u32, test_height: u32 },
    /// Neither image has a pixel with alpha > 0, so there is nothing to compare.
    #[error("no foreground pixel (alpha > 0) in either image")]
    NoForeground,
    /// A mesh that cannot be measured: broken indices or normals, or no triangle of non-zero area (no
    /// surface to sample or to measure against). `which` is "reference" or "test".
    #[error("{which} mesh: {problem}")]
    InvalidMesh { which: &'static str, problem: lodbake_mesh::MeshError },
    /// A tree given for the reference's closest points was built over another mesh.
    #[error(
        "the reference's tree is over {tree_triangles} triangles, the reference has {reference_triangles}"
    )]
    TreeMismatch { tree_triangles: usize, reference_triangles: usize },
    /// The sample count must be at least 1.
    #[error("samples per side must be at least 1")]
    NoSamples,
    /// A buffer could not be allocated (`try_reserve` failed): `what` it was for and its size in bytes.
    #[error("geometric error: cannot allocate {bytes} bytes for {what} (fewer samples need less)")]
    OutOfMemory { what: &'static str, bytes: u64 },
}
