//! Running a sweep end to end: its trials (`sweep::run_trials`), then, when this run completes
//! the sweep (every shard finished), its summary (`summary::write_summary`). The sweep layer
//! does not know the summary; the summary reads the sweep's tables.

use crate::sweep::{run_trials, Progress, RunOptions, RunReport, Sweep, SweepError, TrialRunner};

/// Runs shard `options.shard` of `sweep` with `runner` into `options.out`, and writes
/// `DIR/summary.parquet` when the sweep is then complete.
pub fn run_sweep<R: TrialRunner>(sweep: &Sweep, runner: &R, options: &RunOptions, progress: &mut dyn Progress) -> Result<RunReport, SweepError> {
    let mut report = run_trials(sweep, runner, options, progress)?;
    if report.complete {
        report.summary = Some(crate::summary::write_summary(&options.out)?);
    }
    Ok(report)
}
