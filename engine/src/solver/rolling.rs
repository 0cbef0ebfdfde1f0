//! Rolling resistance: the torque a finite contact patch puts against two bodies rolling on
//! each other, which point contacts lack. Without it two balls squeezed side by side between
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
//! contact changes its load slowly against a 2 ms step. Spin about the normal is not resisted.
//! The accumulated impulse is kept in the manifold and warm-starts the next step.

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
    pub tangent: [Vec3; 2],
    /// I^-1 t for a and b, both tangents
    pub it_a: [Vec3; 2],
    pub it_b: [Vec3; 2],
    /// effective angular masses about the tangents [kg m^2]
    pub mass: [f32; 2],
    /// the largest angular impulse this step: b P_n [N m s]
    pub limit: f32,
    /// accumulated angular impulse about the tangents [N m s]
    pub impulse: [f32; 2],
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
    let tangent = [t1, t2];
    let it_a = tangent.map(|t| ia * t);
    let it_b = tangent.map(|t| ib * t);
    let mass = [0, 1].map(|k| {
        let k_inv = tangent[k].dot(it_a[k]) + tangent[k].dot(it_b[k]);
        if k_inv > 0.0 {
            1.0 / k_inv
        } else {
            0.0
        }
    });
    if mass == [0.0, 0.0] {
        return None;
    }
    // last step's impulse, on this step's tangents, within this step's limit
    let stored = manifold.rolling_impulse;
    let mut impulse = [stored.dot(t1), stored.dot(t2)];
    let len = (impulse[0] * impulse[0] + impulse[1] * impulse[1]).sqrt();
    if len > limit {
        impulse = impulse.map(|i| i * limit / len);
    }
    Some(RollingConstraint { a, b, manifold: index, tangent, it_a, it_b, mass, limit, impulse })
}

pub fn warm_start(constraints: &[RollingConstraint], bodies: &mut [BodyState]) {
    for c in constraints {
        let (ba, bb) = pair_mut(bodies, c.a as usize, c.b as usize);
        let [i1, i2] = c.impulse;
        ba.w -= i1 * c.it_a[0] + i2 * c.it_a[1];
        bb.w += i1 * c.it_b[0] + i2 * c.it_b[1];
    }
}

pub fn solve(constraints: &mut [RollingConstraint], bodies: &mut [BodyState]) {
    for c in constraints.iter_mut() {
        let (ba, bb) = pair_mut(bodies, c.a as usize, c.b as usize);
        let dw = bb.w - ba.w;
        let old = c.impulse;
        let mut new = [old[0] - c.mass[0] * dw.dot(c.tangent[0]), old[1] - c.mass[1] * dw.dot(c.tangent[1])];
        let len_sq = new[0] * new[0] + new[1] * new[1];
        if len_sq > c.limit * c.limit {
            let scale = c.limit / len_sq.sqrt();
            new = new.map(|i| i * scale);
        }
        c.impulse = new;
        let (d1, d2) = (new[0] - old[0], new[1] - old[1]);
        ba.w -= d1 * c.it_a[0] + d2 * c.it_a[1];
        bb.w += d1 * c.it_b[0] + d2 * c.it_b[1];
    }
}

pub fn store_impulses(constraints: &[RollingConstraint], manifolds: &mut [Manifold]) {
    for c in constraints {
        manifolds[c.manifold as usize].rolling_impulse = c.impulse[0] * c.tangent[0] + c.impulse[1] * c.tangent[1];
    }
}
