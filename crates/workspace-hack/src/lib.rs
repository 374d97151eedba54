//! lodbake-workspace-hack: no code. Its Cargo.toml turns on the union of the features that the main
//! workspace and the Python bindings (python/, a workspace of its own) want, so that both compile the
//! same dependency artifacts into one target folder (see the comment there).
