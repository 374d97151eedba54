//! One module per subcommand: its options (`Args`), checked into a typed configuration before any work
//! (bad values exit 2 with nothing written), and its `run`, which calls [`crate::stages`] and prints.

pub mod bake;
pub mod batch;
pub mod cache;
pub mod compare;
pub mod demo;
pub mod figure;
pub mod generate;
pub mod info;
pub mod render;
pub mod run;
pub mod simplify;
pub mod sweep;
pub mod tangents;
pub mod uv;
pub mod view;
