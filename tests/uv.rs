//! End-to-end tests: uv (filled in with its stage).
