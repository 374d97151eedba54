//! End-to-end tests: io (filled in with its stage).
