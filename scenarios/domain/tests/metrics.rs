//! The metrics of SPEC section 3 against values worked out by hand.

use scenarios::metrics::{self, cell_metrics, mean_t, objects_to_move, wilson, SopCalibration, TrialOutcome, Z95};
use scenarios::protocols::Counting;
use scenarios::strategies::ObservationKind;
use scenarios::trial::{CellKey, Protocol, RoundFailure, RoundRecord, Scenario, TrialRecord, TrialSpec, TrialStatus};

fn cell(protocol: Protocol, target: u32) -> CellKey {
    CellKey { protocol, hand: "robotiq_2f85".into(), object: "cube_m_s".into(), scenario: Scenario::Pile, target }
}

fn round(p: u32, q: u32, t_opo: f64, t_transfer: f64) -> RoundRecord {
    RoundRecord {
        round: 0,
        p,
        q,
        t_approach: 0.25 * t_opo,
        t_grasp: 0.25 * t_opo,
        t_lift: 0.5 * t_opo,
        t_opo,
        t_transfer,
        x: 0.0,
        y: 0.0,
        z: 0.0,
        yaw: 0.0,
        aperture: 0.0,
        grip_force: 0.0,
        feasible: true,
        pushes: 0,
        returning: false,
        failure: if q == p { RoundFailure::None } else { RoundFailure::TooFew },
        held: (0..q).collect(),
        delivered: if t_transfer > 0.0 { q } else { 0 },
        grasp_depth: 0.0,
        approach_force: 0.0,
        descents: 1,
        plan_x: 0.0,
        plan_y: 0.0,
        plan_yaw: 0.0,
        plan_aperture: 0.0,
        observation: None,
    }
}

/// A trial of `cell` with these rounds; q is the objects picked (OPO: held in the one round;
/// APT, PTA: delivered, the rounds' q summed).
fn trial(cell: &CellKey, i: u32, rounds: Vec<RoundRecord>, success: bool, feasible: bool, status: TrialStatus) -> TrialRecord {
    let q = rounds.iter().map(|r| r.q).sum();
    let t_opo: f64 = rounds.iter().map(|r| r.t_opo).sum();
    let t_transfer: f64 = rounds.iter().map(|r| r.t_transfer).sum();
    TrialRecord {
        spec: TrialSpec {
            trial_id: i as u64,
            cell: cell.clone(),
            trial: i,
            seed: i as u64,
            scene_seed: i as u64,
            params: Default::default(),
            record: Default::default(),
        },
        strategy: "test",
        counting: Counting::Supported,
        observation: ObservationKind::Poses,
        n_objects: 30,
        q,
        success,
        rounds: rounds.len() as u32,
        t_approach: 0.0,
        t_grasp: 0.0,
        t_lift: 0.0,
        t_opo,
        t_transfer,
        t_total: t_opo + t_transfer,
        returned: 0,
        lost: 0,
        feasible,
        status,
        message: String::new(),
        sim_steps: 0,
        wall_seconds: 0.0,
        round_records: rounds,
    }
}

fn opo(cell: &CellKey, i: u32, q: u32, t_opo: f64) -> TrialRecord {
    trial(cell, i, vec![round(cell.target, q, t_opo, 0.0)], q == cell.target, true, TrialStatus::Ok)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn wilson_interval_of_8_in_10() {
    let e = wilson(8, 10, Z95);
    assert_eq!(e.value, 0.8);
    assert!(close(e.lo, 0.4902, 5e-4) && close(e.hi, 0.9433, 5e-4), "{e:?}");
    // the ends behave: 0/10 and 10/10 stay inside [0, 1]
    let none = wilson(0, 10, Z95);
    assert_eq!(none.lo, 0.0);
    assert!(close(none.hi, 0.2775, 5e-4), "{none:?}");
    let all = wilson(10, 10, Z95);
    assert_eq!(all.hi, 1.0);
    assert!(close(all.lo, 0.7225, 5e-4), "{all:?}");
    assert!(!wilson(0, 0, Z95).is_defined());
}

#[test]
fn t_interval_of_one_to_five() {
    // mean 3, s = sqrt(2.5), t_{0.975, 4} = 2.776445: half width 1.963
    let e = mean_t(&[1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_eq!(e.value, 3.0);
    assert!(close(e.lo, 3.0 - 1.963243, 1e-5) && close(e.hi, 3.0 + 1.963243, 1e-5), "{e:?}");
    let one = mean_t(&[2.0]);
    assert_eq!(one.value, 2.0);
    assert!(one.lo.is_nan());
}

#[test]
fn k_is_the_objects_to_move() {
    assert_eq!(objects_to_move(Protocol::Opo, 3, 30), 3);
    assert_eq!(objects_to_move(Protocol::Apt, 5, 12), 5);
    assert_eq!(objects_to_move(Protocol::Pta, 0, 12), 12);
    // a trial's k does not depend on what it picked
    let r = trial(&cell(Protocol::Apt, 5), 0, vec![round(3, 1, 6.0, 6.0)], false, true, TrialStatus::RoundLimit);
    assert_eq!((r.q, TrialOutcome::of(&r).k()), (1, 5));
}

#[test]
fn pa_osr_ar_of_an_opo_cell() {
    let c = cell(Protocol::Opo, 2);
    // q = 2, 2, 1, 3, 0: squared errors 0, 0, 1, 1, 4 -> PA = sqrt(6 / 5)
    let mut records: Vec<TrialRecord> = [2, 2, 1, 3, 0].iter().enumerate().map(|(i, &q)| opo(&c, i as u32, q, 6.0)).collect();
    records[4].feasible = false;
    let m = cell_metrics(&records, None);
    assert_eq!(m.n_total, 5);
    assert!(close(m.pa.value, (6.0f64 / 5.0).sqrt(), 1e-12), "{:?}", m.pa);
    assert!(m.pa.lo <= m.pa.value && m.pa.value <= m.pa.hi);
    assert_eq!(m.osr.value, 0.4);
    assert_eq!(m.osr, wilson(2, 5, Z95));
    assert_eq!(m.ar.value, 0.8);
    // CGPU_s: one round per trial for k = p = 2 objects, whatever was held
    assert!(close(m.cgpu_s.value, 0.5, 1e-12), "{:?}", m.cgpu_s);
    // no calibration: the timed forms are undefined
    assert!(!m.cgpu.is_defined() && !m.cgpu_a.is_defined());
    // with one, an OPO cell's timed forms both compare with t_SOG: rounds of 6 s for 2
    // objects at t_SOG 5 s
    let m = cell_metrics(&records, Some(&SopCalibration::exact(5.0, 10.0)));
    assert!(close(m.cgpu_a.value, 6.0 / (2.0 * 5.0), 1e-12), "{:?}", m.cgpu_a);
    assert_eq!(m.cgpu.value, m.cgpu_a.value);
    // lambda_ao = (6 - 5) / 5
    assert!(close(m.lambda_ao, 0.2, 1e-12), "{}", m.lambda_ao);
}

#[test]
fn five_objects_in_two_rounds_is_two_fifths() {
    // SPEC section 3: APT, 5 objects in 2 rounds -> CGPU_s = 2/5
    let c = cell(Protocol::Apt, 5);
    let r = trial(&c, 0, vec![round(3, 3, 6.0, 6.0), round(2, 2, 6.0, 6.0)], true, true, TrialStatus::Ok);
    let m = cell_metrics(std::slice::from_ref(&r), None);
    assert_eq!(m.cgpu_s.value, 0.4);
    // a second trial that took 3 rounds: mean of 2/5 and 3/5
    let r2 = trial(&c, 1, vec![round(3, 2, 6.0, 6.0), round(3, 2, 6.0, 6.0), round(1, 1, 6.0, 6.0)], true, true, TrialStatus::Ok);
    assert_eq!(cell_metrics(&[r.clone(), r2], None).cgpu_s.value, 0.5);
    // a trial that delivered only 1 of the 5 in 4 rounds still divides by k = 5
    let r3 = trial(&c, 2, (0..4).map(|i| round(2, (i == 0) as u32, 6.0, 6.0)).collect(), false, true, TrialStatus::RoundLimit);
    assert!(close(cell_metrics(&[r, r3], None).cgpu_s.value, 0.6, 1e-12));
}

#[test]
fn the_timed_cgpu_forms() {
    // 5 objects in 2 rounds of t_OPO 6 s and t_transfer 6 s: t_APT = 24 s; t_sopt 10 s,
    // t_SOG 5 s
    let c = cell(Protocol::Apt, 5);
    let r = trial(&c, 0, vec![round(3, 3, 6.0, 6.0), round(2, 2, 6.0, 6.0)], true, true, TrialStatus::Ok);
    let cal = SopCalibration::exact(5.0, 10.0);
    let m = cell_metrics(std::slice::from_ref(&r), Some(&cal));
    // timed: 24 / (5 * 10)
    assert!(close(m.cgpu.value, 0.48, 1e-12), "{:?}", m.cgpu);
    // overhead: lambda_o = (12 - 10) / 10 = 0.2, and (1 + lambda_o) CGPU_s = 1.2 * 0.4 is the
    // timed form
    assert!(close(m.lambda_o, 0.2, 1e-12), "{}", m.lambda_o);
    assert!(close((1.0 + m.lambda_o) * m.cgpu_s.value, m.cgpu.value, 1e-12));
    // adjusted: lambda_ao = (6 - 5) / 5 = 0.2 -> 1.2 * 0.4
    assert!(close(m.lambda_ao, 0.2, 1e-12));
    assert!(close(m.cgpu_a.value, 0.48, 1e-12));
    // one trial: no t interval
    assert!(m.cgpu_a.lo.is_nan() && m.cgpu_a.hi.is_nan());
    // a perfect single-object picker scores 1 on every form
    let sop = trial(&cell(Protocol::Apt, 3), 0, (0..3).map(|_| round(1, 1, 5.0, 5.0)).collect(), true, true, TrialStatus::Ok);
    let m = cell_metrics(&[sop], Some(&cal));
    assert!(close(m.cgpu_s.value, 1.0, 1e-12) && close(m.cgpu.value, 1.0, 1e-12) && close(m.cgpu_a.value, 1.0, 1e-12), "{m:?}");
    // the timed forms divide by the calibration given, not by anything of the cell
    let m2 = cell_metrics(&[r], Some(&SopCalibration::exact(2.5, 20.0)));
    assert!(close(m2.cgpu.value, 0.24, 1e-12) && close(m2.cgpu_a.value, 0.96, 1e-12), "{m2:?}");
}

#[test]
fn calibration_from_sop_records() {
    let apt = cell(Protocol::Apt, 1);
    let opo1 = cell(Protocol::Opo, 1);
    let records = vec![
        // a miss, then a pick: the trial's whole time is its single pick and transfer
        trial(&apt, 0, vec![round(1, 0, 4.0, 5.0), round(1, 1, 6.0, 5.0)], true, true, TrialStatus::Ok),
        trial(&apt, 1, vec![round(1, 1, 5.0, 5.0)], true, true, TrialStatus::Ok),
        // left out: a diverged trial says nothing about the hand
        trial(&apt, 2, vec![round(1, 1, 100.0, 100.0)], false, true, TrialStatus::Diverged),
        opo(&opo1, 0, 1, 4.0),
        opo(&opo1, 1, 1, 6.0),
        // not a calibration cell: ignored
        trial(&cell(Protocol::Apt, 3), 0, vec![round(1, 1, 50.0, 50.0)], false, true, TrialStatus::Ok),
        opo(&cell(Protocol::Opo, 2), 0, 2, 50.0),
    ];
    let cal = SopCalibration::from_records(&records);
    // t_sopt: mean t_total of the APT 1 trials, (20 + 10) / 2
    assert_eq!((cal.t_sopt.value, cal.t_sopt.n), (15.0, 2));
    // t_SOG: mean t_opo of the OPO p = 1 trials
    assert_eq!((cal.t_sog.value, cal.t_sog.n), (5.0, 2));
    assert!(cal.t_sog.lo < 5.0 && cal.t_sog.hi > 5.0);
    // without APT 1 trials t_sopt is undefined
    let cal = SopCalibration::from_records(&records[3..5]);
    assert_eq!(cal.t_sog.value, 5.0);
    assert!(!cal.t_sopt.is_defined());
}

#[test]
fn skipped_and_diverged_trials_do_not_count() {
    let c = cell(Protocol::Opo, 2);
    let mut records: Vec<TrialRecord> = (0..4).map(|i| opo(&c, i, 2, 6.0)).collect();
    records.push(trial(&c, 4, vec![round(2, 0, 6.0, 0.0)], false, true, TrialStatus::Diverged));
    records.push(trial(&c, 5, vec![], false, false, TrialStatus::Skipped));
    // a round-limit or infeasible trial is an outcome, and counts
    records.push(trial(&c, 6, vec![round(2, 0, 6.0, 0.0)], false, false, TrialStatus::Infeasible));
    let m = cell_metrics(&records, None);
    assert_eq!((m.n_total, m.excluded), (5, 2));
    assert_eq!(m.osr.value, 0.8);
    assert!(close(m.pa.value, (4.0f64 / 5.0).sqrt(), 1e-12));
}

#[test]
fn intervals_cover_the_value_and_do_not_depend_on_the_order() {
    let c = cell(Protocol::Opo, 3);
    let records: Vec<TrialRecord> = (0..40).map(|i| opo(&c, i, [3, 2, 3, 4, 1][i as usize % 5], 5.0 + (i % 7) as f64 * 0.37)).collect();
    let cal = SopCalibration::exact(4.0, 9.0);
    let a = cell_metrics(&records, Some(&cal));
    for e in [a.pa, a.cgpu, a.cgpu_a, a.t_opo, a.osr] {
        assert!(e.lo < e.value && e.value < e.hi, "{e:?}");
    }
    // every OPO trial is one round for k = 3: CGPU_s is 1/3 with no spread
    assert!(close(a.cgpu_s.value, 1.0 / 3.0, 1e-15) && close(a.cgpu_s.lo, a.cgpu_s.hi, 1e-15), "{:?}", a.cgpu_s);
    // the t interval of the mean t_opo by hand
    let t: Vec<f64> = records.iter().map(|r| r.t_opo).collect();
    let mean = t.iter().sum::<f64>() / 40.0;
    let sd = (t.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 39.0).sqrt();
    let half = 2.022_690_901 * sd / 40f64.sqrt();
    assert!(close(a.t_opo.value, mean, 1e-12) && close(a.t_opo.hi - a.t_opo.value, half, 1e-8), "{:?} vs {mean} +- {half}", a.t_opo);
    // the same trials in another order: bitwise the same metrics (a sharded dataset relies on it)
    let mut shuffled = records.clone();
    shuffled.reverse();
    shuffled.swap(3, 17);
    let b = cell_metrics(&shuffled, Some(&cal));
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}

#[test]
fn pta_measures_against_the_objects_in_the_scene() {
    let c = cell(Protocol::Pta, 0);
    // 3 objects emptied in 2 rounds: PA 0, CGPU_s 2/3
    let mut r = trial(&c, 0, vec![round(2, 2, 6.0, 6.0), round(2, 1, 6.0, 6.0)], true, true, TrialStatus::Ok);
    r.n_objects = 3;
    let m = cell_metrics(std::slice::from_ref(&r), None);
    assert_eq!(m.pa.value, 0.0);
    assert!(close(m.cgpu_s.value, 2.0 / 3.0, 1e-12));
    // one of 4 lost: PA sqrt((0 + 1) / 2), CGPU_s the mean of 2/3 and 2/4
    let mut lost = trial(&c, 1, vec![round(2, 2, 6.0, 6.0), round(2, 1, 6.0, 6.0)], false, true, TrialStatus::ObjectsLost);
    lost.n_objects = 4;
    let m = cell_metrics(&[r, lost], None);
    assert!(close(m.pa.value, 0.5f64.sqrt(), 1e-12), "{:?}", m.pa);
    assert!(close(m.cgpu_s.value, (2.0 / 3.0 + 0.5) / 2.0, 1e-12), "{:?}", m.cgpu_s);
}

#[test]
fn round_pa_measures_each_round_against_its_own_target() {
    let rounds = [round(3, 3, 1.0, 0.0), round(3, 1, 1.0, 0.0), round(1, 1, 1.0, 0.0), round(2, 4, 1.0, 0.0)];
    let refs: Vec<&RoundRecord> = rounds.iter().collect();
    // errors 0, 2, 0, 2: sqrt(8 / 4)
    assert!(close(metrics::round_pa(&refs), 2f64.sqrt(), 1e-12));
}
