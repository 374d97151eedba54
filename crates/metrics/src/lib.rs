//! lodbake-metrics: placeholder, see its issue.
