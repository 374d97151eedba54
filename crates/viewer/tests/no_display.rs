//! Without a display the viewer says so and fails fast (exit code 2), before reading its inputs; with
//! a display that does not exist, winit's connection error is returned, not a panic.
//! One test in its own binary: it changes the process's environment, and winit allows one event loop
//! per process.

use lodbake_viewer::{Inputs, ViewerConfig, ViewerError, run};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[test]
fn no_display_is_one_line_and_exit_code_2() {
    // SAFETY: the only test of this binary, so no other thread reads the environment meanwhile.
    unsafe {
        std::env::remove_var("DISPLAY");
        std::env::remove_var("WAYLAND_DISPLAY");
    }
    let missing = Inputs::Files { high: PathBuf::from("/nonexistent/high.ply"), lods: vec![] };
    let start = Instant::now();
    let error = run(&ViewerConfig::new(missing.clone())).unwrap_err();
    assert!(start.elapsed() < Duration::from_secs(1));
    assert!(matches!(error, ViewerError::NoDisplay(_)), "{error}");
    assert_eq!(error.exit_code(), 2);
    let message = error.to_string();
    assert!(!message.contains('\n') && message.contains("DISPLAY"), "{message}");

    // A display that nothing serves: winit's connection fails, the viewer reports it.
    let dir = std::env::temp_dir().join(format!("lodbake-viewer-no-display-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let high = dir.join("high.ply");
    lodbake_io::save(&high, &lodbake_procedural::BumpySphere::default().mesh(1200)).unwrap();
    unsafe { std::env::set_var("DISPLAY", ":4711") };
    let start = Instant::now();
    let error = run(&ViewerConfig::new(Inputs::Files { high, lods: vec![] })).unwrap_err();
    assert!(start.elapsed() < Duration::from_secs(10));
    assert!(matches!(error, ViewerError::Display(_)), "{error}");
    assert_eq!(error.exit_code(), 2);
    assert!(error.to_string().contains(":4711"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}
