//! The time left of a running sweep.
//!
//! Trials differ in length by orders of magnitude: an OPO trial is one grasp, an APT or PTA
//! trial picks and transfers every object it has to move, a round or more each, and a hand
//! with a larger joint tree costs more per simulated second. Cells run in sorted order, so
//! the OPO trials come first: in the `paper` preset they are half the trials and 2% of the
//! time, and an estimate from the rate so far would promise hours for a day and a half.
//!
//! So the estimate counts work in units, one per OPO trial and k per APT or PTA trial (k the
//! objects to move: N_target, or the objects in the scene), in groups of one protocol, hand
//! and scenario. A group's seconds per unit are, in order of preference:
//! 1. its own, from the trials of it this run has finished;
//! 2. its prior (`PRIORS`: measured on the development machine by
//!    `cargo bench --bench trials -- --project-paper`) times this machine's scale: the
//!    seconds the finished trials took over what the priors say they would have;
//! 3. (a hand or group without a prior) the largest of the groups measured so far.
//!
//! The time left is the sum over groups of units left x seconds per unit, over the worker
//! threads. A trial's wall time is measured while the other workers run, so dividing by the
//! thread count does not count the contention twice. Skipped trials take no time and are
//! left out; so are trials an earlier run finished (`--resume`). Trials in flight count as
//! left in full, so the estimate errs on the long side by at most one trial per thread.

use std::collections::BTreeMap;

use super::plan::{Plan, TRIAL_ID_STRIDE};
use super::runner::default_n_objects;
use scenarios::params::TrialParams;
use scenarios::trial::{CellKey, Protocol, Scenario, TrialRecord, TrialStatus};

/// Seconds per unit of work of the built-in hands' baseline cells, per protocol and
/// scenario, averaged over the `paper` preset's shapes and targets (`cargo bench --bench
/// trials -- --project-paper`, 2026-12-22, 2 threads busy, commit 71112e1: a descent stopped
/// short comes down again, up to 3 times). Only their ratios matter: the running estimate
/// scales them to the machine it runs on.
const PRIORS: [(Protocol, &str, Scenario, f64); 15] = [
    (Protocol::Opo, "barrett_bh8", Scenario::Pile, 0.4051),
    (Protocol::Opo, "barrett_bh8", Scenario::Surface, 0.1106),
    (Protocol::Opo, "robotiq_2f85", Scenario::Pile, 0.2180),
    (Protocol::Opo, "robotiq_2f85", Scenario::Surface, 0.0384),
    (Protocol::Opo, "softhand2", Scenario::Surface, 0.1457),
    (Protocol::Apt, "barrett_bh8", Scenario::Pile, 2.5077),
    (Protocol::Apt, "barrett_bh8", Scenario::Surface, 0.7275),
    (Protocol::Apt, "robotiq_2f85", Scenario::Pile, 0.2143),
    (Protocol::Apt, "robotiq_2f85", Scenario::Surface, 0.1070),
    (Protocol::Apt, "softhand2", Scenario::Surface, 0.9190),
    (Protocol::Pta, "barrett_bh8", Scenario::Pile, 0.6520),
    (Protocol::Pta, "barrett_bh8", Scenario::Surface, 0.5475),
    (Protocol::Pta, "robotiq_2f85", Scenario::Pile, 0.2427),
    (Protocol::Pta, "robotiq_2f85", Scenario::Surface, 0.1210),
    (Protocol::Pta, "softhand2", Scenario::Surface, 0.8048),
];

/// The prior seconds per unit of a group, if the table has it.
pub fn prior(protocol: Protocol, hand: &str, scenario: Scenario) -> Option<f64> {
    PRIORS.iter().find(|(p, h, s, _)| *p == protocol && *h == hand && *s == scenario).map(|e| e.3)
}

#[derive(Clone, Debug, Default, PartialEq)]
struct Group {
    /// `PRIORS`' seconds per unit, if it has the group
    prior: Option<f64>,
    /// units of the trials not yet finished
    left_units: u64,
    /// units and wall seconds of the trials finished in this run
    done_units: u64,
    done_seconds: f64,
}

impl Group {
    fn measured(&self) -> Option<f64> {
        (self.done_units > 0).then(|| self.done_seconds / self.done_units as f64)
    }
}

/// The running estimate of the time a shard has left (see the top of this file).
#[derive(Clone, Debug, PartialEq)]
pub struct Eta {
    threads: usize,
    /// one per protocol, hand and scenario of the plan, in first-seen order
    groups: Vec<Group>,
    /// per cell of the plan: its group, and the units of work of one of its trials
    cells: Vec<(usize, u64)>,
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

impl Eta {
    /// The estimate for running the trials at sweep `indices` of `plan` on `threads` workers
    /// (skipped cells' trials among them are left out).
    pub fn new(plan: &Plan, indices: impl IntoIterator<Item = u64>, threads: usize) -> Eta {
        let mut group_of: BTreeMap<(Protocol, &str, Scenario), usize> = BTreeMap::new();
        let mut groups = Vec::new();
        let cells = plan
            .cells
            .iter()
            .map(|c| {
                let k = &c.key;
                let g = *group_of.entry((k.protocol, &k.hand, k.scenario)).or_insert_with(|| {
                    groups.push(Group { prior: prior(k.protocol, &k.hand, k.scenario), ..Group::default() });
                    groups.len() - 1
                });
                (g, work_units(k, &c.params))
            })
            .collect();
        let mut eta = Eta { threads: threads.max(1), groups, cells };
        for index in indices {
            let cell = (index / plan.trials as u64) as usize;
            if plan.skipped[cell].is_none() {
                let (g, units) = eta.cells[cell];
                eta.groups[g].left_units += units;
            }
        }
        eta
    }

    /// One more trial finished.
    pub fn trial_done(&mut self, record: &TrialRecord) {
        let Some(&(g, units)) = self.cells.get((record.spec.trial_id / TRIAL_ID_STRIDE) as usize) else { return };
        if record.status == TrialStatus::Skipped {
            return;
        }
        let g = &mut self.groups[g];
        g.left_units = g.left_units.saturating_sub(units);
        g.done_units += units;
        g.done_seconds += record.wall_seconds.max(0.0);
    }

    /// Wall seconds left, or `None` before any trial has finished (nothing to go by).
    pub fn seconds_left(&self) -> Option<f64> {
        let borrowed = self.groups.iter().filter_map(Group::measured).reduce(f64::max)?;
        // this machine against the priors, over the finished trials that have one
        let (took, expected) = self
            .groups
            .iter()
            .filter_map(|g| g.prior.map(|rate| (g.done_seconds, g.done_units as f64 * rate)))
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        let scale = (expected > 0.0).then(|| took / expected);
        let work: f64 = self.groups.iter().map(|g| g.left_units as f64 * g.measured().or_else(|| Some(g.prior? * scale?)).unwrap_or(borrowed)).sum();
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

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() <= 1e-9 * b.abs().max(1.0))
    }

    fn rate(protocol: Protocol) -> f64 {
        prior(protocol, "robotiq_2f85", Scenario::Pile).expect("the built-in hands have priors")
    }

    #[test]
    fn protocols_not_yet_seen_cost_their_prior_scaled_to_this_machine() {
        let plan = Plan::new(&Sweep::from_toml("t", SWEEP).unwrap(), &[]);
        let protocols: Vec<Protocol> = plan.cells.iter().map(|c| c.key.protocol).collect();
        assert_eq!(protocols, [Protocol::Opo, Protocol::Apt, Protocol::Pta], "cells in sorted order: OPO first");
        let mut eta = Eta::new(&plan, 0..plan.total(), 2);
        assert_eq!(eta.seconds_left(), None);
        // the 10 OPO trials take 1 s each: this machine's scale is 1 s over OPO's prior
        for i in 0..10 {
            eta.trial_done(&finished(&plan, i, 1.0));
        }
        let scale = 10.0 / (10.0 * rate(Protocol::Opo));
        // 10 x 5 APT units and 10 x 8 PTA units left, at their priors scaled, on 2 threads
        let expected = (50.0 * rate(Protocol::Apt) + 80.0 * rate(Protocol::Pta)) * scale / 2.0;
        assert!(close(eta.seconds_left(), expected), "{:?} against {expected}", eta.seconds_left());
        // the paper preset's APT and PTA cost more per unit than its OPO: no promise of
        // an OPO pace for them
        assert!(expected > (50.0 + 80.0) / 2.0, "{expected}");
        // an APT trial finished: APT goes by its own 4 s per unit, the scale by all finished
        eta.trial_done(&finished(&plan, 10, 20.0));
        let scale = 30.0 / (10.0 * rate(Protocol::Opo) + 5.0 * rate(Protocol::Apt));
        let expected = (9.0 * 5.0 * 4.0 + 80.0 * rate(Protocol::Pta) * scale) / 2.0;
        assert!(close(eta.seconds_left(), expected), "{:?} against {expected}", eta.seconds_left());
        for i in 11..30 {
            eta.trial_done(&finished(&plan, i, if i < 20 { 20.0 } else { 32.0 }));
        }
        assert_eq!(eta.seconds_left(), Some(0.0));
    }

    #[test]
    fn a_group_without_a_prior_borrows_the_slowest_rate_measured() {
        // no prior for the SoftHand-2 on a pile (its baseline is for surfaces)
        assert_eq!(prior(Protocol::Apt, "softhand2", Scenario::Pile), None);
        let text = SWEEP.replace("robotiq_2f85", "softhand2");
        let plan = Plan::new(&Sweep::from_toml("t", &text).unwrap(), &[]);
        let mut eta = Eta::new(&plan, 0..plan.total(), 2);
        for i in 0..10 {
            eta.trial_done(&finished(&plan, i, 1.0));
        }
        // APT and PTA borrow OPO's 1 s per unit
        assert_eq!(eta.seconds_left(), Some((50.0 + 80.0) / 2.0));
        eta.trial_done(&finished(&plan, 10, 20.0));
        // APT now known (4 s per object); PTA borrows the larger of 1 and 4
        assert_eq!(eta.seconds_left(), Some((9.0 * 5.0 * 4.0 + 10.0 * 8.0 * 4.0) / 2.0));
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
        // 4 OPO trials at 2 s and 10 APT trials of 5 units at the prior scaled by 2 s over
        // OPO's prior; the PTA cell is skipped
        let expected = 4.0 * 2.0 + 50.0 * rate(Protocol::Apt) * 2.0 / rate(Protocol::Opo);
        assert!(close(eta.seconds_left(), expected), "{:?} against {expected}", eta.seconds_left());
        assert_eq!(eta_text(Some(42.4)), "42 s");
        assert_eq!(eta_text(Some(1500.0)), "25 min");
        assert_eq!(eta_text(Some(12_600.0)), "3.5 h");
        assert_eq!(eta_text(None), "-");
    }
}
