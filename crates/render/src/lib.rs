//! lodbake-render: placeholder, see its issue.
