//! Fuzzes the recipe parser of `lodbake run`: any text must give a plan or a one-line error with its
//! line and column, never a panic. The parser lives in the binary crate, so it is compiled in by path.
#![no_main]

#[path = "../../pipeline/src/orchestrate/recipe.rs"]
#[allow(dead_code)]
mod recipe;

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    if let Err(e) = recipe::parse(text, "fuzz.toml", Path::new("/nonexistent-lodbake-fuzz")) {
        let message = e.located(Path::new("fuzz.toml"), text);
        assert!(!message.contains('\n'), "multi-line error: {message}");
    }
});
