use lodbake_mesh::MeshError;

/// Why a bake could not run. Displays as one line naming the mesh (`high`/`low`) or option at fault.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// An option out of range, or a map size whose per-texel buffers cannot be allocated (the message
    /// names the buffer and its size in bytes).
    #[error("{0}")]
    BadOption(String),
    #[error("{mesh} mesh: {source}")]
    InvalidMesh { mesh: Which, source: MeshError },
    #[error("low mesh has no {attribute}: {hint}")]
    MissingAttribute { attribute: &'static str, hint: &'static str },
    #[error("low mesh: all {0} triangles have zero area in UV space, there is nothing to bake into")]
    NoUvArea(usize),
}

/// Which of the bake's two meshes an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// The detailed mesh whose surface is baked.
    High,
    /// The simplified mesh baked into (its UVs, normals and tangents).
    Low,
}

impl std::fmt::Display for Which {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Which::High => "high",
            Which::Low => "low",
        })
    }
}
