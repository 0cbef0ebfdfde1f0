//! `probe picks`: single picks of the SoftHand-2 by `ClusterDrag`, through `opo_round`: for
//! each trial the objects held, whether the plan was judged feasible, the grasp, how far the
//! closing axis is off the target's faces, and every object's place in the TCP frame at plan
//! time (for finding where neighbours hurt). `--n` cubes (default 6), `--trials` per sweep
//! seed, `--sweeps` (default "7,8,9"); the last line sums up. The figures in
//! `strategies/cluster_drag` come from it (180 picks).

use super::flags::Flags;
use scenarios::protocols::{observe_bin, opo_round, Counting, TrialContext, TrialSettings, TrialWorld};
use scenarios::rng::Rng;
use scenarios::strategies::{envelope, Strategy};
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialSpec};

pub fn run(_args: &[String], flags: &Flags) {
    let trials: u32 = flags.var("trials").map(|v| v.parse().unwrap()).unwrap_or(60);
    let n: u32 = flags.var("n").map(|v| v.parse().unwrap()).unwrap_or(6);
    let sweeps: Vec<u64> = flags.var("sweeps").unwrap_or("7,8,9".into()).split(',').map(|v| v.parse().unwrap()).collect();
    let ctx = TrialContext::new();
    let hand = scenarios::hands::HandParams::builtin("softhand2").unwrap();
    let env = envelope(&hand);
    let (mut held_one, mut feasible, mut feasible_held_one, mut all) = (0, 0, 0, 0);
    let (mut pushed, mut pushed_held_one) = (0, 0);
    for (sweep, trial) in sweeps.iter().flat_map(|&s| (0..trials).map(move |t| (s, t))) {
        let object = "cube_m_s".to_string();
        let spec = TrialSpec {
            trial_id: trial as u64,
            cell: CellKey { protocol: Protocol::Opo, hand: "softhand2".into(), object: object.clone(), scenario: Scenario::Surface, target: 1 },
            trial,
            seed: 1000 + trial as u64 + sweep * 100000,
            scene_seed: scene_seed(sweep, &object, Scenario::Surface, trial),
            params: Default::default(),
            record: Default::default(),
        };
        let mut settings = TrialSettings::default();
        settings.n_objects = n;
        let scene = ctx.scene(&spec, &settings).unwrap();
        let model = scenarios::protocols::TrialModel::build(&scene, &hand).unwrap();
        let mut ws = engine::Workspace::new();
        let mut world = TrialWorld::new(&model, &scene, &mut ws, 60.0);
        let mut rng = Rng::new(spec.seed);
        let obs = observe_bin(&world, false, &settings, &mut rng);
        let plan = scenarios::strategies::ClusterDrag.plan(&obs, &env, 1).unwrap();
        let tcp_yaw = plan.yaw - env.closing_yaw;
        let q = glam::Quat::from_rotation_z(-tcp_yaw);
        let mut s = String::new();
        for o in &obs.objects {
            let c = q * (o.position - plan.position);
            s += &format!(" {:.3},{:.3}", c.x, c.y);
        }
        let along = glam::Vec2::new(plan.yaw.cos(), plan.yaw.sin());
        let target = obs
            .objects
            .iter()
            .min_by(|a, b| {
                let d = |o: &scenarios::strategies::ObservedObject| (o.position.truncate() - plan.position.truncate()).perp_dot(along).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let mis = (plan.yaw - target.yaw).rem_euclid(std::f32::consts::FRAC_PI_2);
        let mis = mis.min(std::f32::consts::FRAC_PI_2 - mis).to_degrees();
        s = format!(" mis {mis:.0}") + &s;
        let rim = model.layout.source.wall_height;
        let mut relook =
            |w: &TrialWorld, _stopped: &[glam::Vec2], rng: &mut Rng| scenarios::strategies::ClusterDrag.plan(&observe_bin(w, false, &settings, rng), &env, 1);
        let q = match opo_round(&mut world, &env, &plan, 1, 0, rim, Counting::Supported, &mut rng, &mut relook) {
            Ok(out) => out.record.q as i32,
            Err(_) => -1,
        };
        all += 1;
        held_one += (q == 1) as u32;
        feasible += plan.feasible as u32;
        feasible_held_one += (plan.feasible && q == 1) as u32;
        let pushes = plan.pushes.len();
        (pushed, pushed_held_one) = (pushed + (pushes > 0) as u32, pushed_held_one + (pushes > 0 && q == 1) as u32);
        println!("T {trial} q {q} f {} push {pushes} pos {:.3},{:.3} yaw {:.3} {s}", plan.feasible, plan.position.x, plan.position.y, plan.yaw);
    }
    println!("held one in {held_one} of {all}; judged feasible {feasible} (held one {feasible_held_one}); pushed first {pushed} (held one {pushed_held_one})");
}
