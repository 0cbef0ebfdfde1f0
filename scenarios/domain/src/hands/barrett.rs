//! `barrett_bh8`: the BarrettHand BH8 (BH8-282 kinematics), three fingers and four motors.
//!
//! Geometry, in the palm frame (origin at the centre of the palm's front face, the palm facing
//! -z): finger 3 is fixed, its proximal axis at (0, +R, -H); fingers 1 and 2 ride on knuckles
//! that turn about the palm normal at (+-Aw, 0), their proximal axes R out from there, at
//! (+-Aw, -R, -H) when the spread is 0 (fingers 1 and 2 side by side, facing finger 3). The
//! spread turns both knuckles outwards by the same angle (one motor on `spread_1`, a rigid
//! coupling for `spread_2`), 0 to 180 degrees. At q = 0 a finger lies flat, radially out;
//! closing turns it up in front of the palm and in, the distal link bent by a fixed
//! `distal_bend` from the proximal one plus its joint angle.
//!
//! TCP: on the palm axis, where finger 3's fingertip crosses it when the hand closes on
//! nothing (proximal and distal turning together at `distal_ratio`): 95 mm in front of the
//! palm face with the shipped figures (`BarrettParams::tcp_depth`). Fingers 1 and 2 cross the
//! same plane +-Aw beside it at spread 0, and meet there at spread 90 degrees.
//!
//! Drive (one motor per finger, HANDS.md's TorqueSwitch model): closing, the proximal joint
//! has a velocity motor at `proximal_max / closing_time` capped at the breakaway torque, and
//! the distal joint one at `distal_ratio` of that speed capped at the fingertip torque
//! (`force * distal_length`). When the inner link meets enough resistance its motor stalls at
//! the breakaway cap: the clutch slips, the proximal link stops and is held where it is (the
//! worm drive is not backdrivable: a position hold with the larger `hold_torque` cap), and
//! the distal link keeps closing alone until it stalls on the object or reaches its limit.
//! If the fingertip is blocked first, the whole finger stops (the distal gear is rigid to the
//! motor). A stalled distal link keeps pressing at its cap (the motor's stall current), so a
//! grasp keeps its squeeze. Closing on nothing ends with every link at its upper limit.
//!
//! `open` takes an aperture: twice the distance of finger 3's fingertip from the palm axis
//! along the closing path (`BarrettParams::aperture`), from 0 (fingertips on the axis) to the
//! flat hand's span.

use engine::{BodyKind, CouplingDef, JointId, JointKind, Mat3, ModelBuilder, MotorCommand, Quat, ShapeDef, State, Vec3};
use serde::Deserialize;

use super::build::{add_body, add_materials, add_palm, bisect, forward, joint, Built, Placement, Screw};
use super::params::{positive, stall_detection, within, ArmParams, BaselineParams, HandMaterialParams};
use super::{Fingers, Grip, HandBodies, HandError, HandJoint, HandLink};

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BarrettParams {
    pub geometry: BarrettGeometry,
    pub drive: BarrettDrive,
    pub material: HandMaterialParams,
    pub arm: ArmParams,
    pub baseline: BaselineParams,
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BarrettGeometry {
    /// spread axes' distance from the palm centre (Aw) [m]
    pub knuckle_offset: f32,
    /// proximal axis' distance from its spread axis (A1), and finger 3's from the palm centre [m]
    pub finger_radius: f32,
    /// proximal axes in front of the palm's face [m]
    pub joint_height: f32,
    /// [m]
    pub proximal_length: f32,
    /// distal joint to fingertip [m]
    pub distal_length: f32,
    /// fixed bend of the distal link towards the palm at distal angle 0 [rad]
    pub distal_bend: f32,
    /// [m]
    pub link_half_width: f32,
    /// [m]
    pub link_half_thickness: f32,
    /// [m]
    pub palm_half_extents: [f32; 3],
    /// [kg]
    pub knuckle_mass: f32,
    pub proximal_mass: f32,
    pub distal_mass: f32,
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BarrettDrive {
    /// joint ranges from 0 [rad]
    pub spread_max: f32,
    pub proximal_max: f32,
    pub distal_max: f32,
    /// distal speed over proximal speed while closing
    pub distal_ratio: f32,
    /// proximal 0 to `proximal_max` on nothing [s]
    pub closing_time: f32,
    /// proximal torque at which the clutch slips [N m]
    pub breakaway_torque: f32,
    /// default fingertip force [N]; the distal torque cap is force * distal_length
    pub fingertip_force: f32,
    /// largest settable fingertip force [N]
    pub fingertip_force_max: f32,
    /// torque a stopped (worm-held) link withstands [N m]
    pub hold_torque: f32,
    /// [rad/s]
    pub spread_speed: f32,
    /// [N m]
    pub spread_torque: f32,
    pub stall_fraction: f32,
    /// [rad/s]
    pub stall_speed: f32,
    pub stall_steps: u32,
}

impl BarrettParams {
    pub(super) fn validate(&self) -> Result<(), String> {
        let g = &self.geometry;
        for (name, v) in [
            ("geometry.knuckle_offset", g.knuckle_offset),
            ("geometry.finger_radius", g.finger_radius),
            ("geometry.joint_height", g.joint_height),
            ("geometry.proximal_length", g.proximal_length),
            ("geometry.distal_length", g.distal_length),
            ("geometry.link_half_width", g.link_half_width),
            ("geometry.link_half_thickness", g.link_half_thickness),
            ("geometry.knuckle_mass", g.knuckle_mass),
            ("geometry.proximal_mass", g.proximal_mass),
            ("geometry.distal_mass", g.distal_mass),
        ] {
            positive(name, v)?;
        }
        within("geometry.distal_bend", g.distal_bend, 0.0, 1.5, "rad")?;
        for v in g.palm_half_extents {
            positive("geometry.palm_half_extents", v)?;
        }
        let d = &self.drive;
        within("drive.spread_max", d.spread_max, 0.0, 3.2, "rad")?;
        within("drive.proximal_max", d.proximal_max, 0.5, 3.0, "rad")?;
        within("drive.distal_max", d.distal_max, 0.0, 2.0, "rad")?;
        within("drive.distal_ratio", d.distal_ratio, 0.0, 2.0, "")?;
        for (name, v) in [
            ("drive.closing_time", d.closing_time),
            ("drive.breakaway_torque", d.breakaway_torque),
            ("drive.fingertip_force_max", d.fingertip_force_max),
            ("drive.spread_speed", d.spread_speed),
            ("drive.spread_torque", d.spread_torque),
        ] {
            positive(name, v)?;
        }
        self.check_force(d.fingertip_force).map_err(|e| format!("drive.fingertip_force: {e}"))?;
        let needed = d.breakaway_torque.max(d.fingertip_force_max * g.distal_length);
        within("drive.hold_torque", d.hold_torque, needed, f32::MAX, "N m (at least the breakaway and the largest fingertip torque)")?;
        within("drive.stall_fraction", d.stall_fraction, 0.0, 1.0, "")?;
        stall_detection(d.stall_speed, d.stall_steps)?;
        if !(self.aperture(0.0) > 0.0 && self.aperture(d.proximal_max) < 0.0) {
            return Err("geometry: finger 3's fingertip never crosses the palm axis when closing; no TCP".into());
        }
        self.material.validate()
    }

    /// A fingertip force the hand can be set to, or why not.
    pub fn check_force(&self, force: f32) -> Result<f32, String> {
        within("force", force, 0.0, self.drive.fingertip_force_max, "N (the barrett_bh8 fingertip force)").map(|_| force)
    }

    /// Proximal closing speed [rad/s].
    pub fn proximal_speed(&self) -> f32 {
        self.drive.proximal_max / self.drive.closing_time
    }

    /// Finger 3 in the palm frame: its two joints and its fingertip at q = 0.
    fn finger3(&self) -> ([Screw; 2], Vec3) {
        let g = &self.geometry;
        let (u, a) = (Vec3::Y, Vec3::NEG_X);
        let j = Vec3::new(0.0, g.finger_radius, -g.joint_height);
        let d = j + g.proximal_length * u;
        let tip = d + g.distal_length * (Quat::from_axis_angle(a, g.distal_bend) * u);
        ([Screw { point: j, axis: a }, Screw { point: d, axis: a }], tip)
    }

    /// Finger 3's fingertip in the palm frame at proximal angle q, the distal following at
    /// `distal_ratio`.
    pub(super) fn tip_at(&self, q: f32) -> Vec3 {
        let (chain, tip) = self.finger3();
        forward(&chain, &[q, (self.drive.distal_ratio * q).min(self.drive.distal_max)], tip)
    }

    /// Twice finger 3's fingertip distance from the palm axis at proximal angle q (negative
    /// once it has crossed) [m].
    pub fn aperture(&self, q: f32) -> f32 {
        2.0 * self.tip_at(q).y
    }

    /// The proximal angle where the fingertips reach the palm axis (aperture 0) [rad].
    pub fn meeting_angle(&self) -> f32 {
        // the first crossing: scan, then bisect inside the first bracket
        let n = 200;
        let step = self.drive.proximal_max / n as f32;
        let k = (1..=n).find(|&k| self.aperture(k as f32 * step) <= 0.0).unwrap_or(n);
        bisect((k - 1) as f32 * step, k as f32 * step, |q| self.aperture(q))
    }

    /// The TCP's distance in front of the palm face [m].
    pub fn tcp_depth(&self) -> f32 {
        -self.tip_at(self.meeting_angle()).z
    }

    /// How far below the TCP the fingers' lowest point is at `aperture` (between the
    /// fingertips' centre lines) [m]: the lower edge of finger 3's distal link at its tip, the
    /// link `link_half_thickness` either side of its centre line. From the widest opening to
    /// about 110 mm the fingertips sink as they close, then rise to the TCP: at 60 mm they hang
    /// 15.1 mm below it and the edge 21.0 mm, at 30 mm 9.2 and 15.8 mm.
    pub fn edge_below(&self, aperture: f32) -> Result<f32, String> {
        let q = self.angle_for_aperture(aperture)?;
        let (chain, _) = self.finger3();
        let elbow = forward(&chain[..1], &[q], chain[1].point);
        let tip = self.tip_at(q);
        let along = (tip - elbow).normalize();
        let across = chain[0].axis.cross(along) * self.geometry.link_half_thickness;
        let lowest = (tip + across).z.min((tip - across).z);
        Ok(-lowest - self.tcp_depth())
    }

    /// The proximal angle that opens the hand to `aperture` [m], or why it cannot.
    pub fn angle_for_aperture(&self, aperture: f32) -> Result<f32, String> {
        let widest = self.aperture(0.0);
        within("open", aperture, 0.0, widest, "m (the barrett_bh8 aperture, twice the fingertip's distance from the palm axis)")?;
        Ok(bisect(0.0, self.meeting_angle(), |q| self.aperture(q) - aperture))
    }

    /// The proximal angles of fingers 1, 2 and 3 that stand each fingertip `aperture` / 2 from
    /// where the three closing lines meet at `spread` [rad], or why they cannot. The lines of
    /// fingers 1 and 2 cross finger 3's (the palm's y axis) at Aw cot(spread), towards finger
    /// 3 below 90 degrees; fingers 1 and 2 stand Aw / sin(spread) farther from that point than
    /// from their spread axes, finger 3 Aw cot(spread) nearer than from the palm axis. Opened
    /// alike, finger 3 would reach an object there that much earlier and shove it off.
    pub fn tripod_angles(&self, aperture: f32, spread: f32) -> Result<[f32; 3], String> {
        within("open", aperture, 0.0, self.aperture(0.0), "m (the barrett_bh8 tripod aperture)")?;
        if !(spread > 0.0 && spread < std::f32::consts::PI) {
            return Err(format!("open: a tripod opening needs the spread inside (0, pi) rad, got {spread}"));
        }
        let aw = self.geometry.knuckle_offset;
        let (spread_finger, finger_3) = (aperture - 2.0 * aw / spread.sin(), aperture + 2.0 * aw / spread.tan());
        let angle = |a: f32, finger: &str| {
            self.angle_for_aperture(a).map_err(|_| {
                format!(
                    "open: a tripod aperture of {aperture} m at spread {spread} rad needs {finger} opened to {a:.4} m, outside 0..{:.4}",
                    self.aperture(0.0)
                )
            })
        };
        let (a12, a3) = (angle(spread_finger, "fingers 1 and 2")?, angle(finger_3, "finger 3")?);
        Ok([a12, a12, a3])
    }

    /// Time to close on nothing until every link is at its limit [s].
    pub fn closing_on_nothing_time(&self) -> f32 {
        let d = &self.drive;
        let w = self.proximal_speed();
        (d.proximal_max / w).max(d.distal_max / (w * d.distal_ratio))
    }
}

/// Joint ids of one built hand.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct BarrettLayout {
    pub spread: [JointId; 2],
    /// fingers 1, 2, 3
    pub proximal: [JointId; 3],
    pub distal: [JointId; 3],
}

/// A box link from `from` along `u` of length `len`, its thickness across `a x u`.
fn link_pose(from: Vec3, u: Vec3, a: Vec3, len: f32) -> (Vec3, Quat) {
    let rotation = Quat::from_mat3(&Mat3::from_cols(a, u, a.cross(u)));
    (from + 0.5 * len * u, rotation)
}

pub(super) fn build(p: &BarrettParams, builder: &mut ModelBuilder, at: &Placement, name: &str, group: u32) -> HandBodies {
    let g = &p.geometry;
    let d = &p.drive;
    let (link_material, palm_material) = add_materials(builder, &p.material, name, "barrett_bh8", "finger");

    // palm frame -> TCP frame: the TCP is tcp_depth in front of the palm face
    let face = Vec3::new(0.0, 0.0, p.tcp_depth());
    let palm_half = Vec3::from_array(g.palm_half_extents);
    let palm = add_palm(builder, at, name, palm_half, face, palm_material, group);
    let mut links = Vec::new();
    let mut joints = Vec::new();
    let mut body = |builder: &mut ModelBuilder, link: &str, half: Vec3, mass: f32, (position, rotation): (Vec3, Quat), fingertip: bool| {
        let b = add_body(
            builder,
            at,
            format!("{name}/{link}"),
            BodyKind::Dynamic,
            ShapeDef::Box { half_extents: half },
            mass,
            link_material,
            group,
            position,
            rotation,
        );
        links.push(HandLink { name: link.to_string(), body: b.id, fingertip });
        b
    };
    let mut add_joint = |builder: &mut ModelBuilder, joint_name: &str, def: engine::JointDef| {
        let id = builder.add_joint(def);
        joints.push(HandJoint { name: joint_name.to_string(), id });
        id
    };

    // spread knuckles of fingers 1 (+x) and 2 (-x): boxes from the spread axis to the
    // proximal axis, between the palm face and the joint height
    let h = g.joint_height;
    let mut spread = [0; 2];
    let mut bases: Vec<Built> = Vec::new();
    for (k, sign) in [(0usize, 1.0f32), (1, -1.0)] {
        let axis_point = face + Vec3::new(sign * g.knuckle_offset, 0.0, -h);
        let half = Vec3::new(g.link_half_width, 0.5 * g.finger_radius + g.link_half_width, 0.5 * h);
        let centre = face + Vec3::new(sign * g.knuckle_offset, -0.5 * g.finger_radius, -0.5 * h);
        let knuckle = body(builder, &format!("knuckle_{}", k + 1), half, g.knuckle_mass, (centre, Quat::IDENTITY), false);
        let axis = at.vector(Vec3::new(0.0, 0.0, sign));
        let mut def =
            joint(format!("{name}/spread_{}", k + 1), JointKind::Revolute, &palm, &knuckle, at.point(axis_point), axis).with_limits(0.0, d.spread_max);
        if k == 0 {
            def = def.with_motor(d.spread_torque);
        }
        spread[k] = add_joint(builder, &format!("spread_{}", k + 1), def);
        bases.push(knuckle);
    }
    // finger 3's base: a knuckle fixed to the palm, like the spreading ones. A light finger
    // jointed straight to the kinematic palm shook loose (hundreds of rad/s) when the palm
    // turned while the finger was closed at its limits, through a dynamic base it stayed
    // put. The cause, a joint's lock rows jumping between directions as its axis turned, is
    // fixed in the engine (`tests/joints.rs`, the spinning palm); the knuckle stays for its
    // shape.
    let knuckle_3 = {
        let half = Vec3::new(g.link_half_width, 0.5 * g.finger_radius + g.link_half_width, 0.5 * h);
        let centre = face + Vec3::new(0.0, 0.5 * g.finger_radius, -0.5 * h);
        let knuckle = body(builder, "knuckle_3", half, g.knuckle_mass, (centre, Quat::IDENTITY), false);
        builder.add_joint(joint(
            format!("{name}/mount_3"),
            JointKind::Fixed,
            &palm,
            &knuckle,
            at.point(face + Vec3::new(0.0, 0.0, -0.5 * h)),
            at.vector(Vec3::Z),
        ));
        knuckle
    };
    bases.push(knuckle_3);
    builder.add_coupling(CouplingDef {
        name: format!("{name}/spread"),
        driver: spread[0],
        follower: spread[1],
        ratio: 1.0,
        offset: 0.0,
        max_effort: f32::INFINITY,
    });

    // fingers: proximal axis j, radial direction u, closing axis a = u x (-z)
    let fingers = [
        (Vec3::new(g.knuckle_offset, -g.finger_radius, -h), Vec3::NEG_Y),
        (Vec3::new(-g.knuckle_offset, -g.finger_radius, -h), Vec3::NEG_Y),
        (Vec3::new(0.0, g.finger_radius, -h), Vec3::Y),
    ];
    let half = |len: f32| Vec3::new(g.link_half_width, 0.5 * len, g.link_half_thickness);
    let mut proximal = [0; 3];
    let mut distal = [0; 3];
    for (k, (j, u)) in fingers.into_iter().enumerate() {
        let f = k + 1;
        let j = face + j;
        let a = u.cross(Vec3::NEG_Z);
        let dj = j + g.proximal_length * u;
        let du = Quat::from_axis_angle(a, g.distal_bend) * u;
        let prox = body(builder, &format!("f{f}_proximal"), half(g.proximal_length), g.proximal_mass, link_pose(j, u, a, g.proximal_length), false);
        let dist = body(builder, &format!("f{f}_distal"), half(g.distal_length), g.distal_mass, link_pose(dj, du, a, g.distal_length), true);
        let def = joint(format!("{name}/f{f}_proximal"), JointKind::Revolute, &bases[k], &prox, at.point(j), at.vector(a))
            .with_limits(0.0, d.proximal_max)
            .with_motor(d.hold_torque);
        proximal[k] = add_joint(builder, &format!("f{f}_proximal"), def);
        let def = joint(format!("{name}/f{f}_distal"), JointKind::Revolute, &prox, &dist, at.point(dj), at.vector(a))
            .with_limits(0.0, d.distal_max)
            .with_motor(d.hold_torque);
        distal[k] = add_joint(builder, &format!("f{f}_distal"), def);
    }

    HandBodies::assemble(
        name,
        super::HandParams::BarrettBh8(p.clone()),
        at,
        &palm,
        links,
        joints,
        vec![link_material, palm_material],
        Fingers::Barrett(BarrettFingers::new(p), p.clone(), BarrettLayout { spread, proximal, distal }),
    )
}

/// how far inside its limit a link that closed onto it is held [rad]
const LIMIT_MARGIN: f32 = 0.02;

/// One finger while closing.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
struct FingerState {
    /// the proximal link has stopped (breakaway, its limit, or the fingertip blocked) and is
    /// held at this angle [rad]
    proximal_hold: Option<f32>,
    /// the distal link has stalled or reached its limit
    distal_stopped: bool,
    /// ... at its limit
    distal_at_limit: bool,
    /// each link has turned closed at least once during this close (only then can it be
    /// pushed back: a link starting from rest may sag before its motor takes hold)
    proximal_moved: bool,
    distal_moved: bool,
    /// a link stopped on something (not at a limit)
    on_object: bool,
    /// steps each link has looked stalled
    proximal_count: u32,
    distal_count: u32,
}

#[derive(Clone, Debug, PartialEq)]
enum Mode {
    /// fingers 1, 2 and 3 to proximal angles [rad]
    Open {
        angles: [f32; 3],
    },
    Closing,
    /// the lab's stochastic finger routine
    Stepping(Box<Stepping>),
}

/// The benchmark authors' Barrett grasp routine (HANDS.md, "The lab's own Barrett grasp
/// routine"): every tick each inner joint steps +`step` with probability `p_forward`, 0 with
/// `p_hold`, -`step` otherwise, its outer joint a third of that; an inner joint stops once its
/// torque passes a threshold drawn per trial from `inner_thresholds`, an outer one once its
/// inner has stopped and its own torque passes one drawn from `outer_thresholds`; the routine
/// ends when the steps of a tick sum to under `quiet_sum` for more than `quiet_ticks` ticks, or
/// after `max_ticks`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SteppingRoutine {
    /// [s] [assumption] CoppeliaSim's default 50 ms simulation step, one control tick each
    pub tick: f32,
    /// [rad]
    pub step: f32,
    pub p_forward: f64,
    pub p_hold: f64,
    /// [N m] [assumption] the simulator's force units read as N m for revolute joints
    pub inner_thresholds: [f32; 5],
    pub outer_thresholds: [f32; 3],
    /// [rad]
    pub quiet_sum: f32,
    pub quiet_ticks: u32,
    pub max_ticks: u32,
}

impl Default for SteppingRoutine {
    fn default() -> Self {
        SteppingRoutine {
            tick: 0.05,
            step: 3f32.to_radians(),
            p_forward: 0.7,
            p_hold: 0.2,
            inner_thresholds: [0.8, 0.9, 1.0, 1.1, 1.2],
            outer_thresholds: [0.1, 0.2, 0.3],
            quiet_sum: 2f32.to_radians(),
            quiet_ticks: 4,
            max_ticks: 50,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
struct Stepping {
    routine: SteppingRoutine,
    rng: crate::rng::Rng,
    inner_threshold: f32,
    outer_threshold: f32,
    /// joint targets, fingers 1, 2, 3 (None until the first step reads where they are)
    inner: Option<[f32; 3]>,
    outer: [f32; 3],
    inner_stopped: [bool; 3],
    outer_stopped: [bool; 3],
    ticks: u32,
    quiet: u32,
    next_tick: f64,
    done: bool,
}

/// The hand's per-trial controller state.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct BarrettFingers {
    mode: Mode,
    spread: f32,
    /// distal torque cap [N m]
    distal_cap: f32,
    fingers: [FingerState; 3],
}

impl BarrettFingers {
    pub fn new(p: &BarrettParams) -> Self {
        BarrettFingers {
            mode: Mode::Open { angles: [0.0; 3] },
            spread: 0.0,
            distal_cap: p.drive.fingertip_force * p.geometry.distal_length,
            fingers: [FingerState::default(); 3],
        }
    }

    pub fn open(&mut self, p: &BarrettParams, aperture: Option<f32>) -> Result<(), HandError> {
        let angle = match aperture {
            Some(a) => p.angle_for_aperture(a).map_err(HandError)?,
            None => 0.0,
        };
        self.mode = Mode::Open { angles: [angle; 3] };
        Ok(())
    }

    /// Opens the fingers about where their closing lines meet at the current spread
    /// (`BarrettParams::tripod_angles`).
    pub fn open_tripod(&mut self, p: &BarrettParams, aperture: f32) -> Result<(), HandError> {
        self.mode = Mode::Open { angles: p.tripod_angles(aperture, self.spread).map_err(HandError)? };
        Ok(())
    }

    pub fn close(&mut self, p: &BarrettParams, force: Option<f32>) -> Result<(), HandError> {
        let force = p.check_force(force.unwrap_or(p.drive.fingertip_force)).map_err(HandError)?;
        self.distal_cap = force * p.geometry.distal_length;
        self.mode = Mode::Closing;
        self.fingers = [FingerState::default(); 3];
        Ok(())
    }

    /// Starts the lab's stochastic routine from where the fingers are, its thresholds and
    /// steps drawn from `seed`.
    pub fn step_close(&mut self, routine: SteppingRoutine, seed: u64) -> Result<(), HandError> {
        if !(routine.tick > 0.0 && routine.step > 0.0 && routine.max_ticks > 0) {
            return Err(HandError(format!("stepping routine: tick, step and max_ticks must be positive, got {routine:?}")));
        }
        let mut rng = crate::rng::Rng::new(seed);
        let inner_threshold = routine.inner_thresholds[rng.below(routine.inner_thresholds.len() as u64) as usize];
        let outer_threshold = routine.outer_thresholds[rng.below(routine.outer_thresholds.len() as u64) as usize];
        self.mode = Mode::Stepping(Box::new(Stepping {
            routine,
            rng,
            inner_threshold,
            outer_threshold,
            inner: None,
            outer: [0.0; 3],
            inner_stopped: [false; 3],
            outer_stopped: [false; 3],
            ticks: 0,
            quiet: 0,
            next_tick: f64::NEG_INFINITY,
            done: false,
        }));
        Ok(())
    }

    pub fn set_spread(&mut self, p: &BarrettParams, angle: f32) -> Result<(), HandError> {
        self.spread = within("spread", angle, 0.0, p.drive.spread_max, "rad (the barrett_bh8 spread)").map(|_| angle).map_err(HandError)?;
        Ok(())
    }

    pub fn before_step(&mut self, p: &BarrettParams, layout: &BarrettLayout, model: &engine::Model, state: &mut State) -> Grip {
        let d = &p.drive;
        let w = p.proximal_speed();
        state.set_joint_motor(
            model,
            layout.spread[0],
            MotorCommand::PositionLimited { target: self.spread, max_speed: d.spread_speed, max_effort: d.spread_torque },
        );
        match &mut self.mode {
            Mode::Stepping(run) => {
                if run.inner.is_none() {
                    run.inner = Some(std::array::from_fn(|k| state.joint_position[layout.proximal[k] as usize]));
                    run.outer = std::array::from_fn(|k| state.joint_position[layout.distal[k] as usize]);
                    run.next_tick = state.time;
                }
                if !run.done && state.time + 1e-9 >= run.next_tick {
                    run.next_tick += run.routine.tick as f64;
                    let r = run.routine;
                    let inner = run.inner.as_mut().expect("set above");
                    let mut moved = 0.0;
                    for k in 0..3 {
                        let (jp, jd) = (layout.proximal[k] as usize, layout.distal[k] as usize);
                        run.inner_stopped[k] |= state.joint_motor_effort[jp].abs() > run.inner_threshold;
                        run.outer_stopped[k] |= run.inner_stopped[k] && state.joint_motor_effort[jd].abs() > run.outer_threshold;
                        let u = run.rng.f64();
                        let step = if u < r.p_forward {
                            r.step
                        } else if u < r.p_forward + r.p_hold {
                            0.0
                        } else {
                            -r.step
                        };
                        if !run.inner_stopped[k] {
                            let next = (inner[k] + step).clamp(0.0, d.proximal_max);
                            moved += (next - inner[k]).abs();
                            inner[k] = next;
                        }
                        if !run.outer_stopped[k] {
                            let next = (run.outer[k] + step / 3.0).clamp(0.0, d.distal_max);
                            moved += (next - run.outer[k]).abs();
                            run.outer[k] = next;
                        }
                    }
                    run.ticks += 1;
                    run.quiet = if moved < r.quiet_sum { run.quiet + 1 } else { 0 };
                    run.done = run.quiet > r.quiet_ticks || run.ticks >= r.max_ticks;
                }
                let inner = run.inner.expect("set above");
                for k in 0..3 {
                    for (j, target, speed) in [(layout.proximal[k], inner[k], w), (layout.distal[k], run.outer[k], w * d.distal_ratio)] {
                        state.set_joint_motor(model, j, MotorCommand::PositionLimited { target, max_speed: speed, max_effort: d.hold_torque });
                    }
                }
                match (run.done, run.inner_stopped.iter().any(|&s| s)) {
                    (false, _) => Grip::Closing,
                    (true, true) => Grip::Stalled,
                    (true, false) => Grip::ClosedOnNothing,
                }
            }
            Mode::Open { angles } => {
                let angles = *angles;
                let mut there = true;
                for (k, angle) in angles.into_iter().enumerate() {
                    let distal = (d.distal_ratio * angle).min(d.distal_max);
                    for (j, target, speed) in [(layout.proximal[k], angle, w), (layout.distal[k], distal, w * d.distal_ratio)] {
                        state.set_joint_motor(model, j, MotorCommand::PositionLimited { target, max_speed: speed, max_effort: d.hold_torque });
                        let (q, rate) = (state.joint_position[j as usize], state.joint_velocity[j as usize]);
                        there &= (q - target).abs() < 0.01 && rate.abs() < 0.05;
                    }
                }
                if there {
                    Grip::Open
                } else {
                    Grip::Opening
                }
            }
            Mode::Closing => {
                let mut done = true;
                let mut on_object = false;
                for k in 0..3 {
                    let (jp, jd) = (layout.proximal[k] as usize, layout.distal[k] as usize);
                    let f = &mut self.fingers[k];
                    // at its cap and not advancing; a link pushed back open counts too (the
                    // worm drive does not backdrive: once pushed, it is held where it is)
                    let stalled = |effort: f32, rate: f32, cap: f32, moved: bool| {
                        effort >= d.stall_fraction * cap && (rate.abs() < d.stall_speed || (moved && rate < 0.0))
                    };
                    f.proximal_moved |= state.joint_velocity[jp] > d.stall_speed;
                    f.distal_moved |= state.joint_velocity[jd] > d.stall_speed;

                    // the proximal link: breakaway (stalled at its cap) or its limit
                    if f.proximal_hold.is_none() {
                        let q = state.joint_position[jp];
                        f.proximal_count = if stalled(state.joint_motor_effort[jp], state.joint_velocity[jp], d.breakaway_torque, f.proximal_moved) {
                            f.proximal_count + 1
                        } else {
                            0
                        };
                        if q >= d.proximal_max - 0.01 {
                            f.proximal_hold = Some(q);
                        } else if f.proximal_count >= d.stall_steps {
                            f.proximal_hold = Some(q);
                            f.on_object = true;
                        }
                    }
                    // the distal link: stalled at its cap, or its limit; blocked before the
                    // breakaway, it stops the whole finger
                    if !f.distal_stopped {
                        f.distal_count = if stalled(state.joint_motor_effort[jd], state.joint_velocity[jd], self.distal_cap, f.distal_moved) {
                            f.distal_count + 1
                        } else {
                            0
                        };
                        if state.joint_position[jd] >= d.distal_max - 0.01 {
                            f.distal_stopped = true;
                            f.distal_at_limit = true;
                        } else if f.distal_count >= d.stall_steps {
                            f.distal_stopped = true;
                            f.on_object = true;
                            f.proximal_hold.get_or_insert(state.joint_position[jp]);
                        }
                    }

                    // a link that closed to its limit is held just inside it: a motor pressing
                    // a light link into its limit fights the limit row and can shake loose
                    let proximal = match f.proximal_hold {
                        Some(target) => {
                            MotorCommand::PositionLimited { target: target.min(d.proximal_max - LIMIT_MARGIN), max_speed: w, max_effort: d.hold_torque }
                        }
                        None => MotorCommand::VelocityLimited { speed: w, max_effort: d.breakaway_torque },
                    };
                    state.set_joint_motor(model, layout.proximal[k], proximal);
                    let distal = if f.distal_at_limit {
                        MotorCommand::PositionLimited { target: d.distal_max - LIMIT_MARGIN, max_speed: w * d.distal_ratio, max_effort: self.distal_cap }
                    } else {
                        MotorCommand::VelocityLimited { speed: w * d.distal_ratio, max_effort: self.distal_cap }
                    };
                    state.set_joint_motor(model, layout.distal[k], distal);
                    done &= f.proximal_hold.is_some() && f.distal_stopped;
                    on_object |= f.on_object;
                }
                match (done, on_object) {
                    (false, _) => Grip::Closing,
                    (true, true) => Grip::Stalled,
                    (true, false) => Grip::ClosedOnNothing,
                }
            }
        }
    }
}
