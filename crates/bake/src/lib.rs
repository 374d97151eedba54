//! lodbake-bake: placeholder, see its issue.
