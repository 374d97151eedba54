//! lodbake-io: mesh files in and out.
//!
//! In: a path to a `.glb`/`.gltf`, `.obj` or `.ply` file. Out: one merged [`lodbake_mesh::Mesh`]
//! (UVs converted to glTF's top-left origin), or the file written from one, always through a temporary
//! name renamed into place so that no reader ever sees half a file.

mod atomic;
mod error;

pub use atomic::{write_atomically, write_file_atomically};
pub use error::FileError;
