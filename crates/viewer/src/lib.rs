//! lodbake-viewer: `lodbake view`, an interactive window comparing an original mesh with its LODs.
//!
//! In: a [`ViewerConfig`]: the original (HIGH) mesh file and LOD files (`.glb` with their baked normal
//! and height maps; every scene of a multi-scene GLB is a level), or a `lodbake demo`/`lodbake run` output
//! folder whose `report.json` names them; the window size; optionally a `--script` of input events, a
//! `--screenshot` to write after N frames, `--stats`.
//! Out: a window (winit 0.30, X11) whose 3D views are drawn by [`lodbake_render::Renderer`], the same
//! renderer and shaders as every headless render (no second renderer: the window shows the renderer's
//! images, composited on the CPU with the status line and the wireframe overlay); PNG screenshots of the
//! window; a [`ViewerReport`] with the frame times.
//!
//! Unlike a stage crate, this is a user interface on top of all stages: it imports io (files),
//! procedural (a demo folder's generated original is generated again), simplify (the stand-in drawn
//! while the camera moves on a software renderer), render (every 3D pixel) and metrics (the FLIP heat
//! map). No stage imports it; `pipeline` fills a [`ViewerConfig`] from the command line.
//!
//! The original is drawn at full resolution. On a software adapter (lavapipe) a mesh of more than
//! `2 * STAND_IN_TRIANGLES` triangles gets a simplified stand-in, built in the background after the
//! window opens, drawn while the camera or light moves and replaced by the original on the next frame
//! without motion (and in every screenshot and FLIP computation).
//!
//! | input | does |
//! |---|---|
//! | left drag | orbit (0.5 degrees per pixel); on the split line: move it |
//! | middle drag | pan |
//! | right drag | move the light (about the camera's axes, 0.5 degrees per pixel) |
//! | wheel, `+` / `-` | zoom |
//! | arrow keys | orbit 15 degrees |
//! | `a`, Home | frame all (undo zoom and pan) |
//! | `1` .. `5` | LOD shading: flat, Gouraud, Phong, normal map, bump (the original: the same, Phong for 4 and 5) |
//! | `n` | normal map on/off (off: normal-map mode draws Phong) |
//! | `t` | textures on/off (off: both map modes draw Phong) |
//! | `w` | wireframe overlay on the LOD |
//! | `f` | FLIP heat map of the LOD against the original in this view (computed on demand) |
//! | `s` | side by side / one view with a split line |
//! | PageUp / `]`, PageDown / `[` | finer / coarser LOD level |
//! | `p`, F12 | screenshot: `lodbake-view-NNNN.png` in [`ViewerConfig::screenshot_dir`] |
//! | `q`, Escape | quit |
//!
//! Screenshots (the `--screenshot` option, the script's `screenshot` event, the `p` key) are read
//! back from the window's surface after the frame is copied in, so they are what the window shows;
//! `tests/window.rs` runs a scripted session under Xvfb and compares them with headless renders.
//!
//! Reading order: [`run`], `input.rs` (the meshes), `app.rs` (window, event loop, one frame),
//! `state.rs` (what input does), `compose.rs` (the window's pixels), `script.rs` (the `--script` format).

mod app;
mod compose;
mod input;
mod script;
mod state;

pub use compose::{BACKGROUND, Geometry, over_background};
pub use state::{DEGREES_PER_PIXEL, START_AZIMUTH_DEG, START_ELEVATION_DEG, START_LIGHT};

use std::path::PathBuf;

/// Triangles of the stand-in drawn while the camera moves on a software renderer.
pub const STAND_IN_TRIANGLES: usize = 200_000;

/// What to show.
#[derive(Clone, Debug, PartialEq)]
pub enum Inputs {
    /// The original mesh and the LOD files, finest first. Without LODs the original is shown on both
    /// sides.
    Files { high: PathBuf, lods: Vec<PathBuf> },
    /// A pipeline output folder with its `report.json`.
    Folder(PathBuf),
}

impl Inputs {
    /// The command line's positional paths: one folder, or HIGH followed by LOD files.
    pub fn from_paths(paths: &[PathBuf]) -> Result<Inputs, ViewerError> {
        match paths {
            [] => Err(ViewerError::BadInput(
                "nothing to view: pass HIGH [LOD.glb ...] or an output folder".into(),
            )),
            [dir] if dir.is_dir() => Ok(Inputs::Folder(dir.clone())),
            [high, lods @ ..] => Ok(Inputs::Files { high: high.clone(), lods: lods.to_vec() }),
        }
    }
}

/// How to run the window.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewerConfig {
    pub inputs: Inputs,
    /// Window inner size in pixels, each 64 to 8192. Default 1280 x 720.
    pub width: u32,
    pub height: u32,
    /// Input events to replay (format: `script.rs`'s docs, repeated in the README).
    pub script: Option<PathBuf>,
    /// Write the window to this PNG after frame `after_frames` is drawn, then close.
    pub screenshot: Option<PathBuf>,
    /// Close after this many frames (with `screenshot`: write it first). `None`: with `screenshot`,
    /// after the script's last frame (frame 1 without a script); without, stay open.
    pub after_frames: Option<u32>,
    /// Print each frame's time on stderr and a summary at the end.
    pub stats: bool,
    /// Triangles of the stand-in drawn while the camera moves: `None` = [`STAND_IN_TRIANGLES`] on a
    /// software adapter for originals above twice that, none on a GPU, made in the background while the
    /// window is open; `Some(0)` = never; `Some(n)` = on any adapter when the original has more than n,
    /// made before the first frame.
    pub stand_in_triangles: Option<usize>,
    /// Where the screenshot key writes. Default the current directory.
    pub screenshot_dir: PathBuf,
}

impl ViewerConfig {
    /// The defaults for `inputs`: 1280 x 720, no script, no screenshot, no stats, automatic stand-in.
    pub fn new(inputs: Inputs) -> ViewerConfig {
        ViewerConfig {
            inputs,
            width: 1280,
            height: 720,
            script: None,
            screenshot: None,
            after_frames: None,
            stats: false,
            stand_in_triangles: None,
            screenshot_dir: PathBuf::from("."),
        }
    }
}

/// Why the viewer could not run. [`ViewerError::exit_code`] is the CLI's.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// No display to open a window on (checked before anything is loaded).
    #[error("no display: {0}")]
    NoDisplay(String),
    /// The display is named but cannot be used.
    #[error("cannot open a window: {0}")]
    Display(String),
    /// A file, a script or an option is wrong: the message names it.
    #[error("{0}")]
    BadInput(String),
    #[error("{0}")]
    Render(#[from] lodbake_render::RenderError),
    #[error("{0}")]
    Internal(String),
}

impl ViewerError {
    /// 2 for the user's side (no display, bad input), 1 for the machine's.
    pub fn exit_code(&self) -> i32 {
        match self {
            ViewerError::NoDisplay(_) | ViewerError::Display(_) | ViewerError::BadInput(_) => 2,
            ViewerError::Render(lodbake_render::RenderError::BadInput(_)) => 2,
            ViewerError::Render(_) | ViewerError::Internal(_) => 1,
        }
    }
}

/// What a session did.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ViewerReport {
    pub adapter: String,
    pub frames: u32,
    /// Every frame's time from the start of its work to its presentation, milliseconds.
    pub frame_ms: Vec<f64>,
    /// Which frames rendered the full original (not the stand-in, not a cached image).
    pub full_frames: Vec<u32>,
    /// Which frames drew the stand-in.
    pub stand_in_frames: Vec<u32>,
    pub screenshots: Vec<PathBuf>,
    /// The screenshots were read back from the window's surface (what it showed), not taken from the
    /// image copied into it (the fallback where the surface cannot be copied from).
    pub screenshots_from_surface: bool,
    /// The last FLIP mean shown, if the heat map was computed.
    pub last_flip: Option<f64>,
}

/// Opens the window and runs until it is closed (or the script, `after_frames`, quits). Fails in
/// well under a second with [`ViewerError::NoDisplay`] when there is no display, after checking the
/// window size and before reading any input. winit allows one event loop per process: a second call in the same process fails.
pub fn run(config: &ViewerConfig) -> Result<ViewerReport, ViewerError> {
    // The options first, as every lodbake command checks them before anything else.
    for (name, value) in [("width", config.width), ("height", config.height)] {
        if !(64..=8192).contains(&value) {
            return Err(ViewerError::BadInput(format!("window {name} {value} is outside 64..=8192 pixels")));
        }
    }
    check_display()?;
    let script = match &config.script {
        Some(path) => script::Script::load(path)?,
        None => script::Script::default(),
    };
    let scene = input::load(&config.inputs)?;
    app::run_window(config, scene, script)
}

/// This build talks X11 (Xvfb, Xorg, XWayland): it needs `DISPLAY`.
fn check_display() -> Result<(), ViewerError> {
    if !cfg!(target_os = "linux") {
        return Ok(());
    }
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if set("DISPLAY") {
        Ok(())
    } else if set("WAYLAND_DISPLAY") {
        Err(ViewerError::NoDisplay(
            "WAYLAND_DISPLAY is set but DISPLAY is not; this viewer talks X11: enable XWayland".into(),
        ))
    } else {
        Err(ViewerError::NoDisplay(
            "neither DISPLAY nor WAYLAND_DISPLAY is set (for a headless run: xvfb-run lodbake view ...)"
                .into(),
        ))
    }
}
