//! End-to-end tests: bake (filled in with its stage).
