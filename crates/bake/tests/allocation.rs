//! A map size the memory cannot hold (issue 17, item 2): `bake --size 16384` under a 4 GB address-space
//! limit fails at once, before any ray is cast, with a one-line error naming the buffer and its size.
//! Alone in its test binary: the limit it sets applies to the whole process.

use lodbake_bake::{BakeError, BakeOptions, bake_maps};
use lodbake_mesh::Mesh;
use std::time::Instant;

/// This process's address space now, bytes (Linux `VmSize`).
fn address_space() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmSize:")).unwrap();
    line[7..].trim().trim_end_matches("kB").trim().parse::<u64>().unwrap() * 1024
}

#[test]
fn a_16384_map_under_an_address_space_limit_is_a_one_line_error_before_the_rays() {
    // 1 GB more than the process uses now: less than the 3.2 GB of 16384^2 f32 normals.
    let limit = address_space() + (1 << 30);
    let rlimit = libc::rlimit { rlim_cur: limit, rlim_max: libc::RLIM_INFINITY };
    // SAFETY: setrlimit reads the struct only; lowering the soft limit needs no privilege.
    assert_eq!(unsafe { libc::setrlimit(libc::RLIMIT_AS, &rlimit) }, 0);
    let options = BakeOptions { size: 16384, ..BakeOptions::default() };
    let start = Instant::now();
    // No mesh at all: the buffers are allocated before the meshes are even looked at.
    let e = bake_maps(&Mesh::default(), &Mesh::default(), &options, &lodbake_bake::NoProgress).unwrap_err();
    let elapsed = start.elapsed();
    let BakeError::OutOfMemory { what, bytes, size } = &e else { panic!("{e}") };
    assert_eq!((what.as_str(), *bytes, *size), ("normals", 3_221_225_472, 16384));
    assert_eq!(
        e.to_string(),
        "cannot allocate 3221225472 bytes for the normals of a 16384x16384 map (lower the size)"
    );
    assert!(elapsed.as_secs() < 2, "{elapsed:?}: the error must come before any work");
}
