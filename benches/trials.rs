//! Trial throughput of the protocols (issue 4): trials per second of OPO, APT and PTA cells of
//! each hand on `cube_m_s`, on one thread and on all cores, and where the wall time goes
//! (setting up: settling a scene the first time it is met and building the model; then the
//! protocol phases).
//!
//! `cargo bench --bench trials -- [--trials N] [--hands LIST]`. Figures are printed, never
//! asserted.

use std::time::Instant;

use engine::Workspace;
use rayon::prelude::*;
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
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let trials: u32 = value("--trials").and_then(|v| v.parse().ok()).unwrap_or(8);
    let hands: Vec<String> = value("--hands")
        .map(|v| v.split(',').map(String::from).collect())
        .unwrap_or_else(|| vec!["robotiq_2f85".into(), "barrett_bh8".into(), "softhand2".into()]);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("trials benchmark: cube_m_s, {trials} trials per cell, threads 1 and {cores}; wall-time split of the 1-thread run");
    println!(
        "{:<13} {:<14} {:>7} {:>9} {:>9} {:>8} | {:>6} {:>8} {:>6} {:>6} {:>6} {:>8}",
        "hand", "cell", "sim s", "trials/s", "trials/s", "scaling", "setup", "approach", "grasp", "lift", "hold", "transfer"
    );
    println!("{:<13} {:<14} {:>7} {:>9} {:>9} {:>8} |", "", "", "/trial", "1 thread", "all", "");
    let (none, few) = (TrialParams::default(), TrialParams::of(&[SettingValue::NObjects(6)]));
    let cells: [(&str, Protocol, Scenario, u32, &TrialParams); 3] = [
        ("opo p=2 pile", Protocol::Opo, Scenario::Pile, 2, &none),
        ("apt 5 surface", Protocol::Apt, Scenario::Surface, 5, &none),
        ("pta surface n6", Protocol::Pta, Scenario::Surface, 0, &few),
    ];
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
            let probe = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| ctx.run_profiled(&list[0], &mut Workspace::new())));
            if probe.is_err() {
                println!("{hand:<13} {label:<14} skipped: the trial panicked (model not finished?)");
                continue;
            }
            let ctx = TrialContext::new();
            let start = Instant::now();
            let mut total = PhaseTimes::default();
            let mut sim = 0.0;
            for s in &list {
                let (r, p) = ctx.run_profiled(s, &mut ws);
                sim += r.sim_steps as f64 * 0.002;
                total.settle += p.settle;
                for k in 0..5 {
                    total.phases[k] += p.phases[k];
                }
            }
            let one = list.len() as f64 / start.elapsed().as_secs_f64();
            // all cores, fresh caches
            let ctx = TrialContext::new();
            let start = Instant::now();
            let _: Vec<_> = list.par_iter().map_init(Workspace::new, |ws, s| ctx.run(s, ws)).collect();
            let all = list.len() as f64 / start.elapsed().as_secs_f64();
            let sum = total.settle + total.phases.iter().sum::<f64>();
            let pct = |x: f64| 100.0 * x / sum;
            println!(
                "{hand:<13} {label:<14} {:>7.1} {:>9.2} {:>9.2} {:>7.2}x | {:>5.1}% {:>7.1}% {:>5.1}% {:>5.1}% {:>5.1}% {:>7.1}%",
                sim / list.len() as f64,
                one,
                all,
                all / one,
                pct(total.settle),
                pct(total.phases[Phase::Approach as usize]),
                pct(total.phases[Phase::Grasp as usize]),
                pct(total.phases[Phase::Lift as usize]),
                pct(total.phases[Phase::Hold as usize]),
                pct(total.phases[Phase::Transfer as usize])
            );
        }
    }
}
