//! `HandController`: one hand's small mutable per-trial state. Commands (open, close, move,
//! release) change what it asks for; `before_step` turns that into motor commands and the
//! palm's velocity for the coming step and reports the hand's status.
//!
//! The TCP follows an `engine::motion::Path` (trapezoidal profiles, exact and known in
//! advance: `move_to` returns a move's start and end times). The palm is driven so that the
//! TCP is exactly on the path at every step boundary: the palm's target is the path's TCP pose
//! composed with the palm's fixed offset, and its velocity is set the way
//! `engine::motion::drive` sets a body's (that function drives a body's own frame, and the
//! palm's frame is not the TCP).

use std::sync::Arc;

use engine::motion::{MotionLimits, Path};
use engine::{Model, Quat, State, Vec3};

use super::{Fingers, HandBodies, HandError};

/// Where to open to.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Opening {
    /// fully open (every hand starts so)
    Full,
    /// robotiq_2f85: the gap between the pads [m]; barrett_bh8: twice a fingertip's distance
    /// from the palm axis (see `BarrettParams::aperture`) [m]
    Aperture(f32),
    /// barrett_bh8 with its fingers spread (0 < spread < pi): every fingertip half this far
    /// from where the three closing lines meet (`BarrettParams::tripod_angles`), at the spread
    /// last set (`set_spread` first) [m]
    Tripod(f32),
    /// softhand2: the two synergy values, closing in [0, 1] and pre-shaping in [-1, 1]
    Synergies { close: f32, preshape: f32 },
}

/// What the fingers are doing.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Grip {
    /// moving to an opening
    Opening,
    /// at the commanded opening, at rest
    Open,
    /// closing, not yet stopped
    Closing,
    /// every finger stopped, at least one on something: motor effort (or spring deflection) at
    /// its cap and speed about zero for a few steps
    Stalled,
    /// every finger closed to its joint limits: nothing in the hand
    ClosedOnNothing,
}

impl Grip {
    pub fn name(self) -> &'static str {
        match self {
            Grip::Opening => "opening",
            Grip::Open => "open",
            Grip::Closing => "closing",
            Grip::Stalled => "stalled",
            Grip::ClosedOnNothing => "closed_on_nothing",
        }
    }
}

/// A hand's status after `before_step`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct HandStatus {
    pub grip: Grip,
    /// the TCP's path has not ended
    pub moving: bool,
}

#[derive(Clone, Debug)]
pub struct HandController {
    hand: Arc<HandBodies>,
    path: Path,
    fingers: Fingers,
    status: HandStatus,
    /// the time of the step `before_step` last prepared [s]
    time: f64,
}

impl HandController {
    /// A controller for a hand as built: fully open, its TCP still at the pose it was built
    /// at, from time 0.
    pub fn new(hand: Arc<HandBodies>) -> HandController {
        let (p, q) = hand.initial_tcp;
        let fingers = hand.fingers.clone();
        HandController { hand, path: Path::new(p, q, 0.0), fingers, status: HandStatus { grip: Grip::Open, moving: false }, time: 0.0 }
    }

    pub fn hand(&self) -> &HandBodies {
        &self.hand
    }

    /// The TCP's path so far (its times are exact: phases can be timed from it).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The status `before_step` last reported.
    pub fn status(&self) -> HandStatus {
        self.status
    }

    /// Opens to an aperture or a pre-shape (`Opening`); which kinds a model takes, and their
    /// ranges, are in its docs. An opening the model cannot take is an error naming it.
    pub fn open(&mut self, opening: Opening) -> Result<(), HandError> {
        match &mut self.fingers {
            Fingers::Robotiq(f, p, _) => match opening {
                Opening::Full => f.open(p, p.geometry.stroke, None),
                Opening::Aperture(a) => f.open(p, a, None),
                Opening::Synergies { .. } => Err(HandError("open: robotiq_2f85 opens to an aperture in metres, not to synergy values".into())),
                Opening::Tripod(_) => Err(HandError("open: robotiq_2f85 has no tripod; it opens to an aperture in metres".into())),
            },
            Fingers::Barrett(f, p, _) => match opening {
                Opening::Full => f.open(p, None),
                Opening::Aperture(a) => f.open(p, Some(a)),
                Opening::Tripod(a) => f.open_tripod(p, a),
                Opening::Synergies { .. } => Err(HandError("open: barrett_bh8 opens to an aperture in metres, not to synergy values".into())),
            },
            Fingers::SoftHand(f, p, _) => match opening {
                Opening::Full => f.preshape(p, 0.0, 0.0),
                Opening::Synergies { close, preshape } => f.preshape(p, close, preshape),
                Opening::Aperture(_) | Opening::Tripod(_) => {
                    Err(HandError("open: softhand2 opens to a pre-shape [close, preshape] of synergy values, not to an aperture".into()))
                }
            },
        }
    }

    /// Opens fully (lets go of what it holds).
    pub fn release(&mut self) {
        self.open(Opening::Full).expect("every hand opens fully");
    }

    /// Closes with a grip force [N] (`None`: the model's default) at the model's default
    /// speed. What the force sets per model is in its docs; a force out of range is an error.
    pub fn close(&mut self, force: Option<f32>) -> Result<(), HandError> {
        self.close_with(force, None)
    }

    /// `close` with a closing speed as well (robotiq_2f85 only: the speed of the opening
    /// [m/s], within its published range).
    pub fn close_with(&mut self, force: Option<f32>, speed: Option<f32>) -> Result<(), HandError> {
        match &mut self.fingers {
            Fingers::Robotiq(f, p, _) => f.close(p, force, speed),
            Fingers::Barrett(f, p, _) => {
                no_speed(speed, "barrett_bh8")?;
                f.close(p, force)
            }
            Fingers::SoftHand(f, p, _) => {
                no_speed(speed, "softhand2")?;
                f.close(p, force)
            }
        }
    }

    /// barrett_bh8 only: closes with the lab's stochastic routine (`SteppingRoutine`) from
    /// where the fingers are, its draws seeded by `seed`.
    pub fn step_close(&mut self, routine: super::SteppingRoutine, seed: u64) -> Result<(), HandError> {
        match &mut self.fingers {
            Fingers::Barrett(f, _, _) => f.step_close(routine, seed),
            _ => Err(HandError(format!("step_close: the stepping routine is barrett_bh8's; this hand is {}", self.hand.params.name()))),
        }
    }

    /// barrett_bh8 only: turns fingers 1 and 2 to a spread angle [rad] in [0, pi].
    pub fn set_spread(&mut self, angle: f32) -> Result<(), HandError> {
        match &mut self.fingers {
            Fingers::Barrett(f, p, _) => f.set_spread(p, angle),
            _ => Err(HandError(format!("spread: only barrett_bh8 spreads its fingers; this hand is {}", self.hand.params.name()))),
        }
    }

    /// Appends a TCP move to `position` (and `rotation`; `None` keeps the orientation) after
    /// the moves already planned, not before `not_before` [s] nor before the step the
    /// controller is at, with `limits` (`None`: the arm's defaults from the model's file).
    /// Returns the move's start and end times [s].
    pub fn move_to(&mut self, position: Vec3, rotation: Option<Quat>, limits: Option<MotionLimits>, not_before: f32) -> Result<(f32, f32), HandError> {
        let limits = limits.unwrap_or_else(|| self.hand.params.arm_limits());
        limits.validate().map_err(|e| HandError(format!("move_to: {e}")))?;
        if !position.is_finite() {
            return Err(HandError(format!("move_to: the position must be finite, got {:?}", position.to_array())));
        }
        let rotation = match rotation {
            Some(q) if (q.length() - 1.0).abs() > 1e-3 || !q.is_finite() => {
                return Err(HandError(format!("rotation: must be a unit quaternion [x, y, z, w], got {:?}", q.to_array())))
            }
            Some(q) => q,
            None => self.path.end_pose().1,
        };
        let not_before = not_before.max(self.time as f32);
        Ok(self.path.move_to(position, rotation, limits, not_before))
    }

    /// Stops the arm where the TCP is now, dropping the moves planned after now.
    pub fn stop_arm(&mut self) {
        self.path.stop_at(self.time as f32);
    }

    /// Sets the motors and the palm's velocity for the step about to be taken from
    /// `state.time`, and reports where the hand stands.
    pub fn before_step(&mut self, model: &Model, state: &mut State) -> HandStatus {
        self.time = state.time;
        let hand = self.hand.clone();
        let grip = match &mut self.fingers {
            Fingers::Robotiq(f, p, l) => f.before_step(p, l, model, state),
            Fingers::Barrett(f, p, l) => f.before_step(p, l, model, state),
            Fingers::SoftHand(f, p, l) => f.before_step(p, l, model, state),
        };
        let t_next = state.time + model.settings().dt as f64;
        drive_palm(model, state, &hand, &self.path, t_next);
        self.status = HandStatus { grip, moving: (t_next as f32) < self.path.end_time() };
        self.status
    }
}

fn no_speed(speed: Option<f32>, model: &str) -> Result<(), HandError> {
    match speed {
        Some(_) => Err(HandError(format!("speed: {model} closes at its published speed; only robotiq_2f85 takes a closing speed"))),
        None => Ok(()),
    }
}

/// how far off its path's turn a palm stands still [rad]
const PALM_TURN_TOLERANCE: f32 = 1e-6;

/// Sets the palm's velocity so that the TCP reaches the path's pose at `t_next`.
fn drive_palm(model: &Model, state: &mut State, hand: &HandBodies, path: &Path, t_next: f64) {
    let dt = model.settings().dt;
    let (p, q) = path.pose_at(t_next as f32);
    let (offset, turn) = hand.palm_in_tcp;
    let (palm_p, palm_q) = (p + q * offset, (q * turn).normalize());
    let i = hand.palm as usize;
    let com_target = palm_p + palm_q * model.body_local_com()[i];
    // a palm within 0.1 um and 1 urad of its target stands still (and may let the hand's
    // links sleep) instead of creeping at rounding-error speeds. A turn's tolerance is ten
    // times a single precision quaternion's step (about 1.2e-7 rad near the identity): at
    // 0.1 urad a palm left 0.12 urad off its yaw turned at 6e-5 rad/s for ever, a step too
    // small to land, and woke its hand every step (a SoftHand-2's hold step cost 45.5 us
    // instead of 19.0, `probe trial softhand2 cube_m_s surface apt 5 3`)
    let dp = com_target - state.body_center[i];
    let v = if dp.length() > 1e-7 { dp / dt } else { Vec3::ZERO };
    let dq = palm_q * state.body_rotation[i].inverse();
    let dq = if dq.w < 0.0 { -dq } else { dq };
    let (axis, angle) = dq.to_axis_angle();
    let w = if angle.abs() > PALM_TURN_TOLERANCE { axis * (angle / dt) } else { Vec3::ZERO };
    state.set_body_velocity(model, hand.palm, v, w);
}
