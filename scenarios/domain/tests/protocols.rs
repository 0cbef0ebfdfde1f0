//! The protocols on real runs: phase-time invariants, how APT and PTA trials end, the same
//! record from the same seed, and the published shapes (single-object picking works; a
//! parallel gripper holds two far more often than four).

use engine::Workspace;
use scenarios::params::{SettingValue, TrialParams};
use scenarios::protocols::{Approach, TrialContext};
use scenarios::strategies::StrategyChoice;
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialRecord, TrialSpec, TrialStatus};

fn spec(hand: &str, object: &str, scenario: Scenario, protocol: Protocol, target: u32, trial: u32) -> TrialSpec {
    TrialSpec {
        trial_id: trial as u64,
        cell: CellKey { protocol, hand: hand.into(), object: object.into(), scenario, target },
        trial,
        seed: 0x5eed + trial as u64,
        scene_seed: scene_seed(11, object, scenario, trial),
        params: TrialParams::default(),
        record: Default::default(),
    }
}

/// `spec` with settings.
fn spec_with(hand: &str, object: &str, scenario: Scenario, protocol: Protocol, target: u32, trial: u32, settings: &[SettingValue]) -> TrialSpec {
    TrialSpec { params: TrialParams::of(settings), ..spec(hand, object, scenario, protocol, target, trial) }
}

/// A trial of cube_m_s from a 6-cube surface, with further settings.
fn on_six_cubes(hand: &str, protocol: Protocol, target: u32, trial: u32, more: &[SettingValue]) -> TrialSpec {
    spec_with(hand, "cube_m_s", Scenario::Surface, protocol, target, trial, &[&[SettingValue::NObjects(6)], more].concat())
}

/// A single pick of cube_m_s from a 6-cube surface, with further settings.
fn sparse_pick(hand: &str, trial: u32, more: &[SettingValue]) -> TrialSpec {
    on_six_cubes(hand, Protocol::Opo, 1, trial, more)
}

fn run(ctx: &TrialContext, s: &TrialSpec) -> TrialRecord {
    ctx.run(s, &mut Workspace::new())
}

/// Of 40 OPO trials of `hand` on `object` at target `p`, how many held exactly p.
fn opo_successes(ctx: &TrialContext, hand: &str, object: &str, scenario: Scenario, p: u32) -> usize {
    (0..40).filter(|&t| run(ctx, &spec(hand, object, scenario, Protocol::Opo, p, t)).success).count()
}

/// Asserts that `hand`, taking `p` at a time, holds exactly p in at least the given number of
/// the 40 OPO trials of each (object, default scene) cell.
fn assert_opo_successes(hand: &str, p: u32, least: &[(&str, Scenario, usize)]) {
    let ctx = TrialContext::new();
    for &(object, scenario, least) in least {
        let ok = opo_successes(&ctx, hand, object, scenario, p);
        assert!(ok >= least, "{hand} held exactly {p} {object} from the default {} in {ok} of 40 trials", scenario.name());
    }
}

#[test]
fn opo_phase_times_add_up_and_are_positive() {
    let ctx = TrialContext::new();
    for trial in 0..4 {
        let r = run(&ctx, &spec("robotiq_2f85", "cube_m_s", Scenario::Surface, Protocol::Opo, 1, trial));
        assert_eq!(r.status, TrialStatus::Ok, "{r:?}");
        let round = &r.round_records[0];
        assert!(round.t_approach > 0.0 && round.t_grasp > 0.0 && round.t_lift > 0.0, "{round:?}");
        assert!((round.t_opo - (round.t_approach + round.t_grasp + round.t_lift)).abs() < 1e-9);
        assert!((r.t_opo - (r.t_approach + r.t_grasp + r.t_lift)).abs() < 1e-9);
        assert_eq!(r.rounds, 1);
        assert!(r.sim_steps > 0);
    }
}

#[test]
fn apt_ends_with_exactly_the_target_delivered_or_says_why() {
    let ctx = TrialContext::new();
    for trial in 0..3 {
        let r = run(&ctx, &spec("robotiq_2f85", "cube_m_s", Scenario::Surface, Protocol::Apt, 5, trial));
        match r.status {
            TrialStatus::Ok => {
                assert!(r.success && r.q == 5, "ok but delivered {}: {r:?}", r.q);
            }
            other => assert!(!r.success, "status {other} with success"),
        }
        // CGPU_s is rounds over k: every OPO round is in the record
        assert_eq!(r.rounds as usize, r.round_records.len());
        assert!(r.rounds >= 3, "5 cubes two at a time need at least 3 rounds, got {}", r.rounds);
        let t: f64 = r.round_records.iter().map(|x| x.t_opo + x.t_transfer).sum();
        assert!((r.t_total - t).abs() < 1e-9);
    }
}

#[test]
fn pta_ends_with_the_source_empty_or_says_why() {
    let ctx = TrialContext::new();
    let s = spec_with("robotiq_2f85", "cube_m_s", Scenario::Surface, Protocol::Pta, 0, 0, &[SettingValue::NObjects(4)]);
    let r = run(&ctx, &s);
    assert_eq!(r.n_objects, 4);
    match r.status {
        TrialStatus::Ok => assert!(r.success && r.q == 4 && r.lost == 0, "{r:?}"),
        TrialStatus::ObjectsLost => assert!(r.lost > 0),
        other => assert!(!r.success, "status {other} with success"),
    }
}

/// Six cubes carried one by one to the target bin all count as delivered: released over one
/// spot they stood in a tower whose top cube, above the rim, counted as lost.
#[test]
fn cubes_carried_to_the_target_bin_all_count_as_delivered() {
    let ctx = TrialContext::new();
    for trial in 0..4 {
        let r = run(&ctx, &on_six_cubes("robotiq_2f85", Protocol::Pta, 0, trial, &[]));
        let held: u32 = r.round_records.iter().map(|round| round.q).sum();
        assert_eq!(r.q + r.lost, held.min(6), "trial {trial}: {held} carried, {} delivered, {} lost", r.q, r.lost);
        assert_eq!(r.lost, 0, "trial {trial}: {r:?}");
    }
}

#[test]
fn the_same_seed_gives_the_same_record() {
    let ctx = TrialContext::new();
    let s = spec("robotiq_2f85", "cube_m_s", Scenario::Pile, Protocol::Opo, 2, 3);
    let mut a = run(&ctx, &s);
    let mut b = run(&TrialContext::new(), &s);
    a.wall_seconds = 0.0;
    b.wall_seconds = 0.0;
    assert_eq!(a, b);
}

#[test]
fn single_object_picking_succeeds_on_a_surface() {
    assert_opo_successes("robotiq_2f85", 1, &[("cube_m_s", Scenario::Surface, 38)]);
}

/// The Barrett hand's open fingers reach 52 mm past the opening on both sides, fingers 1 and
/// 2 75 mm across, finger 3 25 mm: on six cubes there is room (39 of these 40 when written;
/// the issue asks 95 %, 38 of 40); on the default 12-cube surface it picks where finger 3
/// alone lands beside a neighbour (37 of 40 when written, 94 and 92 of 100 on two other
/// seed sets; 30 of 40 when the planner took both sides as wide). Where every grasp lands a
/// finger on a neighbour, a descent driven on shoved it aside; the force-limited one stops on
/// it, and the fingers close from above: 33 of 40 (89 of 100 on another seed set, 97 driven).
#[test]
fn barrett_single_object_picking_succeeds_on_a_surface() {
    let ctx = TrialContext::new();
    let sparse = (0..40).filter(|&t| run(&ctx, &sparse_pick("barrett_bh8", t, &[])).success).count();
    let default = opo_successes(&ctx, "barrett_bh8", "cube_m_s", Scenario::Surface, 1);
    println!("barrett_bh8 single picks: {sparse}/40 on 6 cubes, {default}/40 on 12");
    assert!(sparse >= 38, "barrett_bh8 picked a single cube_m_s (6 on the surface) in {sparse} of 40 trials");
    assert!(default >= 32, "barrett_bh8 picked a single cube_m_s (12 on the surface) in {default} of 40 trials");
}

/// A cuboid (20 mm high) lying on the default 12-object surface: the Barrett's open fingers
/// hang lower the wider it opens, and the planner now takes the TCP as low as the planned
/// opening lets it (`HandEnvelope::reach_below_at`), so the pads meet the cuboid below its
/// middle. With one allowance for every opening (the fingertips' at 60 mm) they met it above,
/// and it picked 15 of these 40; 38 when written.
#[test]
fn barrett_picks_a_lying_cuboid_from_a_surface() {
    assert_opo_successes("barrett_bh8", 1, &[("cuboid_m_s", Scenario::Surface, 34)]);
}

/// Round objects alone on the default 12-object surface: the Barrett's fingers 1 and 2 stand
/// side by side with their centre lines 50 mm apart, so a 35 mm ball or a lying cylinder
/// centred between them meets only their inner edges; the planner shifts it across the closing
/// axis to be pinched face to face between finger 3 and one of them
/// (`HandEnvelope::pinch_offset`). Centred, cylinders were picked in 23 of these 40 and
/// ellipsoids in 9; 34 and 18 when written.
#[test]
fn barrett_pinches_round_objects_between_finger_3_and_one_of_the_pair() {
    assert_opo_successes("barrett_bh8", 1, &[("cylin_m_s", Scenario::Surface, 30), ("ellip_m_s", Scenario::Surface, 15)]);
}

/// Two round objects in a row meet on the line of their centres; squeezed along another line
/// they slide past each other, so the planner does not turn the closing axis off a round row
/// (it still does for square faces). Pairs of lying cylinders by the Robotiq, 40 trials: from the
/// default 12-object surface 36, from the 30-object pile 31 when written; with the closing axis
/// turned up to 24 degrees as for cubes, 31 and 26. Only the surface is asserted: from the pile
/// most of these rounds now end with a finger on a neighbour (`approach_blocked`, the arm
/// holding at its push force), which says nothing of the squeeze; over five sets of 40 seeds
/// the pile's pairs held in 56 of 200 (`probe trial robotiq_2f85 cylin_m_s pile opo 2 40
/// --seeds S`, S = 1000:7, 5000:13, 9000:17, 2000:3, test; these 40: 9).
#[test]
fn a_parallel_gripper_squeezes_a_row_of_round_objects_along_its_centres() {
    assert_opo_successes("robotiq_2f85", 2, &[("cylin_m_s", Scenario::Surface, 34)]);
}

/// Elongated objects are taken side by side, their long axes across the closing axis, not end
/// to end, where they meet on their narrow ends and buckle out: such a plan is infeasible and
/// ranks below the others. Pairs of ellipsoids by the Robotiq from the default 12-object
/// surface, 40 trials: 36 when written; 30 when a lengthwise plan only cost a little more.
#[test]
fn a_parallel_gripper_takes_elongated_objects_side_by_side() {
    assert_opo_successes("robotiq_2f85", 2, &[("ellip_m_s", Scenario::Surface, 34)]);
}

#[test]
fn a_parallel_gripper_holds_two_far_more_often_than_four() {
    let ctx = TrialContext::new();
    let osr = |p: u32| opo_successes(&ctx, "robotiq_2f85", "cube_m_s", Scenario::Pile, p);
    let (two, four) = (osr(2), osr(4));
    assert!(two >= four + 6, "OSR at p = 2: {two}/40, at p = 4: {four}/40");
}

/// The lab's Barrett routine, selected by `strategy = "barrett_paper"`: recorded as such,
/// reproducible from the seed, and it picks cubes from its tripod pre-grasp (8 of these 20
/// when written: the stepped fingers touch lightly and shove a lone cube about; the
/// force-capped close in the same tripods picks 29 of 40, and the tripod needs room that 6
/// cubes in the default bin seldom leave). With `paper_spread = 0` it closes where the
/// planned grasp would (20 of 20 when written).
#[test]
fn the_lab_barrett_routine_runs_as_its_own_strategy() {
    let ctx = TrialContext::new();
    let picks = |settings: &[SettingValue]| -> Vec<TrialRecord> { (0..20).map(|t| run(&ctx, &sparse_pick("barrett_bh8", t, settings))).collect() };
    let tripod = picks(&[SettingValue::Strategy(StrategyChoice::BarrettPaper)]);
    assert!(tripod.iter().all(|r| r.strategy == "barrett_paper"), "{:?}", tripod.iter().map(|r| &r.strategy).collect::<Vec<_>>());
    let side_by_side = picks(&[SettingValue::Strategy(StrategyChoice::BarrettPaper), SettingValue::PaperSpread(0.0)]);
    let ok = |records: &[TrialRecord]| records.iter().filter(|r| r.success).count();
    println!("barrett_paper single picks: {}/20 from the lab's tripod, {}/20 at spread 0", ok(&tripod), ok(&side_by_side));
    assert!(ok(&tripod) >= 5, "the lab's routine picked a single cube in {} of 20 trials", ok(&tripod));
    assert!(ok(&side_by_side) >= 14, "the lab's routine at spread 0 picked a single cube in {} of 20 trials", ok(&side_by_side));
    let again = run(&ctx, &sparse_pick("barrett_bh8", 3, &[SettingValue::Strategy(StrategyChoice::BarrettPaper)]));
    assert_eq!((again.q, again.t_grasp, again.sim_steps), (tripod[3].q, tripod[3].t_grasp, tripod[3].sim_steps));
}

/// The SoftHand-2 picks by its cluster-and-drag grasp (`strategies::ClusterDrag`), coming
/// down pre-closed so that it fits between the walls. It picked 39 of these 40 when written
/// (and 175 of 180 on other seeds); the issue asks 95 % (38 of 40). On a 12-cube surface it
/// picks 27 of 40 (its hand covers a third of the floor). The test also checks the trial is
/// recorded under the hand's own strategy.
#[test]
fn softhand_single_object_picking_by_cluster_and_drag() {
    let ctx = TrialContext::new();
    let records: Vec<TrialRecord> = (0..40).map(|t| run(&ctx, &sparse_pick("softhand2", t, &[]))).collect();
    assert!(records.iter().all(|r| r.strategy == "cluster_drag"), "{:?}", records.iter().map(|r| &r.strategy).collect::<Vec<_>>());
    let ok = records.iter().filter(|r| r.success).count();
    println!("softhand2 single picks: {ok}/40");
    assert!(ok >= 38, "softhand2 picked a single cube_m_s (6 on the surface) in {ok} of 40 trials");
}

/// Objects that roll are caged from above, the TCP no lower than their top and the pre-closed
/// fingertips clear of the floor (`cluster_drag`'s `cage_height`), not raked along the floor,
/// from which a ball rolls away. On the default 12-object surface the SoftHand-2 picked a
/// single sphere in 29 and an ellipsoid in 24 of these 40 trials when written; with the TCP as
/// low as for cubes, 15 and 9.
#[test]
fn softhand_cages_objects_that_roll() {
    assert_opo_successes("softhand2", 1, &[("sphere_m_s", Scenario::Surface, 24), ("ellip_m_s", Scenario::Surface, 19)]);
}

/// APT and PTA trials record the strategy of their multi-object rounds: the SoftHand-2's own.
#[test]
fn transfer_trials_record_the_hands_strategy() {
    let ctx = TrialContext::new();
    for (hand, expect) in [("softhand2", "cluster_drag"), ("robotiq_2f85", "topdown")] {
        let s = spec_with(hand, "cube_m_s", Scenario::Surface, Protocol::Pta, 0, 0, &[SettingValue::NObjects(3), SettingValue::RoundLimit(1)]);
        let r = run(&ctx, &s);
        assert_eq!(r.strategy, expect, "{hand}");
        assert!(r.rounds <= 1, "{hand}: {} rounds", r.rounds);
    }
}

/// A user's planner runs every round of a trial, single picks included, and the record names
/// it; one that never finds a grasp ends an OPO trial as infeasible.
#[test]
fn a_users_planner_plans_every_round_and_is_recorded() {
    use scenarios::strategies::{GraspPlan, HandEnvelope, Observation, SinglePick, Strategy};
    use std::sync::atomic::{AtomicU32, Ordering};
    use std::sync::Arc;

    /// single-object picking under its own name, counting the plans it is asked for; or,
    /// when it does not `pick`, never finding a grasp
    struct Mine {
        name: &'static str,
        pick: bool,
        calls: Arc<AtomicU32>,
    }
    impl Strategy for Mine {
        fn name(&self) -> &'static str {
            self.name
        }
        fn unsuitable(&self, _hand: &HandEnvelope, _scenario: Scenario) -> Option<String> {
            None
        }
        fn plan(&self, observation: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan> {
            self.calls.fetch_add(1, Ordering::Relaxed);
            (self.pick && p == 1).then(|| SinglePick.plan(observation, hand, 1)).flatten()
        }
    }

    let calls = Arc::new(AtomicU32::new(0));
    let ctx = TrialContext::new().with_planner(Mine { name: "mine", pick: true, calls: calls.clone() });
    let s = spec_with("robotiq_2f85", "cube_m_s", Scenario::Surface, Protocol::Pta, 0, 0, &[SettingValue::NObjects(3)]);
    let r = run(&ctx, &s);
    assert_eq!(r.strategy, "mine");
    // every round asks for as many as remain, up to the Robotiq's two, then down to one
    assert!(r.rounds >= 3, "{r:?}");
    let mut remaining = 3;
    let mut asked = 0;
    for round in &r.round_records {
        asked += remaining.min(2);
        remaining -= round.q;
    }
    assert_eq!(calls.load(Ordering::Relaxed), asked, "{r:?}");
    assert!(r.round_records.iter().all(|x| x.p == 1), "{:?}", r.round_records);

    let none = TrialContext::new().with_planner(Mine { name: "nothing", pick: false, calls: Arc::default() });
    let r = run(&none, &spec("robotiq_2f85", "cube_m_s", Scenario::Surface, Protocol::Opo, 1, 0));
    assert_eq!((r.strategy, r.status), ("nothing", TrialStatus::Infeasible));
}

/// A strategy that asks the hand for what it cannot do (an opening of 0.5 m) is the robot
/// failing: status `hand_error` with the hand's message, counted in the metrics like
/// `infeasible` (N keeps the trial, OSR takes the failure); it is not a divergence.
#[test]
fn an_impossible_hand_command_is_a_hand_error_that_counts_as_a_failure() {
    use scenarios::metrics::{cell_metrics, counts};
    use scenarios::strategies::{GraspPlan, HandEnvelope, Observation, SinglePick, Strategy};

    /// the single pick's plan, opened to half a metre
    struct TooWide;
    impl Strategy for TooWide {
        fn name(&self) -> &'static str {
            "too_wide"
        }
        fn unsuitable(&self, _hand: &HandEnvelope, _scenario: Scenario) -> Option<String> {
            None
        }
        fn plan(&self, observation: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan> {
            SinglePick.plan(observation, hand, p).map(|plan| GraspPlan { opening: 0.5, preshape: 5.0, ..plan })
        }
    }
    let ctx = TrialContext::new().with_planner(TooWide);
    for hand in ["robotiq_2f85", "barrett_bh8", "softhand2"] {
        let mut records = Vec::new();
        for trial in 0..2 {
            let r = run(&ctx, &sparse_pick(hand, trial, &[]));
            assert_eq!(r.status, TrialStatus::HandError, "{hand}: {r:?}");
            assert!(!r.message.is_empty() && r.message.contains(hand), "{hand}: the hand's message: {}", r.message);
            assert!(counts(&r) && !r.success && r.q == 0, "{hand}: {r:?}");
            records.push(r);
        }
        let m = cell_metrics(&records, None);
        assert_eq!((m.n_total, m.excluded), (2, 0), "{hand}: both trials count");
        assert_eq!(m.osr.value, 0.0, "{hand}");
    }
}

/// The descent to a grasp, each `approach`: a direct one reaches the planned depth however
/// hard the pile pushes back; a force-limited one (the default) and a guarded one reach it or
/// end above it, and end above it only where the objects pushed the hand back up with more
/// than the arm's push force (force-limited) or guard force (guarded), and a round of theirs
/// that missed failed in the approach exactly when it ended above. Robotiq pairs from the
/// default 30-cube piles, where fingers do land on cubes: the direct descents there meet far
/// more than the arm's push force (up to 1,400 N in these trials when written).
#[test]
fn a_bounded_descent_ends_above_the_grasp_only_where_the_pile_pushes_back() {
    let ctx = TrialContext::new();
    let arm = scenarios::hands::HandParams::builtin("robotiq_2f85").unwrap();
    let (guard, push) = (arm.guard_force() as f64, arm.push_force() as f64);
    let (mut short_of, mut hardest_direct, mut rounds) = ([0; 3], 0.0f64, 0);
    for trial in 0..6 {
        let mut s = spec("robotiq_2f85", "cube_m_s", Scenario::Pile, Protocol::Opo, 2, trial);
        for (k, approach) in [Approach::Direct, Approach::Limited, Approach::Guarded].into_iter().enumerate() {
            // one descent: the hand closes where the descent ended
            s.params = TrialParams::of(&[SettingValue::Approach(approach), SettingValue::ApproachTries(1)]);
            let r = run(&ctx, &s);
            for round in &r.round_records {
                rounds += 1;
                assert_eq!(round.descents, 1);
                let short = round.grasp_depth - round.z;
                assert!(short > -1e-3, "{approach:?}: the TCP went {:.1} mm below the planned depth", -1e3 * short);
                let blocked = round.failure == scenarios::trial::RoundFailure::ApproachBlocked;
                let bound = match approach {
                    Approach::Direct => {
                        assert!(short < 1e-3, "a direct descent ended {:.1} mm above the planned depth", 1e3 * short);
                        assert!(!blocked || round.approach_force > guard, "approach_blocked without the hand landing: {round:?}");
                        hardest_direct = hardest_direct.max(round.approach_force);
                        continue;
                    }
                    Approach::Limited => push,
                    Approach::Guarded => guard,
                };
                // a bounded descent's round failed in the approach exactly when it missed and
                // the objects had stopped the hand short
                let missed = round.q < round.p;
                assert_eq!(blocked, missed && short > 1e-3, "{approach:?}, {:.1} mm short: {round:?}", 1e3 * short);
                if short > 1e-3 {
                    short_of[k] += 1;
                    assert!(
                        round.approach_force > bound,
                        "{approach:?}: ended {:.1} mm short with only {:.1} N pushing back",
                        1e3 * short,
                        round.approach_force
                    );
                }
            }
        }
    }
    assert_eq!(rounds, 18);
    assert!(hardest_direct > 2.0 * push, "the direct descents met at most {hardest_direct:.0} N");
    assert!(short_of[1] > 0 && short_of[2] > 0, "descents that ended on the pile in 6 trials (force-limited, guarded): {:?}", &short_of[1..]);
}

/// A descent stopped short of its depth backs off and comes down again where the strategy
/// plans from a new look, away from every earlier descent of the round, up to
/// `approach_tries` descents: Robotiq pairs from the default 30-cube piles, where one descent
/// ends on a neighbour in some trials. A round that failed in the approach used every try;
/// every round that came down more than once came down last at least `MISS_RADIUS` (10 mm)
/// from where its single-descent twin stopped, and took longer to approach.
#[test]
fn a_descent_stopped_short_comes_down_again_elsewhere() {
    let ctx = TrialContext::new();
    let (mut stopped, mut retried) = (0, 0);
    for trial in 0..8 {
        let mut s = spec("robotiq_2f85", "cube_m_s", Scenario::Pile, Protocol::Opo, 2, trial);
        s.params = TrialParams::of(&[SettingValue::ApproachTries(1)]);
        let once = run(&ctx, &s).round_records[0].clone();
        s.params = TrialParams::default();
        let tried = run(&ctx, &s).round_records[0].clone();
        assert!((1..=3).contains(&tried.descents), "{tried:?}");
        if tried.failure == scenarios::trial::RoundFailure::ApproachBlocked {
            assert_eq!(tried.descents, 3, "blocked with tries left: {tried:?}");
        }
        let once_short = once.grasp_depth - once.z > 1e-3;
        // the same first look and plan: a first descent that reached its depth is the only one
        assert_eq!(tried.descents > 1, once_short, "single descent {:.1} mm short; {tried:?}", 1e3 * (once.grasp_depth - once.z));
        if once_short {
            stopped += 1;
            let moved = ((tried.plan_x - once.plan_x).powi(2) + (tried.plan_y - once.plan_y).powi(2)).sqrt();
            assert!(moved >= 0.01, "came down again {:.1} mm from where it was stopped", 1e3 * moved);
            assert!(tried.t_approach > once.t_approach, "{} s against {} s", tried.t_approach, once.t_approach);
            retried += (tried.grasp_depth - tried.z <= 1e-3) as u32;
        }
    }
    assert!(stopped > 0 && retried > 0, "of 8 trials, {stopped} first descents stopped short, {retried} later ones reached their depth");
}

/// Coming down again where a descent stopped short is what takes the Robotiq's pairs from
/// the default 30-object piles: over these 40 trials, with one descent and with the default
/// three, cubes held exactly two in 18 and 28 when written, lying cylinders in 15 and 19.
/// Balls did too (22 and 31) until the planner measured a ball's landing on its cap rather
/// than its top (`Crown::Dome`): since, no first descent stops short and both take 40.
#[test]
fn a_parallel_gripper_takes_more_pairs_from_a_pile_when_it_comes_down_again() {
    let ctx = TrialContext::new();
    for (object, gain) in [("cube_m_s", 6), ("cylin_m_s", 3)] {
        let held = |tries: &[SettingValue]| {
            (0..40).filter(|&t| run(&ctx, &spec_with("robotiq_2f85", object, Scenario::Pile, Protocol::Opo, 2, t, tries)).success).count()
        };
        let (once, again) = (held(&[SettingValue::ApproachTries(1)]), held(&[]));
        assert!(again >= once + gain, "{object}: exactly two in {once} of 40 with one descent, {again} with three");
    }
}

/// `hand`'s trial model over a surface scene of one `cube_m_s` (its first trial of a
/// `protocol` cell, target 1): the hand, the settled scene and the model.
fn lone_cube(
    hand: &str,
    protocol: Protocol,
) -> (scenarios::hands::HandParams, std::sync::Arc<scenarios::scenes::SettledScene>, scenarios::protocols::TrialModel) {
    let ctx = TrialContext::new();
    let params = scenarios::hands::HandParams::builtin(hand).unwrap();
    let s = spec_with(hand, "cube_m_s", Scenario::Surface, protocol, 1, 0, &[SettingValue::NObjects(1)]);
    let settings = ctx.settings(&s.params);
    let scene = ctx.scene(&s, &settings).unwrap();
    let model = scenarios::protocols::TrialModel::build(&scene, &params).unwrap();
    (params, scene, model)
}

/// The force-limited descent holds, rather than drives on, once the objects push back with
/// more than the arm's push force. The Robotiq, opened to 20 mm over a lone 35 mm cube, comes
/// down to a depth that would put its pads' lower edges 10 mm into the cube's top face: both
/// pads land on the face, so the descent ends with them on it (the TCP 10 mm above the planned
/// depth) and the cube where it stood. Driven straight down instead, the pads reach the depth
/// through the cube, which cannot sink into the floor, with several times the push force
/// (890 N when written, the cube pushed 4 mm: pressed into the floor and squeezed aside).
#[test]
fn a_force_limited_descent_stops_on_the_cube_it_lands_on() {
    use scenarios::hands::Opening;
    use scenarios::protocols::TrialWorld;
    let (hand, scene, model) = lone_cube("robotiq_2f85", Protocol::Opo);
    let reach = scenarios::strategies::envelope(&hand).reach_below;
    let mut ends = Vec::new();
    for approach in [Approach::Limited, Approach::Direct] {
        let mut ws = Workspace::new();
        let mut world = TrialWorld::new(&model, &scene, &mut ws, 60.0);
        world.approach = approach;
        let cube = world.objects()[0];
        let start = world.state.body_position(world.model(), cube);
        let top = start.z + 0.0175;
        let target = engine::Vec3::new(start.x, start.y, top + reach - 0.010);
        world.hand.open(Opening::Aperture(0.02)).unwrap();
        world.move_tcp(target + engine::Vec3::new(0.0, 0.0, 0.05), 0.0).unwrap();
        world.until_grip(3.0, |g| g != scenarios::hands::Grip::Opening).unwrap();
        let descent = world.descend(target, 0.0).unwrap();
        let moved = (world.state.body_position(world.model(), cube) - start).length();
        ends.push((descent.depth - target.z, moved, descent.force));
    }
    let [(short, moved, most), (direct_short, direct_moved, direct_most)] = ends[..] else { unreachable!() };
    assert!(
        (short - 0.010).abs() < 1.5e-3 && moved < 1e-3 && most > hand.push_force(),
        "force-limited: {:.1} mm short, the cube moved {:.1} mm, {most:.0} N",
        1e3 * short,
        1e3 * moved
    );
    assert!(
        direct_short.abs() < 1e-3 && direct_moved > 0.002 && direct_most > 3.0 * hand.push_force(),
        "direct: {:.1} mm short, the cube moved {:.1} mm, {direct_most:.0} N",
        1e3 * direct_short,
        1e3 * direct_moved
    );
}

/// The carry to the target bin and the way home keep the wrist's yaw: the drop needs no
/// heading, and turned back to 0 on the way over the wrist's turn (1.05 rad/s) outlasted the
/// move. The Barrett, whose grasps are not alike turned half round, stands at 2.5 rad over the
/// source bin, moves over the target bin, opens, and comes home at 2.5 rad; that takes no longer
/// than the same moves without a turn would (the 2.4 s a turn of 2.5 rad back to 0 takes
/// would show).
#[test]
fn the_transfer_keeps_the_wrists_yaw() {
    use scenarios::protocols::{transfer, TrialWorld};
    let (_, scene, model) = lone_cube("barrett_bh8", Protocol::Apt);
    let layout = &model.layout;
    let home = scenarios::protocols::home_pose(layout).0;
    let rim = layout.target.wall_height.max(layout.source.wall_height);
    let mut took = Vec::new();
    for yaw in [0.0f32, 2.5] {
        let mut ws = Workspace::new();
        let mut world = TrialWorld::new(&model, &scene, &mut ws, 60.0);
        world.move_tcp(home, yaw).unwrap();
        let t = transfer(&mut world, layout.target.centre, rim, home).unwrap();
        let (at, rotation) = world.hand.hand().tcp_pose(world.model(), &world.state);
        let stands = scenarios::camera::yaw_of(rotation);
        assert!((stands - yaw).abs() < 1e-3 && (at - home).length() < 1e-3, "at {at} and {stands} rad after the transfer from {yaw} rad");
        took.push(t);
    }
    assert!((took[1] - took[0]).abs() < 0.05, "the transfer took {:.2} s from 0 rad and {:.2} s from 2.5 rad", took[0], took[1]);
}

/// A trial whose scene cannot be built (an object the catalogue does not have, reached past
/// the sweep's checks) is `setup_failed` with the reason in `message`, its strategy column
/// left alone, and it is left out of the metrics.
#[test]
fn a_trial_that_cannot_be_set_up_says_why_and_is_left_out_of_the_metrics() {
    use scenarios::metrics::{cell_metrics, counts};
    let ctx = TrialContext::new();
    let r = run(&ctx, &spec("robotiq_2f85", "cube_xl", Scenario::Pile, Protocol::Opo, 1, 0));
    assert_eq!(r.status, TrialStatus::SetupFailed, "{r:?}");
    assert!(r.message.contains("cube_xl"), "the message names what failed: {}", r.message);
    assert!(!r.strategy.contains("setup"), "the strategy column is not a message: {}", r.strategy);
    assert!(!counts(&r));
    let m = cell_metrics(&[r], None);
    assert_eq!((m.n_total, m.excluded), (0, 1));
}

/// A carried round records what arrived: of the objects held after its hold, those over the
/// floor of the bin it carried them to. APT 3 from a 6-cube surface with the Robotiq: every
/// round delivers at most what it held, and the target bin ends with what the rounds
/// delivered there less what returning rounds took back; an OPO round carries nothing.
#[test]
fn a_carried_round_records_what_it_delivered() {
    let ctx = TrialContext::new();
    for trial in 0..3 {
        let r = run(&ctx, &on_six_cubes("robotiq_2f85", Protocol::Apt, 3, trial, &[]));
        assert_eq!(r.status, TrialStatus::Ok, "trial {trial}: {:?}", r.message);
        assert!(r.round_records.iter().all(|round| round.delivered <= round.q), "trial {trial}: {:?}", r.round_records);
        let delivered: u32 = r.round_records.iter().filter(|round| !round.returning).map(|round| round.delivered).sum();
        let taken_back: u32 = r.round_records.iter().filter(|round| round.returning).map(|round| round.q).sum();
        assert_eq!(
            r.q,
            delivered - taken_back,
            "trial {trial}: {:?}",
            r.round_records.iter().map(|round| (round.q, round.delivered, round.returning)).collect::<Vec<_>>()
        );
        assert!(delivered > 0, "trial {trial}");
    }
    let opo = run(&ctx, &spec("robotiq_2f85", "cube_m_s", Scenario::Surface, Protocol::Opo, 1, 0));
    assert!(opo.round_records.iter().all(|round| round.delivered == 0 && round.q == 1), "{:?}", opo.round_records);
}

/// What the Barrett holds after a round's hold reaches the target bin: it spreads fingers 1
/// and 2 apart as it lets go, so a ball wedged between them falls free. APT 5 from the default
/// 30-sphere piles, 6 trials: all 30 balls held arrive; without the spread, 30 of 35 did
/// (the others rode away with the opening fingers and fell outside the bin).
#[test]
fn the_barrett_lets_go_of_a_ball_wedged_between_fingers_1_and_2() {
    let ctx = TrialContext::new();
    let (mut held, mut delivered) = (0, 0);
    for trial in 0..6 {
        let r = run(&ctx, &spec("barrett_bh8", "sphere_m_s", Scenario::Pile, Protocol::Apt, 5, trial));
        for round in r.round_records.iter().filter(|round| !round.returning) {
            held += round.q;
            delivered += round.delivered;
        }
    }
    assert!(held >= 20 && held - delivered <= 1, "{delivered} of the {held} balls held reached the target bin");
}

/// A single pick whose open hand would strike a bin wall drags its object off the walls
/// first. The Barrett's APT 10 from the default 12-cube surfaces, 4 trials: with the drags
/// every trial delivers its 10, in 42 rounds in all when written; without them
/// (`wall_drags = false`) three of the four end at the round limit, trying again and again
/// the last cubes, left by the walls where its open fingers (they reach 82 mm along the
/// closing axis past a cube's centre) do not fit.
#[test]
fn the_barrett_drags_cubes_off_the_walls_before_picking_them() {
    let ctx = TrialContext::new();
    let trials = |more: &[SettingValue]| -> Vec<TrialRecord> {
        (0..4).map(|t| run(&ctx, &spec_with("barrett_bh8", "cube_m_s", Scenario::Surface, Protocol::Apt, 10, t, more))).collect()
    };
    let dragging = trials(&[]);
    let rounds: u32 = dragging.iter().map(|r| r.rounds).sum();
    let drags = dragging.iter().flat_map(|r| &r.round_records).filter(|round| round.pushes > 0).count();
    let statuses: Vec<_> = dragging.iter().map(|r| (r.status, r.rounds)).collect();
    assert!(dragging.iter().all(|r| r.success) && rounds <= 48 && drags > 0, "with drags: {statuses:?}, {drags} rounds dragged");
    let planned = trials(&[SettingValue::WallDrags(false)]);
    assert!(planned.iter().flat_map(|r| &r.round_records).all(|round| round.pushes == 0));
    let succeeded = planned.iter().filter(|r| r.success).count();
    assert!(succeeded <= 2, "without drags {succeeded} of 4 trials succeeded");
}
