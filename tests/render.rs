//! End-to-end tests: render (filled in with its stage).
