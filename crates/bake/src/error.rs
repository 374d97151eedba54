use lodbake_mesh::MeshError;

/// Why a bake could not run. Displays as one line naming the mesh (`high`/`low`) or option at fault.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// An option out of range.
    #[error("{0}")]
    BadOption(String),
    /// A per-texel buffer of a `size`^2 map that the memory cannot hold (`try_reserve` failed): `what`
    /// it was for and its size in bytes.
    #[error("cannot allocate {bytes} bytes for the {what} of a {size}x{size} map (lower the size)")]
    OutOfMemory { what: String, bytes: u64, size: u32 },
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
