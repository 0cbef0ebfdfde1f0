//! Pile benchmark: the standard scenes (`scenarios::bench_scenes`) in our engine and in
//! rapier3d 0.36, in the same run, with sleeping off on both sides.
//!
//! Per scene:
//! 1. ours, one world on one thread: a warm-up run, then `--repeats` timed runs of `--steps`
//!    steps; steps/s and body-steps/s (dynamic bodies x steps / s) as the median over
//!    repeats with the min and max beside it, the stage split from `Workspace::timing`, and
//!    at the end of the run: deepest penetration, kinetic energy, objects in the bin, touching
//!    contact points;
//! 2. rapier3d, same scene, same figures, in its fair configuration (see `rapier_world`);
//! 3. the ratio ours / rapier of body-steps/s and both penetrations, and where the processor
//!    has lanes wider than four (AVX: eight), ours again at four lanes (`ours-4`) with the
//!    ratio between the widths and whether both ended in the same state bit for bit;
//! 4. `--worlds` copies stepped in parallel for each thread count of `--threads` (a local
//!    rayon pool per count): aggregate body-steps/s and the scaling over one thread; ours
//!    through `engine::batch::step_worlds`, rapier as independent worlds over rayon.
//!
//! Then a per-body cost line comparing P30 with P100 (is the cost linear in bodies?).
//!
//! Penetration is reported twice: as each engine sees it in its own contact cache, and
//! "exact", from a fresh parry3d contact query on every pair of the final poses, the same
//! code for both engines (rapier may recycle a contact for a few steps, so its cached depth
//! can be stale).
//!
//! Benchmarks print figures; they never assert. `--csv [PATH]` writes one row per scene x
//! engine x threads x worlds (default `data/bench/piles-<hostname>.csv`); see
//! `benches/README.md` for the columns.

use std::f32::consts::FRAC_PI_2;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use engine::batch::step_worlds;
use engine::step::StageTimes;
use engine::{step, BodyKind, Kernels, Model, Quat, ShapeDef, State, Vec3, Workspace};
use rapier3d::parry::bounding_volume::BoundingVolume;
use rapier3d::parry::query;
use rapier3d::parry::shape::Shape as ParryShape;
use rapier3d::prelude::{ColliderBuilder, PairContacts, PhysicsWorld, Pose, RigidBodyBuilder, RigidBodyHandle, SharedShape};
use rayon::prelude::*;
use scenarios::bench_scenes::{build_model, BenchScene, SceneDesc};

// ---------------------------------------------------------------------------------------
// command line

struct Options {
    scenes: Vec<BenchScene>,
    repeats: usize,
    steps: u64,
    worlds: usize,
    threads: Vec<usize>,
    /// rapier's contact natural frequencies, moving and static [Hz]
    rapier_hertz: [f32; 2],
    /// our sub-steps, when not the engine's default
    substeps: Option<u32>,
    csv: Option<PathBuf>,
    write_scenes: Option<PathBuf>,
    quick: bool,
}

const USAGE: &str = "\
cargo bench --bench piles -- [options]
  --scenes LIST     comma-separated: p30,p30_spheres,p30_cylinders,p100 (default: all)
  --repeats N       timed runs after the warm-up (default 3; 1 with --quick)
  --steps N         steps per run (default 1000; 200 with --quick)
  --worlds N        worlds in the multi-core part (default 8; 2 with --quick)
  --threads LIST    thread counts of the multi-core part (default 1,2)
  --rapier-hertz A,B  rapier's contact frequencies, moving and static [Hz] (default 120,240)
  --substeps N      our sub-steps per step (default: the engine's default)
  --quick           a fast end-to-end check: the defaults above marked --quick
  --csv [PATH]      write the results (default data/bench/piles-<hostname>.csv)
  --write-scenes [DIR]  write the scene files (default data/scenes) and exit";

fn parse_args() -> Result<Options, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut repeats, mut steps, mut worlds) = (None, None, None);
    let mut o = Options {
        scenes: BenchScene::ALL.to_vec(),
        repeats: 3,
        steps: 1000,
        worlds: 8,
        threads: vec![1, 2],
        rapier_hertz: [120.0, 240.0],
        substeps: None,
        csv: None,
        write_scenes: None,
        quick: false,
    };
    let mut i = 0;
    // the value after a flag, or none when the next word is another flag
    let optional = |i: &mut usize| match args.get(*i + 1) {
        Some(v) if !v.starts_with("--") => {
            *i += 1;
            Some(v.clone())
        }
        _ => None,
    };
    let required = |i: &mut usize, flag: &str| optional(i).ok_or_else(|| format!("{flag} needs a value"));
    let number = |s: String, flag: &str| s.parse::<u64>().map_err(|_| format!("{flag}: not a number: {s}"));
    while i < args.len() {
        let flag = args[i].as_str();
        match flag {
            // cargo bench passes --bench to every harness = false target
            "--bench" => {}
            "--quick" => o.quick = true,
            "--repeats" => repeats = Some(number(required(&mut i, flag)?, flag)?.max(1) as usize),
            "--steps" => steps = Some(number(required(&mut i, flag)?, flag)?.max(1)),
            "--worlds" => worlds = Some(number(required(&mut i, flag)?, flag)?.max(1) as usize),
            "--threads" => {
                let list = required(&mut i, flag)?;
                o.threads = list.split(',').map(|t| number(t.trim().into(), flag).map(|n| n.max(1) as usize)).collect::<Result<_, _>>()?;
            }
            "--substeps" => o.substeps = Some(number(required(&mut i, flag)?, flag)?.clamp(1, 64) as u32),
            "--rapier-hertz" => {
                let list = required(&mut i, flag)?;
                let hz: Vec<f32> = list.split(',').filter_map(|t| t.trim().parse().ok()).filter(|h: &f32| *h > 0.0).collect();
                o.rapier_hertz = match hz[..] {
                    [a, b] => [a, b],
                    _ => return Err(format!("{flag}: want two positive frequencies MOVING,STATIC, got {list}")),
                };
            }
            "--scenes" => {
                let list = required(&mut i, flag)?;
                o.scenes = list
                    .split(',')
                    .map(|s| BenchScene::from_name(s).ok_or_else(|| format!("--scenes: unknown scene '{s}' (p30, p30_spheres, p30_cylinders, p100)")))
                    .collect::<Result<_, _>>()?;
            }
            "--csv" => o.csv = Some(optional(&mut i).map(PathBuf::from).unwrap_or_else(default_csv_path)),
            "--write-scenes" => o.write_scenes = Some(PathBuf::from(optional(&mut i).unwrap_or_else(|| "data/scenes".into()))),
            "--help" | "-h" => return Err(String::new()),
            other => return Err(format!("unknown argument '{other}'")),
        }
        i += 1;
    }
    // explicit values win over --quick, in whatever order they came
    o.repeats = repeats.unwrap_or(if o.quick { 1 } else { 3 });
    o.steps = steps.unwrap_or(if o.quick { 200 } else { 1000 });
    o.worlds = worlds.unwrap_or(if o.quick { 2 } else { 8 });
    Ok(o)
}

fn hostname() -> String {
    let raw = std::fs::read_to_string("/etc/hostname").ok().or_else(|| std::env::var("HOSTNAME").ok()).unwrap_or_default();
    let name: String = raw.trim().chars().filter(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_').collect();
    if name.is_empty() {
        "local".into()
    } else {
        name
    }
}

fn default_csv_path() -> PathBuf {
    PathBuf::from(format!("data/bench/piles-{}.csv", hostname()))
}

// ---------------------------------------------------------------------------------------
// one measured configuration

/// What one engine did on one scene at one thread count: timings over the repeats and the
/// physics figures at the end of the last run (of world 0 in a batch).
struct Run {
    scene: &'static str,
    engine: &'static str,
    threads: usize,
    worlds: usize,
    /// dynamic bodies per world
    bodies: usize,
    steps: u64,
    /// wall time of each timed repeat [s]
    secs: Vec<f64>,
    /// deepest overlap in the engine's own contact cache [m]
    max_penetration: f32,
    /// deepest overlap from a fresh parry3d query over every pair [m]
    exact_penetration: f32,
    /// [J]
    kinetic_energy: f64,
    /// dynamic bodies in the bin
    inside: usize,
    /// touching contact points
    contacts: usize,
    /// our stage times summed over the repeats; none for rapier and for batches
    stages: Option<StageTimes>,
    /// running, or how the world failed
    status: String,
    /// batch only: whether every world ended bit-identical to the one-thread single run
    same_as_serial: Option<bool>,
}

impl Run {
    fn median_secs(&self) -> f64 {
        let mut s = self.secs.clone();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        if n % 2 == 1 {
            s[n / 2]
        } else {
            0.5 * (s[n / 2 - 1] + s[n / 2])
        }
    }
    fn world_steps(&self) -> f64 {
        (self.worlds as u64 * self.steps) as f64
    }
    /// world-steps per second (for one world: steps/s), median over repeats
    fn steps_per_s(&self) -> f64 {
        self.world_steps() / self.median_secs()
    }
    fn steps_per_s_min(&self) -> f64 {
        self.world_steps() / self.secs.iter().copied().fold(0.0, f64::max)
    }
    fn steps_per_s_max(&self) -> f64 {
        self.world_steps() / self.secs.iter().copied().fold(f64::INFINITY, f64::min)
    }
    fn body_steps_per_s(&self) -> f64 {
        self.steps_per_s() * self.bodies as f64
    }
    /// (collide, prepare, solve, finish) in percent of the step
    fn stage_pct(&self) -> Option<[f64; 4]> {
        let t = self.stages?;
        let total = t.total().max(1e-300);
        Some([t.collide, t.prepare, t.solve, t.finish].map(|x| 100.0 * x / total))
    }
}

/// The deepest overlap among all pairs of placed shapes of which one moves [m]: the same
/// parry3d query for both engines. `shapes` holds (pose, shape, dynamic).
fn exact_penetration(shapes: &[(Pose, &dyn ParryShape, bool)]) -> f32 {
    let boxes: Vec<_> = shapes.iter().map(|(pose, shape, _)| shape.compute_aabb(pose)).collect();
    let mut deepest = 0.0f32;
    for i in 0..shapes.len() {
        for j in i + 1..shapes.len() {
            let ((pi, si, di), (pj, sj, dj)) = (&shapes[i], &shapes[j]);
            if !(di | dj) || !boxes[i].intersects(&boxes[j]) {
                continue;
            }
            if let Ok(Some(c)) = query::contact(pi, *si, pj, *sj, 0.0) {
                deepest = deepest.max(-c.dist);
            }
        }
    }
    deepest
}

// ---------------------------------------------------------------------------------------
// ours

struct Ours<'a> {
    scene: &'a SceneDesc,
    model: Model,
}

impl Ours<'_> {
    fn run(&self, steps: u64, kernels: Kernels) -> (f64, State, StageTimes) {
        let mut state = State::new(&self.model);
        let mut ws = Workspace::new();
        ws.timing = true;
        ws.kernels = kernels;
        let t0 = Instant::now();
        for _ in 0..steps {
            step(&self.model, &mut state, &mut ws);
        }
        (t0.elapsed().as_secs_f64(), state, ws.times())
    }

    fn figures(&self, state: &State) -> (f32, f32, f64, usize, usize, String) {
        let m = &self.model;
        let placed: Vec<(Pose, &dyn ParryShape, bool)> = (0..m.body_count())
            .filter_map(|i| {
                let shape = &m.body_shape()[i];
                let pose = shape.parry_pose(state.body_position(m, i as u32), state.body_rotation[i]);
                Some((pose, shape.parry.as_deref()?, m.body_kind()[i] == BodyKind::Dynamic))
            })
            .collect();
        let inside = (0..m.body_count()).filter(|&i| m.body_kind()[i] == BodyKind::Dynamic && self.scene.is_inside(state.body_position(m, i as u32))).count();
        (state.max_penetration(), exact_penetration(&placed), state.kinetic_energy(m), inside, state.contact_count(), state.status.to_string())
    }

    /// One world on this thread with the contact kernels `kernels` (the batch runs take the
    /// widest).
    fn single(&self, steps: u64, repeats: usize, kernels: Kernels) -> (Run, State) {
        // warm-up, then the timed repeats; physics figures from the last
        self.run(steps, kernels);
        let mut secs = Vec::new();
        let mut stages = StageTimes::default();
        let mut last = None;
        for _ in 0..repeats {
            let (s, state, times) = self.run(steps, kernels);
            secs.push(s);
            stages.add(&times);
            last = Some(state);
        }
        let state = last.expect("at least one repeat");
        let (max_penetration, exact_penetration, kinetic_energy, inside, contacts, status) = self.figures(&state);
        let run = Run {
            scene: scene_name(self.scene),
            engine: if kernels == Kernels::Widest { "ours" } else { "ours-4" },
            threads: 1,
            worlds: 1,
            bodies: self.scene.dynamic_count(),
            steps,
            secs,
            max_penetration,
            exact_penetration,
            kinetic_energy,
            inside,
            contacts,
            stages: Some(stages),
            status,
            same_as_serial: None,
        };
        (run, state)
    }

    fn batch(&self, steps: u64, repeats: usize, worlds: usize, threads: usize, serial: &State) -> Run {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("rayon pool");
        let fresh = vec![State::new(&self.model); worlds];
        // warm-up: a short run wakes the pool's threads
        let mut states = fresh.clone();
        pool.install(|| step_worlds(&self.model, &mut states, steps.min(100)));
        let mut secs = Vec::new();
        for _ in 0..repeats {
            states = fresh.clone();
            let t0 = Instant::now();
            pool.install(|| step_worlds(&self.model, &mut states, steps));
            secs.push(t0.elapsed().as_secs_f64());
        }
        let same = states.iter().all(|s| same_state(s, serial));
        let (max_penetration, exact_penetration, kinetic_energy, inside, contacts, status) = self.figures(&states[0]);
        Run {
            scene: scene_name(self.scene),
            engine: "ours",
            threads,
            worlds,
            bodies: self.scene.dynamic_count(),
            steps,
            secs,
            max_penetration,
            exact_penetration,
            kinetic_energy,
            inside,
            contacts,
            stages: None,
            status,
            same_as_serial: Some(same),
        }
    }
}

/// bitwise equality of poses and velocities
fn same_state(a: &State, b: &State) -> bool {
    let bits3 = |v: &[Vec3]| v.iter().flat_map(|x| x.to_array()).map(f32::to_bits).collect::<Vec<_>>();
    let bitsq = |v: &[Quat]| v.iter().flat_map(|x| x.to_array()).map(f32::to_bits).collect::<Vec<_>>();
    a.step == b.step
        && bits3(&a.body_center) == bits3(&b.body_center)
        && bitsq(&a.body_rotation) == bitsq(&b.body_rotation)
        && bits3(&a.body_velocity) == bits3(&b.body_velocity)
        && bits3(&a.body_angular_velocity) == bits3(&b.body_angular_velocity)
}

fn scene_name(scene: &SceneDesc) -> &'static str {
    BenchScene::from_name(&scene.name).map(BenchScene::name).unwrap_or("custom")
}

// ---------------------------------------------------------------------------------------
// rapier

/// rapier3d's fair configuration for these scenes:
/// - `length_unit` 0.035 (the objects' size), so its tolerances scale to the scene;
/// - 2 solver iterations (rapier's iterations are sub-steps, each one PGS and one
///   stabilization pass);
/// - contact softness 120 Hz between moving bodies and, through rapier 0.36's separate
///   `static_contact_softness`, 240 Hz against fixed bodies (`hertz`, `--rapier-hertz`);
///   the damping ratios stay at rapier's default (10);
/// - sleeping off (`can_sleep(false)` on every dynamic body);
/// - everything else at rapier's defaults (contact clustering and recycling on, CCD as
///   configured by default).
///
/// The ground is a fixed 2 m x 2 m x 0.1 m cuboid whose top is z = 0 (a cuboid rather than
/// a half-space keeps rapier's BVH free of infinite boxes). Cylinders are along local y in
/// rapier, so the collider is turned by Rx(90 deg) inside the body: the body frame is ours.
fn rapier_world(scene: &SceneDesc, hertz: [f32; 2]) -> (PhysicsWorld, Vec<RigidBodyHandle>) {
    let mut world = PhysicsWorld::default();
    world.gravity = scene.gravity;
    let p = &mut world.integration_parameters;
    p.dt = scene.dt;
    p.length_unit = 0.035;
    p.num_solver_iterations = 2;
    p.contact_softness.natural_frequency = hertz[0];
    p.static_contact_softness.natural_frequency = hertz[1];

    let mut dynamic = Vec::new();
    for b in &scene.bodies {
        let pose = Pose::from_parts(b.position, b.rotation);
        let body = match b.kind {
            BodyKind::Dynamic => RigidBodyBuilder::dynamic().pose(pose).can_sleep(false),
            _ => RigidBodyBuilder::fixed().pose(pose),
        };
        let collider = match &b.shape {
            ShapeDef::HalfSpace => ColliderBuilder::new(SharedShape::cuboid(1.0, 1.0, 0.05)).position(Pose::from_translation(Vec3::new(0.0, 0.0, -0.05))),
            ShapeDef::Box { half_extents: h } => ColliderBuilder::cuboid(h.x, h.y, h.z),
            ShapeDef::Sphere { radius } => ColliderBuilder::ball(*radius),
            ShapeDef::Cylinder { radius, half_height } => {
                ColliderBuilder::cylinder(*half_height, *radius).position(Pose::from_parts(Vec3::ZERO, Quat::from_rotation_x(FRAC_PI_2)))
            }
            other => unimplemented!("no rapier collider for {other:?}"),
        };
        let collider = collider.density(scene.density).friction(scene.friction).restitution(scene.restitution);
        let (handle, _) = world.insert(body, collider);
        if b.kind == BodyKind::Dynamic {
            dynamic.push(handle);
        }
    }
    (world, dynamic)
}

struct Rapier<'a> {
    scene: &'a SceneDesc,
    hertz: [f32; 2],
}

impl Rapier<'_> {
    fn run(&self, steps: u64) -> (f64, PhysicsWorld, Vec<RigidBodyHandle>) {
        let (mut world, dynamic) = rapier_world(self.scene, self.hertz);
        let t0 = Instant::now();
        for _ in 0..steps {
            world.step();
        }
        (t0.elapsed().as_secs_f64(), world, dynamic)
    }

    fn figures(&self, world: &PhysicsWorld, dynamic: &[RigidBodyHandle]) -> (f32, f32, f64, usize, usize, String) {
        // penetration and touching points from rapier's own manifolds
        let (mut deepest, mut contacts) = (0.0f32, 0usize);
        for pair in world.narrow_phase.contact_pairs() {
            if let PairContacts::Rigid(rigid) = &pair.contacts {
                for p in rigid.manifolds.iter().flat_map(|m| m.points.iter()) {
                    deepest = deepest.max(-p.dist);
                    contacts += (p.dist <= 0.0) as usize;
                }
            }
        }
        let placed: Vec<(Pose, &dyn ParryShape, bool)> = world
            .colliders
            .iter()
            .map(|(_, c)| {
                let moving = c.parent().is_some_and(|b| world.bodies[b].is_dynamic());
                (*c.position(), c.shape(), moving)
            })
            .collect();
        let bodies = dynamic.iter().map(|&h| &world.bodies[h]);
        let energy: f64 = bodies.clone().map(|b| b.kinetic_energy() as f64).sum();
        let inside = bodies.clone().filter(|b| self.scene.is_inside(b.translation())).count();
        let finite = bodies.clone().all(|b| b.translation().is_finite() && b.linvel().is_finite());
        let status = if finite { "running" } else { "diverged: state not finite" };
        (deepest, exact_penetration(&placed), energy, inside, contacts, status.into())
    }

    fn single(&self, steps: u64, repeats: usize) -> Run {
        self.run(steps);
        let mut secs = Vec::new();
        let mut last = None;
        for _ in 0..repeats {
            let (s, world, dynamic) = self.run(steps);
            secs.push(s);
            last = Some((world, dynamic));
        }
        let (world, dynamic) = last.expect("at least one repeat");
        let (max_penetration, exact_penetration, kinetic_energy, inside, contacts, status) = self.figures(&world, &dynamic);
        Run {
            scene: scene_name(self.scene),
            engine: "rapier",
            threads: 1,
            worlds: 1,
            bodies: self.scene.dynamic_count(),
            steps,
            secs,
            max_penetration,
            exact_penetration,
            kinetic_energy,
            inside,
            contacts,
            stages: None,
            status,
            same_as_serial: None,
        }
    }

    fn batch(&self, steps: u64, repeats: usize, worlds: usize, threads: usize) -> Run {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("rayon pool");
        let build = || (0..worlds).map(|_| rapier_world(self.scene, self.hertz)).collect::<Vec<_>>();
        let stepped = |all: &mut Vec<(PhysicsWorld, Vec<RigidBodyHandle>)>, n: u64| {
            pool.install(|| {
                all.par_iter_mut().for_each(|(w, _)| {
                    for _ in 0..n {
                        w.step();
                    }
                })
            })
        };
        let mut all = build();
        stepped(&mut all, steps.min(100));
        let mut secs = Vec::new();
        for _ in 0..repeats {
            all = build();
            let t0 = Instant::now();
            stepped(&mut all, steps);
            secs.push(t0.elapsed().as_secs_f64());
        }
        let (max_penetration, exact_penetration, kinetic_energy, inside, contacts, status) = self.figures(&all[0].0, &all[0].1);
        Run {
            scene: scene_name(self.scene),
            engine: "rapier",
            threads,
            worlds,
            bodies: self.scene.dynamic_count(),
            steps,
            secs,
            max_penetration,
            exact_penetration,
            kinetic_energy,
            inside,
            contacts,
            stages: None,
            status,
            same_as_serial: None,
        }
    }
}

// ---------------------------------------------------------------------------------------
// report

fn si(x: f64) -> String {
    if x >= 1e6 {
        format!("{:.2}M", x / 1e6)
    } else if x >= 1e3 {
        format!("{:.1}k", x / 1e3)
    } else {
        format!("{x:.0}")
    }
}

const HEADER: &str =
    "engine  thr worlds  steps/s med [min, max]    body-steps/s  collide prep  solve finish  pen mm (exact)   KE J       inside contacts status";

fn row(r: &Run) -> String {
    let stages = match r.stage_pct() {
        Some([c, p, s, f]) => format!("{c:6.1}% {p:4.1}% {s:5.1}% {f:5.1}%"),
        None => format!("{:>27}", "-"),
    };
    let range = format!("{} [{}, {}]", si(r.steps_per_s()), si(r.steps_per_s_min()), si(r.steps_per_s_max()));
    let mut status = r.status.clone();
    if let Some(same) = r.same_as_serial {
        status += if same { ", batch == serial" } else { ", batch != serial" };
    }
    format!(
        "{:<7} {:>3} {:>6}  {:<24} {:>12}  {}  {:5.2} ({:5.2})   {:<10.3e} {:>3}/{:<3} {:>6}  {}",
        r.engine,
        r.threads,
        r.worlds,
        range,
        si(r.body_steps_per_s()),
        stages,
        1e3 * r.max_penetration,
        1e3 * r.exact_penetration,
        r.kinetic_energy,
        r.inside,
        r.bodies,
        r.contacts,
        status
    )
}

fn csv_text(runs: &[Run]) -> String {
    let mut s = String::from("scene,engine,threads,bodies,steps,steps_per_s,body_steps_per_s,max_penetration_mm,kinetic_energy,inside,contacts,collide_pct,solve_pct,worlds,exact_penetration_mm\n");
    for r in runs {
        let (collide, solve) = match r.stage_pct() {
            Some([c, _, s, _]) => (format!("{c:.1}"), format!("{s:.1}")),
            None => (String::new(), String::new()),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.1},{:.0},{:.4},{:.6e},{},{},{},{},{},{:.4}",
            r.scene,
            r.engine,
            r.threads,
            r.bodies,
            r.steps,
            r.steps_per_s(),
            r.body_steps_per_s(),
            1e3 * r.max_penetration,
            r.kinetic_energy,
            r.inside,
            r.contacts,
            collide,
            solve,
            r.worlds,
            1e3 * r.exact_penetration
        );
    }
    s
}

/// UTC date and time of now, `YYYY-MM-DD HH:MM` (days to civil date after H. Hinnant).
fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() as i64).unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + (month <= 2) as i64;
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02} UTC", rem / 3600, rem % 3600 / 60)
}

fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

fn main() {
    let o = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("piles: {e}");
            }
            eprintln!("{USAGE}");
            std::process::exit(if e.is_empty() { 0 } else { 2 });
        }
    };

    // scene files only
    if let Some(dir) = &o.write_scenes {
        std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        for s in BenchScene::ALL {
            let path = dir.join(format!("{}.toml", s.name()));
            std::fs::write(&path, s.describe().to_toml()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            println!("wrote {}", path.display());
        }
        return;
    }

    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("piles benchmark: {} on {} ({cores} cores), commit {}", utc_now(), hostname(), git_commit());
    println!(
        "{} steps per run, warm-up + {} repeats, {} worlds in the multi-core part, threads {:?}; sleeping off on both sides",
        o.steps, o.repeats, o.worlds, o.threads
    );
    let ours = BenchScene::P30.describe().settings();
    println!(
        "ours: {} substeps, contact {} Hz / static contact {} Hz, damping ratio {}, sleeping off (engine defaults), contact kernels {} lanes wide (ours-4: four)",
        ours.substeps,
        ours.contact_hertz,
        ours.static_contact_hertz,
        ours.contact_damping_ratio,
        Kernels::Widest.lanes()
    );
    println!(
        "rapier3d 0.36: length_unit 0.035, 2 solver iterations, contact {} Hz / static contact {} Hz (static_contact_softness), damping ratio 10 (default), can_sleep(false)",
        o.rapier_hertz[0], o.rapier_hertz[1]
    );
    println!("pen mm: deepest overlap in the engine's own contacts at the end (exact: fresh parry3d query of every pair, same code for both);");
    println!("        rapier's cached depths and contact counts can be stale (contact recycling): compare the exact figure");
    println!("inside: centre over the inner floor and below the wall tops; contacts: points with separation <= 0 in the engine's cache");

    let mut runs: Vec<Run> = Vec::new();
    for &scene in &o.scenes {
        let desc = scene.describe();
        let mut settings = desc.settings();
        if let Some(n) = o.substeps {
            settings.substeps = n;
        }
        let ours = Ours { scene: &desc, model: build_model(&desc, settings) };
        let rapier = Rapier { scene: &desc, hertz: o.rapier_hertz };
        println!();
        println!("== {}: {} dynamic bodies, {} steps of {} ms ==", scene, desc.dynamic_count(), o.steps, 1e3 * desc.dt);
        println!("{HEADER}");

        // one world, one thread
        let (mine, serial) = ours.single(o.steps, o.repeats, Kernels::Widest);
        println!("{}", row(&mine));
        let theirs = rapier.single(o.steps, o.repeats);
        println!("{}", row(&theirs));
        println!(
            "ours / rapier: body-steps/s x{:.2}; max penetration ours {:.2} mm (exact {:.2}), rapier {:.2} mm (exact {:.2})",
            mine.body_steps_per_s() / theirs.body_steps_per_s(),
            1e3 * mine.max_penetration,
            1e3 * mine.exact_penetration,
            1e3 * theirs.max_penetration,
            1e3 * theirs.exact_penetration
        );
        // the same engine at four lanes, where the processor has wider ones
        if Kernels::Widest.lanes() > 4 {
            let (narrow, end) = ours.single(o.steps, o.repeats, Kernels::Four);
            println!("{}", row(&narrow));
            println!(
                "ours {} lanes / 4 lanes: body-steps/s x{:.2}; the same final state bit for bit: {}",
                Kernels::Widest.lanes(),
                mine.body_steps_per_s() / narrow.body_steps_per_s(),
                if same_state(&end, &serial) { "yes" } else { "NO" }
            );
            runs.push(narrow);
        }
        runs.push(mine);
        runs.push(theirs);

        // many worlds, several threads
        println!("-- {} worlds in parallel --", o.worlds);
        for engine in ["ours", "rapier"] {
            let mut base = None;
            for &threads in &o.threads {
                let r = if engine == "ours" {
                    ours.batch(o.steps, o.repeats, o.worlds, threads, &serial)
                } else {
                    rapier.batch(o.steps, o.repeats, o.worlds, threads)
                };
                let rate = r.body_steps_per_s();
                let &mut (t1, rate1) = base.get_or_insert((threads, rate));
                let scaling = if threads == t1 { String::new() } else { format!("   scaling x{:.2} over {t1} thread(s)", rate / rate1) };
                println!("{}{scaling}", row(&r));
                runs.push(r);
            }
        }
    }

    // is the cost per body the same at 30 and at 100 bodies?
    let single = |scene: &str, engine: &str| runs.iter().find(|r| r.scene == scene && r.engine == engine && r.worlds == 1);
    if single("p30", "ours").is_some() && single("p100", "ours").is_some() {
        println!();
        for engine in ["ours", "rapier"] {
            if let (Some(a), Some(b)) = (single("p30", engine), single("p100", engine)) {
                let (ca, cb) = (1e9 / a.body_steps_per_s(), 1e9 / b.body_steps_per_s());
                println!("linear cost, {engine}: P30 {ca:.0} ns per body-step, P100 {cb:.0} ns per body-step (P100 / P30 x{:.2})", cb / ca);
            }
        }
    }

    if let Some(path) = &o.csv {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        }
        std::fs::write(path, csv_text(&runs)).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        println!();
        println!("wrote {}", path.display());
    }
}
