//! `probe trial HAND OBJECT SCENARIO PROTOCOL TARGET TRIALS`: runs trials and prints their
//! records. `--set "n_objects=6,strategy=barrett_paper"` settings; `--seeds test` takes the
//! seeds of `tests/protocols.rs` (else the probes' seeds), `--seeds 5000:13` trial seeds from
//! 5000 and scenes of sweep seed 13.

use super::flags::Flags;

use scenarios::protocols::TrialContext;
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialSpec};

pub fn run(a: &[String], flags: &Flags) {
    let arg = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let (hand, object, scenario, protocol) = (arg(1, "robotiq_2f85"), arg(2, "cube_m_s"), arg(3, "surface"), arg(4, "opo"));
    let target: u32 = arg(5, "1").parse().unwrap();
    let trials: u32 = arg(6, "1").parse().unwrap();
    let ctx = TrialContext::new();
    let mut ws = engine::Workspace::new();
    let scenario = Scenario::from_name(&scenario).unwrap();
    let params = flags.params();
    let test_seeds = flags.var("seeds").is_ok_and(|s| s == "test");
    // --seeds FIRST:SWEEP: trial seeds from FIRST, scenes from sweep seed SWEEP
    let given = flags.var("seeds").ok().and_then(|s| s.split_once(':').map(|(a, b)| (a.parse().unwrap(), b.parse().unwrap())));
    let (seed0, sweep_seed) = given.unwrap_or(if test_seeds { (0x5eed, 11) } else { (1000, 7) });
    let mut ok = 0;
    // wall seconds the strategies spent planning, over every trial
    let mut planning = 0.0;
    for trial in 0..trials {
        let spec = TrialSpec {
            trial_id: trial as u64,
            cell: CellKey { protocol: Protocol::from_name(&protocol).unwrap(), hand: hand.clone(), object: object.clone(), scenario, target },
            trial,
            seed: seed0 + trial as u64,
            scene_seed: scene_seed(sweep_seed, &object, scenario, trial),
            params: params.clone(),
            record: Default::default(),
        };
        let (r, times) = ctx.run_profiled(&spec, &mut ws);
        planning += times.plan;
        if r.success {
            ok += 1;
        }
        println!(
            "trial {trial}: status {} q {} success {} rounds {} t_opo {:.2} t_total {:.2} feasible {} steps {} wall {:.2}s strategy {}{}",
            r.status,
            r.q,
            r.success,
            r.rounds,
            r.t_opo,
            r.t_total,
            r.feasible,
            r.sim_steps,
            r.wall_seconds,
            r.strategy,
            if r.message.is_empty() { String::new() } else { format!(" message: {}", r.message) }
        );
        for rr in &r.round_records {
            println!(
                "   round {} p {} q {} ta {:.2} tg {:.2} tl {:.2} tt {:.2} at ({:.3},{:.3},{:.3}) yaw {:.2} open {:.3} feas {} {:?} depth {:.3} push {:.0}N delivered {}",
                rr.round,
                rr.p,
                rr.q,
                rr.t_approach,
                rr.t_grasp,
                rr.t_lift,
                rr.t_transfer,
                rr.x,
                rr.y,
                rr.z,
                rr.yaw,
                rr.aperture,
                rr.feasible,
                rr.failure,
                rr.grasp_depth,
                rr.approach_force,
                rr.delivered
            );
        }
    }
    println!("{ok}/{trials} succeeded");
    println!("planning {planning:.3} s of wall time");
}
