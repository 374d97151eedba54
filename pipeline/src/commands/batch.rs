//! `lodbake batch MANIFEST.toml [--jobs N] [--max-memory 8G] [--keep-going] [--force]
//! [--log-format human|json] [--cache DIR]`: every input of a batch manifest ([`crate::batch`]) through
//! its recipe, each into its own output folder (an all-or-nothing set, as `lodbake run` writes it).
//!
//! In: the manifest and the options, checked into one [`Config`] before any work. Out: the output
//! folders; on a terminal a line per running asset, one JSON line per finished asset on stdout with
//! `--log-format json` (asset, status built|cached|failed|skipped, seconds, peak RSS, estimate, key), a
//! summary table on stderr (or the summary as JSON with `--json`), and the exit status: 0 when every
//! asset was built or cached, 2 when only bad inputs failed (each named on one line), else 1.
//!
//! Incremental ([`crate::cache`]): an asset whose output folder holds its key's cache entry is not
//! run; one whose key the cache holds is copied from it; the others are built, each in a worker process
//! (`lodbake batch-worker`, the same run as `lodbake run`) started by [`crate::schedule`] under
//! `--jobs` and `--max-memory`, and stored in the cache when done. `--force` builds every asset.
//! A failure stops new assets from starting unless `--keep-going`.

use crate::batch::{self, Asset};
use crate::cache::{self, Cache};
use crate::cli::{self, CliError, ErrorKind, Output, show_bytes};
use crate::limits;
use crate::schedule::{self, Budget, Events, Finished, Job};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The batch manifest (TOML): input globs, a recipe, per-pattern overrides, an output layout.
    pub manifest: PathBuf,
    /// Assets run at once; default: the number of cores.
    #[arg(long, value_name = "N")]
    pub jobs: Option<u32>,
    /// What the running assets' estimated peak memory may add up to (8G, 512M, bytes); an asset
    /// estimated over it runs alone. Default: the machine's memory.
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<String>,
    /// Go on starting assets after one failed.
    #[arg(long)]
    pub keep_going: bool,
    /// Build every asset, even those up to date or in the cache.
    #[arg(long)]
    pub force: bool,
    /// `json`: one JSON line per finished asset on stdout.
    #[arg(long, value_enum, default_value = "human")]
    pub log_format: LogFormat,
    /// The cache folder (shared between checkouts); default: the manifest's `cache`, else
    /// `.lodbake-cache` in the output layout's fixed prefix.
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    Human,
    Json,
}

/// The checked options and the manifest: everything the batch needs, parsed once.
struct Config {
    manifest: batch::Manifest,
    cache: Cache,
    budget: Budget,
    keep_going: bool,
    force: bool,
    json_lines: bool,
}

impl Config {
    fn new(args: &Args) -> Result<Config, CliError> {
        // The options first: a bad one is refused before the manifest is read.
        let jobs = match args.jobs {
            Some(jobs) => limits::JOBS.check("--jobs", jobs).map_err(CliError::bad_input)? as usize,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let max_memory = match &args.max_memory {
            Some(text) => {
                cli::parse_bytes(text).map_err(|e| CliError::bad_input(format!("--max-memory: {e}")))?
            }
            None => crate::meter::proc_bytes("/proc/meminfo", "MemTotal").unwrap_or(u64::MAX),
        };
        let manifest = batch::load(&args.manifest).map_err(CliError::bad_input)?;
        let cache = Cache { dir: args.cache.clone().unwrap_or_else(|| manifest.cache.clone()) };
        let budget = Budget { jobs, max_memory };
        Ok(Config {
            manifest,
            cache,
            budget,
            keep_going: args.keep_going,
            force: args.force,
            json_lines: args.log_format == LogFormat::Json,
        })
    }
}

/// How an asset ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Built,
    Cached,
    Failed,
    /// Not started: an earlier asset failed and `--keep-going` was not given.
    Skipped,
}

/// One finished asset: a JSON line, a row of the summary.
#[derive(Clone, Debug, Serialize)]
pub struct AssetReport {
    pub asset: String,
    pub status: Status,
    pub seconds: f64,
    pub peak_rss_bytes: Option<u64>,
    pub estimate_bytes: Option<u64>,
    pub key: Option<String>,
    pub error: Option<String>,
    #[serde(skip)]
    kind: Option<ErrorKind>,
}

/// The whole batch (`--json`).
#[derive(Debug, Serialize)]
pub struct BatchReport {
    pub manifest: String,
    pub assets: Vec<AssetReport>,
    pub built: usize,
    pub cached: usize,
    pub failed: usize,
    pub skipped: usize,
    pub seconds: f64,
    /// The largest sum of the workers' resident memory sampled at one time.
    pub peak_summed_rss_bytes: Option<u64>,
    pub jobs: usize,
    pub max_memory_bytes: u64,
}

/// An asset about to be built.
struct Pending {
    key: String,
    estimate: u64,
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let config = Config::new(args)?;
    let start = Instant::now();
    let assets = &config.manifest.assets;
    let mut log = Log::new(&config, out);
    let mut pending: Vec<Option<Pending>> = assets.iter().map(|_| None).collect();
    let mut jobs = Vec::new();
    for (i, asset) in assets.iter().enumerate() {
        if log.stopped {
            break;
        }
        let began = Instant::now();
        match check(asset, &config) {
            Ok(Check::Current(key)) => log.done(i, Status::Cached, began, Some(key), None),
            Ok(Check::Build(p)) => {
                jobs.push(job(i, asset, &p, &config, out));
                pending[i] = Some(p);
            }
            Err((key, e)) => log.done(i, Status::Failed, began, key, Some(e)),
        }
    }
    for (i, p) in pending.iter().enumerate() {
        let Some(p) = p else { continue };
        log.estimates[i] = Some(p.estimate);
        if p.estimate > config.budget.max_memory {
            log.say(&format!(
                "lodbake: warning: {}: estimated peak {} is over --max-memory {}: it runs alone",
                assets[i].shown,
                show_bytes(p.estimate),
                show_bytes(config.budget.max_memory)
            ));
        }
    }
    if !jobs.is_empty() && !log.stopped {
        log.say(&format!(
            "batch: building {} of {} assets, {} at a time within {} (estimated peaks {} to {}; each in the \
             summary)",
            jobs.len(),
            assets.len(),
            config.budget.jobs,
            show_bytes(config.budget.max_memory),
            show_bytes(jobs.iter().map(|j| j.estimate).min().unwrap_or(0)),
            show_bytes(jobs.iter().map(|j| j.estimate).max().unwrap_or(0)),
        ));
    }
    log.pending = pending;
    let mut jobs = if log.stopped { Vec::new() } else { jobs };
    // Workers share the cores instead of each starting one thread per core (outputs are the same
    // whatever the thread count); a thread count the user set is left alone.
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = (cores / config.budget.jobs.min(jobs.len()).max(1)).max(1);
        for job in &mut jobs {
            job.command.env("RAYON_NUM_THREADS", threads.to_string());
        }
    }
    let peak_summed_rss_bytes = schedule::run(jobs, config.budget, &mut log);
    log.multi.clear().ok();

    let reports: Vec<AssetReport> = assets
        .iter()
        .enumerate()
        .map(|(i, asset)| {
            log.reports[i].clone().unwrap_or(AssetReport {
                asset: asset.shown.clone(),
                status: Status::Skipped,
                seconds: 0.0,
                peak_rss_bytes: None,
                estimate_bytes: log.estimates[i],
                key: log.pending[i].as_ref().map(|p| p.key.clone()),
                error: None,
                kind: None,
            })
        })
        .collect();
    let count = |s: Status| reports.iter().filter(|r| r.status == s).count();
    let report = BatchReport {
        manifest: config.manifest.path.display().to_string(),
        built: count(Status::Built),
        cached: count(Status::Cached),
        failed: count(Status::Failed),
        skipped: count(Status::Skipped),
        assets: reports,
        seconds: start.elapsed().as_secs_f64(),
        peak_summed_rss_bytes,
        jobs: config.budget.jobs,
        max_memory_bytes: config.budget.max_memory,
    };
    out.report(&report, || summary_table(&report))?;
    if report.failed + report.skipped == 0 {
        return Ok(());
    }
    let message = format!(
        "{}: {} of {} assets not built ({} failed, {} skipped)",
        report.manifest,
        report.failed + report.skipped,
        report.assets.len(),
        report.failed,
        report.skipped
    );
    // Bad input only when every failure was the input's: then fixing the inputs is what helps.
    let mut failed = report.assets.iter().filter(|r| r.status == Status::Failed);
    match failed.all(|r| r.kind == Some(ErrorKind::BadInput)) {
        true => Err(CliError::bad_input(message)),
        false => Err(CliError::internal(message)),
    }
}

/// What to do with an asset.
enum Check {
    /// Its output folder holds its key's entry (restored from the cache if needed).
    Current(String),
    Build(Pending),
}

/// Probes `asset`'s input, computes its key and looks it up: an error (with the key if it was
/// computed) fails the asset before anything runs.
fn check(asset: &Asset, config: &Config) -> Result<Check, (Option<String>, CliError)> {
    let probe = lodbake_io::probe(&asset.path).map_err(|e| (None, CliError::from(e)))?;
    let key = cache::key(asset, &probe, &config.manifest.base).map_err(|e| (None, e))?;
    let out_dir = &asset.plan.output.dir;
    if !config.force {
        if config.cache.is_current(&key, out_dir) {
            return Ok(Check::Current(key));
        }
        match config.cache.restore(&key, out_dir) {
            Ok(true) => return Ok(Check::Current(key)),
            Ok(false) => {}
            Err(e) => return Err((Some(key), e)),
        }
    }
    let estimate = batch::estimate_peak_bytes(&asset.plan, probe.triangles);
    Ok(Check::Build(Pending { key, estimate }))
}

/// The worker process of asset `i`: this binary's `batch-worker` on the asset's resolved recipe, under
/// the same limits.
fn job(i: usize, asset: &Asset, pending: &Pending, config: &Config, out: &Output) -> Job {
    let exe = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("lodbake"));
    let mut command = std::process::Command::new(exe);
    command.arg("--quiet");
    command.arg("--max-triangles").arg(out.limits.max_triangles.to_string());
    command.arg("--max-texture-size").arg(out.limits.max_texture_size.to_string());
    command.arg("batch-worker").arg("--base").arg(&config.manifest.base).arg("--name").arg(&asset.name);
    Job { id: i, command, stdin: asset.recipe_text.clone().into_bytes(), estimate: pending.estimate }
}

/// The batch's display and record of finished assets.
struct Log<'a> {
    config: &'a Config,
    multi: MultiProgress,
    bars: Vec<Option<ProgressBar>>,
    reports: Vec<Option<AssetReport>>,
    estimates: Vec<Option<u64>>,
    pending: Vec<Option<Pending>>,
    stopped: bool,
}

impl<'a> Log<'a> {
    fn new(config: &'a Config, out: &'a Output) -> Log<'a> {
        let n = config.manifest.assets.len();
        // indicatif draws only on a terminal: in a pipe or a CI log the batch is quiet until its summary.
        let multi = match out.quiet || out.json || config.json_lines {
            true => MultiProgress::with_draw_target(indicatif::ProgressDrawTarget::hidden()),
            false => MultiProgress::new(),
        };
        Log {
            config,
            multi,
            bars: (0..n).map(|_| None).collect(),
            reports: vec![None; n],
            estimates: vec![None; n],
            pending: (0..n).map(|_| None).collect(),
            stopped: false,
        }
    }

    /// A message on stderr that does not tear the progress lines.
    fn say(&self, text: &str) {
        self.multi.suspend(|| cli::say(text));
    }

    /// Records asset `i` as finished; prints its JSON line, or its error.
    fn done(
        &mut self,
        i: usize,
        status: Status,
        began: Instant,
        key: Option<String>,
        error: Option<CliError>,
    ) {
        self.record(
            i,
            AssetReport {
                asset: self.config.manifest.assets[i].shown.clone(),
                status,
                seconds: began.elapsed().as_secs_f64(),
                peak_rss_bytes: None,
                estimate_bytes: self.estimates[i],
                key,
                kind: error.as_ref().map(|e| e.kind),
                error: error.map(|e| e.message),
            },
        );
    }

    fn record(&mut self, i: usize, report: AssetReport) {
        if let Some(error) = &report.error {
            self.say(&format!("lodbake: error: {error}"));
            self.stopped |= !self.config.keep_going;
        } else if let Some(bar) = &self.bars[i] {
            bar.finish_and_clear();
            let _ = self.multi.println(format!(
                "{:>7} {} in {:.1} s",
                format!("{:?}", report.status).to_lowercase(),
                report.asset,
                report.seconds
            ));
        }
        if self.config.json_lines {
            let line = serde_json::to_string(&report).expect("a report serialises");
            println_stdout(&line);
        }
        self.reports[i] = Some(report);
    }
}

/// A JSON line on stdout; a reader that went away (`| head`) is not the batch's failure.
fn println_stdout(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{line}");
}

impl Events for Log<'_> {
    fn started(&mut self, id: usize, estimate: u64) {
        let bar = self.multi.add(ProgressBar::new_spinner());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {elapsed:>4} {prefix} {msg}").expect("static template"),
        );
        bar.set_prefix(self.config.manifest.assets[id].shown.clone());
        bar.set_message(format!("(estimated {})", show_bytes(estimate)));
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        self.bars[id] = Some(bar);
    }

    fn sampled(&mut self, id: usize, rss: u64) {
        if let (Some(bar), Some(estimate)) = (&self.bars[id], self.estimates[id]) {
            bar.set_message(format!("{} of an estimated {}", show_bytes(rss), show_bytes(estimate)));
        }
    }

    fn finished(&mut self, f: Finished) -> bool {
        let asset = &self.config.manifest.assets[f.id];
        let key = self.pending[f.id].as_ref().map(|p| p.key.clone());
        // The worker's warnings (what an input loses on the way) are the user's to see; its progress
        // was off (--quiet) and its error is reported below.
        for line in f.stderr.lines().filter(|l| l.starts_with("lodbake: warning:")) {
            self.say(line);
        }
        let error = match f.status.code() {
            Some(0) => {
                // A build the cache cannot keep is still a build: say so, and go on.
                let stored = key.as_ref().map(|key| self.config.cache.store(key, &asset.plan.output.dir));
                if let Some(Err(e)) = stored {
                    self.say(&format!("lodbake: warning: {}: not cached: {}", asset.shown, e.message));
                }
                None
            }
            code => {
                // The worker's own one-line error names the file and the problem.
                let line = f.stderr.lines().rev().find_map(|l| l.strip_prefix("lodbake: error: "));
                let message = match (line, code) {
                    (Some(line), _) => line.to_string(),
                    (None, Some(code)) => format!("{}: the worker exited with status {code}", asset.shown),
                    (None, None) => {
                        use std::os::unix::process::ExitStatusExt;
                        let signal = f.status.signal().unwrap_or(0);
                        format!("{}: the worker was killed by signal {signal} (out of memory?)", asset.shown)
                    }
                };
                Some(match code {
                    Some(cli::EXIT_BAD_INPUT) => CliError::bad_input(message),
                    _ => CliError::internal(message),
                })
            }
        };
        self.record(
            f.id,
            AssetReport {
                asset: asset.shown.clone(),
                status: if error.is_some() { Status::Failed } else { Status::Built },
                seconds: f.seconds,
                peak_rss_bytes: f.peak_rss,
                estimate_bytes: self.estimates[f.id],
                key,
                kind: error.as_ref().map(|e| e.kind),
                error: error.map(|e| e.message),
            },
        );
        !self.stopped
    }
}

/// The table printed at the end.
fn summary_table(report: &BatchReport) -> String {
    let width = report.assets.iter().map(|a| a.asset.len()).max().unwrap_or(5).max(5);
    let mut text =
        format!("{:<width$} {:>7} {:>8} {:>9} {:>9}\n", "asset", "status", "seconds", "estimate", "peak RSS");
    let bytes = |b: Option<u64>| b.map_or("-".to_string(), show_bytes);
    for a in &report.assets {
        let status = format!("{:?}", a.status).to_lowercase();
        text += &format!(
            "{:<width$} {status:>7} {:>8.2} {:>9} {:>9}\n",
            a.asset,
            a.seconds,
            bytes(a.estimate_bytes),
            bytes(a.peak_rss_bytes)
        );
    }
    text += &format!(
        "{} assets: {} built, {} cached, {} failed, {} skipped in {:.1} s; peak summed RSS {} ({} jobs, budget {})",
        report.assets.len(),
        report.built,
        report.cached,
        report.failed,
        report.skipped,
        report.seconds,
        bytes(report.peak_summed_rss_bytes),
        report.jobs,
        show_bytes(report.max_memory_bytes)
    );
    text
}
