//! End-to-end tests: uv_tangent (filled in with its stage).
