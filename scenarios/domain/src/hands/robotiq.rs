//! `robotiq_2f85`: the Robotiq 2F-85 parallel-jaw gripper.
//!
//! A kinematic palm and two pads, each on a prismatic joint that slides it straight across
//! the TCP frame's x. In the TCP frame (palm facing -z) the pads' centres sit on the x axis
//! at +-(aperture/2 + pad half thickness), so the TCP is the point midway between the pad
//! centres whatever the aperture; the palm's front face is `palm_depth` behind it (+z).
//!
//! Drive: each slide has a velocity motor at half the closing speed whose force is capped at
//! the grip force F (`MotorCommand::VelocityLimited`, the force register), and a rigid
//! coupling keeps the two slides equal (mirror-symmetric jaws, like the real linkage). On an
//! object between the pads both motors stall at their cap and the coupling carries nothing,
//! so each pad presses with F: the set grip force is the force on the object from each jaw
//! (the published 20-235 N is the force measured between the fingers). Closing on nothing
//! ends at the slides' limits (aperture 0).
//!
//! Not modelled: the four-bar linkage's arc (the real pads rise as they close; HANDS.md) and
//! the fingertip wrap; the pads stay parallel.

use engine::{BodyKind, CouplingDef, JointId, JointKind, ModelBuilder, MotorCommand, Quat, ShapeDef, State, Vec3};
use serde::Deserialize;

use super::build::{add_body, add_materials, add_palm, joint, Placement};
use super::params::{positive, stall_detection, within, ArmParams, BaselineParams, HandMaterialParams};
use super::{Fingers, Grip, HandBodies, HandError, HandJoint, HandLink};

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotiqParams {
    pub geometry: RobotiqGeometry,
    pub drive: RobotiqDrive,
    pub material: HandMaterialParams,
    pub arm: ArmParams,
    pub baseline: BaselineParams,
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotiqGeometry {
    /// full opening between the pad faces [m]
    pub stroke: f32,
    /// pad half size across the finger [m]
    pub pad_half_width: f32,
    /// pad half size along the closing axis [m]
    pub pad_half_thickness: f32,
    /// pad half size along the finger [m]
    pub pad_half_length: f32,
    /// [kg]
    pub pad_mass: f32,
    /// TCP to the palm's front face, along the approach axis [m]
    pub palm_depth: f32,
    /// palm box half extents: closing axis, width, depth [m]
    pub palm_half_extents: [f32; 3],
}

#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotiqDrive {
    /// settable grip force range [N]
    pub grip_force_min: f32,
    pub grip_force_max: f32,
    /// default grip force [N]
    pub grip_force: f32,
    /// settable closing speed range, of the opening [m/s]
    pub speed_min: f32,
    pub speed_max: f32,
    /// default closing speed [m/s]
    pub speed: f32,
    /// stalled: effort at least this fraction of the cap ...
    pub stall_fraction: f32,
    /// ... and slower than this [m/s] ...
    pub stall_speed: f32,
    /// ... for this many steps
    pub stall_steps: u32,
}

impl RobotiqParams {
    pub(super) fn validate(&self) -> Result<(), String> {
        let g = &self.geometry;
        for (name, v) in [
            ("geometry.stroke", g.stroke),
            ("geometry.pad_half_width", g.pad_half_width),
            ("geometry.pad_half_thickness", g.pad_half_thickness),
            ("geometry.pad_half_length", g.pad_half_length),
            ("geometry.pad_mass", g.pad_mass),
            ("geometry.palm_depth", g.palm_depth),
        ] {
            positive(name, v)?;
        }
        for v in g.palm_half_extents {
            positive("geometry.palm_half_extents", v)?;
        }
        if g.palm_depth <= g.pad_half_length {
            return Err(format!("geometry.palm_depth: must be more than pad_half_length ({}), got {}", g.pad_half_length, g.palm_depth));
        }
        let d = &self.drive;
        positive("drive.grip_force_min", d.grip_force_min)?;
        positive("drive.speed_min", d.speed_min)?;
        within("drive.grip_force_max", d.grip_force_max, d.grip_force_min, f32::MAX, "N")?;
        within("drive.speed_max", d.speed_max, d.speed_min, f32::MAX, "m/s")?;
        self.check_force(d.grip_force).map_err(|e| format!("drive.grip_force: {e}"))?;
        self.check_speed(d.speed).map_err(|e| format!("drive.speed: {e}"))?;
        within("drive.stall_fraction", d.stall_fraction, 0.0, 1.0, "")?;
        stall_detection(d.stall_speed, d.stall_steps)?;
        self.material.validate()
    }

    /// A grip force the gripper can be set to, or why not.
    pub fn check_force(&self, force: f32) -> Result<f32, String> {
        let d = &self.drive;
        within("force", force, d.grip_force_min, d.grip_force_max, "N (the robotiq_2f85 grip force range)").map(|_| force)
    }

    /// A closing speed the gripper can be set to, or why not.
    pub fn check_speed(&self, speed: f32) -> Result<f32, String> {
        let d = &self.drive;
        within("speed", speed, d.speed_min, d.speed_max, "m/s (the robotiq_2f85 closing speed range)").map(|_| speed)
    }

    /// An aperture the gripper can open to, or why not.
    pub fn check_aperture(&self, aperture: f32) -> Result<f32, String> {
        within("open", aperture, 0.0, self.geometry.stroke, "m (the robotiq_2f85 stroke)").map(|_| aperture)
    }

    /// Slide position of each pad at an aperture [m].
    pub fn slide_at(&self, aperture: f32) -> f32 {
        0.5 * (self.geometry.stroke - aperture)
    }

    /// Time to close from `aperture` to 0 on nothing at `speed` [s], ignoring the motors'
    /// few-millisecond start.
    pub fn closing_time(&self, aperture: f32, speed: f32) -> f32 {
        aperture / speed
    }
}

/// Body and joint ids of one built gripper, for its controller.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct RobotiqLayout {
    /// left (-x) and right (+x) slides
    pub slides: [JointId; 2],
}

pub(super) fn build(p: &RobotiqParams, builder: &mut ModelBuilder, at: &Placement, name: &str, group: u32) -> HandBodies {
    let g = &p.geometry;
    let (pad_material, palm_material) = add_materials(builder, &p.material, name, "robotiq_2f85", "pad");

    // palm: a box whose front face is palm_depth behind the TCP
    let half = Vec3::from_array(g.palm_half_extents);
    let palm = add_palm(builder, at, name, half, Vec3::new(0.0, 0.0, g.palm_depth), palm_material, group);

    // pads, fully open, each sliding towards the TCP
    let pad_shape = ShapeDef::Box { half_extents: Vec3::new(g.pad_half_thickness, g.pad_half_width, g.pad_half_length) };
    let mut links = Vec::new();
    let mut joints = Vec::new();
    let mut slides = [0; 2];
    for (k, (side, sign)) in [("left", -1.0f32), ("right", 1.0f32)].into_iter().enumerate() {
        let centre = Vec3::new(sign * (0.5 * g.stroke + g.pad_half_thickness), 0.0, 0.0);
        let pad =
            add_body(builder, at, format!("{name}/pad_{side}"), BodyKind::Dynamic, pad_shape.clone(), g.pad_mass, pad_material, group, centre, Quat::IDENTITY);
        let inward = at.vector(Vec3::new(-sign, 0.0, 0.0));
        let def = joint(format!("{name}/slide_{side}"), JointKind::Prismatic, &palm, &pad, pad.position, inward)
            .with_limits(0.0, 0.5 * g.stroke)
            .with_motor(p.drive.grip_force_max);
        slides[k] = builder.add_joint(def);
        links.push(HandLink { name: format!("pad_{side}"), body: pad.id, fingertip: true });
        joints.push(HandJoint { name: format!("slide_{side}"), id: slides[k] });
    }
    builder.add_coupling(CouplingDef {
        name: format!("{name}/mirror"),
        driver: slides[0],
        follower: slides[1],
        ratio: 1.0,
        offset: 0.0,
        max_effort: f32::INFINITY,
    });

    HandBodies::assemble(
        name,
        super::HandParams::Robotiq2f85(p.clone()),
        at,
        &palm,
        links,
        joints,
        vec![pad_material, palm_material],
        Fingers::Robotiq(RobotiqFingers::new(p), p.clone(), RobotiqLayout { slides }),
    )
}

/// What the fingers are doing.
#[derive(Copy, Clone, Debug, PartialEq)]
enum Mode {
    /// to an aperture [m]
    Open {
        aperture: f32,
    },
    Closing,
}

/// The gripper's per-trial controller state.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct RobotiqFingers {
    mode: Mode,
    force: f32,
    speed: f32,
    /// steps each slide has looked stalled
    stalled: [u32; 2],
}

impl RobotiqFingers {
    pub fn new(p: &RobotiqParams) -> Self {
        RobotiqFingers { mode: Mode::Open { aperture: p.geometry.stroke }, force: p.drive.grip_force, speed: p.drive.speed, stalled: [0; 2] }
    }

    pub fn open(&mut self, p: &RobotiqParams, aperture: f32, speed: Option<f32>) -> Result<(), HandError> {
        let aperture = p.check_aperture(aperture).map_err(HandError)?;
        if let Some(s) = speed {
            self.speed = p.check_speed(s).map_err(HandError)?;
        }
        self.mode = Mode::Open { aperture };
        self.stalled = [0; 2];
        Ok(())
    }

    pub fn close(&mut self, p: &RobotiqParams, force: Option<f32>, speed: Option<f32>) -> Result<(), HandError> {
        self.force = p.check_force(force.unwrap_or(p.drive.grip_force)).map_err(HandError)?;
        self.speed = p.check_speed(speed.unwrap_or(p.drive.speed)).map_err(HandError)?;
        self.mode = Mode::Closing;
        self.stalled = [0; 2];
        Ok(())
    }

    /// Sets the slide motors for the coming step and says where the fingers stand.
    pub fn before_step(&mut self, p: &RobotiqParams, layout: &RobotiqLayout, model: &engine::Model, state: &mut State) -> Grip {
        let d = &p.drive;
        let (v, f) = (0.5 * self.speed, self.force);
        let q = layout.slides.map(|j| state.joint_position[j as usize]);
        match self.mode {
            Mode::Open { aperture } => {
                let target = p.slide_at(aperture);
                for j in layout.slides {
                    state.set_joint_motor(model, j, MotorCommand::PositionLimited { target, max_speed: v, max_effort: f });
                }
                // open once both pads are within 0.5 mm of the target and at rest
                let rates = layout.slides.map(|j| state.joint_velocity[j as usize]);
                let there = q.iter().zip(rates).all(|(q, r)| (q - target).abs() < 5e-4 && r.abs() < 0.01);
                if there {
                    Grip::Open
                } else {
                    Grip::Opening
                }
            }
            Mode::Closing => {
                for j in layout.slides {
                    state.set_joint_motor(model, j, MotorCommand::VelocityLimited { speed: v, max_effort: f });
                }
                for (k, j) in layout.slides.into_iter().enumerate() {
                    let (effort, rate) = (state.joint_motor_effort[j as usize], state.joint_velocity[j as usize]);
                    let stalled = effort >= d.stall_fraction * f && rate.abs() < d.stall_speed;
                    self.stalled[k] = if stalled { self.stalled[k] + 1 } else { 0 };
                }
                let limit = 0.5 * p.geometry.stroke - 5e-4;
                if q.iter().all(|&q| q >= limit) {
                    Grip::ClosedOnNothing
                } else if self.stalled.iter().all(|&n| n >= d.stall_steps) {
                    Grip::Stalled
                } else {
                    Grip::Closing
                }
            }
        }
    }
}
