//! The planned top-down grasp (Robotiq 2F-85 and Barrett BH8) and single-object picking.
//!
//! The model a user can replace: the fingers sweep a box below the TCP, `opening` long along
//! the closing axis (TCP x), `2 half_width` across it, from the TCP down to
//! `reach_below_at(opening)` under it (the Barrett's open fingertips hang lower the wider it
//! opens). An object is swept in when its centre lies inside that box grown by its own
//! half extents across and along; a plan predicts `p` when exactly `p` objects are in it.
//!
//! To pick p objects the planner takes every object as a seed (the highest first) with its
//! p - 1 nearest neighbours in the plane (a set under another object is infeasible: the palm
//! and fingers would meet that one first; so is one whose objects do not stand level, where
//! the pads' squeeze cannot pass from one to the next), lays the closing axis along their principal
//! direction, and keeps the candidate whose set spans the least, fits the opening and sweeps
//! in exactly p. The TCP goes to the set's centre in the plane, where the fingers meet flat-
//! sided objects 0.3 half-heights above their mean centre (the fingertips then stop short of
//! the layer below) and round ones at their widest section, never lower than the fingertips
//! allow above the floor; a plan whose pads, at that height, would meet the set
//! above its lowest centre is infeasible.
//!
//! A single pick also turns the closing axis up to 15 degrees off the object's faces (not an
//! elongated round object's: it closes across its long axis only), shifts
//! the grasp centre along and across it (across by at most half the object's half width; a
//! rounded object also by `pinch_offset`, which the Barrett prefers: it pinches it between
//! finger 3 and one of fingers 1 and 2)
//! and opens with 12, 7 or 4 mm to spare each side, and
//! keeps the candidate whose open fingers stay clear of the walls and land on no other object
//! (else the one landing least deep on one), then the tightest span: one object leaves room
//! to move the fingers off its neighbours, and fingers closing on a box's corners ride up
//! over it.
//!
//! The open fingers' footprint, for walls and for landing on other objects, reaches
//! `outer_reach` past each side of the opening, `outer_half_width` across on the side the
//! closing axis points away from and `far_half_width` on the side it points to. The Barrett's
//! two sides differ (fingers 1 and 2 side by side, 75 mm across, facing finger 3 alone, 25 mm),
//! so its grasps are tried with the closing axis either way round: finger 3 goes where the
//! neighbours are. That took Barrett single picks on 12-cube surfaces from 75 to 94 of 100
//! (`probe trial barrett_bh8 cube_m_s surface opo 1 100 --set n_objects=12`; the tests'
//! seeds, `--seeds test`, 40 trials: 30 to 37).
//!
//! A neighbour with a curved top (`ObservedObject::crown`) is landed on where that top stands
//! above the fingers' underside, not by its top's height over its whole footprint: a ball's
//! cap or a lying cylinder's ridge meets a finger passing over its side up to a radius lower.
//! Over 40 trials of the Robotiq and the Barrett on spheres, ellipsoids and cylinders (piles
//! and surfaces, p = 1 and 2, `data/sweeps/curved_opo.toml`) that held p in 648 rounds of 960
//! against 597: the Barrett's sphere single picks from piles 11 to 24, the Robotiq's
//! ellipsoid pairs from piles 13 to 26 and its cylinder pairs 17 to 25.

use engine::Vec3;
use glam::Vec2;

use super::{Crown, GraspPlan, HandEnvelope, Observation, ObservedObject, OpensBy, Push, Pushes, Strategy};
use crate::hands::BaselineStrategy;
use crate::trial::Scenario;

/// clearance each side of the set when opening [m]
pub(super) const CLEARANCE: f32 = 0.012;

/// An observation as a plan's candidates read it, with what they need of each object worked
/// out once: a plan weighs thousands of candidate grasps, each against every object, and the
/// footprints' sines and cosines alone were a quarter of its time.
pub(super) struct Seen<'o> {
    pub obs: &'o Observation,
    /// each object's footprint frame's x axis (`ObservedObject::footprint_x`)
    footprint_x: Vec<Vec2>,
    /// how far past the swept box's sides each object's centre may lie and still be swept in
    /// (`swept`) [m]
    swept_margin: Vec<f32>,
}

impl<'o> Seen<'o> {
    pub fn new(obs: &'o Observation) -> Self {
        let footprint_x = obs.objects.iter().map(|o| o.footprint_x()).collect();
        let swept_margin = obs.objects.iter().map(|o| o.half_extents.truncate().length() * 0.5 + 0.5 * o.half_extents.x.min(o.half_extents.y)).collect();
        Seen { obs, footprint_x, swept_margin }
    }
}

#[derive(Clone, Debug, Default)]
pub struct TopDown;

#[derive(Clone, Debug, Default)]
pub struct SinglePick;

/// Every object as a seed, highest top first (index as the tie-break, so the order is fixed).
/// Not the top layer alone: in a default pile (30 medium objects on a 0.30 x 0.20 m floor,
/// about one layer and a few on top) the objects on top are few and often hemmed in, while a
/// clear object lower down is a grasp. Robotiq from piles over the six medium objects, p = 1
/// and 2 (`data/sweeps/medium_opo.toml`): 168 to 182 rounds of 240 held p, approach_blocked
/// 32 to 18; Barrett 39 to 48.
fn seeds(obs: &Observation) -> Vec<usize> {
    let mut all: Vec<usize> = (0..obs.objects.len()).collect();
    all.sort_by(|&a, &b| obs.objects[b].top().total_cmp(&obs.objects[a].top()).then(a.cmp(&b)));
    all
}

/// How near the set's centre in the plane the nearest object over it stands: an object other
/// than the set's `members` whose top is above the set's highest, where the descending palm
/// and fingers would meet it before the set (infinite when there is none) [m]. A grasp is
/// covered when that object lies within half its opening; objects beside the opening are the
/// landing check's.
fn cover_distance(obs: &Observation, members: &[usize], set: &[&ObservedObject]) -> f32 {
    let set_top = set.iter().map(|o| o.top()).fold(f32::MIN, f32::max);
    let centre = centroid(set);
    (0..obs.objects.len())
        .filter(|i| !members.contains(i))
        .map(|i| &obs.objects[i])
        .filter(|o| o.top() > set_top + COVER_MARGIN)
        .map(|o| (o.position.truncate() - centre).length())
        .fold(f32::INFINITY, f32::min)
}

/// how far above a set's top another object over it must reach to cover it [m]: the pose
/// estimate's noise twice over
const COVER_MARGIN: f32 = 0.004;

/// Whether the fingers of a TCP at height `z`, reaching `reach` below it, reach `o` while
/// closing: its centre no higher than its own half height over the TCP, its bottom above the
/// fingertips' lowest point.
pub(super) fn in_reach_below(o: &ObservedObject, reach: f32, z: f32) -> bool {
    o.position.z <= z + o.half_extents.z && o.position.z + o.half_extents.z >= z - reach
}

/// The set's centre in the plane [m].
pub(super) fn centroid(set: &[&ObservedObject]) -> Vec2 {
    set.iter().map(|o| o.position.truncate()).sum::<Vec2>() / set.len() as f32
}

/// How far above the floor the open fingertips stay at the lowest [m]. The floor's height is
/// calibrated, not perceived, so the gap covers the arm's path accuracy (well under a
/// millimetre for a UR-class arm [assumption: not in HANDS.md]) and the pads' give. Lower
/// fingertips grip a thin object (a 15 mm lying cone, a 20 mm cuboid) below its widest
/// section rather than at a pad's lower edge, where lifting squeezes it out under the pads.
/// From 4 mm to 1 mm, the Robotiq and the Barrett over `data/sweeps/medium_opo.toml` (p = 1
/// and 2, piles and surfaces, 20 trials): Robotiq 380 to 392 of 480 rounds (cones on
/// surfaces, single picks, 13 to 20), Barrett 124 to 125.
const FLOOR_GAP: f32 = 0.001;

/// The TCP's height for grasping `set`: where the fingers meet each object `contact_rise` of
/// its half height above its centre, on average, and never lower than the open fingers,
/// reaching `reach` below the TCP, allow: `FLOOR_GAP` above the floor [m].
pub(super) fn grasp_height(set: &[&ObservedObject], hand: &HandEnvelope, reach: f32) -> f32 {
    let z = set.iter().map(|o| o.position.z + contact_rise(o) * o.half_extents.z).sum::<f32>() / set.len() as f32 + hand.contact_below;
    z.max(reach + FLOOR_GAP)
}

/// Where the fingers meet `o`, in half heights above its centre. A flat-sided object a
/// little above it, so the fingertips stop short of the layer below. A round one at its
/// widest section: met above it, the pads press on a surface that leans away from them, and
/// fingertips that rise as they close (the Barrett's) ride up over it and shove it out.
fn contact_rise(o: &ObservedObject) -> f32 {
    if o.rounded {
        0.0
    } else {
        0.3
    }
}

/// Objects inside the swept box of a grasp at (centre, closing `axis`, opening), its fingers
/// reaching `reach` below the TCP.
fn swept(seen: &Seen, hand: &HandEnvelope, centre: Vec3, axis: Vec2, opening: f32, reach: f32) -> u32 {
    let across = Vec2::new(-axis.y, axis.x);
    seen.obs
        .objects
        .iter()
        .zip(&seen.swept_margin)
        .filter(|&(o, &r)| {
            let d = (o.position - centre).truncate();
            let along = d.dot(axis).abs() <= 0.5 * opening - 0.3 * r;
            let side = d.dot(across).abs() <= hand.half_width + r;
            along && side && in_reach_below(o, reach, centre.z)
        })
        .count() as u32
}

/// How far the open fingers at (centre, closing `axis`, opening) reach past the bin's inner
/// floor, in x and y: negative past the low wall, positive past the high one, zero when
/// clear [m].
fn wall_overshoot(obs: &Observation, hand: &HandEnvelope, centre: Vec2, axis: Vec2, opening: f32) -> Vec2 {
    let across = Vec2::new(-axis.y, axis.x);
    let reach = 0.5 * opening + hand.outer_reach;
    let (near, far) = (hand.outer_half_width, hand.far_half_width);
    let corners = [axis * reach + across * far, axis * reach - across * far, -axis * reach + across * near, -axis * reach - across * near];
    let (mut low, mut high) = (Vec2::ZERO, Vec2::ZERO);
    for c in corners {
        let q = centre + c;
        low = low.min(q - obs.floor_min);
        high = high.max(q - obs.floor_max);
    }
    Vec2::new(if high.x > 0.0 { high.x } else { low.x }, if high.y > 0.0 { high.y } else { low.y })
}

/// Whether the open fingers at (centre, closing `axis`, opening) stay inside the bin's inner
/// floor.
fn clear_of_walls(obs: &Observation, hand: &HandEnvelope, centre: Vec2, axis: Vec2, opening: f32) -> bool {
    wall_overshoot(obs, hand, centre, axis, opening) == Vec2::ZERO
}

/// How deep the open fingers at (centre, closing `axis`, opening), TCP at `centre` and
/// fingers reaching `below` under it, would land on the objects outside the closing box while
/// descending: the most any object's top stands above the fingers' underside over it, zero
/// when none does [m]. The underside rises linearly by `outer_rise` over `outer_reach` from
/// the fingertips out.
fn landing_depth(seen: &Seen, hand: &HandEnvelope, centre: Vec3, axis: Vec2, opening: f32, below: f32) -> f32 {
    let across = Vec2::new(-axis.y, axis.x);
    let lowest = centre.z - below;
    let inner = 0.5 * opening;
    let widest = hand.far_half_width.max(hand.outer_half_width);
    seen.obs
        .objects
        .iter()
        .zip(&seen.footprint_x)
        .filter_map(|(o, &frame)| {
            let d = (o.position - centre).truncate();
            let (signed_along, off_axis) = (d.dot(axis), d.dot(across).abs());
            let along = signed_along.abs();
            // an object out of the footprint's reach whichever way it is turned is passed
            // over before its reaches (two sines and cosines): a plan looks at every object
            // for each of its hundreds of candidates. The margin keeps the cut clear of
            // rounding, so it passes over only what the test below would reject.
            let reach = o.footprint.x + o.footprint.y + CULL_MARGIN;
            if along > inner + hand.outer_reach + reach || off_axis > widest + reach {
                return None;
            }
            let (r_along, r_across) = (o.reach_along_in(axis, frame), o.reach_along_in(across, frame));
            let near = (along - r_along).max(inner);
            // an object whose centre lies between the fingers but whose side reaches out
            // under one of them is landed on as well
            let in_zone = along + r_along > inner && near < inner + hand.outer_reach;
            let width = if signed_along > 0.0 { hand.far_half_width } else { hand.outer_half_width };
            let side = off_axis < width + r_across;
            let underside = |a: f32| lowest + hand.outer_rise * (a - inner) / hand.outer_reach;
            if !(in_zone && side) {
                return None;
            }
            let Some(section) = CrownSection::of(o, frame, axis * signed_along.signum(), across, d.dot(across), width) else {
                return Some(o.top() - underside(near));
            };
            // a curved top under the finger: the most it stands above the underside at steps
            // along the finger, each across the finger where the top stands highest
            let (lo, hi) = (near, (along + r_along).min(inner + hand.outer_reach));
            (0..=CROWN_SAMPLES)
                .filter_map(|i| {
                    let a = lo + (hi - lo) * i as f32 / CROWN_SAMPLES as f32;
                    section.height(a - along).map(|h| h - underside(a))
                })
                .reduce(f32::max)
        })
        .fold(0.0, f32::max)
}

/// steps along a finger at which `landing_depth` measures a curved top under it: 1.5 mm
/// apart at the most over a 35 mm ball, where its height differs by 0.02 mm from its top
const CROWN_SAMPLES: usize = 24;

/// A curved top (`ObservedObject::crown`) as one finger passes over it, with what does not
/// change along the finger worked out once: `height` gives, at each step out along the
/// finger, the highest the top stands across it.
struct CrownSection {
    /// the object's centre height and its top's height above it [m]
    centre_z: f32,
    rise: f32,
    /// the object's centre across the finger, and the finger's half width either side of the
    /// closing axis [m]
    c0: f32,
    width: f32,
    /// the finger's directions out along it and across it, in the curve's own frame
    /// (`Curve`)
    out: Vec2,
    across: Vec2,
    curve: Curve,
}

/// Where a curved top stands highest across a finger.
enum Curve {
    /// where the footprint ellipse's line of points nearest the centre (moving `slope` across
    /// per unit out) meets the finger; the frame is the footprint ellipse's (u, v per metre)
    Dome { slope: f32 },
    /// on the ridge's axis, within its ends; the frame is the ridge's (along its axis, across
    /// it)
    Ridge { half_length: f32, radius: f32 },
}

impl CrownSection {
    /// The section of `o` (its footprint frame's x axis `frame`) under a finger pointing out
    /// along the unit `out`, `width` either side of the closing axis (the unit `across`), `o`'s
    /// centre `c0` across it; `None` for a flat top.
    fn of(o: &ObservedObject, frame: Vec2, out: Vec2, across: Vec2, c0: f32, width: f32) -> Option<Self> {
        let ((out, across), curve) = match o.crown {
            Crown::Flat => return None,
            Crown::Dome => {
                let in_ellipse = |v: Vec2| Vec2::new(v.dot(frame) / o.footprint.x, frame.perp_dot(v) / o.footprint.y);
                let (out, across) = (in_ellipse(out), in_ellipse(across));
                ((out, across), Curve::Dome { slope: out.dot(across) / across.length_squared() })
            }
            Crown::Ridge { along, half_length, radius } => {
                let in_ridge = |v: Vec2| Vec2::new(v.dot(along), v.perp_dot(along));
                // its ends taken a micrometre long, so that a finger's first step, at the near
                // end, is not lost to rounding
                ((in_ridge(out), in_ridge(across)), Curve::Ridge { half_length: half_length + 1e-6, radius })
            }
        };
        Some(CrownSection { centre_z: o.position.z, rise: o.half_extents.z, c0, width, out, across, curve })
    }

    /// The top's height at the point across the finger where it stands highest, `da` out
    /// along the finger from the object's centre; `None` where it reaches no point of the
    /// finger [m].
    fn height(&self, da: f32) -> Option<f32> {
        let CrownSection { c0, width, out, across, .. } = *self;
        // the cap's height at `q`, the point's squared distance from the centre in the curve's units
        let cap = |q: f32| (q <= 1.0).then(|| self.centre_z + self.rise * (1.0 - q).sqrt());
        match self.curve {
            Curve::Dome { slope } => {
                let c = (c0 - slope * da).clamp(-width, width);
                cap((out * da + across * (c - c0)).length_squared())
            }
            Curve::Ridge { half_length, radius } => {
                let (s_out, w_out) = (da * out.x, da * out.y);
                // across the finger, the stretch within the ridge's ends
                let (mut lo, mut hi) = (-width, width);
                if across.x.abs() > 1e-6 {
                    let (e1, e2) = (c0 - (half_length + s_out) / across.x, c0 + (half_length - s_out) / across.x);
                    (lo, hi) = (lo.max(e1.min(e2)), hi.min(e1.max(e2)));
                } else if s_out.abs() > half_length {
                    return None;
                }
                if lo > hi {
                    return None;
                }
                let c = if across.y.abs() > 1e-6 { c0 - w_out / across.y } else { c0 }.clamp(lo, hi);
                cap(((w_out + across.y * (c - c0)) / radius).powi(2))
            }
        }
    }
}

/// how far past an object's largest reach `landing_depth` still looks at it [m]
const CULL_MARGIN: f32 = 1e-4;

/// The closing axis for `set`: across the footprint of a single object (along its shorter
/// side), else along the set's principal direction in the plane [rad].
fn principal_yaw(set: &[&ObservedObject]) -> f32 {
    if let [o] = set {
        return if o.footprint.x <= o.footprint.y { o.yaw } else { o.yaw + std::f32::consts::FRAC_PI_2 };
    }
    let centre2 = centroid(set);
    let (mut sxx, mut sxy, mut syy) = (0.0f32, 0.0f32, 0.0f32);
    for o in set {
        let d = o.position.truncate() - centre2;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    0.5 * (2.0 * sxy).atan2(sxx - syy)
}

/// The set's extent along the unit `axis` from `centre2`, objects' own size included: (low
/// end, high end) [m].
fn extent(set: &[&ObservedObject], centre2: Vec2, axis: Vec2) -> (f32, f32) {
    set.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), o| {
        let (c, r) = ((o.position.truncate() - centre2).dot(axis), o.reach_along(axis));
        (lo.min(c - r), hi.max(c + r))
    })
}

/// A candidate grasp with what ranking it needs: whether the open fingers clear the walls
/// and how deep they land on other objects.
pub(super) struct Candidate {
    pub plan: GraspPlan,
    pub walls_ok: bool,
    pub landing: f32,
    /// the closing axis runs along an elongated member's long axis (`along_a_long_axis`)
    pub lengthwise: bool,
    /// the checks against every object still to make (`finish`); until then the plan's swept
    /// count and the landing are the best they can come out (p and 0), so that `rank` gives
    /// the most the candidate can rank and a plan sure to lose is never finished
    pending: Option<Pending>,
}

/// What a candidate's checks against every object need besides its plan.
#[derive(Copy, Clone)]
pub(super) struct Pending {
    /// the closing axis in the plane
    axis: Vec2,
    /// how far the open fingers reach below the TCP [m]
    reach: f32,
}

impl Candidate {
    /// A candidate whose checks are all made.
    pub fn finished(plan: GraspPlan, walls_ok: bool, landing: f32) -> Self {
        Candidate { plan, walls_ok, landing, lengthwise: false, pending: None }
    }

    /// Makes the checks against every object: how many the fingers sweep in and how deep they
    /// land on others; the plan is feasible only with exactly `p` swept in and no landing.
    fn finish(&mut self, seen: &Seen, hand: &HandEnvelope, p: u32) {
        if let Some(Pending { axis, reach }) = self.pending.take() {
            let plan = &mut self.plan;
            plan.predicted = swept(seen, hand, plan.position, axis, plan.opening, reach);
            self.landing = landing_depth(seen, hand, plan.position, axis, plan.opening, reach);
            plan.feasible &= plan.predicted == p && self.landing == 0.0;
        }
    }
}

/// A grasp of `set` with the closing axis at `yaw`, centred on the set shifted by `shift`
/// (along the closing axis, across it) [m], its checks against every object pending.
/// Also gives the set's span along the closing axis [m].
fn grasp_of(seen: &Seen, hand: &HandEnvelope, set: &[&ObservedObject], p: u32, yaw: f32, shift: Vec2, clearance: f32) -> (Candidate, f32) {
    let obs = seen.obs;
    let centre2 = centroid(set);
    let axis = Vec2::new(yaw.cos(), yaw.sin());
    let (lo, hi) = extent(set, centre2, axis);
    let span = hi - lo;
    let across = Vec2::new(-axis.y, axis.x);
    let middle = centre2 + axis * 0.5 * (lo + hi);
    let mut centre2 = middle + axis * shift.x + across * shift.y;
    let opening = (span + 2.0 * clearance).min(hand.max_opening);
    // fingers that would strike a wall: move the grasp away from it, by at most the slack
    // the opening leaves around the set (then the set still fits between the fingers)
    let overshoot = wall_overshoot(obs, hand, centre2, axis, opening);
    let slack = (0.5 * (opening - span)).max(0.0);
    centre2 -= overshoot.clamp(Vec2::splat(-slack), Vec2::splat(slack));
    let off_axis = (centre2 - middle).dot(axis);
    centre2 -= axis * (off_axis - off_axis.clamp(-slack, slack));
    // a set wider than the hand: the widest grasp over its middle, judged infeasible below
    let too_wide = span > hand.max_opening - 0.004;
    let reach = hand.reach_below_at(opening);
    let position = Vec3::new(centre2.x, centre2.y, grasp_height(set, hand, reach));
    let walls_ok = clear_of_walls(obs, hand, centre2, axis, opening);
    // the pads must meet the set no higher than its centres: over its widest section they
    // press it down and out (the Barrett, whose fingertips rise as they close, held up by its
    // open fingers over a cone lying on a surface)
    let lowest_centre = set.iter().map(|o| o.position.z).fold(f32::INFINITY, f32::min);
    let low_enough = position.z - hand.edge_below_at(span.min(opening)) <= lowest_centre;
    let plan = GraspPlan {
        feasible: !too_wide && walls_ok && low_enough,
        predicted: p,
        position,
        yaw,
        opening,
        force: hand.grip_force,
        regrasp: hand.can_regrasp && p > 1,
        preshape: 0.0,
        spread: 0.0,
        tripod: false,
        stepping: false,
        drag: 0.0,
        preclose: 0.0,
        pushes: Pushes::NONE,
    };
    (Candidate { plan, walls_ok, landing: 0.0, lengthwise: false, pending: Some(Pending { axis, reach }) }, span)
}

/// How a plan ranks among candidates, best highest: not where an earlier round missed, then
/// feasible, then clear of the walls, then with nothing over the set (`covered`), then with
/// the set standing level (`side_by_side`), then not along an elongated member's long axis
/// (`along_a_long_axis`), then landing least deep on objects under its fingers (taking
/// several, in steps of `LANDING_STEP`), then sweeping in the target count (a single pick
/// always sweeps in its one). Taking several, the landing came after the count until the
/// force-limited descent stopped crushing through what the fingers land on: since, a finger on
/// a neighbour is a round that stops short, and the landing first held exactly two in 636 of
/// medium_opo's 1,200 rounds against 622 (Robotiq pairs from piles 54 to 58, Barrett pairs 23
/// to 35; `data/sweeps/medium_opo.toml`), and in 182 against 170 of 480 with its pairs alone
/// at seed 777.
#[derive(Copy, Clone, PartialEq, PartialOrd)]
struct Rank(bool, bool, bool, bool, bool, bool, f32, bool);

/// landing depths a multi-object grasp tells apart [m]: within one step the cheaper plan
/// (the wider clearance, the line itself) wins
const LANDING_STEP: f32 = 0.005;

fn rank(obs: &Observation, c: &Candidate, covered: bool, level: bool, p: u32) -> Rank {
    let landing = if p == 1 { c.landing } else { (c.landing / LANDING_STEP).ceil() };
    Rank(!obs.missed_at(c.plan.position.truncate()), c.plan.feasible, c.walls_ok, !covered, level, !c.lengthwise, -landing, p == 1 || c.plan.predicted == p)
}

/// Whether the objects of `set` stand side by side at one height: every two share a band at
/// least `LEVEL_SHARE` of the thinner one's height, so that the pads' squeeze passes from one
/// to the next. One resting on a layer below the other's top is pressed at its edge or not at
/// all and stays behind in the lift. Robotiq from piles, exactly two of 20
/// (`data/sweeps/medium_opo.toml`): cubes 14 to 15, cuboids 12 to 13 (dropped in the lift 5
/// to 1), cylinders 10 to 11, the others and every surface cell unchanged.
fn side_by_side(set: &[&ObservedObject]) -> bool {
    set.iter().enumerate().all(|(i, a)| {
        set[i + 1..].iter().all(|b| {
            let shared = a.top().min(b.top()) - a.bottom().max(b.bottom());
            shared >= LEVEL_SHARE * 2.0 * a.half_extents.z.min(b.half_extents.z)
        })
    })
}

/// the share of the thinner object's height two objects taken together must stand level over
const LEVEL_SHARE: f32 = 0.5;

/// turns of the closing axis a single pick tries, from across the object's footprint [deg]:
/// near its faces only, since fingers closing on a box's corners ride up over it
const SINGLE_TURNS: [f32; 6] = [0.0, -15.0, 15.0, 90.0, 75.0, 105.0];
/// The turns a single pick of `o` tries [deg]: `SINGLE_TURNS` for a flat-faced object; for a
/// round one only across its footprint's principal axes, since squeezed off them its curved
/// sides lean the pads' push along its surface and it turns out between the fingers, and not
/// along an elongated one's long axis, where the pads meet its narrow ends.
fn single_turns(o: &ObservedObject) -> &'static [f32] {
    if o.rounded && elongated(o) {
        &[0.0]
    } else {
        &SINGLE_TURNS
    }
}

/// shifts of a single pick's grasp centre across the closing axis [m]
const SINGLE_SHIFTS_ACROSS: [f32; 5] = [0.0, -0.008, 0.008, -0.016, 0.016];
/// how far across the closing axis a single pick may shift its centre, as a share of the
/// object's half width across it: the squeeze then runs through the middle half of the object
/// (further out it turns the object out between the fingers). From piles, 40 trials
/// (`medium_opo.toml` at p = 1, piles only, `trials = 40`): Robotiq 226 to 230 of 240 rounds,
/// Barrett 74 to 79; on 12-cube surfaces Barrett 96 and 97 of 100 (`probe trial barrett_bh8
/// cube_m_s surface opo 1 100 --set n_objects=12`), 39 and 38 of 40 on the tests' seeds
const ACROSS_SHARE: f32 = 0.5;
/// clearances each side of the object a single pick tries [m]: narrower openings land the
/// fingers nearer the object, off its neighbours (Barrett on 12-cube surfaces,
/// `probe trial barrett_bh8 cube_m_s surface opo 1 100 --set n_objects=12`: 62 of 100 with
/// 12 mm only, 75 with 7 and 4 mm too; on 6 cubes 95 and 96). Among equally ranked
/// candidates the wider wins: 4 mm is twice the pose estimate's noise.
const SINGLE_CLEARANCES: [f32; 3] = [CLEARANCE, 0.007, 0.004];
/// shifts along the closing axis, as shares of the slack the opening leaves
const SINGLE_SHIFTS_ALONG: [f32; 3] = [0.0, -0.6, 0.6];

/// The candidate grasps of a set: several objects with the closing axis along their principal
/// direction only, so that they stand in a row between the fingers (across it they lie side by
/// side between the pads and squeeze out: Robotiq p = 2 on 12-cube surfaces, `probe grasp
/// robotiq_2f85 cube_m_s 0 0 0 30 --p 2 --n 12`, held exactly two in 3 of 30 when the tighter
/// span across was tried too, 27 without it); a single object also across its faces, turns
/// between and shifts of the centre, since one object leaves room to move the fingers off its
/// neighbours. Each with its cost among equally ranked plans: the span along the closing axis
/// (the tightest, for a box across its faces), and the shift.
fn candidates(seen: &Seen, hand: &HandEnvelope, set: &[&ObservedObject], p: u32) -> Vec<(Candidate, f32)> {
    let base = principal_yaw(set);
    if let [one] = set {
        // a round object between fingers 1 and 2 side by side meets their inner edges, and only
        // a pinch between finger 3 and one of them holds it (`HandEnvelope::pinch_offset`)
        let pinch = if one.rounded { hand.pinch_offset } else { 0.0 };
        let mut out = Vec::new();
        for turn in both_ways(hand, single_turns(one)) {
            let yaw = base + turn.to_radians();
            let (lo, hi) = extent(set, one.position.truncate(), Vec2::new(yaw.cos(), yaw.sin()));
            let half_across = one.reach_along(Vec2::new(-yaw.sin(), yaw.cos()));
            let mut acrosses: Vec<f32> = SINGLE_SHIFTS_ACROSS.into_iter().filter(|a| a.abs() <= ACROSS_SHARE * half_across + 1e-6).collect();
            if pinch > 0.0 {
                acrosses.extend([pinch, -pinch]);
            }
            for clearance in SINGLE_CLEARANCES {
                let slack = clearance.min(0.5 * (hand.max_opening - (hi - lo))).max(0.0);
                for along in SINGLE_SHIFTS_ALONG {
                    for &across in &acrosses {
                        let shift = Vec2::new(along * slack, across);
                        let (c, span) = grasp_of(seen, hand, set, p, yaw, shift, clearance);
                        let off_pinch = Vec2::new(shift.x, (across.abs() - pinch).abs());
                        out.push((c, span + off_pinch.length() + (CLEARANCE - clearance)));
                    }
                }
            }
        }
        return out;
    }
    // round objects in a row meet on the line of their centres: squeezed along another line
    // they slide past each other, so only square-faced rows are turned
    let turns: &[f32] = if set.iter().any(|o| o.rounded) { &[0.0] } else { &MULTI_TURNS };
    let mut out = Vec::new();
    for turn in both_ways(hand, turns) {
        let yaw = base + turn.to_radians();
        let turned = turn.rem_euclid(180.0).min(180.0 - turn.rem_euclid(180.0));
        let lengthwise = along_a_long_axis(set, Vec2::from_angle(yaw));
        for clearance in MULTI_CLEARANCES {
            for across in MULTI_SHIFTS_ACROSS {
                let (mut c, span) = grasp_of(seen, hand, set, p, yaw, Vec2::new(0.0, across), clearance);
                c.lengthwise = lengthwise;
                c.plan.feasible &= !lengthwise;
                out.push((c, span + across.abs() + (CLEARANCE - clearance) + 0.0002 * turned));
            }
        }
    }
    out
}

/// Whether the closing axis (unit `axis`) runs within `LENGTHWISE_TURN` of the long axis of
/// an elongated member of `set` (its footprint `ELONGATED` times longer than wide): objects
/// held end to end meet on their narrow ends and buckle out between the pads. Such a plan is
/// infeasible and ranks below every other plan alike but for the landing (`rank`); before, it
/// only cost 0.05 m more than one across every long axis, so a feasible grasp of an ellipsoid
/// lying across the closing axis and one along it outranked every infeasible one. Robotiq,
/// exactly two of 40 (`medium_opo.toml` cut to the Robotiq, p = 2, cones and ellipsoids,
/// `trials = 40`): ellipsoids from surfaces 25 to 37, from piles 23 to 25; cones 24 to 25 and
/// 15 to 14.
fn along_a_long_axis(set: &[&ObservedObject], axis: Vec2) -> bool {
    set.iter().any(|o| elongated(o) && axis.dot(o.long_axis()).abs() > LENGTHWISE_TURN.to_radians().cos())
}

/// Whether `o`'s footprint is `ELONGATED` times longer than wide.
fn elongated(o: &ObservedObject) -> bool {
    o.footprint.max_element() > ELONGATED * o.footprint.min_element()
}

/// a footprint this many times longer than wide is elongated
const ELONGATED: f32 = 1.2;
/// how near an elongated object's long axis a closing axis counts as along it [deg]
const LENGTHWISE_TURN: f32 = 30.0;

/// turns of a multi-object grasp's closing axis off the set's line [deg]: a few degrees keep
/// the row between the pads and may take a finger off a neighbour's corner. Not for a row with
/// a round member (`ObservedObject::rounded`): round objects meet on the line of their
/// centres, and squeezed along another line the contact's normal leans off the squeeze by the
/// turn and they slide past each other (at 14-30 degrees, traced pairs of ellipsoids ended
/// side by side between the pads). Robotiq, exactly two of 40 (`medium_opo.toml` cut to the
/// Robotiq's pairs of round objects and cones, `trials = 40`), with the turns and without: from
/// piles cylinders 25 to 31, cones 8 to 15, ellipsoids 18 to 23, spheres 36 to 35; from surfaces
/// 28 to 37, 22 to 24, 24 to 25, 33 to 40. Turns up to 8 degrees: 221 of those 320, none 230.
const MULTI_TURNS: [f32; 7] = [0.0, -8.0, 8.0, -16.0, 16.0, -24.0, 24.0];
/// clearances each side of the row [m], as for single picks
const MULTI_CLEARANCES: [f32; 3] = [CLEARANCE, 0.007, 0.004];
/// shifts of the grasp centre across the closing axis [m]
const MULTI_SHIFTS_ACROSS: [f32; 3] = [0.0, -0.006, 0.006];

/// The candidate grasps of a set of objects to be taken together, each with its cost among
/// equally ranked plans.
pub(super) type Candidates<'c> = dyn Fn(&Seen, &HandEnvelope, &[&ObservedObject], u32) -> Vec<(Candidate, f32)> + 'c;

/// The turns to try [deg]: `turns`, then, for a hand whose two sides differ (the Barrett:
/// finger 3 alone on one, fingers 1 and 2 side by side on the other), each turned half round.
fn both_ways(hand: &HandEnvelope, turns: &[f32]) -> Vec<f32> {
    let mut all = turns.to_vec();
    if hand.far_half_width != hand.outer_half_width {
        all.extend(turns.iter().map(|t| t + 180.0));
    }
    all
}

/// what a radian of the wrist's turn to a grasp costs among equally ranked plans [m/rad]: a
/// tie-break. A cube's four faces, and for the Barrett each turned half round, are alike,
/// and the first was taken however far the wrist had to turn (up to a half turn, 3.7 s at the
/// UR5e's 1.05 rad/s); at most 1.6 mm, it stays below the 3 mm between two clearances and
/// the span a turn of 15 degrees off a face adds.
const TURN_COST: f32 = 0.0005;

/// neighbours of a seed among which a multi-object grasp chooses its other objects
const NEIGHBOURS: usize = 4;

/// The ways to choose `k` of `n` items, by index, in lexicographic order (nearest first).
fn choices(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut pick: Vec<usize> = (0..k).collect();
    if k > n {
        return out;
    }
    loop {
        out.push(pick.clone());
        // the rightmost index that can still move right
        let Some(i) = (0..k).rev().find(|&i| pick[i] < n - k + i) else { return out };
        pick[i] += 1;
        for j in i + 1..k {
            pick[j] = pick[j - 1] + 1;
        }
    }
}

/// The best plan of the top-down grasp; a single pick whose open fingers would strike a wall
/// drags its object off the walls first (`slid_off_walls`).
pub(super) fn best_plan(obs: &Observation, hand: &HandEnvelope, p: u32) -> Option<GraspPlan> {
    let plan = best_plan_by(obs, hand, p, &candidates)?;
    Some(if p == 1 { slid_off_walls(obs, hand, plan) } else { plan })
}

/// the least and the most a drag slides an object off the walls [m]
const SLIDE_LEAST: f32 = 0.003;
const SLIDE_MOST: f32 = 0.12;
/// how far inside the place where the open hand clears the walls a drag leaves its object [m]
const SLIDE_MARGIN: f32 = 0.005;
/// how far behind the object's middle a drag presses, in the object's reach along the slide
const PRESS_BEHIND: f32 = 0.4;
/// how far below the object's top the TCP may go as the hand comes down on it; the press
/// holds on the top first [m]
const PRESS_BELOW: f32 = 0.015;

/// `plan`, a single pick, with a drag first when its open fingers would strike a wall: the
/// hand, fingertips together, presses on its object's top and slides it to the nearest place where a grasp
/// with the closing axis along x or along y clears every wall, as a robot does with an
/// object wedged where its open hand does not fit (the Barrett's fingers, open, reach 82 mm
/// along the closing axis past a 35 mm cube's centre, so no grasp of a cube within that of
/// two walls clears them). The round looks again after the drag and plans the grasp from
/// what it sees. The plan as it is when it clears the walls or no slide within `SLIDE_MOST`
/// would.
fn slid_off_walls(obs: &Observation, hand: &HandEnvelope, plan: GraspPlan) -> GraspPlan {
    let at = plan.position.truncate();
    if clear_of_walls(obs, hand, at, Vec2::from_angle(plan.yaw), plan.opening) {
        return plan;
    }
    let nearest = obs.objects.iter().min_by(|a, b| a.position.truncate().distance_squared(at).total_cmp(&b.position.truncate().distance_squared(at)));
    match nearest.and_then(|o| slide_off_walls(obs, hand, o, plan.opening)) {
        Some(drag) => GraspPlan { pushes: Pushes::of(&[drag]).expect("one push"), ..plan },
        None => plan,
    }
}

/// The drag that slides `o` to the nearest place where the hand open to `opening` clears
/// every wall with its closing axis along x or along y, `SLIDE_MARGIN` inside it; `None` when
/// the slide would be shorter than `SLIDE_LEAST` or longer than `SLIDE_MOST`.
fn slide_off_walls(obs: &Observation, hand: &HandEnvelope, o: &ObservedObject, opening: f32) -> Option<Push> {
    let reach = 0.5 * opening + hand.outer_reach + SLIDE_MARGIN;
    let side = hand.outer_half_width.max(hand.far_half_width) + SLIDE_MARGIN;
    let at = o.position.truncate();
    let goal = [Vec2::new(reach, side), Vec2::new(side, reach)]
        .into_iter()
        .filter_map(|inset| {
            let (lo, hi) = (obs.floor_min + inset, obs.floor_max - inset);
            lo.cmple(hi).all().then(|| at.clamp(lo, hi))
        })
        .min_by(|a, b| a.distance_squared(at).total_cmp(&b.distance_squared(at)))?;
    let length = goal.distance(at);
    if !(SLIDE_LEAST..=SLIDE_MOST).contains(&length) {
        return None;
    }
    // the wrist keeps its turn: the hand drags alike whichever way it faces
    let yaw = obs.tcp_yaw + hand.closing_yaw;
    let slide = goal - at;
    let (press, stroke) = match o.crown {
        // a flat top pressed behind its middle: a cube dragged on a floor of its own friction
        // (0.5) pressed at its middle stands at the edge of tipping over its leading edge
        Crown::Flat => (at - slide.normalize() * PRESS_BEHIND * o.reach_along(slide.normalize()), slide),
        // pressed on its top it rolls at half the hand's speed, across a ridge's line and every
        // way on a dome; along its line a lying cylinder slides
        Crown::Dome => (at, 2.0 * slide),
        Crown::Ridge { along, .. } => (at, 2.0 * slide - along * slide.dot(along)),
    };
    // the fingertip that presses (the Barrett's finger 3, half the fingertips' closed
    // aperture out along the closing axis) over the press point
    let tip = Vec2::from_angle(yaw) * 0.5 * hand.aperture_offset;
    let (lo, hi) = (obs.floor_min + Vec2::splat(SLIDE_MARGIN), obs.floor_max - Vec2::splat(SLIDE_MARGIN));
    let z = o.top() - PRESS_BELOW;
    Some(Push { from: (press - tip).extend(z), to: (press + stroke).clamp(lo, hi).extend(z) - tip.extend(0.0), yaw, press: true })
}

/// The best plan over every object as a seed, each with its p - 1 nearest neighbours, among
/// the grasps `candidates_of` offers for them: by `rank`, then the least cost, the wrist's
/// turn to the grasp included (`TURN_COST`).
pub(super) fn best_plan_by(obs: &Observation, hand: &HandEnvelope, p: u32, candidates_of: &Candidates) -> Option<GraspPlan> {
    best_plan_of(obs, hand, p, candidates_of, Finish::Hopeful)
}

/// Whether a plan of `rank` at `cost` takes the place of the best so far: it ranks higher, or
/// as high at a lower cost.
fn beats(best: &Option<(Rank, GraspPlan, f32)>, rank: Rank, cost: f32) -> bool {
    best.as_ref().map_or(true, |(theirs, _, their_cost)| rank > *theirs || (rank == *theirs && cost < *their_cost))
}

/// Which candidates `best_plan_of` makes every check for.
#[derive(Copy, Clone, PartialEq)]
enum Finish {
    /// those that may still beat the best so far
    Hopeful,
    /// all of them: the same plan, slower (for checking that it is)
    #[cfg(test)]
    All,
}

fn best_plan_of(obs: &Observation, hand: &HandEnvelope, p: u32, candidates_of: &Candidates, finish: Finish) -> Option<GraspPlan> {
    let seeds = seeds(obs);
    let seen = Seen::new(obs);
    let mut best: Option<(Rank, GraspPlan, f32)> = None;
    for &seed in &seeds {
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
        // the seed with p - 1 of its nearest neighbours: every choice among the nearest few,
        // the nearest first (a set wider than the hand or sweeping in others ranks low)
        others.truncate(NEIGHBOURS.max(p as usize - 1));
        for chosen in choices(others.len(), p as usize - 1) {
            let members: Vec<usize> = std::iter::once(seed).chain(chosen.iter().map(|&k| others[k])).collect();
            let set: Vec<&ObservedObject> = members.iter().map(|&i| &obs.objects[i]).collect();
            let cover = cover_distance(obs, &members, &set);
            let level = side_by_side(&set);
            for (mut c, cost) in candidates_of(&seen, hand, &set, p) {
                let covered = cover < 0.5 * c.plan.opening;
                c.plan.feasible &= !covered && level;
                let cost = cost + TURN_COST * hand.turn_to(c.plan.yaw, obs.tcp_yaw);
                // the most it can rank, its checks against every object still pending: a
                // candidate that would not beat the best even so is not finished
                if finish == Finish::Hopeful && !beats(&best, rank(obs, &c, covered, level, p), cost) {
                    continue;
                }
                c.finish(&seen, hand, p);
                let mine = rank(obs, &c, covered, level, p);
                if beats(&best, mine, cost) {
                    best = Some((mine, c.plan, cost));
                }
            }
        }
    }
    best.map(|(_, plan, _)| plan)
}

impl Strategy for TopDown {
    fn name(&self) -> &'static str {
        "topdown"
    }

    fn unsuitable(&self, hand: &HandEnvelope, _scenario: Scenario) -> Option<String> {
        (hand.opens_by != OpensBy::Aperture).then(|| format!("the top-down multi-object grasp is for hands that open to an aperture, not {}", hand.name))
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
        match hand.baseline {
            BaselineStrategy::ClusterDrag => super::ClusterDrag.unsuitable(hand, scenario),
            BaselineStrategy::Topdown => TopDown::default().unsuitable(hand, scenario),
        }
    }

    /// The top-down pick of one object; a cluster-and-drag hand picks one by its own grasp.
    fn plan(&self, observation: &Observation, hand: &HandEnvelope, _p: u32) -> Option<GraspPlan> {
        if hand.baseline == BaselineStrategy::ClusterDrag {
            return super::ClusterDrag.plan(observation, hand, 1);
        }
        best_plan(observation, hand, 1).map(|mut plan| {
            plan.regrasp = false;
            plan
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_scenes::{cube_at, hand, observation};
    use super::*;

    fn barrett() -> HandEnvelope {
        hand("barrett_bh8")
    }

    #[test]
    fn a_footprint_reaches_along_an_axis_by_its_sides_projected() {
        let o = ObservedObject { footprint: Vec2::new(0.02, 0.01), ..cube_at(0.0, 0.0, 30f32.to_radians()) };
        let (c, s) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
        assert!((o.reach_along(Vec2::X) - (0.02 * c + 0.01 * s)).abs() < 1e-6);
        assert!((o.reach_along(Vec2::Y) - (0.02 * s + 0.01 * c)).abs() < 1e-6);
    }

    /// A cube in a corner of the bin, 12.5 mm from two walls: no open Barrett clears both, so
    /// its single pick drags it off them first, to where the pick clears the walls; the same
    /// cube in the middle of the floor, and the Robotiq in the corner (its pads reach 8 mm past
    /// the opening), drag nothing.
    #[test]
    fn a_single_pick_drags_a_cube_out_of_a_corner_first() {
        let corner = cube_at(0.12, -0.07, 0.0);
        let plan = SinglePick.plan(&observation(vec![corner]), &barrett(), 1).unwrap();
        let [drag] = plan.pushes.as_slice() else { panic!("one drag: {plan:?}") };
        assert!(drag.press, "{drag:?}");
        let stroke = (drag.to - drag.from).truncate();
        assert!(stroke.x < -0.01 && stroke.y > 0.01, "off both walls: {stroke:?}");
        // the cube where the stroke leaves it (a flat top slides with the hand)
        let moved = cube_at(0.12 + stroke.x, -0.07 + stroke.y, 0.0);
        let after = SinglePick.plan(&observation(vec![moved]), &barrett(), 1).unwrap();
        assert!(after.pushes.is_empty() && after.feasible, "{after:?}");
        let middle = SinglePick.plan(&observation(vec![cube_at(0.0, 0.0, 0.0)]), &barrett(), 1).unwrap();
        assert!(middle.pushes.is_empty(), "{middle:?}");
        let robotiq = SinglePick.plan(&observation(vec![corner]), &hand("robotiq_2f85"), 1).unwrap();
        assert!(robotiq.pushes.is_empty() && robotiq.feasible, "{robotiq:?}");
    }

    #[test]
    fn a_single_pick_closes_across_the_faces_of_a_turned_cube() {
        let turned = 30f32.to_radians();
        let plan = SinglePick.plan(&observation(vec![cube_at(0.0, 0.0, turned)]), &barrett(), 1).unwrap();
        assert!(plan.feasible && plan.predicted == 1, "{plan:?}");
        let off = (plan.yaw - turned).rem_euclid(std::f32::consts::FRAC_PI_2);
        assert!(off < 1e-4 || off > std::f32::consts::FRAC_PI_2 - 1e-4, "closing axis {:.3} rad off the faces", off);
        // the opening is the cube's width plus the clearance, not its diagonal
        assert!((plan.opening - (0.035 + 2.0 * CLEARANCE)).abs() < 1e-4, "{}", plan.opening);
    }

    /// A cube alone, its faces alike a quarter turn apart: each hand closes across the face
    /// its wrist turns to soonest from wherever it stands, an eighth of a turn at most.
    #[test]
    fn a_single_pick_takes_the_face_the_wrist_turns_to_soonest() {
        use std::f32::consts::{FRAC_PI_2, FRAC_PI_4};
        let turned = 20f32.to_radians();
        for name in ["barrett_bh8", "robotiq_2f85"] {
            let hand = hand(name);
            for k in 0..12 {
                let tcp_yaw = -3.0 + 0.5 * k as f32;
                let obs = Observation { tcp_yaw, ..observation(vec![cube_at(0.0, 0.0, turned)]) };
                let plan = SinglePick.plan(&obs, &hand, 1).unwrap();
                assert!(plan.feasible, "{name}: {plan:?}");
                let off = (plan.yaw - turned).rem_euclid(FRAC_PI_2);
                assert!(off < 1e-4 || off > FRAC_PI_2 - 1e-4, "{name}: closing axis {off:.3} rad off the faces");
                let turn = hand.turn_to(plan.yaw, tcp_yaw);
                assert!(turn <= FRAC_PI_4 + 1e-4, "{name}: the wrist at {tcp_yaw} turns {turn:.3} rad to the grasp at {}", plan.yaw);
            }
        }
    }

    /// A low object lying alone (20 x 35 mm footprint, 20 mm high, like a lying cuboid):
    /// the Barrett's TCP goes as low as its planned opening lets the open fingers clear the
    /// floor, so the pads meet it below its middle; a 6 mm one is out of its reach.
    #[test]
    fn the_barrett_takes_a_low_object_as_low_as_its_opening_allows() {
        let hand = barrett();
        let low = |h: f32| ObservedObject {
            position: Vec3::new(0.0, 0.0, h),
            half_extents: Vec3::new(0.0175, 0.01, h),
            footprint: Vec2::new(0.0175, 0.01),
            ..cube_at(0.0, 0.0, 0.0)
        };
        let plan = SinglePick.plan(&observation(vec![low(0.01)]), &hand, 1).unwrap();
        assert!(plan.feasible, "{plan:?}");
        let floor_limit = hand.reach_below_at(plan.opening) + FLOOR_GAP;
        assert!((plan.position.z - floor_limit.max(0.01 + 0.3 * 0.01 + hand.contact_below)).abs() < 1e-6, "{plan:?}");
        // below the one allowance for every opening (the fingers at 60 mm)
        assert!(plan.position.z < hand.reach_below + FLOOR_GAP - 0.003, "{plan:?}");
        assert!(plan.position.z - hand.edge_below_at(0.02) <= 0.01, "pads meet it above its middle: {plan:?}");
        let flat = SinglePick.plan(&observation(vec![low(0.003)]), &hand, 1).unwrap();
        assert!(!flat.feasible, "{flat:?}");
    }

    /// Alone on the floor, a ball is grasped off the palm axis, midway between finger 3's
    /// centre line and finger 1's (or 2's), and a cube of the same size on it.
    #[test]
    fn the_barrett_pinches_a_ball_off_its_palm_axis_and_grips_a_cube_on_it() {
        let hand = barrett();
        let ball = ObservedObject { rounded: true, ..cube_at(0.0, 0.0, 0.0) };
        for (object, off) in [(ball, hand.pinch_offset), (cube_at(0.0, 0.0, 0.0), 0.0)] {
            let plan = SinglePick.plan(&observation(vec![object]), &hand, 1).unwrap();
            let across = Vec2::new(-plan.yaw.sin(), plan.yaw.cos());
            let shift = plan.position.truncate().dot(across).abs();
            assert!((shift - off).abs() < 1e-5, "rounded {}: centre {shift} m off the object across the closing axis: {plan:?}", object.rounded);
        }
        assert!((hand.pinch_offset - 0.0125).abs() < 1e-6);
    }

    /// Each hand meets a ball at its widest section, the TCP `contact_below` over its centre,
    /// and a cube of the same size 0.3 half heights higher, both no lower than the floor allows.
    #[test]
    fn a_ball_is_met_at_its_equator_and_a_cube_above_its_middle() {
        let cube = cube_at(0.0, 0.0, 0.0);
        let ball = ObservedObject { rounded: true, ..cube };
        // the Barrett's fingertips reach little below its TCP: there the rule decides, not the
        // floor
        for (hand, above_the_floor) in [(barrett(), true), (hand("robotiq_2f85"), false)] {
            let [ball_z, cube_z] = [(ball, 0.0), (cube, 0.3 * cube.half_extents.z)].map(|(object, rise)| {
                let plan = SinglePick.plan(&observation(vec![object]), &hand, 1).unwrap();
                let floor_limit = hand.reach_below_at(plan.opening) + FLOOR_GAP;
                let expected = (object.position.z + rise + hand.contact_below).max(floor_limit);
                assert!((plan.position.z - expected).abs() < 1e-6, "{} rounded {}: TCP at {} m, not {expected}", hand.name, object.rounded, plan.position.z);
                plan.position.z
            });
            if above_the_floor {
                assert!(ball_z < cube_z - 0.004, "ball {ball_z} m, cube {cube_z} m");
            }
        }
    }

    #[test]
    fn finger_3_alone_lands_on_less_than_fingers_1_and_2_side_by_side() {
        let hand = barrett();
        let centre = Vec3::new(0.0, 0.0, 0.033);
        // 45 mm along the closing axis, 35 mm across it: clear of finger 3 (12.5 mm wide each
        // side) at +x, under finger 1 or 2 (37.5 mm) at -x
        let beside_3 = observation(vec![cube_at(0.0, 0.0, 0.0), cube_at(0.045, 0.035, 0.0)]);
        let beside_12 = observation(vec![cube_at(0.0, 0.0, 0.0), cube_at(-0.045, 0.035, 0.0)]);
        assert_eq!(landing_depth(&Seen::new(&beside_3), &hand, centre, Vec2::X, 0.059, hand.reach_below_at(0.059)), 0.0);
        assert!(landing_depth(&Seen::new(&beside_12), &hand, centre, Vec2::X, 0.059, hand.reach_below_at(0.059)) > 0.0);
        // the planner turns finger 3 towards the neighbour
        let plan = SinglePick.plan(&beside_12, &hand, 1).unwrap();
        assert!(plan.feasible, "{plan:?}");
        let axis = Vec2::new(plan.yaw.cos(), plan.yaw.sin());
        assert!(axis.dot(Vec2::new(-0.045, 0.035)) > 0.0, "finger 3 points away from the neighbour: {plan:?}");
    }

    #[test]
    fn a_clear_object_below_the_top_is_grasped_and_one_under_another_is_not() {
        let hand = hand("robotiq_2f85");
        // on top: a 100 mm box, wider than the 85 mm stroke, resting on cube 0; cube 2 lies
        // clear on the floor, below the top layer. Only cube 2 can be grasped: the box is too
        // wide, and the fingers around cube 0 would land on it
        let wide = ObservedObject {
            position: Vec3::new(0.0, 0.0, 0.045),
            half_extents: Vec3::new(0.05, 0.05, 0.01),
            footprint: Vec2::splat(0.05),
            ..cube_at(0.0, 0.0, 0.0)
        };
        let obs = observation(vec![cube_at(0.0, 0.0, 0.0), wide, cube_at(0.09, 0.0, 0.0)]);
        let plan = SinglePick.plan(&obs, &hand, 1).unwrap();
        assert!(plan.feasible && plan.predicted == 1, "{plan:?}");
        assert!((plan.position.truncate() - Vec2::new(0.09, 0.0)).length() < 0.02, "not cube 2: {plan:?}");
    }

    #[test]
    fn two_elongated_objects_are_taken_side_by_side_not_end_to_end() {
        let hand = hand("robotiq_2f85");
        // 20 x 10 mm footprints, long axes along x: object 1 lies end to end with object 0
        // (a 41 mm row), object 2 beside it (a 42 mm row across their long axes)
        let bar = |x: f32, y: f32| ObservedObject {
            position: Vec3::new(x, y, 0.005),
            half_extents: Vec3::new(0.01, 0.005, 0.005),
            footprint: Vec2::new(0.01, 0.005),
            ..cube_at(x, y, 0.0)
        };
        let obs = observation(vec![bar(0.0, 0.0), bar(0.021, 0.0), bar(0.0, 0.032)]);
        let axis = |plan: &GraspPlan| Vec2::from_angle(plan.yaw);
        assert!(along_a_long_axis(&[&obs.objects[0]], Vec2::X) && !along_a_long_axis(&[&obs.objects[0]], Vec2::Y));
        let plan = TopDown.plan(&obs, &hand, 2).unwrap();
        assert!(plan.feasible && plan.predicted == 2, "{plan:?}");
        assert!(axis(&plan).dot(Vec2::Y).abs() > 0.9, "closes along {:?}, the long axes: {plan:?}", axis(&plan));
    }

    #[test]
    fn an_object_over_the_set_covers_it() {
        let hand = hand("robotiq_2f85");
        // a 20 mm cube resting on cube 0, inside the opening around it: cube 0 is covered,
        // the small cube and cube 2 on the floor beside are not
        let small =
            ObservedObject { position: Vec3::new(0.008, 0.0, 0.045), half_extents: Vec3::splat(0.01), footprint: Vec2::splat(0.01), ..cube_at(0.0, 0.0, 0.0) };
        let obs = observation(vec![cube_at(0.0, 0.0, 0.0), small, cube_at(0.09, 0.0, 0.0)]);
        let covered = |i: usize| {
            let plan = grasp_of(&Seen::new(&obs), &hand, &[&obs.objects[i]], 1, 0.0, Vec2::ZERO, CLEARANCE).0.plan;
            cover_distance(&obs, &[i], &[&obs.objects[i]]) < 0.5 * plan.opening
        };
        assert!(covered(0));
        assert!(!covered(1));
        assert!(!covered(2));
        // and the plan for one object takes the small cube or cube 2, not cube 0 under it
        let plan = SinglePick.plan(&obs, &hand, 1).unwrap();
        assert!(plan.feasible && plan.position.truncate().length() > 0.004, "{plan:?}");
    }

    #[test]
    fn a_neighbour_beside_the_opening_that_reaches_under_a_finger_is_landed_on() {
        let hand = barrett();
        // centre 20 mm along the axis towards fingers 1 and 2 (inside half the 59 mm
        // opening), 50 mm across: outside the closing box, but its side reaches 37.5 mm
        // along, under a finger
        let obs = observation(vec![cube_at(0.0, 0.0, 0.0), cube_at(-0.02, 0.05, 0.0)]);
        let centre = Vec3::new(0.0, 0.0, 0.033);
        assert_eq!(swept(&Seen::new(&obs), &hand, centre, Vec2::X, 0.059, hand.reach_below_at(0.059)), 1);
        assert!(landing_depth(&Seen::new(&obs), &hand, centre, Vec2::X, 0.059, hand.reach_below_at(0.059)) > 0.0);
        // moved out of the fingers' width, it is clear
        let clear = observation(vec![cube_at(0.0, 0.0, 0.0), cube_at(-0.02, 0.06, 0.0)]);
        assert_eq!(landing_depth(&Seen::new(&clear), &hand, centre, Vec2::X, 0.059, hand.reach_below_at(0.059)), 0.0);
    }

    /// The Barrett at a 59 mm opening, its TCP 45 mm up over the origin, closing along x:
    /// what the crown tests land objects under.
    struct UnderFinger {
        hand: HandEnvelope,
        opening: f32,
        reach: f32,
        centre: Vec3,
        /// half the opening: where each finger's strip starts along x [m]
        inner: f32,
        /// the fingertips' underside [m]
        lowest: f32,
        /// how steeply the underside rises out from the fingertips
        k: f32,
    }

    impl UnderFinger {
        fn new() -> Self {
            let (hand, opening, z) = (barrett(), 0.059, 0.045);
            let reach = hand.reach_below_at(opening);
            let k = hand.outer_rise / hand.outer_reach;
            UnderFinger { hand, opening, reach, centre: Vec3::new(0.0, 0.0, z), inner: 0.5 * opening, lowest: z - reach, k }
        }

        fn landing(&self, o: ObservedObject) -> f32 {
            landing_depth(&Seen::new(&observation(vec![o])), &self.hand, self.centre, Vec2::X, self.opening, self.reach)
        }

        /// The most an object's top (its height at a point of the plane, `None` off it)
        /// stands above the underside over fingers 1 and 2's strip (at -x), at 600 x 600
        /// points of it [m].
        fn most_on_grid(&self, top: impl Fn(Vec2) -> Option<f32>) -> f32 {
            let mut most = f32::MIN;
            for i in 0..=600 {
                for j in 0..=600 {
                    let a = self.inner + self.hand.outer_reach * i as f32 / 600.0;
                    let c = self.hand.outer_half_width * (2.0 * j as f32 / 600.0 - 1.0);
                    if let Some(h) = top(Vec2::new(-a, c)) {
                        most = most.max(h - (self.lowest + self.k * (a - self.inner)));
                    }
                }
            }
            most
        }
    }

    /// A domed object (`Crown::Dome`) on the floor at (x, y): footprint radii
    /// `radii` along and across its footprint frame turned by `yaw`, height 2 `half_height`.
    fn dome_at(x: f32, y: f32, yaw: f32, radii: Vec2, half_height: f32) -> ObservedObject {
        let (c, s) = (yaw.cos(), yaw.sin());
        let half = Vec2::new((radii.x * c).hypot(radii.y * s), (radii.x * s).hypot(radii.y * c));
        ObservedObject {
            position: Vec3::new(x, y, half_height),
            half_extents: half.extend(half_height),
            yaw,
            footprint: radii,
            rounded: true,
            crown: Crown::Dome,
            ..cube_at(x, y, yaw)
        }
    }

    #[test]
    fn a_dome_under_a_finger_is_landed_on_as_deep_as_its_cap_stands_over_the_underside() {
        let f = UnderFinger::new();
        let (inner, lowest, k) = (f.inner, f.lowest, f.k);
        let landing = |o: ObservedObject| f.landing(o);
        // a 35 mm ball 20 mm out past finger 3's inner face: its cap meets the underside,
        // rising at k, highest above it where the cap's slope is k (r k / sqrt(1 + k^2) short
        // of its centre), by r sqrt(1 + k^2) - k (a0 - inner) over its centre's height
        let (r, a0) = (0.0175, inner + 0.02);
        let ball = landing(dome_at(a0, 0.0, 0.0, Vec2::splat(r), r));
        let expected = r + r * (1.0 + k * k).sqrt() - k * (a0 - inner) - lowest;
        assert!(expected > 0.003, "the case lands: {expected}");
        assert!((ball - expected).abs() < 5e-5, "ball {ball} against {expected}");
        // a box of the same footprint stands at its full height at its near edge
        let boxed = landing(ObservedObject { position: Vec3::new(a0, 0.0, r), ..cube_at(a0, 0.0, 0.0) });
        assert!((boxed - (2.0 * r - lowest - k * (a0 - r - inner))).abs() < 1e-6 && boxed > ball + 0.005, "box {boxed}, ball {ball}");
        // a lying ellipsoid turned 35 degrees, off the axis under fingers 1 and 2: against the
        // highest its cap stands over the underside at 600 x 600 points of the finger's strip
        let (yaw, radii, hz) = (35f32.to_radians(), Vec2::new(0.0175, 0.0125), 0.0125);
        let o = dome_at(-inner - 0.004, 0.021, yaw, radii, hz);
        let (fx, fy) = (Vec2::from_angle(yaw), Vec2::from_angle(yaw).perp());
        let most = f.most_on_grid(|p| {
            let d = p - o.position.truncate();
            let q = (d.dot(fx) / radii.x).powi(2) + (d.dot(fy) / radii.y).powi(2);
            (q <= 1.0).then(|| hz + hz * (1.0 - q).sqrt())
        });
        let turned = landing(o);
        assert!(most > 0.002 && (turned - most).abs() < 5e-5, "ellipsoid {turned} against {most} on the grid");
        // moved clear of the fingers' underside, neither is landed on
        assert_eq!(landing(dome_at(a0, 0.0, 0.0, Vec2::splat(r), r - 0.01)), 0.0);
    }

    /// A cylinder of radius `r` and half length `l` lying on the floor at (x, y), its axis
    /// turned by `yaw`, as a pose estimate without noise sees it.
    fn lying_cylinder_at(x: f32, y: f32, yaw: f32, r: f32, l: f32) -> ObservedObject {
        let rotation = engine::Quat::from_rotation_z(yaw) * engine::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let (c, s) = (yaw.cos().abs(), yaw.sin().abs());
        ObservedObject {
            position: Vec3::new(x, y, r),
            rotation,
            half_extents: Vec3::new(l * c + r * s, l * s + r * c, r),
            yaw,
            footprint: Vec2::new(l, r),
            rounded: true,
            crown: Crown::of(&engine::ShapeDef::Cylinder { radius: r, half_height: l }, rotation),
            ..cube_at(x, y, yaw)
        }
    }

    #[test]
    fn a_lying_cylinder_under_a_finger_is_landed_on_as_deep_as_its_ridge_stands_over_the_underside() {
        let f = UnderFinger::new();
        let (inner, lowest, k) = (f.inner, f.lowest, f.k);
        let landing = |o: ObservedObject| f.landing(o);
        let (r, l, a0) = (0.0175, 0.0175, inner + 0.02);
        // its axis across the finger: the circle of its section under the rising underside,
        // as a ball's (r sqrt(1 + k^2) - k (a0 - inner) over its centre)
        let across = lying_cylinder_at(a0, 0.0, std::f32::consts::FRAC_PI_2, r, l);
        assert!(matches!(across.crown, Crown::Ridge { .. }), "{:?}", across.crown);
        let expected = r + r * (1.0 + k * k).sqrt() - k * (a0 - inner) - lowest;
        let across = landing(across);
        assert!(expected > 0.003 && (across - expected).abs() < 5e-5, "across: {across} against {expected}");
        // along the finger: its full height from its near end
        let along = landing(lying_cylinder_at(a0, 0.0, 0.0, r, l));
        let flat = 2.0 * r - lowest - k * (a0 - l - inner);
        assert!((along - flat).abs() < 1e-5, "along: {along} against {flat}");
        // turned 30 degrees, off the axis under fingers 1 and 2: against the highest its top
        // stands over the underside at 600 x 600 points of the finger's strip
        let (yaw, x, y) = (30f32.to_radians(), -inner - 0.006, 0.02);
        let axis = Vec2::from_angle(yaw);
        let most = f.most_on_grid(|p| {
            let d = p - Vec2::new(x, y);
            let (s, w) = (d.dot(axis), d.perp_dot(axis));
            (s.abs() <= l && w.abs() <= r).then(|| r + (r * r - w * w).sqrt())
        });
        let turned = landing(lying_cylinder_at(x, y, yaw, r, l));
        assert!(most > 0.002 && (turned - most).abs() < 5e-5, "turned: {turned} against {most} on the grid");
        // standing, its top is flat
        let standing = ObservedObject { rotation: engine::Quat::IDENTITY, ..lying_cylinder_at(a0, 0.0, 0.0, r, l) };
        assert_eq!(Crown::of(&engine::ShapeDef::Cylinder { radius: r, half_height: l }, standing.rotation), Crown::Flat);
    }

    #[test]
    fn two_objects_are_taken_together_only_where_they_stand_level() {
        let hand = hand("robotiq_2f85");
        // a flat 25 x 25 x 20 mm box on the floor, one on a 20 mm layer beside it (their
        // heights share nothing: the pads' squeeze cannot pass from one to the other), and a
        // third on the floor beside the first the other way, level with it
        let flat = |x: f32, y: f32, z: f32| ObservedObject {
            position: Vec3::new(x, y, z),
            half_extents: Vec3::new(0.0125, 0.0125, 0.01),
            footprint: Vec2::splat(0.0125),
            ..cube_at(x, y, 0.0)
        };
        let (low, raised, far) = (flat(0.0, 0.0, 0.01), flat(0.0, 0.027, 0.03), flat(-0.027, 0.0, 0.01));
        assert!(!side_by_side(&[&low, &raised]));
        assert!(side_by_side(&[&low, &far]));
        // overlapping by half the thinner one's height is enough
        assert!(side_by_side(&[&low, &flat(0.0, 0.027, 0.02)]));
        let obs = observation(vec![low, raised, far]);
        let plan = TopDown.plan(&obs, &hand, 2).unwrap();
        assert!(plan.feasible && plan.position.y.abs() < 0.004 && plan.position.x < 0.0, "not the two on the floor: {plan:?}");
        // with only the raised pair there is no feasible plan of two
        let obs = observation(vec![low, raised]);
        assert!(!TopDown.plan(&obs, &hand, 2).unwrap().feasible);
    }

    /// An elongated round object (a lying 35 x 25 mm ellipsoid's footprint) is squeezed only
    /// across its long axis, the Barrett's hand either way round; a cube of the same
    /// footprint is also turned 15 degrees and closed along its long side.
    #[test]
    fn a_single_pick_squeezes_an_elongated_round_object_across_its_long_axis_only() {
        let long = 20f32.to_radians();
        let shaped = |rounded: bool| ObservedObject {
            position: Vec3::new(0.0, 0.0, 0.0125),
            half_extents: Vec3::new(0.0175, 0.0125, 0.0125),
            footprint: Vec2::new(0.0175, 0.0125),
            rounded,
            ..cube_at(0.0, 0.0, long)
        };
        // the closing axis's turn off the object's long axis, folded into 0 .. 90 degrees
        let turns = |o: &ObservedObject| -> Vec<f32> {
            candidates(&Seen::new(&observation(vec![*o])), &barrett(), &[o], 1)
                .iter()
                .map(|(c, _)| {
                    let off = (c.plan.yaw - long).to_degrees().rem_euclid(180.0);
                    off.min(180.0 - off)
                })
                .collect()
        };
        let ellipsoid = turns(&shaped(true));
        assert!(ellipsoid.iter().all(|t| (t - 90.0).abs() < 1e-3), "{ellipsoid:?}");
        let boxed = turns(&shaped(false));
        assert!(boxed.iter().any(|t| t.abs() < 1e-3) && boxed.iter().any(|t| (t - 75.0).abs() < 1e-3), "{boxed:?}");
    }

    #[test]
    fn a_single_pick_squeezes_through_the_middle_half_of_the_object() {
        // in the middle of the floor no wall moves a candidate, so its centre lies off the
        // cube's only by the shifts tried: across the closing axis at most half of 17.5 mm
        let cube = cube_at(0.0, 0.0, 0.0);
        let obs = observation(vec![cube]);
        let offsets: Vec<f32> = candidates(&Seen::new(&obs), &barrett(), &[&cube], 1)
            .iter()
            .map(|(c, _)| (c.plan.position.truncate() - cube.position.truncate()).dot(Vec2::from_angle(c.plan.yaw).perp()).abs())
            .collect();
        let widest = offsets.iter().fold(0.0f32, |a, &b| a.max(b));
        assert!(widest <= ACROSS_SHARE * 0.0175 + 1e-5, "{widest}");
        assert!(widest > 0.007, "no shift across tried: {widest}");
    }

    /// Random piles of 30 cubes, lying bars and balls, some on a second layer, with missed
    /// spots and a turned wrist: the plan from the candidates that may still win is the plan
    /// from all of them, to the bit, for both top-down hands and one to three objects.
    #[test]
    fn a_plan_finishes_only_the_candidates_that_may_win_and_is_the_same() {
        let mut rng = crate::rng::Rng::new(17);
        for pile in 0..6 {
            let mut objects = Vec::new();
            for i in 0..30 {
                let (x, y) = (-0.13 + 0.26 * rng.f32(), -0.085 + 0.17 * rng.f32());
                let base = cube_at(x, y, std::f32::consts::TAU * rng.f32());
                let mut o = match i % 3 {
                    0 => base,
                    1 => ObservedObject { footprint: Vec2::new(0.03, 0.01), rounded: true, ..base },
                    _ => ObservedObject { rounded: true, ..base },
                };
                if rng.f32() < 0.25 {
                    o.position.z += 0.035;
                }
                o.id = i;
                objects.push(o);
            }
            let mut obs = observation(objects);
            obs.missed = vec![Vec2::new(rng.f32() * 0.1, 0.0)];
            obs.tcp_yaw = rng.f32() * 3.0;
            for name in ["robotiq_2f85", "barrett_bh8"] {
                let hand = hand(name);
                for p in 1..=3 {
                    let hopeful = best_plan_of(&obs, &hand, p, &candidates, Finish::Hopeful);
                    let all = best_plan_of(&obs, &hand, p, &candidates, Finish::All);
                    assert!(hopeful.is_some());
                    assert_eq!(hopeful, all, "pile {pile}, {name}, p = {p}");
                }
            }
        }
    }
}
