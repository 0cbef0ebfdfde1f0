//! The summary of a results directory: the `summary` table (one row per cell, the metrics of
//! SPEC section 3 with intervals), which `report` renders for people.
//!
//! The summary streams the `trials` dataset (every shard, every part) once, keeping one small
//! accumulator per cell, so it runs in flat memory for any sweep. The metrics and their
//! intervals are `scenarios::metrics`'s (its module documentation has the definitions): each cell
//! feeds a `metrics::CellAccumulator`, whose sums are exact and order-independent, so a sharded
//! dataset summarises bitwise like the unsharded one. The calibration of a cell
//! (`metrics::SopCalibration`: t_SOG, t_sopt) comes from its OPO p = 1 and APT 1 siblings (same
//! hand, object, scenario and override variant), the calibration cells `Sweep::cells` adds.
//! What this module adds: the mean phase times, the returned and lost counts, the status
//! counts and the skip reasons.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ProjectionMask;

use crate::output::{ColumnType, SummaryRow, TableWriter};
use crate::sweep::dataset::{self, Manifest};
use crate::sweep::{file_metadata, Cell, Plan, Shard, Sweep, SweepError, TRIAL_ID_STRIDE};
use scenarios::metrics::{counts_status, CellAccumulator, CellMetrics, Moments, SopCalibration, TrialOutcome};
use scenarios::trial::{Protocol, RoundFailure, StatusCounts, TrialStatus};

/// Per-cell accumulator over the trials of the cell.
#[derive(Clone, Debug, Default)]
struct CellAcc {
    n_trials: u32,
    metrics: CellAccumulator,
    /// t_approach, t_grasp, t_lift, t_transfer of the trials that count
    phases: [Moments; 4],
    returned: u64,
    lost: u64,
    statuses: StatusCounts,
    /// rounds per failure mode, in `RoundFailure::ALL` order
    failures: [u64; RoundFailure::COUNT],
    /// objects the carried rounds held after the hold and did not deliver
    dropped_in_transfer: u64,
}

/// The summary of one cell: its metrics and what the table adds.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSummary {
    pub cell: Cell,
    pub skip_reason: String,
    /// trials in the cell, every status
    pub n_trials: u32,
    pub metrics: CellMetrics,
    /// mean t_approach, t_grasp, t_lift, t_opo, t_transfer, t_total of the trials that count
    pub times: [f64; 6],
    pub returned: u64,
    pub lost: u64,
    pub statuses: StatusCounts,
    /// the cell's rounds per failure mode, in `RoundFailure::ALL` order
    pub failures: [u64; RoundFailure::COUNT],
    /// objects held after an APT or PTA round's hold that did not reach the bin it carried
    /// them to, every round
    pub dropped_in_transfer: u64,
}

/// A results directory, summarised.
#[derive(Clone, Debug)]
pub struct Summary {
    pub sweep: Sweep,
    pub manifest: Manifest,
    /// trials found in the dataset
    pub finished: u64,
    pub cells: Vec<CellSummary>,
    /// rounds written before the rounds table had `delivered` (mogbench before bf606e6): what
    /// they dropped in the transfer is not in `dropped_in_transfer`
    pub rounds_without_delivered: u64,
}

impl Summary {
    pub fn complete(&self) -> bool {
        self.finished == self.manifest.trials
    }
}

/// Reads `dir` (its sweep, manifest and every trials part of every shard) into a summary.
pub fn summarise(dir: &Path) -> Result<Summary, SweepError> {
    let manifest = Manifest::read(dir)?.ok_or_else(|| {
        SweepError::input(format!("'{}' is not a mogbench results directory (no {}); give the --out of a `mog run`", dir.display(), dataset::MANIFEST))
    })?;
    let sweep_path = dir.join(dataset::SWEEP_FILE);
    let text = std::fs::read_to_string(&sweep_path).map_err(|e| SweepError::input(format!("cannot read '{}': {e}", sweep_path.display())))?;
    let sweep = Sweep::from_toml(&sweep_path.display().to_string(), &text)?;
    let plan = Plan::new(&sweep, &[]);
    let mut accs = vec![CellAcc::default(); plan.cells.len()];
    let mut finished = 0u64;
    for part in dataset::all_trial_parts(dir)? {
        finished += accumulate(&part, &plan, &mut accs)?;
    }
    let mut rounds_without_delivered = 0;
    for part in dataset::all_parts(dir, "rounds")? {
        rounds_without_delivered += count_rounds(&part, &plan, &mut accs)?;
    }
    let skipped: BTreeMap<&str, &str> = manifest.skipped.iter().map(|s| (s.cell.as_str(), s.reason.as_str())).collect();

    // the calibration cells of a cell: same hand, object, scenario and variant, target 1
    let sibling = |c: &Cell, protocol: Protocol| -> Option<&CellAccumulator> {
        plan.cells
            .iter()
            .zip(&accs)
            .find(|(o, _)| {
                o.key.protocol == protocol
                    && o.key.target == 1
                    && o.key.hand == c.key.hand
                    && o.key.object == c.key.object
                    && o.key.scenario == c.key.scenario
                    && o.variant == c.variant
            })
            .map(|(_, a)| &a.metrics)
    };
    let cells = plan
        .cells
        .iter()
        .zip(&accs)
        .map(|(cell, a)| {
            let calibration = SopCalibration::from_cells(sibling(cell, Protocol::Opo), sibling(cell, Protocol::Apt));
            let metrics = a.metrics.finish(cell.key.clone(), Some(&calibration));
            let [t_approach, t_grasp, t_lift, t_transfer] = a.phases.map(|m| m.mean());
            CellSummary {
                cell: cell.clone(),
                skip_reason: skipped.get(dataset::skipped_key_text(cell).as_str()).map(|s| s.to_string()).unwrap_or_default(),
                n_trials: a.n_trials,
                times: [t_approach, t_grasp, t_lift, metrics.t_opo.value, t_transfer, metrics.t_total.value],
                metrics,
                returned: a.returned,
                lost: a.lost,
                statuses: a.statuses,
                failures: a.failures,
                dropped_in_transfer: a.dropped_in_transfer,
            }
        })
        .collect();
    Ok(Summary { sweep, manifest, finished, cells, rounds_without_delivered })
}

/// The `trials` columns the summary reads, with the types it reads them as: a test holds them
/// to the table's declaration (`TrialRow`), so a renamed or retyped column fails there.
const TRIAL_COLUMNS_READ: [(&str, ColumnType); 16] = [
    ("trial_id", ColumnType::UInt64),
    ("target", ColumnType::UInt32),
    ("n_objects", ColumnType::UInt32),
    ("q", ColumnType::UInt32),
    ("success", ColumnType::Boolean),
    ("rounds", ColumnType::UInt32),
    ("t_approach", ColumnType::Float64),
    ("t_grasp", ColumnType::Float64),
    ("t_lift", ColumnType::Float64),
    ("t_opo", ColumnType::Float64),
    ("t_transfer", ColumnType::Float64),
    ("t_total", ColumnType::Float64),
    ("returned", ColumnType::UInt32),
    ("lost", ColumnType::UInt32),
    ("feasible", ColumnType::Boolean),
    ("status", ColumnType::Utf8),
];

/// The `rounds` columns the summary reads (`RoundRow`).
const ROUND_COLUMNS_READ: [(&str, ColumnType); 4] =
    [("trial_id", ColumnType::UInt64), ("failure", ColumnType::Utf8), ("q", ColumnType::UInt32), ("delivered", ColumnType::UInt32)];

/// Adds one trials part to the accumulators; gives its row count.
fn accumulate(path: &Path, plan: &Plan, accs: &mut [CellAcc]) -> Result<u64, SweepError> {
    let bad = |e: &dyn std::fmt::Display| SweepError::output(format!("cannot read '{}': {e}", path.display()));
    let file = File::open(path).map_err(|e| bad(&e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| bad(&e))?;
    let mask = ProjectionMask::columns(builder.parquet_schema(), TRIAL_COLUMNS_READ.map(|(name, _)| name));
    let mut rows = 0u64;
    for batch in builder.with_projection(mask).build().map_err(|e| bad(&e))? {
        let b = batch.map_err(|e| bad(&e))?;
        let ids = col::<UInt64Array>(&b, "trial_id").map_err(|e| bad(&e))?;
        let u32s = |name| col::<UInt32Array>(&b, name).map_err(|e| bad(&e));
        let (target, n_objects, q, rounds, returned, lost) =
            (u32s("target")?, u32s("n_objects")?, u32s("q")?, u32s("rounds")?, u32s("returned")?, u32s("lost")?);
        let f64s = |name| col::<Float64Array>(&b, name).map_err(|e| bad(&e));
        let times = [f64s("t_approach")?, f64s("t_grasp")?, f64s("t_lift")?, f64s("t_opo")?, f64s("t_transfer")?, f64s("t_total")?];
        let (success, feasible) = (col::<BooleanArray>(&b, "success").map_err(|e| bad(&e))?, col::<BooleanArray>(&b, "feasible").map_err(|e| bad(&e))?);
        let status = col::<StringArray>(&b, "status").map_err(|e| bad(&e))?;
        for i in 0..b.num_rows() {
            let id = ids.value(i);
            let cell = plan
                .cell_of(id)
                .filter(|_| plan.index_of(id).is_some())
                .ok_or_else(|| bad(&format!("trial {id} is not a trial of the sweep in this directory")))?;
            let a = &mut accs[(id / TRIAL_ID_STRIDE) as usize];
            a.n_trials += 1;
            let s = TrialStatus::from_name(status.value(i)).ok_or_else(|| bad(&format!("unknown status '{}'", status.value(i))))?;
            a.statuses.add(s);
            let outcome = TrialOutcome {
                protocol: cell.key.protocol,
                target: target.value(i),
                n_objects: n_objects.value(i),
                q: q.value(i),
                success: success.value(i),
                rounds: rounds.value(i),
                feasible: feasible.value(i),
                status: s,
                t_opo: times[3].value(i),
                t_total: times[5].value(i),
            };
            a.metrics.push(&outcome);
            if !counts_status(outcome.status) {
                continue;
            }
            for (m, t) in a.phases.iter_mut().zip([&times[0], &times[1], &times[2], &times[4]]) {
                m.push(t.value(i));
            }
            a.returned += returned.value(i) as u64;
            a.lost += lost.value(i) as u64;
        }
        rows += b.num_rows() as u64;
    }
    Ok(rows)
}

/// Adds one rounds part's failure modes, and what its carried rounds dropped on the way, to
/// the accumulators; gives the rounds of a part written before `delivered` was (their drops
/// cannot be counted).
fn count_rounds(path: &Path, plan: &Plan, accs: &mut [CellAcc]) -> Result<u64, SweepError> {
    let bad = |e: &dyn std::fmt::Display| SweepError::output(format!("cannot read '{}': {e}", path.display()));
    let file = File::open(path).map_err(|e| bad(&e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| bad(&e))?;
    let mask = ProjectionMask::columns(builder.parquet_schema(), ROUND_COLUMNS_READ.map(|(name, _)| name));
    let mut without_delivered = 0;
    for batch in builder.with_projection(mask).build().map_err(|e| bad(&e))? {
        let b = batch.map_err(|e| bad(&e))?;
        let ids = col::<UInt64Array>(&b, "trial_id").map_err(|e| bad(&e))?;
        let failure = col::<StringArray>(&b, "failure").map_err(|e| bad(&e))?;
        let q = col::<UInt32Array>(&b, "q").map_err(|e| bad(&e))?;
        let delivered = b.column_by_name("delivered").map(|_| col::<UInt32Array>(&b, "delivered").map_err(|e| bad(&e))).transpose()?;
        if delivered.is_none() {
            without_delivered += b.num_rows() as u64;
        }
        for i in 0..b.num_rows() {
            let f = RoundFailure::from_name(failure.value(i)).ok_or_else(|| bad(&format!("unknown failure '{}'", failure.value(i))))?;
            let cell = (ids.value(i) / TRIAL_ID_STRIDE) as usize;
            let (Some(a), Some(c)) = (accs.get_mut(cell), plan.cells.get(cell)) else {
                return Err(bad(&format!("round of trial {} is not of the sweep in this directory", ids.value(i))));
            };
            a.failures[f as usize] += 1;
            if let (Some(delivered), true) = (delivered, c.key.protocol != Protocol::Opo) {
                a.dropped_in_transfer += q.value(i).saturating_sub(delivered.value(i)) as u64;
            }
        }
    }
    Ok(without_delivered)
}

fn col<'b, A: 'static>(batch: &'b RecordBatch, name: &str) -> Result<&'b A, String> {
    batch.column_by_name(name).and_then(|c| c.as_any().downcast_ref::<A>()).ok_or_else(|| format!("column '{name}' is missing or of the wrong type"))
}

/// Summarises `dir` and writes `DIR/summary.parquet`; gives its path.
pub fn write_summary(dir: &Path) -> Result<PathBuf, SweepError> {
    let summary = summarise(dir)?;
    write_summary_table(dir, &summary)
}

/// Writes `DIR/summary.parquet` from a summary.
pub fn write_summary_table(dir: &Path, summary: &Summary) -> Result<PathBuf, SweepError> {
    let mut metadata = file_metadata(&summary.sweep, Shard::ALL, &summary.manifest.runner);
    metadata.retain(|(k, _)| k != "mogbench.shard");
    metadata.push(("mogbench.complete".into(), summary.complete().to_string()));
    metadata.push(("mogbench.trials_finished".into(), format!("{} of {}", summary.finished, summary.manifest.trials)));
    let mut w = TableWriter::<SummaryRow>::create_file(&dir.join(dataset::SUMMARY_FILE), &metadata)?;
    for c in &summary.cells {
        let settings = c.cell.settings_text();
        let k = &c.cell.key;
        let n = |status| c.statuses.get(status) as u32;
        let f = |failure: RoundFailure| c.failures[failure as usize] as u32;
        let m = &c.metrics;
        w.push(&SummaryRow {
            protocol: k.protocol.name(),
            hand: k.hand.clone(),
            object: k.object.clone(),
            scenario: k.scenario.name(),
            target: k.target,
            variant: c.cell.variant,
            settings,
            calibration: c.cell.calibration,
            n_trials: c.n_trials,
            n_used: m.n_total as u32,
            osr: m.osr.value,
            osr_lo: m.osr.lo,
            osr_hi: m.osr.hi,
            pa: m.pa.value,
            pa_lo: m.pa.lo,
            pa_hi: m.pa.hi,
            ar: m.ar.value,
            ar_lo: m.ar.lo,
            ar_hi: m.ar.hi,
            cgpu_s: m.cgpu_s.value,
            cgpu_s_lo: m.cgpu_s.lo,
            cgpu_s_hi: m.cgpu_s.hi,
            cgpu: m.cgpu.value,
            cgpu_lo: m.cgpu.lo,
            cgpu_hi: m.cgpu.hi,
            cgpu_a: m.cgpu_a.value,
            cgpu_a_lo: m.cgpu_a.lo,
            cgpu_a_hi: m.cgpu_a.hi,
            t_sog: m.t_sog,
            t_sopt: m.t_sopt,
            q_mean: m.q.value,
            rounds_mean: m.rounds.value,
            t_approach: c.times[0],
            t_grasp: c.times[1],
            t_lift: c.times[2],
            t_opo: c.times[3],
            t_transfer: c.times[4],
            t_total: c.times[5],
            returned: c.returned,
            lost: c.lost,
            n_ok: n(TrialStatus::Ok),
            n_round_limit: n(TrialStatus::RoundLimit),
            n_diverged: n(TrialStatus::Diverged),
            n_objects_lost: n(TrialStatus::ObjectsLost),
            n_infeasible: n(TrialStatus::Infeasible),
            n_skipped: n(TrialStatus::Skipped),
            n_hand_error: n(TrialStatus::HandError),
            n_setup_failed: n(TrialStatus::SetupFailed),
            failure_none: f(RoundFailure::None),
            failure_approach_blocked: f(RoundFailure::ApproachBlocked),
            failure_closed_on_nothing: f(RoundFailure::ClosedOnNothing),
            failure_squeezed_out: f(RoundFailure::SqueezedOut),
            failure_too_few: f(RoundFailure::TooFew),
            failure_dropped_in_lift: f(RoundFailure::DroppedInLift),
            failure_dropped_in_hold: f(RoundFailure::DroppedInHold),
            failure_extra_objects: f(RoundFailure::ExtraObjects),
            dropped_in_transfer: c.dropped_in_transfer,
            skip_reason: c.skip_reason.clone(),
        })?;
    }
    Ok(w.finish()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{Record, RoundRow, TrialRow};

    #[test]
    fn the_columns_the_summary_reads_are_declared_with_those_types() {
        for (table, read) in [(TrialRow::TABLE, &TRIAL_COLUMNS_READ[..]), (RoundRow::TABLE, &ROUND_COLUMNS_READ[..])] {
            for (name, column_type) in read {
                let declared = table.columns.iter().find(|c| c.name == *name).unwrap_or_else(|| panic!("{}: no column {name}", table.name));
                assert_eq!(declared.column_type, *column_type, "{}.{name}", table.name);
            }
        }
    }
}
