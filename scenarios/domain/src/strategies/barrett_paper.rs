//! The benchmark authors' Barrett routine (HANDS.md) as a strategy: the lab's pre-grasp with
//! the fingers spread 120 degrees apart, then the seeded stochastic finger steps
//! (`hands::SteppingRoutine`) instead of a force-capped close.
//!
//! "Spread 120 degrees" is read as the three fingers standing 120 degrees apart, a tripod: 60
//! degrees of this model's spread joint (`BARRETT_PAPER_SPREAD`; at 120 degrees of the joint
//! fingers 1 and 2 would close towards finger 3's side). Where the routine closes is planned,
//! as the lab's code had no camera: the set (one object, or any object and its p - 1
//! nearest neighbours) is centred where the three closing lines meet (or up to 10 mm off it,
//! for room from the walls), the fingertips stand equally far from there
//! (`hands::Opening::Tripod`), 12 or 7 mm clear of the set along each finger, and of 24 turns
//! of the hand the planner keeps the one whose fingers clear the walls and land on no other
//! object (else the one landing least deep), then the narrowest opening. With a spread of 0
//! (`paper_spread = 0`) the routine closes where the planned top-down grasp would
//! (`TopDown`), fingers 1 and 2 side by side.
//!
//! The model a user can replace: finger k closes along a line in the plane towards the meeting
//! point, its open footprint a strip `2 far_half_width` (one finger's width) wide from its tip out
//! by `outer_reach`, its underside rising by `outer_rise` over that strip from `reach_below`
//! under the TCP; fingers 1 and 2's spread axes stand `half_width` either side of the palm
//! axis. The closing volume is the triangle of the three fingertips: an object whose centre
//! lies inside it is swept in.

use engine::Vec3;
use glam::Vec2;

use super::topdown::{best_plan, best_plan_by, centroid, grasp_height, in_reach_below, Candidate, CLEARANCE};
use super::{GraspPlan, HandEnvelope, Observation, ObservedObject, Pushes, Strategy};
use crate::trial::Scenario;

#[derive(Clone, Debug)]
pub struct BarrettPaper {
    /// the spread of fingers 1 and 2 the routine closes with [rad]: 0 (side by side, where the
    /// planned grasp would close) or up to pi/2; below about 35 degrees the fingers cannot open
    /// around where their closing lines meet and the strategy finds no plan (the sweep setting
    /// `paper_spread` takes 90 to 180 degrees between the fingers, 45 to 90 of this)
    pub spread: f32,
}

impl Default for BarrettPaper {
    fn default() -> Self {
        BarrettPaper { spread: BARRETT_PAPER_SPREAD }
    }
}

/// the lab's spread of fingers 1 and 2: 60 degrees each, so the three fingers stand 120
/// degrees apart [rad]
pub const BARRETT_PAPER_SPREAD: f32 = std::f32::consts::FRAC_PI_3;

/// turns of the hand tried about the set's centre
const TURNS: usize = 24;
/// shifts of the meeting point off the set's centre tried, for room from the walls [m]
const SHIFTS: [Vec2; 5] = [Vec2::ZERO, Vec2::new(0.01, 0.0), Vec2::new(-0.01, 0.0), Vec2::new(0.0, 0.01), Vec2::new(0.0, -0.01)];
/// clearances between the set and each fingertip tried [m]
const CLEARANCES: [f32; 2] = [CLEARANCE, 0.007];

impl Strategy for BarrettPaper {
    fn name(&self) -> &'static str {
        "barrett_paper"
    }

    fn unsuitable(&self, hand: &HandEnvelope, _scenario: Scenario) -> Option<String> {
        // the routine's pre-grasp is a tripod: fingers 1 and 2 spread against finger 3
        (!hand.spreads).then(|| format!("barrett_paper is the lab's routine for barrett_bh8, not {}", hand.name))
    }

    fn plan(&self, observation: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan> {
        let plan = if self.spread == 0.0 {
            best_plan(observation, hand, p.max(1))
        } else {
            let tripod = Tripod::of(hand, self.spread);
            best_plan_by(observation, hand, p.max(1), &|seen, hand, set, p| tripod_candidates(seen.obs, hand, set, p, &tripod))
        };
        plan.map(|plan| GraspPlan { regrasp: false, stepping: true, ..plan })
    }
}

/// The fingers spread to `spread`, in the TCP frame: where their three closing lines meet,
/// each finger's outward unit direction (fingers 1, 2, 3), and the plan openings the hand can
/// take about that point.
struct Tripod {
    spread: f32,
    meeting: Vec2,
    outward: [Vec2; 3],
    /// fingers 1 and 2 cannot open nearer the meeting point than their spread axes [m]
    narrowest: f32,
    /// finger 3 opens the meeting point's distance wider than the others [m]
    widest: f32,
}

impl Tripod {
    fn of(hand: &HandEnvelope, spread: f32) -> Tripod {
        let (s, c) = spread.sin_cos();
        let aw = hand.half_width;
        Tripod {
            spread,
            meeting: Vec2::new(0.0, aw * c / s),
            outward: [Vec2::new(s, -c), Vec2::new(-s, -c), Vec2::Y],
            narrowest: 2.0 * aw / s - hand.aperture_offset,
            widest: hand.max_opening - 2.0 * aw * c / s,
        }
    }
}

/// A vector of the TCP frame in the world, the TCP turned by `tcp_yaw`.
fn turned(v: Vec2, tcp_yaw: f32) -> Vec2 {
    Vec2::from_angle(tcp_yaw).rotate(v)
}

fn tripod_candidates(obs: &Observation, hand: &HandEnvelope, set: &[&ObservedObject], p: u32, tripod: &Tripod) -> Vec<(Candidate, f32)> {
    let mut out = Vec::new();
    if tripod.narrowest > tripod.widest {
        return out;
    }
    let centre = centroid(set);
    for shift in SHIFTS {
        let at = centre + shift;
        for turn in 0..TURNS {
            let tcp_yaw = turn as f32 * std::f32::consts::TAU / TURNS as f32;
            // how far the set reaches along each finger from the meeting point
            let reach = tripod.outward.map(|u| {
                let u = turned(u, tcp_yaw);
                set.iter().map(|o| (o.position.truncate() - at).dot(u) + o.reach_along(u)).fold(0.0, f32::max)
            });
            for clearance in CLEARANCES {
                let needed = 2.0 * (reach.into_iter().fold(0.0, f32::max) + clearance);
                let candidate = tripod_grasp(obs, hand, set, p, tripod, (at, tcp_yaw), needed);
                let opening = candidate.plan.opening;
                out.push((candidate, opening + (CLEARANCE - clearance) + shift.length()));
            }
        }
    }
    out
}

/// The tripod grasp with the meeting point at `centre`, the hand turned by `tcp_yaw`, opening
/// as `needed` as the hand can (wider than the widest: infeasible).
fn tripod_grasp(
    obs: &Observation,
    hand: &HandEnvelope,
    set: &[&ObservedObject],
    p: u32,
    tripod: &Tripod,
    (centre, tcp_yaw): (Vec2, f32),
    needed: f32,
) -> Candidate {
    let opening = needed.clamp(tripod.narrowest, tripod.widest);
    let tcp = centre - turned(tripod.meeting, tcp_yaw);
    let z = grasp_height(set, hand, hand.reach_below);
    let fingers = tripod.outward.map(|u| turned(u, tcp_yaw));
    let faces = fingers.map(|u| centre + u * 0.5 * opening);
    let predicted = obs.objects.iter().filter(|o| inside(o.position.truncate(), &faces) && in_reach_below(o, hand.reach_below, z)).count() as u32;
    let walls_ok = fingers
        .iter()
        .zip(&faces)
        .all(|(&u, &face)| strip_corners(hand, face, u).iter().all(|&q| q.cmpge(obs.floor_min).all() && q.cmple(obs.floor_max).all()));
    let lowest = z - hand.reach_below;
    let landing = fingers.iter().zip(&faces).map(|(&u, &face)| strip_landing(obs, hand, face, u, lowest)).fold(0.0, f32::max);
    let plan = GraspPlan {
        feasible: predicted == p && needed <= tripod.widest && walls_ok && landing == 0.0,
        predicted,
        position: Vec3::new(tcp.x, tcp.y, z),
        yaw: tcp_yaw + hand.closing_yaw,
        opening,
        force: hand.grip_force,
        regrasp: false,
        preshape: 0.0,
        spread: tripod.spread,
        tripod: true,
        stepping: false,
        drag: 0.0,
        preclose: 0.0,
        pushes: Pushes::NONE,
    };
    Candidate::finished(plan, walls_ok, landing)
}

/// Whether `q` lies inside the triangle of the three finger faces.
fn inside(q: Vec2, faces: &[Vec2; 3]) -> bool {
    let side = |a: Vec2, b: Vec2| (b - a).perp_dot(q - a);
    let d = [side(faces[0], faces[1]), side(faces[1], faces[2]), side(faces[2], faces[0])];
    d.iter().all(|&v| v >= 0.0) || d.iter().all(|&v| v <= 0.0)
}

/// The corners of a finger's open footprint: from its inner face at `face` out along `u`.
fn strip_corners(hand: &HandEnvelope, face: Vec2, u: Vec2) -> [Vec2; 4] {
    let (across, w) = (u.perp(), hand.far_half_width);
    let far = face + u * hand.outer_reach;
    [face + across * w, face - across * w, far + across * w, far - across * w]
}

/// How deep the finger whose inner face is at `face`, opening along `u`, would land on an
/// object while descending, its underside `lowest` at the face [m]; zero when on none.
fn strip_landing(obs: &Observation, hand: &HandEnvelope, face: Vec2, u: Vec2, lowest: f32) -> f32 {
    let (across, w) = (u.perp(), hand.far_half_width);
    obs.objects
        .iter()
        .filter_map(|o| {
            let d = o.position.truncate() - face;
            let (along, r_along) = (d.dot(u), o.reach_along(u));
            let near = (along - r_along).max(0.0);
            let under = along + r_along > 0.0 && near < hand.outer_reach && d.dot(across).abs() < w + o.reach_along(across);
            under.then(|| o.top() - (lowest + hand.outer_rise * near / hand.outer_reach))
        })
        .fold(0.0, f32::max)
}

#[cfg(test)]
mod tests {
    use super::super::test_scenes::{cube_at, hand, observation};
    use super::*;

    fn barrett() -> HandEnvelope {
        hand("barrett_bh8")
    }

    /// The meeting point in the world for a plan.
    fn meeting_of(plan: &GraspPlan, hand: &HandEnvelope) -> Vec2 {
        plan.position.truncate() + turned(Tripod::of(hand, BARRETT_PAPER_SPREAD).meeting, plan.yaw - hand.closing_yaw)
    }

    #[test]
    fn the_three_closing_lines_meet_where_the_tripod_is_centred() {
        let hand = barrett();
        let Tripod { meeting, outward, .. } = Tripod::of(&hand, BARRETT_PAPER_SPREAD);
        // finger 1's closing line runs through its spread axis at (Aw, 0), finger 3's along y
        let k1 = Vec2::new(hand.half_width, 0.0);
        assert!((meeting - k1).perp_dot(outward[0]).abs() < 1e-6);
        assert!(meeting.x.abs() < 1e-6 && (meeting.y - hand.half_width / 3f32.sqrt()).abs() < 1e-6);
        // 120 degrees apart
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            assert!((outward[a].dot(outward[b]) + 0.5).abs() < 1e-6);
        }
    }

    #[test]
    fn a_lone_cube_is_centred_in_a_feasible_tripod_of_the_lab_routine() {
        let hand = barrett();
        let plan = BarrettPaper::default().plan(&observation(vec![cube_at(0.02, -0.01, 0.0)]), &hand, 1).unwrap();
        assert!(plan.feasible && plan.predicted == 1 && plan.tripod && plan.stepping, "{plan:?}");
        assert_eq!(plan.spread, BARRETT_PAPER_SPREAD);
        assert!(meeting_of(&plan, &hand).distance(Vec2::new(0.02, -0.01)) < 1e-5);
        // each finger clears the cube's farthest reach (its half diagonal at most) by 7 mm or more
        assert!(plan.opening >= 2.0 * (0.0175 + 0.007) - 1e-5 && plan.opening <= 2.0 * (0.0175 * 2f32.sqrt() + CLEARANCE) + 1e-5, "{}", plan.opening);
    }

    #[test]
    fn at_spread_zero_the_routine_closes_where_the_planned_grasp_would() {
        let hand = barrett();
        let obs = observation(vec![cube_at(0.02, -0.01, 0.0), cube_at(-0.07, 0.03, 0.0)]);
        let paper = BarrettPaper { spread: 0.0 }.plan(&obs, &hand, 1).unwrap();
        let planned = super::super::SinglePick.plan(&obs, &hand, 1).unwrap();
        assert_eq!(paper, GraspPlan { stepping: true, ..planned });
        assert!(!paper.tripod && paper.spread == 0.0);
    }

    #[test]
    fn the_tripod_turns_its_fingers_off_a_neighbour() {
        let hand = barrett();
        let obs = observation(vec![cube_at(0.0, 0.0, 0.0), cube_at(0.0, 0.06, 0.0)]);
        let plan = BarrettPaper::default().plan(&obs, &hand, 1).unwrap();
        assert!(plan.feasible, "{plan:?}");
        let tcp_yaw = plan.yaw - hand.closing_yaw;
        let centre = meeting_of(&plan, &hand);
        for u in Tripod::of(&hand, BARRETT_PAPER_SPREAD).outward {
            let face = centre + turned(u, tcp_yaw) * 0.5 * plan.opening;
            assert_eq!(strip_landing(&obs, &hand, face, turned(u, tcp_yaw), plan.position.z - hand.reach_below), 0.0);
        }
        // a finger pointed straight at the neighbour lands on it
        let towards = Vec2::Y;
        let face = Vec2::ZERO + towards * 0.5 * plan.opening;
        assert!(strip_landing(&obs, &hand, face, towards, plan.position.z - hand.reach_below) > 0.0);
    }
}
