//! Fuzzes the GLB loader: any bytes must give a mesh or a one-line error, never a panic, a hang or an
//! allocation beyond libFuzzer's malloc limit (what a header claims is checked before allocating).
#![no_main]

use libfuzzer_sys::fuzz_target;
use lodbake_io::{Format, LoadLimits, load_from_bytes};
use std::path::Path;

fuzz_target!(|bytes: &[u8]| {
    // A folder that does not exist: a relative buffer or image URI must not read the fuzzer's files.
    let path = Path::new("/nonexistent-lodbake-fuzz/input.glb");
    if let Err(e) = load_from_bytes(bytes, Format::Glb, path, &LoadLimits::default()) {
        assert!(!e.to_string().contains('\n'), "multi-line error: {e}");
    }
});
