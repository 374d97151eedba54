use lodbake_mesh::MeshError;

/// Why a bake could not run. Displays as one line naming the mesh (`high`/`low`) or option at fault.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// An option out of range, or a map size whose per-texel buffers cannot be allocated (the message
    /// names the buffer and its size in bytes).
    #[error("{0}")]
    BadOption(String),
    #[error("{mesh} mesh: {source}")]
    InvalidMesh { mesh: &'static str, source: MeshError },
    #[error("low mesh has no {attribute}: {hint}")]
    MissingAttribute { attribute: &'static str, hint: &'static str },
    #[error("low mesh: all {0} triangles have zero area in UV space, there is nothing to bake into")]
    NoUvArea(usize),
}
