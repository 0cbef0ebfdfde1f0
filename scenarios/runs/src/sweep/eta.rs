//! The time left of a running sweep.
//!
//! Trials differ in length by orders of magnitude: an OPO trial is one grasp, an APT or PTA
//! trial picks and transfers every object it has to move, a round or more each. Cells run in
//! sorted order, so in the `quick` preset the OPO trials come first; an ETA from the overall
//! rate (trials left / trials per second so far) is far too optimistic until the slow trials
//! start to finish.
//!
//! So the estimate counts work in units: one per OPO trial, k per APT or PTA trial (k the
//! objects to move: N_target, or the objects in the scene). Per protocol it keeps the wall
//! seconds per unit of the trials this run has finished, and the time left is
//!
//!   sum over protocols (units left x seconds per unit) / worker threads.
//!
//! A protocol none of whose trials has finished yet borrows the largest seconds per unit of
//! those that have (a pick-and-transfer round takes at least as long as a grasp). A trial's
//! wall time is measured while the other workers run, so dividing by the thread count does
//! not count the contention twice. Skipped trials take no time and are left out; so are
//! trials an earlier run finished (`--resume`). Trials in flight count as left in full, so the
//! estimate errs on the long side by at most one trial per thread.

use super::plan::Plan;
use super::runner::default_n_objects;
use scenarios::params::TrialParams;
use scenarios::trial::{CellKey, Protocol, TrialRecord, TrialStatus};

/// The running estimate of the time a shard has left (see the top of this file).
#[derive(Clone, Debug, PartialEq)]
pub struct Eta {
    threads: usize,
    /// per protocol (`Protocol::ALL` order): units of the trials not yet finished
    left_units: [u64; 3],
    /// per protocol: units and wall seconds of the trials finished in this run
    done_units: [u64; 3],
    done_seconds: [f64; 3],
}

/// Units of work of a trial of `cell` with these settings: 1 for OPO, k for APT and PTA.
pub fn work_units(cell: &CellKey, params: &TrialParams) -> u64 {
    match cell.protocol {
        Protocol::Opo => 1,
        Protocol::Apt => cell.target.max(1) as u64,
        Protocol::Pta => {
            params.scene.n_objects.unwrap_or_else(|| default_n_objects(&cell.object, cell.scenario, cell.protocol, cell.target, &params.scene)).max(1) as u64
        }
    }
}

fn slot(protocol: Protocol) -> usize {
    Protocol::ALL.iter().position(|p| *p == protocol).unwrap_or(0)
}

impl Eta {
    /// The estimate for running the trials at sweep `indices` of `plan` on `threads` workers
    /// (skipped cells' trials among them are left out).
    pub fn new(plan: &Plan, indices: impl IntoIterator<Item = u64>, threads: usize) -> Eta {
        let units: Vec<u64> = plan.cells.iter().map(|c| work_units(&c.key, &c.params)).collect();
        let mut left_units = [0u64; 3];
        for index in indices {
            let cell = (index / plan.trials as u64) as usize;
            if plan.skipped[cell].is_none() {
                left_units[slot(plan.cells[cell].key.protocol)] += units[cell];
            }
        }
        Eta { threads: threads.max(1), left_units, done_units: [0; 3], done_seconds: [0.0; 3] }
    }

    /// One more trial finished.
    pub fn trial_done(&mut self, record: &TrialRecord) {
        if record.status == TrialStatus::Skipped {
            return;
        }
        let (p, units) = (slot(record.spec.cell.protocol), work_units(&record.spec.cell, &record.spec.params));
        self.left_units[p] = self.left_units[p].saturating_sub(units);
        self.done_units[p] += units;
        self.done_seconds[p] += record.wall_seconds.max(0.0);
    }

    /// Wall seconds left, or `None` before any trial has finished (nothing to go by).
    pub fn seconds_left(&self) -> Option<f64> {
        let per_unit: [Option<f64>; 3] = std::array::from_fn(|p| (self.done_units[p] > 0).then(|| self.done_seconds[p] / self.done_units[p] as f64));
        let borrowed = per_unit.iter().flatten().copied().reduce(f64::max)?;
        let work: f64 = (0..3).map(|p| self.left_units[p] as f64 * per_unit[p].unwrap_or(borrowed)).sum();
        Some(work / self.threads as f64)
    }
}

/// `42 s`, `25 min`, `3.5 h`; `-` when unknown.
pub fn eta_text(seconds: Option<f64>) -> String {
    match seconds {
        None => "-".into(),
        Some(s) if s < 120.0 => format!("{s:.0} s"),
        Some(s) if s < 7200.0 => format!("{:.0} min", s / 60.0),
        Some(s) => format!("{:.1} h", s / 3600.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::Sweep;

    const SWEEP: &str = "name='t'\nseed=1\ntrials=10\nhands=['robotiq_2f85']\nobjects=['cube_m_s']\nscenarios=['pile']\ncalibrate=false\n[[protocol]]\nkind='opo'\ntargets=[2]\n[[protocol]]\nkind='apt'\ntargets=[5]\n[[protocol]]\nkind='pta'\n[overrides]\nn_objects=8\n";

    fn finished(plan: &Plan, index: u64, wall: f64) -> TrialRecord {
        let mut r = TrialRecord::empty(plan.spec(index), Default::default(), Default::default(), TrialStatus::Ok);
        r.wall_seconds = wall;
        r
    }

    #[test]
    fn slow_protocols_after_fast_ones_are_not_underestimated() {
        let plan = Plan::new(&Sweep::from_toml("t", SWEEP).unwrap(), &[]);
        let protocols: Vec<Protocol> = plan.cells.iter().map(|c| c.key.protocol).collect();
        assert_eq!(protocols, [Protocol::Opo, Protocol::Apt, Protocol::Pta], "cells in sorted order: OPO first");
        let mut eta = Eta::new(&plan, 0..plan.total(), 2);
        assert_eq!(eta.seconds_left(), None);
        // the 10 OPO trials take 1 s each; the APT and PTA trials 4 s per object to move
        for i in 0..10 {
            eta.trial_done(&finished(&plan, i, 1.0));
        }
        // nothing slow has finished: APT and PTA borrow OPO's 1 s per unit, 10 x 5 + 10 x 8
        // units on 2 threads (the overall rate would say 20 trials x 1 s / 2 = 10 s)
        assert_eq!(eta.seconds_left(), Some((50.0 + 80.0) / 2.0));
        eta.trial_done(&finished(&plan, 10, 20.0));
        // APT now known (4 s per object); PTA borrows the larger of 1 and 4
        assert_eq!(eta.seconds_left(), Some((9.0 * 5.0 * 4.0 + 10.0 * 8.0 * 4.0) / 2.0));
        for i in 11..30 {
            eta.trial_done(&finished(&plan, i, if i < 20 { 20.0 } else { 32.0 }));
        }
        assert_eq!(eta.seconds_left(), Some(0.0));
    }

    #[test]
    fn skipped_and_already_done_trials_take_no_time() {
        let sweep = Sweep::from_toml("t", SWEEP).unwrap();
        let skipped = [crate::sweep::SkippedCell { cell: sweep.cells()[2].key.clone(), reason: "test".into(), variant: None }];
        let plan = Plan::new(&sweep, &skipped);
        // a resumed shard: the first 5 OPO trials are done
        let mut eta = Eta::new(&plan, 5..plan.total(), 1);
        eta.trial_done(&finished(&plan, 5, 2.0));
        let mut skip = finished(&plan, 20, 100.0);
        skip.status = TrialStatus::Skipped;
        eta.trial_done(&skip);
        // 4 OPO trials at 2 s and 10 APT trials of 5 units at 2 s; the PTA cell is skipped
        assert_eq!(eta.seconds_left(), Some(4.0 * 2.0 + 50.0 * 2.0));
        assert_eq!(eta_text(Some(42.4)), "42 s");
        assert_eq!(eta_text(Some(1500.0)), "25 min");
        assert_eq!(eta_text(Some(12_600.0)), "3.5 h");
        assert_eq!(eta_text(None), "-");
    }
}
