//! What a pose estimator would report: each object's position and orientation with Gaussian
//! noise, the kind of observation a strategy uses instead of (or beside) the depth image.
//!
//! Noise model: position gets independent zero-mean Gaussian errors of `position_std` in x
//! and y and `height_std` in z; orientation is turned about world z by a Gaussian yaw error of
//! `yaw_std` (estimators from a top-down view are good at heading, poor at tilt, and a
//! top-down grasp needs only the heading). Each object draws its four numbers (x, y, z, yaw)
//! in list order from the generator passed in, whether or not a standard deviation is zero.
//!
//! Yaw: the heading of the object about world z, `atan2` of its local x axis projected onto
//! the floor; when local x points nearly straight up or down (projected length below 0.1), the
//! heading of its local y axis less a quarter turn instead (the same angle for a frame only
//! turned about z). In (-pi, pi].

use engine::{BodyId, Model, Quat, State, Vec3};

use crate::rng::Rng;

/// Standard deviations of the estimator's errors.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PoseNoise {
    /// in x and in y [m]
    pub position_std: f32,
    /// in z [m]
    pub height_std: f32,
    /// of the heading [rad]
    pub yaw_std: f32,
}

impl PoseNoise {
    /// no noise: the true poses
    pub const NONE: PoseNoise = PoseNoise { position_std: 0.0, height_std: 0.0, yaw_std: 0.0 };
}

/// The default: 2 mm in x and y, 1 mm in z, 2 degrees of yaw (a good marker- or
/// model-based estimator at 0.6 m).
impl Default for PoseNoise {
    fn default() -> Self {
        PoseNoise { position_std: 0.002, height_std: 0.001, yaw_std: 2f32.to_radians() }
    }
}

/// One object as the estimator reports it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ObjectObservation {
    pub body: BodyId,
    /// position of the shape frame [m]
    pub position: Vec3,
    pub rotation: Quat,
    /// heading about world z [rad], by the rule at the top of this file
    pub yaw: f32,
}

/// The heading of a rotation about world z, by the rule at the top of this file [rad].
pub fn yaw_of(rotation: Quat) -> f32 {
    let x = rotation * Vec3::X;
    if x.truncate().length() >= 0.1 {
        return x.y.atan2(x.x);
    }
    let y = rotation * Vec3::Y;
    let yaw = y.y.atan2(y.x) - std::f32::consts::FRAC_PI_2;
    if yaw <= -std::f32::consts::PI {
        yaw + std::f32::consts::TAU
    } else {
        yaw
    }
}

/// Observes the given bodies (usually `SceneBodies::objects`).
pub fn observe_poses(model: &Model, state: &State, bodies: &[BodyId], noise: &PoseNoise, rng: &mut Rng) -> Vec<ObjectObservation> {
    bodies
        .iter()
        .map(|&b| {
            let (ex, ey, ez, eyaw) = (
                rng.gaussian_f32(0.0, noise.position_std),
                rng.gaussian_f32(0.0, noise.position_std),
                rng.gaussian_f32(0.0, noise.height_std),
                rng.gaussian_f32(0.0, noise.yaw_std),
            );
            let position = state.body_position(model, b) + Vec3::new(ex, ey, ez);
            let rotation = (Quat::from_rotation_z(eyaw) * state.body_rotation[b as usize]).normalize();
            ObjectObservation { body: b, position, rotation, yaw: yaw_of(rotation) }
        })
        .collect()
}
