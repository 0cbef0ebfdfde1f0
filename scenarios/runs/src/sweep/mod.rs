//! Sweeps: the cross product of hands, objects, scenarios, protocols and settings, run in
//! parallel into a Parquet dataset, sharded over machines and resumable after a crash.
//!
//! ```toml
//! name = "quick"
//! seed = 7
//! trials = 20                       # per cell
//! hands = ["robotiq_2f85", "barrett_bh8", "softhand2"]
//! objects = ["cube_m_s", "sphere_m_s"]
//! scenarios = ["pile", "surface"]
//! [[protocol]]
//! kind = "opo"
//! targets = [1, 2, 3, 4]
//! [[protocol]]
//! kind = "pta"                      # no targets: it empties the bin
//! [overrides]                       # optional: a value or a list to sweep
//! friction = [0.3, 0.5, 0.8]
//! ```
//!
//! - `file`: `Sweep::from_toml`, the checked sweep, and its `cells()`.
//! - `settings`: the documented `[overrides]` settings.
//! - `presets`: the sweeps embedded in the binary (`quick`, `paper`).
//! - `names`: the hands, objects and strategies there are (until the catalogue and hands
//!   modules provide them) and the nearest-name suggestion.
//! - `plan`: trial ids, seeds and shards.
//! - `runner`: `TrialRunner`, the seam where the protocol runners plug in.
//! - `dataset`: the results directory, its manifest and the resume rules.
//! - `run`: `run_trials`, the parallel loop and the writer (`crate::run_sweep` adds the
//!   summary when a run completes the sweep).
//! - `record_meta`: the `observations` table's metadata (hands' joint and tactile names,
//!   cameras) for a sweep that records.
//! - `eta`: the time a running sweep has left, per protocol (OPO trials are fast, APT and
//!   PTA slow).
//! - `seed`: stable hashing.
//!
//! The flow: read (`Sweep`) -> check (`TrialRunner::validate`) -> number (`Plan`) -> check the
//! directory (`dataset::check_dir`) -> run and write (`run_trials`) -> summarise
//! (`crate::summary`, which `crate::run_sweep` calls when a run completes the sweep; the
//! report renders it). Bad input is found in the first four, before anything is written.

pub mod dataset;
pub mod eta;
mod file;
pub mod names;
mod plan;
pub mod presets;
mod record_meta;
mod run;
mod runner;
pub mod seed;
pub mod settings;

/// the error of every sweep step: `crate::error::CommandError` (one line, exit code from its kind)
pub use crate::error::{CommandError as SweepError, ErrorKind as SweepErrorKind};
pub use eta::{eta_text, Eta};
pub use file::{key_text, Cell, Override, ProtocolTargets, Sweep, MAX_TRIALS_PER_CELL};
pub use plan::{Plan, Shard, TRIAL_ID_STRIDE};
pub use run::{
    file_metadata, git_revision, run_trials, skipped_record, NoProgress, Progress, RunOptions, RunReport, StopFlag, PART_SECONDS, PART_TRIALS, WINDOW,
};
pub use runner::{check_sweep, default_n_objects, SkippedCell, TrialRunner};
pub use settings::Setting;
