//! Running a sweep: the shard's trials over a rayon pool, written as they come.
//!
//! Scheduling. The shard's trials are positions `j = 0, 1, ...` (sweep index `k + j N`). Each
//! pool thread makes one `Worker` and loops: claim the next position from a shared counter, run
//! the trial, send the record to the writer. Claiming one trial at a time balances trials of
//! very different lengths (an OPO round against a PTA trial) without chunks; nothing about a
//! record depends on which thread ran it or when, so the results are the same for any thread
//! count.
//!
//! Writing. The writer (the calling thread) puts records back in position order and writes
//! them to the current part as soon as the next one in order has arrived, so every part holds
//! consecutive trials in trial id order. Workers stay at most `WINDOW` positions ahead of the
//! writer (`RECORDING_WINDOW_PER_THREAD` per thread in a sweep that records, whose records
//! carry images), so memory is bounded by the window, not by the sweep. A part is finished
//! (renamed into place) every `part_trials` trials or `part_seconds` of wall time, whichever
//! comes first, which bounds the work a crash can lose. Inside a part, rows go out in row
//! groups of `GROUP_ROWS` (`observations`: `OBSERVATION_GROUP_ROWS`, encoded
//! `OBSERVATION_BATCH_ROWS` at a time), so the writers hold at most that many rows.
//!
//! Skipped cells never reach the runner: their trials are recorded `skipped` at once.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use super::dataset::{self, part_name, shard_dir, Manifest, ShardStart};
use super::eta::Eta;
use super::file::Sweep;
use super::plan::{Plan, Shard};
use super::runner::TrialRunner;
use super::SweepError;
use crate::output::{ObservationRow, RoundRow, TableWriter, TrialRow};
use scenarios::recording::RoundObservation;
use scenarios::trial::{StatusCounts, TrialRecord, TrialSpec, TrialStatus};

/// how far (in trials) workers may run ahead of the oldest trial not yet written
pub const WINDOW: u64 = 1024;
/// the same for a sweep that records, per worker thread (at least 16 in all): its records
/// carry an image per round, and an APT or PTA trial has tens of rounds
pub const RECORDING_WINDOW_PER_THREAD: u64 = 4;
/// a part is finished after this many trials ...
pub const PART_TRIALS: u64 = 65_536;
/// ... or this much wall time, whichever comes first
pub const PART_SECONDS: f64 = 60.0;
/// rows per row group of the parts: what the writers hold in memory (a few MiB)
pub const GROUP_ROWS: usize = 8_192;
/// rows per row group of the `observations` parts (a row holds a depth image, 38 KB at the
/// default resolution): 600 KB a group
pub const OBSERVATION_GROUP_ROWS: usize = 16;
/// ... handed to the Parquet encoder this many at a time: its scratch is many times the rows
/// it holds (peak memory of `benches/sweeps/mem_1k_record.toml` with images only, one thread:
/// 61 MiB in groups of 64 rows encoded at once, 35 MiB in groups of 64 built 4 rows at a time,
/// 25 MiB in groups of 16 built 4 at a time, against 18 MiB without images)
pub const OBSERVATION_BATCH_ROWS: usize = 4;

/// How and where to run a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    pub out: PathBuf,
    /// worker threads; `None`: every core
    pub threads: Option<usize>,
    pub shard: Shard,
    /// finish this shard's unfinished sweep in `out`
    pub resume: bool,
    /// replace what is in `out` (another sweep, this shard's earlier results, other files)
    pub force: bool,
    pub part_trials: u64,
    pub part_seconds: f64,
    /// raised from outside (the command line's SIGINT and SIGTERM handler): claim no more
    /// trials, finish the ones in progress, write them and return (`RunReport::stopped`)
    pub stop: StopFlag,
}

impl RunOptions {
    pub fn new(out: impl Into<PathBuf>) -> Self {
        RunOptions {
            out: out.into(),
            threads: None,
            shard: Shard::ALL,
            resume: false,
            force: false,
            part_trials: PART_TRIALS,
            part_seconds: PART_SECONDS,
            stop: StopFlag::default(),
        }
    }
}

/// A request to stop a run early, shared with whoever may raise it: holds the number of the
/// signal that asked (any non-zero value stops).
#[derive(Clone, Debug, Default)]
pub struct StopFlag(pub Arc<AtomicUsize>);

impl StopFlag {
    /// what raised it (a signal number), `None` while it is down
    pub fn raised(&self) -> Option<usize> {
        match self.0.load(Ordering::SeqCst) {
            0 => None,
            n => Some(n),
        }
    }
}

impl PartialEq for StopFlag {
    fn eq(&self, other: &StopFlag) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Told about a run as it goes (the command line draws a progress bar with it).
pub trait Progress {
    /// `total` trials in this shard, `done` of them finished by an earlier run
    fn start(&mut self, total: u64, done: u64) {
        let _ = (total, done);
    }
    /// Before `start`: an estimate of the time left, to be told every finished trial
    /// (`Eta::trial_done`); better than the overall rate when trials differ in length.
    fn remaining(&mut self, eta: Eta) {
        let _ = eta;
    }
    /// one more trial finished (called in completion order, not trial id order)
    fn trial_done(&mut self, record: &TrialRecord) {
        let _ = record;
    }
    fn finish(&mut self) {}
}

/// A `Progress` that shows nothing.
pub struct NoProgress;
impl Progress for NoProgress {}

/// How a run went.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// trials in the whole sweep
    pub sweep_trials: u64,
    /// trials in this shard
    pub shard_trials: u64,
    /// of those, finished by an earlier run (`--resume`)
    pub already_done: u64,
    /// trials run and written now (a stopped run drops what it finished after the first
    /// unfinished trial)
    pub ran: u64,
    /// trials of this run per status
    pub statuses: StatusCounts,
    /// parts written by this run
    pub parts: u32,
    pub wall: Duration,
    /// every shard of the sweep is finished
    pub complete: bool,
    /// the summary table, when `crate::run_sweep` wrote it
    pub summary: Option<PathBuf>,
    /// cells skipped, with their reasons (`protocol/hand/object/scenario/target`, reason)
    pub skipped_cells: Vec<(String, String)>,
    /// the run was stopped early (`RunOptions::stop`, with what raised it): the trials before
    /// the first unfinished one are written, `--resume` runs the rest
    pub stopped: Option<usize>,
}

impl RunReport {
    /// trials run per wall second (skipped trials included)
    pub fn trials_per_second(&self) -> f64 {
        self.ran as f64 / self.wall.as_secs_f64().max(1e-9)
    }
}

/// The key-value metadata every file of the sweep carries.
pub fn file_metadata(sweep: &Sweep, shard: Shard, runner: &str) -> Vec<(String, String)> {
    vec![
        ("mogbench.version".into(), env!("CARGO_PKG_VERSION").into()),
        ("mogbench.git_revision".into(), git_revision().into()),
        ("mogbench.sweep_name".into(), sweep.name.clone()),
        ("mogbench.sweep_hash".into(), sweep.hash()),
        ("mogbench.sweep".into(), sweep.text.clone()),
        ("mogbench.seed".into(), sweep.seed.to_string()),
        ("mogbench.shard".into(), shard.to_string()),
        ("mogbench.runner".into(), runner.into()),
        ("mogbench.trial_id_stride".into(), super::plan::TRIAL_ID_STRIDE.to_string()),
    ]
}

/// The git revision the binary was built from, or `unknown`.
pub fn git_revision() -> &'static str {
    match env!("MOGBENCH_GIT_REV") {
        "" => "unknown",
        rev => rev,
    }
}

/// Runs the trials of shard `options.shard` of `sweep` with `runner` into `options.out`. Every
/// check (the runner's `validate`, the output directory) happens before anything is written.
/// `RunReport::complete` says whether every shard has now finished; `crate::run_sweep` then
/// writes the summary.
pub fn run_trials<R: TrialRunner>(sweep: &Sweep, runner: &R, options: &RunOptions, progress: &mut dyn Progress) -> Result<RunReport, SweepError> {
    let started = Instant::now();

    // check everything first: nothing is written on bad input
    let skipped = runner.validate(sweep)?;
    let plan = Plan::new(sweep, &skipped);
    let threads = options.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 {
        return Err(SweepError::input("--threads must be at least 1"));
    }
    let start = dataset::check_dir(&options.out, sweep, &plan, options.shard, options.resume, options.force)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| SweepError::output(format!("cannot start {threads} threads: {e}")))?;

    // the dataset
    let manifest = Manifest {
        mogbench_version: env!("CARGO_PKG_VERSION").into(),
        sweep_name: sweep.name.clone(),
        sweep_hash: sweep.hash(),
        shards: options.shard.n,
        trials: plan.total(),
        runner: runner.name().into(),
        synthetic: runner.synthetic(),
        skipped: dataset::skipped_entries(&plan),
    };
    let records = sweep.record.any();
    dataset::create_dataset(&options.out, &manifest, &sweep.text, options.shard, records)?;
    let metadata = file_metadata(sweep, options.shard, runner.name());
    let observations = records.then(|| [metadata.clone(), super::record_meta::observations_metadata(sweep)].concat());

    // run and write
    let shard_trials = plan.shard_total(options.shard);
    let to_run = (0..shard_trials).map(|j| options.shard.k as u64 + j * options.shard.n as u64).filter(|&i| !start.is_done(i));
    progress.remaining(Eta::new(&plan, to_run, threads));
    progress.start(shard_trials, start.done_count);
    let mut parts = Parts::new(&options.out, options.shard, start.next_part, metadata.clone(), observations, options);
    let outcome = run_shard(&plan, runner, options.shard, &start, shard_trials, threads, &pool, &mut parts, progress, &options.stop);
    progress.finish();
    let (ran, statuses) = outcome?;
    let stopped = options.stop.raised();
    let parts_written = parts.finish()?;

    // every shard in: the caller writes the summary (`crate::run_sweep`)
    let complete = stopped.is_none() && dataset::finished_trials(&options.out)? == plan.total();
    let summary = None;
    Ok(RunReport {
        sweep_trials: plan.total(),
        shard_trials,
        already_done: start.done_count,
        ran,
        statuses,
        parts: parts_written,
        wall: started.elapsed(),
        complete,
        summary,
        skipped_cells: manifest.skipped.iter().map(|s| (s.cell.clone(), s.reason.clone())).collect(),
        stopped,
    })
}

enum Message {
    /// position j done: its record, or nothing when an earlier run had done it
    Done(u64, Option<Box<TrialRecord>>),
    /// a trial or a worker panicked
    Failed(String),
}

/// The claim counter and the writer's position, shared by the workers and the writer.
struct Shared {
    next: AtomicU64,
    abort: AtomicBool,
    /// first position not yet written
    written: Mutex<u64>,
    moved: Condvar,
}

#[allow(clippy::too_many_arguments)]
fn run_shard<R: TrialRunner>(
    plan: &Plan,
    runner: &R,
    shard: Shard,
    start: &ShardStart,
    total: u64,
    threads: usize,
    pool: &rayon::ThreadPool,
    parts: &mut Parts,
    progress: &mut dyn Progress,
    stop: &StopFlag,
) -> Result<(u64, StatusCounts), SweepError> {
    let shared = Shared { next: AtomicU64::new(0), abort: AtomicBool::new(false), written: Mutex::new(0), moved: Condvar::new() };
    let (tx, rx) = mpsc::channel::<Message>();
    let window = if plan.record.any() { (RECORDING_WINDOW_PER_THREAD * threads as u64).max(16) } else { WINDOW };
    let index_of = |j: u64| shard.k as u64 + j * shard.n as u64;

    pool.in_place_scope(|scope| {
        // the workers: one Worker each, one trial at a time
        for _ in 0..threads {
            let tx = tx.clone();
            let shared = &shared;
            scope.spawn(move |_| {
                let mut worker = match catch_unwind(AssertUnwindSafe(|| runner.worker())) {
                    Ok(w) => w,
                    Err(panic) => {
                        let _ = tx.send(Message::Failed(format!("the trial runner's worker() panicked: {}", panic_text(&panic))));
                        return;
                    }
                };
                let halt = || shared.abort.load(Ordering::Relaxed) || stop.raised().is_some();
                loop {
                    let j = shared.next.fetch_add(1, Ordering::Relaxed);
                    if j >= total || halt() {
                        return;
                    }
                    // stay within the window of the writer; a stop may leave a gap the writer
                    // never passes, so look at the flags now and then
                    {
                        let mut written = shared.written.lock().unwrap();
                        while j >= *written + window && !halt() {
                            written = shared.moved.wait_timeout(written, Duration::from_millis(100)).unwrap().0;
                        }
                    }
                    if halt() {
                        return;
                    }
                    let index = index_of(j);
                    if start.is_done(index) {
                        let _ = tx.send(Message::Done(j, None));
                        continue;
                    }
                    let spec = plan.spec(index);
                    let record = match plan.skip_reason(index) {
                        Some(_) => Ok(skipped_record(spec)),
                        None => catch_unwind(AssertUnwindSafe(|| runner.run(&spec, &mut worker))).map_err(|p| (spec.trial_id, panic_text(&p))),
                    };
                    match record {
                        Ok(record) => {
                            let _ = tx.send(Message::Done(j, Some(Box::new(record))));
                        }
                        Err((id, text)) => {
                            let _ = tx.send(Message::Failed(format!("trial {id} panicked in the trial runner: {text}")));
                            return;
                        }
                    }
                }
            });
        }
        drop(tx);

        // the writer: records back in order, written as soon as they are next
        let result = write_in_order(plan, index_of, total, &rx, &shared, parts, progress, stop);
        if result.is_err() {
            shared.abort.store(true, Ordering::Relaxed);
            let _guard = shared.written.lock().unwrap();
            shared.moved.notify_all();
        }
        result
    })
}

#[allow(clippy::too_many_arguments)]
fn write_in_order(
    plan: &Plan,
    index_of: impl Fn(u64) -> u64,
    total: u64,
    rx: &mpsc::Receiver<Message>,
    shared: &Shared,
    parts: &mut Parts,
    progress: &mut dyn Progress,
    stop: &StopFlag,
) -> Result<(u64, StatusCounts), SweepError> {
    let mut pending: BTreeMap<u64, Option<Box<TrialRecord>>> = BTreeMap::new();
    let (mut next, mut ran, mut statuses) = (0u64, 0u64, StatusCounts::default());
    while next < total {
        let message = match rx.recv() {
            Ok(message) => message,
            // asked to stop: every worker has finished its trial and left; what came in order
            // is written, the rest (after a gap) is for --resume
            Err(_) if stop.raised().is_some() => break,
            Err(_) => return Err(SweepError::output("the trial workers stopped before the shard was done")),
        };
        match message {
            Message::Failed(text) => return Err(SweepError::output(format!("{text}; the finished parts are kept, rerun with --resume once fixed"))),
            Message::Done(j, record) => {
                if let Some(r) = &record {
                    debug_assert_eq!(r.spec.trial_id, plan.trial_id(index_of(j)));
                    progress.trial_done(r);
                }
                pending.insert(j, record);
            }
        }
        let before = next;
        while let Some(record) = pending.remove(&next) {
            if let Some(record) = record {
                ran += 1;
                statuses.add(record.status);
                let variant = plan.cell_of(record.spec.trial_id).map_or(0, |c| c.variant);
                parts.push(&record, variant)?;
            }
            next += 1;
        }
        if next != before {
            *shared.written.lock().unwrap() = next;
            shared.moved.notify_all();
        }
    }
    Ok((ran, statuses))
}

/// The record of a trial whose cell is skipped: zeros, `feasible` false, status `skipped`.
pub fn skipped_record(spec: TrialSpec) -> TrialRecord {
    let (counting, observation) = (spec.params.counting(), spec.params.observation());
    TrialRecord::empty(spec, counting, observation, TrialStatus::Skipped)
}

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| panic.downcast_ref::<String>().cloned()).unwrap_or_else(|| "(no message)".into())
}

/// The parts open together: one per table, same part number.
struct OpenParts {
    trials: TableWriter<TrialRow>,
    rounds: TableWriter<RoundRow>,
    observations: Option<TableWriter<ObservationRow>>,
    opened: Instant,
}

/// The trials, rounds (and observations) parts being written, and when to finish them.
struct Parts {
    trials_dir: PathBuf,
    rounds_dir: PathBuf,
    observations_dir: PathBuf,
    metadata: Vec<(String, String)>,
    /// the observations parts' metadata; `None` when the sweep does not record
    observations_metadata: Option<Vec<(String, String)>>,
    seq: u32,
    open: Option<OpenParts>,
    part_trials: u64,
    part_seconds: f64,
    written: u32,
}

impl Parts {
    fn new(
        dir: &Path,
        shard: Shard,
        seq: u32,
        metadata: Vec<(String, String)>,
        observations_metadata: Option<Vec<(String, String)>>,
        options: &RunOptions,
    ) -> Parts {
        Parts {
            trials_dir: shard_dir(dir, "trials", shard.k),
            rounds_dir: shard_dir(dir, "rounds", shard.k),
            observations_dir: shard_dir(dir, dataset::OBSERVATIONS, shard.k),
            metadata,
            observations_metadata,
            seq,
            open: None,
            part_trials: options.part_trials.max(1),
            part_seconds: options.part_seconds,
            written: 0,
        }
    }

    fn push(&mut self, r: &TrialRecord, variant: u32) -> Result<(), SweepError> {
        if self.open.is_none() {
            let name = part_name(self.seq);
            let observations = match &self.observations_metadata {
                Some(metadata) => {
                    Some(TableWriter::create_file_batched(&self.observations_dir.join(&name), metadata, OBSERVATION_GROUP_ROWS, OBSERVATION_BATCH_ROWS)?)
                }
                None => None,
            };
            self.open = Some(OpenParts {
                trials: TableWriter::create_file_grouped(&self.trials_dir.join(&name), &self.metadata, GROUP_ROWS)?,
                rounds: TableWriter::create_file_grouped(&self.rounds_dir.join(&name), &self.metadata, GROUP_ROWS)?,
                observations,
                opened: Instant::now(),
            });
        }
        let open = self.open.as_mut().expect("opened above");
        open.trials.push(&TrialRow::from_source(r, variant))?;
        for round in &r.round_records {
            open.rounds.push(&RoundRow::from_source(r.spec.trial_id, round))?;
            if let Some(table) = open.observations.as_mut() {
                // every round of a recorded sweep has its row: an empty one if the runner kept
                // nothing (a test double)
                let empty = RoundObservation::default();
                table.push(&ObservationRow::from_source(r.spec.trial_id, round, round.observation.as_deref().unwrap_or(&empty)))?;
            }
        }
        if open.trials.rows() >= self.part_trials || open.opened.elapsed().as_secs_f64() >= self.part_seconds {
            self.close()?;
        }
        Ok(())
    }

    /// Finishes the open part: observations and rounds first, then trials (the trials rename
    /// commits it).
    fn close(&mut self) -> Result<(), SweepError> {
        if let Some(OpenParts { trials, rounds, observations, .. }) = self.open.take() {
            if let Some(observations) = observations {
                observations.finish()?;
            }
            rounds.finish()?;
            trials.finish()?;
            self.seq += 1;
            self.written += 1;
        }
        Ok(())
    }

    fn finish(mut self) -> Result<u32, SweepError> {
        self.close()?;
        Ok(self.written)
    }
}
