//! lodbake-tangent: placeholder, see its issue.
