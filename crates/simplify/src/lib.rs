//! lodbake-simplify: placeholder, see its issue.
