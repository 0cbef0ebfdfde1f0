//! Joint solver: revolute, prismatic and fixed joints, their limits, capped motors and elastic
//! springs, and couplings between joints, solved in the same sub-steps as the contacts.
//!
//! Each joint is a handful of constraints on the relative motion of its two bodies:
//!
//! - the anchor points coincide (revolute, fixed): a 3x3 block with
//!   K = (m_a + m_b) E - [r_a]x I_a^-1 [r_a]x - [r_b]x I_b^-1 [r_b]x;
//! - for a prismatic joint, only across the axis: two rows;
//! - the frames' orientations agree (prismatic, fixed): a 3x3 block with K = I_a^-1 + I_b^-1;
//!   for a revolute joint only across the axis: two rows, error t . (z_a x z_b);
//! - along the axis, rows for the motor (a velocity target, impulse capped at max effort * h),
//!   the spring (soft, with the stiffness and damping given in SI units turned into a natural
//!   frequency through the axis's effective mass) and the two limits (one-sided, speculative
//!   when not yet reached, like contacts).
//!
//! Positions inside a sub-step come from the bodies' dp and dq since the step began, as for
//! contacts; the anchors are rotated exactly (joints are few). The locking constraints are
//! soft at `Settings::joint_hertz` and relaxed without bias like the contacts.
//!
//! The rows are worked in SIMD vectors (`Vec3A`, `Mat3A`), which round every lane as the
//! scalar `Vec3` and `Mat3` do (the same products and sums in the same order), so the results
//! are those of scalar arithmetic to the bit; in scalar vectors the hands' joints spent two
//! fifths of their instructions moving components between registers.

use glam::{Mat3, Mat3A, Quat, Vec3, Vec3A};

use super::lanes::{max, min};
use super::pair_mut;
use super::softness::Softness;
use crate::model::{JointKind, Model, MotorCommand};
use crate::state::{BodyState, JointImpulses};

/// Time constant of a position-mode motor near its target [s].
pub const POSITION_MOTOR_TIME: f32 = 0.02;

#[derive(Copy, Clone, Debug)]
pub struct JointConstraint {
    pub joint: u32,
    pub kind: JointKind,
    pub a: u32,
    pub b: u32,
    pub ma: f32,
    pub mb: f32,
    pub ia: Mat3A,
    pub ib: Mat3A,
    /// anchors relative to the centres of mass at the start of the step, world [m]
    pub r_a: Vec3A,
    pub r_b: Vec3A,
    /// c_b - c_a at the start of the step [m]
    pub delta_center: Vec3A,
    /// world rotation of each joint frame at the start of the step
    pub frame_a: Quat,
    pub frame_b: Quat,
    /// inverse of the point block's K (zero for a prismatic joint, which does not lock it)
    pub point_mass: Mat3A,
    /// inverse of the angular block's K (zero for a revolute joint, which locks two rows of it)
    pub angular_mass: Mat3A,
    /// effective mass along the axis [kg or kg m^2]
    pub axis_mass: f32,
    /// effective masses of the two rows across the axis
    pub cross_mass: [f32; 2],
    pub soft: Softness,
    pub spring_soft: Softness,
    pub spring_max: f32,
    pub spring_rest: f32,
    pub motor_max: f32,
    pub motor: MotorCommand,
    pub limits: Option<(f32, f32)>,
    pub impulses: JointImpulses,
    /// whether an impulse changes a's (b's) velocity: not for a body of zero inverse mass and
    /// inertia (kinematic, or fixed this step), whose updates are skipped
    pub a_responds: bool,
    pub b_responds: bool,
}

/// Where a joint stands inside a sub-step.
struct Pose {
    r_a: Vec3A,
    r_b: Vec3A,
    /// anchor b minus anchor a [m]
    separation: Vec3A,
    axis: Vec3A,
    frame_a: Quat,
    frame_b: Quat,
}

fn current(j: &JointConstraint, ba: &BodyState, bb: &BodyState) -> Pose {
    let r_a = ba.dq * j.r_a;
    let r_b = bb.dq * j.r_b;
    let separation = j.delta_center + (Vec3A::from(bb.dp) - Vec3A::from(ba.dp)) + r_b - r_a;
    let frame_a = ba.dq * j.frame_a;
    let frame_b = bb.dq * j.frame_b;
    Pose { r_a, r_b, separation, axis: frame_a * Vec3A::Z, frame_a, frame_b }
}

/// A body's velocities as the rows read and change them [m/s, rad/s].
struct Velocities {
    v: Vec3A,
    w: Vec3A,
}

impl Velocities {
    #[inline(always)]
    fn of(body: &BodyState) -> Velocities {
        Velocities { v: body.v.into(), w: body.w.into() }
    }
    #[inline(always)]
    fn store(&self, body: &mut BodyState) {
        body.v = self.v.into();
        body.w = self.w.into();
    }
}

/// The two directions across the joint axis that the locks act along: frame a's own x and
/// y, which turn with the frame. `prepare` computes each row's effective mass for them, and the
/// sub-steps must act along the same directions: a pair derived from the axis alone
/// (`any_orthonormal_pair`) jumps where the axis crosses a coordinate plane, so a hinge axis
/// turning in the horizontal plane (a spinning palm) swapped its rows' masses between the
/// directions, and a thin link, whose masses differ ninefold across its axes, blew up.
fn cross_axes(pose: &Pose) -> (Vec3A, Vec3A) {
    (pose.frame_a * Vec3A::X, pose.frame_a * Vec3A::Y)
}

/// Joint coordinate q: twist angle about frame a's z, or the slide along it.
fn coordinate(kind: JointKind, pose: &Pose) -> f32 {
    match kind {
        JointKind::Revolute => {
            let rel = pose.frame_a.inverse() * pose.frame_b;
            let rel = if rel.w < 0.0 { -rel } else { rel };
            2.0 * rel.z.atan2(rel.w)
        }
        JointKind::Prismatic => pose.separation.dot(pose.axis),
        JointKind::Fixed => 0.0,
    }
}

/// A row of the Jacobian on the two bodies: rate = u . (v_b - v_a) + ang_b . w_b - ang_a . w_a.
#[derive(Copy, Clone)]
struct Row {
    u: Vec3A,
    ang_a: Vec3A,
    ang_b: Vec3A,
}

impl Row {
    fn angular(axis: Vec3A) -> Row {
        Row { u: Vec3A::ZERO, ang_a: axis, ang_b: axis }
    }
    fn linear(u: Vec3A, r_a: Vec3A, r_b: Vec3A) -> Row {
        Row { u, ang_a: r_a.cross(u), ang_b: r_b.cross(u) }
    }
    fn mass(&self, j: &JointConstraint) -> f32 {
        let k = (j.ma + j.mb) * self.u.length_squared() + self.ang_a.dot(j.ia * self.ang_a) + self.ang_b.dot(j.ib * self.ang_b);
        if k > 0.0 {
            1.0 / k
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn rate(&self, ba: &Velocities, bb: &Velocities) -> f32 {
        self.u.dot(bb.v - ba.v) + self.ang_b.dot(bb.w) - self.ang_a.dot(ba.w)
    }
    #[inline(always)]
    fn apply(&self, j: &JointConstraint, ba: &mut Velocities, bb: &mut Velocities, impulse: f32) {
        if j.a_responds {
            ba.v -= j.ma * impulse * self.u;
            ba.w -= j.ia * (impulse * self.ang_a);
        }
        if j.b_responds {
            bb.v += j.mb * impulse * self.u;
            bb.w += j.ib * (impulse * self.ang_b);
        }
    }
}

/// The axis row of a joint at a pose: angular for revolute, linear through the anchors for
/// prismatic.
fn axis_row(kind: JointKind, pose: &Pose) -> Row {
    match kind {
        JointKind::Prismatic => Row::linear(pose.axis, pose.r_a + pose.separation, pose.r_b),
        _ => Row::angular(pose.axis),
    }
}

fn skew(r: Vec3A) -> Mat3A {
    Mat3A::from_cols(Vec3A::new(0.0, r.z, -r.y), Vec3A::new(-r.z, 0.0, r.x), Vec3A::new(r.y, -r.x, 0.0))
}

fn invert_or_zero(k: Mat3A) -> Mat3A {
    if k.determinant().abs() > 1e-20 {
        k.inverse()
    } else {
        Mat3A::ZERO
    }
}

/// Builds joint `index`'s constraint from the state at the start of the step.
#[allow(clippy::too_many_arguments)]
pub fn prepare(
    model: &Model,
    index: usize,
    centers: &[Vec3],
    rotations: &[Quat],
    bodies: &[BodyState],
    inv_inertia: &[Mat3],
    motor: MotorCommand,
    spring_rest: f32,
    impulses: JointImpulses,
    soft: Softness,
    h: f32,
) -> JointConstraint {
    let def = &model.joints[index];
    let (a, b) = (def.body_a as usize, def.body_b as usize);
    let (ma, mb) = (bodies[a].inv_mass, bodies[b].inv_mass);
    let (ia, ib) = (Mat3A::from(inv_inertia[a]), Mat3A::from(inv_inertia[b]));
    let (qa, qb) = (rotations[a], rotations[b]);
    let r_a = Vec3A::from(qa * (def.frame_a.position - model.body_local_com[a]));
    let r_b = Vec3A::from(qb * (def.frame_b.position - model.body_local_com[b]));
    let (a_responds, b_responds) = (ma != 0.0 || ia != Mat3A::ZERO, mb != 0.0 || ib != Mat3A::ZERO);
    // each kind reads one of the two blocks (revolute the point's, prismatic the orientation's,
    // fixed both): the other is not worked out. A side that does not respond (the palm of a
    // hand's first joints) adds nothing to the point's block, and is left out of its sum
    let locks_point = def.kind != JointKind::Prismatic;
    let locks_orientation = def.kind != JointKind::Revolute;
    let point_mass = if locks_point {
        let mut k = Mat3A::from_diagonal(Vec3::splat(ma + mb));
        if a_responds {
            k -= skew(r_a) * ia * skew(r_a);
        }
        if b_responds {
            k -= skew(r_b) * ib * skew(r_b);
        }
        invert_or_zero(k)
    } else {
        Mat3A::ZERO
    };
    let angular_mass = if locks_orientation { invert_or_zero(ia + ib) } else { Mat3A::ZERO };
    let mut j = JointConstraint {
        joint: index as u32,
        kind: def.kind,
        a: a as u32,
        b: b as u32,
        ma,
        mb,
        ia,
        ib,
        r_a,
        r_b,
        delta_center: (centers[b] - centers[a]).into(),
        frame_a: qa * def.frame_a.rotation,
        frame_b: qb * def.frame_b.rotation,
        point_mass,
        angular_mass,
        axis_mass: 0.0,
        cross_mass: [0.0; 2],
        soft,
        spring_soft: Softness::RIGID,
        spring_max: 0.0,
        spring_rest,
        motor_max: def.motor_max_effort,
        motor,
        limits: def.limits,
        impulses,
        a_responds,
        b_responds,
    };
    let fixed = BodyState::FIXED;
    let pose = current(&j, &fixed, &fixed);
    j.axis_mass = axis_row(j.kind, &pose).mass(&j);
    let (t1, t2) = cross_axes(&pose);
    j.cross_mass = match j.kind {
        JointKind::Revolute => [Row::angular(t1).mass(&j), Row::angular(t2).mass(&j)],
        JointKind::Prismatic => {
            [Row::linear(t1, pose.r_a + pose.separation, pose.r_b).mass(&j), Row::linear(t2, pose.r_a + pose.separation, pose.r_b).mass(&j)]
        }
        JointKind::Fixed => [0.0; 2],
    };
    if let Some(spring) = def.spring {
        if spring.stiffness > 0.0 && j.axis_mass > 0.0 {
            // M q'' = -k q - c q': omega^2 = k / M, 2 zeta omega = c / M
            let omega = (spring.stiffness / j.axis_mass).sqrt();
            let zeta = spring.damping / (2.0 * j.axis_mass * omega);
            j.spring_soft = Softness::new(omega / std::f32::consts::TAU, zeta, h);
        }
        j.spring_max = spring.max_effort;
    }
    j
}

pub fn warm_start(joints: &[JointConstraint], bodies: &mut [BodyState]) {
    for j in joints {
        let (body_a, body_b) = pair_mut(bodies, j.a as usize, j.b as usize);
        let pose = current(j, body_a, body_b);
        let (mut ba, mut bb) = (Velocities::of(body_a), Velocities::of(body_b));
        let imp = &j.impulses;
        let (linear, angular) = (Vec3A::from(imp.linear), Vec3A::from(imp.angular));
        // locking impulses are stored in world axes; a prismatic joint's act at b's anchor
        if j.a_responds {
            let lever_a = if j.kind == JointKind::Prismatic { pose.r_a + pose.separation } else { pose.r_a };
            ba.v -= j.ma * linear;
            ba.w -= j.ia * (lever_a.cross(linear) + angular);
        }
        if j.b_responds {
            bb.v += j.mb * linear;
            bb.w += j.ib * (pose.r_b.cross(linear) + angular);
        }
        let axial = imp.motor + imp.spring + imp.lower - imp.upper;
        axis_row(j.kind, &pose).apply(j, &mut ba, &mut bb, axial);
        ba.store(body_a);
        bb.store(body_b);
    }
}

pub fn solve<const USE_BIAS: bool>(joints: &mut [JointConstraint], bodies: &mut [BodyState], h: f32) {
    let inv_h = 1.0 / h;
    for j in joints.iter_mut() {
        let (body_a, body_b) = pair_mut(bodies, j.a as usize, j.b as usize);
        let pose = current(j, body_a, body_b);
        let (mut velocities_a, mut velocities_b) = (Velocities::of(body_a), Velocities::of(body_b));
        let (ba, bb) = (&mut velocities_a, &mut velocities_b);
        let row = axis_row(j.kind, &pose);
        let q = coordinate(j.kind, &pose);

        // spring towards the rest position, capped
        if j.spring_max > 0.0 && j.spring_soft.mass_scale > 0.0 && j.kind != JointKind::Fixed {
            let s = j.spring_soft;
            let c = q - j.spring_rest;
            let old = j.impulses.spring;
            let impulse = -j.axis_mass * s.mass_scale * (row.rate(ba, bb) + s.bias_rate * c) - s.impulse_scale * old;
            let cap = j.spring_max * h;
            j.impulses.spring = min(max(old + impulse, -cap), cap);
            row.apply(j, ba, bb, j.impulses.spring - old);
        }

        // motor: a velocity target, capped
        if j.motor_max > 0.0 && j.kind != JointKind::Fixed {
            let position = |target: f32, max_speed: f32| min(max((target - q) / POSITION_MOTOR_TIME, -max_speed), max_speed);
            let (target, max_effort) = match j.motor {
                MotorCommand::Off => (None, 0.0),
                MotorCommand::Velocity(v) => (Some(v), j.motor_max),
                MotorCommand::Position { target, max_speed } => (Some(position(target, max_speed)), j.motor_max),
                MotorCommand::VelocityLimited { speed, max_effort } => (Some(speed), min(max(max_effort, 0.0), j.motor_max)),
                MotorCommand::PositionLimited { target, max_speed, max_effort } => (Some(position(target, max_speed)), min(max(max_effort, 0.0), j.motor_max)),
            };
            let old = j.impulses.motor;
            let new = match target {
                Some(v) => {
                    let cap = max_effort * h;
                    min(max(old - j.axis_mass * (row.rate(ba, bb) - v), -cap), cap)
                }
                None => 0.0,
            };
            j.impulses.motor = new;
            row.apply(j, ba, bb, new - old);
        }

        // limits: one-sided, speculative before they are reached
        if let Some((lower, upper)) = j.limits {
            for (gap, sign) in [(q - lower, 1.0f32), (upper - q, -1.0f32)] {
                let (bias, mass_scale, impulse_scale) = if gap > 0.0 {
                    (gap * inv_h, 1.0, 0.0)
                } else if USE_BIAS {
                    (j.soft.bias_rate * gap, j.soft.mass_scale, j.soft.impulse_scale)
                } else {
                    (0.0, 1.0, 0.0)
                };
                let acc = if sign > 0.0 { &mut j.impulses.lower } else { &mut j.impulses.upper };
                let old = *acc;
                let rate = sign * row.rate(ba, bb);
                let impulse = -j.axis_mass * mass_scale * (rate + bias) - impulse_scale * old;
                *acc = max(old + impulse, 0.0);
                let delta = *acc - old;
                // a limit not reached pushes nothing: most joints, most of the time
                if delta != 0.0 {
                    row.apply(j, ba, bb, sign * delta);
                }
            }
        }

        let (bias_rate, mass_scale, impulse_scale) = if USE_BIAS { (j.soft.bias_rate, j.soft.mass_scale, j.soft.impulse_scale) } else { (0.0, 1.0, 0.0) };

        // orientation lock
        match j.kind {
            JointKind::Revolute => {
                let za = pose.axis;
                let zb = pose.frame_b * Vec3A::Z;
                let error = za.cross(zb);
                let (t1, t2) = cross_axes(&pose);
                let mut acc = Vec3A::from(j.impulses.angular);
                for (t, mass) in [(t1, j.cross_mass[0]), (t2, j.cross_mass[1])] {
                    let row = Row::angular(t);
                    let old = acc.dot(t);
                    let impulse = -mass * mass_scale * (row.rate(ba, bb) + bias_rate * error.dot(t)) - impulse_scale * old;
                    row.apply(j, ba, bb, impulse);
                    acc += impulse * t;
                }
                // the axis component is not locked
                j.impulses.angular = (acc - acc.dot(za) * za).into();
            }
            JointKind::Prismatic | JointKind::Fixed => {
                let rel = pose.frame_a.inverse() * pose.frame_b;
                let rel = if rel.w < 0.0 { -rel } else { rel };
                let error = pose.frame_a * (2.0 * Vec3A::new(rel.x, rel.y, rel.z));
                let rate = bb.w - ba.w;
                let old = Vec3A::from(j.impulses.angular);
                let impulse = -(j.angular_mass * (mass_scale * (rate + bias_rate * error))) - impulse_scale * old;
                j.impulses.angular = (old + impulse).into();
                if j.a_responds {
                    ba.w -= j.ia * impulse;
                }
                if j.b_responds {
                    bb.w += j.ib * impulse;
                }
            }
        }

        // anchor lock
        match j.kind {
            JointKind::Revolute | JointKind::Fixed => {
                let rate = bb.v + bb.w.cross(pose.r_b) - ba.v - ba.w.cross(pose.r_a);
                let old = Vec3A::from(j.impulses.linear);
                let impulse = -(j.point_mass * (mass_scale * (rate + bias_rate * pose.separation))) - impulse_scale * old;
                j.impulses.linear = (old + impulse).into();
                if j.a_responds {
                    ba.v -= j.ma * impulse;
                    ba.w -= j.ia * pose.r_a.cross(impulse);
                }
                if j.b_responds {
                    bb.v += j.mb * impulse;
                    bb.w += j.ib * pose.r_b.cross(impulse);
                }
            }
            JointKind::Prismatic => {
                let (t1, t2) = cross_axes(&pose);
                let mut acc = Vec3A::from(j.impulses.linear);
                for (t, mass) in [(t1, j.cross_mass[0]), (t2, j.cross_mass[1])] {
                    let row = Row::linear(t, pose.r_a + pose.separation, pose.r_b);
                    let old = acc.dot(t);
                    let impulse = -mass * mass_scale * (row.rate(ba, bb) + bias_rate * pose.separation.dot(t)) - impulse_scale * old;
                    row.apply(j, ba, bb, impulse);
                    acc += impulse * t;
                }
                j.impulses.linear = (acc - acc.dot(pose.axis) * pose.axis).into();
            }
        }
        velocities_a.store(body_a);
        velocities_b.store(body_b);
    }
}

/// A coupling as a constraint: q_f - ratio q_d - offset = 0 on the axis rows of two joints.
#[derive(Copy, Clone, Debug)]
pub struct CouplingConstraint {
    pub coupling: u32,
    /// indices into the step's joint constraints
    pub driver: u32,
    pub follower: u32,
    pub ratio: f32,
    pub offset: f32,
    pub max_effort: f32,
    pub impulse: f32,
}

pub fn solve_couplings<const USE_BIAS: bool>(
    couplings: &mut [CouplingConstraint],
    joints: &[JointConstraint],
    bodies: &mut [BodyState],
    soft: Softness,
    h: f32,
) {
    for c in couplings.iter_mut() {
        let (jd, jf) = (&joints[c.driver as usize], &joints[c.follower as usize]);
        let pose_d = current(jd, &bodies[jd.a as usize], &bodies[jd.b as usize]);
        let pose_f = current(jf, &bodies[jf.a as usize], &bodies[jf.b as usize]);
        let (row_d, row_f) = (axis_row(jd.kind, &pose_d), axis_row(jf.kind, &pose_f));
        let error = coordinate(jf.kind, &pose_f) - c.ratio * coordinate(jd.kind, &pose_d) - c.offset;
        // Jacobian pieces per body: the follower's row, minus ratio times the driver's
        let pieces = [
            (jf.a, -row_f.u, -row_f.ang_a, jf.ma, jf.ia),
            (jf.b, row_f.u, row_f.ang_b, jf.mb, jf.ib),
            (jd.a, c.ratio * row_d.u, c.ratio * row_d.ang_a, jd.ma, jd.ia),
            (jd.b, -c.ratio * row_d.u, -c.ratio * row_d.ang_b, jd.mb, jd.ib),
        ];
        let mut k = 0.0;
        let mut rate = 0.0;
        for (i, &(body, u, ang, m, inv_i)) in pieces.iter().enumerate() {
            // sum the pieces that act on the same body before squaring
            if pieces[..i].iter().any(|p| p.0 == body) {
                continue;
            }
            let (mut u_sum, mut ang_sum) = (u, ang);
            for p in &pieces[i + 1..] {
                if p.0 == body {
                    u_sum += p.1;
                    ang_sum += p.2;
                }
            }
            k += m * u_sum.length_squared() + ang_sum.dot(inv_i * ang_sum);
            let s = Velocities::of(&bodies[body as usize]);
            rate += u_sum.dot(s.v) + ang_sum.dot(s.w);
        }
        if k <= 0.0 {
            continue;
        }
        let mass = 1.0 / k;
        let (bias_rate, mass_scale, impulse_scale) = if USE_BIAS { (soft.bias_rate, soft.mass_scale, soft.impulse_scale) } else { (0.0, 1.0, 0.0) };
        let old = c.impulse;
        let impulse = -mass * mass_scale * (rate + bias_rate * error) - impulse_scale * old;
        let cap = c.max_effort * h;
        c.impulse = min(max(old + impulse, -cap), cap);
        let delta = c.impulse - old;
        for &(body, u, ang, m, inv_i) in &pieces {
            let mut s = Velocities::of(&bodies[body as usize]);
            s.v += m * delta * u;
            s.w += inv_i * (delta * ang);
            s.store(&mut bodies[body as usize]);
        }
    }
}

pub fn warm_start_couplings(couplings: &[CouplingConstraint], joints: &[JointConstraint], bodies: &mut [BodyState]) {
    for c in couplings {
        let (jd, jf) = (&joints[c.driver as usize], &joints[c.follower as usize]);
        let pose_d = current(jd, &bodies[jd.a as usize], &bodies[jd.b as usize]);
        let pose_f = current(jf, &bodies[jf.a as usize], &bodies[jf.b as usize]);
        let (row_d, row_f) = (axis_row(jd.kind, &pose_d), axis_row(jf.kind, &pose_f));
        let pieces = [
            (jf.a, -row_f.u, -row_f.ang_a, jf.ma, jf.ia),
            (jf.b, row_f.u, row_f.ang_b, jf.mb, jf.ib),
            (jd.a, c.ratio * row_d.u, c.ratio * row_d.ang_a, jd.ma, jd.ia),
            (jd.b, -c.ratio * row_d.u, -c.ratio * row_d.ang_b, jd.mb, jd.ib),
        ];
        for &(body, u, ang, m, inv_i) in &pieces {
            let mut s = Velocities::of(&bodies[body as usize]);
            s.v += m * c.impulse * u;
            s.w += inv_i * (c.impulse * ang);
            s.store(&mut bodies[body as usize]);
        }
    }
}

/// Joint coordinate and rate from a state (for sensing after a step).
pub fn measure(model: &Model, index: usize, centers: &[Vec3], rotations: &[Quat], velocities: &[Vec3], angular: &[Vec3]) -> (f32, f32) {
    let def = &model.joints[index];
    let (a, b) = (def.body_a as usize, def.body_b as usize);
    let (qa, qb) = (rotations[a], rotations[b]);
    let r_a = qa * (def.frame_a.position - model.body_local_com[a]);
    let r_b = qb * (def.frame_b.position - model.body_local_com[b]);
    let pose = Pose {
        r_a: r_a.into(),
        r_b: r_b.into(),
        separation: (centers[b] + r_b - centers[a] - r_a).into(),
        axis: (qa * def.frame_a.rotation * Vec3::Z).into(),
        frame_a: qa * def.frame_a.rotation,
        frame_b: qb * def.frame_b.rotation,
    };
    let q = coordinate(def.kind, &pose);
    let sa = Velocities { v: velocities[a].into(), w: angular[a].into() };
    let sb = Velocities { v: velocities[b].into(), w: angular[b].into() };
    let rate = match def.kind {
        JointKind::Fixed => 0.0,
        kind => axis_row(kind, &pose).rate(&sa, &sb),
    };
    (q, rate)
}
