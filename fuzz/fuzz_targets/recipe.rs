//! Fuzzes the recipe parser of `lodbake run` (`lodbake::recipe::parse`): any text must give a plan or a
//! one-line error with its line and column, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lodbake::recipe;
use std::path::Path;

fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    if let Err(e) = recipe::parse(text, "fuzz.toml", Path::new("/nonexistent-lodbake-fuzz")) {
        let message = e.located(Path::new("fuzz.toml"), text);
        assert!(!message.contains('\n'), "multi-line error: {message}");
    }
});
