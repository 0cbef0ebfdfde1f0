//! The contract between the benchmark layer and the sweep layer: what one trial is asked to do
//! (`TrialSpec`) and what it reports (`TrialRecord`, one `RoundRecord` per OPO round). The
//! protocol runners produce records; the sweep runner schedules specs and writes records to
//! the `trials` and `rounds` tables, whose columns mirror these fields.

use std::fmt;

use crate::params::TrialParams;
use crate::protocols::Counting;
use crate::recording::{Recording, RoundObservation};
use crate::strategies::ObservationKind;

/// The three protocols of SPEC section 2.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Protocol {
    /// only-pick-once: one round, hold exactly `target` objects
    Opo,
    /// accurate pick-transferring: exactly `target` objects into the target bin
    Apt,
    /// pick-transferring-all: empty the source bin
    Pta,
}

impl Protocol {
    pub const ALL: [Protocol; 3] = [Protocol::Opo, Protocol::Apt, Protocol::Pta];
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Opo => "opo",
            Protocol::Apt => "apt",
            Protocol::Pta => "pta",
        }
    }
    pub fn from_name(name: &str) -> Option<Protocol> {
        Protocol::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// The two scenarios of SPEC section 1.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// objects dropped into the source bin and settled into a heap
    Pile,
    /// one layer of objects on the bin floor
    Surface,
}

impl Scenario {
    pub const ALL: [Scenario; 2] = [Scenario::Pile, Scenario::Surface];
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Pile => "pile",
            Scenario::Surface => "surface",
        }
    }
    pub fn from_name(name: &str) -> Option<Scenario> {
        Scenario::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// A cell of a sweep: the keys every metric is grouped by.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CellKey {
    pub protocol: Protocol,
    pub hand: String,
    pub object: String,
    pub scenario: Scenario,
    /// OPO: objects to hold (p); APT: objects to deliver (N_target); PTA: 0 (all)
    pub target: u32,
}

/// Everything one trial needs: its cell, its index in the cell, its seeds, and the
/// parameters the sweep sets.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialSpec {
    pub trial_id: u64,
    pub cell: CellKey,
    /// index of the trial in its cell, from 0
    pub trial: u32,
    /// the trial's own seed (observation noise, stochastic strategies)
    pub seed: u64,
    /// the seed of the trial's scene: the same for every hand, protocol and target at one
    /// object, scenario and trial index, so that every hand meets the same scenes (and a
    /// settled scene is shared by all of them)
    pub scene_seed: u64,
    pub params: TrialParams,
    /// what the trial records for datasets beyond its records' fields (the sweep's
    /// `[record]`); it changes nothing the trial does
    pub record: Recording,
}

/// The scene seed of trial `trial` of an (object, scenario) in a sweep seeded `sweep_seed`.
pub fn scene_seed(sweep_seed: u64, object: &str, scenario: Scenario, trial: u32) -> u64 {
    crate::rng::derive(sweep_seed, &[crate::rng::name_key("scene"), crate::rng::name_key(object), scenario as u64, trial as u64])
}

/// How a trial ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TrialStatus {
    /// the protocol ran to its end (success or not is `TrialRecord::success`)
    Ok,
    /// APT or PTA hit the round limit before finishing
    RoundLimit,
    /// the simulation diverged
    Diverged,
    /// PTA: the source bin emptied only because objects fell outside both bins
    ObjectsLost,
    /// the strategy judged the round infeasible and the protocol could not go on
    Infeasible,
    /// the cell cannot be run with this hand (e.g. a surface-only strategy on a pile)
    Skipped,
    /// the strategy asked the hand or arm for what it cannot do (an opening out of range, a
    /// spread the hand does not have): the robot failing, counted in the metrics like
    /// `infeasible`; the hand's message is in `message`
    HandError,
    /// the trial's scene or model could not be built (`message` says why): nothing ran
    SetupFailed,
}

impl TrialStatus {
    pub const COUNT: usize = 8;
    pub const ALL: [TrialStatus; TrialStatus::COUNT] = [
        TrialStatus::Ok,
        TrialStatus::RoundLimit,
        TrialStatus::Diverged,
        TrialStatus::ObjectsLost,
        TrialStatus::Infeasible,
        TrialStatus::Skipped,
        TrialStatus::HandError,
        TrialStatus::SetupFailed,
    ];
    pub fn name(self) -> &'static str {
        match self {
            TrialStatus::Ok => "ok",
            TrialStatus::RoundLimit => "round_limit",
            TrialStatus::Diverged => "diverged",
            TrialStatus::ObjectsLost => "objects_lost",
            TrialStatus::Infeasible => "infeasible",
            TrialStatus::Skipped => "skipped",
            TrialStatus::HandError => "hand_error",
            TrialStatus::SetupFailed => "setup_failed",
        }
    }
    pub fn from_name(name: &str) -> Option<TrialStatus> {
        TrialStatus::ALL.into_iter().find(|s| s.name() == name)
    }
    /// position in `ALL`
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Trials per status, in `TrialStatus::ALL` order.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct StatusCounts(pub [u64; TrialStatus::COUNT]);

impl StatusCounts {
    pub fn add(&mut self, status: TrialStatus) {
        self.0[status.index()] += 1;
    }
    /// adds another tally's counts, status by status
    pub fn add_counts(&mut self, other: &StatusCounts) {
        for (sum, n) in self.0.iter_mut().zip(other.0) {
            *sum += n;
        }
    }
    pub fn get(&self, status: TrialStatus) -> u64 {
        self.0[status.index()]
    }
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
    /// the statuses met, with their counts, in `ALL` order
    pub fn nonzero(&self) -> impl Iterator<Item = (TrialStatus, u64)> + '_ {
        TrialStatus::ALL.into_iter().zip(self.0).filter(|(_, n)| *n > 0)
    }
    /// "59 ok, 1 round_limit"
    pub fn text(&self) -> String {
        self.nonzero().map(|(s, n)| format!("{n} {s}")).collect::<Vec<_>>().join(", ")
    }
}

impl fmt::Display for TrialStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a round did not end with exactly p objects in the hand, from what the hand held at
/// each stage of the round (`protocols::failure` says how each is told apart).
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RoundFailure {
    /// exactly p held after the hold
    None,
    /// fewer than p held, and the hand came down on the objects: they stopped the descent above
    /// the grasp depth (the default force-limited one, held at the arm's `push_force`, or a
    /// guarded one at its `guard_force`), or pushed a direct one back up with more than the
    /// `guard_force`
    ApproachBlocked,
    /// the fingers closed without pressing on any object
    ClosedOnNothing,
    /// fewer than p gripped at the end of the close, and an object the fingers pressed on
    /// while closing had left by then
    SqueezedOut,
    /// fewer than p gripped at the end of the close, none lost during it: the grasp took too
    /// few
    TooFew,
    /// p or more gripped at the end of the close, fewer than p held when the lift ended
    DroppedInLift,
    /// p or more held when the lift ended, fewer than p after the hold
    DroppedInHold,
    /// more than p held after the hold
    ExtraObjects,
}

impl RoundFailure {
    pub const COUNT: usize = 8;
    pub const ALL: [RoundFailure; RoundFailure::COUNT] = [
        RoundFailure::None,
        RoundFailure::ApproachBlocked,
        RoundFailure::ClosedOnNothing,
        RoundFailure::SqueezedOut,
        RoundFailure::TooFew,
        RoundFailure::DroppedInLift,
        RoundFailure::DroppedInHold,
        RoundFailure::ExtraObjects,
    ];
    pub fn name(self) -> &'static str {
        match self {
            RoundFailure::None => "none",
            RoundFailure::ApproachBlocked => "approach_blocked",
            RoundFailure::ClosedOnNothing => "closed_on_nothing",
            RoundFailure::SqueezedOut => "squeezed_out",
            RoundFailure::TooFew => "too_few",
            RoundFailure::DroppedInLift => "dropped_in_lift",
            RoundFailure::DroppedInHold => "dropped_in_hold",
            RoundFailure::ExtraObjects => "extra_objects",
        }
    }
    pub fn from_name(name: &str) -> Option<RoundFailure> {
        RoundFailure::ALL.into_iter().find(|f| f.name() == name)
    }
}

impl fmt::Display for RoundFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One OPO round of a trial. Times in simulated seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundRecord {
    pub round: u32,
    /// objects the round aimed to hold
    pub p: u32,
    /// objects held after the hold
    pub q: u32,
    pub t_approach: f64,
    pub t_grasp: f64,
    pub t_lift: f64,
    pub t_opo: f64,
    /// move, release and return; zero for OPO
    pub t_transfer: f64,
    /// grasp pose: TCP position [m] and yaw about world z [rad]
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw: f64,
    /// aperture [m] (parallel and Barrett hands) or pre-shape synergy (SoftHand-2), as planned
    pub aperture: f64,
    /// grip force asked of the hand [N]
    pub grip_force: f64,
    /// the strategy's answer to "is p feasible here?" before acting
    pub feasible: bool,
    /// pushes before the grasp (timed in t_approach)
    pub pushes: u32,
    /// the round was returning excess objects from the target bin (APT)
    pub returning: bool,
    /// why the round did not hold exactly p
    pub failure: RoundFailure,
    /// the objects in the hand after the hold, by their index in the scene (0 .. n_objects)
    pub held: Vec<u32>,
    /// of `held`, those over the floor of the bin the round carried them to (the target, or
    /// the source when returning) once the hand let go and went home; 0 for OPO, which
    /// carries nothing
    pub delivered: u32,
    /// the TCP's height when the approach ended, against the planned `z` [m]
    pub grasp_depth: f64,
    /// the largest upward force the objects put on the hand during the descent [N]
    pub approach_force: f64,
    /// descents in the approach: more than one when a descent stopped short and the strategy
    /// planned again (`approach_tries`)
    pub descents: u32,
    /// the grasp as the strategy planned it, before `explore` perturbed it (the same as `x`,
    /// `y`, `yaw`, `aperture` without exploration): TCP x [m]
    pub plan_x: f64,
    /// planned TCP y [m]
    pub plan_y: f64,
    /// planned yaw [rad]
    pub plan_yaw: f64,
    /// planned aperture [m] or pre-shape
    pub plan_aperture: f64,
    /// what the round saw and felt, when the trial records it (`TrialSpec::record`)
    pub observation: Option<Box<RoundObservation>>,
}

/// One trial's result. Multi-round trials sum their times.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRecord {
    pub spec: TrialSpec,
    /// the strategy that ran (`Strategy::name`); empty when none did
    pub strategy: &'static str,
    /// which rule counted q
    pub counting: Counting,
    /// what the strategy observed
    pub observation: ObservationKind,
    pub n_objects: u32,
    /// OPO: objects held; APT, PTA: objects delivered to the target bin
    pub q: u32,
    pub success: bool,
    pub rounds: u32,
    pub t_approach: f64,
    pub t_grasp: f64,
    pub t_lift: f64,
    pub t_opo: f64,
    pub t_transfer: f64,
    pub t_total: f64,
    /// objects put back from the target bin into the source bin (APT excess)
    pub returned: u32,
    /// objects that fell outside both bins
    pub lost: u32,
    /// the strategy's feasibility answer for the first round (AR)
    pub feasible: bool,
    pub status: TrialStatus,
    /// why a trial ended early (`hand_error`, `setup_failed`, `diverged`): the hand's, the
    /// setup's or the engine's message; empty otherwise
    pub message: String,
    pub sim_steps: u64,
    /// wall time of the trial [s]; the only field that is not deterministic
    pub wall_seconds: f64,
    pub round_records: Vec<RoundRecord>,
}

impl TrialRecord {
    /// A record with nothing done yet: zeros, no rounds, the given status.
    pub fn empty(spec: TrialSpec, counting: Counting, observation: ObservationKind, status: TrialStatus) -> TrialRecord {
        TrialRecord {
            spec,
            strategy: "",
            counting,
            observation,
            n_objects: 0,
            q: 0,
            success: false,
            rounds: 0,
            t_approach: 0.0,
            t_grasp: 0.0,
            t_lift: 0.0,
            t_opo: 0.0,
            t_transfer: 0.0,
            t_total: 0.0,
            returned: 0,
            lost: 0,
            feasible: false,
            status,
            message: String::new(),
            sim_steps: 0,
            wall_seconds: 0.0,
            round_records: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts are kept in arrays indexed by a status's or failure's place in `ALL`: the two
    /// orders must agree, and every name must read back.
    #[test]
    fn statuses_and_failures_are_indexed_by_their_place_in_all() {
        for (i, s) in TrialStatus::ALL.into_iter().enumerate() {
            assert_eq!(s.index(), i, "{s}");
            assert_eq!(TrialStatus::from_name(s.name()), Some(s));
        }
        for (i, f) in RoundFailure::ALL.into_iter().enumerate() {
            assert_eq!(f as usize, i, "{f}");
            assert_eq!(RoundFailure::from_name(f.name()), Some(f));
        }
        let mut counts = StatusCounts::default();
        counts.add(TrialStatus::HandError);
        counts.add(TrialStatus::Ok);
        counts.add(TrialStatus::HandError);
        assert_eq!(counts.text(), "1 ok, 2 hand_error");
        assert_eq!(counts.total(), 3);
    }
}
