//! The contact solver: soft sequential impulses over sub-steps (the family of Box2D v3's soft
//! step), with warm starting, Coulomb friction and restitution.
//!
//! Per step the narrow phase runs once. Each sub-step then estimates the current separation of
//! every point from how far its bodies have moved since (their `dp`, `dq`), instead of running
//! the narrow phase again:
//!
//!   s = s0 + dot((dp_b + dq_b r_b - r_b) - (dp_a + dq_a r_a - r_a), n)
//!
//! where r are the anchors at the narrow phase and s0 the separation then. Within one step the
//! rotations are small, so dq r - r = theta x r to first order (theta = 2 dq.xyz, the rotation
//! vector), and dot(theta x r, n) = dot(theta, r x n): the separation update costs three dot
//! products with the r x n already stored for the velocity terms. A positive s is a
//! speculative contact: the solver lets the bodies close the gap in this sub-step and no
//! further (bias s / h). A negative s is pushed out softly (see `softness.rs`), at most at the
//! push velocity; the relax pass then solves again with no bias so that the push does not
//! become bounce.
//!
//! Layout: one `ContactConstraint` per manifold, up to four points inline, with r x d and
//! I^-1 (r x d) precomputed for the normal and both tangents, so the inner loop is dot
//! products and multiply-adds with no cross products or matrix products. Friction uses the two tangents of the manifold and a circular cone:
//! the tangent impulse of a point is clamped to a disc of radius friction * normal impulse.

use glam::{Mat3, Vec3};

use super::lanes::{max, min};
use super::pair_mut;
use super::softness::Softness;
use crate::collide::{tangent_basis, Manifold, MAX_MANIFOLD_POINTS};
use crate::model::Settings;
use crate::state::BodyState;

#[derive(Copy, Clone, Debug, Default)]
pub struct ConstraintPoint {
    /// lever arms crossed with the normal: r x n, for a and b
    pub rn_a: Vec3,
    pub rn_b: Vec3,
    /// their images under the inverse inertia: I^-1 (r x n)
    pub irn_a: Vec3,
    pub irn_b: Vec3,
    /// the same for the two tangents
    pub rt_a: [Vec3; 2],
    pub rt_b: [Vec3; 2],
    pub irt_a: [Vec3; 2],
    pub irt_b: [Vec3; 2],
    /// separation at the narrow phase [m]
    pub separation: f32,
    /// effective masses along the normal and the two tangents [kg]
    pub normal_mass: f32,
    pub tangent_mass: [f32; 2],
    /// accumulated impulses [N s]
    pub normal_impulse: f32,
    pub tangent_impulse: [f32; 2],
    /// largest normal impulse of any sub-step: restitution only applies where contact happened
    pub max_normal_impulse: f32,
    /// normal relative velocity before the step, for restitution [m/s]
    pub relative_velocity: f32,
}

#[derive(Copy, Clone, Debug)]
pub struct ContactConstraint {
    pub a: u32,
    pub b: u32,
    /// index of the manifold in the state's cache
    pub manifold: u32,
    pub point_count: u32,
    pub normal: Vec3,
    pub tangent: [Vec3; 2],
    pub inv_mass_a: f32,
    pub inv_mass_b: f32,
    pub inv_inertia_a: Mat3,
    pub inv_inertia_b: Mat3,
    pub friction: f32,
    pub restitution: f32,
    pub softness: Softness,
    pub points: [ConstraintPoint; MAX_MANIFOLD_POINTS],
}

/// Values every contact kernel of one step shares.
#[derive(Copy, Clone, Debug)]
pub struct ContactStep {
    /// sub-step [s] and its inverse
    pub h: f32,
    pub inv_h: f32,
    pub soft: Softness,
    pub static_soft: Softness,
    /// the two softnesses' frequencies [Hz] and their damping ratio
    hertz: f32,
    static_hertz: f32,
    damping_ratio: f32,
    pub push_max_velocity: f32,
    pub allowed_penetration: f32,
    pub restitution_threshold: f32,
}

impl ContactStep {
    /// The contact step of a step of `substeps` sub-steps.
    pub fn new(settings: &Settings, substeps: u32) -> ContactStep {
        let h = settings.substep_dt_of(substeps);
        // a spring stiffer than a quarter of the sub-step rate is no longer resolved by it
        let cap = 0.25 / h;
        let zeta = settings.contact_damping_ratio;
        let (hertz, static_hertz) = (settings.contact_hertz.min(cap), settings.static_contact_hertz.min(cap));
        ContactStep {
            h,
            inv_h: 1.0 / h,
            soft: Softness::new(hertz, zeta, h),
            static_soft: Softness::new(static_hertz, zeta, h),
            hertz,
            static_hertz,
            damping_ratio: zeta,
            push_max_velocity: settings.contact_push_max_velocity,
            allowed_penetration: settings.allowed_penetration,
            restitution_threshold: settings.restitution_threshold,
        }
    }

    /// The softness of a contact between bodies of inverse masses `inv_mass_a` and
    /// `inv_mass_b` whose materials ask for `stiffness` [N/m] (zero: none). The default
    /// softness is a spring of `contact_hertz` (`static_contact_hertz` against a fixed body) on
    /// the pair's effective mass, so its stiffness falls with the mass: a 10 g link against a
    /// cube settles at F / (m w^2), 3.5 mm at 100 N. A stiffness asked for raises the frequency
    /// to sqrt(k (1/m_a + 1/m_b)) where that is higher (the pair's translational mass: the same
    /// for every point, and for the scalar and wide kernels), past the quarter of the sub-step
    /// rate that caps the default: such a contact is near rigid, which the implicit spring
    /// keeps stable.
    pub fn softness(&self, inv_mass_a: f32, inv_mass_b: f32, stiffness: f32) -> Softness {
        let fixed = inv_mass_a == 0.0 || inv_mass_b == 0.0;
        let (base, hertz) = if fixed { (self.static_soft, self.static_hertz) } else { (self.soft, self.hertz) };
        if stiffness <= 0.0 {
            return base;
        }
        let needed = (stiffness * (inv_mass_a + inv_mass_b)).sqrt() / std::f32::consts::TAU;
        if needed > hertz {
            Softness::new(needed, self.damping_ratio, self.h)
        } else {
            base
        }
    }
}

/// Builds the constraint of one manifold. `bodies` holds the velocities at the start of the
/// step; `inv_inertia` the world inverse inertias.
pub fn prepare(step: &ContactStep, manifold: &Manifold, index: u32, bodies: &[BodyState], inv_inertia: &[Mat3]) -> ContactConstraint {
    let (a, b) = (manifold.a as usize, manifold.b as usize);
    let (ma, mb) = (bodies[a].inv_mass, bodies[b].inv_mass);
    let (ia, ib) = (inv_inertia[a], inv_inertia[b]);
    let n = manifold.normal;
    let (t1, t2) = tangent_basis(n);
    let mut c = ContactConstraint {
        a: a as u32,
        b: b as u32,
        manifold: index,
        point_count: manifold.point_count as u32,
        normal: n,
        tangent: [t1, t2],
        inv_mass_a: ma,
        inv_mass_b: mb,
        inv_inertia_a: ia,
        inv_inertia_b: ib,
        friction: manifold.friction,
        restitution: manifold.restitution,
        softness: step.softness(ma, mb, manifold.stiffness),
        points: [ConstraintPoint::default(); MAX_MANIFOLD_POINTS],
    };
    let (va, wa, vb, wb) = (bodies[a].v, bodies[a].w, bodies[b].v, bodies[b].w);
    // effective mass along d from the lever arms r x d and their images I^-1 (r x d)
    let effective_mass = |ca: Vec3, ica: Vec3, cb: Vec3, icb: Vec3| {
        let k = ma + mb + ca.dot(ica) + cb.dot(icb);
        if k > 0.0 {
            1.0 / k
        } else {
            0.0
        }
    };
    for (cp, mp) in c.points.iter_mut().zip(manifold.points()) {
        let (ra, rb) = (mp.anchor_a, mp.anchor_b);
        let (rn_a, rn_b) = (ra.cross(n), rb.cross(n));
        let (irn_a, irn_b) = (ia * rn_a, ib * rn_b);
        let rt_a = [ra.cross(t1), ra.cross(t2)];
        let rt_b = [rb.cross(t1), rb.cross(t2)];
        let irt_a = [ia * rt_a[0], ia * rt_a[1]];
        let irt_b = [ib * rt_b[0], ib * rt_b[1]];
        let dv = vb + wb.cross(rb) - va - wa.cross(ra);
        *cp = ConstraintPoint {
            rn_a,
            rn_b,
            irn_a,
            irn_b,
            rt_a,
            rt_b,
            irt_a,
            irt_b,
            separation: mp.separation,
            normal_mass: effective_mass(rn_a, irn_a, rn_b, irn_b),
            tangent_mass: [effective_mass(rt_a[0], irt_a[0], rt_b[0], irt_b[0]), effective_mass(rt_a[1], irt_a[1], rt_b[1], irt_b[1])],
            normal_impulse: mp.normal_impulse,
            tangent_impulse: [mp.tangent_impulse.dot(t1), mp.tangent_impulse.dot(t2)],
            max_normal_impulse: 0.0,
            relative_velocity: dv.dot(n),
        };
    }
    c
}

/// Applies last step's impulses again, so the solver starts from where it ended.
pub fn warm_start(constraints: &[ContactConstraint], bodies: &mut [BodyState]) {
    for c in constraints {
        let (ba, bb) = pair_mut(bodies, c.a as usize, c.b as usize);
        let (mut va, mut wa, mut vb, mut wb) = (ba.v, ba.w, bb.v, bb.w);
        for cp in &c.points[..c.point_count as usize] {
            let [l1, l2] = cp.tangent_impulse;
            let p = cp.normal_impulse * c.normal + l1 * c.tangent[0] + l2 * c.tangent[1];
            va -= c.inv_mass_a * p;
            wa -= cp.normal_impulse * cp.irn_a + l1 * cp.irt_a[0] + l2 * cp.irt_a[1];
            vb += c.inv_mass_b * p;
            wb += cp.normal_impulse * cp.irn_b + l1 * cp.irt_b[0] + l2 * cp.irt_b[1];
        }
        ba.v = va;
        ba.w = wa;
        bb.v = vb;
        bb.w = wb;
    }
}

/// One pass over every contact: normal impulses (with the soft bias when `USE_BIAS`), then
/// friction against the normal impulse just found.
pub fn solve<const USE_BIAS: bool>(step: &ContactStep, constraints: &mut [ContactConstraint], bodies: &mut [BodyState]) {
    for c in constraints.iter_mut() {
        let (ba, bb) = pair_mut(bodies, c.a as usize, c.b as usize);
        let (mut va, mut wa, mut vb, mut wb) = (ba.v, ba.w, bb.v, bb.w);
        // body motion since the narrow phase: displacement and rotation vector
        let dp = bb.dp - ba.dp;
        let (theta_a, theta_b) = (rotation_vector(ba.dq), rotation_vector(bb.dq));
        let (ma, mb) = (c.inv_mass_a, c.inv_mass_b);
        let n = c.normal;
        let count = c.point_count as usize;
        let dpn = dp.dot(n);

        // non-penetration
        for cp in &mut c.points[..count] {
            let s = dpn + theta_b.dot(cp.rn_b) - theta_a.dot(cp.rn_a) + cp.separation;
            let (bias, mass_scale, impulse_scale) = if s > 0.0 {
                // speculative: close the gap, no further
                (s * step.inv_h, 1.0, 0.0)
            } else if USE_BIAS {
                let s = min(s + step.allowed_penetration, 0.0);
                let bias = max(c.softness.bias_rate * s, -step.push_max_velocity);
                (bias, c.softness.mass_scale, c.softness.impulse_scale)
            } else {
                (0.0, 1.0, 0.0)
            };
            let vn = (vb - va).dot(n) + wb.dot(cp.rn_b) - wa.dot(cp.rn_a);
            let impulse = -cp.normal_mass * mass_scale * (vn + bias) - impulse_scale * cp.normal_impulse;
            let total = max(cp.normal_impulse + impulse, 0.0);
            let impulse = total - cp.normal_impulse;
            cp.normal_impulse = total;
            cp.max_normal_impulse = max(cp.max_normal_impulse, impulse);
            va -= ma * impulse * n;
            wa -= impulse * cp.irn_a;
            vb += mb * impulse * n;
            wb += impulse * cp.irn_b;
        }

        // friction
        let [t1, t2] = c.tangent;
        for cp in &mut c.points[..count] {
            let dv = vb - va;
            let vt1 = dv.dot(t1) + wb.dot(cp.rt_b[0]) - wa.dot(cp.rt_a[0]);
            let vt2 = dv.dot(t2) + wb.dot(cp.rt_b[1]) - wa.dot(cp.rt_a[1]);
            let limit = c.friction * cp.normal_impulse;
            let old = cp.tangent_impulse;
            let mut new = [old[0] - cp.tangent_mass[0] * vt1, old[1] - cp.tangent_mass[1] * vt2];
            let len_sq = new[0] * new[0] + new[1] * new[1];
            let scale = if len_sq > limit * limit { limit / len_sq.sqrt() } else { 1.0 };
            new = [new[0] * scale, new[1] * scale];
            cp.tangent_impulse = new;
            let (d1, d2) = (new[0] - old[0], new[1] - old[1]);
            let p = d1 * t1 + d2 * t2;
            va -= ma * p;
            wa -= d1 * cp.irt_a[0] + d2 * cp.irt_a[1];
            vb += mb * p;
            wb += d1 * cp.irt_b[0] + d2 * cp.irt_b[1];
        }

        ba.v = va;
        ba.w = wa;
        bb.v = vb;
        bb.w = wb;
    }
}

/// The rotation vector of a small rotation: 2 q.xyz, sign-corrected so that q and -q agree.
#[inline(always)]
pub(crate) fn rotation_vector(q: glam::Quat) -> Vec3 {
    let v = Vec3::new(q.x, q.y, q.z) * 2.0;
    if q.w < 0.0 {
        -v
    } else {
        v
    }
}

/// Bounce: after the sub-steps, points that were closing faster than the threshold and did
/// carry load get a normal velocity of -e times their approach speed.
pub fn apply_restitution(step: &ContactStep, constraints: &mut [ContactConstraint], bodies: &mut [BodyState]) {
    for c in constraints.iter_mut() {
        if c.restitution == 0.0 {
            continue;
        }
        let (ba, bb) = pair_mut(bodies, c.a as usize, c.b as usize);
        let (mut va, mut wa, mut vb, mut wb) = (ba.v, ba.w, bb.v, bb.w);
        let n = c.normal;
        for cp in &mut c.points[..c.point_count as usize] {
            if cp.relative_velocity > -step.restitution_threshold || cp.max_normal_impulse == 0.0 {
                continue;
            }
            let vn = (vb - va).dot(n) + wb.dot(cp.rn_b) - wa.dot(cp.rn_a);
            let impulse = -cp.normal_mass * (vn + c.restitution * cp.relative_velocity);
            let total = max(cp.normal_impulse + impulse, 0.0);
            let impulse = total - cp.normal_impulse;
            cp.normal_impulse = total;
            va -= c.inv_mass_a * impulse * n;
            wa -= impulse * cp.irn_a;
            vb += c.inv_mass_b * impulse * n;
            wb += impulse * cp.irn_b;
        }
        ba.v = va;
        ba.w = wa;
        bb.v = vb;
        bb.w = wb;
    }
}

/// Writes the accumulated impulses back into the cache for next step's warm start.
pub fn store_impulses(constraints: &[ContactConstraint], manifolds: &mut [Manifold]) {
    for c in constraints {
        let m = &mut manifolds[c.manifold as usize];
        for (mp, cp) in m.points_mut().iter_mut().zip(&c.points) {
            mp.normal_impulse = cp.normal_impulse;
            mp.tangent_impulse = cp.tangent_impulse[0] * c.tangent[0] + cp.tangent_impulse[1] * c.tangent[1];
        }
    }
}
