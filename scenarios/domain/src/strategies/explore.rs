//! Exploration for datasets (the `explore` setting): the executed grasp is the planner's with
//! Gaussian errors on its position in the plane, its yaw and its opening, so a dataset holds
//! the failures and extra objects a learned planner must tell apart from successes. Each
//! round draws from a stream of its own, seeded from the trial's seed and the round, so the
//! rest of the trial draws the same numbers with exploration on or off.
//!
//! The plan's height, force and feasibility answer are kept: the strategy judged the grasp it
//! planned, and the rounds table records that plan beside the executed one. A SoftHand-2
//! plan opens to a pre-shape, not an aperture; its opening is not perturbed.

use engine::Vec3;

use super::{GraspPlan, HandEnvelope, OpensBy};
use crate::rng::{name_key, Rng};

/// Standard deviations of the errors put on an explored grasp.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Explore {
    /// of the TCP's x and of its y [m]
    pub position: f32,
    /// of the closing axis's yaw [rad]
    pub yaw: f32,
    /// of the opening [m]
    pub opening: f32,
}

impl Default for Explore {
    /// [assumption] a spread that moves a grasp by a fraction of a medium object (5 mm), turns
    /// it by 10 degrees and widens or narrows it by 5 mm: enough to change what it takes
    fn default() -> Self {
        Explore { position: 0.005, yaw: 10f32.to_radians(), opening: 0.005 }
    }
}

impl Explore {
    /// The grasp executed in round `round` of the trial seeded `seed` instead of `plan`: the
    /// opening stays within what the hand can open to.
    pub fn perturb(&self, plan: &GraspPlan, env: &HandEnvelope, seed: u64, round: u32) -> GraspPlan {
        let mut rng = Rng::derived(seed, &[name_key("explore"), round as u64]);
        let (dx, dy) = (rng.gaussian_f32(0.0, self.position), rng.gaussian_f32(0.0, self.position));
        let (dyaw, dopening) = (rng.gaussian_f32(0.0, self.yaw), rng.gaussian_f32(0.0, self.opening));
        let opening = match env.opens_by {
            OpensBy::Aperture => (plan.opening + dopening).clamp(0.0, env.max_opening),
            OpensBy::Synergies => plan.opening,
        };
        GraspPlan { position: plan.position + Vec3::new(dx, dy, 0.0), yaw: plan.yaw + dyaw, opening, ..*plan }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_scenes::hand;
    use super::*;

    fn plan() -> GraspPlan {
        GraspPlan { position: Vec3::new(0.01, -0.02, 0.03), yaw: 0.4, opening: 0.05, force: 40.0, feasible: true, ..GraspPlan::default() }
    }

    /// Over many rounds the errors have the asked standard deviations and no bias, and only
    /// the perturbed fields change.
    #[test]
    fn errors_have_the_asked_spread_and_keep_the_rest_of_the_plan() {
        let explore = Explore { position: 0.004, yaw: 0.1, opening: 0.003 };
        let env = hand("robotiq_2f85");
        let base = plan();
        let n = 20_000;
        let (mut sx, mut sxx, mut syaw2, mut sopen2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for round in 0..n {
            let p = explore.perturb(&base, &env, 7, round);
            assert_eq!((p.position.z, p.force, p.feasible), (base.position.z, base.force, base.feasible));
            let dx = (p.position.x - base.position.x) as f64;
            sx += dx;
            sxx += dx * dx;
            syaw2 += ((p.yaw - base.yaw) as f64).powi(2);
            sopen2 += ((p.opening - base.opening) as f64).powi(2);
        }
        let n = n as f64;
        assert!((sx / n).abs() < 3.0 * 0.004 / n.sqrt(), "mean x error {}", sx / n);
        let within = |sum: f64, sd: f64| ((sum / n).sqrt() / sd - 1.0).abs() < 0.03;
        assert!(within(sxx, 0.004) && within(syaw2, 0.1) && within(sopen2, 0.003));
        // the same round of the same trial explores the same way
        assert_eq!(explore.perturb(&base, &env, 7, 3), explore.perturb(&base, &env, 7, 3));
        assert_ne!(explore.perturb(&base, &env, 7, 3), explore.perturb(&base, &env, 8, 3));
    }

    #[test]
    fn the_opening_stays_within_the_hand() {
        let env = hand("robotiq_2f85");
        let wide = GraspPlan { opening: env.max_opening, ..plan() };
        let explore = Explore { opening: 0.05, ..Explore::default() };
        for round in 0..200 {
            let p = explore.perturb(&wide, &env, 1, round);
            assert!((0.0..=env.max_opening).contains(&p.opening), "{}", p.opening);
        }
        let soft = hand("softhand2");
        assert_eq!(explore.perturb(&plan(), &soft, 1, 0).opening, plan().opening);
    }
}
