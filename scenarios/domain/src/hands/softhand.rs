//! `softhand2`: the Pisa/IIT SoftHand-2, anthropomorphic, 19 elastic joints, two synergies.
//!
//! Structure: a kinematic palm; four fingers (index, middle, ring, little), each a knuckle
//! that turns about the palm normal (ab/adduction) and three phalanges that flex (MCP, PIP,
//! DIP); a thumb of three links (opposition about the palm's long axis through the CMC, then
//! MCP and IP flexion). 19 revolute joints, 19 dynamic links: phalanges are boxes of square
//! section (2 r) from joint to joint, knuckles small spheres. (Capsules would look rounder,
//! but capsule-against-cylinder contacts go through the parry3d fallback and jitter when a
//! hand squeezes a cylinder: links at up to 1.3 m/s and the cylinder spinning at 6 rad/s at
//! rest in our tests; boxes against the same cylinder rest still.) Every joint is an engine spring (`SpringDef`: stiffness, damping, effort cap)
//! whose rest angle the controller sets from the two synergy values:
//!
//!   rest_i = clamp(s1 * close_i + s2 * preshape_i, limits_i)
//!
//! s1 in [0, 1] closes all fingers and the thumb together; s2 in [-1, 1] turns them
//! relative to each other (the pre-shape: s2 > 0 has the thumb and index lead and the others
//! trail and spread). A finger that touches something stops there with its springs deflected
//! (rest beyond the actual angle, effort up to the cap) while the others close further: the
//! adaptive synergy of the real hand. Closing moves s1 from 0 to 1 in `closing_time`.
//!
//! Grasp force: the springs' caps are the hand's at `grasp_force`; a close with a smaller
//! force scales every cap down by force / grasp_force, by keeping each rest angle within
//! cap / stiffness of the joint's actual angle (the engine's caps are fixed in the model).
//!
//! TCP: the centroid of the five fingertips when the hand closes on nothing (s1 = 1, s2 = 0),
//! from the forward kinematics: about 34 mm in front of the palm face, 15 mm towards the
//! fingers from the palm's centre with the shipped figures (`SoftHandParams::tcp_in_palm`).
//! An object small enough to fit between the fingertips, centred there, is pinched; larger
//! ones (a 40 mm cylinder) are grasped with the palm against them (a power grasp: the
//! fingers wrap it on one side, the thumb on the other), as `data/scenes/softhand_cylinder.toml`
//! does. The thumb sweeps across the front of the palm from its side as it opposes: an object
//! taller than the palm is wide, standing against the palm, is knocked by it.

use engine::{BodyKind, JointId, JointKind, ModelBuilder, Quat, ShapeDef, SpringDef, State, Vec3};
use serde::Deserialize;

use super::build::{add_body, add_materials, add_palm, forward, joint, Built, Placement, Screw};
use super::params::{non_negative, positive, stall_detection, within, ArmParams, BaselineParams, HandMaterialParams};
use super::{Fingers, Grip, HandBodies, HandError, HandJoint, HandLink};

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SoftHandParams {
    pub palm: SoftHandPalm,
    /// index, middle, ring, little
    pub finger: Vec<SoftHandFinger>,
    pub thumb: SoftHandThumb,
    pub drive: SoftHandDrive,
    pub material: HandMaterialParams,
    pub arm: ArmParams,
    pub baseline: BaselineParams,
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SoftHandPalm {
    /// [m]
    pub half_extents: [f32; 3],
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SoftHandFinger {
    pub name: String,
    /// MCP in the palm frame [m]
    pub base: [f32; 3],
    /// proximal, middle, distal (to the tip) [m]
    pub lengths: [f32; 3],
    /// [m]
    pub radius: f32,
    /// knuckle, proximal, middle, distal [kg]
    pub masses: [f32; 4],
    /// rest angles at s1 = 1: abduction, MCP, PIP, DIP [rad]
    pub close: [f32; 4],
    /// rest angles per unit s2 [rad]
    pub preshape: [f32; 4],
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SoftHandThumb {
    /// CMC in the palm frame [m]
    pub base: [f32; 3],
    /// the metacarpal's direction in the palm plane, from +x towards +y [rad]
    pub angle: f32,
    /// the opposition joint's axis through the CMC, in the palm frame with the hand open
    pub opposition_axis: [f32; 3],
    /// the MCP and IP joints' axis, in the palm frame with the hand open (carried along by
    /// the opposition)
    pub flexion_axis: [f32; 3],
    /// metacarpal, proximal, distal (to the tip) [m]
    pub lengths: [f32; 3],
    /// [m]
    pub radius: f32,
    /// [kg]
    pub masses: [f32; 3],
    /// opposition, MCP, IP at s1 = 1 [rad]
    pub close: [f32; 3],
    pub preshape: [f32; 3],
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SoftHandDrive {
    /// s1 from 0 to 1 [s]
    pub closing_time: f32,
    /// default and largest grasp force [N]
    pub grasp_force: f32,
    /// finger abduction, MCP, PIP, DIP
    pub finger_stiffness: [f32; 4],
    pub finger_max_effort: [f32; 4],
    pub finger_damping: [f32; 4],
    /// thumb opposition, MCP, IP
    pub thumb_stiffness: [f32; 3],
    pub thumb_max_effort: [f32; 3],
    pub thumb_damping: [f32; 3],
    pub finger_limits: [[f32; 2]; 4],
    pub thumb_limits: [[f32; 2]; 3],
    /// [rad]
    pub rest_tolerance: f32,
    /// [rad/s]
    pub stall_speed: f32,
    pub stall_steps: u32,
}

/// One joint of the hand as laid out in the palm frame.
#[derive(Clone, Debug, PartialEq)]
struct JointSpec {
    name: String,
    /// index into the links, or None for the palm
    parent: Option<usize>,
    child: usize,
    screw: Screw,
    close: f32,
    preshape: f32,
    limits: [f32; 2],
    spring: SpringDef,
}

#[derive(Clone, Debug, PartialEq)]
struct LinkSpec {
    name: String,
    shape: ShapeDef,
    mass: f32,
    position: Vec3,
    rotation: Quat,
    fingertip: bool,
}

/// The hand laid out flat in the palm frame: links, joints, and each fingertip with the
/// joints of its chain.
struct Skeleton {
    links: Vec<LinkSpec>,
    joints: Vec<JointSpec>,
    tips: Vec<(Vec<usize>, Vec3)>,
}

const FINGER_JOINTS: [&str; 4] = ["abduction", "mcp", "pip", "dip"];
const THUMB_JOINTS: [&str; 3] = ["opposition", "mcp", "ip"];

impl SoftHandParams {
    pub(super) fn validate(&self) -> Result<(), String> {
        for v in self.palm.half_extents {
            positive("palm.half_extents", v)?;
        }
        if self.finger.len() != 4 {
            return Err(format!("finger: the hand has four fingers (index, middle, ring, little), got {}", self.finger.len()));
        }
        for (i, f) in self.finger.iter().enumerate() {
            let at = |e: String| format!("finger #{i} ({}): {e}", f.name);
            if f.name.is_empty() || self.finger[..i].iter().any(|g| g.name == f.name) || f.name == "thumb" {
                return Err(at("name: must be non-empty, unique and not 'thumb'".into()));
            }
            for v in f.lengths {
                positive("lengths", v).map_err(at)?;
            }
            positive("radius", f.radius).map_err(at)?;
            for v in f.masses {
                positive("masses", v).map_err(at)?;
            }
            for v in f.base.iter().chain(&f.close).chain(&f.preshape) {
                if !v.is_finite() {
                    return Err(at("base, close and preshape must be finite".into()));
                }
            }
        }
        let t = &self.thumb;
        for v in t.lengths {
            positive("thumb.lengths", v)?;
        }
        positive("thumb.radius", t.radius)?;
        for (field, axis) in [("thumb.opposition_axis", t.opposition_axis), ("thumb.flexion_axis", t.flexion_axis)] {
            let length = Vec3::from_array(axis).length();
            if !(length.is_finite() && length > 1e-6) {
                return Err(format!("{field}: must be a non-zero direction, got {axis:?}"));
            }
        }
        for v in t.masses {
            positive("thumb.masses", v)?;
        }
        let d = &self.drive;
        positive("drive.closing_time", d.closing_time)?;
        positive("drive.grasp_force", d.grasp_force)?;
        for v in d.finger_stiffness.iter().chain(&d.thumb_stiffness) {
            positive("drive.*_stiffness", *v)?;
        }
        for v in d.finger_max_effort.iter().chain(&d.thumb_max_effort) {
            positive("drive.*_max_effort", *v)?;
        }
        for v in d.finger_damping.iter().chain(&d.thumb_damping) {
            non_negative("drive.*_damping", *v)?;
        }
        for [lo, hi] in d.finger_limits.iter().chain(&d.thumb_limits) {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!("drive.*_limits: need lower <= upper, got [{lo}, {hi}]"));
            }
        }
        positive("drive.rest_tolerance", d.rest_tolerance)?;
        stall_detection(d.stall_speed, d.stall_steps)?;
        self.material.validate()
    }

    /// A grasp force the hand can close with, or why not.
    pub fn check_force(&self, force: f32) -> Result<f32, String> {
        if force.is_finite() && force > 0.0 && force <= self.drive.grasp_force {
            Ok(force)
        } else {
            Err(format!("force: must be in (0, {}] N (the softhand2 grasp force), got {force}", self.drive.grasp_force))
        }
    }

    /// The 19 joints and their links, flat and open in the palm frame.
    fn skeleton(&self) -> Skeleton {
        let d = &self.drive;
        let mut links: Vec<LinkSpec> = Vec::new();
        let mut joints: Vec<JointSpec> = Vec::new();
        let mut tips = Vec::new();
        // a phalanx: a box of square section 2 r from joint to joint (or to the tip)
        let phalanx = |from: Vec3, dir: Vec3, len: f32, radius: f32| {
            (ShapeDef::Box { half_extents: Vec3::new(radius, radius, 0.5 * len) }, from + 0.5 * len * dir, Quat::from_rotation_arc(Vec3::Z, dir))
        };
        let spring = |k: f32, c: f32, cap: f32| SpringDef { stiffness: k, damping: c, max_effort: cap };

        // fingers: knuckle (abduction about -z), then three phalanges flexing about -x
        for f in &self.finger {
            let mcp = Vec3::from_array(f.base);
            let first = joints.len();
            links.push(LinkSpec {
                name: format!("{}_knuckle", f.name),
                shape: ShapeDef::Sphere { radius: 0.8 * f.radius },
                mass: f.masses[0],
                position: mcp,
                rotation: Quat::IDENTITY,
                fingertip: false,
            });
            joints.push(JointSpec {
                name: format!("{}_{}", f.name, FINGER_JOINTS[0]),
                parent: None,
                child: links.len() - 1,
                screw: Screw { point: mcp, axis: Vec3::NEG_Z },
                close: f.close[0],
                preshape: f.preshape[0],
                limits: d.finger_limits[0],
                spring: spring(d.finger_stiffness[0], d.finger_damping[0], d.finger_max_effort[0]),
            });
            let mut at = mcp;
            for k in 0..3 {
                let len = f.lengths[k];
                let (shape, position, rotation) = phalanx(at, Vec3::Y, len, f.radius);
                let phalanx = ["proximal", "middle", "distal"][k];
                links.push(LinkSpec { name: format!("{}_{phalanx}", f.name), shape, mass: f.masses[k + 1], position, rotation, fingertip: k == 2 });
                joints.push(JointSpec {
                    name: format!("{}_{}", f.name, FINGER_JOINTS[k + 1]),
                    parent: Some(links.len() - 2),
                    child: links.len() - 1,
                    screw: Screw { point: at, axis: Vec3::NEG_X },
                    close: f.close[k + 1],
                    preshape: f.preshape[k + 1],
                    limits: d.finger_limits[k + 1],
                    spring: spring(d.finger_stiffness[k + 1], d.finger_damping[k + 1], d.finger_max_effort[k + 1]),
                });
                at += len * Vec3::Y;
            }
            tips.push(((first..joints.len()).collect(), at));
        }

        // thumb: opposition through the CMC swings the metacarpal in front of the palm; MCP
        // and IP flex about their own axis, carried along
        let t = &self.thumb;
        let dir = Vec3::new(t.angle.cos(), t.angle.sin(), 0.0);
        let opposition = Vec3::from_array(t.opposition_axis).normalize();
        let flex = Vec3::from_array(t.flexion_axis).normalize();
        let first = joints.len();
        let mut at = Vec3::from_array(t.base);
        for k in 0..3 {
            let len = t.lengths[k];
            let (shape, position, rotation) = phalanx(at, dir, len, t.radius);
            let bone = ["metacarpal", "proximal", "distal"][k];
            links.push(LinkSpec { name: format!("thumb_{bone}"), shape, mass: t.masses[k], position, rotation, fingertip: k == 2 });
            joints.push(JointSpec {
                name: format!("thumb_{}", THUMB_JOINTS[k]),
                parent: if k == 0 { None } else { Some(links.len() - 2) },
                child: links.len() - 1,
                screw: Screw { point: at, axis: if k == 0 { opposition } else { flex } },
                close: t.close[k],
                preshape: t.preshape[k],
                limits: d.thumb_limits[k],
                spring: spring(d.thumb_stiffness[k], d.thumb_damping[k], d.thumb_max_effort[k]),
            });
            at += len * dir;
        }
        tips.push(((first..joints.len()).collect(), at));
        Skeleton { links, joints, tips }
    }

    /// The TCP in the palm frame: the centroid of the fingertips closed on nothing.
    pub fn tcp_in_palm(&self) -> Vec3 {
        let s = self.skeleton();
        let q: Vec<f32> = s.joints.iter().map(|j| j.close.clamp(j.limits[0], j.limits[1])).collect();
        let tips: Vec<Vec3> = s
            .tips
            .iter()
            .map(|(chain, tip)| {
                let screws: Vec<Screw> = chain.iter().map(|&i| s.joints[i].screw).collect();
                let angles: Vec<f32> = chain.iter().map(|&i| q[i]).collect();
                forward(&screws, &angles, *tip)
            })
            .collect();
        tips.iter().sum::<Vec3>() / tips.len() as f32
    }
}

/// Joint ids and synergy tables of one built hand.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct SoftHandLayout {
    pub joints: Vec<JointId>,
    pub close: Vec<f32>,
    pub preshape: Vec<f32>,
    pub limits: Vec<[f32; 2]>,
    pub stiffness: Vec<f32>,
    pub max_effort: Vec<f32>,
}

pub(super) fn build(p: &SoftHandParams, builder: &mut ModelBuilder, at: &Placement, name: &str, group: u32) -> HandBodies {
    let skeleton = p.skeleton();
    let (link_material, palm_material) = add_materials(builder, &p.material, name, "softhand2", "finger");

    // palm frame -> TCP frame
    let shift = -p.tcp_in_palm();
    let half = Vec3::from_array(p.palm.half_extents);
    let palm = add_palm(builder, at, name, half, shift, palm_material, group);
    let mut built: Vec<Built> = Vec::new();
    let mut links = Vec::new();
    for l in &skeleton.links {
        let b = add_body(
            builder,
            at,
            format!("{name}/{}", l.name),
            BodyKind::Dynamic,
            l.shape.clone(),
            l.mass,
            link_material,
            group,
            shift + l.position,
            l.rotation,
        );
        links.push(HandLink { name: l.name.clone(), body: b.id, fingertip: l.fingertip });
        built.push(b);
    }
    let mut joints = Vec::new();
    let mut layout =
        SoftHandLayout { joints: Vec::new(), close: Vec::new(), preshape: Vec::new(), limits: Vec::new(), stiffness: Vec::new(), max_effort: Vec::new() };
    for j in &skeleton.joints {
        let parent = j.parent.map_or(&palm, |i| &built[i]);
        let def = joint(format!("{name}/{}", j.name), JointKind::Revolute, parent, &built[j.child], at.point(shift + j.screw.point), at.vector(j.screw.axis))
            .with_limits(j.limits[0], j.limits[1])
            .with_spring(j.spring);
        let id = builder.add_joint(def);
        joints.push(HandJoint { name: j.name.clone(), id });
        layout.joints.push(id);
        layout.close.push(j.close);
        layout.preshape.push(j.preshape);
        layout.limits.push(j.limits);
        layout.stiffness.push(j.spring.stiffness);
        layout.max_effort.push(j.spring.max_effort);
    }
    HandBodies::assemble(
        name,
        super::HandParams::SoftHand2(p.clone()),
        at,
        &palm,
        links,
        joints,
        vec![link_material, palm_material],
        Fingers::SoftHand(SoftHandFingers::new(p), p.clone(), layout),
    )
}

/// The hand's per-trial controller state: the two synergy values and where they are going.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct SoftHandFingers {
    /// current synergy values (close, preshape)
    s: [f32; 2],
    target: [f32; 2],
    closing: bool,
    /// grasp force over the hand's largest
    force_scale: f32,
    /// steps every joint has been still
    still: u32,
}

impl SoftHandFingers {
    pub fn new(_p: &SoftHandParams) -> Self {
        SoftHandFingers { s: [0.0; 2], target: [0.0; 2], closing: false, force_scale: 1.0, still: 0 }
    }

    pub fn preshape(&mut self, _p: &SoftHandParams, close: f32, preshape: f32) -> Result<(), HandError> {
        let close = within("open", close, 0.0, 1.0, "(the softhand2 closing synergy)").map(|_| close).map_err(HandError)?;
        let preshape = within("open", preshape, -1.0, 1.0, "(the softhand2 pre-shaping synergy)").map(|_| preshape).map_err(HandError)?;
        self.target = [close, preshape];
        self.closing = false;
        self.force_scale = 1.0;
        self.still = 0;
        Ok(())
    }

    pub fn close(&mut self, p: &SoftHandParams, force: Option<f32>) -> Result<(), HandError> {
        let force = p.check_force(force.unwrap_or(p.drive.grasp_force)).map_err(HandError)?;
        self.force_scale = force / p.drive.grasp_force;
        self.target = [1.0, self.target[1]];
        self.closing = true;
        self.still = 0;
        Ok(())
    }

    pub fn before_step(&mut self, p: &SoftHandParams, layout: &SoftHandLayout, model: &engine::Model, state: &mut State) -> Grip {
        let d = &p.drive;

        // the synergies move towards their targets at full stroke per closing time
        let rate = model.settings().dt / d.closing_time;
        for k in 0..2 {
            let delta = self.target[k] - self.s[k];
            self.s[k] += delta.clamp(-rate, rate);
        }
        let arrived = self.s == self.target;

        // each spring's rest angle; under a reduced force, no further ahead of the joint
        // than the reduced cap over the stiffness
        let (mut at_rest, mut still) = (true, true);
        for (i, &j) in layout.joints.iter().enumerate() {
            let [lo, hi] = layout.limits[i];
            let rest = (self.s[0] * layout.close[i] + self.s[1] * layout.preshape[i]).clamp(lo, hi);
            let q = state.joint_position[j as usize];
            let lead = self.force_scale * layout.max_effort[i] / layout.stiffness[i];
            let command = if self.force_scale < 1.0 { rest.clamp(q - lead, q + lead) } else { rest };
            state.set_joint_spring_rest(model, j, command);
            at_rest &= (rest - q).abs() < d.rest_tolerance;
            still &= state.joint_velocity[j as usize].abs() < d.stall_speed;
        }
        self.still = if still { self.still + 1 } else { 0 };
        let settled = arrived && self.still >= d.stall_steps;
        match (self.closing, arrived && at_rest, settled) {
            (true, true, _) => Grip::ClosedOnNothing,
            (true, false, true) => Grip::Stalled,
            (true, false, false) => Grip::Closing,
            (false, true, _) | (false, false, true) => Grip::Open,
            (false, false, false) => Grip::Opening,
        }
    }
}
