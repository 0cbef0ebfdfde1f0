//! The SoftHand-2's pushes (SPEC 6: when no cluster is feasible, "take the K objects nearest
//! one another and push them together in three moves"). The hand closes into a fist, comes
//! down behind an object, and pushes it with the fronts of its curled fingers along the
//! direction they point.
//!
//! A push is planned on the observation alone: the fist must come down on no object, sweep
//! no object but the pushed one on its way, and stay clear of the walls; the pushed object is
//! predicted to stop against the fist where the stroke ends. A set of pushes is kept when the
//! scene it predicts has a feasible grasp. The round looks again after pushing and plans the
//! grasp from what it sees, so the prediction only has to choose pushes worth making.
//!
//! Fist figures from the forward kinematics (`probe softhand --mode fk --links`),
//! TCP frame, fingers along +y: the curled fingers' fronts lie 45-54 mm ahead of the TCP from
//! 20 mm below it to 45 mm above; below 10 mm above the TCP the links span x -0.038..0.034 m
//! and y -0.054..0.054 m; the palm, 32 mm above the TCP, spans x -0.045..0.039 m and
//! y -0.063..0.037 m.

use engine::Vec3;
use glam::Vec2;

use super::{clusters, grasp, spread_of, to_tcp, to_world, wall_overshoot};
use crate::strategies::{GraspPlan, HandEnvelope, Observation, ObservedObject, Push, Pushes};

/// How far ahead of the TCP the fist's front is [m].
const FRONT: f32 = 0.054;
/// What of the fist reaches below the top of a 35 mm object while it pushes, TCP frame, with
/// 4 mm to spare [m].
const FIST: (Vec2, Vec2) = (Vec2::new(-0.042, -0.058), Vec2::new(0.038, 0.058));
/// The whole closed hand, palm included, seen from above (the walls are taller than the
/// hand is above the floor) [m].
const OUTLINE: (Vec2, Vec2) = (Vec2::new(-0.048, -0.066), Vec2::new(0.042, 0.058));
/// The TCP's height above the pushed object's underside: the fist's lowest point 4 mm above
/// the floor [m].
const PUSH_HEIGHT: f32 = 0.025;
/// How far behind the pushed object the fist comes down [m].
const CLEARANCE: f32 = 0.01;
/// The gap a push leaves between the pushed object and the one it is pushed to [m].
const GAP: f32 = 0.004;
/// A push shorter than this is not worth making [m].
const SHORTEST: f32 = 0.005;
/// How many of the tightest clusters `gather` tries.
const CLUSTERS_TRIED: usize = 8;

/// Pushes for a cluster of `k` (the tightest first) towards one of its members, up to three,
/// and the grasp they make feasible (reported not feasible: it is not, as the objects lie).
pub(super) fn gather(obs: &Observation, hand: &HandEnvelope, k: u32) -> Option<GraspPlan> {
    let mut sets = clusters(&obs.objects, k as usize);
    sets.sort_by(|a, b| spread_of(obs, a).total_cmp(&spread_of(obs, b)));
    let middle = 0.5 * (obs.floor_min + obs.floor_max);
    for set in sets.iter().take(CLUSTERS_TRIED) {
        // towards the member nearest the bin's middle first: there is room there for the hand
        let mut anchors = set.clone();
        anchors.sort_by(|&a, &b| flat(&obs.objects[a]).distance(middle).total_cmp(&flat(&obs.objects[b]).distance(middle)));
        for &anchor in &anchors {
            if let Some(plan) = gather_to(obs, hand, set, anchor, k) {
                return Some(plan);
            }
        }
    }
    None
}

fn gather_to(obs: &Observation, hand: &HandEnvelope, set: &[usize], anchor: usize, k: u32) -> Option<GraspPlan> {
    let mut after = obs.clone();
    let mut pushes = Pushes::NONE;
    let mut others: Vec<usize> = set.iter().copied().filter(|&i| i != anchor).collect();
    let to = flat(&obs.objects[anchor]);
    others.sort_by(|&a, &b| flat(&obs.objects[a]).distance(to).total_cmp(&flat(&obs.objects[b]).distance(to)));
    for i in others {
        let (a, b) = (&after.objects[anchor], &after.objects[i]);
        let along = (flat(a) - flat(b)).normalize_or_zero();
        let goal = flat(a) - along * (a.reach_along(along) + b.reach_along(along) + GAP);
        if goal.distance(flat(b)) < SHORTEST {
            continue;
        }
        pushes.add(stroke(&after, i, goal)?)?;
        move_to(&mut after.objects[i], goal);
    }
    // the grasp of the scene the pushes leave, when it is feasible, with the pushes attached
    let plan = grasp(&after, hand, k).filter(|plan| plan.feasible && !pushes.is_empty())?;
    Some(GraspPlan { feasible: false, pushes, ..plan })
}

/// The push that moves object `i` to `goal` along the line between them, if the fist can
/// come down behind it and push it there touching nothing else.
fn stroke(obs: &Observation, i: usize, goal: Vec2) -> Option<Push> {
    let object = &obs.objects[i];
    let from_object = flat(object);
    let along = (goal - from_object).normalize_or_zero();
    if along == Vec2::ZERO {
        return None;
    }
    let reach = object.reach_along(along);
    let start = from_object - along * (reach + FRONT + CLEARANCE);
    let end = goal - along * (reach + FRONT);
    // the TCP's y, along the fingers, points the way it pushes
    let yaw = along.y.atan2(along.x);
    let length = start.distance(end);
    let (lo, hi) = FIST;
    let swept_hi = Vec2::new(hi.x, hi.y + length);
    let clear = obs.objects.iter().enumerate().filter(|&(j, _)| j != i).all(|(_, other)| {
        let at = to_tcp(start, yaw, flat(other));
        let half = Vec2::new(other.reach_along(tcp_x(yaw)), other.reach_along(along));
        (at + half).cmple(lo).any() || (at - half).cmpge(swept_hi).any()
    });
    let inside = [start, end].into_iter().all(|tcp| wall_overshoot(obs, OUTLINE, tcp, yaw) == 0.0);
    let z = object.position.z - object.half_extents.z + PUSH_HEIGHT;
    (clear && inside).then(|| Push { from: start.extend(z), to: end.extend(z), yaw, press: false })
}

/// The TCP frame's x axis in the world plane for fingers pointing at `yaw`.
fn tcp_x(yaw: f32) -> Vec2 {
    to_world(Vec2::ZERO, yaw, Vec2::X)
}

fn flat(o: &ObservedObject) -> Vec2 {
    o.position.truncate()
}

fn move_to(o: &mut ObservedObject, to: Vec2) {
    o.position = Vec3::new(to.x, to.y, o.position.z);
}

#[cfg(test)]
mod tests {
    use super::super::tests::{cube, softhand};
    use super::*;
    use crate::strategies::Strategy;

    /// a floor of 0.6 x 0.4 m
    fn wide(objects: Vec<ObservedObject>) -> Observation {
        Observation {
            objects,
            floor_min: Vec2::new(-0.3, -0.2),
            floor_max: Vec2::new(0.3, 0.2),
            rim: 0.1,
            kind: crate::strategies::ObservationKind::Poses,
            missed: vec![],
            tcp_yaw: 0.0,
        }
    }

    #[test]
    fn two_cubes_far_apart_on_a_wide_floor_are_pushed_together_from_behind() {
        let obs = wide(vec![cube(-0.15, 0.0), cube(0.1, 0.0)]);
        let plan = super::super::ClusterDrag.plan(&obs, &softhand(), 2).unwrap();
        assert!(!plan.feasible, "not feasible as they lie: {plan:?}");
        assert_eq!(plan.pushes.len(), 1, "{plan:?}");
        let push = plan.pushes.as_slice()[0];
        // towards the cube nearer the middle: the one at x = -0.15 goes, pushed along +x
        assert!((push.yaw).abs() < 1e-4, "{push:?}");
        assert!(push.from.x < -0.15 - 0.0175 - FRONT, "the fist comes down behind it: {push:?}");
        // its front stops where the pushed cube touches the other, less the gap
        let front = push.to.x + FRONT;
        assert!((front - (0.1 - 0.035 - GAP - 0.0175)).abs() < 1e-4, "{push:?}");
        assert!((push.from.y).abs() < 1e-6 && (push.from.z - PUSH_HEIGHT).abs() < 1e-6, "{push:?}");
        // the grasp is planned over the pair as the push leaves it
        assert!(plan.position.x > 0.0 && plan.position.x < 0.15, "{plan:?}");
    }

    #[test]
    fn a_push_is_not_made_through_another_object_or_into_a_wall() {
        let blocked = wide(vec![cube(-0.15, 0.0), cube(0.1, 0.0), cube(-0.05, 0.03)]);
        assert!(stroke(&blocked, 0, Vec2::new(0.06, 0.0)).is_none());
        let clear = wide(vec![cube(-0.15, 0.0), cube(0.1, 0.0), cube(-0.05, 0.09)]);
        assert!(stroke(&clear, 0, Vec2::new(0.06, 0.0)).is_some());
        // in the default bin the hand behind a cube 0.03 m from the wall would stand in it
        let mut walled = wide(vec![cube(-0.12, 0.0), cube(0.12, 0.0)]);
        (walled.floor_min, walled.floor_max) = (Vec2::new(-0.15, -0.1), Vec2::new(0.15, 0.1));
        assert!(stroke(&walled, 0, Vec2::new(0.08, 0.0)).is_none());
        let plan = super::super::ClusterDrag.plan(&walled, &softhand(), 2).unwrap();
        assert!(!plan.feasible && plan.pushes.is_empty(), "{plan:?}");
    }
}
