//! lodbake-procedural: placeholder, see its issue.
