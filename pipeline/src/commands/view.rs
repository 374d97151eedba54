//! `lodbake view HIGH [LOD.glb ...]` or `lodbake view OUTPUT_FOLDER`: the interactive window of
//! [`lodbake_viewer`] comparing the original with its LODs (keys: the README, or the crate docs).
//! Without a display: one line, exit status 2, before any input is read.

use crate::cli::{CliError, ErrorKind, Output};
use lodbake_viewer::{Inputs, ViewerConfig, ViewerError};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// HIGH [LOD.glb ...], or one output folder of `lodbake demo`/`run` (its report.json names them).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Window size in pixels, WIDTHxHEIGHT (each 64 to 8192).
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Input events to replay: "FRAME key NAME", "FRAME drag BUTTON X0 Y0 X1 Y1 [STEPS]",
    /// "FRAME scroll LINES", "FRAME screenshot PATH", "FRAME quit".
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Write the window to this PNG after --after-frames frames, then close.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Close after this many frames [default with --screenshot: the script's last frame, or 1].
    #[arg(long)]
    pub after_frames: Option<u32>,
    /// Print every frame's time and a summary on stderr (with --json: the report on stdout).
    #[arg(long)]
    pub stats: bool,
    /// Triangles of the stand-in drawn while the camera moves (0: never) [default: 200000 on a
    /// software renderer, none on a GPU].
    #[arg(long)]
    pub stand_in: Option<usize>,
    /// Where the screenshot key (p, F12) writes its PNGs.
    #[arg(long, default_value = ".")]
    pub screenshot_dir: PathBuf,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once('x').ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT"))?;
    let number = |s: &str| s.parse::<u32>().map_err(|e| format!("`{s}`: {e}"));
    Ok((number(w)?, number(h)?))
}

impl From<ViewerError> for CliError {
    fn from(e: ViewerError) -> CliError {
        let kind = if e.exit_code() == crate::cli::EXIT_BAD_INPUT {
            ErrorKind::BadInput
        } else {
            ErrorKind::Internal
        };
        CliError { kind, message: format!("view: {e}") }
    }
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let mut config = ViewerConfig::new(Inputs::from_paths(&args.inputs)?);
    (config.width, config.height) = args.size;
    config.script = args.script.clone();
    config.screenshot = args.screenshot.clone();
    config.after_frames = args.after_frames;
    config.stats = args.stats;
    config.stand_in_triangles = args.stand_in;
    config.screenshot_dir = args.screenshot_dir.clone();
    let report = lodbake_viewer::run(&config)?;
    if out.json {
        out.report(&report, String::new)?;
    }
    Ok(())
}
