//! Integration stages over the hot body records: velocities from gravity, positions from
//! velocities (symplectic Euler per sub-step), and the final write of poses into the state.

use glam::{Mat3A, Quat, Vec3, Vec3A};

use crate::state::{BodyState, State};

/// Gravity on awake dynamic bodies for one sub-step.
pub fn integrate_velocities(bodies: &mut [BodyState], gravity: Vec3, h: f32) {
    let dv = gravity * h;
    for b in bodies.iter_mut() {
        if b.motion == BodyState::MOTION_DYNAMIC {
            b.v += dv;
        }
    }
}

/// The angular velocity after one step of torque-free rotation, implicit in the gyroscopic
/// term: Euler's equation in the body frame, I dw/dt + w x I w = 0, taken backward over the
/// step h,
///
/// ```text
/// f(w') = I (w' - w) + h w' x I w' = 0,
/// ```
///
/// solved by one Newton step from w' = w. The Jacobian of f there is
/// J = I + h (skew(w) I - skew(I w)), so w' = w - J^-1 h (w x I w). An explicit step
/// (w' = w - h I^-1 (w x I w)) adds energy to a body turning about its intermediate axis and
/// lets thin bodies spinning fast run away; the implicit one loses a little instead, and
/// keeps the angular momentum of a free body to within a fraction of a percent over seconds.
/// Without the term at all, w stays fixed in the world while the inertia turns with the body,
/// so neither the momentum nor the energy is kept. Done once per step, before the sub-steps;
/// `rotation` is the body frame in the world, `inertia` the body-frame inertia tensor. In SIMD
/// vectors, which round as the scalar ones do.
pub fn gyroscopic(rotation: Mat3A, inertia: Mat3A, w: Vec3A, h: f32) -> Vec3A {
    let w_body = rotation.transpose() * w;
    let iw = inertia * w_body;
    let f = h * w_body.cross(iw);
    let jacobian = inertia + h * (skew(w_body) * inertia - skew(iw));
    let det = jacobian.determinant();
    if !(det.abs() > f32::MIN_POSITIVE) {
        return w;
    }
    rotation * (w_body - jacobian.inverse() * f)
}

/// The matrix of v x (the cross product with v, from the left).
fn skew(v: Vec3A) -> Mat3A {
    Mat3A::from_cols(Vec3A::new(0.0, v.z, -v.y), Vec3A::new(-v.z, 0.0, v.x), Vec3A::new(v.y, -v.x, 0.0))
}

/// Largest rotation a dynamic body may take in one step [rad]. The contacts are found and
/// the world inertia is turned once per step, at its start: a body turning further than this
/// within the step outruns both, its contacts' lever arms and effective masses go stale, and
/// a thin heavy body spun up by an impact can gain energy from the solver until it flies
/// apart (the fuzzed piles of `scenarios::fuzz_piles`: 10 of 10,000 diverged with the limit a
/// sub-step, 1 with it a step). It binds above 392 rad/s at dt 2 ms, far beyond anything
/// a grasp spins.
pub const MAX_ROTATION_PER_STEP: f32 = 0.25 * std::f32::consts::PI;

/// Moves awake dynamic and kinematic bodies by their velocity for one sub-step of `h`
/// [s], a dynamic body turning at most `max_rotation` [rad].
pub fn integrate_positions(bodies: &mut [BodyState], h: f32, max_rotation: f32) {
    for b in bodies.iter_mut() {
        if b.motion == BodyState::MOTION_NONE {
            continue;
        }
        let angle = b.w.length() * h;
        if angle > max_rotation && b.motion == BodyState::MOTION_DYNAMIC {
            b.w *= max_rotation / angle;
        }
        b.dp += b.v * h;
        // dq' = dq + h/2 (w, 0) dq, renormalised
        let w = b.w * (0.5 * h);
        let q = b.dq;
        let spin = Quat::from_xyzw(w.x, w.y, w.z, 0.0) * q;
        b.dq = Quat::from_xyzw(q.x + spin.x, q.y + spin.y, q.z + spin.z, q.w + spin.w).normalize();
    }
}

/// Applies each moving body's step displacement to the state and stores its velocities.
pub fn finalize_bodies(bodies: &[BodyState], state: &mut State) {
    for (i, b) in bodies.iter().enumerate().take(state.body_center.len()) {
        if b.motion == BodyState::MOTION_NONE {
            continue;
        }
        state.body_center[i] += b.dp;
        state.body_rotation[i] = (b.dq * state.body_rotation[i]).normalize();
        state.body_velocity[i] = b.v;
        state.body_angular_velocity[i] = b.w;
    }
}
