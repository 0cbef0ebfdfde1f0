//! TEST-ONLY: a trial runner that simulates nothing. It makes a plausible, internally consistent
//! record (phase times that add up, APT excess returned, PTA losses) from the trial's seed
//! alone, in microseconds, so the sweep machinery (scheduling, sharding, resume, tables, the
//! Python readers in CI) can be tested fast and deterministically. Its records say
//! `strategy = "fake"` (or `"placeholder"`) and the files' `mogbench.runner` metadata names it.
//!
//! Test support, outside every library: the runs crate's tests use it, and the `mog-fake`
//! binary (`scenarios/cli/tests/support/mog_fake.rs`, `mog` with this runner, for the command
//! line's end-to-end tests and CI's table checks) includes it. Its numbers mean nothing.

use std::time::{Duration, Instant};

use runs::sweep::{check_sweep, default_n_objects, SkippedCell, Sweep, SweepError, TrialRunner};
use scenarios::hands::HandParams;
use scenarios::rng::Rng;
use scenarios::strategies::{default_for, envelope};
use scenarios::trial::{Protocol, RoundFailure, RoundRecord, TrialRecord, TrialSpec, TrialStatus};

/// rounds after which APT and PTA give up with `round_limit`
const ROUND_LIMIT: u32 = 40;

pub struct FakeRunner {
    /// wall time each trial sleeps
    pub sleep: Duration,
    /// `fake` or `placeholder`: the strategy and runner name recorded
    pub label: &'static str,
}

impl FakeRunner {
    pub fn new(label: &'static str, sleep: Duration) -> Self {
        FakeRunner { sleep, label }
    }
}

/// The fake worker's scratch: reused round buffer (standing in for an engine workspace).
#[derive(Default)]
pub struct FakeWorker {
    rounds: Vec<RoundRecord>,
}

impl TrialRunner for FakeRunner {
    type Worker = FakeWorker;

    fn worker(&self) -> FakeWorker {
        FakeWorker::default()
    }

    fn run(&self, spec: &TrialSpec, worker: &mut FakeWorker) -> TrialRecord {
        let started = Instant::now();
        if !self.sleep.is_zero() {
            std::thread::sleep(self.sleep);
        }
        let mut record = fake_record(spec, self.label, &mut worker.rounds);
        record.wall_seconds = started.elapsed().as_secs_f64();
        record
    }

    /// The sweep's checks, and the cells a hand's baseline is not for skipped, as the
    /// protocol runner skips them (SPEC section 6: SoftHand-2 on surfaces only).
    fn validate(&self, sweep: &Sweep) -> Result<Vec<SkippedCell>, SweepError> {
        check_sweep(sweep)?;
        let cells = sweep.cells().into_iter().filter(|c| c.variant == 0);
        Ok(cells
            .filter_map(|c| {
                let env = envelope(&HandParams::builtin(&c.key.hand).ok()?);
                let reason = default_for(&env, c.key.target.max(1)).unsuitable(&env, c.key.scenario)?;
                Some(SkippedCell { cell: c.key, reason, variant: None })
            })
            .collect())
    }

    fn synthetic(&self) -> bool {
        true
    }

    fn name(&self) -> &str {
        self.label
    }
}

/// A record made from the spec's seed alone (`wall_seconds` zero).
pub fn fake_record(spec: &TrialSpec, label: &'static str, rounds: &mut Vec<RoundRecord>) -> TrialRecord {
    let mut rng = Rng::new(spec.seed);
    let key = &spec.cell;
    let n_objects = spec.params.scene.n_objects.unwrap_or_else(|| default_n_objects(&key.object, key.scenario, key.protocol, key.target, &spec.params.scene));
    rounds.clear();

    // one OPO round aiming at p: usually p, sometimes one off
    let round = |rng: &mut Rng, p: u32, available: u32, transfer: bool, returning: bool| {
        let u = rng.f64();
        let q = if u < 0.7 || p == 0 {
            p
        } else if u < 0.85 {
            p - 1
        } else {
            p + 1
        }
        .min(available);
        let (t_approach, t_grasp, t_lift) = (rng.range_f64(1.0, 2.0), rng.range_f64(0.5, 1.5), rng.range_f64(0.5, 1.0));
        let (x, y) = (rng.range_f64(-0.1, 0.1), rng.range_f64(-0.1, 0.1));
        let z = rng.range_f64(0.02, 0.08);
        let (yaw, aperture) = (rng.range_f64(-std::f64::consts::PI, std::f64::consts::PI), rng.range_f64(0.02, 0.085));
        RoundRecord {
            round: 0,
            p,
            q,
            t_approach,
            t_grasp,
            t_lift,
            t_opo: t_approach + t_grasp + t_lift,
            t_transfer: if transfer { rng.range_f64(2.0, 3.0) } else { 0.0 },
            x,
            y,
            z,
            yaw,
            aperture,
            grip_force: rng.range_f64(10.0, 40.0),
            feasible: rng.f64() < 0.9,
            pushes: 0,
            returning,
            failure: match q.cmp(&p) {
                std::cmp::Ordering::Equal => RoundFailure::None,
                std::cmp::Ordering::Greater => RoundFailure::ExtraObjects,
                std::cmp::Ordering::Less => RoundFailure::TooFew,
            },
            held: (0..q).collect(),
            // a carried round drops one of its objects in the transfer when it grasped right of
            // the bin's middle
            delivered: if transfer { q - (q > 0 && x > 0.05) as u32 } else { 0 },
            grasp_depth: z,
            approach_force: 0.0,
            descents: 1,
            plan_x: x,
            plan_y: y,
            plan_yaw: yaw,
            plan_aperture: aperture,
            observation: None,
        }
    };

    let (mut q, mut returned, mut lost, mut status) = (0u32, 0u32, 0u32, TrialStatus::Ok);
    match key.protocol {
        Protocol::Opo => {
            let r = round(&mut rng, key.target, n_objects, false, false);
            q = r.q;
            rounds.push(r);
            if rng.f64() < 0.01 {
                status = TrialStatus::Diverged;
            }
        }
        Protocol::Apt => {
            // deliver until exactly the target is in the target bin, returning any excess
            let mut source = n_objects;
            while q != key.target {
                if rounds.len() as u32 == ROUND_LIMIT {
                    status = TrialStatus::RoundLimit;
                    break;
                }
                let r = if q < key.target {
                    let r = round(&mut rng, (key.target - q).min(3), source, true, false);
                    (q, source) = (q + r.q, source - r.q);
                    r
                } else {
                    let r = round(&mut rng, q - key.target, q, true, true);
                    (q, source, returned) = (q - r.q, source + r.q, returned + r.q);
                    r
                };
                rounds.push(r);
            }
        }
        Protocol::Pta => {
            let mut source = n_objects;
            while source > 0 {
                if rounds.len() as u32 == ROUND_LIMIT {
                    status = TrialStatus::RoundLimit;
                    break;
                }
                let r = round(&mut rng, source.min(3), source, true, false);
                let fell = u32::from(source > r.q && rng.f64() < 0.03);
                (q, source, lost) = (q + r.q, source - r.q - fell, lost + fell);
                rounds.push(r);
            }
            if status == TrialStatus::Ok && lost > 0 {
                status = TrialStatus::ObjectsLost;
            }
        }
    }
    for (i, r) in rounds.iter_mut().enumerate() {
        r.round = i as u32;
    }

    let sum = |f: fn(&RoundRecord) -> f64| rounds.iter().map(f).sum::<f64>();
    let (t_approach, t_grasp, t_lift, t_opo, t_transfer) =
        (sum(|r| r.t_approach), sum(|r| r.t_grasp), sum(|r| r.t_lift), sum(|r| r.t_opo), sum(|r| r.t_transfer));
    let success = match key.protocol {
        Protocol::Opo | Protocol::Apt => q == key.target && status == TrialStatus::Ok,
        Protocol::Pta => status == TrialStatus::Ok,
    };
    TrialRecord {
        spec: spec.clone(),
        strategy: label,
        counting: spec.params.counting(),
        observation: spec.params.observation(),
        n_objects,
        q,
        success,
        rounds: rounds.len() as u32,
        t_approach,
        t_grasp,
        t_lift,
        t_opo,
        t_transfer,
        t_total: t_opo + t_transfer,
        returned,
        lost,
        feasible: rounds.first().is_some_and(|r| r.feasible),
        status,
        message: if status == TrialStatus::Diverged { "fake divergence".into() } else { String::new() },
        // the 3 s hold of every round at 2 ms steps
        sim_steps: ((t_opo + t_transfer + 3.0 * rounds.len() as f64) / 0.002) as u64,
        wall_seconds: 0.0,
        round_records: rounds.clone(),
    }
}
