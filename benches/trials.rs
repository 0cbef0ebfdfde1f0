//! Trial throughput of the protocols (issues 4 and 17).
//!
//! `cargo bench --bench trials -- [--trials N] [--hands LIST]`: for each hand, an OPO p = 2
//! cell (pile; surface for `softhand2`, whose baseline is for surfaces), an APT 5 and a PTA
//! cell of 6 objects (surfaces) on `cube_m_s`: trials per second and simulated seconds per
//! wall second on one thread and on every core, and where the one-thread wall time went
//! (setup: settling a scene the first time it is met and building the model; the hand
//! controller; the engine's stages; observing; planning).
//!
//! `cargo bench --bench trials -- --project-paper [--sample-trials N] [--slice K]`: the `paper`
//! preset's projected time on this machine from a sample of its cells (every hand, scenario,
//! protocol and target, one medium object per shape standing for its three sizes), also in
//! units of a fixed engine workload run beside it (`pace`), which compares across sittings
//! where the hours move with the machine's load; and, with `--slice K`, a real run of the
//! preset's shard 0/K beside that slice's projection.
//!
//! Figures are printed, never asserted.

use std::collections::BTreeMap;
use std::time::Instant;

use engine::Workspace;
use rayon::prelude::*;
use runs::sweep::{eta, presets, NoProgress, Plan, RunOptions, Shard, TrialRunner};
use scenarios::bench_scenes::{build_model, BenchScene};
use scenarios::hands::HandParams;
use scenarios::params::{SettingValue, TrialParams};
use scenarios::protocols::{Phase, PhaseTimes, TrialContext};
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialSpec};

fn specs(hand: &str, protocol: Protocol, scenario: Scenario, target: u32, trials: u32, params: &TrialParams) -> Vec<TrialSpec> {
    (0..trials)
        .map(|trial| TrialSpec {
            trial_id: trial as u64,
            cell: CellKey { protocol, hand: hand.into(), object: "cube_m_s".into(), scenario, target },
            trial,
            seed: 99 + trial as u64,
            scene_seed: scene_seed(5, "cube_m_s", scenario, trial),
            params: params.clone(),
            record: Default::default(),
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    if args.iter().any(|a| a == "--project-paper") {
        let sample_trials = value("--sample-trials").and_then(|v| v.parse().ok()).unwrap_or(1);
        let slice = value("--slice").and_then(|v| v.parse().ok()).unwrap_or(0);
        project_paper(sample_trials, slice);
        return;
    }
    let trials: u32 = value("--trials").and_then(|v| v.parse().ok()).unwrap_or(8);
    let hands: Vec<String> = value("--hands")
        .map(|v| v.split(',').map(String::from).collect())
        .unwrap_or_else(|| vec!["robotiq_2f85".into(), "barrett_bh8".into(), "softhand2".into()]);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("trials benchmark: cube_m_s, {trials} trials per cell, threads 1 and {cores}; wall-time split of the 1-thread run");
    println!(
        "{:<13} {:<15} {:>6} {:>7} {:>7} {:>7} {:>7} | {:>5} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}",
        "hand", "cell", "sim s", "trial/s", "trial/s", "sim/s", "sim/s", "setup", "ctrl", "coll", "prep", "solve", "fin", "obs", "plan", "other"
    );
    println!("{:<13} {:<15} {:>6} {:>7} {:>7} {:>7} {:>7} |", "", "", "/trial", "1 thr", "all", "1 thr", "/core");
    let (none, few) = (TrialParams::default(), TrialParams::of(&[SettingValue::NObjects(6)]));
    let cells: [(&str, Protocol, Scenario, u32, &TrialParams); 3] = [
        ("opo p=2 pile", Protocol::Opo, Scenario::Pile, 2, &none),
        ("apt 5 surface", Protocol::Apt, Scenario::Surface, 5, &none),
        ("pta surface n6", Protocol::Pta, Scenario::Surface, 0, &few),
    ];
    let mut phase_lines = Vec::new();
    for hand in &hands {
        if let Err(e) = HandParams::builtin(hand) {
            println!("{hand:<13} skipped: {e}");
            continue;
        }
        for (label, protocol, scenario, target, params) in cells {
            // the softhand2 baseline is for surfaces (SPEC 6): its OPO cell runs on one
            let (label, scenario) = if hand == "softhand2" && scenario == Scenario::Pile { ("opo p=2 surface", Scenario::Surface) } else { (label, scenario) };
            let list = specs(hand, protocol, scenario, target, trials, params);
            // one thread, fresh caches: settling counts, as in a sweep's first pass
            let ctx = TrialContext::new();
            let mut ws = Workspace::new();
            ws.timing = true;
            let start = Instant::now();
            let mut total = PhaseTimes::default();
            let mut sim = 0.0;
            for s in &list {
                let (r, p) = ctx.run_profiled(s, &mut ws);
                sim += r.sim_steps as f64 * 0.002;
                total.add(&p);
            }
            let wall_one = start.elapsed().as_secs_f64();
            // all cores, fresh caches, no stage timing
            let ctx = TrialContext::new();
            let start = Instant::now();
            let _: Vec<_> = list.par_iter().map_init(Workspace::new, |ws, s| ctx.run(s, ws)).collect();
            let wall_all = start.elapsed().as_secs_f64();
            let n = list.len() as f64;
            // counting the objects in the hand, moving the arm, the protocol's own bookkeeping
            let other = wall_one - total.settle - total.controller - total.physics.total() - total.observe - total.plan;
            let pct = |x: f64| 100.0 * x / wall_one;
            println!(
                "{hand:<13} {label:<15} {:>6.1} {:>7.2} {:>7.2} {:>7.1} {:>7.1} | {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}%",
                sim / n,
                n / wall_one,
                n / wall_all,
                sim / wall_one,
                sim / wall_all / cores as f64,
                pct(total.settle),
                pct(total.controller),
                pct(total.physics.collide),
                pct(total.physics.prepare),
                pct(total.physics.solve),
                pct(total.physics.finish),
                pct(total.observe),
                pct(total.plan),
                pct(other),
            );
            let phase = |p: Phase| pct(total.phases[p as usize]);
            phase_lines.push(format!(
                "{hand:<13} {label:<15} approach {:>4.0}%  grasp {:>4.0}%  lift {:>4.0}%  hold {:>4.0}%  transfer {:>4.0}%",
                phase(Phase::Approach),
                phase(Phase::Grasp),
                phase(Phase::Lift),
                phase(Phase::Hold),
                phase(Phase::Transfer)
            ));
        }
    }
    println!("\nstepping by protocol phase (share of the 1-thread wall time):");
    for l in phase_lines {
        println!("{l}");
    }
}

/// A cell's cost group: hand, scenario, protocol, target and shape family.
fn group(key: &CellKey) -> (String, &'static str, &'static str, u32, String) {
    (key.hand.clone(), key.scenario.name(), key.protocol.name(), key.target, eta::family(&key.object).to_string())
}

fn project_paper(sample_trials: u32, slice: u64) {
    let sweep = presets::preset("paper").expect("the paper preset reads");
    let runner = runs::ProtocolRunner::new();
    let skipped = runner.validate(&sweep).expect("the paper preset validates");
    let plan = Plan::new(&sweep, &skipped);
    let threads = rayon::current_num_threads();
    let sample_trials = sample_trials.clamp(1, plan.trials);
    // the sample: every cell of the medium objects that runs, its first trials
    let sample: Vec<u64> = plan
        .cells
        .iter()
        .enumerate()
        .filter(|(i, c)| plan.skipped[*i].is_none() && c.key.object.contains("_m_"))
        .flat_map(|(i, _)| (0..sample_trials as u64).map(move |t| i as u64 * plan.trials as u64 + t))
        .collect();
    println!(
        "paper preset: {} trials in {} cells ({} skipped cells); sampling {} trials ({sample_trials} per medium-object cell) on {threads} threads",
        plan.total(),
        plan.cells.len(),
        plan.skipped.iter().filter(|s| s.is_some()).count(),
        sample.len()
    );
    let ctx = TrialContext::new();
    // the sample in quarters, the pace reference before, between and after them
    let reference_scene = BenchScene::P30.describe();
    let reference_model = build_model(&reference_scene, reference_scene.settings());
    let mut paces = vec![pace(&reference_model, threads)];
    let mut sample_wall = 0.0;
    // (cell, wall seconds, steps) of each sampled trial
    let mut walls: Vec<(usize, f64, u64)> = Vec::new();
    for quarter in sample.chunks(sample.len().div_ceil(4)) {
        let start = Instant::now();
        walls.par_extend(quarter.par_iter().map_init(Workspace::new, |ws, &index| {
            let r = ctx.run(&plan.spec(index), ws);
            ((index / plan.trials as u64) as usize, r.wall_seconds, r.sim_steps)
        }));
        sample_wall += start.elapsed().as_secs_f64();
        paces.push(pace(&reference_model, threads));
    }
    let reference = paces.iter().sum::<f64>() / paces.len() as f64;
    let each: Vec<String> = paces.iter().map(|p| format!("{p:.3}")).collect();
    println!(
        "pace: the reference (P30 falling, {PACE_STEPS} steps, sleeping off, one copy per thread at once) took {reference:.3} s, the mean of {} before, between and after the sample's quarters",
        each.join(", ")
    );
    let mut by_group: BTreeMap<_, (f64, u32)> = BTreeMap::new();
    for &(cell, wall, _) in &walls {
        let e = by_group.entry(group(&plan.cells[cell].key)).or_default();
        e.0 += wall;
        e.1 += 1;
    }
    // each cell's projected trial time: its group's mean
    let cell_mean: Vec<f64> = plan.cells.iter().map(|c| by_group.get(&group(&c.key)).map_or(0.0, |(w, n)| w / *n as f64)).collect();
    let sim_seconds: f64 = walls.iter().map(|w| w.2 as f64 * 0.002).sum();
    let cpu: f64 = walls.iter().map(|w| w.1).sum();
    println!("sample: {:.0} s wall, {cpu:.0} trial-seconds, {:.1} simulated seconds per trial-second", sample_wall, sim_seconds / cpu);
    // the ETA's priors: seconds per unit of work of each protocol, hand, scenario and family
    let mut per_unit: BTreeMap<(Protocol, String, Scenario, &str), (f64, u64)> = BTreeMap::new();
    for &(cell, wall, _) in &walls {
        let cell = &plan.cells[cell];
        let e = per_unit.entry((cell.key.protocol, cell.key.hand.clone(), cell.key.scenario, eta::family(&cell.key.object))).or_default();
        e.0 += wall;
        e.1 += eta::work_units(&cell.key, &cell.params);
    }
    println!("seconds per unit of work (the priors of runs::sweep::eta), per protocol, hand, scenario and shape family:");
    for ((protocol, hand, scenario, family), (wall, units)) in &per_unit {
        println!("    (Protocol::{protocol:?}, \"{hand}\", Scenario::{scenario:?}, \"{family}\", {:.4}),", wall / *units as f64);
    }

    // the projection: each cell that runs costs its group's mean trial time, per trial
    let mut per_protocol: BTreeMap<&str, (f64, u64)> = BTreeMap::new();
    for (i, c) in plan.cells.iter().enumerate() {
        if plan.skipped[i].is_some() {
            continue;
        }
        let e = per_protocol.entry(c.key.protocol.name()).or_default();
        e.0 += cell_mean[i] * plan.trials as f64;
        e.1 += plan.trials as u64;
    }
    let total: f64 = per_protocol.values().map(|v| v.0).sum();
    println!("projected, trial-seconds (each measured with {threads} threads busy) and wall on {threads} threads:");
    for (protocol, (seconds, n)) in &per_protocol {
        println!("  {protocol:<4} {n:>6} trials  {:>9.0} trial-s  {:>6.2} s/trial  {:>6.2} h", seconds, seconds / *n as f64, seconds / threads as f64 / 3600.0);
    }
    println!(
        "  all  {:>6} trials  {total:>9.0} trial-s  {:>6.2} h on {threads} threads",
        per_protocol.values().map(|v| v.1).sum::<u64>(),
        total / threads as f64 / 3600.0
    );
    println!("  all  in references: {:.0} (the preset's wall on {threads} threads over the reference's)", total / threads as f64 / reference);

    if slice == 0 {
        return;
    }
    // a real slice: shard 0/K of the preset, through the sweep runner, against its projection
    let shard = Shard { k: 0, n: slice as u32 };
    let projected: f64 =
        (0..plan.total()).filter(|i| shard.contains(*i) && plan.skip_reason(*i).is_none()).map(|i| cell_mean[(i / plan.trials as u64) as usize]).sum::<f64>()
            / threads as f64;
    let out = std::env::temp_dir().join(format!("mogbench-paper-slice-{}", std::process::id()));
    let options = RunOptions { shard, force: true, ..RunOptions::new(&out) };
    let report = runs::run_sweep(&sweep, &runner, &options, &mut NoProgress).expect("the slice runs");
    let measured = report.wall.as_secs_f64();
    println!(
        "slice shard 0/{slice}: {} trials, measured {measured:.0} s wall on {threads} threads, projected {projected:.0} s (measured / projected {:.2}); projected for the whole preset from the slice: {:.2} h",
        report.ran,
        measured / projected,
        total / threads as f64 / 3600.0 * measured / projected
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// steps of the pace reference
const PACE_STEPS: usize = 3000;

/// This sitting's pace: wall seconds of a fixed engine workload, `model` (the P30 pile, sleeping
/// off) falling from its grid and lying for `PACE_STEPS` steps, one copy on each of `threads`
/// workers at once (as the sampled trials run), the mean of three. Trial times follow the
/// machine's pace from one sitting to the next (one build's sample took 569, 665 and 640 s on
/// one afternoon), so the projection over this reference compares across sittings where the
/// hours do not.
fn pace(model: &engine::Model, threads: usize) -> f64 {
    let start = Instant::now();
    (0..3 * threads).into_par_iter().for_each(|_| {
        let mut state = engine::State::new(model);
        let mut ws = Workspace::new();
        for _ in 0..PACE_STEPS {
            engine::step(model, &mut state, &mut ws);
        }
    });
    start.elapsed().as_secs_f64() / 3.0
}
