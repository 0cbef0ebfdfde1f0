//! `mog`, the mogbench command line. Each subcommand parses its arguments here and calls one
//! library function; the work happens in the `runs` and `scenarios` crates. `main_with` is
//! the whole command line with the trial runner given: the `mog` binary passes the protocol
//! runners, the test support's `mog-fake` a runner that simulates nothing.
//!
//! Exit codes: 0 success, 1 output could not be written (or a trial runner failed), 2 bad input
//! (arguments, sweep or scene file, output directory in the way), 3 the world diverged (`scene
//! run`; its tables are still written).
//!

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use runs::scene_file::{self, RunOptions, SceneError};
use runs::sweep::{self, eta_text, names, presets, Eta, Progress, RunReport, Setting, Shard, StopFlag, Sweep, SweepError, TrialRunner};
use scenarios::trial::{StatusCounts, TrialRecord};
use signal_hook::consts::{SIGINT, SIGTERM};

#[derive(Parser)]
#[command(name = "mog", version, about = "mogbench: multi-object grasping benchmarks on a batch rigid-body engine")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a sweep (a TOML file or a preset; with no arguments the `quick` preset into results/)
    Run(RunArgs),
    /// Summarise a results directory: print the metrics, write DIR/summary.parquet, DIR/report.md, DIR/report.html and the plots in DIR/plots/
    Report(ReportArgs),
    /// List what a sweep can name
    List(ListArgs),
    /// Scene files: simulate one scene and record it
    #[command(subcommand)]
    Scene(SceneCommand),
}

#[derive(Args)]
struct RunArgs {
    /// the sweep file (TOML); without it, --preset
    #[arg(value_name = "SWEEP.toml", conflicts_with = "preset")]
    sweep: Option<PathBuf>,
    /// an embedded sweep (`mog list presets`)
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// output directory: DIR/trials/shard=K/, DIR/rounds/shard=K/, DIR/summary.parquet
    #[arg(long, value_name = "DIR", default_value = "results")]
    out: PathBuf,
    /// worker threads (default: every core); results do not depend on it
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// run the trials with index i % N == K only, for cluster array jobs (0 <= K < N)
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    shard: Option<Shard>,
    /// finish this shard's interrupted run in DIR: finished trials are kept, the rest are run
    #[arg(long, conflicts_with = "force")]
    resume: bool,
    /// replace what DIR holds (another sweep's results, this shard's, other files' names we use)
    #[arg(long)]
    force: bool,
    /// plain progress lines instead of a progress bar
    #[arg(long)]
    quiet: bool,
    /// finish a part file every N trials (tests)
    #[arg(long, hide = true, default_value_t = sweep::PART_TRIALS)]
    part_trials: u64,
    /// ... or every S seconds
    #[arg(long, hide = true, default_value_t = sweep::PART_SECONDS)]
    part_seconds: f64,
    /// seconds between plain progress lines
    #[arg(long, hide = true, default_value_t = 10.0)]
    progress_seconds: f64,
}

#[derive(Args)]
struct ReportArgs {
    /// a results directory (the --out of `mog run`), sharded or not
    dir: PathBuf,
}

#[derive(Copy, Clone, ValueEnum)]
enum ListWhat {
    Presets,
    Objects,
    Hands,
    Strategies,
    Settings,
}

#[derive(Args)]
struct ListArgs {
    what: ListWhat,
}

#[derive(Subcommand)]
enum SceneCommand {
    /// Simulate a scene file; write DIR/trajectory.parquet and DIR/frames.parquet
    Run(SceneRunArgs),
}

#[derive(Args)]
struct SceneRunArgs {
    /// the scene file (TOML)
    scene: PathBuf,
    /// simulated time [s], rounded to whole steps
    #[arg(long)]
    seconds: f64,
    /// output directory; created if missing, refused if not empty (see --force)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// sample the trajectory every N steps (plus step 0 and the last step)
    #[arg(long, value_name = "N", default_value_t = scene_file::DEFAULT_EVERY, value_parser = clap::value_parser!(u32).range(1..))]
    every: u32,
    /// write into a non-empty output directory, replacing its tables
    #[arg(long)]
    force: bool,
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    s.parse()
}

/// Runs the command line (`std::env::args`) with the trial runner `runner` makes.
pub fn main_with<R: TrialRunner>(runner: impl FnOnce() -> R) -> ExitCode {
    // a closed pipe (`mog list objects | head -3`) ends the process quietly, as it does any
    // Unix filter, instead of a panic on the next write
    // SAFETY: called first thing, before any thread is started; SIG_DFL is a valid disposition
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Scene(SceneCommand::Run(args)) => scene_run(args).map_err(|e| (e.exit_code(), e.to_string())),
        Command::Run(args) => run(args, runner).map_err(|e| (e.exit_code(), e.to_string())),
        Command::Report(args) => report(args).map_err(|e| (e.exit_code(), e.to_string())),
        Command::List(args) => {
            list(args.what);
            Ok(0)
        }
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}

fn scene_run(args: SceneRunArgs) -> Result<u8, SceneError> {
    let options = RunOptions { seconds: args.seconds, out: args.out, every: args.every, force: args.force };
    let summary = scene_file::run_scene_file(&args.scene, &options)?;
    println!("{}: {summary}", args.scene.display());
    Ok(if summary.is_ok() { 0 } else { scene_file::EXIT_DIVERGED })
}

fn run<R: TrialRunner>(args: RunArgs, runner: impl FnOnce() -> R) -> Result<u8, SweepError> {
    // the sweep
    let sweep = match (&args.sweep, &args.preset) {
        (Some(path), _) => {
            let text = std::fs::read_to_string(path).map_err(|e| SweepError::input(format!("cannot read sweep file '{}': {e}", path.display())))?;
            Sweep::from_toml(&path.display().to_string(), &text)?
        }
        (None, Some(name)) => presets::preset(name)?,
        (None, None) => presets::preset(presets::DEFAULT_PRESET)?,
    };
    let options = sweep::RunOptions {
        out: args.out.clone(),
        threads: args.threads.map(|n| n as usize),
        shard: args.shard.unwrap_or(Shard::ALL),
        resume: args.resume,
        force: args.force,
        part_trials: args.part_trials,
        part_seconds: args.part_seconds,
        stop: StopFlag::default(),
    };
    // SIGINT and SIGTERM (what Slurm and Kubernetes send before they kill a job): stop claiming
    // trials, finish and write the ones in progress, say how to resume; a second signal ends
    // the process at once (the unfinished part is left for --resume to clear)
    let signalled = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        // in this order: the shutdown looks at the flag before the first signal raises it
        let registered = signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, signalled.clone())
            .and_then(|_| signal_hook::flag::register(signal, signalled.clone()))
            .and_then(|_| signal_hook::flag::register_usize(signal, options.stop.0.clone(), signal as usize));
        if let Err(e) = registered {
            eprintln!("warning: cannot handle signal {signal}: {e}; an interrupted run is resumed with --resume");
        }
    }
    let fancy = !args.quiet && std::io::stderr().is_terminal();
    let mut progress = Bar::new(fancy, Duration::from_secs_f64(args.progress_seconds.max(0.0)));

    let report = run_with(&sweep, &runner(), &options, &mut progress)?;
    print_report(&sweep, &options, &report);
    match report.stopped {
        Some(signal) => {
            eprintln!(
                "mog run: stopped by {}: kept {} finished trials of this shard's {}; to run the rest: {}",
                signal_name(signal),
                report.already_done + report.ran,
                report.shard_trials,
                resume_command(&args)
            );
            Ok((128 + signal.min(127)) as u8)
        }
        None => Ok(0),
    }
}

fn signal_name(signal: usize) -> String {
    match signal as i32 {
        SIGINT => "SIGINT".into(),
        SIGTERM => "SIGTERM".into(),
        n => format!("signal {n}"),
    }
}

/// The command that finishes an interrupted run: the same sweep, directory and shard, with
/// --resume.
fn resume_command(args: &RunArgs) -> String {
    let quote = |s: &str| {
        if s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-=+:,".contains(c)) {
            s.to_string()
        } else {
            format!("'{}'", s.replace('\'', "'\\''"))
        }
    };
    let mut words = vec!["mog".to_string(), "run".to_string()];
    match (&args.sweep, &args.preset) {
        (Some(path), _) => words.push(quote(&path.display().to_string())),
        (None, Some(name)) => words.extend(["--preset".to_string(), quote(name)]),
        (None, None) => {}
    }
    words.extend(["--out".to_string(), quote(&args.out.display().to_string())]);
    if let Some(shard) = args.shard {
        words.extend(["--shard".to_string(), shard.to_string()]);
    }
    if let Some(n) = args.threads {
        words.extend(["--threads".to_string(), n.to_string()]);
    }
    words.push("--resume".to_string());
    words.join(" ")
}

fn run_with<R: TrialRunner>(sweep: &Sweep, runner: &R, options: &sweep::RunOptions, progress: &mut Bar) -> Result<RunReport, SweepError> {
    runs::run_sweep(sweep, runner, options, progress)
}

fn print_report(sweep: &Sweep, options: &sweep::RunOptions, r: &RunReport) {
    let dir = options.out.display();
    // skipped cells, one line per reason
    let mut reasons: Vec<(&str, Vec<&str>)> = Vec::new();
    for (cell, reason) in &r.skipped_cells {
        match reasons.iter_mut().find(|(r, _)| r == reason) {
            Some((_, cells)) => cells.push(cell),
            None => reasons.push((reason, vec![cell])),
        }
    }
    for (reason, cells) in reasons {
        let shown = if cells.len() > 3 { format!("{}, ... ({} cells)", cells[..3].join(", "), cells.len()) } else { cells.join(", ") };
        eprintln!("skipped {shown}: {reason}");
    }
    let statuses = r.statuses.text();
    println!(
        "sweep '{}' ({}), shard {}: ran {} trials in {:.2} s ({:.1} trials/s){}; {}",
        sweep.name,
        sweep.hash(),
        options.shard,
        r.ran,
        r.wall.as_secs_f64(),
        r.trials_per_second(),
        if r.already_done > 0 { format!(", {} already done", r.already_done) } else { String::new() },
        if statuses.is_empty() { "nothing to do".to_string() } else { statuses }
    );
    if let Some(kb) = peak_rss_kib() {
        println!("peak resident memory {:.1} MiB", kb as f64 / 1024.0);
    }
    // a recorded sweep writes its observations beside the rounds
    let observations = |partition: &str| if sweep.record.any() { format!(", {dir}/observations{partition}") } else { String::new() };
    match &r.summary {
        Some(path) => println!("wrote {dir}/trials, {dir}/rounds{} and {}; `mog report {dir}` prints the metrics", observations(""), path.display()),
        None => println!(
            "wrote {dir}/trials/shard={k}, {dir}/rounds/shard={k}{}; the summary is written when every shard is done",
            observations(&format!("/shard={}", options.shard.k)),
            k = options.shard.k
        ),
    }
}

/// peak resident set size [KiB] (Linux: VmHWM in /proc/self/status)
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Progress: an indicatif bar on a terminal, plain lines every few seconds otherwise.
struct Bar {
    bar: Option<ProgressBar>,
    every: Duration,
    started: Instant,
    last_line: Instant,
    total: u64,
    done: u64,
    ran: u64,
    statuses: StatusCounts,
    /// the time left by protocol (`sweep::eta`); the overall rate would be far too optimistic
    eta: Option<Eta>,
}

impl Bar {
    fn new(fancy: bool, every: Duration) -> Bar {
        let bar = fancy.then(|| {
            let bar = ProgressBar::new(0);
            let style = ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} trials, {per_sec}, ETA {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style.progress_chars("=> "));
            bar
        });
        Bar { bar, every, started: Instant::now(), last_line: Instant::now(), total: 0, done: 0, ran: 0, statuses: StatusCounts::default(), eta: None }
    }

    fn eta(&self) -> String {
        eta_text(self.eta.as_ref().and_then(Eta::seconds_left))
    }

    fn counts(&self) -> String {
        self.statuses.nonzero().map(|(s, n)| format!("{s} {n}")).collect::<Vec<_>>().join(", ")
    }

    fn line(&self) {
        let elapsed = self.started.elapsed().as_secs_f64();
        let rate = self.ran as f64 / elapsed.max(1e-9);
        let eta = self.eta();
        let percent = if self.total > 0 { 100.0 * self.done as f64 / self.total as f64 } else { 100.0 };
        let counts = self.counts();
        let counts = if counts.is_empty() { String::new() } else { format!("; {counts}") };
        eprintln!("mog run: {}/{} trials ({percent:.0}%), {rate:.1} trials/s, ETA {eta}{counts}", self.done, self.total);
    }
}

impl Progress for Bar {
    fn remaining(&mut self, eta: Eta) {
        self.eta = Some(eta);
    }

    fn start(&mut self, total: u64, done: u64) {
        (self.total, self.done) = (total, done);
        self.started = Instant::now();
        match &self.bar {
            Some(bar) => {
                bar.set_length(total);
                bar.set_position(done);
                bar.reset_eta();
            }
            None => self.line(),
        }
        self.last_line = Instant::now();
    }

    fn trial_done(&mut self, record: &TrialRecord) {
        self.done += 1;
        self.ran += 1;
        self.statuses.add(record.status);
        if let Some(eta) = &mut self.eta {
            eta.trial_done(record);
        }
        match &self.bar {
            Some(bar) => {
                bar.inc(1);
                bar.set_message(format!("{} {}", self.eta(), self.counts()));
            }
            None if self.last_line.elapsed() >= self.every => {
                self.line();
                self.last_line = Instant::now();
            }
            None => {}
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        self.line();
    }
}

fn report(args: ReportArgs) -> Result<u8, SweepError> {
    let text = runs::report::report(&args.dir)?;
    print!("{text}");
    let dir = args.dir.display();
    eprintln!("wrote {dir}/summary.parquet, {dir}/report.md, {dir}/report.html (open it in a browser) and the plots in {dir}/plots/");
    Ok(0)
}

fn list(what: ListWhat) {
    match what {
        ListWhat::Presets => {
            for (name, doc, _) in presets::PRESETS {
                let default = if name == presets::DEFAULT_PRESET { " (default)" } else { "" };
                println!("{name:<10} {doc}{default}");
            }
        }
        ListWhat::Objects => {
            for o in scenarios::objects::Catalogue::builtin().objects() {
                println!("{:<12} {:<10} {:<10} mm, density {} kg/m^3, friction {}", o.name, o.published.family(), o.size_mm, o.density, o.friction);
            }
        }
        ListWhat::Hands => {
            for (name, doc) in names::HAND_DOCS {
                println!("{name:<14} {doc}");
            }
        }
        ListWhat::Strategies => {
            for (name, doc) in names::strategies() {
                println!("{name:<10} {doc}");
            }
        }
        ListWhat::Settings => {
            for s in Setting::ALL {
                println!("{:<16} {}", s.name(), s.doc());
            }
        }
    }
}
