//! The SoftHand-2 baseline of SPEC section 6: cluster, (push,) drag and close.
//!
//! The hand comes down parallel to the table, its palm a few centimetres above the floor,
//! already `PRECLOSE` into its close (the fingers curled part-way down, the thumb swung in
//! front of the palm), so that its footprint is 0.08 x 0.2 m instead of the open hand's
//! 0.11 x 0.24 m. Closing, the fingers curl down and rake back towards the palm whatever lies
//! under them, and the thumb comes in from the wrist side: objects under the hand end up
//! squeezed between the thumb and the fingers (the way a person sweeps crumbs together).
//! Once the thumb is down the hand moves `DRAG` along its fingers while it closes, so the
//! thumb pushes the objects into the fingers. Objects that roll (balls, lying cylinders,
//! ellipsoids) are caged instead of raked, since a ball pushed along the floor rolls ahead of
//! the fingertips: over them the TCP stays at their top and the pre-closed fingertips arrive
//! clear of the floor, so that the closing fingers come down around them (`cage_height`).
//!
//! So the model a user can replace is a pair of rectangles in the TCP frame (fingers along +y,
//! the thumb at -y), `SWEEP`: the hand's footprint rectangle of the SPEC. It takes every object
//! whose centre lies in it, touches any other object whose footprint reaches more than
//! `TOUCH_MARGIN` short of its centre into it, and the hand's `FOOTPRINT` must stay clear of
//! the bin's walls (the walls are taller than the hand is above the floor).
//!
//! To take `k` objects the planner clusters the objects in the plane into groups of `k`
//! (each object with its `k - 1` nearest: the greedy form of constrained k-means), and for
//! each cluster tries the hand's yaw in 15 degree steps and the TCP slid along the fingers
//! (when none of those clears the walls, slid further, so that the fingers rake a cluster
//! of objects that do not roll back from the wall it lies by, `RAKES`);
//! a plan is feasible when the sweep covers exactly the cluster and touches no other object
//! (SPEC) and the footprint is clear of the walls. When no plan is feasible and `k` > 1, it
//! pushes the tightest cluster it can together, up to three pushes with the closed hand
//! (`pushes`), when the scene they leave has a feasible grasp; the round looks again after
//! them. Otherwise it returns the best infeasible plan (walls clear, then the right count,
//! then the most room to the nearest other object), so that a protocol round can still try.
//! In the default 0.30 x 0.20 m bin the closed hand, 0.09 x 0.12 m, seldom finds room to push
//! (walls behind the pushed object, or neighbours in its path); on larger floors it does.
//!
//! Figures from the hand's forward kinematics with the shipped `data/hands/softhand2.toml`
//! (`probe softhand --mode fk` prints them, `--s1 0.35` at the pre-close): open, the
//! fingertips reach 0.12 m along +y and the thumb tip 0.09 m along -y and 0.05 m along +x;
//! pre-closed, the links span x -0.038..0.035 m and y -0.093..0.106 m, and the fingertips
//! and the thumb tip hang 14-28 mm below the TCP (they meet the floor as the hand arrives and
//! give); closed on nothing, the fingertips and the thumb meet about the TCP.

use engine::Vec3;
use glam::Vec2;

use super::{GraspPlan, HandEnvelope, Observation, ObservedObject, OpensBy, Pushes, Strategy};
use crate::trial::Scenario;

mod pushes;

/// What the closing hand takes, TCP frame: object centres in either rectangle (min corner,
/// max corner) [m]: under the fingers, out to where they come down (with the drag), and the
/// thumb's path from the wrist side. From traces with `probe softhand --trace`:
/// with the thumb's path left out, 11 of 40 single picks on 6 cubes took a second cube.
const SWEEP: [(Vec2, Vec2); 2] = [(Vec2::new(-0.035, -0.04), Vec2::new(0.03, 0.12)), (Vec2::new(-0.015, -0.10), Vec2::new(0.065, -0.03))];
/// An object whose centre is this near the sweep touches the hand: its footprint reaches
/// 7.5 mm into the sweep for a 35 mm cube [m]. [assumption] Over 180 single picks on 6-cube
/// surfaces (`probe picks`, pre-close 0.3) the margin changed the picks'
/// success by at most 2 (164-166 of 180) but much what the planner judges feasible: 147 of
/// 180 with none (143 of them held one), 63 with 0.01 m (62), 32 with 0.0175 m (32).
const TOUCH_MARGIN: f32 = 0.01;
/// The pre-closed hand seen from above, TCP frame: its links' span with 2-3 mm to spare [m].
const FOOTPRINT: (Vec2, Vec2) = (Vec2::new(-0.04, -0.095), Vec2::new(0.038, 0.109));
/// How far into its close (the first synergy) the hand is while it approaches. [assumption]
/// Over those 180 picks, each with its own footprint for the walls: 110 held one at 0 (the
/// open hand), 159 at 0.25, 164 at 0.3, 168 at 0.35, 167 at 0.4.
const PRECLOSE: f32 = 0.35;
/// Where along the fingers (TCP y) a cluster's centre may sit: at the pinch, or further out
/// under the fingers, which rake it back [m].
const SLIDES: [f32; 4] = [0.0, 0.02, 0.04, 0.06];
/// Slides further out under the fingers, for a cluster by a wall: the fingertips come down
/// between it and the wall, and the closing fingers rake it back to the thumb, away from the
/// wall. Tried only when no plan at `SLIDES` clears the walls (over a cluster or near it, the
/// hand's 0.2 m length strikes a wall wherever the cluster lies within about 0.1 m of one
/// along the fingers), and not for objects that roll. Once the clear objects are gone, that is
/// what an APT trial meets: `data/sweeps/baselines_apt.toml`'s cube cells on the default
/// 12-cube surfaces took 7.45 rounds on average at N_target 5 instead of 13.45 (none at the
/// round limit instead of 2 of 20) and held ten in 14 of 20 trials at N_target 10 instead of 2
/// (26.2 rounds instead of 34.45); single picks, and every cell of
/// `data/sweeps/medium_opo.toml`, unchanged [m].
const RAKES: [f32; 2] = [0.075, 0.09];
/// The hand's yaws a plan tries, evenly over the turn: at pre-close 0.3, 24 held one in 165
/// of the 180 picks, 12 in 162.
const YAWS: usize = 24;
/// How far the hand moves along its fingers while closing, starting `DRAG_AFTER` into the
/// close (`protocols::opo_round`): the thumb, down by then, pushes the objects into the
/// curling fingers. [assumption] chosen with `probe softhand` (single cubes, 3 on
/// the floor, 40 scenes: no drag 21, 0.03 m 28, 0.05-0.07 m 31, best started early; with the
/// pre-close, no drag held one in 122 of the 180 picks) [m]
pub const DRAG: f32 = 0.06;
/// [s]
pub const DRAG_AFTER: f64 = 0.3;
/// The TCP's height above the floor at least: the palm then clears 35 mm objects and the
/// curling fingertips reach the floor [m].
const LOWEST_TCP: f32 = 0.02;
/// The TCP's height above the floor at least over objects that roll (`ObservedObject::rounded`):
/// the pre-closed fingertips, which hang down to 28 mm below the TCP (`probe softhand --mode fk
/// --s1 0.35`), then arrive 2 mm clear of the floor [m]. See `cage_height`.
const CAGE_TCP: f32 = 0.03;

/// The TCP's lowest height over a cluster of objects that roll: `CAGE_TCP`, and no lower than
/// the cluster's top, so that the fingers, whose tips meet at the TCP when the hand closes on
/// nothing, come down around the objects and close under their widest section (a cage) rather
/// than landing on the floor beside them and raking them: a ball raked along the floor rolls
/// ahead of the fingertips and out past the thumb [m]. Single picks on the default 12-object
/// surface, 40 trials, the probes' seeds and the tests' (`probe trial softhand2 OBJECT surface
/// opo 1 40`, `--seeds test`), from the TCP at `LOWEST_TCP`: spheres 10 and 15 to 30 and 29,
/// ellipsoids 11 and 9 to 27 and 24, cylinders 23 and 29 to 33 and 32. With `CAGE_TCP` alone
/// (below a 35 mm ball's top): spheres 24 and 27, cylinders 29 and 30. Cubes, kept raking, would
/// lose 4 of 40 at `CAGE_TCP`; cones, 15 mm high, hold at neither height.
fn cage_height(obs: &Observation, set: &[usize]) -> f32 {
    set.iter().map(|&i| obs.objects[i].top()).fold(CAGE_TCP, f32::max)
}

#[derive(Clone, Debug, Default)]
pub struct ClusterDrag;

impl Strategy for ClusterDrag {
    fn name(&self) -> &'static str {
        "cluster_drag"
    }

    fn unsuitable(&self, hand: &HandEnvelope, scenario: Scenario) -> Option<String> {
        if hand.opens_by != OpensBy::Synergies {
            return Some(format!("cluster_drag is for a hand that pre-shapes by synergies (softhand2), not {}", hand.name));
        }
        (!hand.baseline_supports(scenario)).then(|| {
            let only: Vec<&str> = Scenario::ALL.into_iter().filter(|&s| hand.baseline_supports(s)).map(Scenario::name).collect();
            format!("the {} baseline (cluster, push and drag, SPEC section 6) is for the {} scenario only", hand.name, only.join(" and "))
        })
    }

    fn plan(&self, obs: &Observation, hand: &HandEnvelope, k: u32) -> Option<GraspPlan> {
        let best = grasp(obs, hand, k)?;
        if best.feasible || k < 2 {
            return Some(best);
        }
        Some(pushes::gather(obs, hand, k).unwrap_or(best))
    }
}

/// The best grasp of `k` as the objects lie (no pushes).
fn grasp(obs: &Observation, hand: &HandEnvelope, k: u32) -> Option<GraspPlan> {
    let k = k.max(1) as usize;
    if obs.objects.len() < k {
        return None;
    }
    let sets = clusters(&obs.objects, k);
    let mut best: Option<(Rank, GraspPlan)> = None;
    for set in &sets {
        try_slides(obs, hand, set, &SLIDES, &mut best);
    }
    // the far slides only when no plan at the near ones clears the walls, and not for objects
    // that roll: caged, not raked, they would roll ahead of the fingertips
    if !best.as_ref().is_some_and(|(rank, _)| clears_walls(rank)) {
        for set in sets.iter().filter(|set| !rolls(obs, set)) {
            try_slides(obs, hand, set, &RAKES, &mut best);
        }
    }
    best.map(|(_, plan)| plan)
}

/// Ranks the plans for `set` at every yaw and each of `slides` into `best`.
fn try_slides(obs: &Observation, hand: &HandEnvelope, set: &[usize], slides: &[f32], best: &mut Option<(Rank, GraspPlan)>) {
    let k = set.len() as u32;
    let centre = set.iter().map(|&i| obs.objects[i].position).sum::<Vec3>() / k as f32;
    let lowest = if rolls(obs, set) { cage_height(obs, set) } else { LOWEST_TCP };
    let spread = spread_of(obs, set);
    for step in 0..YAWS {
        // the direction the fingers point, world frame
        let yaw = step as f32 * std::f32::consts::TAU / YAWS as f32;
        for &slide in slides {
            let (plan, walls) = plan_at(obs, hand, centre, yaw, slide, k, lowest);
            let room = room_around(obs, set, plan.position.truncate(), yaw);
            let rank = rank(obs, hand, &plan, walls, room, spread, k);
            if best.as_ref().is_none_or(|(b, _)| rank > *b) {
                *best = Some((rank, plan));
            }
        }
    }
}

/// Whether any of `set` rolls (`ObservedObject::rounded`).
fn rolls(obs: &Observation, set: &[usize]) -> bool {
    set.iter().any(|&i| obs.objects[i].rounded)
}

/// How far the farthest of `set` lies from their centre in the plane [m].
fn spread_of(obs: &Observation, set: &[usize]) -> f32 {
    let centre = set.iter().map(|&i| obs.objects[i].position.truncate()).sum::<Vec2>() / set.len() as f32;
    set.iter().map(|&i| obs.objects[i].position.truncate().distance(centre)).fold(0.0, f32::max)
}

/// Best highest: not where a round missed, feasible, walls clear, predicted count nearest k,
/// the most room between the sweep and the nearest other object (to 0.1 mm), the tightest
/// cluster, then the yaw the wrist turns to soonest from where it stands (to 0.1 mrad; ties
/// keep the first: the smallest slide, the first yaw). Room as a distance rather than a count
/// of objects within `TOUCH_MARGIN`: over the 180 single picks of `probe picks`, 175 held one
/// (168 with the count first). Without the turn, the room (0.05 m and more count alike) and
/// the spread tie over most yaws of a cluster with room around it, and the first, fingers
/// along +x, turned the wrist a quarter turn from home whatever the cluster.
type Rank = (bool, bool, bool, i32, i32, i32, i32);

fn rank(obs: &Observation, hand: &HandEnvelope, plan: &GraspPlan, walls: bool, room: f32, spread: f32, k: u32) -> Rank {
    let missed = obs.missed_at(plan.position.truncate());
    let off = -(plan.predicted as i32 - k as i32).abs();
    let turn = hand.turn_to(plan.yaw, obs.tcp_yaw);
    (!missed, plan.feasible, walls, off, (room * 1e4) as i32, -(spread * 1e4) as i32, -(turn * 1e4) as i32)
}

/// Whether a plan so ranked clears the walls.
fn clears_walls(rank: &Rank) -> bool {
    rank.2
}

/// How far the nearest object outside `set` stands from the sweep at (tcp, yaw): its centre's
/// distance from the nearer rectangle, negative inside [m]; 0.05 and more count alike.
fn room_around(obs: &Observation, set: &[usize], tcp: Vec2, yaw: f32) -> f32 {
    obs.objects
        .iter()
        .enumerate()
        .filter(|(i, _)| !set.contains(i))
        .map(|(_, o)| {
            beyond_sweep(to_tcp(tcp, yaw, o.position.truncate()))
                .iter()
                .map(|b| if b.max_element() > 0.0 { b.max(Vec2::ZERO).length() } else { b.max_element() })
                .fold(f32::INFINITY, f32::min)
        })
        .fold(0.05, f32::min)
}

/// How far a point of the TCP frame lies beyond each rectangle of the sweep, along x and y
/// (negative inside) [m].
fn beyond_sweep(p: Vec2) -> [Vec2; 2] {
    SWEEP.map(|(lo, hi)| (lo - p).max(p - hi))
}

/// The clusters of k: each object with its k - 1 nearest in the plane, each set once.
fn clusters(objects: &[ObservedObject], k: usize) -> Vec<Vec<usize>> {
    let mut sets: Vec<Vec<usize>> = Vec::new();
    for seed in 0..objects.len() {
        let at = objects[seed].position.truncate();
        let mut order: Vec<usize> = (0..objects.len()).collect();
        order.sort_by(|&a, &b| {
            let (da, db) = (objects[a].position.truncate().distance_squared(at), objects[b].position.truncate().distance_squared(at));
            da.total_cmp(&db).then(a.cmp(&b))
        });
        let mut set: Vec<usize> = order.into_iter().take(k).collect();
        set.sort_unstable();
        if !sets.contains(&set) {
            sets.push(set);
        }
    }
    sets
}

/// A point of the TCP frame at (tcp, fingers' yaw) in the world plane.
fn to_world(tcp: Vec2, yaw: f32, p: Vec2) -> Vec2 {
    // the TCP's y is along the fingers: the TCP frame is turned by yaw - 90 degrees
    let (s, c) = (yaw - std::f32::consts::FRAC_PI_2).sin_cos();
    tcp + Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y)
}

fn to_tcp(tcp: Vec2, yaw: f32, p: Vec2) -> Vec2 {
    let (s, c) = (yaw - std::f32::consts::FRAC_PI_2).sin_cos();
    let d = p - tcp;
    Vec2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
}

/// How far a rectangle of the TCP frame (min corner, max corner), the TCP at (tcp, fingers'
/// yaw), reaches past the bin's inner floor [m], 0 when clear.
fn wall_overshoot(obs: &Observation, (lo, hi): (Vec2, Vec2), tcp: Vec2, yaw: f32) -> f32 {
    [Vec2::new(lo.x, lo.y), Vec2::new(lo.x, hi.y), Vec2::new(hi.x, lo.y), Vec2::new(hi.x, hi.y)]
        .into_iter()
        .map(|c| {
            let q = to_world(tcp, yaw, c);
            (obs.floor_min - q).max(q - obs.floor_max).max(Vec2::ZERO).length()
        })
        .fold(0.0, f32::max)
}

/// The plan with the cluster's centre `slide` out along the fingers from the pinch, the TCP
/// no lower than `lowest` above the floor, and whether the hand clears the walls.
fn plan_at(obs: &Observation, hand: &HandEnvelope, centre: Vec3, yaw: f32, slide: f32, k: u32, lowest: f32) -> (GraspPlan, bool) {
    let along = Vec2::new(yaw.cos(), yaw.sin());
    let tcp = centre.truncate() - along * slide;
    // objects whose centre lies in the sweep grown by `margin`
    let in_sweep = |margin: f32| {
        obs.objects.iter().filter(|o| beyond_sweep(to_tcp(tcp, yaw, o.position.truncate())).iter().any(|b| b.max_element() <= margin)).count() as u32
    };
    let predicted = in_sweep(0.0);
    let touched = in_sweep(TOUCH_MARGIN);
    // the drag needs no check of its own: while the hand moves, the fingers curl back by about
    // as much (fingertips 0.12 m out when open, 0.066 m by the drag's end)
    let walls = wall_overshoot(obs, FOOTPRINT, tcp, yaw) == 0.0;
    let plan = GraspPlan {
        feasible: predicted == k && touched == k && walls,
        predicted,
        position: Vec3::new(tcp.x, tcp.y, (centre.z + 0.0025).max(lowest)),
        yaw,
        // the softhand2 opens to a pre-shape, not an aperture
        opening: 0.0,
        force: hand.grip_force,
        regrasp: false,
        preshape: 0.0,
        spread: 0.0,
        tripod: false,
        stepping: false,
        drag: DRAG,
        preclose: PRECLOSE,
        pushes: Pushes::NONE,
    };
    (plan, walls)
}

#[cfg(test)]
mod tests {
    use super::super::test_scenes::{cube_at, hand, observation};
    use super::*;

    /// A 35 mm cube on the floor at (x, y), square to the axes.
    pub(super) fn cube(x: f32, y: f32) -> ObservedObject {
        cube_at(x, y, 0.0)
    }

    pub(super) fn softhand() -> HandEnvelope {
        hand("softhand2")
    }

    #[test]
    fn frames_round_trip() {
        let (tcp, yaw, p) = (Vec2::new(0.03, -0.02), 0.7, Vec2::new(0.01, 0.05));
        assert!(to_tcp(tcp, yaw, to_world(tcp, yaw, p)).distance(p) < 1e-6);
        // fingers along world +x at yaw 0: the TCP's +y goes to world +x
        assert!(to_world(Vec2::ZERO, 0.0, Vec2::new(0.0, 1.0)).distance(Vec2::X) < 1e-6);
    }

    #[test]
    fn a_lone_cube_in_the_middle_is_feasible_and_the_hand_stays_inside_the_walls() {
        let obs = observation(vec![cube(0.0, 0.0)]);
        let plan = ClusterDrag.plan(&obs, &softhand(), 1).unwrap();
        assert!(plan.feasible && plan.predicted == 1, "{plan:?}");
        assert_eq!(wall_overshoot(&obs, FOOTPRINT, plan.position.truncate(), plan.yaw), 0.0);
        assert!((plan.position.z - LOWEST_TCP).abs() < 1e-6);
    }

    #[test]
    fn two_touching_cubes_are_one_cluster_of_two_and_two_far_apart_are_not() {
        let env = softhand();
        let near = ClusterDrag.plan(&observation(vec![cube(-0.02, 0.0), cube(0.02, 0.0)]), &env, 2).unwrap();
        assert!(near.feasible && near.predicted == 2, "{near:?}");
        let far = ClusterDrag.plan(&observation(vec![cube(-0.12, -0.07), cube(0.12, 0.07)]), &env, 2).unwrap();
        assert!(!far.feasible, "{far:?}");
        // one of them alone is feasible (the other lies outside the sweep)
        let one = ClusterDrag.plan(&observation(vec![cube(-0.05, 0.0), cube(0.12, -0.07)]), &env, 1).unwrap();
        assert!(one.feasible && one.predicted == 1, "{one:?}");
    }

    /// A cube 5 mm from the bin's short wall: no plan over it or a little off it clears the
    /// walls (the hand is 0.2 m long and 0.08 m wide), so the fingers come down between it and
    /// the wall and rake it back; a ball there is not raked, since it would roll ahead.
    #[test]
    fn a_cube_by_a_wall_is_raked_away_from_it_and_a_ball_is_not() {
        let env = softhand();
        let by_wall = cube(-0.1275, 0.0);
        let plan = ClusterDrag.plan(&observation(vec![by_wall.clone()]), &env, 1).unwrap();
        assert!(plan.feasible && plan.predicted == 1, "{plan:?}");
        assert_eq!(wall_overshoot(&observation(vec![]), FOOTPRINT, plan.position.truncate(), plan.yaw), 0.0);
        // the fingers point at the wall, the TCP a rake's length out towards the bin's middle
        let along = Vec2::new(plan.yaw.cos(), plan.yaw.sin());
        assert!(along.dot(Vec2::NEG_X) > 0.99, "fingers along {along:?}");
        let slide = (by_wall.position.truncate() - plan.position.truncate()).dot(along);
        assert!(RAKES.iter().any(|&r| (slide - r).abs() < 1e-5), "cube {slide} m out along the fingers");
        let ball = ObservedObject { rounded: true, ..by_wall };
        let plan = ClusterDrag.plan(&observation(vec![ball]), &env, 1).unwrap();
        assert!(!plan.feasible, "{plan:?}");
    }

    /// A lone cube in the middle of a floor 0.6 m square: every yaw clears the walls with room
    /// to spare, so of the grasps alike the hand takes the one its wrist turns to soonest,
    /// from any wrist yaw (before, the first yaw: a quarter turn from home).
    #[test]
    fn of_grasps_alike_the_hand_takes_the_one_the_wrist_turns_to_soonest() {
        let env = softhand();
        let step = std::f32::consts::TAU / YAWS as f32;
        for k in 0..12 {
            let tcp_yaw = -3.0 + 0.5 * k as f32;
            let obs = Observation { tcp_yaw, floor_min: Vec2::splat(-0.3), floor_max: Vec2::splat(0.3), ..observation(vec![cube(0.0, 0.0)]) };
            let plan = ClusterDrag.plan(&obs, &env, 1).unwrap();
            assert!(plan.feasible && plan.predicted == 1, "{plan:?}");
            let turn = env.turn_to(plan.yaw, tcp_yaw);
            assert!(turn <= 0.5 * step + 1e-4, "the wrist at {tcp_yaw} turns {turn:.3} rad to the grasp at {}", plan.yaw);
        }
    }

    #[test]
    fn a_cube_in_a_corner_cannot_be_reached_clear_of_the_walls() {
        let plan = ClusterDrag.plan(&observation(vec![cube(-0.13, -0.08)]), &softhand(), 1).unwrap();
        assert!(!plan.feasible, "{plan:?}");
    }
}
