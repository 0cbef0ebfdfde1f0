//! The three hands of SPEC section 5, built from engine joints: `robotiq_2f85`,
//! `barrett_bh8` and `softhand2`.
//!
//! A hand is data plus a builder plus a controller, in the model/state split of the rest of
//! the code:
//!
//! - `HandParams`: a model's parameters, read from `data/hands/<model>.toml` (embedded in the
//!   binary, so `mog` works from any directory) or from a user's file of the same form. Every
//!   value in those files cites its source or says it is an assumption.
//! - `HandParams::add_to(builder, tcp_position, tcp_rotation, group)`: adds the hand to a
//!   model being built: a kinematic palm and light dynamic links joined by engine joints with
//!   motors, limits, springs and couplings, all in one non-zero collision group (the links
//!   touch neither each other nor the palm). It returns `HandBodies`, the immutable record of
//!   which bodies and joints are the hand's, shared by every trial.
//! - `HandController`: the small per-trial state that turns commands (open to an aperture or
//!   a pre-shape, close with a grip force, move the TCP, release) into motor commands and the
//!   palm's motion before each step, and reports a `HandStatus`.
//!
//! Poses: a hand is placed and moved by its tool centre point (TCP), with the palm facing the
//! TCP frame's -z. Each model documents where its TCP is; in every case moving the TCP to an
//! object's centre and closing grasps that object. Every hand starts fully open.
//!
//! Names: the bodies are `<name>/<link>` and the joints `<name>/<joint>`, with `name` given
//! to `add_named` (`add_to` uses `hand`); `HandLink::name` and `HandJoint::name` hold the
//! bare link and joint names.
//!
//! Sensing for strategies: joint positions, velocities and efforts (`HandBodies::joint_reading`,
//! from the engine state), and tactile normal forces per link and for the palm
//! (`HandBodies::link_force`, `HandBodies::palm_force`, from `State::body_normal_force`).

mod barrett;
mod build;
mod controller;
mod params;
mod robotiq;
mod script;
mod softhand;

pub use barrett::{BarrettDrive, BarrettGeometry, BarrettParams, SteppingRoutine};
pub use controller::{Grip, HandController, HandStatus, Opening};
pub use params::{ArmParams, BaselineParams, BaselineStrategy, HandMaterialParams};
pub use robotiq::{RobotiqDrive, RobotiqGeometry, RobotiqParams};
pub use script::{HandCommand, HandScript, TimedCommand};
pub use softhand::{SoftHandDrive, SoftHandFinger, SoftHandPalm, SoftHandParams, SoftHandThumb};

use std::path::Path;

use engine::motion::MotionLimits;
use engine::{BodyId, JointId, MaterialId, Model, ModelBuilder, Quat, State, Vec3};

use build::{Built, Placement};

/// The hand models there are, by the names users type.
pub const HAND_NAMES: [&str; 3] = ["robotiq_2f85", "barrett_bh8", "softhand2"];

/// The shipped parameter files, embedded.
const BUILTIN: [(&str, &str); 3] = [
    ("robotiq_2f85", include_str!("../../../../data/hands/robotiq_2f85.toml")),
    ("barrett_bh8", include_str!("../../../../data/hands/barrett_bh8.toml")),
    ("softhand2", include_str!("../../../../data/hands/softhand2.toml")),
];

/// `'robotiq_2f85', 'barrett_bh8', 'softhand2'`
pub(crate) fn valid_names() -> String {
    HAND_NAMES.iter().map(|n| format!("'{n}'")).collect::<Vec<_>>().join(", ")
}

/// A hand that cannot be read, built or commanded: one line saying where and what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HandError(pub String);

impl std::fmt::Display for HandError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for HandError {}

/// One model's parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum HandParams {
    Robotiq2f85(RobotiqParams),
    BarrettBh8(BarrettParams),
    SoftHand2(SoftHandParams),
}

impl HandParams {
    /// The shipped parameters of a model (`data/hands/<name>.toml`); an unknown name gets an
    /// error listing the valid ones.
    pub fn builtin(name: &str) -> Result<HandParams, HandError> {
        match BUILTIN.iter().find(|(n, _)| *n == name) {
            Some((n, text)) => HandParams::from_toml_str(text, &format!("data/hands/{n}.toml")),
            None => Err(unknown_model(name)),
        }
    }

    /// Parameters from the text of a file like `data/hands/<name>.toml`; `source` names it in
    /// errors. Checks every value.
    pub fn from_toml_str(text: &str, source: &str) -> Result<HandParams, HandError> {
        let (model, table) = params::split_model(text, source)?;
        let p = match model.as_str() {
            "robotiq_2f85" => HandParams::Robotiq2f85(params::parse(table, source)?),
            "barrett_bh8" => HandParams::BarrettBh8(params::parse(table, source)?),
            "softhand2" => HandParams::SoftHand2(params::parse(table, source)?),
            other => return Err(HandError(format!("{source}: model: {}", unknown_model(other)))),
        };
        p.validate().map_err(|e| HandError(format!("{source}: {e}")))?;
        Ok(p)
    }

    /// Parameters from a file on disk.
    pub fn from_file(path: &Path) -> Result<HandParams, HandError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| HandError(format!("{source}: cannot read the hand file: {e}")))?;
        HandParams::from_toml_str(&text, &source)
    }

    /// The model's name (`robotiq_2f85`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            HandParams::Robotiq2f85(_) => "robotiq_2f85",
            HandParams::BarrettBh8(_) => "barrett_bh8",
            HandParams::SoftHand2(_) => "softhand2",
        }
    }

    /// Checks every value; the error names the key.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            HandParams::Robotiq2f85(p) => p.validate(),
            HandParams::BarrettBh8(p) => p.validate(),
            HandParams::SoftHand2(p) => p.validate(),
        }?;
        self.arm().validate()?;
        self.baseline().validate()
    }

    /// The `[arm]` the hand is mounted on.
    fn arm(&self) -> &params::ArmParams {
        match self {
            HandParams::Robotiq2f85(p) => &p.arm,
            HandParams::BarrettBh8(p) => &p.arm,
            HandParams::SoftHand2(p) => &p.arm,
        }
    }

    /// The `[baseline]`: what the benchmark's baseline does with this hand.
    pub fn baseline(&self) -> &params::BaselineParams {
        match self {
            HandParams::Robotiq2f85(p) => &p.baseline,
            HandParams::BarrettBh8(p) => &p.baseline,
            HandParams::SoftHand2(p) => &p.baseline,
        }
    }

    /// Default limits of TCP moves (the arm's).
    pub fn arm_limits(&self) -> MotionLimits {
        self.arm().limits()
    }

    /// The arm's guarded-move stop force [N] (`[arm] guard_force`).
    pub fn guard_force(&self) -> f32 {
        self.arm().guard_force
    }

    /// The most the arm presses on what the hand lands on in a force-limited descent [N]
    /// (`[arm] push_force`).
    pub fn push_force(&self) -> f32 {
        self.arm().push_force
    }

    /// Adds the hand, fully open, with its TCP at the given pose; bodies are named
    /// `hand/<link>`. `group` must be non-zero and used by nothing else in the model.
    pub fn add_to(&self, builder: &mut ModelBuilder, tcp_position: Vec3, tcp_rotation: Quat, group: u32) -> HandBodies {
        self.add_named(builder, "hand", tcp_position, tcp_rotation, group)
    }

    /// `add_to` with the bodies named `<name>/<link>` and the joints `<name>/<joint>`.
    pub fn add_named(&self, builder: &mut ModelBuilder, name: &str, tcp_position: Vec3, tcp_rotation: Quat, group: u32) -> HandBodies {
        assert!(group != 0, "a hand needs a non-zero collision group, or its links collide with each other");
        let at = Placement { position: tcp_position, rotation: tcp_rotation.normalize() };
        match self {
            HandParams::Robotiq2f85(p) => robotiq::build(p, builder, &at, name, group),
            HandParams::BarrettBh8(p) => barrett::build(p, builder, &at, name, group),
            HandParams::SoftHand2(p) => softhand::build(p, builder, &at, name, group),
        }
    }
}

fn unknown_model(name: &str) -> HandError {
    HandError(format!("unknown hand model '{name}'; valid models: {}", valid_names()))
}

/// A dynamic link of a hand.
#[derive(Clone, Debug, PartialEq)]
pub struct HandLink {
    /// the link's name without the hand's prefix (`pad_left`, `f1_distal`, ...)
    pub name: String,
    pub body: BodyId,
    /// whether it is a fingertip (Robotiq pads, Barrett distal links, SoftHand distal phalanges)
    pub fingertip: bool,
}

/// A joint of a hand.
#[derive(Clone, Debug, PartialEq)]
pub struct HandJoint {
    /// without the hand's prefix (`slide_left`, `f1_proximal`, ...)
    pub name: String,
    pub id: JointId,
}

/// A joint's state after the last step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JointReading {
    /// [rad or m]
    pub position: f32,
    /// [rad/s or m/s]
    pub velocity: f32,
    /// motor plus spring effort [N m or N]
    pub effort: f32,
}

/// A model's fingers as built: the state a trial's fingers start from, with the parameters
/// and the body and joint ids that drive them (`HandController` clones it, so one match on
/// the model reaches all three).
#[derive(Clone, Debug, PartialEq)]
enum Fingers {
    Robotiq(robotiq::RobotiqFingers, RobotiqParams, robotiq::RobotiqLayout),
    Barrett(barrett::BarrettFingers, BarrettParams, barrett::BarrettLayout),
    SoftHand(softhand::SoftHandFingers, SoftHandParams, softhand::SoftHandLayout),
}

/// One hand in a built model: which bodies and joints are its, and where its TCP is. Made by
/// `HandParams::add_to`; immutable and shared by every trial (`HandController::new` takes it
/// in an `Arc`).
#[derive(Clone, Debug, PartialEq)]
pub struct HandBodies {
    /// the prefix of its body and joint names
    pub name: String,
    pub params: HandParams,
    /// the kinematic palm (the hand's base)
    pub palm: BodyId,
    /// the dynamic links, in build order
    pub links: Vec<HandLink>,
    pub joints: Vec<HandJoint>,
    /// materials the hand added: pads or finger links, then the palm
    pub materials: Vec<MaterialId>,
    /// the palm's shape frame in the TCP frame
    pub palm_in_tcp: (Vec3, Quat),
    /// the TCP pose the hand was built at
    pub initial_tcp: (Vec3, Quat),
    fingers: Fingers,
}

impl HandBodies {
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        name: &str,
        params: HandParams,
        at: &Placement,
        palm: &Built,
        links: Vec<HandLink>,
        joints: Vec<HandJoint>,
        materials: Vec<MaterialId>,
        fingers: Fingers,
    ) -> HandBodies {
        let inv = at.rotation.inverse();
        let palm_in_tcp = (inv * (palm.position - at.position), (inv * palm.rotation).normalize());
        HandBodies { name: name.to_string(), params, palm: palm.id, links, joints, materials, palm_in_tcp, initial_tcp: (at.position, at.rotation), fingers }
    }

    /// The TCP's world pose in a state.
    pub fn tcp_pose(&self, model: &Model, state: &State) -> (Vec3, Quat) {
        let palm_p = state.body_position(model, self.palm);
        let palm_q = state.body_rotation[self.palm as usize];
        tcp_from_palm(self.palm_in_tcp, palm_p, palm_q)
    }

    /// A link by its bare name.
    pub fn link(&self, name: &str) -> Option<&HandLink> {
        self.links.iter().find(|l| l.name == name)
    }

    /// A joint by its bare name.
    pub fn joint(&self, name: &str) -> Option<JointId> {
        self.joints.iter().find(|j| j.name == name).map(|j| j.id)
    }

    /// Position, velocity and effort of joint `id` after the last step.
    pub fn joint_reading(state: &State, id: JointId) -> JointReading {
        let i = id as usize;
        JointReading {
            position: state.joint_position[i],
            velocity: state.joint_velocity[i],
            effort: state.joint_motor_effort[i] + state.joint_spring_effort[i],
        }
    }

    /// Every joint of the hand, in `joints` order.
    pub fn joint_readings(&self, state: &State) -> Vec<JointReading> {
        self.joints.iter().map(|j| Self::joint_reading(state, j.id)).collect()
    }

    /// Tactile reading of link `k` (index into `links`): its total contact normal force [N].
    pub fn link_force(&self, model: &Model, state: &State, k: usize) -> f32 {
        state.body_normal_force(model, self.links[k].body)
    }

    /// Tactile reading of the palm [N].
    pub fn palm_force(&self, model: &Model, state: &State) -> f32 {
        state.body_normal_force(model, self.palm)
    }

    /// Tactile readings of the fingertips, in `links` order [N].
    pub fn fingertip_forces(&self, model: &Model, state: &State) -> Vec<f32> {
        self.links.iter().filter(|l| l.fingertip).map(|l| state.body_normal_force(model, l.body)).collect()
    }

    /// Every tactile reading: each link's, in `links` order, then the palm's [N]; named by
    /// `tactile_names`.
    pub fn tactile(&self, model: &Model, state: &State) -> Vec<f32> {
        self.links.iter().map(|l| l.body).chain([self.palm]).map(|b| state.body_normal_force(model, b)).collect()
    }

    /// The names of `tactile`'s readings: the links' names, then `palm`.
    pub fn tactile_names(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|l| l.name.as_str()).chain(["palm"])
    }
}

/// The TCP pose of a palm at (`palm_p`, `palm_q`).
pub(crate) fn tcp_from_palm(palm_in_tcp: (Vec3, Quat), palm_p: Vec3, palm_q: Quat) -> (Vec3, Quat) {
    let q = (palm_q * palm_in_tcp.1.inverse()).normalize();
    (palm_p - q * palm_in_tcp.0, q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::{Settings, World};

    fn built(name: &str, tcp: Vec3, rotation: Quat) -> (Arc<Model>, HandBodies) {
        let mut b = ModelBuilder::new(Settings::default());
        let hand = HandParams::builtin(name).unwrap().add_to(&mut b, tcp, rotation, 3);
        (Arc::new(b.build().unwrap()), hand)
    }

    use std::sync::Arc;

    #[test]
    fn every_shipped_model_reads_and_names_itself() {
        for name in HAND_NAMES {
            let p = HandParams::builtin(name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(p.name(), name);
        }
        let e = HandParams::builtin("robotiq").unwrap_err().0;
        assert_eq!(e, "unknown hand model 'robotiq'; valid models: 'robotiq_2f85', 'barrett_bh8', 'softhand2'");
    }

    #[test]
    fn every_value_in_the_hand_files_cites_a_source_or_says_what_it_is() {
        // a `key = value` line carries a comment naming a source, or marking the value as
        // [assumption], [derived] or [unverified] (HANDS.md and SPEC are ../shared)
        let marks = ["[assumption]", "[derived]", "[unverified]", "HANDS.md", "SPEC", "Menagerie", "urdf", "manual", "wiki"];
        for (name, text) in BUILTIN {
            for (n, line) in text.lines().enumerate() {
                let line = line.trim();
                if line.is_empty() || line.starts_with('#') || line.starts_with('[') {
                    continue;
                }
                let key = line.split('=').next().unwrap().trim();
                if key == "model" || key == "name" {
                    continue;
                }
                let comment = line.split_once('#').map(|(_, c)| c).unwrap_or("");
                assert!(marks.iter().any(|m| comment.contains(m)), "data/hands/{name}.toml:{}: `{key}` cites no source and is not marked: {line}", n + 1);
            }
        }
    }

    #[test]
    fn a_bad_file_names_the_key() {
        let text = BUILTIN[0].1.replace("grip_force = 50.0", "grip_force = 500.0");
        let e = HandParams::from_toml_str(&text, "x.toml").unwrap_err().0;
        assert!(e.starts_with("x.toml: drive.grip_force: force: must be in [20, 235] N"), "{e}");
        let text = BUILTIN[0].1.replace("stroke = 0.085", "strok = 0.085");
        let e = HandParams::from_toml_str(&text, "x.toml").unwrap_err().0;
        assert!(e.contains("unknown field `strok`"), "{e}");
        let e = HandParams::from_toml_str("model = \"nope\"", "x.toml").unwrap_err().0;
        assert!(e.contains("x.toml: model: unknown hand model 'nope'"), "{e}");
        let text = BUILTIN[0].1.replace("push_force = 150.0", "push_force = 5.0");
        let e = HandParams::from_toml_str(&text, "x.toml").unwrap_err().0;
        assert_eq!(e, "x.toml: arm.push_force: must be at least arm.guard_force (10 N), got 5 N");
    }

    #[test]
    fn robotiq_tcp_is_midway_between_the_pad_centres() {
        let tcp = Vec3::new(0.1, -0.2, 0.3);
        let rotation = Quat::from_rotation_z(0.7) * Quat::from_rotation_x(0.3);
        let (model, hand) = built("robotiq_2f85", tcp, rotation);
        let state = State::new(&model);
        let pads: Vec<Vec3> = hand.links.iter().map(|l| state.body_position(&model, l.body)).collect();
        assert!(((pads[0] + pads[1]) * 0.5 - tcp).length() < 1e-6);
        // 85 mm between the pad faces, along the TCP frame's x
        let gap = (pads[1] - pads[0]).dot(rotation * Vec3::X) - 2.0 * 0.004;
        assert!((gap - 0.085).abs() < 1e-6, "{gap}");
        let (p, q) = hand.tcp_pose(&model, &state);
        assert!((p - tcp).length() < 1e-6 && q.angle_between(rotation) < 1e-5);
        // the palm is behind the TCP along +z of the TCP frame
        assert!((state.body_position(&model, hand.palm) - tcp).dot(rotation * Vec3::Z) > 0.05);
    }

    #[test]
    fn barrett_fingertips_meet_at_the_tcp() {
        let HandParams::BarrettBh8(p) = HandParams::builtin("barrett_bh8").unwrap() else { unreachable!() };
        let q = p.meeting_angle();
        let tip = p.tip_at(q);
        assert!(tip.y.abs() < 1e-6 && (tip.z + p.tcp_depth()).abs() < 1e-6, "{tip:?}");
        assert!((p.tcp_depth() - 0.0957).abs() < 1e-3, "depth {}", p.tcp_depth());
        // apertures map back to themselves
        for a in [0.0, 0.05, 0.1, 0.2, 0.3] {
            let q = p.angle_for_aperture(a).unwrap();
            assert!((p.aperture(q) - a).abs() < 1e-5, "{a} -> {q} -> {}", p.aperture(q));
        }
        assert!(p.angle_for_aperture(0.4).unwrap_err().starts_with("open: must be in [0, 0.314"));
        // the built fingertip of finger 3, turned to the meeting angle by forward kinematics,
        // lands on the TCP; eight joints, nine links (three knuckles, finger 3's on a fixed
        // mount that is not a hand joint)
        let (model, hand) = built("barrett_bh8", Vec3::ZERO, Quat::IDENTITY);
        assert_eq!((hand.joints.len(), hand.links.len(), model.couplings().len()), (8, 9, 1));
        assert!(hand.links.iter().filter(|l| l.fingertip).count() == 3);
    }

    #[test]
    fn softhand_has_19_joints_and_a_human_size() {
        let (model, hand) = built("softhand2", Vec3::ZERO, Quat::IDENTITY);
        assert_eq!((hand.joints.len(), hand.links.len(), model.joints().len()), (19, 19, 19));
        assert_eq!(hand.links.iter().filter(|l| l.fingertip).count(), 5);
        // wrist (the palm's proximal edge) to the middle fingertip, open
        let HandParams::SoftHand2(p) = &hand.params else { unreachable!() };
        let middle = &p.finger[1];
        let length = p.palm.half_extents[1] + middle.base[1] + middle.lengths.iter().sum::<f32>();
        assert!((0.18..=0.20).contains(&length), "hand length {length} m");
        assert!(model.joints().iter().all(|j| j.spring.is_some() && j.motor_max_effort == 0.0), "every joint elastic, none motorised");
    }

    #[test]
    fn the_tcp_follows_its_path_exactly_at_every_step() {
        for name in HAND_NAMES {
            let start = Vec3::new(0.0, 0.0, 0.5);
            let (model, hand) = built(name, start, Quat::IDENTITY);
            let mut world = World::new(model.clone());
            let mut c = HandController::new(Arc::new(hand));
            let target = Vec3::new(0.1, -0.05, 0.3);
            let turn = Quat::from_rotation_z(0.5);
            let (t0, t1) = c.move_to(target, Some(turn), None, 0.1).unwrap();
            let limits = c.hand().params.arm_limits();
            let expected = engine::motion::trapezoid_duration((target - start).length(), limits.speed, limits.acceleration)
                .max(engine::motion::trapezoid_duration(0.5, limits.angular_speed, limits.angular_acceleration));
            assert_eq!(t0, 0.1);
            assert!((t1 - t0 - expected).abs() < 1e-5, "{name}: the move takes {} s, the profile {expected} s", t1 - t0);
            let mut worst = 0.0f32;
            while world.state.time < (t1 + 0.1) as f64 {
                let status = c.before_step(&world.model, &mut world.state);
                assert_eq!(status.moving, (world.state.time as f32) + 0.002 < t1);
                world.step();
                let (p, q) = c.hand().tcp_pose(&world.model, &world.state);
                let (pp, pq) = c.path().pose_at(world.state.time as f32);
                // rotation error from the vector part (angle_between is coarse near zero in f32)
                let turn_error = 2.0 * (q * pq.inverse()).xyz().length();
                worst = worst.max((p - pp).length()).max(0.1 * turn_error);
            }
            assert!(worst < 1e-5, "{name}: the TCP strays {worst} from its path");
            let (p, q) = c.hand().tcp_pose(&world.model, &world.state);
            assert!((p - target).length() < 1e-5 && q.angle_between(turn) < 1e-4);
        }
    }

    #[test]
    fn commands_out_of_range_name_the_field() {
        let (_, hand) = built("robotiq_2f85", Vec3::ZERO, Quat::IDENTITY);
        let mut c = HandController::new(Arc::new(hand));
        assert_eq!(c.close(Some(19.0)).unwrap_err().0, "force: must be in [20, 235] N (the robotiq_2f85 grip force range), got 19");
        assert!(c.close_with(None, Some(0.2)).unwrap_err().0.starts_with("speed: must be in [0.02, 0.15] m/s"));
        assert!(c.set_spread(1.0).unwrap_err().0.starts_with("spread: only barrett_bh8"));
        let (_, hand) = built("barrett_bh8", Vec3::ZERO, Quat::IDENTITY);
        let mut c = HandController::new(Arc::new(hand));
        assert!(c.close(Some(25.0)).unwrap_err().0.starts_with("force: must be in [0, 20] N"));
        assert!(c.set_spread(4.0).unwrap_err().0.starts_with("spread: must be in [0, 3.1416] rad"));
        assert!(c.open(Opening::Synergies { close: 0.5, preshape: 0.0 }).is_err());
        let (_, hand) = built("softhand2", Vec3::ZERO, Quat::IDENTITY);
        let mut c = HandController::new(Arc::new(hand));
        assert!(c.open(Opening::Synergies { close: 0.2, preshape: -1.5 }).unwrap_err().0.starts_with("open: must be in [-1, 1]"));
        assert!(c.open(Opening::Aperture(0.05)).is_err());
        assert!(c.close_with(None, Some(0.1)).unwrap_err().0.starts_with("speed: softhand2 closes at its published speed"));
    }
}
