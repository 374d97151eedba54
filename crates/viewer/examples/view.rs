//! `lodbake view` without the rest of the CLI: the same arguments, the same adapter.
//!   cargo run -p lodbake-viewer --example view -- out/demo --stats
//!   xvfb-run cargo run -p lodbake-viewer --example view -- high.ply low.glb --script keys.txt

use clap::Parser;
use lodbake_viewer::{Inputs, ViewerConfig};
use std::path::PathBuf;

/// Interactive window comparing the original with its LODs (keys: see the README).
#[derive(clap::Args, Debug)]
pub struct Args {
    /// HIGH [LOD.glb ...], or one output folder of `lodbake demo`/`run` (its report.json names them).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Window size in pixels, WIDTHxHEIGHT.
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
    /// Print every frame's time and a summary on stderr.
    #[arg(long)]
    pub stats: bool,
    /// Triangles of the stand-in drawn while the camera moves (0: never) [default: 200000 on a
    /// software renderer, none on a GPU].
    #[arg(long)]
    pub stand_in: Option<usize>,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once('x').ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT"))?;
    let number = |s: &str| s.parse::<u32>().map_err(|e| format!("`{s}`: {e}"));
    Ok((number(w)?, number(h)?))
}

/// The adapter: the command line into a ViewerConfig, the error into one line and an exit code.
pub fn view(args: &Args) -> Result<(), (String, i32)> {
    let fail = |e: lodbake_viewer::ViewerError| (e.to_string(), e.exit_code());
    let mut config = ViewerConfig::new(Inputs::from_paths(&args.inputs).map_err(fail)?);
    (config.width, config.height) = args.size;
    config.script = args.script.clone();
    config.screenshot = args.screenshot.clone();
    config.after_frames = args.after_frames;
    config.stats = args.stats;
    config.stand_in_triangles = args.stand_in;
    lodbake_viewer::run(&config).map(drop).map_err(fail)
}

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    args: Args,
}

fn main() {
    if let Err((message, code)) = view(&Cli::parse().args) {
        eprintln!("lodbake view: {message}");
        std::process::exit(code);
    }
}
