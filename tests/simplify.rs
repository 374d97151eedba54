//! End-to-end tests: simplify (filled in with its stage).
