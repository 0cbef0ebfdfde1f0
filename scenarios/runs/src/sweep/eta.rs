//! The time left of a running sweep.
//!
//! Trials differ in length by orders of magnitude: an OPO trial is one grasp, an APT or PTA
//! trial picks and transfers every object it has to move, a round or more each, and a hand
//! with a larger joint tree costs more per simulated second. Cells run in sorted order, so
//! the OPO trials come first: in the `paper` preset they are half the trials and 2% of the
//! time, and an estimate from the rate so far would promise hours for a day and a half.
//!
//! So the estimate counts work in units, one per OPO trial and k per APT or PTA trial (k the
//! objects to move: N_target, or the objects in the scene), in groups of one protocol, hand,
//! scenario and shape family (the catalogue's: cube, sphere, ...; an object outside it is its
//! own family). The family matters as much as the protocol: the Barrett's APT from sphere
//! piles costs several times its APT from cube piles per object moved, and cells run sorted
//! by object, so a group of all shapes took its rate from the first ones and was short by a
//! third at the median of a run. A group's seconds per unit are, in order of preference:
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
use scenarios::objects::Catalogue;
use scenarios::params::TrialParams;
use scenarios::trial::{CellKey, Protocol, Scenario, TrialRecord, TrialStatus};

/// Seconds per unit of work of the built-in hands' baseline cells, per protocol, scenario and
/// shape family, averaged over the `paper` preset's targets (`cargo bench --bench trials --
/// --project-paper`, which samples the medium object of each family, one trial per cell;
/// 2026-12-24, 2 threads busy, the build that keyed the estimate by family). Only their ratios
/// matter: the running estimate scales them to the machine it runs on.
const PRIORS: [(Protocol, &str, Scenario, &str, f64); 90] = [
    (Protocol::Opo, "barrett_bh8", Scenario::Pile, "cone", 0.2171),
    (Protocol::Opo, "barrett_bh8", Scenario::Pile, "cube", 0.2545),
    (Protocol::Opo, "barrett_bh8", Scenario::Pile, "cuboid", 0.4795),
    (Protocol::Opo, "barrett_bh8", Scenario::Pile, "cylinder", 1.3371),
    (Protocol::Opo, "barrett_bh8", Scenario::Pile, "ellipsoid", 0.9280),
    (Protocol::Opo, "barrett_bh8", Scenario::Pile, "sphere", 0.6624),
    (Protocol::Opo, "barrett_bh8", Scenario::Surface, "cone", 0.1240),
    (Protocol::Opo, "barrett_bh8", Scenario::Surface, "cube", 0.1326),
    (Protocol::Opo, "barrett_bh8", Scenario::Surface, "cuboid", 0.3242),
    (Protocol::Opo, "barrett_bh8", Scenario::Surface, "cylinder", 0.2519),
    (Protocol::Opo, "barrett_bh8", Scenario::Surface, "ellipsoid", 0.2790),
    (Protocol::Opo, "barrett_bh8", Scenario::Surface, "sphere", 0.1457),
    (Protocol::Opo, "robotiq_2f85", Scenario::Pile, "cone", 0.2068),
    (Protocol::Opo, "robotiq_2f85", Scenario::Pile, "cube", 0.3253),
    (Protocol::Opo, "robotiq_2f85", Scenario::Pile, "cuboid", 0.3369),
    (Protocol::Opo, "robotiq_2f85", Scenario::Pile, "cylinder", 0.8675),
    (Protocol::Opo, "robotiq_2f85", Scenario::Pile, "ellipsoid", 0.2445),
    (Protocol::Opo, "robotiq_2f85", Scenario::Pile, "sphere", 0.4676),
    (Protocol::Opo, "robotiq_2f85", Scenario::Surface, "cone", 0.0715),
    (Protocol::Opo, "robotiq_2f85", Scenario::Surface, "cube", 0.0615),
    (Protocol::Opo, "robotiq_2f85", Scenario::Surface, "cuboid", 0.0755),
    (Protocol::Opo, "robotiq_2f85", Scenario::Surface, "cylinder", 0.0300),
    (Protocol::Opo, "robotiq_2f85", Scenario::Surface, "ellipsoid", 0.0838),
    (Protocol::Opo, "robotiq_2f85", Scenario::Surface, "sphere", 0.0354),
    (Protocol::Opo, "softhand2", Scenario::Surface, "cone", 0.1509),
    (Protocol::Opo, "softhand2", Scenario::Surface, "cube", 0.2499),
    (Protocol::Opo, "softhand2", Scenario::Surface, "cuboid", 0.1909),
    (Protocol::Opo, "softhand2", Scenario::Surface, "cylinder", 0.1820),
    (Protocol::Opo, "softhand2", Scenario::Surface, "ellipsoid", 0.2395),
    (Protocol::Opo, "softhand2", Scenario::Surface, "sphere", 0.1883),
    (Protocol::Apt, "barrett_bh8", Scenario::Pile, "cone", 5.1265),
    (Protocol::Apt, "barrett_bh8", Scenario::Pile, "cube", 0.6769),
    (Protocol::Apt, "barrett_bh8", Scenario::Pile, "cuboid", 1.9719),
    (Protocol::Apt, "barrett_bh8", Scenario::Pile, "cylinder", 4.1793),
    (Protocol::Apt, "barrett_bh8", Scenario::Pile, "ellipsoid", 6.5118),
    (Protocol::Apt, "barrett_bh8", Scenario::Pile, "sphere", 2.6031),
    (Protocol::Apt, "barrett_bh8", Scenario::Surface, "cone", 1.6454),
    (Protocol::Apt, "barrett_bh8", Scenario::Surface, "cube", 0.2729),
    (Protocol::Apt, "barrett_bh8", Scenario::Surface, "cuboid", 0.4928),
    (Protocol::Apt, "barrett_bh8", Scenario::Surface, "cylinder", 0.5136),
    (Protocol::Apt, "barrett_bh8", Scenario::Surface, "ellipsoid", 1.9692),
    (Protocol::Apt, "barrett_bh8", Scenario::Surface, "sphere", 0.4503),
    (Protocol::Apt, "robotiq_2f85", Scenario::Pile, "cone", 0.3272),
    (Protocol::Apt, "robotiq_2f85", Scenario::Pile, "cube", 0.1768),
    (Protocol::Apt, "robotiq_2f85", Scenario::Pile, "cuboid", 0.1823),
    (Protocol::Apt, "robotiq_2f85", Scenario::Pile, "cylinder", 0.9474),
    (Protocol::Apt, "robotiq_2f85", Scenario::Pile, "ellipsoid", 0.3336),
    (Protocol::Apt, "robotiq_2f85", Scenario::Pile, "sphere", 0.1701),
    (Protocol::Apt, "robotiq_2f85", Scenario::Surface, "cone", 0.2207),
    (Protocol::Apt, "robotiq_2f85", Scenario::Surface, "cube", 0.0804),
    (Protocol::Apt, "robotiq_2f85", Scenario::Surface, "cuboid", 0.1085),
    (Protocol::Apt, "robotiq_2f85", Scenario::Surface, "cylinder", 0.1032),
    (Protocol::Apt, "robotiq_2f85", Scenario::Surface, "ellipsoid", 0.1528),
    (Protocol::Apt, "robotiq_2f85", Scenario::Surface, "sphere", 0.0989),
    (Protocol::Apt, "softhand2", Scenario::Surface, "cone", 2.8909),
    (Protocol::Apt, "softhand2", Scenario::Surface, "cube", 0.6408),
    (Protocol::Apt, "softhand2", Scenario::Surface, "cuboid", 1.0389),
    (Protocol::Apt, "softhand2", Scenario::Surface, "cylinder", 1.1685),
    (Protocol::Apt, "softhand2", Scenario::Surface, "ellipsoid", 2.8993),
    (Protocol::Apt, "softhand2", Scenario::Surface, "sphere", 1.3805),
    (Protocol::Pta, "barrett_bh8", Scenario::Pile, "cone", 1.0873),
    (Protocol::Pta, "barrett_bh8", Scenario::Pile, "cube", 0.3316),
    (Protocol::Pta, "barrett_bh8", Scenario::Pile, "cuboid", 0.5432),
    (Protocol::Pta, "barrett_bh8", Scenario::Pile, "cylinder", 1.0898),
    (Protocol::Pta, "barrett_bh8", Scenario::Pile, "ellipsoid", 2.2840),
    (Protocol::Pta, "barrett_bh8", Scenario::Pile, "sphere", 1.3675),
    (Protocol::Pta, "barrett_bh8", Scenario::Surface, "cone", 0.5540),
    (Protocol::Pta, "barrett_bh8", Scenario::Surface, "cube", 0.4098),
    (Protocol::Pta, "barrett_bh8", Scenario::Surface, "cuboid", 0.4170),
    (Protocol::Pta, "barrett_bh8", Scenario::Surface, "cylinder", 0.5672),
    (Protocol::Pta, "barrett_bh8", Scenario::Surface, "ellipsoid", 1.7257),
    (Protocol::Pta, "barrett_bh8", Scenario::Surface, "sphere", 1.0808),
    (Protocol::Pta, "robotiq_2f85", Scenario::Pile, "cone", 0.8226),
    (Protocol::Pta, "robotiq_2f85", Scenario::Pile, "cube", 0.1657),
    (Protocol::Pta, "robotiq_2f85", Scenario::Pile, "cuboid", 0.1393),
    (Protocol::Pta, "robotiq_2f85", Scenario::Pile, "cylinder", 0.4159),
    (Protocol::Pta, "robotiq_2f85", Scenario::Pile, "ellipsoid", 0.8914),
    (Protocol::Pta, "robotiq_2f85", Scenario::Pile, "sphere", 0.4868),
    (Protocol::Pta, "robotiq_2f85", Scenario::Surface, "cone", 0.3630),
    (Protocol::Pta, "robotiq_2f85", Scenario::Surface, "cube", 0.0842),
    (Protocol::Pta, "robotiq_2f85", Scenario::Surface, "cuboid", 0.1108),
    (Protocol::Pta, "robotiq_2f85", Scenario::Surface, "cylinder", 0.1205),
    (Protocol::Pta, "robotiq_2f85", Scenario::Surface, "ellipsoid", 0.4161),
    (Protocol::Pta, "robotiq_2f85", Scenario::Surface, "sphere", 0.2067),
    (Protocol::Pta, "softhand2", Scenario::Surface, "cone", 1.4764),
    (Protocol::Pta, "softhand2", Scenario::Surface, "cube", 1.2139),
    (Protocol::Pta, "softhand2", Scenario::Surface, "cuboid", 1.0899),
    (Protocol::Pta, "softhand2", Scenario::Surface, "cylinder", 1.1555),
    (Protocol::Pta, "softhand2", Scenario::Surface, "ellipsoid", 2.7235),
    (Protocol::Pta, "softhand2", Scenario::Surface, "sphere", 1.5843),
];

/// The prior seconds per unit of a group, if the table has it.
pub fn prior(protocol: Protocol, hand: &str, scenario: Scenario, family: &str) -> Option<f64> {
    PRIORS.iter().find(|(p, h, s, f, _)| *p == protocol && *h == hand && *s == scenario && *f == family).map(|e| e.4)
}

/// The shape family of a catalogue object (`ObjectShape::family`); an object outside the
/// catalogue is a family of its own.
pub fn family(object: &str) -> &str {
    Catalogue::builtin().get(object).map_or(object, |def| def.published.family())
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
    /// one per protocol, hand, scenario and shape family of the plan, in first-seen order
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
        let mut group_of: BTreeMap<(Protocol, &str, Scenario, &str), usize> = BTreeMap::new();
        let mut groups = Vec::new();
        let cells = plan
            .cells
            .iter()
            .map(|c| {
                let k = &c.key;
                let family = family(&k.object);
                let g = *group_of.entry((k.protocol, &k.hand, k.scenario, family)).or_insert_with(|| {
                    groups.push(Group { prior: prior(k.protocol, &k.hand, k.scenario, family), ..Group::default() });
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

    const SWEEP: &str = "name='t'\nseed=1\ntrials=10\nhands=['barrett_bh8']\nobjects=['cube_m_s']\nscenarios=['pile']\ncalibrate=false\n[[protocol]]\nkind='opo'\ntargets=[2]\n[[protocol]]\nkind='apt'\ntargets=[5]\n[[protocol]]\nkind='pta'\n[overrides]\nn_objects=8\n";

    fn finished(plan: &Plan, index: u64, wall: f64) -> TrialRecord {
        let mut r = TrialRecord::empty(plan.spec(index), Default::default(), Default::default(), TrialStatus::Ok);
        r.wall_seconds = wall;
        r
    }

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() <= 1e-9 * b.abs().max(1.0))
    }

    fn rate(protocol: Protocol) -> f64 {
        prior(protocol, "barrett_bh8", Scenario::Pile, "cube").expect("the built-in hands have priors")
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
        assert_eq!(prior(Protocol::Apt, "softhand2", Scenario::Pile, "cube"), None);
        let text = SWEEP.replace("barrett_bh8", "softhand2");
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

    #[test]
    fn each_shape_family_not_yet_seen_costs_its_own_prior() {
        // cones sort before cubes: the cone trials finish first, and the cubes still to run
        // cost the cube prior scaled by what the cones took over theirs, not the cones' rate
        let text = SWEEP.replace("objects=['cube_m_s']", "objects=['cube_m_s', 'cone_m_s']").replace("targets=[2]", "targets=[1]");
        let plan = Plan::new(&Sweep::from_toml("t", &text).unwrap(), &[]);
        let objects: Vec<&str> = plan.cells.iter().map(|c| c.key.object.as_str()).collect();
        assert_eq!(&objects[..2], ["cone_m_s", "cube_m_s"], "cells sorted by object within a protocol");
        assert_eq!((family("cone_m_s"), family("cube_l_s"), family("cylin_s_s"), family("my_part")), ("cone", "cube", "cylinder", "my_part"));
        let (cone, cube) = (prior(Protocol::Opo, "barrett_bh8", Scenario::Pile, "cone").unwrap(), rate(Protocol::Opo));
        assert_ne!(cone, cube, "the families' priors differ");
        let mut eta = Eta::new(&plan, 0..20, 1);
        for i in 0..10 {
            eta.trial_done(&finished(&plan, i, 1.0));
        }
        let expected = 10.0 * cube / cone;
        assert!(close(eta.seconds_left(), expected), "{:?} against {expected}", eta.seconds_left());
    }
}
