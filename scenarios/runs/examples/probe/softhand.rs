//! `probe softhand`: the SoftHand-2. `--mode fk` prints the fingertips' path (TCP frame) as
//! the hand closes in free air; `--mode plan` runs single picks where `ClusterDrag` plans them;
//! the default places the TCP by hand over the first object: `--z` (TCP height [m]), `--ox`/
//! `--oy` (the object in the TCP frame), `--yaw`, `--face` (fingers along x towards the bin's
//! centre), `--facec`, `--s1`/`--pre` (synergies), `--zp`/`--shift`, `--dx`/`--dy` (a drag
//! towards the object). `--n` objects of `--obj` on a surface, `--trials` scenes, `--trace`
//! prints links, forces and joints at the stall (`--links`, `--tt` more).

use super::flags::Flags;
use engine::Vec3;
use scenarios::hands::{Grip, Opening};
use scenarios::protocols::{held, observe_bin, Counting, TrialContext, TrialModel, TrialSettings, TrialWorld};
use scenarios::rng::Rng;
use scenarios::strategies::Strategy;
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialSpec};

fn env(flags: &Flags, k: &str, d: f32) -> f32 {
    flags.var(&k.to_lowercase()).map(|v| v.parse().unwrap()).unwrap_or(d)
}

pub fn run(_args: &[String], flags: &Flags) {
    let object = flags.var("obj").unwrap_or("cube_m_s".into());
    let trials = env(flags, "TRIALS", 6.0) as u32;
    let ctx = TrialContext::new();
    let hand = scenarios::hands::HandParams::builtin("softhand2").unwrap();
    let mode = flags.var("mode").unwrap_or("grasp".into());
    let mut ok = 0;
    for trial in 0..trials {
        let spec = TrialSpec {
            trial_id: trial as u64,
            cell: CellKey { protocol: Protocol::Opo, hand: "softhand2".into(), object: object.clone(), scenario: Scenario::Surface, target: 1 },
            trial,
            seed: 1000 + trial as u64,
            scene_seed: scene_seed(7, &object, Scenario::Surface, trial),
            params: Default::default(),
            record: Default::default(),
        };
        let mut settings = TrialSettings::default();
        settings.n_objects = env(flags, "N", 1.0) as u32;
        let scene = ctx.scene(&spec, &settings).unwrap();
        let model = TrialModel::build(&scene, &hand).unwrap();
        let mut ws = engine::Workspace::new();
        let mut world = TrialWorld::new(&model, &scene, &mut ws, 60.0);
        let mut rng = Rng::new(spec.seed);
        let obs = observe_bin(&world, false, &settings, &mut rng);
        let envelope = scenarios::strategies::envelope(&hand);
        let plan = scenarios::strategies::ClusterDrag.plan(&obs, &envelope, 1).unwrap();
        let o = if mode == "plan" {
            *obs.objects
                .iter()
                .min_by(|a, b| a.position.truncate().distance(plan.position.truncate()).total_cmp(&b.position.truncate().distance(plan.position.truncate())))
                .unwrap()
        } else {
            obs.objects[0]
        };
        let centre = model.layout.source.centre;
        let to_centre = glam::Vec2::new(centre.x - o.position.x, centre.y - o.position.y);
        let yaw = if mode == "plan" { plan.yaw - std::f32::consts::FRAC_PI_2 } else { 0.0 }
            + env(flags, "YAW", 0.0)
            + if flags.var("face").is_ok() {
                if to_centre.x > 0.0 {
                    -std::f32::consts::FRAC_PI_2
                } else {
                    std::f32::consts::FRAC_PI_2
                }
            } else if flags.var("facec").is_ok() {
                to_centre.y.atan2(to_centre.x) - std::f32::consts::FRAC_PI_2
            } else {
                0.0
            };
        let q = engine::Quat::from_rotation_z(yaw);
        if mode == "fk" {
            let home = model.home.0;
            world.hand.open(Opening::Synergies { close: env(flags, "S1", 0.0), preshape: env(flags, "PRE", 0.0) }).unwrap();
            world.until_grip(3.0, |g| g != Grip::Opening).unwrap();
            let t = world.time();
            world.run_until(t + 0.5).unwrap();
            // every link's box in the TCP frame: the open hand's footprint and lowest point
            let (mut lo, mut hi) = (Vec3::splat(1.0), Vec3::splat(-1.0));
            for l in &world.hand.hand().links {
                let i = l.body as usize;
                let c = world.state.body_position(world.model(), l.body) - home;
                let h = world.model().body_shape()[i].world_half_extents(world.state.body_rotation[i]);
                lo = lo.min(c - h);
                hi = hi.max(c + h);
                if l.fingertip {
                    println!("  open {} centre ({:.3},{:.3},{:.3}) lowest {:.3}", l.name, c.x, c.y, c.z, c.z - h.z);
                }
            }
            println!("  open links span ({:.3},{:.3},{:.3})..({:.3},{:.3},{:.3})", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
            world.hand.close(None).unwrap();
            for k in 0..=6 {
                let t = world.time();
                world.run_until(t + if k == 0 { 0.0 } else { 0.2 }).unwrap();
                let mut s = format!("t {:.1}:", world.time());
                for l in &world.hand.hand().links {
                    if l.fingertip {
                        let p = world.state.body_position(world.model(), l.body) - home;
                        s += &format!(" {} ({:.3},{:.3},{:.3})", l.name, p.x, p.y, p.z);
                    }
                }
                println!("{s}");
            }
            if flags.var("links").is_ok() {
                // every body's box in the TCP frame once closed (LINKS=1): the fist a push uses
                let palm = world.hand.hand().palm;
                for (name, body) in world.hand.hand().links.iter().map(|l| (l.name.as_str(), l.body)).chain([("palm", palm)]) {
                    let i = body as usize;
                    let c = world.state.body_position(world.model(), body) - home;
                    let h = world.model().body_shape()[i].world_half_extents(world.state.body_rotation[i]);
                    println!("  closed {name} ({:.3},{:.3},{:.3})..({:.3},{:.3},{:.3})", c.x - h.x, c.y - h.y, c.z - h.z, c.x + h.x, c.y + h.y, c.z + h.z);
                }
            }
            return;
        }
        // object in TCP frame at (OX, OY); TCP height Z above the floor
        let off = q * Vec3::new(env(flags, "OX", 0.0), env(flags, "OY", 0.0), 0.0);
        let mut target = Vec3::new(o.position.x - off.x, o.position.y - off.y, env(flags, "Z", 0.03));
        if mode == "plan" {
            target = plan.position;
            target.z = env(flags, "ZP", target.z);
            target += q * Vec3::new(0.0, env(flags, "SHIFT", 0.0), 0.0);
        }
        let drag = q * Vec3::new(env(flags, "DX", 0.0), env(flags, "DY", 0.0), 0.0);
        world.hand.open(Opening::Synergies { close: env(flags, "S1", 0.0), preshape: env(flags, "PRE", 0.0) }).unwrap();
        world.move_tcp(target + drag * -1.0 + Vec3::new(0.0, 0.0, 0.1), yaw).unwrap();
        world.until_grip(3.0, |g| g != Grip::Opening).unwrap();
        world.move_tcp(target - drag, yaw).unwrap();
        if drag.length() > 0.0 {
            world.move_tcp(target, yaw).unwrap();
        }
        if flags.var("trace").is_ok() {
            for ob in &obs.objects {
                let c = q.inverse() * (ob.position - target);
                println!("  before: cube at {:.3},{:.3} (TCP frame)", c.x, c.y);
            }
        }
        world.hand.close(None).unwrap();
        let drag_y = env(flags, "DRAGY", if mode == "plan" { plan.drag } else { 0.0 });
        if drag_y != 0.0 {
            let t = world.time();
            world.run_until(t + env(flags, "TDRAG", if mode == "plan" { scenarios::strategies::DRAG_AFTER as f32 } else { 0.5 }) as f64).unwrap();
            world.move_tcp(target + q * Vec3::new(0.0, drag_y, 0.0), yaw).unwrap();
            target += q * Vec3::new(0.0, drag_y, 0.0);
        }
        if flags.var("tt").is_ok() {
            // joints every 50 ms through the close (TT=1)
            for _ in 0..30 {
                let t = world.time();
                world.run_until(t + 0.05).unwrap();
                let j: Vec<String> = world.hand.hand().joint_readings(&world.state).iter().map(|j| format!("{:5.2}", j.position)).collect();
                let tip = world
                    .hand
                    .hand()
                    .links
                    .iter()
                    .find(|l| l.name == "index_distal")
                    .map(|l| q.inverse() * (world.state.body_position(world.model(), l.body) - target))
                    .unwrap();
                println!("  t {:.2} {:?} index tip {:.3},{:.3},{:.3} joints {}", world.time(), world.hand.status().grip, tip.x, tip.y, tip.z, j.join(" "));
            }
        }
        let g = world.until_grip(4.0, |g| matches!(g, Grip::Stalled | Grip::ClosedOnNothing)).unwrap();
        if flags.var("trace").is_ok() {
            for &b in world.objects() {
                let c = q.inverse() * (world.state.body_position(world.model(), b) - target);
                println!("  cube at {:.3},{:.3},{:.3} (TCP frame)", c.x, c.y, c.z);
            }
            for (k, l) in world.hand.hand().links.iter().enumerate() {
                let p = q.inverse() * (world.state.body_position(world.model(), l.body) - target);
                let f = world.hand.hand().link_force(world.model(), &world.state, k);
                println!("  {:16} {:.3},{:.3},{:.3} force {:.2}", l.name, p.x, p.y, p.z, f);
            }
            let j: Vec<String> = world.hand.hand().joint_readings(&world.state).iter().map(|j| format!("{:.2}", j.position)).collect();
            println!("  joints {}", j.join(" "));
        }
        world.move_tcp(Vec3::new(target.x, target.y, 0.25), yaw).unwrap();
        let t = world.time();
        world.run_until(t + 3.0).unwrap();
        let links = world.shared.hand_bodies.clone();
        let n = held(world.model(), &world.state, world.objects(), &links, 0.1, Counting::Supported).len();
        println!("  cube was at {:.3},{:.3}", o.position.x, o.position.y);
        println!("trial {trial}: grip {g:?} held {n} feasible {} predicted {}", plan.feasible, plan.predicted);
        ok += (n >= 1) as u32;
    }
    println!("ok {ok}/{trials}");
}
