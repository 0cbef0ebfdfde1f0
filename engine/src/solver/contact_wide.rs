//! The wide twin of `contact.rs`: N constraints of one colour (four or eight, `lanes.rs`)
//! solved side by side, one per lane. Same equations, same expression order, so for the same
//! constraint order it gives bitwise the results of the scalar kernels at any width
//! (`tests/solver_equivalence.rs` checks it). The kernels are generic and inlined into their
//! callers, `wide_contacts.rs`, which compiles each width with the instructions it needs.
//!
//! Layout (AoSoA): a `WideContact` holds N manifolds; each of its four point slots holds
//! that point of all N manifolds, component by component. A lane whose manifold has fewer
//! points, or a lane left empty at the end of a colour, has zero masses, so every impulse it
//! computes is zero and it changes nothing. Empty lanes point at a fixed dummy body.

use glam::Vec3;

use super::colour::{Colouring, MAX_COLOURS};
use super::contact::{rotation_vector, ContactStep};
use super::lanes::{Lanes, M, V};
use crate::collide::MAX_MANIFOLD_POINTS;
use crate::collide::{tangent_basis, ContactPoint, Manifold};
use crate::state::BodyState;
use glam::Mat3;

#[derive(Copy, Clone, Debug, Default)]
pub struct WidePoint<F> {
    pub rn_a: V<F>,
    pub rn_b: V<F>,
    pub irn_a: V<F>,
    pub irn_b: V<F>,
    pub rt_a: [V<F>; 2],
    pub rt_b: [V<F>; 2],
    pub irt_a: [V<F>; 2],
    pub irt_b: [V<F>; 2],
    pub separation: F,
    pub normal_mass: F,
    pub tangent_mass: [F; 2],
    pub normal_impulse: F,
    pub tangent_impulse: [F; 2],
    pub max_normal_impulse: F,
    /// normal relative velocity before the step, for restitution [m/s]
    pub relative_velocity: F,
}

#[derive(Copy, Clone, Debug)]
pub struct WideContact<F, const N: usize> {
    pub a: [u32; N],
    pub b: [u32; N],
    /// index of each lane's manifold, to write impulses back; u32::MAX when empty
    pub source: [u32; N],
    /// most points of any lane
    pub point_count: usize,
    pub normal: V<F>,
    pub tangent: [V<F>; 2],
    pub inv_mass_a: F,
    pub inv_mass_b: F,
    pub friction: F,
    pub bias_rate: F,
    pub mass_scale: F,
    pub impulse_scale: F,
    pub restitution: F,
    pub points: [WidePoint<F>; MAX_MANIFOLD_POINTS],
}

/// Builds wide constraints straight from the manifolds of every colour of `colouring` (whose
/// `order` holds manifold indices) into `out` after those it holds: the same values
/// `contact::prepare` computes, lane by lane, in the same expression order, so the result
/// equals packing the scalar constraints. The last of `bodies` is the fixed body that empty
/// lanes point at (`step::prepare_bodies` puts it there).
#[inline(always)]
pub fn prepare<const N: usize, F: Lanes<N>>(
    step: &ContactStep,
    manifolds: &[Manifold],
    colouring: &Colouring,
    bodies: &[BodyState],
    inv_inertia: &[Mat3],
    out: &mut Slots<F, N>,
) {
    let dummy_body = (bodies.len() - 1) as u32;
    let chunks = (0..MAX_COLOURS).flat_map(|k| colouring.order[colouring.run(k)].chunks(N));
    for chunk in chunks {
        let lanes: [Option<&Manifold>; N] = std::array::from_fn(|l| chunk.get(l).map(|&k| &manifolds[k as usize]));
        let a: [u32; N] = std::array::from_fn(|l| lanes[l].map_or(dummy_body, |m| m.a));
        let b: [u32; N] = std::array::from_fn(|l| lanes[l].map_or(dummy_body, |m| m.b));
        let body_a = a.map(|i| &bodies[i as usize]);
        let body_b = b.map(|i| &bodies[i as usize]);
        let (ma, mb) = (F::from_array(body_a.map(|s| s.inv_mass)), F::from_array(body_b.map(|s| s.inv_mass)));
        let ia = M::from_mats(a.map(|i| inv_inertia[i as usize]));
        let ib = M::from_mats(b.map(|i| inv_inertia[i as usize]));
        let normals: [Vec3; N] = std::array::from_fn(|l| lanes[l].map_or(Vec3::Z, |m| m.normal));
        let tangents = normals.map(tangent_basis);
        let (n, t1, t2) = (V::from_vecs(normals), V::from_vecs(tangents.map(|t| t.0)), V::from_vecs(tangents.map(|t| t.1)));
        let soft = std::array::from_fn::<_, N, _>(|l| step.softness(body_a[l].inv_mass, body_b[l].inv_mass, lanes[l].map_or(0.0, |m| m.stiffness)));
        let (va, wa) = (V::from_vecs(body_a.map(|s| s.v)), V::from_vecs(body_a.map(|s| s.w)));
        let (vb, wb) = (V::from_vecs(body_b.map(|s| s.v)), V::from_vecs(body_b.map(|s| s.w)));
        let point_count = lanes.iter().flatten().map(|m| m.point_count as usize).max().unwrap_or(0);
        let lane_points: [&[ContactPoint]; N] = std::array::from_fn(|l| lanes[l].map_or(&[][..], |m| m.points()));
        let frame = PointFrame { n, t1, t2, ia, ib, ma, mb, va, wa, vb, wb };
        // written field by field into a slot kept from earlier steps: a constraint is 6 kB at
        // eight lanes, and pushing one built whole (its points cleared, then moved) was a
        // twentieth of a pile trial in copies; slots past the lanes' points are never read
        let w = out.next();
        w.a = a;
        w.b = b;
        w.source = std::array::from_fn(|l| chunk.get(l).copied().unwrap_or(u32::MAX));
        w.point_count = point_count;
        w.normal = n;
        w.tangent = [t1, t2];
        w.inv_mass_a = ma;
        w.inv_mass_b = mb;
        w.friction = F::from_array(std::array::from_fn(|l| lanes[l].map_or(0.0, |m| m.friction)));
        w.bias_rate = F::from_array(soft.map(|s| s.bias_rate));
        w.mass_scale = F::from_array(soft.map(|s| s.mass_scale));
        w.impulse_scale = F::from_array(soft.map(|s| s.impulse_scale));
        w.restitution = F::from_array(std::array::from_fn(|l| lanes[l].map_or(0.0, |m| m.restitution)));
        for (p, slot) in w.points.iter_mut().enumerate().take(point_count) {
            *slot = make_point(&frame, &lane_points, p);
        }
    }
}

/// The wide constraints of a step: the first `used` of `all`, the rest slots kept from earlier
/// steps to be written over.
#[derive(Default)]
pub struct Slots<F, const N: usize> {
    all: Vec<WideContact<F, N>>,
    used: usize,
}

impl<const N: usize, F: Lanes<N>> Slots<F, N> {
    pub fn clear(&mut self) {
        self.used = 0;
    }
    pub fn used(&self) -> &[WideContact<F, N>] {
        &self.all[..self.used]
    }
    pub fn used_mut(&mut self) -> &mut [WideContact<F, N>] {
        &mut self.all[..self.used]
    }
    /// The next slot, to be written field by field.
    #[inline(always)]
    fn next(&mut self) -> &mut WideContact<F, N> {
        if self.all.len() == self.used {
            self.all.push(WideContact::empty());
        }
        self.used += 1;
        &mut self.all[self.used - 1]
    }
}

impl<const N: usize, F: Lanes<N>> WideContact<F, N> {
    fn empty() -> Self {
        let zero = V { x: F::ZERO, y: F::ZERO, z: F::ZERO };
        WideContact {
            a: [0; N],
            b: [0; N],
            source: [u32::MAX; N],
            point_count: 0,
            normal: zero,
            tangent: [zero; 2],
            inv_mass_a: F::ZERO,
            inv_mass_b: F::ZERO,
            friction: F::ZERO,
            bias_rate: F::ZERO,
            mass_scale: F::ZERO,
            impulse_scale: F::ZERO,
            restitution: F::ZERO,
            points: [WidePoint::default(); MAX_MANIFOLD_POINTS],
        }
    }
}

/// What every point of a wide constraint is built from: the lanes' normals and tangents,
/// inverse masses and inertias and velocities.
struct PointFrame<F> {
    n: V<F>,
    t1: V<F>,
    t2: V<F>,
    ia: M<F>,
    ib: M<F>,
    ma: F,
    mb: F,
    va: V<F>,
    wa: V<F>,
    vb: V<F>,
    wb: V<F>,
}

/// Point `p` of every lane (a lane with fewer points gets zero masses). A function rather than
/// a closure: closures do not take on the enclosing function's target features, so in the
/// eight-lane `prepare` a closure called every AVX operation out of line.
#[inline(always)]
fn make_point<const N: usize, F: Lanes<N>>(f: &PointFrame<F>, lane_points: &[&[ContactPoint]; N], p: usize) -> WidePoint<F> {
    let point = |l: usize| lane_points[l].get(p);
    let valid = F::from_array(std::array::from_fn(|l| if p < lane_points[l].len() { 1.0 } else { 0.0 }));
    let ra = V::from_vecs(std::array::from_fn(|l| point(l).map_or(Vec3::ZERO, |q| q.anchor_a)));
    let rb = V::from_vecs(std::array::from_fn(|l| point(l).map_or(Vec3::ZERO, |q| q.anchor_b)));
    let impulse_t = V::from_vecs(std::array::from_fn(|l| point(l).map_or(Vec3::ZERO, |q| q.tangent_impulse)));
    let (n, t1, t2) = (f.n, f.t1, f.t2);
    let (rn_a, rn_b) = (ra.cross(n), rb.cross(n));
    let (irn_a, irn_b) = (f.ia.mul(rn_a), f.ib.mul(rn_b));
    let rt_a = [ra.cross(t1), ra.cross(t2)];
    let rt_b = [rb.cross(t1), rb.cross(t2)];
    let irt_a = [f.ia.mul(rt_a[0]), f.ia.mul(rt_a[1])];
    let irt_b = [f.ib.mul(rt_b[0]), f.ib.mul(rt_b[1])];
    let dv = f.vb + f.wb.cross(rb) - f.va - f.wa.cross(ra);
    WidePoint {
        rn_a,
        rn_b,
        irn_a,
        irn_b,
        rt_a,
        rt_b,
        irt_a,
        irt_b,
        separation: F::from_array(std::array::from_fn(|l| point(l).map_or(0.0, |q| q.separation))),
        normal_mass: effective_mass(f, rn_a, irn_a, rn_b, irn_b, valid),
        tangent_mass: [effective_mass(f, rt_a[0], irt_a[0], rt_b[0], irt_b[0], valid), effective_mass(f, rt_a[1], irt_a[1], rt_b[1], irt_b[1], valid)],
        normal_impulse: F::from_array(std::array::from_fn(|l| point(l).map_or(0.0, |q| q.normal_impulse))),
        tangent_impulse: [impulse_t.dot(t1), impulse_t.dot(t2)],
        max_normal_impulse: F::ZERO,
        relative_velocity: dv.dot(n),
    }
}

/// Effective mass along d from r x d and I^-1 (r x d), zero where the lane has no point.
#[inline(always)]
fn effective_mass<const N: usize, F: Lanes<N>>(f: &PointFrame<F>, ca: V<F>, ica: V<F>, cb: V<F>, icb: V<F>, valid: F) -> F {
    let k = f.ma + f.mb + ca.dot(ica) + cb.dot(icb);
    k.select_gt(F::ZERO, F::splat(1.0).div(k), F::ZERO) * valid
}

/// Wide twin of `contact::apply_restitution`.
#[inline(always)]
pub fn apply_restitution<const N: usize, F: Lanes<N>>(step: &ContactStep, wide: &mut [WideContact<F, N>], bodies: &mut [BodyState]) {
    let threshold = F::splat(-step.restitution_threshold);
    let zero = F::ZERO;
    for w in wide.iter_mut() {
        if w.restitution.to_array().iter().all(|&e| e == 0.0) {
            continue;
        }
        let mut g = gather(w, bodies);
        let n = w.normal;
        for wp in &mut w.points[..w.point_count] {
            // where the scalar kernel skips a point, this lane's impulse is zero
            let bounce = F::from_array(std::array::from_fn(|l| {
                let (e, rv, m) = (w.restitution.to_array()[l], wp.relative_velocity.to_array()[l], wp.max_normal_impulse.to_array()[l]);
                if e == 0.0 || rv > threshold.to_array()[l] || m == 0.0 {
                    0.0
                } else {
                    1.0
                }
            }));
            let vn = (g.vb - g.va).dot(n) + g.wb.dot(wp.rn_b) - g.wa.dot(wp.rn_a);
            let impulse = -wp.normal_mass * (vn + w.restitution * wp.relative_velocity);
            let total = (wp.normal_impulse + impulse).max(zero);
            let new = bounce.select_gt(zero, total, wp.normal_impulse);
            let impulse = new - wp.normal_impulse;
            wp.normal_impulse = new;
            g.va = g.va - n.scale(w.inv_mass_a * impulse);
            g.wa = g.wa - wp.irn_a.scale(impulse);
            g.vb = g.vb + n.scale(w.inv_mass_b * impulse);
            g.wb = g.wb + wp.irn_b.scale(impulse);
        }
        scatter(w, &g, bodies);
    }
}

/// Writes the accumulated impulses back into the manifolds for next step's warm start (the
/// wide twin of `contact::store_impulses`).
#[inline(always)]
pub fn store_impulses<const N: usize, F: Lanes<N>>(wide: &[WideContact<F, N>], manifolds: &mut [Manifold]) {
    for w in wide {
        let (t1, t2) = (w.tangent[0].to_vecs(), w.tangent[1].to_vecs());
        for (p, wp) in w.points.iter().enumerate().take(w.point_count) {
            let (n, l1, l2) = (wp.normal_impulse.to_array(), wp.tangent_impulse[0].to_array(), wp.tangent_impulse[1].to_array());
            for l in 0..N {
                if w.source[l] == u32::MAX {
                    continue;
                }
                let m = &mut manifolds[w.source[l] as usize];
                if p < m.point_count as usize {
                    let mp = &mut m.point[p];
                    mp.normal_impulse = n[l];
                    mp.tangent_impulse = l1[l] * t1[l] + l2[l] * t2[l];
                }
            }
        }
    }
}

/// Velocities of the lanes' a bodies and b bodies.
struct Gathered<F> {
    va: V<F>,
    wa: V<F>,
    vb: V<F>,
    wb: V<F>,
}

#[inline(always)]
fn gather<const N: usize, F: Lanes<N>>(w: &WideContact<F, N>, bodies: &[BodyState]) -> Gathered<F> {
    let a: [&BodyState; N] = std::array::from_fn(|l| &bodies[w.a[l] as usize]);
    let b: [&BodyState; N] = std::array::from_fn(|l| &bodies[w.b[l] as usize]);
    Gathered { va: V::from_vecs(a.map(|s| s.v)), wa: V::from_vecs(a.map(|s| s.w)), vb: V::from_vecs(b.map(|s| s.v)), wb: V::from_vecs(b.map(|s| s.w)) }
}

#[inline(always)]
fn scatter<const N: usize, F: Lanes<N>>(w: &WideContact<F, N>, g: &Gathered<F>, bodies: &mut [BodyState]) {
    let (va, wa, vb, wb) = (g.va.to_vecs(), g.wa.to_vecs(), g.vb.to_vecs(), g.wb.to_vecs());
    for l in 0..N {
        let ba = &mut bodies[w.a[l] as usize];
        ba.v = va[l];
        ba.w = wa[l];
        let bb = &mut bodies[w.b[l] as usize];
        bb.v = vb[l];
        bb.w = wb[l];
    }
}

#[inline(always)]
pub fn warm_start<const N: usize, F: Lanes<N>>(wide: &[WideContact<F, N>], bodies: &mut [BodyState]) {
    for w in wide {
        let mut g = gather(w, bodies);
        for wp in &w.points[..w.point_count] {
            let [l1, l2] = wp.tangent_impulse;
            let p = w.normal.scale(wp.normal_impulse) + w.tangent[0].scale(l1) + w.tangent[1].scale(l2);
            g.va = g.va - p.scale(w.inv_mass_a);
            g.wa = g.wa - (wp.irn_a.scale(wp.normal_impulse) + wp.irt_a[0].scale(l1) + wp.irt_a[1].scale(l2));
            g.vb = g.vb + p.scale(w.inv_mass_b);
            g.wb = g.wb + (wp.irn_b.scale(wp.normal_impulse) + wp.irt_b[0].scale(l1) + wp.irt_b[1].scale(l2));
        }
        scatter(w, &g, bodies);
    }
}

#[inline(always)]
pub fn solve<const N: usize, F: Lanes<N>, const USE_BIAS: bool>(step: &ContactStep, wide: &mut [WideContact<F, N>], bodies: &mut [BodyState]) {
    let inv_h = F::splat(step.inv_h);
    let allowed = F::splat(step.allowed_penetration);
    let push = F::splat(-step.push_max_velocity);
    let (zero, one) = (F::ZERO, F::splat(1.0));
    for w in wide.iter_mut() {
        let mut g = gather(w, bodies);
        // body motion since the narrow phase
        let body_a: [&BodyState; N] = std::array::from_fn(|l| &bodies[w.a[l] as usize]);
        let body_b: [&BodyState; N] = std::array::from_fn(|l| &bodies[w.b[l] as usize]);
        let dp = V::from_vecs(std::array::from_fn(|l| body_b[l].dp - body_a[l].dp));
        let theta_a = V::from_vecs(body_a.map(|s| rotation_vector(s.dq)));
        let theta_b = V::from_vecs(body_b.map(|s| rotation_vector(s.dq)));
        let n = w.normal;
        let dpn = dp.dot(n);
        let (ma, mb) = (w.inv_mass_a, w.inv_mass_b);

        // non-penetration
        for wp in &mut w.points[..w.point_count] {
            let s = dpn + theta_b.dot(wp.rn_b) - theta_a.dot(wp.rn_a) + wp.separation;
            let (soft_bias, soft_mass, soft_impulse) = if USE_BIAS {
                let s_soft = (s + allowed).min(zero);
                ((w.bias_rate * s_soft).max(push), w.mass_scale, w.impulse_scale)
            } else {
                (zero, one, zero)
            };
            let bias = s.select_gt(zero, s * inv_h, soft_bias);
            let mass_scale = s.select_gt(zero, one, soft_mass);
            let impulse_scale = s.select_gt(zero, zero, soft_impulse);
            let vn = (g.vb - g.va).dot(n) + g.wb.dot(wp.rn_b) - g.wa.dot(wp.rn_a);
            let impulse = -wp.normal_mass * mass_scale * (vn + bias) - impulse_scale * wp.normal_impulse;
            let total = (wp.normal_impulse + impulse).max(zero);
            let impulse = total - wp.normal_impulse;
            wp.normal_impulse = total;
            wp.max_normal_impulse = wp.max_normal_impulse.max(impulse);
            g.va = g.va - n.scale(ma * impulse);
            g.wa = g.wa - wp.irn_a.scale(impulse);
            g.vb = g.vb + n.scale(mb * impulse);
            g.wb = g.wb + wp.irn_b.scale(impulse);
        }

        // friction
        let [t1, t2] = w.tangent;
        for wp in &mut w.points[..w.point_count] {
            let dv = g.vb - g.va;
            let vt1 = dv.dot(t1) + g.wb.dot(wp.rt_b[0]) - g.wa.dot(wp.rt_a[0]);
            let vt2 = dv.dot(t2) + g.wb.dot(wp.rt_b[1]) - g.wa.dot(wp.rt_a[1]);
            let limit = w.friction * wp.normal_impulse;
            let [old1, old2] = wp.tangent_impulse;
            let new1 = old1 - wp.tangent_mass[0] * vt1;
            let new2 = old2 - wp.tangent_mass[1] * vt2;
            let len_sq = new1 * new1 + new2 * new2;
            let scale = len_sq.select_gt(limit * limit, limit.div(len_sq.sqrt()), one);
            let (new1, new2) = (new1 * scale, new2 * scale);
            wp.tangent_impulse = [new1, new2];
            let (d1, d2) = (new1 - old1, new2 - old2);
            let p = t1.scale(d1) + t2.scale(d2);
            g.va = g.va - p.scale(ma);
            g.wa = g.wa - (wp.irt_a[0].scale(d1) + wp.irt_a[1].scale(d2));
            g.vb = g.vb + p.scale(mb);
            g.wb = g.wb + (wp.irt_b[0].scale(d1) + wp.irt_b[1].scale(d2));
        }
        scatter(w, &g, bodies);
    }
}
