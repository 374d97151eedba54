//! End-to-end tests: metrics (filled in with its stage).
