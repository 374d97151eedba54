//! End-to-end tests: pipeline (filled in with its stage).
