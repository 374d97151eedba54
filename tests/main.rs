//! The end-to-end tests of the `lodbake` binary, one module per area, in one test binary (one link of
//! wgpu and friends instead of one per file). Helpers are in `common`; test meshes in `tests/data/` and
//! `assets/`, never outside the repository.

mod common;

mod bake;
mod batch;
mod cli_args;
mod hostile_inputs;
mod interrupted_bake;
mod io;
mod material_bake;
mod metrics;
mod pipeline;
mod reliability;
mod render;
mod scene;
mod simplify;
mod tangent;
mod uv;
