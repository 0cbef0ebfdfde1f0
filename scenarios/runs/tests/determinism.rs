//! A trial's record is a pure function of the sweep file and the trial id: the same rows for
//! any thread count, any sharding, any scene-cache size (evictions included), and when every
//! trial runs alone in a fresh context and workspace. Real physics, every hand, every round
//! shape, both scenarios, every protocol.

mod sweep_support;

use std::path::Path;

use engine::Workspace;
use runs::sweep::{NoProgress, RunOptions, Shard, SkippedCell, Sweep, SweepError, TrialRunner};
use runs::ProtocolRunner;
use scenarios::protocols::TrialContext;
use scenarios::trial::{TrialRecord, TrialSpec};
use sweep_support::{assert_same, read_table, scratch};

/// Every hand, cubes, cylinders, cones, ellipsoids and spheres, piles and surfaces, OPO, APT
/// and PTA; small scenes and few rounds to stay quick.
const MIXED: &str = r#"
name = "mixed"
seed = 13
trials = 1
calibrate = false
hands = ["robotiq_2f85", "barrett_bh8", "softhand2"]
objects = ["cube_m_s", "cylin_m_s", "cone_m_s", "ellip_m_s", "sphere_m_s"]
scenarios = ["pile", "surface"]
[[protocol]]
kind = "opo"
targets = [2]
[[protocol]]
kind = "apt"
targets = [2]
[[protocol]]
kind = "pta"
[overrides]
n_objects = 4
round_limit = 2
"#;

/// Runs each trial in a context and workspace of its own: nothing can leak between trials.
struct Alone;

impl TrialRunner for Alone {
    type Worker = ();
    fn worker(&self) {}
    fn run(&self, spec: &TrialSpec, _: &mut ()) -> TrialRecord {
        TrialContext::new().run(spec, &mut Workspace::new())
    }
    fn validate(&self, sweep: &Sweep) -> Result<Vec<SkippedCell>, SweepError> {
        ProtocolRunner::new().validate(sweep)
    }
    fn name(&self) -> &str {
        "protocols"
    }
}

fn run<R: TrialRunner>(sweep: &Sweep, runner: &R, out: &Path, threads: usize, shard: Shard) {
    let options = RunOptions { threads: Some(threads), shard, part_trials: 5, ..RunOptions::new(out) };
    runs::run_sweep(sweep, runner, &options, &mut NoProgress).expect("the sweep runs");
}

#[test]
fn threads_shards_cache_evictions_and_lone_trials_give_identical_rows() {
    let sweep = Sweep::from_toml("mixed.toml", MIXED).unwrap();
    let dirs = [scratch("det-one"), scratch("det-two-small-cache"), scratch("det-shards"), scratch("det-alone")];

    run(&sweep, &ProtocolRunner::new(), &dirs[0], 1, Shard::ALL);
    // two scenes cached at most: settled scenes are evicted and settled again mid-sweep
    let small = ProtocolRunner { context: TrialContext::new().with_scene_cache(2) };
    run(&sweep, &small, &dirs[1], 2, Shard::ALL);
    for k in [2, 0, 1] {
        run(&sweep, &ProtocolRunner::new(), &dirs[2], 2, Shard { k, n: 3 });
    }
    run(&sweep, &Alone, &dirs[3], 2, Shard::ALL);

    let reference = (read_table(&dirs[0], "trials"), read_table(&dirs[0], "rounds"));
    let statuses = reference.0.column("status");
    assert_eq!(statuses.len(), 90, "3 hands x 5 objects x 2 scenarios x 3 protocols");
    let count = |status: &str| statuses.iter().filter(|s| **s == status).count();
    assert_eq!(count("skipped"), 15, "softhand2's pile cells, and nothing else, are skipped: {statuses:?}");
    assert_eq!(count("diverged") + count("setup_failed") + count("hand_error"), 0, "{statuses:?}");
    assert!(reference.1.rows.len() >= 75, "every run trial has at least one round: {}", reference.1.rows.len());
    // every round says why it missed, and what it held: q objects of the scene
    let trials = &reference.0;
    let n_objects: std::collections::BTreeMap<&str, u32> =
        trials.column("trial_id").into_iter().zip(trials.column("n_objects")).map(|(id, n)| (id, n.parse().unwrap())).collect();
    let protocol: std::collections::BTreeMap<&str, &str> = trials.column("trial_id").into_iter().zip(trials.column("protocol")).collect();
    let rounds = &reference.1;
    let (ids, ps, qs, failures, held) = (rounds.column("trial_id"), rounds.column("p"), rounds.column("q"), rounds.column("failure"), rounds.column("held"));
    let delivered = rounds.column("delivered");
    for i in 0..ids.len() {
        let (p, q): (u32, u32) = (ps[i].parse().unwrap(), qs[i].parse().unwrap());
        // a carried round delivers at most what it held; an OPO round carries nothing
        let arrived: u32 = delivered[i].parse().unwrap();
        assert!(arrived <= q && (protocol[ids[i]] != "opo" || arrived == 0), "round {i} of a {} trial: q {q}, delivered {arrived}", protocol[ids[i]]);
        let objects: Vec<u32> = held[i].trim_matches(['[', ']']).split(", ").filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect();
        assert_eq!(objects.len() as u32, q, "round {i}: held {objects:?} against q = {q}");
        assert!(objects.iter().all(|&o| o < n_objects[ids[i]]), "round {i}: held {objects:?} of {} objects", n_objects[ids[i]]);
        assert_eq!(failures[i] == "none", q == p, "round {i}: p {p}, q {q}, failure {}", failures[i]);
        assert_eq!(failures[i] == "extra_objects", q > p, "round {i}: p {p}, q {q}, failure {}", failures[i]);
    }
    for (dir, what) in dirs[1..].iter().zip(["--threads 2 with a 2-scene cache", "3 shards", "every trial alone"]) {
        assert_same(&reference.0, &read_table(dir, "trials"), &format!("trials: --threads 1 against {what}"));
        assert_same(&reference.1, &read_table(dir, "rounds"), &format!("rounds: --threads 1 against {what}"));
    }
}
