//! The metrics of SPEC section 3 for one cell, from its trials and, for the timed CGPU forms,
//! the hand and object's single-object calibration (`SopCalibration`: `t_SOG`, `t_sopt`). This
//! is the one definition of every metric: `cell_metrics` (on `TrialRecord`s) and the sweep's
//! `summary` table and `mog report` (`crate::report`, on rows of the `trials` table) both feed
//! a `CellAccumulator` and read its `finish`.
//!
//! Which trials count. A trial that was `skipped` (the cell cannot run with this hand) or
//! `diverged` (the simulation failed, not the robot) says nothing about the system and is left
//! out, and counted in `CellMetrics::excluded`. Every other status (ok, round_limit,
//! objects_lost, infeasible) is an outcome of the system and counts, with the `q`, `success`
//! and rounds the protocol recorded. `N` below is the number of trials that count (N_total).
//!
//! Definitions, per cell (protocol, hand, object, scenario, target; in a sweep also the
//! override variant), over its counted trials i:
//!
//! - k_i, the objects the trial has to move, for which an ideal single-object picker needs
//!   exactly k perfect rounds: OPO the target p, APT the target N_target, PTA the objects in
//!   the scene at the start (`n_objects`). `objects_to_move`.
//! - PA = sqrt( sum_i (q_i - k_i)^2 / N ), the RMSE of the count (q: OPO objects held, APT
//!   and PTA objects delivered). Interval: the t interval of the mean squared error, its ends
//!   square-rooted.
//! - OSR = N_success / N, success as the protocol recorded it (OPO and APT: q == k); Wilson.
//! - AR = share of trials whose strategy judged the first round feasible before acting; Wilson.
//! - CGPU_s = mean_i N_OPO,i / k_i, N_OPO,i every OPO round of trial i, failed and returning
//!   rounds included (5 objects in 2 rounds: 2/5).
//! - t_SOG = mean t_opo of the counted trials of the OPO p = 1 cell of the same hand, object
//!   and scenario (and override variant): one single-object grasp. t_sopt = mean t_total
//!   (= t_opo + t_transfer) of the counted trials of the APT N_target = 1 cell of the same hand,
//!   object and scenario (and variant): one single-object pick and transfer. A sweep adds both
//!   calibration cells itself (`calibrate`, default on); without one, the forms that divide by
//!   it are NaN.
//! - CGPU_a = mean_i (1 + lambda_ao,i) CGPU_s,i with lambda_ao,i = (t_OPO,i - t_SOG) / t_SOG and
//!   t_OPO,i = t_opo_i / N_OPO,i the trial's mean round time; that is
//!   CGPU_a = mean_i t_opo_i / (k_i t_SOG).
//! - CGPU (timed) = mean_i t_total_i / (k_i t_sopt): t_APT or t_PTA against k single-object
//!   pick-and-transfers. OPO rounds have no transfer, so an OPO cell compares with the
//!   single-object grasp: t_SOG stands for t_sopt and CGPU = CGPU_a.
//! - CGPU with overhead, (1 + lambda_o,i) CGPU_s,i with lambda_o,i = (t_total_i / N_OPO,i -
//!   t_sopt) / t_sopt, is mean_i t_total_i / (k_i t_sopt) again, the timed CGPU exactly: the
//!   same number, so no field of its own. The cell's `lambda_o` and `lambda_ao` are
//!   CGPU / CGPU_s - 1 and CGPU_a / CGPU_s - 1, which (k being the same for every trial of a
//!   cell) are (mean round time over all the cell's rounds - t_sopt) / t_sopt and likewise
//!   with t_OPO and t_SOG.
//!
//! The CGPU forms get the t interval of their per-trial values with the calibration mean
//! held fixed; the calibration's own interval is in `SopCalibration`, not propagated. Means of
//! quantities that cannot be negative have their interval cut at 0. All means are summed in
//! `Moments` (exact, order-independent: `interval`), so the metrics of a cell are bitwise the
//! same whatever order its trials are read in (sharded or not, any thread count).

pub mod interval;

pub use interval::{mean_t, t_quantile, wilson, Estimate, Moments, Z95};

use crate::trial::{CellKey, Protocol, RoundRecord, TrialRecord, TrialStatus};

/// Whether a trial with this status counts towards its cell's metrics (see the top of this
/// file).
pub fn counts_status(status: TrialStatus) -> bool {
    !matches!(status, TrialStatus::Skipped | TrialStatus::Diverged | TrialStatus::SetupFailed)
}

/// Whether a trial counts towards its cell's metrics.
pub fn counts(record: &TrialRecord) -> bool {
    counts_status(record.status)
}

/// k: the objects a trial has to move (OPO p, APT N_target, PTA the objects in the scene).
pub fn objects_to_move(protocol: Protocol, target: u32, n_objects: u32) -> u32 {
    match protocol {
        Protocol::Opo | Protocol::Apt => target,
        Protocol::Pta => n_objects,
    }
}

/// What the metrics read of one trial: a `TrialRecord`, or a row of the `trials` table.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TrialOutcome {
    pub protocol: Protocol,
    pub target: u32,
    /// objects in the scene at the start
    pub n_objects: u32,
    /// OPO: objects held; APT, PTA: objects delivered
    pub q: u32,
    pub success: bool,
    /// OPO rounds, failed and returning ones included
    pub rounds: u32,
    /// the strategy's feasibility answer for the first round
    pub feasible: bool,
    pub status: TrialStatus,
    /// t_OPO summed over the rounds [s]
    pub t_opo: f64,
    /// t_opo + t_transfer [s]
    pub t_total: f64,
}

impl TrialOutcome {
    pub fn of(r: &TrialRecord) -> TrialOutcome {
        TrialOutcome {
            protocol: r.spec.cell.protocol,
            target: r.spec.cell.target,
            n_objects: r.n_objects,
            q: r.q,
            success: r.success,
            rounds: r.rounds,
            feasible: r.feasible,
            status: r.status,
            t_opo: r.t_opo,
            t_total: r.t_total,
        }
    }

    /// k of this trial
    pub fn k(&self) -> u32 {
        objects_to_move(self.protocol, self.target, self.n_objects)
    }
}

/// The single-object calibration of a hand, object and scenario: mean times of its SOP cells.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SopCalibration {
    /// t_SOG: mean t_opo of the OPO p = 1 trials, one single-object grasp [s]
    pub t_sog: Estimate,
    /// t_sopt: mean t_total of the APT N_target = 1 trials, one single-object pick and
    /// transfer [s]
    pub t_sopt: Estimate,
}

impl SopCalibration {
    /// From exactly known times (for tests and for users who measured their own).
    pub fn exact(t_sog: f64, t_sopt: f64) -> SopCalibration {
        SopCalibration { t_sog: Estimate::exact(t_sog, 0), t_sopt: Estimate::exact(t_sopt, 0) }
    }

    /// From the accumulated calibration cells: `opo_1` the OPO p = 1 cell, `apt_1` the APT 1
    /// cell (either may be missing: its time is then undefined).
    pub fn from_cells(opo_1: Option<&CellAccumulator>, apt_1: Option<&CellAccumulator>) -> SopCalibration {
        SopCalibration {
            t_sog: opo_1.map_or(Estimate::undefined(0), |a| a.t_opo.estimate()),
            t_sopt: apt_1.map_or(Estimate::undefined(0), |a| a.t_total.estimate()),
        }
    }

    /// From the calibration trials of one hand, object and scenario: the OPO p = 1 records
    /// give t_SOG, the APT 1 records t_sopt; records of other cells are ignored, and only
    /// trials that count are used.
    pub fn from_records(records: &[TrialRecord]) -> SopCalibration {
        let (mut opo_1, mut apt_1) = (CellAccumulator::default(), CellAccumulator::default());
        for r in records.iter().filter(|r| r.spec.cell.target == 1) {
            match r.spec.cell.protocol {
                Protocol::Opo => opo_1.push(&TrialOutcome::of(r)),
                Protocol::Apt => apt_1.push(&TrialOutcome::of(r)),
                Protocol::Pta => {}
            }
        }
        SopCalibration::from_cells(Some(&opo_1), Some(&apt_1))
    }
}

/// Every metric of one cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellMetrics {
    pub cell: CellKey,
    /// trials that count (N_total)
    pub n_total: usize,
    /// trials left out: skipped or diverged
    pub excluded: usize,
    pub pa: Estimate,
    pub osr: Estimate,
    pub ar: Estimate,
    pub cgpu_s: Estimate,
    /// the timed form (equal to the form with overhead); needs t_sopt (OPO: t_SOG)
    pub cgpu: Estimate,
    /// adjusted; needs t_SOG
    pub cgpu_a: Estimate,
    /// lambda_o = CGPU / CGPU_s - 1 and lambda_ao = CGPU_a / CGPU_s - 1 (no interval)
    pub lambda_o: f64,
    pub lambda_ao: f64,
    /// the calibration times divided by [s] (NaN when missing)
    pub t_sog: f64,
    pub t_sopt: f64,
    /// mean objects held (OPO) or delivered (APT, PTA) per trial
    pub q: Estimate,
    /// mean OPO rounds per trial
    pub rounds: Estimate,
    /// mean t_opo per trial [s]
    pub t_opo: Estimate,
    /// mean t_total per trial [s]
    pub t_total: Estimate,
}

/// The running sums of one cell's trials: push every trial (any order: the sums are exact),
/// then `finish`. A few hundred bytes, whatever the number of trials.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CellAccumulator {
    n_total: u64,
    excluded: u64,
    successes: u64,
    feasible: u64,
    /// (q - k)^2
    sq_error: Moments,
    /// rounds / k, t_opo / k, t_total / k
    rounds_per_k: Moments,
    t_opo_per_k: Moments,
    t_total_per_k: Moments,
    q: Moments,
    rounds: Moments,
    t_opo: Moments,
    t_total: Moments,
}

impl CellAccumulator {
    /// Adds one trial; a trial that does not count is only counted as excluded.
    pub fn push(&mut self, t: &TrialOutcome) {
        if !counts_status(t.status) {
            self.excluded += 1;
            return;
        }
        self.n_total += 1;
        self.successes += t.success as u64;
        self.feasible += t.feasible as u64;
        let k = t.k() as f64;
        self.sq_error.push((t.q as f64 - k).powi(2));
        // k = 0 makes these infinite, and the CGPU forms of the cell undefined
        self.rounds_per_k.push(t.rounds as f64 / k);
        self.t_opo_per_k.push(t.t_opo / k);
        self.t_total_per_k.push(t.t_total / k);
        self.q.push(t.q as f64);
        self.rounds.push(t.rounds as f64);
        self.t_opo.push(t.t_opo);
        self.t_total.push(t.t_total);
    }

    /// trials that count so far
    pub fn n_total(&self) -> u64 {
        self.n_total
    }

    /// The metrics of the accumulated trials as cell `cell`, with the hand and object's
    /// calibration (without it the timed forms are undefined).
    pub fn finish(&self, cell: CellKey, calibration: Option<&SopCalibration>) -> CellMetrics {
        let n = self.n_total as usize;
        let t_sog = calibration.map_or(f64::NAN, |c| c.t_sog.value);
        let t_sopt = calibration.map_or(f64::NAN, |c| c.t_sopt.value);
        // the time a cell's rounds are compared with: OPO rounds do not transfer
        let t_cal = if cell.protocol == Protocol::Opo { t_sog } else { t_sopt };
        let divided = |m: &Moments, by: f64| if by > 0.0 { m.scaled(1.0 / by).non_negative() } else { Estimate::undefined(n) };
        let cgpu_s = self.rounds_per_k.estimate().non_negative();
        let cgpu = divided(&self.t_total_per_k, t_cal);
        let cgpu_a = divided(&self.t_opo_per_k, t_sog);
        CellMetrics {
            n_total: n,
            excluded: self.excluded as usize,
            pa: self.sq_error.estimate().non_negative().sqrt(),
            osr: wilson(self.successes as usize, n, Z95),
            ar: wilson(self.feasible as usize, n, Z95),
            lambda_o: cgpu.value / cgpu_s.value - 1.0,
            lambda_ao: cgpu_a.value / cgpu_s.value - 1.0,
            cgpu_s,
            cgpu,
            cgpu_a,
            t_sog,
            t_sopt,
            q: self.q.estimate().non_negative(),
            rounds: self.rounds.estimate().non_negative(),
            t_opo: self.t_opo.estimate().non_negative(),
            t_total: self.t_total.estimate().non_negative(),
            cell,
        }
    }
}

/// Every metric of one cell. `records` are the cell's trials (all of one `CellKey`; the
/// first one's key names the result); `calibration` the hand and object's SOP times, without
/// which the timed CGPU forms are undefined.
pub fn cell_metrics(records: &[TrialRecord], calibration: Option<&SopCalibration>) -> CellMetrics {
    let cell = records.first().map(|r| r.spec.cell.clone()).unwrap_or_else(|| CellKey {
        protocol: Protocol::Opo,
        hand: String::new(),
        object: String::new(),
        scenario: crate::trial::Scenario::Pile,
        target: 0,
    });
    debug_assert!(records.iter().all(|r| r.spec.cell == cell), "cell_metrics: records of more than one cell");
    let mut acc = CellAccumulator::default();
    records.iter().for_each(|r| acc.push(&TrialOutcome::of(r)));
    acc.finish(cell, calibration)
}

/// PA of rounds against each round's own p: how well single rounds hit what they aimed at.
pub fn round_pa(rounds: &[&RoundRecord]) -> f64 {
    if rounds.is_empty() {
        return f64::NAN;
    }
    (rounds.iter().map(|r| (r.q as f64 - r.p as f64).powi(2)).sum::<f64>() / rounds.len() as f64).sqrt()
}
