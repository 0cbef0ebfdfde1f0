//! Random piles for fuzzing the engine: every shape, sizes from 5 to 80 mm, masses from 1 g
//! to 1 kg (ratios up to 1000:1), friction 0 to 1.5, restitution 0 to 1, thrown in at up to
//! 5 m/s, all drawn from one seed. `run` steps one for a while and says how it ended; the
//! suite runs a few hundred (`tests/fuzz.rs`), `cargo run --release --example fuzz_piles`
//! ten thousand.
//!
//! The bodies start apart, on a grid of 90 mm cells (the largest body fits one) in layers over
//! an open bin, so any overlap the engine meets is its own making: a wall of the bin hit at
//! 5 m/s by a 5 mm sphere, a 1 kg box landing on a 1 g cone, thin plates on spinning capsules.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use engine::{BodyDef, BodyKind, MassDef, MaterialDef, Model, ModelBuilder, Quat, Settings, ShapeDef, State, Status, Vec3, Workspace};

use crate::rng::Rng;

/// cell of the start grid [m]: the largest body (80 mm) fits with room to turn
const CELL: f32 = 0.09;
/// cells across x and y per layer
const GRID: (usize, usize) = (4, 3);
/// fewest and most bodies in a pile
pub const BODIES: (u64, u64) = (6, 24);
/// the range of a body's size [m] and mass [kg], drawn log-uniform
pub const SIZE: (f32, f32) = (0.005, 0.08);
pub const MASS: (f32, f32) = (0.001, 1.0);
/// the most a body is thrown in with [m/s]
pub const MAX_SPEED: f32 = 5.0;

/// How a fuzzed pile ended.
#[derive(Clone, Debug, PartialEq)]
pub enum FuzzOutcome {
    /// ran to the end, every state finite
    Ran,
    /// the engine reported a divergence (its status, with the step and body)
    Diverged(String),
    /// the engine said it was running but a state is not finite: a missed check
    NotFinite(String),
    /// the model was refused or the step panicked: a bug
    Panicked(String),
}

/// The pile of `seed`: its model and start state.
pub fn pile(seed: u64) -> (Arc<Model>, State) {
    let mut rng = Rng::derived(seed, &[crate::rng::name_key("fuzz_pile")]);
    let mut b = ModelBuilder::new(Settings::default());
    let floor = b.add_material(MaterialDef::new("floor", rng.range_f32(0.0, 1.5), rng.range_f32(0.0, 1.0)));
    b.add_body(BodyDef::new("ground", BodyKind::Static, ShapeDef::HalfSpace).with_material(floor));
    let (w, d, h, t) = (GRID.0 as f32 * CELL, GRID.1 as f32 * CELL, 0.12, 0.01);
    for (k, (x, y, hx, hy)) in
        [(0.5 * w + t, 0.0, t, 0.5 * d + 2.0 * t), (-0.5 * w - t, 0.0, t, 0.5 * d + 2.0 * t), (0.0, 0.5 * d + t, 0.5 * w, t), (0.0, -0.5 * d - t, 0.5 * w, t)]
            .into_iter()
            .enumerate()
    {
        let wall = BodyDef::new(format!("wall_{k}"), BodyKind::Static, ShapeDef::Box { half_extents: Vec3::new(hx, hy, 0.5 * h) });
        b.add_body(wall.with_material(floor).at(Vec3::new(x, y, 0.5 * h), Quat::IDENTITY));
    }
    let n = BODIES.0 + rng.below(BODIES.1 - BODIES.0 + 1);
    for i in 0..n as usize {
        let (cx, cy, layer) = (i % GRID.0, (i / GRID.0) % GRID.1, i / (GRID.0 * GRID.1));
        let centre = Vec3::new((cx as f32 + 0.5) * CELL - 0.5 * w, (cy as f32 + 0.5) * CELL - 0.5 * d, 0.05 + CELL * layer as f32);
        let material = b.add_material(MaterialDef::new(format!("m{i}"), rng.range_f32(0.0, 1.5), rng.range_f32(0.0, 1.0)));
        let body = BodyDef::new(format!("body_{i}"), BodyKind::Dynamic, shape(&mut rng))
            .with_material(material)
            .with_mass(MassDef::Mass(log_uniform(&mut rng, MASS)))
            .at(centre, rng.rotation());
        let speed = rng.range_f32(0.0, MAX_SPEED);
        let direction = Vec3::new(rng.gaussian_f32(0.0, 1.0), rng.gaussian_f32(0.0, 1.0), rng.gaussian_f32(0.0, 1.0)).normalize_or(Vec3::Z);
        let spin = Vec3::new(rng.gaussian_f32(0.0, 1.0), rng.gaussian_f32(0.0, 1.0), rng.gaussian_f32(0.0, 1.0)) * rng.range_f32(0.0, 30.0);
        b.add_body(BodyDef { velocity: direction * speed, angular_velocity: spin, ..body });
    }
    let model = Arc::new(b.build().expect("a fuzzed pile is a valid model"));
    let state = State::new(&model);
    (model, state)
}

fn log_uniform(rng: &mut Rng, (lo, hi): (f32, f32)) -> f32 {
    (lo.ln() + rng.f32() * (hi.ln() - lo.ln())).exp()
}

/// One shape of any kind; every dimension between 5 and 80 mm.
fn shape(rng: &mut Rng) -> ShapeDef {
    let mut size = || log_uniform(rng, SIZE);
    let (a, b, c) = (size(), size(), size());
    let kind = rng.below(7);
    match kind {
        0 => ShapeDef::Sphere { radius: 0.5 * a },
        1 => ShapeDef::Box { half_extents: 0.5 * Vec3::new(a, b, c) },
        2 => ShapeDef::Cylinder { radius: 0.5 * a, half_height: 0.5 * b },
        3 => ShapeDef::Cone { radius: 0.5 * a, half_height: 0.5 * b },
        // a capsule's length is at least its diameter
        4 => ShapeDef::Capsule { radius: 0.5 * a.min(b), half_height: 0.5 * a.max(b) },
        5 => ShapeDef::Ellipsoid { radii: 0.5 * Vec3::new(a, b, c) },
        _ => {
            // eight points in an a x b x c box: a random convex hull
            let points = (0..8).map(|_| Vec3::new(rng.range_f32(-0.5, 0.5) * a, rng.range_f32(-0.5, 0.5) * b, rng.range_f32(-0.5, 0.5) * c)).collect();
            ShapeDef::Convex { points }
        }
    }
}

/// Steps the pile of `seed` for `seconds` (on `ws`) and says how it ended.
pub fn run(seed: u64, seconds: f32, ws: &mut Workspace) -> FuzzOutcome {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let (model, mut state) = pile(seed);
        let steps = (seconds / model.settings().dt).round() as u64;
        for _ in 0..steps {
            engine::step(&model, &mut state, ws);
            if !state.status.is_running() {
                break;
            }
        }
        match &state.status {
            Status::Diverged { .. } => FuzzOutcome::Diverged(state.status.to_string()),
            Status::Running => match first_not_finite(&state) {
                Some(body) => FuzzOutcome::NotFinite(format!("{} is not finite at step {}", model.body_name()[body], state.step)),
                None => FuzzOutcome::Ran,
            },
        }
    }));
    outcome.unwrap_or_else(|panic| {
        let text = panic.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| panic.downcast_ref::<String>().cloned()).unwrap_or_default();
        *ws = Workspace::new();
        FuzzOutcome::Panicked(text)
    })
}

fn first_not_finite(state: &State) -> Option<usize> {
    (0..state.body_center.len()).find(|&i| {
        !(state.body_center[i].is_finite()
            && state.body_rotation[i].is_finite()
            && state.body_velocity[i].is_finite()
            && state.body_angular_velocity[i].is_finite())
    })
}

/// Counts of a batch of fuzzed piles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FuzzCounts {
    pub ran: u64,
    pub diverged: u64,
    pub not_finite: u64,
    pub panicked: u64,
    /// the first few seeds that did not run through, with what happened
    pub failures: Vec<(u64, FuzzOutcome)>,
}

impl FuzzCounts {
    pub fn add(&mut self, seed: u64, outcome: FuzzOutcome) {
        match &outcome {
            FuzzOutcome::Ran => self.ran += 1,
            FuzzOutcome::Diverged(_) => self.diverged += 1,
            FuzzOutcome::NotFinite(_) => self.not_finite += 1,
            FuzzOutcome::Panicked(_) => self.panicked += 1,
        }
        if outcome != FuzzOutcome::Ran && self.failures.len() < 20 {
            self.failures.push((seed, outcome));
        }
    }

    /// Folds another batch in, its failures after this one's (merge in seed order for a
    /// result that does not depend on the split).
    pub fn merge(mut self, other: FuzzCounts) -> FuzzCounts {
        self.ran += other.ran;
        self.diverged += other.diverged;
        self.not_finite += other.not_finite;
        self.panicked += other.panicked;
        self.failures.extend(other.failures);
        self.failures.sort_by_key(|(seed, _)| *seed);
        self.failures.truncate(20);
        self
    }
}
