//! Sample counts the memory cannot hold (issue 17, item 2): `compare --meshes --samples 100000000`
//! under an address-space limit is a one-line error naming the buffer and its size, not an abort.
//! Alone in its test binary: the limit it sets applies to the whole process.

use lodbake_mesh::{Mesh, Vec3};
use lodbake_metrics::{GeometricErrorOptions, MetricsError, geometric_error};

fn tetrahedron() -> Mesh {
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    Mesh::new(positions, vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3])
}

/// This process's address space now, bytes (Linux `VmSize`).
fn address_space() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmSize:")).unwrap();
    line[7..].trim().trim_end_matches("kB").trim().parse::<u64>().unwrap() * 1024
}

#[test]
fn sample_buffers_the_memory_cannot_hold_are_one_line_errors() {
    let mesh = tetrahedron();
    let with = |samples_per_side| GeometricErrorOptions { samples_per_side, ..Default::default() };
    // More than any address space: the request itself overflows.
    let e = geometric_error(&mesh, &mesh, &with(1 << 59)).unwrap_err();
    assert_eq!(e, MetricsError::OutOfMemory { what: "the reference surface's samples", bytes: 1 << 63 });
    assert_eq!(
        e.to_string(),
        "geometric error: cannot allocate 9223372036854775808 bytes for the reference surface's samples \
         (fewer samples need less)"
    );
    // The case: 1e8 samples a side (1.6 GB each, then 0.8 GB of distances) under an address
    // space limit of 2 GB more than the process uses now.
    let limit = address_space() + (2 << 30);
    let rlimit = libc::rlimit { rlim_cur: limit, rlim_max: libc::RLIM_INFINITY };
    // SAFETY: setrlimit reads the struct only; lowering the soft limit needs no privilege.
    assert_eq!(unsafe { libc::setrlimit(libc::RLIMIT_AS, &rlimit) }, 0);
    let e = geometric_error(&mesh, &mesh, &with(100_000_000)).unwrap_err();
    assert_eq!(e, MetricsError::OutOfMemory { what: "the test surface's samples", bytes: 1_600_000_000 });
    assert!(!e.to_string().contains('\n'));
    let unlimited = libc::rlimit { rlim_cur: libc::RLIM_INFINITY, rlim_max: libc::RLIM_INFINITY };
    // SAFETY: as above; raising the soft limit back to the hard limit needs no privilege.
    assert_eq!(unsafe { libc::setrlimit(libc::RLIMIT_AS, &unlimited) }, 0);
    assert!(geometric_error(&mesh, &mesh, &with(1000)).is_ok());
}
