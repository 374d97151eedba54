//! The `lodbake` binary: everything is in the library ([`lodbake::run_cli`]).

fn main() {
    quiet_mesa_device_select();
    std::process::exit(lodbake::run_cli());
}

/// Without a Wayland session (no `XDG_RUNTIME_DIR`: CI, ssh, containers) Mesa's Vulkan device-select
/// layer still asks libwayland for the default GPU, and libwayland prints "error: XDG_RUNTIME_DIR is
/// invalid or not set in the environment." twice, which users read as lodbake's error. The layer only
/// orders GPUs for a desktop session (wgpu picks the adapter itself), so it is turned off when there is
/// none, through its documented switch.
fn quiet_mesa_device_select() {
    let runtime_dir = std::env::var_os("XDG_RUNTIME_DIR");
    if runtime_dir.is_none_or(|dir| !std::path::Path::new(&dir).is_dir()) {
        // SAFETY: first thing in main, before any thread exists that could read the environment.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}
