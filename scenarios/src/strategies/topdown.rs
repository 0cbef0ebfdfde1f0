//! The planned top-down grasp (Robotiq 2F-85 and Barrett BH8) and single-object picking.
//!
//! The model a user can replace: the fingers sweep a box below the TCP, `opening` long along
//! the closing axis (TCP x), `2 half_width` across it, from the TCP down to `reach_below`
//! under it. An object is swept in when its centre lies inside that box grown by its own
//! half extents across and along; a plan predicts `p` when exactly `p` objects are in it.
//!
//! To pick p objects the planner looks at the top layer (objects whose top is within half an
//! object of the highest top), takes each of them as a seed with its p - 1 nearest neighbours
//! in the plane, lays the closing axis along their principal direction, and keeps the
//! candidate whose set spans the least, fits the opening and sweeps in exactly p. The TCP
//! goes to the set's centre in the plane, 0.3 half-heights above the set's mean centre (the
//! fingertips then stop short of the layer below), never lower than the fingertips allow
//! above the floor.

use engine::Vec3;
use glam::Vec2;

use super::{GraspPlan, HandEnvelope, Observation, ObservedObject, Strategy};
use crate::trial::Scenario;

/// clearance each side of the set when opening [m]
const CLEARANCE: f32 = 0.012;

#[derive(Clone, Debug, Default)]
pub struct TopDown;

#[derive(Clone, Debug, Default)]
pub struct SinglePick;

/// The benchmark authors' Barrett routine (HANDS.md) as a strategy: the planned place, depth
/// and opening for the target (as `TopDown`, or `SinglePick` for p = 1), then the seeded
/// stochastic finger steps (`hands::SteppingRoutine`) instead of a force-capped close.
///
/// Departure: the lab's hard-coded pre-grasp spreads the fingers 120 degrees (the real hand's
/// total spread; fingers 1, 2 and 3 then stand 120 degrees apart, 60 degrees of this model's
/// joint). The planner's hand envelope is that of spread 0 (fingers 1 and 2 beside each other
/// facing finger 3), and a tripod placed by it picked 1 cube in 20, so the routine runs at
/// spread 0 here; `BARRETT_PAPER_SPREAD` is the place to change that once the envelope knows
/// the tripod.
#[derive(Clone, Debug, Default)]
pub struct BarrettPaper;

/// the spread of fingers 1 and 2 the routine closes with [rad]
pub const BARRETT_PAPER_SPREAD: f32 = 0.0;

impl Strategy for BarrettPaper {
    fn name(&self) -> &'static str {
        "barrett_paper"
    }

    fn unsuitable(&self, hand: &HandEnvelope, _scenario: Scenario) -> Option<String> {
        (hand.hand != "barrett_bh8").then(|| format!("barrett_paper is the lab's routine for barrett_bh8, not {}", hand.hand))
    }

    fn plan(&self, observation: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan> {
        best_plan(observation, hand, p.max(1)).map(|mut plan| {
            plan.regrasp = false;
            plan.spread = BARRETT_PAPER_SPREAD;
            plan.stepping = true;
            plan
        })
    }
}

fn top_layer(obs: &Observation) -> Vec<usize> {
    let Some(highest) = obs.objects.iter().map(|o| o.top()).reduce(f32::max) else { return Vec::new() };
    let mut layer: Vec<usize> = (0..obs.objects.len()).filter(|&i| obs.objects[i].top() > highest - obs.objects[i].half_extents.z).collect();
    // highest first, index as the tie-break so the order is fixed
    layer.sort_by(|&a, &b| obs.objects[b].top().total_cmp(&obs.objects[a].top()).then(a.cmp(&b)));
    layer
}

/// Objects inside the swept box of a grasp at (centre, yaw, opening).
fn swept(obs: &Observation, hand: &HandEnvelope, centre: Vec3, yaw: f32, opening: f32) -> u32 {
    let axis = Vec2::new(yaw.cos(), yaw.sin());
    let across = Vec2::new(-axis.y, axis.x);
    obs.objects
        .iter()
        .filter(|o| {
            let d = (o.position - centre).truncate();
            let r = o.half_extents.truncate().length() * 0.5 + 0.5 * o.half_extents.x.min(o.half_extents.y);
            let along = d.dot(axis).abs() <= 0.5 * opening - 0.3 * r;
            let side = d.dot(across).abs() <= hand.half_width + r;
            let height = o.position.z <= centre.z + o.half_extents.z && o.position.z + o.half_extents.z >= centre.z - hand.reach_below;
            along && side && height
        })
        .count() as u32
}

/// How far the open fingers at (centre, yaw, opening) reach past the bin's inner floor, in x
/// and y: negative past the low wall, positive past the high one, zero when clear [m].
fn wall_overshoot(obs: &Observation, hand: &HandEnvelope, centre: Vec2, yaw: f32, opening: f32) -> Vec2 {
    let axis = Vec2::new(yaw.cos(), yaw.sin());
    let across = Vec2::new(-axis.y, axis.x);
    let reach = 0.5 * opening + hand.outer_reach;
    let half_width = hand.outer_half_width;
    let corners =
        [axis * reach + across * half_width, axis * reach - across * half_width, -axis * reach + across * half_width, -axis * reach - across * half_width];
    let (mut low, mut high) = (Vec2::ZERO, Vec2::ZERO);
    for c in corners {
        let q = centre + c;
        low = low.min(q - obs.floor_min);
        high = high.max(q - obs.floor_max);
    }
    Vec2::new(if high.x > 0.0 { high.x } else { low.x }, if high.y > 0.0 { high.y } else { low.y })
}

/// Whether the open fingers at (centre, yaw, opening) stay inside the bin's inner floor.
fn clear_of_walls(obs: &Observation, hand: &HandEnvelope, centre: Vec2, yaw: f32, opening: f32) -> bool {
    wall_overshoot(obs, hand, centre, yaw, opening) == Vec2::ZERO
}

/// How many objects outside the closing box stand under the open fingers at (centre, yaw,
/// opening), TCP at `centre`: the fingers would land on them while descending. The fingers'
/// underside rises linearly by `outer_rise` over `outer_reach` from the fingertips out.
fn under_fingers(obs: &Observation, hand: &HandEnvelope, centre: Vec3, yaw: f32, opening: f32) -> u32 {
    let axis = Vec2::new(yaw.cos(), yaw.sin());
    let across = Vec2::new(-axis.y, axis.x);
    let lowest = centre.z - hand.reach_below;
    let inner = 0.5 * opening;
    obs.objects
        .iter()
        .filter(|o| {
            let d = (o.position - centre).truncate();
            let r_along = (o.half_extents.x * axis.x).abs() + (o.half_extents.y * axis.y).abs();
            let r_across = (o.half_extents.x * across.x).abs() + (o.half_extents.y * across.y).abs();
            let along = d.dot(axis).abs();
            let near = (along - r_along).max(inner);
            let in_zone = along > inner && near < inner + hand.outer_reach;
            let side = d.dot(across).abs() < hand.outer_half_width + r_across;
            let underside = lowest + hand.outer_rise * (near - inner) / hand.outer_reach;
            in_zone && side && o.top() > underside
        })
        .count() as u32
}

/// A grasp centred on `set`, or none when it does not fit the hand; `turn` turns the closing
/// axis from the set's principal direction [rad].
fn grasp_of(obs: &Observation, hand: &HandEnvelope, set: &[&ObservedObject], p: u32, turn: f32) -> Option<(GraspPlan, f32)> {
    let n = set.len() as f32;
    let centre2 = set.iter().map(|o| o.position.truncate()).sum::<Vec2>() / n;
    // principal direction of the set in the plane (for one object: its longer side)
    let yaw = if set.len() == 1 {
        let o = set[0];
        if o.half_extents.x <= o.half_extents.y {
            0.0
        } else {
            std::f32::consts::FRAC_PI_2
        }
    } else {
        let (mut sxx, mut sxy, mut syy) = (0.0f32, 0.0f32, 0.0f32);
        for o in set {
            let d = o.position.truncate() - centre2;
            sxx += d.x * d.x;
            sxy += d.x * d.y;
            syy += d.y * d.y;
        }
        0.5 * (2.0 * sxy).atan2(sxx - syy)
    };
    let yaw = yaw + turn;
    let axis = Vec2::new(yaw.cos(), yaw.sin());
    // extent along the closing axis, objects' own size included
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for o in set {
        let c = (o.position.truncate() - centre2).dot(axis);
        let r = (o.half_extents.x * axis.x).abs() + (o.half_extents.y * axis.y).abs();
        lo = lo.min(c - r);
        hi = hi.max(c + r);
    }
    let span = hi - lo;
    let mut centre2 = centre2 + axis * 0.5 * (lo + hi);
    let opening = (span + 2.0 * CLEARANCE).min(hand.max_opening);
    // fingers that would strike a wall: move the grasp away from it, by at most the slack
    // the opening leaves around the set (then the set still fits between the fingers)
    let overshoot = wall_overshoot(obs, hand, centre2, yaw, opening);
    let slack = (0.5 * (opening - span)).max(0.0);
    centre2 -= overshoot.clamp(Vec2::splat(-slack), Vec2::splat(slack));
    // a set wider than the hand: the widest grasp over its middle, judged infeasible below
    let too_wide = span > hand.max_opening - 0.004;
    // touch a little above the mean centre height, so the fingertips stop short of the layer
    // below, and never lower than the fingertips allow above the floor
    let z = set.iter().map(|o| o.position.z + 0.3 * o.half_extents.z).sum::<f32>() / n + hand.contact_below;
    let z = z.max(hand.reach_below + 0.004);
    let position = Vec3::new(centre2.x, centre2.y, z);
    let predicted = swept(obs, hand, position, yaw, opening);
    let walls_ok = clear_of_walls(obs, hand, centre2, yaw, opening);
    let fingers_clear = under_fingers(obs, hand, position, yaw, opening) == 0;
    let plan = GraspPlan {
        feasible: predicted == p && !too_wide && walls_ok && fingers_clear,
        predicted,
        position,
        yaw,
        opening,
        force: hand.grip_force,
        regrasp: hand.can_regrasp && p > 1,
        preshape: 0.0,
        spread: 0.0,
        stepping: false,
        drag: 0.0,
    };
    Some((plan, span))
}

/// how near an earlier miss a grasp counts as the same grasp again [m]
pub(super) const MISS_RADIUS: f32 = 0.01;

/// How a plan ranks among candidates, best highest: not where an earlier round missed, then
/// feasible, then clear of the walls, then with nothing under its fingers.
fn rank(obs: &Observation, hand: &HandEnvelope, plan: &GraspPlan) -> (bool, bool, bool, bool) {
    let at = plan.position.truncate();
    (
        !obs.missed.iter().any(|m| m.distance(at) < MISS_RADIUS),
        plan.feasible,
        clear_of_walls(obs, hand, at, plan.yaw, plan.opening),
        under_fingers(obs, hand, plan.position, plan.yaw, plan.opening) == 0,
    )
}

/// The best plan over seeds: feasible first, then clear of the walls, then the tightest span.
fn best_plan(obs: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan> {
    let layer = top_layer(obs);
    let mut best: Option<(GraspPlan, f32)> = None;
    for &seed in &layer {
        let s = &obs.objects[seed];
        // the seed and its p - 1 nearest neighbours among all objects not far below it
        let mut others: Vec<usize> = (0..obs.objects.len()).filter(|&j| j != seed && obs.objects[j].top() > s.top() - 2.0 * s.half_extents.z).collect();
        others.sort_by(|&a, &b| {
            let da = (obs.objects[a].position - s.position).truncate().length_squared();
            let db = (obs.objects[b].position - s.position).truncate().length_squared();
            da.total_cmp(&db).then(a.cmp(&b))
        });
        if others.len() + 1 < p as usize {
            continue;
        }
        let set: Vec<&ObservedObject> = std::iter::once(seed).chain(others.into_iter().take(p as usize - 1)).map(|i| &obs.objects[i]).collect();
        // the set's principal direction, and across it
        for turn in [0.0, std::f32::consts::FRAC_PI_2] {
            let Some((plan, span)) = grasp_of(obs, hand, &set, p, turn) else { continue };
            let better = match &best {
                None => true,
                // then the tightest
                Some((b, bspan)) => {
                    let (mine, theirs) = (rank(obs, hand, &plan), rank(obs, hand, b));
                    mine > theirs || (mine == theirs && span < *bspan)
                }
            };
            if better {
                best = Some((plan, span));
            }
        }
    }
    best.map(|(plan, _)| plan)
}

impl Strategy for TopDown {
    fn name(&self) -> &'static str {
        "topdown"
    }

    fn unsuitable(&self, hand: &HandEnvelope, _scenario: Scenario) -> Option<String> {
        (hand.hand == "softhand2").then(|| "the top-down multi-object grasp is for robotiq_2f85 and barrett_bh8".to_string())
    }

    fn plan(&self, observation: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan> {
        best_plan(observation, hand, p.max(1))
    }
}

impl Strategy for SinglePick {
    fn name(&self) -> &'static str {
        "sop"
    }

    fn unsuitable(&self, hand: &HandEnvelope, scenario: Scenario) -> Option<String> {
        (hand.hand == "softhand2").then(|| super::ClusterDrag.unsuitable(hand, scenario)).flatten()
    }

    /// The top-down pick of one object; the SoftHand-2 picks one by its cluster-and-drag grasp.
    fn plan(&self, observation: &Observation, hand: &HandEnvelope, _p: u32) -> Option<GraspPlan> {
        if hand.hand == "softhand2" {
            return super::ClusterDrag.plan(observation, hand, 1);
        }
        best_plan(observation, hand, 1).map(|mut plan| {
            plan.regrasp = false;
            plan
        })
    }
}
