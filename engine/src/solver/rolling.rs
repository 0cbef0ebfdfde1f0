//! Rolling resistance: the torque a finite contact patch puts against two bodies rolling (and
//! spinning) on each other, which point contacts lack. Without it two balls squeezed side by side between
//! flat pads have no equilibrium at all: each pad's friction and the balls' friction on each
//! other turn them like meshing gears, and they roll out downwards however hard the pads
//! press (the torque balance of either ball asks the ball-ball friction to point up on both).
//! A rubber pad deforms round what it presses on; its patch resists the turn.
//!
//! The model is Coulomb friction for rotation (MuJoCo's rolling friction in impulse form):
//! per manifold, the relative angular velocity of the pair in the contact plane,
//!
//!   w_t = P (w_b - w_a),   P = 1 - n n^T,
//!
//! is driven to zero by an angular impulse L in that plane, solved per tangent axis t_k with
//! the effective mass 1 / (t_k . (I_a^-1 + I_b^-1) t_k) and clamped to the disc
//!
//!   |L| <= b P_n,
//!
//! b the pair's rolling lever [m] (`MaterialDef::rolling`), P_n the normal impulse the pair
//! carried in the last sub-step of the previous step. The lag of one step is the price of
//! solving these apart from the contact lanes, which cannot be read in flight; a pressing
//! contact changes its load slowly against a 2 ms step. The same patch resists spin about the
//! normal: w . n is driven to zero by an impulse along n clamped to |L_n| <= b P_n (a
//! Hertz patch of radius a resists spin up to (3 pi / 16) mu a P_n, more than it resists
//! rolling, so the one lever is on the safe side for both). The accumulated impulse is kept in
//! the manifold and warm-starts the next step.

use glam::{Mat3, Vec3};

use super::pair_mut;
use crate::collide::{tangent_basis, Manifold};
use crate::state::BodyState;

#[derive(Copy, Clone, Debug)]
pub struct RollingConstraint {
    pub a: u32,
    pub b: u32,
    /// the manifold it belongs to, for storing the impulse
    pub manifold: u32,
    /// the two tangents, then the normal
    pub axis: [Vec3; 3],
    /// I^-1 axis for a and b
    pub it_a: [Vec3; 3],
    pub it_b: [Vec3; 3],
    /// effective angular masses about the axes [kg m^2]
    pub mass: [f32; 3],
    /// the largest angular impulse this step, rolling and spin each: b P_n [N m s]
    pub limit: f32,
    /// accumulated angular impulse about the axes [N m s]
    pub impulse: [f32; 3],
}

/// The constraint of a manifold with rolling resistance that pressed last step, if any.
pub fn prepare(manifold: &Manifold, index: u32, inv_inertia: &[Mat3]) -> Option<RollingConstraint> {
    let pressed: f32 = manifold.points().iter().map(|p| p.normal_impulse).sum();
    let limit = manifold.rolling * pressed;
    if limit <= 0.0 {
        return None;
    }
    let (a, b) = (manifold.a, manifold.b);
    let (ia, ib) = (inv_inertia[a as usize], inv_inertia[b as usize]);
    let (t1, t2) = tangent_basis(manifold.normal);
    let axis = [t1, t2, manifold.normal];
    let it_a = axis.map(|t| ia * t);
    let it_b = axis.map(|t| ib * t);
    let mass = [0, 1, 2].map(|k| {
        let k_inv = axis[k].dot(it_a[k]) + axis[k].dot(it_b[k]);
        if k_inv > 0.0 {
            1.0 / k_inv
        } else {
            0.0
        }
    });
    if mass == [0.0; 3] {
        return None;
    }
    // last step's impulse, on this step's axes, within this step's limits
    let stored = manifold.rolling_impulse;
    let mut impulse = axis.map(|t| stored.dot(t));
    clamp(&mut impulse, limit);
    Some(RollingConstraint { a, b, manifold: index, axis, it_a, it_b, mass, limit, impulse })
}

/// The rolling part to the disc of radius `limit`, the spin part to [-limit, limit].
fn clamp(impulse: &mut [f32; 3], limit: f32) {
    let len_sq = impulse[0] * impulse[0] + impulse[1] * impulse[1];
    if len_sq > limit * limit {
        let scale = limit / len_sq.sqrt();
        impulse[0] *= scale;
        impulse[1] *= scale;
    }
    impulse[2] = impulse[2].clamp(-limit, limit);
}

pub fn warm_start(constraints: &[RollingConstraint], bodies: &mut [BodyState]) {
    for c in constraints {
        let (ba, bb) = pair_mut(bodies, c.a as usize, c.b as usize);
        let [i1, i2, i3] = c.impulse;
        ba.w -= i1 * c.it_a[0] + i2 * c.it_a[1] + i3 * c.it_a[2];
        bb.w += i1 * c.it_b[0] + i2 * c.it_b[1] + i3 * c.it_b[2];
    }
}

pub fn solve(constraints: &mut [RollingConstraint], bodies: &mut [BodyState]) {
    for c in constraints.iter_mut() {
        let (ba, bb) = pair_mut(bodies, c.a as usize, c.b as usize);
        let dw = bb.w - ba.w;
        let old = c.impulse;
        let mut new = [0, 1, 2].map(|k| old[k] - c.mass[k] * dw.dot(c.axis[k]));
        clamp(&mut new, c.limit);
        c.impulse = new;
        let d = [new[0] - old[0], new[1] - old[1], new[2] - old[2]];
        ba.w -= d[0] * c.it_a[0] + d[1] * c.it_a[1] + d[2] * c.it_a[2];
        bb.w += d[0] * c.it_b[0] + d[1] * c.it_b[1] + d[2] * c.it_b[2];
    }
}

pub fn store_impulses(constraints: &[RollingConstraint], manifolds: &mut [Manifold]) {
    for c in constraints {
        manifolds[c.manifold as usize].rolling_impulse = c.impulse[0] * c.axis[0] + c.impulse[1] * c.axis[1] + c.impulse[2] * c.axis[2];
    }
}
