//! One OPO round (SPEC 2.1) and the transfer that follows it in APT and PTA (SPEC 2.2).
//!
//! Phase boundaries: t0 when the round starts (the target is given), t1 when the approach
//! ends (the hand at the grasp pose, opened, ready to close), t2 when the arm starts to rise
//! (after closing and any re-grasp), t3 when it stops rising. Then a 3 s hold and the count.

use engine::{BodyId, Vec3};

use super::count::{held, touching_hand, Counting};
use super::failure::RoundStages;
use super::world::{Interrupt, Phase, TrialWorld, PRESS_WAIT};
use crate::hands::{Grip, Opening, SteppingRoutine};
use crate::rng::Rng;
use crate::strategies::{GraspPlan, HandEnvelope, OpensBy, Push, Pushes, DRAG_AFTER};
use crate::trial::RoundRecord;

/// the hold before counting [s]
pub const HOLD: f64 = 3.0;
/// how high above the grasp the approach starts [m]
const APPROACH_CLEARANCE: f32 = 0.08;
/// how far above the rim the lift ends [m]
const LIFT_ABOVE_RIM: f32 = 0.12;
/// longest wait for the fingers to stall or close [s]
const CLOSE_TIMEOUT: f64 = 4.0;
/// longest wait for the fingers to open [s]
const OPEN_TIMEOUT: f64 = 3.0;
/// a re-grasp opens to this share of the plan's opening, so loose extras fall away
const REGRASP_OPENING: f32 = 0.8;
/// how fast a push moves: slow enough that the pushed object slides without tumbling [m/s]
/// [assumption]
const PUSH_SPEED: f32 = 0.05;

/// What a round did.
pub struct RoundOutcome {
    pub record: RoundRecord,
    /// the objects in the hand after the hold
    pub held: Vec<BodyId>,
    /// where the hand closed: the last descent's plan (before `explore`'s errors) [m]
    pub closed_at: glam::Vec2,
}

/// The opening a plan commands the hand to, `share` of the plan's width (1 before the grasp,
/// less to loosen for a re-grasp; a pre-shape stays as planned).
pub fn opening_for(env: &HandEnvelope, plan: &GraspPlan, share: f32) -> Opening {
    let width = (plan.opening + env.aperture_offset) * share;
    match env.opens_by {
        OpensBy::Synergies => Opening::Synergies { close: plan.preclose, preshape: plan.preshape },
        OpensBy::Aperture if plan.tripod => Opening::Tripod(width),
        OpensBy::Aperture => Opening::Aperture(width),
    }
}

/// Looks at the bin again and plans the grasp, ranking last the grasps centred where the
/// round's descents so far came down (the plane points given); a round calls it after its
/// plan's pushes and after a descent stopped short.
pub type Relook<'r> = dyn FnMut(&TrialWorld, &[glam::Vec2], &mut Rng) -> Option<GraspPlan> + 'r;

/// Runs one OPO round for `plan`, aiming at `p`, from the hand's current pose. A plan that
/// pushes objects first pushes them during the approach (timed in `t_a`), then grasps as
/// `relook` plans from the scene the pushes left (its own pushes dropped), or as planned
/// when `relook` gives nothing. A descent the objects stop short of its depth (the fingers
/// landed on a neighbour) backs off to where it started and comes down again where `relook`
/// then plans, up to the world's `approach_tries` descents, as a robot whose wrist feels the
/// touch tries its next grasp; the hand closes after the last descent, wherever it ended.
#[allow(clippy::too_many_arguments)]
pub fn opo_round(
    world: &mut TrialWorld,
    env: &HandEnvelope,
    plan: &GraspPlan,
    p: u32,
    round: u32,
    rim: f32,
    counting: Counting,
    rng: &mut Rng,
    relook: &mut Relook,
) -> Result<RoundOutcome, Interrupt> {
    let t0 = world.time();
    let planned = plan;
    world.phase = Phase::Approach;
    let mut resolved = if plan.pushes.is_empty() {
        *plan
    } else {
        push_moves(world, env, plan.pushes.as_slice())?;
        relook_kept(world, relook, &[], rng).unwrap_or(*plan)
    };
    // where this round's descents came down: all but the last were stopped short
    let mut descended_at: Vec<glam::Vec2> = Vec::new();
    let (unperturbed, plan, yaw, descent) = loop {
        // what the strategy planned, its closing axis turned the way nearer the wrist's, and
        // what the arm does (with `explore`, the plan perturbed)
        resolved.yaw = env.nearest_yaw(resolved.yaw, world.tcp_yaw());
        let unperturbed = resolved;
        let plan = match world.explore {
            Some(explore) => explore.perturb(&resolved, env, world.seed, round),
            None => resolved,
        };
        // the TCP's yaw that lays the hand's closing axis along the plan's
        let yaw = plan.yaw - env.closing_yaw;
        let above = plan.position + Vec3::new(0.0, 0.0, APPROACH_CLEARANCE + 0.02);

        // approach: over the grasp, open, descend
        if env.spreads {
            world.hand.set_spread(plan.spread)?;
        }
        world.hand.open(opening_for(env, &plan, 1.0))?;
        world.move_tcp(above, yaw)?;
        world.until_grip(OPEN_TIMEOUT, |g| g != Grip::Opening)?;
        // a force-limited or guarded descent presses on fingers landing on the pile with a
        // bounded force instead of driving them into it
        let descent = world.descend(plan.position, yaw)?;
        descended_at.push(unperturbed.position.truncate());
        if !descent.landed || descended_at.len() >= world.approach_tries as usize {
            break (unperturbed, plan, yaw, descent);
        }
        // stopped short: back off, look again and come down where nothing stopped it yet
        world.move_tcp(above, yaw)?;
        if let Some(replanned) = relook_kept(world, relook, &descended_at, rng) {
            resolved = replanned;
        }
    };
    let plan = &plan;
    let target = plan.position;
    let t1 = world.time();
    let links = &world.shared.hand_bodies;
    let gripped = |world: &TrialWorld| world.object_indices(&touching_hand(&world.state, world.objects(), links));

    // grasp (and re-grasp)
    world.phase = Phase::Grasp;
    world.touched = Some(Vec::new());
    if plan.stepping {
        world.hand.step_close(SteppingRoutine::default(), rng.next_u64())?;
    } else {
        world.hand.close(Some(plan.force))?;
    }
    let mut at = target;
    if plan.drag != 0.0 {
        let t = world.time();
        world.run_until(t + DRAG_AFTER)?;
        at += Vec3::new(plan.yaw.cos(), plan.yaw.sin(), 0.0) * plan.drag;
        world.move_tcp(at, yaw)?;
    }
    world.until_grip(CLOSE_TIMEOUT, |g| matches!(g, Grip::Stalled | Grip::ClosedOnNothing))?;
    let touched = world.touched.take().unwrap_or_default();
    let at_contact = world.object_indices(&touched);
    if plan.regrasp {
        // open slightly and close again: loose extras fall away
        world.hand.open(opening_for(env, plan, REGRASP_OPENING))?;
        world.until_grip(OPEN_TIMEOUT, |g| g != Grip::Opening)?;
        world.hand.close(Some(plan.force))?;
        world.until_grip(CLOSE_TIMEOUT, |g| matches!(g, Grip::Stalled | Grip::ClosedOnNothing))?;
    }
    let t2 = world.time();
    let at_close = gripped(world);

    // lift
    world.phase = Phase::Lift;
    let lift = Vec3::new(at.x, at.y, rim + LIFT_ABOVE_RIM);
    world.move_tcp(lift, yaw)?;
    let t3 = world.time();
    let after_lift = world.object_indices(&held(world.model(), &world.state, world.objects(), links, rim, counting));

    // hold, then count
    world.phase = Phase::Hold;
    world.run_until(t3 + HOLD)?;
    let in_hand = held(world.model(), &world.state, world.objects(), links, rim, counting);
    let stages = RoundStages { p, landed: descent.landed, at_contact, at_close, after_lift, after_hold: world.object_indices(&in_hand) };

    let aperture = |plan: &GraspPlan| match env.opens_by {
        OpensBy::Synergies => plan.preshape,
        OpensBy::Aperture => plan.opening,
    } as f64;
    let record = RoundRecord {
        round,
        p,
        q: in_hand.len() as u32,
        t_approach: t1 - t0,
        t_grasp: t2 - t1,
        t_lift: t3 - t2,
        t_opo: t3 - t0,
        t_transfer: 0.0,
        x: target.x as f64,
        y: target.y as f64,
        z: target.z as f64,
        yaw: wrapped(plan.yaw),
        aperture: aperture(plan),
        grip_force: plan.force as f64,
        feasible: planned.feasible,
        pushes: planned.pushes.len() as u32,
        returning: false,
        failure: stages.failure(),
        grasp_depth: descent.depth as f64,
        approach_force: descent.force as f64,
        descents: descended_at.len() as u32,
        held: stages.after_hold,
        delivered: 0,
        plan_x: unperturbed.position.x as f64,
        plan_y: unperturbed.position.y as f64,
        plan_yaw: wrapped(unperturbed.yaw),
        plan_aperture: aperture(&unperturbed),
        observation: super::recorder::Recorder::round_observation(world),
    };
    Ok(RoundOutcome { record, held: in_hand, closed_at: unperturbed.position.truncate() })
}

/// A yaw as the rounds table records it, in [-pi, pi) [rad]: planners turn their closing
/// axes freely (the Barrett's by up to 285 degrees off an object's faces), and a table of
/// angles past a full turn reads as a bug.
fn wrapped(yaw: f32) -> f64 {
    crate::strategies::wrapped_yaw(yaw) as f64
}

/// `relook`'s plan, its pushes dropped (a round pushes once). When it plans nothing the grasp
/// stays the one planned before, and the record keeps the look that came from.
fn relook_kept(world: &mut TrialWorld, relook: &mut Relook, avoid: &[glam::Vec2], rng: &mut Rng) -> Option<GraspPlan> {
    let before = world.recorder.mark();
    let replanned = relook(world, avoid, rng);
    if replanned.is_none() {
        world.recorder.restore(before);
    }
    replanned.map(|plan| GraspPlan { pushes: Pushes::NONE, ..plan })
}

/// Pushes with the closed hand, from its current pose; ends clear above the last push. A hand
/// that opens to an aperture drags (`Push::press`) with its fingertips together at the TCP:
/// closed all the way, the Barrett's fingers curl up past each other and nothing of the hand
/// hangs below the TCP to press with.
fn push_moves(world: &mut TrialWorld, env: &HandEnvelope, pushes: &[Push]) -> Result<(), Interrupt> {
    let fingertips_together = pushes.first().is_some_and(|p| p.press) && env.opens_by == OpensBy::Aperture;
    if fingertips_together {
        // a Barrett that let go last round stands spread: its apertures are across the palm
        // at spread 0
        if env.spreads {
            world.hand.set_spread(0.0)?;
        }
        world.hand.open(Opening::Aperture(env.aperture_offset))?;
    } else {
        world.hand.close(None)?;
    }
    let above = |p: Vec3| p + Vec3::new(0.0, 0.0, APPROACH_CLEARANCE + 0.02);
    for (i, push) in pushes.iter().enumerate() {
        let yaw = push.yaw - env.closing_yaw;
        world.move_tcp(above(push.from), yaw)?;
        if i == 0 {
            // the hand's fingers done: together and still, or closed
            let (timeout, done): (f64, fn(Grip) -> bool) = if fingertips_together {
                (OPEN_TIMEOUT, |g| g != Grip::Opening)
            } else {
                (CLOSE_TIMEOUT, |g| matches!(g, Grip::Stalled | Grip::ClosedOnNothing))
            };
            world.until_grip(timeout, done)?;
        }
        if push.press {
            drag(world, push, yaw)?;
        } else {
            world.move_tcp(push.from, yaw)?;
            world.move_tcp_with(push.to, yaw, Some(PUSH_SPEED))?;
        }
        world.move_tcp(above(push.to), yaw)?;
    }
    Ok(())
}

/// A drag (`Push::press`): the hand comes down on the object's top pressing with at most the
/// arm's `guard_force` (the force-limited descent, held `PRESS_WAIT`), then strokes along in
/// force mode at that force (`TrialWorld::stroke_pressing`). Stopped by the guard and held still
/// instead, the fingers' own give let the force fall from 10-30 N to under 2 N before the
/// stroke began, and the fingertips slid over the object's top (`probe trial barrett_bh8
/// cube_m_s surface apt 10 1`, traced). A hand that meets nothing harder than the guard on the
/// way down came down beside the object and does not stroke.
fn drag(world: &mut TrialWorld, push: &Push, yaw: f32) -> Result<(), Interrupt> {
    let guard = world.shared.hand.params.guard_force();
    if world.move_tcp_limited(push.from, yaw, guard, PRESS_WAIT)? <= guard {
        return Ok(());
    }
    world.stroke_pressing(push.to.truncate(), yaw, guard, PUSH_SPEED)
}

/// The spread a spreading hand opens to when it lets go [rad]: the lab's pre-grasp spread
/// (`strategies::BARRETT_PAPER_SPREAD`, the three fingers 120 degrees apart). A ball that a
/// pile grasp had squeezed between fingers 1 and 2 at spread 0 stayed wedged there, pressed
/// with 6-8 N, while the fingers opened; it rode 11 cm sideways with them and fell outside the
/// target bin (`probe trial barrett_bh8 sphere_m_s pile apt 5 10`, traced through the release).
const RELEASE_SPREAD: f32 = crate::strategies::BARRETT_PAPER_SPREAD;

/// Moves what the hand holds over `to` (a bin centre at rim height `rim`), releases it, waits
/// for it to drop, and returns to `home`. Returns the transfer time (move, release, return).
///
/// The wrist keeps the yaw it grasped at: the drop and the way home need no heading, and the
/// next round turns from wherever the wrist stands (`Observation::tcp_yaw`). Turned back to
/// yaw 0 on the way over, the wrist's turn (up to a half turn, 3.7 s at the UR5e's wrist
/// limits) outlasted the move's translation (about 2 s) in many rounds.
pub fn transfer(world: &mut TrialWorld, to: glam::Vec2, rim: f32, home: Vec3) -> Result<f64, Interrupt> {
    let start = world.time();
    world.phase = Phase::Transfer;
    let over = Vec3::new(to.x, to.y, rim + LIFT_ABOVE_RIM);
    let yaw = world.tcp_yaw();
    world.move_tcp(over, yaw)?;
    world.hand.release();
    // fingers 1 and 2 side by side (the Barrett at spread 0) can keep an object wedged between
    // them, which opening does not free: they spread apart as they open
    if world.shared.envelope.spreads {
        world.hand.set_spread(RELEASE_SPREAD)?;
    }
    world.until_grip(OPEN_TIMEOUT, |g| g != Grip::Opening)?;
    // let the released objects land
    let t = world.time();
    world.run_until(t + 0.5)?;
    world.move_tcp(home, yaw)?;
    Ok(world.time() - start)
}
