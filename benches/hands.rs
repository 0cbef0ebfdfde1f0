//! The cost of a hand: one close-lift-hold cycle of each hand model over the P30 pile
//! (`scenarios::bench_scenes`), in simulated seconds per wall second, against the pile alone
//! stepped for the same simulated time.
//!
//! Per configuration (the pile alone, then the pile with each hand):
//! 1. build the P30 model with the hand parked 0.35 m above the bin (palm down, fully open),
//!    sleeping off as in the pile benchmark, and let the pile settle for 1 s (not timed);
//! 2. from that settled state, a warm-up and then `--repeats` timed runs of the cycle: open
//!    to a pre-grasp aperture, move the TCP down over the bin's centre, close with the
//!    default force, lift back to 0.35 m, hold 1 s. The pile alone takes the same number of
//!    steps;
//! 3. print the median wall time, simulated s per wall s, the ratio to the pile alone, and
//!    how many objects the hand held above the bin's walls at the end.
//!
//! ```sh
//! cargo bench --bench hands                  # about ten seconds
//! cargo bench --bench hands -- --repeats 5
//! ```
//! Benchmarks print figures; they never assert.

use std::sync::Arc;
use std::time::Instant;

use engine::{step, BodyKind, ModelBuilder, Quat, State, Vec3, Workspace};
use scenarios::bench_scenes::{BenchScene, SceneDesc};
use scenarios::hands::{HandController, HandParams, Opening};

/// TCP height while parked and after the lift [m]
const PARK: f32 = 0.35;
/// the pile's settling time before the cycle [s]
const SETTLE: f32 = 1.0;
/// the hold after the lift [s]
const HOLD: f32 = 1.0;

struct Config {
    name: &'static str,
    /// hand model, its pre-grasp opening, and the TCP height it grasps at [m]
    hand: Option<(&'static str, Opening, f32)>,
}

struct Outcome {
    bodies: usize,
    joints: usize,
    steps: u64,
    wall: f64,
    held: usize,
}

fn main() {
    let mut repeats = 3usize;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            // cargo bench passes --bench to every harness = false target
            "--bench" => {}
            "--repeats" => {
                i += 1;
                repeats = args.get(i).and_then(|v| v.parse().ok()).filter(|&n| n > 0).unwrap_or_else(|| usage("--repeats needs a positive number"));
            }
            other => usage(&format!("unknown argument '{other}'")),
        }
        i += 1;
    }

    let scene = BenchScene::P30.describe();
    let configs = [
        Config { name: "pile alone", hand: None },
        Config { name: "robotiq_2f85", hand: Some(("robotiq_2f85", Opening::Aperture(0.085), 0.05)) },
        Config { name: "barrett_bh8", hand: Some(("barrett_bh8", Opening::Aperture(0.12), 0.05)) },
        Config { name: "softhand2", hand: Some(("softhand2", Opening::Full, 0.08)) },
    ];
    println!("hand benchmark: P30 ({} cubes), dt {} s, sleeping off, {repeats} timed repeats after a warm-up, 1 thread", scene.dynamic_count(), scene.dt);
    println!("cycle: open, TCP down from {PARK} m over the bin centre, close, lift to {PARK} m, hold {HOLD} s; the pile alone steps as long");
    println!();
    println!("{:<14} {:>6} {:>6} {:>7} {:>9} {:>12} {:>10} {:>6}", "config", "bodies", "joints", "sim s", "wall s", "sim s/wall s", "vs pile", "held");

    // the pile alone runs as many steps as the longest hand cycle
    let mut outcomes: Vec<(String, Outcome)> = Vec::new();
    let cycle_steps = configs.iter().filter_map(|c| c.hand).map(|(model, opening, z)| plan(&scene, model, opening, z).1).max().unwrap();
    for c in &configs {
        let o = run(&scene, c, cycle_steps, repeats);
        outcomes.push((c.name.to_string(), o));
    }
    let alone = outcomes[0].1.steps as f64 * scene.dt as f64 / outcomes[0].1.wall;
    for (name, o) in &outcomes {
        let sim = o.steps as f64 * scene.dt as f64;
        let rate = sim / o.wall;
        println!("{:<14} {:>6} {:>6} {:>7.2} {:>9.4} {:>12.1} {:>10.2} {:>6}", name, o.bodies, o.joints, sim, o.wall, rate, alone / rate, o.held);
    }
    println!();
    println!("vs pile: wall time of the cycle with the hand over the pile alone's for the same simulated time (1.00 = free)");
}

fn usage(message: &str) -> ! {
    eprintln!("{message}\nusage: cargo bench --bench hands -- [--repeats N]");
    std::process::exit(2);
}

/// The P30 model with a hand parked above the bin, its settled state, and the hand.
fn build(scene: &SceneDesc, model: Option<&str>) -> (Arc<engine::Model>, State, Option<Arc<scenarios::hands::HandBodies>>) {
    let mut b = ModelBuilder::new(scene.settings());
    let m = b.add_material(engine::MaterialDef::new("default", scene.friction, scene.restitution));
    for body in &scene.bodies {
        b.add_body(
            engine::BodyDef::new(body.name.clone(), body.kind, body.shape.clone())
                .at(body.position, body.rotation)
                .with_material(m)
                .with_mass(engine::MassDef::Density(scene.density)),
        );
    }
    let hand = model.map(|name| Arc::new(HandParams::builtin(name).unwrap().add_to(&mut b, Vec3::new(0.0, 0.0, PARK), Quat::IDENTITY, 1)));
    let model = Arc::new(b.build().expect("the pile with a hand builds"));
    let mut state = State::new(&model);
    let mut ws = Workspace::new();
    for _ in 0..(SETTLE / scene.dt) as usize {
        step(&model, &mut state, &mut ws);
    }
    (model, state, hand)
}

/// The cycle's TCP moves and its length in steps, for a hand closing at `z`.
fn plan(scene: &SceneDesc, model: &str, opening: Opening, z: f32) -> (Vec<(f32, f32)>, u64) {
    let p = HandParams::builtin(model).unwrap();
    let limits = p.arm_limits();
    let down = engine::motion::trapezoid_duration(PARK - z, limits.speed, limits.acceleration);
    let close = match (&p, opening) {
        (HandParams::Robotiq2f85(r), _) => r.closing_time(r.geometry.stroke, r.drive.speed),
        (HandParams::BarrettBh8(b), _) => b.closing_on_nothing_time(),
        (HandParams::SoftHand2(s), _) => s.drive.closing_time,
    } + 0.3;
    let t_open = 0.5;
    let t_close = t_open + down;
    let t_lift = t_close + close;
    let end = t_lift + down + HOLD;
    (vec![(t_open, z), (t_close, 0.0), (t_lift, PARK)], (end / scene.dt).ceil() as u64)
}

/// Warm-up plus timed repeats; the median wall time.
fn run(scene: &SceneDesc, c: &Config, cycle_steps: u64, repeats: usize) -> Outcome {
    let (model, settled, hand) = build(scene, c.hand.map(|h| h.0));
    let mut walls = Vec::new();
    let mut held = 0;
    let mut steps = cycle_steps;
    for k in 0..=repeats {
        let mut state = settled.clone();
        let mut ws = Workspace::new();
        let t0 = state.time;
        let start = Instant::now();
        match (&hand, c.hand) {
            (Some(hand), Some((name, opening, z))) => {
                let (marks, n) = plan(scene, name, opening, z);
                steps = n;
                let mut controller = HandController::new(hand.clone());
                controller.open(opening).unwrap();
                let (t_open, t_close, t_lift) = (t0 as f32 + marks[0].0, t0 as f32 + marks[1].0, t0 as f32 + marks[2].0);
                controller.move_to(Vec3::new(0.0, 0.0, z), None, None, t_open).unwrap();
                let (mut closed, mut lifted) = (false, false);
                for _ in 0..n {
                    let t = state.time as f32;
                    if !closed && t >= t_close {
                        controller.close(None).unwrap();
                        closed = true;
                    }
                    if !lifted && t >= t_lift {
                        controller.move_to(Vec3::new(0.0, 0.0, PARK), None, None, t).unwrap();
                        lifted = true;
                    }
                    controller.before_step(&model, &mut state);
                    step(&model, &mut state, &mut ws);
                }
            }
            _ => {
                for _ in 0..cycle_steps {
                    step(&model, &mut state, &mut ws);
                }
            }
        }
        let wall = start.elapsed().as_secs_f64();
        if k > 0 {
            walls.push(wall);
        }
        // objects above the bin's walls: held by the hand
        held = (0..model.body_count())
            .filter(|&i| model.body_kind()[i] == BodyKind::Dynamic && !hand.as_ref().is_some_and(|h| h.links.iter().any(|l| l.body as usize == i)))
            .filter(|&i| state.body_center[i].z > scene.wall_height + 0.02)
            .count();
    }
    walls.sort_by(f64::total_cmp);
    Outcome { bodies: model.body_count(), joints: model.joints().len(), steps, wall: walls[walls.len() / 2], held }
}
