//! Grasp strategies: from what the robot observes, the hand it holds and the target count,
//! answer "is grasping that many at once feasible here?" (the AR metric) and plan the round:
//! where, at which yaw, how wide, how deep, how hard, and any re-grasp or drag.
//!
//! Baselines and users' planners share one interface, `Strategy`. A strategy sees only an
//! `Observation` (object poses as a pose estimator would give them, with noise) and the
//! hand's `HandEnvelope`; it never reads the simulator's state.

mod barrett_paper;
mod cluster_drag;
mod explore;
mod observe;
mod perceive;
#[cfg(test)]
mod test_scenes;
mod topdown;

pub use barrett_paper::{BarrettPaper, BARRETT_PAPER_SPREAD};
pub use cluster_drag::{ClusterDrag, DRAG_AFTER};
pub use explore::Explore;
pub use observe::{observe, ObservationNoise};
pub use perceive::{perceive, segment, ObjectHint, ObservationKind, Segment};
pub use topdown::{SinglePick, TopDown};

use engine::{Quat, Vec3};

use crate::hands::{BaselineStrategy, HandParams};
use crate::trial::Scenario;

/// One object as the robot sees it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ObservedObject {
    /// which object: its index in the scene (0 .. n_objects) for a pose estimate; for the
    /// depth camera, which cannot tell objects apart, the segment's number in the image
    pub id: u32,
    /// centre [m]
    pub position: Vec3,
    pub rotation: Quat,
    /// half extents of its world bounding box [m]
    pub half_extents: Vec3,
    /// the turn about world z of its footprint's frame (a box on a face: along one of its
    /// sides) [rad]
    pub yaw: f32,
    /// half the length and width of its footprint in that frame [m]
    pub footprint: glam::Vec2,
    /// whether its sides are curved (a sphere, capsule, cylinder, cone or ellipsoid) rather
    /// than flat faces: the robot knows which object type it picks, as a model-based pose
    /// estimate and the depth perception's `ObjectHint` do
    pub rounded: bool,
    /// the shape of its top, as a finger coming down beside it meets it
    pub crown: Crown,
}

/// The shape of an object's top: where a finger passing over its side meets it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Crown {
    /// at its top's height over its whole footprint box (a box, a standing cylinder, and
    /// whatever else)
    Flat,
    /// curved every way (a sphere or an ellipsoid): an ellipsoid's cap over its footprint's
    /// ellipse, exact for a sphere and for an ellipsoid lying on a principal axis
    Dome,
    /// curved across the unit direction `along` in the plane and straight along it (a lying
    /// cylinder): a half ellipse `radius` wide either side of its axis, `half_length` long
    /// either way along it [m]
    Ridge { along: glam::Vec2, half_length: f32, radius: f32 },
}

/// how near level a cylinder's axis lies for its top to be a ridge (sin 5 degrees): tilted
/// more, one end's rim stands above the curve
const LYING: f32 = 0.087;

impl Crown {
    /// The crown of `shape` turned by `rotation`.
    pub fn of(shape: &engine::ShapeDef, rotation: Quat) -> Crown {
        use engine::ShapeDef;
        match *shape {
            ShapeDef::Sphere { .. } | ShapeDef::Ellipsoid { .. } => Crown::Dome,
            // the engine's cylinder stands along its own z
            ShapeDef::Cylinder { radius, half_height } => {
                let axis = rotation * Vec3::Z;
                match axis.truncate().try_normalize() {
                    Some(along) if axis.z.abs() < LYING => Crown::Ridge { along, half_length: half_height, radius },
                    _ => Crown::Flat,
                }
            }
            _ => Crown::Flat,
        }
    }

    /// The same crown on an object turned by `yaw` about the vertical.
    pub fn turned(self, yaw: f32) -> Crown {
        match self {
            Crown::Ridge { along, half_length, radius } => Crown::Ridge { along: glam::Vec2::from_angle(yaw).rotate(along), half_length, radius },
            other => other,
        }
    }
}

/// Whether a shape's sides are curved rather than flat faces (`ObservedObject::rounded`).
pub fn curved_sides(shape: &engine::ShapeDef) -> bool {
    use engine::ShapeDef;
    matches!(shape, ShapeDef::Sphere { .. } | ShapeDef::Capsule { .. } | ShapeDef::Cylinder { .. } | ShapeDef::Cone { .. } | ShapeDef::Ellipsoid { .. })
}

impl ObservedObject {
    /// height of its top [m]
    pub fn top(&self) -> f32 {
        self.position.z + self.half_extents.z
    }

    pub fn bottom(&self) -> f32 {
        self.position.z - self.half_extents.z
    }

    /// the unit direction of its footprint's longer side in the plane (the footprint's x
    /// where the two are equal)
    pub fn long_axis(&self) -> glam::Vec2 {
        let x = glam::Vec2::from_angle(self.yaw);
        if self.footprint.x >= self.footprint.y {
            x
        } else {
            x.perp()
        }
    }

    /// how far its footprint reaches from its centre along the unit `axis` in the plane [m]
    pub fn reach_along(&self, axis: glam::Vec2) -> f32 {
        self.reach_along_in(axis, self.footprint_x())
    }

    /// its footprint frame's x axis in the plane: (cos yaw, sin yaw)
    pub fn footprint_x(&self) -> glam::Vec2 {
        glam::Vec2::new(self.yaw.cos(), self.yaw.sin())
    }

    /// `reach_along` with its footprint frame's x axis given (`footprint_x`): for a planner
    /// that weighs thousands of grasps against the same objects
    pub fn reach_along_in(&self, axis: glam::Vec2, footprint_x: glam::Vec2) -> f32 {
        let (s, c) = (axis.y * footprint_x.x - axis.x * footprint_x.y, axis.x * footprint_x.x + axis.y * footprint_x.y);
        self.footprint.x * c.abs() + self.footprint.y * s.abs()
    }
}

/// What a strategy knows of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// objects seen over the bin the round picks from
    pub objects: Vec<ObservedObject>,
    /// the bin's inner floor (min and max corners in x, y) [m]
    pub floor_min: glam::Vec2,
    pub floor_max: glam::Vec2,
    /// the bin's rim height [m]
    pub rim: f32,
    /// what made it: a pose estimator or the depth camera
    pub kind: ObservationKind,
    /// where earlier rounds of this trial closed on nothing (grasp centres in the plane): a
    /// strategy may try elsewhere first, as a robot that remembers its misses would
    pub missed: Vec<glam::Vec2>,
    /// the yaw about world z the arm's TCP stands at, as the robot knows its own joints
    /// [rad]: a planner may prefer, among grasps alike, the one the wrist turns to soonest
    /// (`protocols::observe_bin` sets it; 0 from `observe` and `perceive`, which see the bin
    /// alone)
    pub tcp_yaw: f32,
}

/// how near an earlier miss a grasp counts as the same grasp again [m]
const MISS_RADIUS: f32 = 0.01;

impl Observation {
    /// whether a grasp centred at `at` (in the plane) is where an earlier round missed
    pub fn missed_at(&self, at: glam::Vec2) -> bool {
        self.missed.iter().any(|m| m.distance(at) < MISS_RADIUS)
    }
}

/// A hand as a planner needs it: its closing volume (a box below the TCP that the fingers
/// sweep while closing along the hand's closing axis, and the footprint of the open hand that
/// must stay clear of the bin's walls) and what it can do. Strategies, protocols and the sweep
/// ask this, never the hand's name.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct HandEnvelope {
    /// the model's name, for messages
    pub name: &'static str,
    /// widest opening across the closing axis (between the fingers' inner faces) [m]
    pub max_opening: f32,
    /// half the width of the swept volume across the closing axis [m]
    pub half_width: f32,
    /// how far below the TCP the open fingers reach (their lowest point) at the widest opening
    /// a planned grasp takes (Barrett: 60 mm between the pads) [m]
    pub reach_below: f32,
    /// the same by opening: the Barrett's fingertips hang lower the wider it opens
    pub reach_by_opening: ReachCurve,
    /// how far below the TCP the fingers first touch an object they close on [m]
    pub contact_below: f32,
    /// how far the open hand reaches along the closing axis past half the opening, each side
    /// (the fingers' own thickness and, for the Barrett hand, its links' elbows) [m]
    pub outer_reach: f32,
    /// how far the underside of the open fingers rises over `outer_reach`, from the fingertips
    /// out (Barrett: the distal links slope up to their elbows; Robotiq: flat pads) [m]
    pub outer_rise: f32,
    /// half the width of the open hand across the closing axis, for walls and landing on other
    /// objects, on the side the closing axis points away from (Barrett: fingers 1 and 2) [m]
    pub outer_half_width: f32,
    /// the same on the side the closing axis points to, where it differs (Barrett: finger 3
    /// alone, across the palm from fingers 1 and 2 side by side) [m]
    pub far_half_width: f32,
    /// added to a plan's opening (between the fingers' inner faces) to get the opening the
    /// hand is commanded to (Barrett: between the fingertips' centre lines) [m]
    pub aperture_offset: f32,
    /// how far across the closing axis from the palm axis a hand with two fingers side by side
    /// against one (the Barrett: fingers 1 and 2 against finger 3) pinches a round object face
    /// to face between the lone finger and one of the pair: midway between their centre lines
    /// (zero for the others) [m]
    pub pinch_offset: f32,
    /// the yaw of the closing axis in the TCP frame [rad] (Robotiq: the TCP's x; Barrett and
    /// SoftHand-2: its y; the Barrett's finger 3 stands at +y, across from fingers 1 and 2)
    pub closing_yaw: f32,
    /// whether the hand turned half round about its approach axis is the same hand (Robotiq:
    /// two mirror-image jaws), so that a grasp's closing axis may point either way along its
    /// line (`HandEnvelope::nearest_yaw`)
    pub half_turn_symmetric: bool,
    /// the grip force a plan asks for [N]
    pub grip_force: f32,
    /// whether the hand re-grasps to shed extra objects (Barrett)
    pub can_regrasp: bool,
    /// whether the hand opens to an aperture (Robotiq, Barrett) or to synergy values
    /// (SoftHand-2: a plan's `preclose` and `preshape`)
    pub opens_by: OpensBy,
    /// whether the hand spreads its fingers to a plan's `spread` before approaching (Barrett)
    pub spreads: bool,
    /// the benchmark's baseline for the hand (`[baseline] strategy`)
    pub baseline: BaselineStrategy,
    /// the most objects a transfer round aims for (`[baseline] max_p`)
    pub max_p: u32,
    /// the scenarios the baseline is for, by `Scenario as usize` (`[baseline] scenarios`)
    baseline_scenarios: [bool; 2],
}

impl HandEnvelope {
    /// How far below the TCP the fingers reach (their lowest point) when open to `opening`
    /// between the pads [m].
    pub fn reach_below_at(&self, opening: f32) -> f32 {
        self.reach_by_opening.at(opening)
    }

    /// How far below the TCP the pads' lower edges are when they close to `width` between
    /// them, on an object that wide [m].
    pub fn edge_below_at(&self, width: f32) -> f32 {
        self.reach_by_opening.edge_at(width)
    }

    /// The closing axis's yaw for a grasp planned at `yaw`, as the arm should take it with its
    /// TCP now at `tcp_yaw` [rad]: for a hand the same turned half round, `yaw` plus the whole
    /// number of half turns that leaves the least to turn, else `yaw`. Planners lay the axis
    /// anywhere in a full turn, and the wrist turns at 1.05 rad/s (the UR5e's default), so a
    /// grasp a half turn the long way round cost the Robotiq up to 3 s more approach.
    pub fn nearest_yaw(&self, yaw: f32, tcp_yaw: f32) -> f32 {
        use std::f32::consts::PI;
        if self.half_turn_symmetric {
            yaw + ((tcp_yaw + self.closing_yaw - yaw) / PI).round() * PI
        } else {
            yaw
        }
    }

    /// How far the wrist turns to a grasp planned at `yaw` from its TCP at `tcp_yaw`, the way
    /// the arm takes it (`nearest_yaw`), in [0, pi] [rad].
    pub fn turn_to(&self, yaw: f32, tcp_yaw: f32) -> f32 {
        wrapped_yaw(self.nearest_yaw(yaw, tcp_yaw) - (tcp_yaw + self.closing_yaw)).abs()
    }

    /// whether the hand's baseline is for `scenario`
    pub fn baseline_supports(&self, scenario: Scenario) -> bool {
        self.baseline_scenarios[scenario as usize]
    }
}

/// `yaw` a whole number of turns away, in [-pi, pi) [rad].
pub fn wrapped_yaw(yaw: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    (yaw + PI).rem_euclid(TAU) - PI
}

/// what a descent keeps beyond the Barrett's links' lower edges, for the arm's path error
/// (the floor's own gap is the planner's) [m] [assumption]: Barrett single picks over
/// `data/sweeps/medium_opo.toml` held 109, 114 and 110 of 240 rounds with 0, 2 and 4 mm
const BARRETT_REACH_MARGIN: f32 = 0.002;

/// How far below the TCP a hand's fingers reach, by the opening between its pads: the pads'
/// lower edges, sampled at `REACH_SAMPLES` equal steps from closed to `widest`, linear
/// between, and the margin a descent keeps beyond them [m].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ReachCurve {
    widest: f32,
    edge: [f32; REACH_SAMPLES],
    margin: f32,
}

const REACH_SAMPLES: usize = 17;

impl ReachCurve {
    /// the same reach at every opening, no margin
    pub fn constant(below: f32) -> Self {
        ReachCurve { widest: 1.0, edge: [below; REACH_SAMPLES], margin: 0.0 }
    }

    /// `edge(opening)` sampled over 0..=widest, and `margin`
    pub fn sampled(widest: f32, margin: f32, edge: impl Fn(f32) -> f32) -> Self {
        let step = widest / (REACH_SAMPLES - 1) as f32;
        ReachCurve { widest, edge: std::array::from_fn(|i| edge(i as f32 * step)), margin }
    }

    /// how far below the TCP the pads' lower edges hang at `opening` [m]
    pub fn edge_at(&self, opening: f32) -> f32 {
        let x = (opening / self.widest).clamp(0.0, 1.0) * (REACH_SAMPLES - 1) as f32;
        let i = (x.floor() as usize).min(REACH_SAMPLES - 2);
        let t = x - i as f32;
        self.edge[i] + t * (self.edge[i + 1] - self.edge[i])
    }

    /// how far below the TCP a descent must allow for at `opening` [m]
    pub fn at(&self, opening: f32) -> f32 {
        self.edge_at(opening) + self.margin
    }
}

/// How a hand is told to open.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum OpensBy {
    Aperture,
    Synergies,
}

/// The closing volume of each model, from its parameters where they say it.
pub fn envelope(hand: &HandParams) -> HandEnvelope {
    use std::f32::consts::FRAC_PI_2;
    let baseline = hand.baseline();
    let mut baseline_scenarios = [false; 2];
    for &s in &baseline.scenarios {
        baseline_scenarios[s as usize] = true;
    }
    let (name, max_p, baseline) = (hand.name(), baseline.max_p, baseline.strategy);
    match hand {
        HandParams::Robotiq2f85(p) => HandEnvelope {
            name,
            max_opening: p.geometry.stroke,
            half_width: p.geometry.pad_half_width,
            reach_below: p.geometry.pad_half_length,
            reach_by_opening: ReachCurve::constant(p.geometry.pad_half_length),
            contact_below: 0.0,
            outer_reach: 2.0 * p.geometry.pad_half_thickness,
            outer_rise: 0.0,
            outer_half_width: p.geometry.pad_half_width,
            far_half_width: p.geometry.pad_half_width,
            aperture_offset: 0.0,
            pinch_offset: 0.0,
            closing_yaw: 0.0,
            half_turn_symmetric: true,
            grip_force: p.drive.grip_force,
            can_regrasp: false,
            opens_by: OpensBy::Aperture,
            spreads: false,
            baseline,
            max_p,
            baseline_scenarios,
        },
        // With the spread at 0, fingers 1 and 2 close side by side against finger 3 like a wide
        // parallel gripper across the TCP's y. Open to a 60 mm aperture the fingertips hang
        // 16 mm below the TCP (`BarrettParams::tip_at`) and the proximal links' far ends 74 mm
        // out from the palm axis, 17 mm above the TCP; the fingertips touch an object about 11 mm
        // below the TCP.
        HandParams::BarrettBh8(p) => {
            let g = &p.geometry;
            let aperture_offset = 2.0 * g.link_half_thickness;
            let max_opening = p.aperture(0.0).min(0.16) - aperture_offset;
            HandEnvelope {
                name,
                max_opening,
                half_width: g.knuckle_offset,
                reach_below: 0.016 + g.link_half_thickness + 0.004,
                reach_by_opening: ReachCurve::sampled(max_opening, BARRETT_REACH_MARGIN, |opening| {
                    p.edge_below(opening + aperture_offset).expect("an opening up to the widest")
                }),
                contact_below: 0.011,
                outer_reach: 0.045 + g.link_half_thickness,
                outer_rise: 0.033,
                outer_half_width: g.knuckle_offset + g.link_half_width,
                far_half_width: g.link_half_width,
                aperture_offset,
                pinch_offset: 0.5 * g.knuckle_offset,
                closing_yaw: FRAC_PI_2,
                half_turn_symmetric: false,
                grip_force: p.drive.fingertip_force,
                can_regrasp: true,
                opens_by: OpensBy::Aperture,
                spreads: true,
                baseline,
                max_p,
                baseline_scenarios,
            }
        }
        // [assumption] the SoftHand-2 closes the thumb (at the palm's -y) against the fingers
        // (+y) across a footprint of its palm, about 0.09 x 0.1 m
        HandParams::SoftHand2(p) => HandEnvelope {
            name,
            max_opening: 0.12,
            half_width: p.palm.half_extents[0],
            reach_below: 0.03,
            reach_by_opening: ReachCurve::constant(0.03),
            contact_below: 0.0,
            outer_reach: 0.03,
            outer_rise: 0.0,
            outer_half_width: p.palm.half_extents[0] + 0.01,
            far_half_width: p.palm.half_extents[0] + 0.01,
            aperture_offset: 0.0,
            pinch_offset: 0.0,
            closing_yaw: FRAC_PI_2,
            half_turn_symmetric: false,
            grip_force: p.drive.grasp_force,
            can_regrasp: false,
            opens_by: OpensBy::Synergies,
            spreads: false,
            baseline,
            max_p,
            baseline_scenarios,
        },
    }
}

/// A planned round.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct GraspPlan {
    /// the strategy's answer: can it take exactly p here?
    pub feasible: bool,
    /// how many objects the plan expects its closing volume to sweep in
    pub predicted: u32,
    /// TCP position at the grasp [m]
    pub position: Vec3,
    /// turn of the closing axis about world z [rad]
    pub yaw: f32,
    /// opening before closing [m] (or the pre-shape for the SoftHand-2)
    pub opening: f32,
    /// grip force [N]
    pub force: f32,
    /// open slightly and close again before lifting, to shed extras
    pub regrasp: bool,
    /// softhand2: the pre-shaping synergy in [-1, 1] the hand opens to before closing
    pub preshape: f32,
    /// barrett_bh8: the spread of fingers 1 and 2 before the approach [rad]
    pub spread: f32,
    /// barrett_bh8 with a spread in (0, pi): `opening` is twice each fingertip's distance from
    /// where the three closing lines meet (`hands::Opening::Tripod`), not across the palm axis
    pub tripod: bool,
    /// barrett_bh8: close with the lab's stochastic finger routine instead of the force-capped
    /// close
    pub stepping: bool,
    /// softhand2: how far the TCP moves along the fingers while the hand closes [m], so the
    /// thumb, down first, rakes the objects towards the curling fingers (SPEC 6: the drag)
    pub drag: f32,
    /// softhand2: the closing synergy in [0, 1) the hand holds while it approaches, so its
    /// open footprint is smaller
    pub preclose: f32,
    /// moves that push objects before the grasp (SPEC 6: push the cluster together); after
    /// them the round looks again and plans the grasp from what it sees
    pub pushes: Pushes,
}

/// One push: with the hand closed, the TCP comes down at `from`, moves to `to` at the same
/// height with the hand turned by `yaw` (the plan's convention: the closing axis about
/// world z), and rises again.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Push {
    /// where the TCP comes down [m]
    pub from: Vec3,
    /// where the stroke ends [m]
    pub to: Vec3,
    /// [rad]
    pub yaw: f32,
    /// whether the stroke drags the object under `from` rather than pushing one beside it: the
    /// hand (an aperture hand with its fingertips together) comes down on its top pressing with
    /// the arm's `guard_force` (`from.z` the lowest the TCP goes) and keeps about that force on
    /// it through the stroke, so the fingers' friction slides it along the floor (`topdown`'s
    /// slide off the walls; off with the `wall_drags` setting)
    pub press: bool,
}

/// Up to `Pushes::MOST` pushes, in order (SPEC 6: "push them together in three moves").
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Pushes {
    moves: [Push; Pushes::MOST],
    len: usize,
}

impl Pushes {
    pub const MOST: usize = 3;
    pub const NONE: Pushes = Pushes { moves: [Push { from: Vec3::ZERO, to: Vec3::ZERO, yaw: 0.0, press: false }; Pushes::MOST], len: 0 };

    /// The pushes of `moves`; `None` when there are more than `MOST`.
    pub fn of(moves: &[Push]) -> Option<Pushes> {
        let mut pushes = Pushes::NONE;
        for &m in moves {
            pushes.add(m)?;
        }
        Some(pushes)
    }

    /// Appends a push; `None` when there are `MOST` already.
    pub fn add(&mut self, push: Push) -> Option<()> {
        let slot = self.moves.get_mut(self.len)?;
        *slot = push;
        self.len += 1;
        Some(())
    }

    pub fn as_slice(&self) -> &[Push] {
        &self.moves[..self.len]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// The interface every planner implements.
pub trait Strategy: Send + Sync {
    /// the name users select it by
    fn name(&self) -> &'static str;
    /// why this strategy cannot serve a hand in a scenario, if it cannot
    fn unsuitable(&self, hand: &HandEnvelope, scenario: Scenario) -> Option<String>;
    /// plans a round that aims to hold `p` objects; `None` when nothing can be grasped
    fn plan(&self, observation: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan>;
}

/// The names of the built-in strategies.
pub const STRATEGY_NAMES: [&str; 4] = ["topdown", "sop", "barrett_paper", "cluster_drag"];

/// A built-in strategy by name.
pub fn builtin(name: &str) -> Option<Box<dyn Strategy>> {
    match name {
        "topdown" => Some(Box::new(TopDown::default())),
        "sop" => Some(Box::new(SinglePick::default())),
        "barrett_paper" => Some(Box::new(BarrettPaper::default())),
        "cluster_drag" => Some(Box::new(ClusterDrag)),
        _ => None,
    }
}

/// Which family of strategies a trial's rounds use (the sweep's `strategy` setting); records
/// name the strategy that ran (`Strategy::name`: `topdown`, `sop`, `cluster_drag`, ...).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum StrategyChoice {
    /// the baselines of SPEC section 6: `default_for` the hand and target
    #[default]
    Planned,
    /// the lab's stochastic Barrett routine (`BarrettPaper`), barrett_bh8 only
    BarrettPaper,
}

impl crate::params::Word for StrategyChoice {
    const ALL: &'static [StrategyChoice] = &[StrategyChoice::Planned, StrategyChoice::BarrettPaper];
    fn name(self) -> &'static str {
        match self {
            StrategyChoice::Planned => "planned",
            StrategyChoice::BarrettPaper => "barrett_paper",
        }
    }
}

/// The strategy a hand's baseline uses for a target: cluster-and-drag at every p (p = 1 is
/// its single-object picking), or single-object picking at p = 1 and the planned top-down
/// multi-object grasp otherwise.
pub fn default_for(hand: &HandEnvelope, p: u32) -> Box<dyn Strategy> {
    match hand.baseline {
        BaselineStrategy::ClusterDrag => Box::new(ClusterDrag),
        BaselineStrategy::Topdown if p <= 1 => Box::new(SinglePick::default()),
        BaselineStrategy::Topdown => Box::new(TopDown::default()),
    }
}

#[cfg(test)]
mod tests {
    use std::f32::consts::{FRAC_PI_2, PI};

    use super::test_scenes::hand;

    #[test]
    fn the_robotiq_turns_to_a_grasp_the_shorter_way_round_and_the_others_as_planned() {
        let robotiq = hand("robotiq_2f85");
        let (yaw, back) = (170f32.to_radians(), -10f32.to_radians());
        assert!((robotiq.nearest_yaw(yaw, 0.0) - back).abs() < 1e-6);
        assert!((robotiq.nearest_yaw(back, 3.0) - yaw).abs() < 1e-6);
        for k in -12..12 {
            let planned = 0.45 * k as f32;
            let taken = robotiq.nearest_yaw(planned, 0.3);
            let half_turns = (taken - planned) / PI;
            assert!((taken - 0.3).abs() <= FRAC_PI_2 + 1e-5, "{planned} taken as {taken}");
            assert!((half_turns - half_turns.round()).abs() < 1e-5, "{planned} taken as {taken}");
        }
        for name in ["barrett_bh8", "softhand2"] {
            assert_eq!(hand(name).nearest_yaw(yaw, 0.0), yaw, "{name}");
        }
    }
}
