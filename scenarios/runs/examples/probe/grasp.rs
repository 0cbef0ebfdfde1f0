//! `probe grasp HAND OBJECT DZ YAW_OFFSET SPREAD TRIALS`: single-object grasps on surface
//! scenes with a hand-set TCP height, yaw offset and Barrett spread (DZ: the TCP's height above
//! the object's centre [m]; a SPREAD other than 0 replaces the plan's). Flags: `--p` objects
//! to grasp, `--scenario pile`, `--n` objects in the scene, `--set` settings (`--set
//! strategy=barrett_paper` plans with `barrett_paper`), `--seeds test`, `--only 3,7` those
//! trials, `--show` the observation and plan, `--offx`/`--offy` the object in the TCP frame,
//! `--opening`, `--preshape`, `--tripod` a tripod opening, `--force` the force-capped close
//! instead of the stepping routine, `--record` each round's record, `--trace` the links
//! (`--stepseed` seeds the stepping routine; `--every 0.02` adds the nearest object's speed
//! and its contacts, by link and force, every 0.02 s of the first second of the close). Each
//! trial's line gives its failure and the target in the closing frame: its long axis off the
//! closing axis, its centre along and across that axis from the TCP.

use super::flags::Flags;

use scenarios::protocols::{observe_bin, opo_round, Counting, TrialContext, TrialSettings, TrialWorld};
use scenarios::rng::Rng;
use scenarios::strategies::envelope;
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialSpec};

pub fn run(a: &[String], flags: &Flags) {
    let arg = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let hand_name = arg(1, "barrett_bh8");
    let object = arg(2, "cube_m_s");
    let dz: f32 = arg(3, "0.0").parse().unwrap();
    let yaw_offset: f32 = arg(4, "0.0").parse().unwrap();
    let spread: f32 = arg(5, "0.0").parse().unwrap();
    let trials: u32 = arg(6, "10").parse().unwrap();
    // --p: objects to grasp (default 1); --scenario: surface (default) or pile
    let p: u32 = flags.var("p").map(|v| v.parse().unwrap()).unwrap_or(1);
    let scenario = Scenario::from_name(&flags.var("scenario").unwrap_or_else(|_| "surface".into())).unwrap();
    let ctx = TrialContext::new();
    let hand = scenarios::hands::HandParams::builtin(&hand_name).unwrap();
    let env = envelope(&hand);
    // --seeds test: the seeds of tests/protocols.rs; --only 3,7: just those trials
    let test_seeds = flags.var("seeds").is_ok_and(|s| s == "test");
    let (seed0, sweep_seed) = if test_seeds { (0x5eed, 11) } else { (1000, 7) };
    let only: Vec<u32> = flags.var("only").map(|v| v.split(',').map(|t| t.parse().unwrap()).collect()).unwrap_or_default();
    let mut ok = 0;
    for trial in 0..trials {
        if !only.is_empty() && !only.contains(&trial) {
            continue;
        }
        let spec = TrialSpec {
            trial_id: trial as u64,
            cell: CellKey { protocol: Protocol::Opo, hand: hand_name.clone(), object: object.clone(), scenario, target: p },
            trial,
            seed: seed0 + trial as u64,
            scene_seed: scene_seed(sweep_seed, &object, scenario, trial),
            // --set bin_width=0.6: settings as in `probe trial`
            params: flags.params(),
            record: Default::default(),
        };
        let mut settings = TrialSettings::default().with_params(&spec.params);
        if let Ok(n) = flags.var("n") {
            settings.n_objects = n.parse().unwrap();
        }
        let strategy = settings.strategy_for(&env, p);
        let scene = ctx.scene(&spec, &settings).unwrap();
        let model = scenarios::protocols::TrialModel::build(&scene, &hand).unwrap();
        let mut ws = engine::Workspace::new();
        let mut world = TrialWorld::new(&model, &scene, &mut ws, 60.0);
        let mut rng = Rng::new(spec.seed);
        let obs = observe_bin(&world, false, &settings, &mut rng);
        let Some(mut plan) = strategy.plan(&obs, &env, p) else { continue };
        if flags.var("show").is_ok() {
            for o in &obs.objects {
                let yaw = o.rotation.to_euler(glam::EulerRot::ZYX).0;
                println!("   object {:.3} {:.3} {:.3} yaw {:.2}", o.position.x, o.position.y, o.position.z, yaw);
            }
            println!(
                "   floor {:?} {:?}; plan {:.3} {:.3} {:.3} yaw {:.2} open {:.3} feasible {}",
                obs.floor_min, obs.floor_max, plan.position.x, plan.position.y, plan.position.z, plan.yaw, plan.opening, plan.feasible
            );
        }
        let nearest = obs
            .objects
            .iter()
            .min_by(|a, b| (a.position - plan.position).truncate().length().total_cmp(&(b.position - plan.position).truncate().length()))
            .unwrap();
        if dz != 0.0 {
            plan.position.z = nearest.position.z + dz;
        }
        plan.yaw += yaw_offset;
        if let (Ok(ox), Ok(oy)) = (flags.var("offx"), flags.var("offy")) {
            // the object's place in the TCP frame
            let off = glam::Vec2::new(ox.parse().unwrap(), oy.parse().unwrap());
            let tcp_yaw = plan.yaw - env.closing_yaw;
            let (c, s) = (tcp_yaw.cos(), tcp_yaw.sin());
            let world = glam::Vec2::new(c * off.x - s * off.y, s * off.x + c * off.y);
            plan.position.x = nearest.position.x - world.x;
            plan.position.y = nearest.position.y - world.y;
        }
        if let Ok(o) = flags.var("opening") {
            plan.opening = o.parse().unwrap();
        }
        if let Ok(v) = flags.var("preshape") {
            plan.preshape = v.parse().unwrap();
        }
        if spread != 0.0 {
            plan.spread = spread;
        }
        // TRIPOD=1: open about where the spread fingers' closing lines meet
        plan.tripod |= flags.var("tripod").is_ok();
        // FORCE=1: the force-capped close instead of the stepping routine
        plan.stepping &= flags.var("force").is_err();
        let rim = model.layout.source.wall_height;
        if flags.var("trace").is_ok() {
            trace(&mut world, &env, &plan, plan.position, flags);
            continue;
        }
        let mut relook = |w: &TrialWorld, _stopped: &[glam::Vec2], rng: &mut Rng| strategy.plan(&observe_bin(w, false, &settings, rng), &env, p);
        match opo_round(&mut world, &env, &plan, p, 0, rim, Counting::Supported, &mut rng, &mut relook) {
            Ok(out) => {
                ok += (out.record.q == p) as u32;
                if flags.var("record").is_ok() {
                    println!("{:?}", out.record);
                }
                // the target in the closing frame: its long axis off the closing axis, its
                // centre along and across the closing axis from the TCP
                let axis = glam::Vec2::from_angle(plan.yaw);
                let d = (nearest.position - plan.position).truncate();
                let off = (nearest.long_axis().to_angle() - plan.yaw).rem_euclid(std::f32::consts::PI).to_degrees();
                println!(
                    "trial {trial}: {:?} long-axis {off:.0} deg along {:.3} across {:.3} dz {:.3}",
                    out.record.failure,
                    d.dot(axis),
                    d.perp_dot(axis),
                    plan.position.z - nearest.position.z
                );
                println!(
                    "trial {trial}: n {} feasible {} q {} tg {:.2} z {:.3} yaw {:.2} open {:.3}",
                    obs.objects.len(),
                    plan.feasible,
                    out.record.q,
                    out.record.t_grasp,
                    plan.position.z,
                    plan.yaw,
                    plan.opening
                );
            }
            Err(e) => println!("trial {trial}: {e:?}"),
        }
    }
    println!("{hand_name} {object} dz {dz} yaw+{yaw_offset} spread {spread}: {ok}/{trials}");
}

fn trace(world: &mut TrialWorld, env: &scenarios::strategies::HandEnvelope, plan: &scenarios::strategies::GraspPlan, obj: engine::Vec3, flags: &Flags) {
    use scenarios::hands::Grip;
    let target = plan.position;
    if env.spreads {
        world.hand.set_spread(plan.spread).unwrap();
    }
    let show = |w: &TrialWorld, label: &str| {
        let all: Vec<engine::Vec3> = nearest_first(w, obj).into_iter().map(|b| w.state.body_position(w.model(), b)).collect();
        let near = all[0];
        for o in all.iter().skip(1).take(2) {
            println!("   next nearest {:.3},{:.3},{:.3}", o.x, o.y, o.z);
        }
        let joints: Vec<String> = w.hand.hand().joint_readings(&w.state).iter().map(|j| format!("{:.2}/{:.2}", j.position, j.effort)).collect();
        println!("{label} t={:.2} obj {:.3},{:.3},{:.3} joints {}", w.time(), near.x, near.y, near.z, joints.join(" "));
        for l in &w.hand.hand().links {
            let i = l.body as usize;
            let c = w.state.body_position(w.model(), l.body);
            let h = w.model().body_shape()[i].world_half_extents(w.state.body_rotation[i]);
            let (lo, hi) = (c - h, c + h);
            println!("   {} z {:.3}..{:.3} x {:.3}..{:.3} y {:.3}..{:.3}", l.name, lo.z, hi.z, lo.x, hi.x, lo.y, hi.y);
        }
    };
    world.hand.open(scenarios::protocols::opening_for(env, plan, 1.0)).unwrap();
    world.move_tcp(target + engine::Vec3::new(0.0, 0.0, 0.1), plan.yaw - env.closing_yaw).unwrap();
    world.until_grip(3.0, |g| g != Grip::Opening).unwrap();
    show(world, "above");
    // the descent the rounds make (the trial's `approach`)
    let descent = world.descend(target, plan.yaw - env.closing_yaw).unwrap();
    show(world, "at grasp");
    println!("   descent: depth {:.3} force {:.0} N landed {}", descent.depth, descent.force, descent.landed);
    println!("   tcp {:.3} {:.3} {:.3} tcp yaw {:.2}", target.x, target.y, target.z, plan.yaw - env.closing_yaw);
    if plan.stepping {
        world.hand.step_close(scenarios::hands::SteppingRoutine::default(), flags.var("stepseed").map(|s| s.parse().unwrap()).unwrap_or(7)).unwrap();
    } else {
        world.hand.close(Some(plan.force)).unwrap();
    }
    // --every S: the hand's contacts with the nearest object every S seconds of the close
    if let Ok(every) = flags.var("every") {
        let every: f64 = every.parse().unwrap();
        let nearest = nearest_first(world, obj)[0];
        let h = world.model().settings().substep_dt();
        for _ in 0..(1.0 / every) as usize {
            let t = world.time();
            world.run_until(t + every).unwrap();
            let c = world.state.body_position(world.model(), nearest);
            let v = world.state.body_velocity[nearest as usize];
            let mut line =
                format!("t={:.3} {:?} obj {:.3},{:.3},{:.3} v {:.3},{:.3},{:.3}", world.time(), world.hand.status().grip, c.x, c.y, c.z, v.x, v.y, v.z);
            for pc in world.state.contacts().filter(|pc| pc.a == nearest || pc.b == nearest) {
                let other = pc.other(nearest).unwrap();
                let name = world.hand.hand().links.iter().find(|l| l.body == other).map(|l| l.name.clone()).unwrap_or_else(|| format!("body{other}"));
                let n = if pc.a == nearest { pc.normal } else { -pc.normal };
                line += &format!(" | {name} {:.1}N n({:.2},{:.2},{:.2})", pc.normal_impulse / h, n.x, n.y, n.z);
            }
            println!("{line}");
        }
    }
    for _ in 0..(if plan.stepping { 30 } else { 10 }) {
        let t = world.time();
        world.run_until(t + 0.1).unwrap();
        show(world, &format!("closing {:?}", world.hand.status().grip));
    }
    world.move_tcp(engine::Vec3::new(target.x, target.y, 0.2), plan.yaw - env.closing_yaw).unwrap();
    show(world, "lifted");
}

/// The scene's objects, the nearest to `at` in the plane first.
fn nearest_first(world: &TrialWorld, at: engine::Vec3) -> Vec<engine::BodyId> {
    let distance = |b: engine::BodyId| (world.state.body_position(world.model(), b) - at).truncate().length();
    let mut objects = world.objects().to_vec();
    objects.sort_by(|&a, &b| distance(a).total_cmp(&distance(b)));
    objects
}
