//! Running the benchmark: sweep files read and checked, the sweep runner (threads, shards,
//! resume), the `trials`, `rounds` and `summary` tables, reports, and scene files. One trial
//! is the `scenarios` crate's (`scenarios::protocols::TrialContext`).

pub mod error;
pub mod output;
mod protocol_runner;
pub mod report;
mod run;
pub mod scene_file;
pub mod summary;
pub mod sweep;

pub use protocol_runner::ProtocolRunner;
pub use run::run_sweep;
