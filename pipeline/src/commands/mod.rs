//! One module per subcommand: its options (`Args`) and its `run`.

pub mod bake;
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
