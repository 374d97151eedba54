//! lodbake-uv: placeholder, see its issue.
