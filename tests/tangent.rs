//! End-to-end tests: tangent (filled in with its stage).
