//! One trial's world: the shared model of scene plus hand, the trial's state, the hand's
//! controller, and the stepping helpers the protocols use. The model is built once per
//! (hand, object, scenario, count, parameters) and shared by every trial of it; a trial starts
//! from the settled scene of its scene seed, restored into a fresh state.

use std::cell::Cell;
use std::sync::Arc;
use std::time::Instant;

use engine::step::StageTimes;
use engine::{BodyId, Model, ModelBuilder, Quat, Settings, State, Vec3, Workspace};

use super::recorder::Recorder;
use super::Approach;
use crate::hands::{Grip, HandBodies, HandController, HandError, HandParams, HandStatus};
use crate::scenes::{Layout, SceneBodies, SettledScene};
use crate::strategies::{Explore, GraspPlan, HandEnvelope, Observation, Strategy};

/// The collision group of the hand's links.
pub const HAND_GROUP: u32 = 1;

/// The parts of a trial's model that every trial of a cell shares.
pub struct TrialModel {
    pub model: Arc<Model>,
    pub scene: SceneBodies,
    pub hand: Arc<HandBodies>,
    /// the hand's links and its palm: what touches the objects
    pub hand_bodies: Vec<BodyId>,
    pub layout: Layout,
    /// the TCP's start pose, where every round begins and ends
    pub home: (Vec3, Quat),
    /// the hand as the planners see it (`strategies::envelope`), derived once with the model:
    /// the Barrett's reach by opening takes its fingers' kinematics at 17 openings
    pub envelope: HandEnvelope,
}

/// Sub-steps of a trial's steps in which no contact involves a moving body: the hand in free
/// air, released objects falling (`engine::Settings::free_substeps`). Those are most of an APT
/// or PTA trial's steps where the piles sleep; at 1 instead of 4 (measured at ccde57d) the
/// trials benchmark ran 1.4-1.8x the simulated seconds per wall second on APT and PTA cells
/// (1.2-1.7x on OPO), and the medium OPO sweep held p in 580 of 1,200 rounds instead of 571
/// (cells moved by at most 3 of 20 either way, as any change of rounding moves them). The
/// settled scenes keep every sub-step.
const FREE_SUBSTEPS: u32 = 1;

impl TrialModel {
    /// Scene and hand in one model, the hand fully open at its home pose above the source bin.
    pub fn build(scene: &SettledScene, hand: &HandParams) -> Result<TrialModel, String> {
        let layout = scene.spec.layout;
        let home = home_pose(&layout);
        let settings = Settings { free_substeps: Some(FREE_SUBSTEPS), ..scene.spec.settings.clone() };
        let mut builder = ModelBuilder::new(settings);
        let bodies = scene.add_to(&mut builder);
        let hand_bodies = hand.add_to(&mut builder, home.0, home.1, HAND_GROUP);
        let model = builder.build().map_err(|e| format!("trial model: {e}"))?;
        let touching: Vec<BodyId> = hand_bodies.links.iter().map(|l| l.body).chain(std::iter::once(hand_bodies.palm)).collect();
        Ok(TrialModel {
            model: Arc::new(model),
            scene: bodies,
            hand: Arc::new(hand_bodies),
            hand_bodies: touching,
            layout,
            home,
            envelope: crate::strategies::envelope(hand),
        })
    }
}

/// The TCP's home: 0.15 m above the source bin's rim, over its centre, palm down.
pub fn home_pose(layout: &Layout) -> (Vec3, Quat) {
    let c = layout.source.centre;
    (Vec3::new(c.x, c.y, layout.source.wall_height + 0.15), Quat::IDENTITY)
}

impl From<HandError> for Interrupt {
    fn from(e: HandError) -> Interrupt {
        Interrupt::HandError(e.0)
    }
}

/// The protocol phases, for the wall-time profile of a trial.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Phase {
    Approach,
    Grasp,
    Lift,
    Hold,
    Transfer,
}

impl Phase {
    pub const ALL: [Phase; 5] = [Phase::Approach, Phase::Grasp, Phase::Lift, Phase::Hold, Phase::Transfer];
    pub fn name(self) -> &'static str {
        match self {
            Phase::Approach => "approach",
            Phase::Grasp => "grasp",
            Phase::Lift => "lift",
            Phase::Hold => "hold",
            Phase::Transfer => "transfer",
        }
    }
}

/// Where a trial's wall time went [s] (`TrialContext::run_profiled`).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// setting up: the scene's settling when it was not cached, and the model's build
    pub settle: f64,
    /// stepping, per protocol phase (`Phase` order): the controller and the physics below
    pub phases: [f64; 5],
    /// of the stepping: the hand controller's commands before each step
    pub controller: f64,
    /// of the stepping: the engine's stages; measured only on a `Workspace` with `timing` on,
    /// zero otherwise
    pub physics: StageTimes,
    /// outside the stepping: the observations (poses with noise, or the depth camera and
    /// perception) and the strategies' planning
    pub observe: f64,
    pub plan: f64,
}

impl PhaseTimes {
    /// adds another trial's times, field by field
    pub fn add(&mut self, other: &PhaseTimes) {
        self.settle += other.settle;
        for (sum, t) in self.phases.iter_mut().zip(other.phases) {
            *sum += t;
        }
        self.controller += other.controller;
        self.physics.add(&other.physics);
        self.observe += other.observe;
        self.plan += other.plan;
    }
}

/// Adds the wall time of `f` to `total`.
pub(super) fn timed<T>(total: &Cell<f64>, f: impl FnOnce() -> T) -> T {
    let clock = Instant::now();
    let out = f();
    total.set(total.get() + clock.elapsed().as_secs_f64());
    out
}

/// Why a protocol stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum Interrupt {
    /// the simulation blew up (the engine's reason)
    Diverged(String),
    /// the strategy asked the hand or arm for what it cannot do: the robot failing, not the
    /// simulation
    HandError(String),
    /// the trial's simulated-time budget ran out
    OutOfTime,
}

/// how long, in all, a force-limited descent holds at the arm's push force for what it presses
/// on to give before it grasps from where it stands [s] [assumption]. Objects that can give
/// give at once: a first version, which waited 0.3 or 1 s at a stretch, held the Robotiq's
/// pairs from piles alike (neighbours jammed against others do not give at all). Backing off
/// 2 or 5 mm before closing cost the Barrett 2 of 40 single picks on 12 cubes: its fingers
/// then meet the cube higher still. A drag's press (`round::drag`) holds as long.
pub(super) const PRESS_WAIT: f64 = 0.3;
/// how far a stroke in force mode goes between two readings of the wrist's force [m]
const PRESSED_STEP: f32 = 0.002;
/// how far a stroke in force mode moves the TCP up or down on one reading [m]
const PRESS_CORRECTION: f32 = 0.0005;
/// the deepest a stroke in force mode presses below the height it started at [m]
const PRESS_DEEPEST: f32 = 0.01;
/// how far above the planned depth a descent that ended there was stopped by the objects [m]:
/// well above the arm's path error, well below a finger landing on a neighbour (17-19 mm over
/// 35 mm cubes)
const STOPPED_SHORT: f32 = 0.001;

/// How a descent to a grasp ended (`TrialWorld::descend`).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Descent {
    /// the most the objects pushed the hand back up on the way [N]
    pub force: f32,
    /// the TCP's height where it ended [m]
    pub depth: f32,
    /// the hand came down on the objects: they stopped it above the grasp depth (force-limited
    /// or guarded), or pushed a direct one back up with more than the arm's guard force
    pub landed: bool,
}

pub struct TrialWorld<'a> {
    pub shared: &'a TrialModel,
    pub state: State,
    pub hand: HandController,
    pub ws: &'a mut Workspace,
    pub steps: u64,
    /// the simulated-time budget of the trial [s]
    pub time_limit: f64,
    /// the phase the protocol is in, and the wall time spent per phase
    pub phase: Phase,
    pub profile: PhaseTimes,
    /// wall time of the observations and of planning, which read the world without changing it
    pub observe_wall: Cell<f64>,
    pub plan_wall: Cell<f64>,
    /// how the arm comes down to a grasp (`approach` setting)
    pub approach: Approach,
    /// most descents of one round (`approach_tries` setting; a world built directly takes the
    /// trials' default, so a probe's rounds come down as a sweep's do): one stopped short of
    /// its depth backs off and the strategy plans again from a new look
    pub approach_tries: u32,
    /// while `Some`, every object a hand link presses on in any step is added (sorted): what
    /// the fingers met during a close
    pub touched: Option<Vec<BodyId>>,
    /// the trial's seed, for the streams a round derives from it (exploration, recorded images)
    pub seed: u64,
    /// the errors put on every executed grasp, with the `explore` setting
    pub explore: Option<Explore>,
    /// what the rounds record for datasets, and the last look they keep
    pub recorder: Recorder,
    last: HandStatus,
}

impl<'a> TrialWorld<'a> {
    pub fn new(shared: &'a TrialModel, scene: &SettledScene, ws: &'a mut Workspace, time_limit: f64) -> TrialWorld<'a> {
        let mut state = State::new(&shared.model);
        scene.restore(&shared.scene, &shared.model, &mut state);
        let hand = HandController::new(shared.hand.clone());
        let last = hand.status();
        TrialWorld {
            shared,
            state,
            hand,
            ws,
            steps: 0,
            time_limit,
            phase: Phase::Approach,
            profile: PhaseTimes::default(),
            observe_wall: Cell::new(0.0),
            plan_wall: Cell::new(0.0),
            approach: Approach::default(),
            approach_tries: super::APPROACH_TRIES,
            touched: None,
            seed: 0,
            explore: None,
            recorder: Recorder::default(),
            last,
        }
    }

    pub fn model(&self) -> &Model {
        &self.shared.model
    }

    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// `strategy`'s plan for `observation`, its wall time counted as planning.
    pub fn plan(&self, strategy: &dyn Strategy, observation: &Observation, env: &HandEnvelope, p: u32) -> Option<GraspPlan> {
        timed(&self.plan_wall, || strategy.plan(observation, env, p))
    }

    /// One step: the hand's commands, then physics.
    pub fn step(&mut self) -> Result<HandStatus, Interrupt> {
        let clock = Instant::now();
        let model = &self.shared.model;
        self.last = self.hand.before_step(model, &mut self.state);
        self.profile.controller += clock.elapsed().as_secs_f64();
        engine::step(model, &mut self.state, self.ws);
        self.steps += 1;
        if let Some(touched) = self.touched.as_mut() {
            for b in super::count::touching_hand(&self.state, &self.shared.scene.objects, &self.shared.hand_bodies) {
                if let Err(at) = touched.binary_search(&b) {
                    touched.insert(at, b);
                }
            }
        }
        self.profile.phases[self.phase as usize] += clock.elapsed().as_secs_f64();
        if !self.state.status.is_running() {
            return Err(Interrupt::Diverged(self.state.status.to_string()));
        }
        if self.state.time > self.time_limit {
            return Err(Interrupt::OutOfTime);
        }
        Ok(self.last)
    }

    /// Steps until simulated time `t` [s].
    pub fn run_until(&mut self, t: f64) -> Result<(), Interrupt> {
        let half_step = 0.5 * self.model().settings().dt as f64;
        while self.state.time + half_step < t {
            self.step()?;
        }
        Ok(())
    }

    /// Steps until the fingers report `done`, at most `timeout` seconds; returns the grip.
    pub fn until_grip(&mut self, timeout: f64, done: impl Fn(Grip) -> bool) -> Result<Grip, Interrupt> {
        let end = self.state.time + timeout;
        loop {
            let status = self.step()?;
            if done(status.grip) || self.state.time >= end {
                return Ok(status.grip);
            }
        }
    }

    /// The yaw about world z of the TCP's pose at the end of the arm's moves so far [rad].
    pub fn tcp_yaw(&self) -> f32 {
        crate::camera::yaw_of(self.hand.path().end_pose().1)
    }

    /// Moves the TCP to a pose at the arm's limits, starting now; steps until it arrives and
    /// returns the move's (start, end) times.
    pub fn move_tcp(&mut self, position: Vec3, yaw: f32) -> Result<(f64, f64), Interrupt> {
        self.move_tcp_with(position, yaw, None)
    }

    /// `move_tcp` no faster than `speed` [m/s] (`None`: the arm's limit).
    pub fn move_tcp_with(&mut self, position: Vec3, yaw: f32, speed: Option<f32>) -> Result<(f64, f64), Interrupt> {
        let now = self.state.time as f32;
        let limits = speed.map(|speed| {
            let arm = self.shared.hand.params.arm_limits();
            engine::motion::MotionLimits { speed: speed.min(arm.speed), ..arm }
        });
        let (start, end) = self.hand.move_to(position, Some(Quat::from_rotation_z(yaw)), limits, now)?;
        self.run_until(end as f64)?;
        Ok((start as f64, end as f64))
    }

    /// Comes down to the grasp at `position` as the trial's `approach` says, and says how it
    /// ended.
    pub fn descend(&mut self, position: Vec3, yaw: f32) -> Result<Descent, Interrupt> {
        let arm = &self.shared.hand.params;
        let (guard, push) = (arm.guard_force(), arm.push_force());
        let force = match self.approach {
            Approach::Limited => self.move_tcp_limited(position, yaw, push, PRESS_WAIT)?,
            Approach::Direct => self.move_tcp_guarded(position, yaw, f32::INFINITY)?,
            Approach::Guarded => self.move_tcp_guarded(position, yaw, guard)?,
        };
        let depth = self.tcp_position().z;
        let landed = match self.approach {
            // going straight down, which nothing stops: pushed back as hard as the guard
            Approach::Direct => force > guard,
            Approach::Limited | Approach::Guarded => depth > position.z + STOPPED_SHORT,
        };
        Ok(Descent { force, depth, landed })
    }

    /// Where the TCP stands now [m].
    pub fn tcp_position(&self) -> Vec3 {
        self.hand.hand().tcp_pose(self.model(), &self.state).0
    }

    /// A stroke in force mode, as an arm keeps a set force on what it drags: from where the TCP
    /// stands along to `to` in the plane at no more than `speed` [m/s], in steps of
    /// `PRESSED_STEP`, pressing `PRESS_CORRECTION` deeper on a step that starts with the wrist
    /// reading less than half `force` [N] and easing off as much above twice it, between the
    /// height it started at and `PRESS_DEEPEST` below.
    pub fn stroke_pressing(&mut self, to: glam::Vec2, yaw: f32, force: f32, speed: f32) -> Result<(), Interrupt> {
        let start = self.tcp_position();
        let stroke = to - start.truncate();
        let steps = (stroke.length() / PRESSED_STEP).ceil().max(1.0) as u32;
        let mut z = start.z;
        for k in 1..=steps {
            let read = self.hand_object_force().z;
            if read < 0.5 * force {
                z = (z - PRESS_CORRECTION).max(start.z - PRESS_DEEPEST);
            } else if read > 2.0 * force {
                z = (z + PRESS_CORRECTION).min(start.z);
            }
            let at = start.truncate() + stroke * (k as f32 / steps as f32);
            self.move_tcp_with(at.extend(z), yaw, Some(speed))?;
        }
        Ok(())
    }

    /// A force-limited descent: towards `position` at the arm's limits, pressing on what the
    /// hand meets with at most `limit` [N] (the vertical part of the force at the wrist). Above
    /// it the arm holds still; once the objects give (the force falls back to `limit`) it moves
    /// on. It ends at `position`, or where it stands once it has been held for `wait` [s] in
    /// all. Returns the largest force met.
    pub fn move_tcp_limited(&mut self, position: Vec3, yaw: f32, limit: f32, wait: f64) -> Result<f32, Interrupt> {
        let rotation = Some(Quat::from_rotation_z(yaw));
        let (_, mut end) = self.hand.move_to(position, rotation, None, self.state.time as f32)?;
        let dt = self.model().settings().dt as f64;
        let (mut most, mut held, mut holding) = (0.0f32, 0.0f64, false);
        // counted in steps held, not since the first hold: a descent that starts and stops
        // over and over still ends
        while held < wait && (holding || self.state.time + 0.5 * dt < end as f64) {
            self.step()?;
            let force = self.hand_object_force().z;
            most = most.max(force);
            if holding {
                held += dt;
            }
            if force > limit && !holding {
                self.hand.stop_arm();
                holding = true;
            } else if force <= limit && holding && held < wait {
                // once the wait is spent the arm stays where it stopped and the hand closes
                // there (it moved on before, unbounded, through the close)
                end = self.hand.move_to(position, rotation, None, self.state.time as f32)?.1;
                holding = false;
            }
        }
        Ok(most)
    }

    /// A guarded descent (the arm's guarded move): towards `position` at the arm's
    /// limits until it arrives or the objects push the hand back up with more than `guard`
    /// [N] (the vertical part of the force at the wrist), where the arm stops at once.
    /// Returns the largest such force met (above `guard` exactly when the guard stopped it).
    pub fn move_tcp_guarded(&mut self, position: Vec3, yaw: f32, guard: f32) -> Result<f32, Interrupt> {
        let now = self.state.time as f32;
        let (_, end) = self.hand.move_to(position, Some(Quat::from_rotation_z(yaw)), None, now)?;
        let half_step = 0.5 * self.model().settings().dt as f64;
        let mut most = 0.0f32;
        while self.state.time + half_step < end as f64 {
            self.step()?;
            // the wrist feels the objects push back against the descent
            let force = self.hand_object_force().z;
            most = most.max(force);
            if force > guard {
                self.hand.stop_arm();
                // one step for the palm to take the stop
                self.step()?;
                return Ok(most);
            }
        }
        Ok(most)
    }

    /// The contact force the scene's objects put on the hand in the last sub-step, summed as
    /// a vector [N]: what a force sensor at the wrist reads (less the hand's own weight).
    pub fn hand_object_force(&self) -> Vec3 {
        let object = |b: &BodyId| self.objects().binary_search(b).is_ok();
        let hand = &self.shared.hand_bodies;
        let h = self.model().settings().substep_dt();
        let mut force = Vec3::ZERO;
        for m in self.state.contacts() {
            // the manifold's normal points from a to b: b is pushed along it, a against it
            let sign = if hand.contains(&m.b) && object(&m.a) {
                1.0
            } else if hand.contains(&m.a) && object(&m.b) {
                -1.0
            } else {
                continue;
            };
            force += sign * m.normal_impulse / h * m.normal;
        }
        force
    }

    /// The index in the scene (0 .. n_objects) of each of `bodies`, objects of this world.
    pub fn object_indices(&self, bodies: &[BodyId]) -> Vec<u32> {
        bodies.iter().filter_map(|b| self.objects().binary_search(b).ok()).map(|i| i as u32).collect()
    }

    pub fn objects(&self) -> &[BodyId] {
        &self.shared.scene.objects
    }

    /// How many of the scene's objects are in `bin`: over its floor, at any height (a round
    /// counts with the hand empty, and an object resting on others may stand above the rim).
    pub fn objects_in(&self, bin: &crate::scenes::BinDef) -> u32 {
        self.bodies_in(self.objects(), bin)
    }

    /// How many of `bodies` are over `bin`'s floor, at any height.
    pub fn bodies_in(&self, bodies: &[BodyId], bin: &crate::scenes::BinDef) -> u32 {
        bodies.iter().filter(|&&b| bin.over_floor(self.state.body_position(self.model(), b))).count() as u32
    }
}
