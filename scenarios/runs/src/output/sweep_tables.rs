//! The tables `mog run` writes: `trials` (one row per trial), `rounds` (one row per OPO round
//! of every trial) and `summary` (one row per cell). `trials` and `rounds` are Hive-partitioned
//! datasets (`DIR/trials/shard=K/part-NNNNN.parquet`); `summary` is one file,
//! `DIR/summary.parquet`. The columns mirror `scenarios::trial::TrialRecord` and `RoundRecord`.

use super::table::table;
use scenarios::params::Word;
use scenarios::recording::{ObjectPose, RoundObservation};
use scenarios::trial::{RoundRecord, TrialRecord};

table! {
    /// One row per trial of a sweep. Times are simulated seconds, summed over the rounds of
    /// multi-round trials (APT, PTA); only `wall_seconds` is not deterministic.
    pub struct TrialRow in "trials" from (r: &TrialRecord, variant: u32) {
        /// unique in the sweep: cell position in the sorted cell list x 1,000,000 + `trial`
        trial_id: u64 [""] = r.spec.trial_id,
        /// `opo`, `apt` or `pta`
        protocol: &'static str [""] = r.spec.cell.protocol.name(),
        /// hand name (`mog list hands`)
        hand: String [""] = r.spec.cell.hand.clone(),
        /// object name (`mog list objects`)
        object: String [""] = r.spec.cell.object.clone(),
        /// `pile` or `surface`
        scenario: &'static str [""] = r.spec.cell.scenario.name(),
        /// OPO: objects to hold (p); APT: objects to deliver (N_target); PTA: 0 (all)
        target: u32 [""] = r.spec.cell.target,
        /// index of the trial in its cell, from 0
        trial: u32 [""] = r.spec.trial,
        /// the trial's seed, from the sweep seed and the trial's key (never from run order)
        seed: u64 [""] = r.spec.seed,
        /// objects in the scene at the start
        n_objects: u32 [""] = r.n_objects,
        /// OPO: objects held after the hold; APT, PTA: objects delivered to the target bin
        q: u32 [""] = r.q,
        /// OPO and APT: q equals the target; PTA: the source bin emptied with nothing lost
        success: bool [""] = r.success,
        /// OPO rounds taken (failed and returning rounds included)
        rounds: u32 [""] = r.rounds,
        /// approach time t_a = t1 - t0, summed over rounds
        t_approach: f64 ["s"] = r.t_approach,
        /// grasp and re-grasp time t_g = t2 - t1, summed over rounds
        t_grasp: f64 ["s"] = r.t_grasp,
        /// lift time t_l = t3 - t2, summed over rounds
        t_lift: f64 ["s"] = r.t_lift,
        /// t_OPO = t_a + t_g + t_l, summed over rounds
        t_opo: f64 ["s"] = r.t_opo,
        /// move, release and return, summed over rounds; zero for OPO
        t_transfer: f64 ["s"] = r.t_transfer,
        /// t_opo + t_transfer: t_OPO for OPO, t_APT or t_PTA for the others
        t_total: f64 ["s"] = r.t_total,
        /// objects put back from the target bin into the source bin (APT excess)
        returned: u32 [""] = r.returned,
        /// objects that fell outside both bins
        lost: u32 [""] = r.lost,
        /// the strategy's feasibility answer for the first round (AR)
        feasible: bool [""] = r.feasible,
        /// how the trial ended: `ok`, `round_limit`, `diverged` (the simulation blew up), `objects_lost`, `infeasible`, `skipped`, `hand_error` (the strategy asked the hand for what it cannot do: the robot failing, counted in the metrics), `setup_failed` (the scene or model could not be built)
        status: &'static str [""] = r.status.name(),
        /// simulation steps taken
        sim_steps: u64 [""] = r.sim_steps,
        /// wall time of the trial; the only column that differs between identical runs
        wall_seconds: f64 ["s"] = r.wall_seconds,
        /// the strategy that planned the rounds
        strategy: String [""] = r.strategy.to_string(),
        /// the rule that counted q: `supported` (SPEC) or `height`
        counting: String [""] = r.counting.name().to_string(),
        /// what the strategy observed: `depth` or `poses`
        observation: String [""] = r.observation.name().to_string(),
        /// index of the `[overrides]` combination, from 0 (0 when the sweep has none)
        variant: u32 [""] = variant,
        /// the overridden settings of this trial, `name=value` joined by commas (empty when none)
        settings: String [""] = r.spec.params.text(),
        /// why the trial ended early (`hand_error`, `setup_failed`, `diverged`): the hand's, the setup's or the engine's message; empty otherwise
        message: String [""] = r.message.clone(),
    }
}

table! {
    /// One row per OPO round of every trial, in round order. Join with `trials` on `trial_id`.
    pub struct RoundRow in "rounds" from (trial_id: u64, r: &RoundRecord) {
        /// the trial this round belongs to
        trial_id: u64 [""] = trial_id,
        /// index of the round in its trial, from 0
        round: u32 [""] = r.round,
        /// objects the round aimed to hold
        p: u32 [""] = r.p,
        /// objects held after the hold
        q: u32 [""] = r.q,
        /// approach time t_a
        t_approach: f64 ["s"] = r.t_approach,
        /// grasp and re-grasp time t_g
        t_grasp: f64 ["s"] = r.t_grasp,
        /// lift time t_l
        t_lift: f64 ["s"] = r.t_lift,
        /// t_OPO = t_a + t_g + t_l
        t_opo: f64 ["s"] = r.t_opo,
        /// move, release and return; zero for OPO
        t_transfer: f64 ["s"] = r.t_transfer,
        /// grasp pose: tool centre point, world x
        x: f64 ["m"] = r.x,
        /// grasp pose: tool centre point, world y
        y: f64 ["m"] = r.y,
        /// grasp pose: tool centre point, world z
        z: f64 ["m"] = r.z,
        /// grasp pose: yaw about world z of the closing axis, in [-pi, pi)
        yaw: f64 ["rad"] = r.yaw,
        /// planned aperture [m] (Robotiq, Barrett) or pre-shape synergy [-1..1] (SoftHand-2)
        aperture: f64 [""] = r.aperture,
        /// grip force asked of the hand
        grip_force: f64 ["N"] = r.grip_force,
        /// the strategy's answer to "is p feasible here?" before acting
        feasible: bool [""] = r.feasible,
        /// pushes before the grasp (timed in t_approach)
        pushes: u32 [""] = r.pushes,
        /// the round returned excess objects from the target bin (APT)
        returning: bool [""] = r.returning,
        /// why the round did not hold exactly p: `none`, `approach_blocked` (fewer than p held, and the hand came down on objects: they stopped its last descent, after `descents` tries, above the grasp depth, the default force-limited one at the arm's `push_force` or a guarded one at its `guard_force`, or pushed a direct one back up with more than the `guard_force`), `closed_on_nothing` (the fingers pressed on no object), `squeezed_out` (an object the fingers pressed on while closing had left by the end of the close), `too_few` (the close gripped fewer than p, none lost), `dropped_in_lift`, `dropped_in_hold`, `extra_objects` (more than p held)
        failure: &'static str [""] = r.failure.name(),
        /// the objects in the hand after the hold, by their index in the scene (0 .. n_objects); `q` of them
        held: Vec<u32> [""] = r.held.clone(),
        /// of `held`, those over the floor of the bin the round carried them to (the target, or the source when returning) once the hand let go and went home: `q` less what fell in the transfer; 0 for OPO, which carries nothing
        delivered: u32 [""] = r.delivered,
        /// the TCP's height when the approach ended (compare the planned `z`)
        grasp_depth: f64 ["m"] = r.grasp_depth,
        /// the largest upward force the objects put on the hand during the descent (what a wrist force sensor reads along the approach; with the default `limited` approach the arm holds once it passes the arm's `push_force`, so above it only for the step of impact)
        approach_force: f64 ["N"] = r.approach_force,
        /// descents in the approach, from 1 to the `approach_tries` setting (default 3): one the objects stopped short of its depth backs off, looks again and comes down where the strategy then plans, away from where it was stopped; the pose columns, `grasp_depth` and `approach_force` are the last descent's, `feasible` the first plan's
        descents: u32 [""] = r.descents,
        /// the grasp as the strategy planned it, before the `explore` setting perturbed it: TCP world x (equal to `x` without exploration)
        plan_x: f64 ["m"] = r.plan_x,
        /// the planned TCP world y (equal to `y` without exploration)
        plan_y: f64 ["m"] = r.plan_y,
        /// the planned yaw, in [-pi, pi) (equal to `yaw` without exploration)
        plan_yaw: f64 ["rad"] = r.plan_yaw,
        /// the planned aperture or pre-shape (equal to `aperture` without exploration)
        plan_aperture: f64 [""] = r.plan_aperture,
    }
}

table! {
    /// One row per OPO round of a sweep that records (`[record]` in the sweep file), in round order; join with `rounds` on (`trial_id`, `round`). A part the sweep does not record is an empty list (and `depth_width`, `depth_height` 0). Poses are world-frame shape-frame positions [m] and unit quaternions; the file metadata says which hand's joints and links the lists follow (`mogbench.hands`) and where each camera stood (`mogbench.cameras`).
    pub struct ObservationRow in "observations" from (trial_id: u64, r: &RoundRecord, o: &RoundObservation) {
        /// the trial this round belongs to
        trial_id: u64 [""] = trial_id,
        /// index of the round in its trial, from 0
        round: u32 [""] = r.round,
        /// the bin the round looked into: `source`, or `target` for an APT round returning excess objects
        bin: &'static str [""] = if r.returning { "target" } else { "source" },
        /// the objects as the strategy saw them before the grasp (`[record] observations`): pose estimates with their noise, or what the depth camera's segmentation found; `id` is the object's scene index for pose estimates and the segment's number for the depth camera
        seen: Vec<ObjectPose> [""] = o.seen.clone(),
        /// every object of the scene at the same moment, true poses, `id` its scene index (the ids of `rounds.held`) (`[record] observations`)
        truth: Vec<ObjectPose> [""] = o.truth.clone(),
        /// the depth image the camera took for the round (`[record] depth`): distance along the optical axis in 0.1 mm units, 0 where the ray hit nothing, row-major (`depth_height` rows of `depth_width`), so `numpy.reshape(depth, (depth_height, depth_width))` is the image; the one the strategy perceived when it observed through the camera
        depth: Vec<u16> ["0.1 mm"] = o.depth.as_ref().map(|d| d.depth.clone()).unwrap_or_default(),
        /// the depth image's width (0 without one)
        depth_width: u32 ["pixels"] = o.depth.as_ref().map_or(0, |d| d.width),
        /// the depth image's height (0 without one)
        depth_height: u32 ["pixels"] = o.depth.as_ref().map_or(0, |d| d.height),
        /// the hand's joint coordinates at the end of the hold, in the order of `mogbench.hands[hand].joints` (`[record] hand`): angles [rad] or slides [m]
        joint_position: Vec<f32> ["rad or m"] = o.joint_position.clone(),
        /// each joint's motor plus spring effort at the end of the hold, same order: torques [N m] or forces [N]
        joint_effort: Vec<f32> ["N m or N"] = o.joint_effort.clone(),
        /// the contact normal force on each link and the palm at the end of the hold, in the order of `mogbench.hands[hand].tactile`
        tactile: Vec<f32> ["N"] = o.tactile.clone(),
    }
}

table! {
    /// One row per cell (protocol, hand, object, scenario, target, override variant): the
    /// metrics of SPEC section 3 with 95% intervals, mean phase times and status counts.
    /// Metrics use the trials whose status is not `diverged`, `skipped` or `setup_failed` (`n_used`);
    /// NaN where a metric is undefined (no trials used, or no calibration cell to divide by).
    pub struct SummaryRow in "summary" {
        /// `opo`, `apt` or `pta`
        protocol: &'static str [""],
        /// hand name
        hand: String [""],
        /// object name
        object: String [""],
        /// `pile` or `surface`
        scenario: &'static str [""],
        /// p (OPO), N_target (APT), 0 (PTA)
        target: u32 [""],
        /// index of the `[overrides]` combination
        variant: u32 [""],
        /// the overridden settings, `name=value` joined by commas
        settings: String [""],
        /// a single-object calibration cell (OPO p = 1 gives t_SOG, APT 1 gives t_sopt)
        calibration: bool [""],
        /// trials in the cell, every status
        n_trials: u32 [""],
        /// trials the metrics use (not diverged, skipped or setup_failed)
        n_used: u32 [""],
        /// overall success rate N_success / N
        osr: f64 [""],
        /// Wilson 95% interval of osr, lower end
        osr_lo: f64 [""],
        /// Wilson 95% interval of osr, upper end
        osr_hi: f64 [""],
        /// picking accuracy: RMSE of q against the target (PTA: against n_objects)
        pa: f64 [""],
        /// 95% interval of pa (t-interval of the mean squared error, square-rooted), lower end
        pa_lo: f64 [""],
        /// 95% interval of pa, upper end
        pa_hi: f64 [""],
        /// availability rate: share of trials whose strategy judged the first round feasible
        ar: f64 [""],
        /// Wilson 95% interval of ar, lower end
        ar_lo: f64 [""],
        /// Wilson 95% interval of ar, upper end
        ar_hi: f64 [""],
        /// simplified CGPU: mean of rounds / k (k, the objects to move: the target; PTA: n_objects)
        cgpu_s: f64 [""],
        /// t-interval 95% of cgpu_s, lower end
        cgpu_s_lo: f64 [""],
        /// t-interval 95% of cgpu_s, upper end
        cgpu_s_hi: f64 [""],
        /// timed CGPU: mean of t_total / (k t_sopt) (OPO: t_opo / (k t_SOG))
        cgpu: f64 [""],
        /// t-interval 95% of cgpu, lower end
        cgpu_lo: f64 [""],
        /// t-interval 95% of cgpu, upper end
        cgpu_hi: f64 [""],
        /// adjusted CGPU: mean of t_opo / (k t_SOG), i.e. (1 + lambda_ao) CGPU_s
        cgpu_a: f64 [""],
        /// t-interval 95% of cgpu_a, lower end
        cgpu_a_lo: f64 [""],
        /// t-interval 95% of cgpu_a, upper end
        cgpu_a_hi: f64 [""],
        /// mean t_opo of the same hand, object, scenario and variant at OPO p = 1
        t_sog: f64 ["s"],
        /// mean t_total of the same hand, object, scenario and variant at APT 1
        t_sopt: f64 ["s"],
        /// mean q
        q_mean: f64 [""],
        /// mean rounds
        rounds_mean: f64 [""],
        /// mean approach time per trial
        t_approach: f64 ["s"],
        /// mean grasp time per trial
        t_grasp: f64 ["s"],
        /// mean lift time per trial
        t_lift: f64 ["s"],
        /// mean t_opo per trial
        t_opo: f64 ["s"],
        /// mean transfer time per trial
        t_transfer: f64 ["s"],
        /// mean t_total per trial
        t_total: f64 ["s"],
        /// objects returned from the target bin, all trials
        returned: u64 [""],
        /// objects lost outside both bins, all trials
        lost: u64 [""],
        /// trials with status `ok`
        n_ok: u32 [""],
        /// trials with status `round_limit`
        n_round_limit: u32 [""],
        /// trials with status `diverged`
        n_diverged: u32 [""],
        /// trials with status `objects_lost`
        n_objects_lost: u32 [""],
        /// trials with status `infeasible`
        n_infeasible: u32 [""],
        /// trials with status `skipped`
        n_skipped: u32 [""],
        /// trials with status `hand_error`
        n_hand_error: u32 [""],
        /// trials with status `setup_failed`
        n_setup_failed: u32 [""],
        /// the cell's rounds (every round of every trial) that held exactly p
        failure_none: u32 [""],
        /// rounds that failed `approach_blocked` (see `rounds.failure`)
        failure_approach_blocked: u32 [""],
        /// rounds that failed `closed_on_nothing`
        failure_closed_on_nothing: u32 [""],
        /// rounds that failed `squeezed_out`
        failure_squeezed_out: u32 [""],
        /// rounds that failed `too_few`
        failure_too_few: u32 [""],
        /// rounds that failed `dropped_in_lift`
        failure_dropped_in_lift: u32 [""],
        /// rounds that failed `dropped_in_hold`
        failure_dropped_in_hold: u32 [""],
        /// rounds that failed `extra_objects`
        failure_extra_objects: u32 [""],
        /// objects held after an APT or PTA round's hold that did not reach the bin it carried them to (`rounds.q` less `rounds.delivered`), every round
        dropped_in_transfer: u64 [""],
        /// why the cell was skipped (empty when it ran)
        skip_reason: String [""],
    }
}
