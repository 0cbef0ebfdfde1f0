//! The protocols of SPEC section 2 as trial runners: OPO (one round, hold exactly p), APT
//! (exactly N_target into the target bin, excess returned) and PTA (empty the source bin).
//!
//! `TrialContext::run(spec, workspace)` runs one trial from its `TrialSpec` and returns its
//! `TrialRecord`: it takes the settled scene of the trial's scene seed (settled once and
//! shared by every hand and protocol that meets it), the model of scene plus hand (built once
//! per cell), and drives the hand through the protocol's rounds. A trial never panics on bad
//! physics: a diverged simulation is the trial's status.

mod count;
mod failure;
mod recorder;
mod round;
mod world;

pub use count::{held, Counting};
pub use round::{opening_for, opo_round, transfer, Relook, HOLD};
pub use world::{home_pose, Descent, Interrupt, Phase, PhaseTimes, TrialModel, TrialWorld};

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use engine::Workspace;

use crate::camera::{DepthCamera, DepthImage};
use crate::hands::HandParams;
use crate::objects::Catalogue;
use crate::params::{ModelParamsKey, TrialParams, Word};
use crate::rng::Rng;
use crate::scenes::{SceneCache, SceneSpec, SettledScene};
use crate::strategies::{self, observe, perceive, ObjectHint, ObservationKind, ObservationNoise, Strategy, StrategyChoice};
use crate::trial::{Protocol, RoundRecord, TrialRecord, TrialSpec, TrialStatus};
use recorder::Recorder;

/// most descents of one round by default: a descent stopped short of its depth backs off
/// and the strategy plans again away from where it was stopped
pub const APPROACH_TRIES: u32 = 3;

/// Settings a sweep may override, by name, with their defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialSettings {
    /// objects in the scene (0: the scene's default for the object and scenario)
    pub n_objects: u32,
    pub counting: Counting,
    pub noise: ObservationNoise,
    /// most rounds of an APT or PTA trial (0: three per object)
    pub round_limit: u32,
    /// simulated-time budget of a trial [s]
    pub time_limit: f64,
    /// what the strategies observe: the pose estimator (the default) or the depth camera
    pub observation: ObservationKind,
    /// the depth camera's width and height [pixels]
    pub camera_resolution: (u32, u32),
    /// the depth camera's noise, standard deviation [m]
    pub camera_noise: f32,
    /// the planned baselines, or the lab's Barrett routine
    pub strategy: StrategyChoice,
    /// the routine's spread of fingers 1 and 2 [rad] (`paper_spread` is twice it, in degrees)
    pub paper_spread: f32,
    /// a user's planner for every round instead of the built-in strategies
    /// (`TrialContext::with_planner`)
    pub planner: Option<Planner>,
    /// how the arm comes down to the grasp
    pub approach: Approach,
    /// most descents of one round
    pub approach_tries: u32,
    /// whether plans keep their drags (`Push::press`; the `wall_drags` setting, default true)
    pub wall_drags: bool,
    /// the errors put on every executed grasp (`explore = true`); `None`: the plan as it is
    pub explore: Option<strategies::Explore>,
}

/// A user's planner, shared by every trial that runs it; trials compare equal when they
/// share the same one.
#[derive(Clone)]
pub struct Planner(pub Arc<dyn Strategy>);

impl std::fmt::Debug for Planner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Planner({})", self.0.name())
    }
}

impl PartialEq for Planner {
    fn eq(&self, other: &Planner) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Strategy for Planner {
    fn name(&self) -> &'static str {
        self.0.name()
    }

    fn unsuitable(&self, hand: &strategies::HandEnvelope, scenario: crate::trial::Scenario) -> Option<String> {
        self.0.unsuitable(hand, scenario)
    }

    fn plan(&self, observation: &strategies::Observation, hand: &strategies::HandEnvelope, p: u32) -> Option<strategies::GraspPlan> {
        self.0.plan(observation, hand, p)
    }
}

impl Default for TrialSettings {
    fn default() -> Self {
        TrialSettings {
            n_objects: 0,
            counting: Counting::Supported,
            noise: ObservationNoise::default(),
            round_limit: 0,
            time_limit: 600.0,
            observation: ObservationKind::Poses,
            // `DepthCamera::over`'s: 3.1 mm a pixel on the floor, a 25 mm object 8 pixels across
            camera_resolution: (160, 120),
            camera_noise: 0.001,
            planner: None,
            strategy: StrategyChoice::Planned,
            paper_spread: strategies::BARRETT_PAPER_SPREAD,
            approach: Approach::Limited,
            approach_tries: APPROACH_TRIES,
            wall_drags: true,
            explore: None,
        }
    }
}

impl TrialSettings {
    /// `plan` as these settings let it run: without its drags when `wall_drags` is off.
    pub fn kept(&self, plan: strategies::GraspPlan) -> strategies::GraspPlan {
        if self.wall_drags {
            return plan;
        }
        let pushes: Vec<strategies::Push> = plan.pushes.as_slice().iter().copied().filter(|push| !push.press).collect();
        strategies::GraspPlan { pushes: strategies::Pushes::of(&pushes).expect("no more pushes than before"), ..plan }
    }

    /// The strategy a round aiming at `p` uses under these settings.
    pub fn strategy_for(&self, env: &strategies::HandEnvelope, p: u32) -> Box<dyn Strategy> {
        if let Some(planner) = &self.planner {
            Box::new(planner.clone())
        } else if self.strategy == StrategyChoice::BarrettPaper {
            Box::new(strategies::BarrettPaper { spread: self.paper_spread })
        } else {
            strategies::default_for(env, p)
        }
    }

    /// The settings of a trial with `params`: the defaults where it leaves them.
    pub fn with_params(mut self, params: &TrialParams) -> TrialSettings {
        if let Some(n) = params.scene.n_objects {
            self.n_objects = n;
        }
        if let Some(counting) = params.counting {
            self.counting = counting;
        }
        if let Some(limit) = params.round_limit {
            self.round_limit = limit;
        }
        if let Some(sd) = params.noise_position {
            self.noise.position = sd as f32;
        }
        if let Some(sd) = params.noise_yaw {
            self.noise.yaw = sd as f32;
        }
        if let Some(kind) = params.observation {
            self.observation = kind;
        }
        if let Some(choice) = params.strategy {
            self.strategy = choice;
        }
        if let Some(degrees) = params.paper_spread {
            self.paper_spread = (0.5 * degrees as f32).to_radians();
        }
        if let Some(approach) = params.approach {
            self.approach = approach;
        }
        if let Some(tries) = params.approach_tries {
            self.approach_tries = tries;
        }
        if let Some(on) = params.wall_drags {
            self.wall_drags = on;
        }
        if params.explore == Some(true) {
            let d = strategies::Explore::default();
            let sd = |x: Option<f64>, default: f32| x.map_or(default, |x| x as f32);
            self.explore = Some(strategies::Explore {
                position: sd(params.explore_position, d.position),
                yaw: sd(params.explore_yaw, d.yaw),
                opening: sd(params.explore_opening, d.opening),
            });
        }
        self
    }
}

/// How the arm comes down to the grasp (the sweep's `approach` setting).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum Approach {
    /// the arm's force-limited descent: it presses on what the hand lands on with at most
    /// the arm's `push_force`, holds still while the objects push back harder and moves on when
    /// they give, and grasps where it stands once they have not given for `PRESS_WAIT`
    #[default]
    Limited,
    /// to the planned depth, whatever it meets and however hard (an arm that follows its path
    /// exactly, as a simulator's position-driven arm does)
    Direct,
    /// the arm's guarded move: it stops once the objects push the hand back with the arm's
    /// `guard_force`
    Guarded,
}

impl Word for Approach {
    const ALL: &'static [Approach] = &[Approach::Limited, Approach::Direct, Approach::Guarded];
    fn name(self) -> &'static str {
        match self {
            Approach::Limited => "limited",
            Approach::Direct => "direct",
            Approach::Guarded => "guarded",
        }
    }
}

type ModelKey = (String, String, u8, u32, ModelParamsKey);

/// What trials share: the catalogue, settled scenes and built models. Safe to share between
/// threads; caches fill on first use, and what they hold depends only on their keys.
pub struct TrialContext {
    pub catalogue: &'static Catalogue,
    pub scenes: SceneCache,
    models: Mutex<BTreeMap<ModelKey, Arc<TrialModel>>>,
    planner: Option<Planner>,
}

impl Default for TrialContext {
    fn default() -> Self {
        TrialContext { catalogue: Catalogue::builtin(), scenes: SceneCache::new(), models: Mutex::new(BTreeMap::new()), planner: None }
    }
}

/// A trial that could not be set up (an unknown name, a bad value): what the sweep layer
/// reports before running anything.
#[derive(Clone, Debug, PartialEq)]
pub struct SetupError(pub String);

impl TrialContext {
    pub fn new() -> Self {
        Self::default()
    }

    /// A context whose scene cache holds at most `capacity` settled scenes (the default
    /// holds `scenes::SCENE_CACHE_CAPACITY`); evicted scenes are settled again, to the same
    /// bits, when asked for.
    pub fn with_scene_cache(mut self, capacity: usize) -> Self {
        self.scenes = SceneCache::with_capacity(capacity);
        self
    }

    /// Runs every round of its trials with a user's planner instead of the built-in
    /// strategies (which the sweep's `strategy` setting chooses among); records name it.
    pub fn with_planner(mut self, planner: impl Strategy + 'static) -> Self {
        self.planner = Some(Planner(Arc::new(planner)));
        self
    }

    /// A trial's settings: the defaults with `params` applied, and this context's planner.
    pub fn settings(&self, params: &TrialParams) -> TrialSettings {
        TrialSettings { planner: self.planner.clone(), ..TrialSettings::default().with_params(params) }
    }

    /// The scene of a trial.
    pub fn scene(&self, spec: &TrialSpec, settings: &TrialSettings) -> Result<Arc<SettledScene>, SetupError> {
        let object = self.catalogue.get(&spec.cell.object).map_err(|e| SetupError(e.to_string()))?;
        let params = object.params().with_overrides(&spec.params.objects).map_err(SetupError)?;
        let mut scene = SceneSpec::new(object, spec.cell.scenario, spec.scene_seed).with_params(params);
        scene.layout = scene.layout.with_overrides(&spec.params.scene);
        let count = match settings.n_objects {
            0 => crate::scenes::trial_count(object, spec.cell.scenario, spec.cell.protocol, spec.cell.target, &scene.layout),
            n => n,
        };
        scene = scene.with_count(count);
        self.scenes.get(&scene).map_err(|e| SetupError(e.to_string()))
    }

    /// The shared model of a trial's cell; the hand's parameters are read only to build it.
    fn model(&self, spec: &TrialSpec, scene: &SettledScene) -> Result<Arc<TrialModel>, SetupError> {
        let key = (spec.cell.hand.clone(), spec.cell.object.clone(), spec.cell.scenario as u8, scene.spec.n_objects, spec.params.model_key());
        if let Some(m) = self.models.lock().expect("model cache").get(&key) {
            return Ok(m.clone());
        }
        let hand = HandParams::builtin(&spec.cell.hand).map_err(|e| SetupError(e.0))?;
        let built = Arc::new(TrialModel::build(scene, &hand).map_err(SetupError)?);
        Ok(self.models.lock().expect("model cache").entry(key).or_insert(built).clone())
    }

    /// Runs one trial.
    pub fn run(&self, spec: &TrialSpec, ws: &mut Workspace) -> TrialRecord {
        self.run_profiled(spec, ws).0
    }

    /// Runs one trial and says where its wall time went.
    pub fn run_profiled(&self, spec: &TrialSpec, ws: &mut Workspace) -> (TrialRecord, PhaseTimes) {
        let clock = Instant::now();
        let settings = self.settings(&spec.params);
        let mut record = empty_record(spec, &settings);
        let setup = (|| {
            let scene = self.scene(spec, &settings)?;
            let model = self.model(spec, &scene)?;
            Ok::<_, SetupError>((scene, model))
        })();
        let (scene, model) = match setup {
            Ok(parts) => parts,
            Err(e) => {
                record.status = TrialStatus::SetupFailed;
                record.message = e.0;
                record.wall_seconds = clock.elapsed().as_secs_f64();
                return (record, PhaseTimes::default());
            }
        };
        let setup_wall = clock.elapsed().as_secs_f64();
        record.n_objects = scene.spec.n_objects;
        let env = model.envelope;
        let physics_before = ws.times();
        let mut world = TrialWorld::new(&model, &scene, ws, settings.time_limit);
        world.approach = settings.approach;
        world.approach_tries = settings.approach_tries;
        world.explore = settings.explore;
        world.recorder = Recorder::new(spec.record);
        world.seed = spec.seed;
        let mut rng = Rng::new(spec.seed);
        let outcome = match spec.cell.protocol {
            Protocol::Opo => run_opo(&mut world, spec, &settings, &env, &mut rng, &mut record),
            Protocol::Apt | Protocol::Pta => run_transfers(&mut world, spec, &settings, &env, &mut rng, &mut record),
        };
        record.status = match outcome {
            Ok(status) => status,
            Err(Interrupt::Diverged(why)) => {
                let body = match world.state.status {
                    engine::Status::Diverged { body, .. } => world.model().body_name().get(body as usize).map_or("?", |n| n.as_str()),
                    engine::Status::Running => "-",
                };
                record.message = format!("{why} (body {body}) in {} at t = {:.3} s", world.phase.name(), world.time());
                TrialStatus::Diverged
            }
            Err(Interrupt::HandError(why)) => {
                record.message = format!("{why} (in {} at t = {:.3} s)", world.phase.name(), world.time());
                TrialStatus::HandError
            }
            Err(Interrupt::OutOfTime) => {
                // the state is sound: say what the bins hold when the time ran out
                if spec.cell.protocol != Protocol::Opo {
                    let layout = world.shared.layout;
                    let (delivered, in_source) = (world.objects_in(&layout.target), world.objects_in(&layout.source));
                    record.q = delivered;
                    record.lost = (world.objects().len() as u32).saturating_sub(delivered + in_source);
                }
                TrialStatus::RoundLimit
            }
        };
        record.sim_steps = world.steps;
        record.rounds = record.round_records.len() as u32;
        let sum = |f: fn(&RoundRecord) -> f64| record.round_records.iter().map(f).sum::<f64>();
        record.t_approach = sum(|r| r.t_approach);
        record.t_grasp = sum(|r| r.t_grasp);
        record.t_lift = sum(|r| r.t_lift);
        record.t_opo = sum(|r| r.t_opo);
        record.t_transfer = sum(|r| r.t_transfer);
        record.t_total = record.t_opo + record.t_transfer;
        record.feasible = record.round_records.first().is_some_and(|r| r.feasible);
        record.wall_seconds = clock.elapsed().as_secs_f64();
        let mut profile = world.profile;
        profile.settle = setup_wall;
        profile.physics = world.ws.times().since(&physics_before);
        (profile.observe, profile.plan) = (world.observe_wall.get(), world.plan_wall.get());
        (record, profile)
    }
}

fn empty_record(spec: &TrialSpec, settings: &TrialSettings) -> TrialRecord {
    TrialRecord::empty(spec.clone(), settings.counting, settings.observation, TrialStatus::Ok)
}

/// What the robot sees over the source (or target) bin before a round, as `settings` say
/// (pose estimates with their noise, or the depth camera), and where its arm stands.
pub fn observe_bin(world: &TrialWorld, from_target: bool, settings: &TrialSettings, rng: &mut Rng) -> strategies::Observation {
    let (observation, camera, image) = world::timed(&world.observe_wall, || look(world, from_target, settings, rng));
    // the record's own image is the recorder's time, not the robot's
    Recorder::keep_look(world, &observation, &camera, image.as_ref());
    strategies::Observation { tcp_yaw: world.tcp_yaw(), ..observation }
}

/// The observation of a bin, the camera over it, and its image when the strategy observes
/// through it.
fn look(world: &TrialWorld, from_target: bool, settings: &TrialSettings, rng: &mut Rng) -> (strategies::Observation, DepthCamera, Option<DepthImage>) {
    let layout = &world.shared.layout;
    let bin = if from_target { &layout.target } else { &layout.source };
    let first = world.objects().first();
    let (width, height) = settings.camera_resolution;
    let camera = DepthCamera::over(bin).with_resolution(width, height).with_noise(settings.camera_noise);
    let (observation, image) = match (settings.observation, first) {
        (ObservationKind::Depth, Some(&first)) => {
            // the camera over the bin sees the scene's bodies, not the hand waiting above it;
            // its noise draws from a stream of its own
            let scene = world.shared.scene.range();
            let image = camera.render_filtered(world.model(), &world.state, |b| scene.contains(&b), &mut Rng::new(rng.next_u64()));
            // the robot knows which object type it picks
            let hint = ObjectHint::of(&world.model().body_shape()[first as usize].def);
            (perceive(&image, &camera, bin, hint), Some(image))
        }
        _ => (observe(world.model(), &world.state, world.objects(), bin, settings.noise, rng), None),
    };
    (observation, camera, image)
}

/// Plans an OPO round from a new look over the source (or target) bin, ranking last the
/// grasps centred at `avoid` (`observe_round`).
#[allow(clippy::too_many_arguments)]
fn plan_round(
    world: &TrialWorld,
    strategy: &dyn Strategy,
    env: &strategies::HandEnvelope,
    p: u32,
    from_target: bool,
    avoid: &[glam::Vec2],
    settings: &TrialSettings,
    rng: &mut Rng,
) -> Option<strategies::GraspPlan> {
    let observation = observe_round(world, from_target, avoid, settings, rng);
    planned(world, strategy, &observation, env, p, settings)
}

/// `strategy`'s plan for `observation`, as the trial's settings let it run (`TrialSettings::kept`):
/// every plan a round executes comes from here.
fn planned(
    world: &TrialWorld,
    strategy: &dyn Strategy,
    observation: &strategies::Observation,
    env: &strategies::HandEnvelope,
    p: u32,
    settings: &TrialSettings,
) -> Option<strategies::GraspPlan> {
    world.plan(strategy, observation, env, p).map(|plan| settings.kept(plan))
}

fn run_opo(
    world: &mut TrialWorld,
    spec: &TrialSpec,
    settings: &TrialSettings,
    env: &strategies::HandEnvelope,
    rng: &mut Rng,
    record: &mut TrialRecord,
) -> Result<TrialStatus, Interrupt> {
    let p = spec.cell.target.max(1);
    let strategy = settings.strategy_for(env, p);
    record.strategy = strategy.name();
    let Some(plan) = plan_round(world, strategy.as_ref(), env, p, false, &[], settings, rng) else {
        return Ok(TrialStatus::Infeasible);
    };
    let rim = world.shared.layout.source.wall_height;
    let mut relook = |world: &TrialWorld, stopped: &[glam::Vec2], rng: &mut Rng| plan_round(world, strategy.as_ref(), env, p, false, stopped, settings, rng);
    let outcome = opo_round(world, env, &plan, p, 0, rim, settings.counting, rng, &mut relook)?;
    record.q = outcome.record.q;
    record.success = outcome.record.q == p;
    record.round_records.push(outcome.record);
    Ok(TrialStatus::Ok)
}

fn run_transfers(
    world: &mut TrialWorld,
    spec: &TrialSpec,
    settings: &TrialSettings,
    env: &strategies::HandEnvelope,
    rng: &mut Rng,
    record: &mut TrialRecord,
) -> Result<TrialStatus, Interrupt> {
    let layout = world.shared.layout;
    let home = world.shared.home.0;
    let all = spec.cell.protocol == Protocol::Pta;
    let n = world.objects().len() as u32;
    let goal = if all { n } else { spec.cell.target };
    let limit = if settings.round_limit > 0 { settings.round_limit } else { 3 * n.max(goal) };
    // the strategy of the multi-object rounds (single picks fall back to the hand's own)
    record.strategy = settings.strategy_for(env, goal.max(2)).name();
    let mut round = 0;
    let mut missed = Vec::new();
    loop {
        let delivered = world.objects_in(&layout.target);
        let in_source = world.objects_in(&layout.source);
        // done?
        if all && in_source == 0 {
            break;
        }
        if !all && delivered == goal {
            break;
        }
        if round >= limit {
            record.q = delivered;
            record.lost = n - delivered - in_source;
            return Ok(TrialStatus::RoundLimit);
        }
        // excess in the target bin goes back; otherwise pick what remains
        let returning = !all && delivered > goal;
        let remaining = if returning {
            delivered - goal
        } else if all {
            in_source
        } else {
            goal - delivered
        };
        let Some((p, plan)) = choose_round(world, env, remaining.min(env.max_p), returning, &missed, settings, rng) else {
            record.q = delivered;
            record.lost = n - delivered - in_source;
            return Ok(TrialStatus::Infeasible);
        };
        let (from, to) = if returning { (&layout.target, &layout.source) } else { (&layout.source, &layout.target) };
        let mut relook = |world: &TrialWorld, stopped: &[glam::Vec2], rng: &mut Rng| {
            let avoid: Vec<glam::Vec2> = missed.iter().chain(stopped).copied().collect();
            plan_round(world, settings.strategy_for(env, p).as_ref(), env, p, returning, &avoid, settings, rng)
        };
        let mut outcome = opo_round(world, env, &plan, p, round, from.wall_height, settings.counting, rng, &mut relook)?;
        // an empty hand has nothing to carry: it lets go and goes home (still timed as the
        // round's transfer)
        let to_centre = if outcome.held.is_empty() { from.centre } else { drop_spot(to, round) };
        outcome.record.t_transfer = transfer(world, to_centre, to.wall_height.max(from.wall_height), home)?;
        outcome.record.returning = returning;
        outcome.record.delivered = world.bodies_in(&outcome.held, to);
        if outcome.held.is_empty() {
            // where the hand closed, not where the round's first descent came down
            missed.push(outcome.closed_at);
        }
        if returning {
            record.returned += outcome.record.q;
        }
        record.round_records.push(outcome.record);
        round += 1;
    }
    let delivered = world.objects_in(&layout.target);
    let in_source = world.objects_in(&layout.source);
    record.q = delivered;
    record.lost = n.saturating_sub(delivered + in_source);
    record.success = if all { in_source == 0 } else { delivered == goal };
    Ok(if all && record.lost > 0 { TrialStatus::ObjectsLost } else { TrialStatus::Ok })
}

/// Where round `round` releases over `bin`: the centre, then a quarter of the floor out
/// towards each corner in turn, so that deliveries spread over the floor instead of standing
/// in a tower above the rim (traced: the fourth cube released over the centre rested at
/// z = 0.12 m on three others in a 0.10 m bin).
fn drop_spot(bin: &crate::scenes::BinDef, round: u32) -> glam::Vec2 {
    const SPOTS: [(f32, f32); 5] = [(0.0, 0.0), (0.25, 0.25), (-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25)];
    let (x, y) = SPOTS[round as usize % SPOTS.len()];
    bin.centre + bin.inner * glam::Vec2::new(x, y)
}

/// What a round sees: the bin as `observe_bin` does, and where the trial's earlier rounds
/// closed on nothing or the round's descents were stopped (`missed`).
fn observe_round(world: &TrialWorld, from_target: bool, missed: &[glam::Vec2], settings: &TrialSettings, rng: &mut Rng) -> strategies::Observation {
    strategies::Observation { missed: missed.to_vec(), ..observe_bin(world, from_target, settings, rng) }
}

/// Chooses this round's p (SPEC 2.2 step 2): the largest p up to `most` whose plan the
/// strategy judges feasible, or feasible after the pushes it plans, else a single pick (its
/// best plan, feasible or not). One observation serves every candidate p, as one camera shot
/// would.
fn choose_round(
    world: &TrialWorld,
    env: &strategies::HandEnvelope,
    most: u32,
    from_target: bool,
    missed: &[glam::Vec2],
    settings: &TrialSettings,
    rng: &mut Rng,
) -> Option<(u32, strategies::GraspPlan)> {
    let observation = observe_round(world, from_target, missed, settings, rng);
    let mut fallback = None;
    for p in (1..=most.max(1)).rev() {
        let plan = planned(world, settings.strategy_for(env, p).as_ref(), &observation, env, p, settings);
        match plan {
            Some(plan) if plan.feasible || !plan.pushes.is_empty() => return Some((p, plan)),
            Some(plan) if p == 1 => fallback = Some((1, plan)),
            _ => {}
        }
    }
    fallback
}
