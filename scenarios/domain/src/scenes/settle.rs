//! Settling: step a scene until it is at rest, with a cap on simulated time.
//!
//! At rest means one of:
//!
//! - asleep: every object is asleep (the engine puts an island to sleep once all its bodies
//!   have moved slower than its sleep speeds for `time_to_sleep`);
//! - quiet: for `quiet_time`, the objects' kinetic energy has stayed below `0.5 M v_rest^2`
//!   (M their total mass, `v_rest` the rest speed: "as if every object crept at `v_rest`")
//!   and no object's centre has moved faster than `v_rest`: the energy alone let one cube
//!   of a 30-cube pile topple at sqrt(30) v_rest, and go on toppling when a trial woke it;
//! - still: for twice `quiet_time`, no object's centre of mass has moved more than
//!   `rest_drift` from where it was at the start of that time (long enough that an object
//!   beginning to topple moves further). This catches the object that jitters or wobbles in
//!   place and keeps the energy up (a tall cylinder leaning on another can rock on its rim
//!   indefinitely) while the scene as a whole no longer changes.
//!
//! Sleeping islands cost almost nothing per step, so a pile whose lower layers have come to
//! rest simulates only its top.
//!
//! Two things make a settled scene a clean starting point, and neither is part of a trial's
//! physics. While settling, every awake object's velocity and angular velocity decay at
//! `damping` (a factor 1 / (1 + damping dt) per step), standing in for the rolling resistance
//! and air drag the engine does not model: without it spheres, and cylinders or cones on
//! their side, roll on a flat floor for ever. And when settling stops, every object is put at
//! rest (zero velocities) and to sleep, so a trial starts from a still scene that costs nothing
//! to step until a hand touches it, which wakes what it touches. Sleeping objects keep their
//! contacts and impulses, so a woken pile carries its weight from the first step.

use std::time::Instant;

use engine::{BodyId, BodyKind, Model, State, Workspace};

/// When settling stops.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SettleOptions {
    /// cap on simulated time [s]
    pub max_time: f64,
    /// the rest speed of the kinetic-energy test [m/s]
    pub rest_speed: f32,
    /// how long the kinetic energy must stay below the threshold [s]
    pub quiet_time: f64,
    /// velocity decay rate while settling [1/s]
    pub damping: f32,
    /// the largest drift over twice `quiet_time` of a scene that counts as still [m]
    pub rest_drift: f32,
    /// how many times objects that ended outside the source bin are dropped in again and the
    /// scene settled anew
    pub redrops: u32,
}

impl SettleOptions {
    /// A dropped pile: up to 5 s, at rest below 5 mm/s or within 2 mm for 0.25 s, damping
    /// 4/s (a rolling sphere loses 98% of its speed in a second), up to 3 re-drops.
    pub fn pile() -> SettleOptions {
        SettleOptions { max_time: 5.0, rest_speed: 0.005, quiet_time: 0.25, damping: 4.0, rest_drift: 0.002, redrops: 3 }
    }

    /// A layer placed on the floor: up to 1 s, at rest below 5 mm/s or within 2 mm for 0.1 s,
    /// damping 4/s, up to 3 re-drops (onto the layer: a surface object that strays is put back
    /// as a pile object would be).
    pub fn surface() -> SettleOptions {
        SettleOptions { max_time: 1.0, rest_speed: 0.005, quiet_time: 0.1, damping: 4.0, rest_drift: 0.002, redrops: 3 }
    }

    pub fn check(&self) -> Result<(), String> {
        if !(self.max_time.is_finite() && self.max_time > 0.0) {
            return Err(format!("settle.max_time: must be positive [s], got {}", self.max_time));
        }
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        if ![self.rest_speed as f64, self.quiet_time, self.damping as f64, self.rest_drift as f64].into_iter().all(non_negative) {
            return Err(format!(
                "settle: rest_speed, quiet_time, damping and rest_drift must be zero or positive, got {}, {}, {} and {}",
                self.rest_speed, self.quiet_time, self.damping, self.rest_drift
            ));
        }
        Ok(())
    }
}

/// How settling ended.
#[derive(Clone, Debug, PartialEq)]
pub enum SettleStatus {
    /// every object asleep
    Asleep,
    /// kinetic energy below the threshold for the quiet time
    Quiet,
    /// no object drifted more than `rest_drift` over twice the quiet time
    Still,
    /// still moving at the time cap
    TimeCap,
    /// the simulation diverged (the engine's status, as text)
    Diverged(String),
}

impl SettleStatus {
    /// whether the scene came to rest
    pub fn settled(&self) -> bool {
        matches!(self, SettleStatus::Asleep | SettleStatus::Quiet | SettleStatus::Still)
    }

    pub fn name(&self) -> &'static str {
        match self {
            SettleStatus::Asleep => "asleep",
            SettleStatus::Quiet => "quiet",
            SettleStatus::Still => "still",
            SettleStatus::TimeCap => "time_cap",
            SettleStatus::Diverged(_) => "diverged",
        }
    }
}

/// What settling did.
#[derive(Clone, Debug, PartialEq)]
pub struct SettleReport {
    pub status: SettleStatus,
    /// simulated time when settling stopped [s]
    pub time: f64,
    pub steps: u64,
    /// objects dropped in again, over all re-drops
    pub redropped: u32,
    /// wall time [s]
    pub wall_seconds: f64,
    /// kinetic energy of the objects when settling stopped, before they were put at rest [J]
    pub kinetic_energy: f64,
}

/// Steps `state` until it is at rest or the cap is reached, then puts every object at rest
/// and to sleep (unless it diverged).
pub fn settle(model: &Model, state: &mut State, ws: &mut Workspace, options: &SettleOptions) -> SettleReport {
    let clock = Instant::now();
    let dt = model.settings().dt as f64;
    let total_mass: f64 = (0..model.body_count()).filter(|&i| model.body_kind()[i] == BodyKind::Dynamic).map(|i| model.body_mass()[i] as f64).sum();
    let threshold = 0.5 * total_mass * (options.rest_speed as f64).powi(2);
    let max_steps = (options.max_time / dt).ceil() as u64;
    let start = state.step;
    let mut quiet = 0.0;
    let mut status = SettleStatus::TimeCap;
    let decay = 1.0 / (1.0 + options.damping * model.settings().dt);
    let dynamic: Vec<usize> = (0..model.body_count()).filter(|&i| model.body_kind()[i] == BodyKind::Dynamic).collect();
    let drift_sq = options.rest_drift * options.rest_drift;
    let mut anchor: Vec<engine::Vec3> = dynamic.iter().map(|&i| state.body_center[i]).collect();
    let mut still = 0.0;
    while state.step - start < max_steps {
        engine::step(model, state, ws);
        if !state.status.is_running() {
            status = SettleStatus::Diverged(state.status.to_string());
            break;
        }
        // settling damping
        for &i in &dynamic {
            if state.is_awake(i as BodyId) {
                state.body_velocity[i] *= decay;
                state.body_angular_velocity[i] *= decay;
            }
        }
        // asleep: nothing left to simulate
        if state.awake_count(model) == 0 {
            status = SettleStatus::Asleep;
            break;
        }
        // quiet: slow enough for long enough, the scene as a whole and every object in it
        let fastest = dynamic.iter().map(|&i| state.body_velocity[i].length()).fold(0.0f32, f32::max);
        if state.kinetic_energy(model) < threshold && fastest < options.rest_speed {
            quiet += dt;
            if quiet >= options.quiet_time - 0.5 * dt {
                status = SettleStatus::Quiet;
                break;
            }
        } else {
            quiet = 0.0;
        }
        // still: close to where every object was a quiet time ago
        if dynamic.iter().zip(&anchor).all(|(&i, a)| state.body_center[i].distance_squared(*a) <= drift_sq) {
            still += dt;
            if still >= 2.0 * options.quiet_time - 0.5 * dt {
                status = SettleStatus::Still;
                break;
            }
        } else {
            still = 0.0;
            for (a, &i) in anchor.iter_mut().zip(&dynamic) {
                *a = state.body_center[i];
            }
        }
    }
    let kinetic_energy = state.kinetic_energy(model);

    // at rest and asleep
    if state.status.is_running() {
        for &i in &dynamic {
            state.put_to_sleep(model, i as BodyId);
        }
    }
    SettleReport {
        status,
        time: (state.step - start) as f64 * dt,
        steps: state.step - start,
        redropped: 0,
        wall_seconds: clock.elapsed().as_secs_f64(),
        kinetic_energy,
    }
}
