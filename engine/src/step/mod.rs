//! One step of one world, as a short pipeline of named stages:
//!
//! 1. collide: broad phase, narrow phase, contact cache (`collide`)
//! 2. wake islands that something moving touches (`sleep`)
//! 3. prepare: hot body records (angular velocities through the implicit gyroscopic step,
//!    `integrate::gyroscopic`), contact constraints and rolling resistance
//!    (`solver::rolling`)
//! 4. per sub-step: integrate velocities, warm start, solve with bias, integrate positions,
//!    relax without bias
//! 5. restitution, store impulses, write poses back
//! 6. sleep islands at rest, check for divergence
//!
//! `step(model, state, workspace)` reads the shared model, writes only the world's state, and
//! uses the workspace as scratch that any world may reuse: nothing in it survives from one
//! step to the next that could change a result (`tests/determinism.rs` checks every shape
//! pair on a used and a fresh workspace).

mod check;
mod integrate;
mod sleep;

pub use check::check_divergence;
pub use integrate::{finalize_bodies, integrate_positions, integrate_velocities};
pub use sleep::Islands;

use std::time::Instant;

use glam::{Mat3, Mat3A, Vec3};

use crate::collide::{is_active, NarrowPhase};
use crate::model::{BodyKind, Model};
use crate::solver::contact::{self, ContactConstraint, ContactStep};
use crate::solver::joint::{self, CouplingConstraint, JointConstraint};
use crate::solver::rolling::{self, RollingConstraint};
use crate::solver::{Colouring, Kernels, Softness, WideContacts};
use crate::state::{BodyState, State};

/// Wall time spent per stage, summed over the steps since the last reset [s].
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct StageTimes {
    pub collide: f64,
    pub prepare: f64,
    pub solve: f64,
    pub finish: f64,
    pub steps: u64,
}

impl StageTimes {
    /// the time spent since `earlier`, a reading of the same workspace
    pub fn since(&self, earlier: &StageTimes) -> StageTimes {
        StageTimes {
            collide: self.collide - earlier.collide,
            prepare: self.prepare - earlier.prepare,
            solve: self.solve - earlier.solve,
            finish: self.finish - earlier.finish,
            steps: self.steps - earlier.steps,
        }
    }
    pub fn total(&self) -> f64 {
        self.collide + self.prepare + self.solve + self.finish
    }
    pub fn add(&mut self, other: &StageTimes) {
        self.collide += other.collide;
        self.prepare += other.prepare;
        self.solve += other.solve;
        self.finish += other.finish;
        self.steps += other.steps;
    }
}

/// Scratch for stepping: reused across steps and across worlds, never read before it is
/// written in a step, so its contents never reach results.
#[derive(Default)]
pub struct Workspace {
    pub(crate) narrow: NarrowPhase,
    pub(crate) islands: Islands,
    pub(crate) bodies: Vec<BodyState>,
    pub(crate) inv_inertia: Vec<Mat3>,
    pub(crate) contacts: Vec<ContactConstraint>,
    /// indices of the manifolds solved this step
    pub(crate) active_manifolds: Vec<u32>,
    pub(crate) joints: Vec<JointConstraint>,
    /// per model joint, its place in `joints` this step (`NOT_SOLVED`: none)
    pub(crate) joint_slots: Vec<u32>,
    pub(crate) couplings: Vec<CouplingConstraint>,
    pub(crate) colouring: Colouring,
    pub(crate) wide_contacts: WideContacts,
    pub(crate) rolling: Vec<RollingConstraint>,
    /// which contact kernels to run (default: the widest the processor has); the results are
    /// bitwise the same with any, the choice is for checking that they are and for timing
    pub kernels: Kernels,
    pub(crate) times: StageTimes,
    /// measure stage times (a few clock reads per step)
    pub timing: bool,
    /// run every stage even in a step in which nothing moves (`still_step` takes it in a few
    /// writes, to the same state): for checking that it does
    pub full_steps_when_still: bool,
}

impl Workspace {
    pub fn new() -> Self {
        Self::default()
    }

    /// Where the steps' wall time went, summed since the workspace was made (with `timing`).
    pub fn times(&self) -> StageTimes {
        self.times
    }
}

/// Brings the contact cache up to date with the bodies' poses without stepping: what a
/// consumer that placed bodies by hand reads contacts from.
pub fn update_contacts(model: &Model, state: &mut State, ws: &mut Workspace) {
    ws.narrow.update(model, state);
}

/// Advances `state` by `model.settings.dt`. A world that has diverged does not move.
pub fn step(model: &Model, state: &mut State, ws: &mut Workspace) {
    if !state.status.is_running() {
        return;
    }
    let settings = &model.settings;
    let clock = ws.timing.then(Instant::now);

    // kinematic bodies are awake exactly when they move; without sleeping, every dynamic body
    // is awake
    let mut anything_moves = false;
    for i in 0..model.body_count() {
        match model.body_kind[i] {
            BodyKind::Kinematic => state.body_awake[i] = state.body_velocity[i] != Vec3::ZERO || state.body_angular_velocity[i] != Vec3::ZERO,
            BodyKind::Dynamic if !settings.sleeping => state.body_awake[i] = true,
            _ => {}
        }
        anything_moves |= is_active(model, state, i);
    }
    if !ws.full_steps_when_still && !anything_moves {
        still_step(model, state, ws);
        return;
    }

    // collide
    ws.narrow.update(model, state);
    if settings.sleeping {
        ws.islands.wake(model, state);
    }
    let t_collide = ws.timing.then(Instant::now);

    // prepare
    prepare_bodies(model, state, ws);
    // colour the manifolds that involve a moving body, then build their constraints in
    // colour order
    ws.active_manifolds.clear();
    for (k, m) in state.manifolds.iter().enumerate() {
        if ws.bodies[m.a as usize].moves() || ws.bodies[m.b as usize].moves() {
            ws.active_manifolds.push(k as u32);
        }
    }
    // a step without contacts to solve may take fewer sub-steps (`Settings::free_substeps`)
    let substeps = settings.substeps_for(!ws.active_manifolds.is_empty());
    let contact_step = ContactStep::new(settings, substeps);
    let manifolds = &state.manifolds;
    ws.colouring.colour(ws.active_manifolds.iter().map(|&k| (manifolds[k as usize].a, manifolds[k as usize].b)), &ws.bodies);
    for slot in ws.colouring.order.iter_mut() {
        *slot = ws.active_manifolds[*slot as usize];
    }
    // wide: one wide constraint per four or eight manifolds of a colour, the overflow
    // scalar; scalar: every constraint scalar, in the same order
    let scalar_from = ws.wide_contacts.prepare(ws.kernels, &contact_step, manifolds, &ws.colouring, &ws.bodies, &ws.inv_inertia);
    ws.contacts.clear();
    for &k in &ws.colouring.order[scalar_from..] {
        ws.contacts.push(contact::prepare(&contact_step, &manifolds[k as usize], k, &ws.bodies, &ws.inv_inertia));
    }
    // rolling resistance, for the pairs that have it, in the same order
    ws.rolling.clear();
    for &k in &ws.colouring.order {
        if manifolds[k as usize].rolling > 0.0 {
            ws.rolling.extend(rolling::prepare(&manifolds[k as usize], k, &ws.inv_inertia));
        }
    }
    let h = contact_step.h;
    let joint_soft = Softness::new(settings.joint_hertz.min(0.25 / h), settings.joint_damping_ratio, h);
    // stored joint impulses are per sub-step of a contact step: rescaled to this step's
    let impulse_scale = h / settings.substep_dt();
    prepare_joints(model, state, ws, joint_soft, h, impulse_scale);
    let t_prepare = ws.timing.then(Instant::now);

    // sub-steps: all warm starts before any solve, so every solver sees every stored impulse
    for _ in 0..substeps {
        integrate_velocities(&mut ws.bodies, settings.gravity, h);
        joint::warm_start(&ws.joints, &mut ws.bodies);
        joint::warm_start_couplings(&ws.couplings, &ws.joints, &mut ws.bodies);
        ws.wide_contacts.warm_start(&mut ws.bodies);
        contact::warm_start(&ws.contacts, &mut ws.bodies);
        rolling::warm_start(&ws.rolling, &mut ws.bodies);
        solve_all::<true>(ws, &contact_step, joint_soft);
        integrate_positions(&mut ws.bodies, h, integrate::MAX_ROTATION_PER_STEP / substeps as f32);
        solve_all::<false>(ws, &contact_step, joint_soft);
    }
    ws.wide_contacts.apply_restitution(&contact_step, &mut ws.bodies);
    contact::apply_restitution(&contact_step, &mut ws.contacts, &mut ws.bodies);
    let t_solve = ws.timing.then(Instant::now);

    // finish
    ws.wide_contacts.store_impulses(&mut state.manifolds);
    contact::store_impulses(&ws.contacts, &mut state.manifolds);
    rolling::store_impulses(&ws.rolling, &mut state.manifolds);
    finalize_bodies(&ws.bodies, state);
    store_joints(model, state, ws, h, 1.0 / impulse_scale);
    if settings.sleeping {
        ws.islands.sleep(model, state);
    }
    tick(model, state);
    check_divergence(model, state);

    if let (Some(t0), Some(t1), Some(t2), Some(t3)) = (clock, t_collide, t_prepare, t_solve) {
        let t4 = Instant::now();
        let times = &mut ws.times;
        times.collide += (t1 - t0).as_secs_f64();
        times.prepare += (t2 - t1).as_secs_f64();
        times.solve += (t3 - t2).as_secs_f64();
        times.finish += (t4 - t3).as_secs_f64();
        times.steps += 1;
    }
}

/// A step in which nothing moves (every dynamic body asleep, every kinematic body standing
/// still), as the full pipeline would take it without running it: the broad phase finds no
/// pair with a moving body, so every manifold is kept as it is; no body is integrated; no
/// joint is solved, so each keeps its stored impulses and stands still; no island wakes or
/// falls asleep. A hand holding its objects at rest, or a world waiting with its piles asleep,
/// steps for the cost of this loop (a Barrett APT trial from a cube pile spent 8% of its wall
/// time on such steps of its holds, 20 us each); `tests/still_steps.rs` checks that the
/// states are the same to the bit.
fn still_step(model: &Model, state: &mut State, ws: &mut Workspace) {
    // every joint is one `store_joints` did not solve: it stands still where it was measured
    state.joint_velocity.fill(0.0);
    tick(model, state);
    if ws.timing {
        ws.times.steps += 1;
    }
}

/// One step more on the world's clock.
fn tick(model: &Model, state: &mut State) {
    state.step += 1;
    state.time = state.step as f64 * model.settings.dt as f64;
}

/// One pass over every constraint: joints, couplings, then contacts (the wide lanes, then the
/// scalar ones: the overflow run, or all of them when the scalar twin is forced).
fn solve_all<const USE_BIAS: bool>(ws: &mut Workspace, contact_step: &ContactStep, joint_soft: Softness) {
    let h = contact_step.h;
    joint::solve::<USE_BIAS>(&mut ws.joints, &mut ws.bodies, h);
    joint::solve_couplings::<USE_BIAS>(&mut ws.couplings, &ws.joints, &mut ws.bodies, joint_soft, h);
    ws.wide_contacts.solve::<USE_BIAS>(contact_step, &mut ws.bodies);
    contact::solve::<USE_BIAS>(contact_step, &mut ws.contacts, &mut ws.bodies);
    rolling::solve(&mut ws.rolling, &mut ws.bodies);
}

/// Joint and coupling constraints from the state at the start of the step, for the joints
/// that can move something: a joint between two bodies fixed this step (asleep, or kinematic
/// and standing still) has nothing to solve, and keeps its stored impulses and readings until
/// one of them moves. A sleeping hand holding an object cost a third of its trial's step
/// before (its joints solved every sub-step to no effect). A coupling is solved with both its
/// joints, or not at all.
fn prepare_joints(model: &Model, state: &State, ws: &mut Workspace, soft: Softness, h: f32, impulse_scale: f32) {
    ws.joints.clear();
    ws.couplings.clear();
    // which joints are solved (any slot but `NOT_SOLVED`; numbered below)
    let mut slots = std::mem::take(&mut ws.joint_slots);
    slots.clear();
    slots.extend(model.joints.iter().map(|j| if ws.bodies[j.body_a as usize].moves() || ws.bodies[j.body_b as usize].moves() { 0 } else { NOT_SOLVED }));
    for c in &model.couplings {
        if slots[c.driver as usize] != NOT_SOLVED || slots[c.follower as usize] != NOT_SOLVED {
            slots[c.driver as usize] = 0;
            slots[c.follower as usize] = 0;
        }
    }
    for i in 0..model.joints.len() {
        if slots[i] == NOT_SOLVED {
            continue;
        }
        slots[i] = ws.joints.len() as u32;
        let jc = joint::prepare(
            model,
            i,
            &state.body_center,
            &state.body_rotation,
            &ws.bodies,
            &ws.inv_inertia,
            state.joint_motor[i],
            state.joint_spring_rest[i],
            state.joint_impulses[i].scaled(impulse_scale),
            soft,
            h,
        );
        ws.joints.push(jc);
    }
    for (i, c) in model.couplings.iter().enumerate() {
        let (driver, follower) = (slots[c.driver as usize], slots[c.follower as usize]);
        if driver == NOT_SOLVED {
            continue;
        }
        ws.couplings.push(CouplingConstraint {
            coupling: i as u32,
            driver,
            follower,
            ratio: c.ratio,
            offset: c.offset,
            max_effort: c.max_effort,
            impulse: state.coupling_impulse[i] * impulse_scale,
        });
    }
    ws.joint_slots = slots;
}

/// the slot of a joint not solved this step (`Workspace::joint_slots`)
const NOT_SOLVED: u32 = u32::MAX;

/// Joint impulses back into the state for warm starting (scaled by `to_stored`, to a contact
/// step's sub-step), and the joint readings.
fn store_joints(model: &Model, state: &mut State, ws: &Workspace, h: f32, to_stored: f32) {
    for j in &ws.joints {
        let i = j.joint as usize;
        state.joint_impulses[i] = j.impulses.scaled(to_stored);
        state.joint_motor_effort[i] = j.impulses.motor / h;
        state.joint_spring_effort[i] = j.impulses.spring / h;
        let (q, rate) = joint::measure(model, i, &state.body_center, &state.body_rotation, &state.body_velocity, &state.body_angular_velocity);
        state.joint_position[i] = q;
        state.joint_velocity[i] = rate;
    }
    // a joint not solved joins two bodies at rest: it stands still where it was measured
    for (i, &slot) in ws.joint_slots.iter().enumerate() {
        if slot == NOT_SOLVED {
            state.joint_velocity[i] = 0.0;
        }
    }
    for c in &ws.couplings {
        state.coupling_impulse[c.coupling as usize] = c.impulse * to_stored;
    }
}

/// Hot records from the state: awake dynamic bodies move under gravity and contacts, moving
/// kinematic bodies at their set velocity, everything else is fixed this step.
fn prepare_bodies(model: &Model, state: &State, ws: &mut Workspace) {
    ws.bodies.clear();
    ws.inv_inertia.clear();
    for i in 0..model.body_count() {
        let awake = state.body_awake[i];
        let (record, inv_inertia) = match model.body_kind[i] {
            // an isotropic body's inertia is the same in every frame and it turns freely
            // without a gyroscopic term: nothing to rotate, nothing to solve
            BodyKind::Dynamic if awake && model.body_isotropic[i] => {
                let record = BodyState::moving(state.body_velocity[i], state.body_angular_velocity[i], model.body_inv_mass[i], BodyState::MOTION_DYNAMIC);
                (record, model.body_inv_inertia[i])
            }
            BodyKind::Dynamic if awake => {
                // in SIMD matrices, which round as the scalar ones do
                let r = Mat3A::from_quat(state.body_rotation[i]);
                let inv_i = r * Mat3A::from(model.body_inv_inertia[i]) * r.transpose();
                let w = integrate::gyroscopic(r, model.body_inertia[i].into(), state.body_angular_velocity[i].into(), model.settings.dt);
                let record = BodyState::moving(state.body_velocity[i], w.into(), model.body_inv_mass[i], BodyState::MOTION_DYNAMIC);
                (record, inv_i.into())
            }
            BodyKind::Kinematic if awake => {
                let record = BodyState::moving(state.body_velocity[i], state.body_angular_velocity[i], 0.0, BodyState::MOTION_KINEMATIC);
                (record, Mat3::ZERO)
            }
            _ => (BodyState::FIXED, Mat3::ZERO),
        };
        ws.bodies.push(record);
        ws.inv_inertia.push(inv_inertia);
    }
    // a fixed body for the empty lanes of wide constraints
    ws.bodies.push(BodyState::FIXED);
    ws.inv_inertia.push(Mat3::ZERO);
}
