//! The pose observation: each object's pose as a pose estimator would report it, with
//! Gaussian noise on position and yaw, seeded per trial.

use engine::{BodyId, Model, Quat, State, Vec3};

use super::{Observation, ObservedObject};
use crate::rng::Rng;
use crate::scenes::BinDef;

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ObservationNoise {
    /// standard deviation of each position coordinate [m]
    pub position: f32,
    /// standard deviation of the yaw [rad]
    pub yaw: f32,
}

impl Default for ObservationNoise {
    /// [assumption] a good pose estimator: 2 mm and 2 degrees
    fn default() -> Self {
        ObservationNoise { position: 0.002, yaw: 2f32.to_radians() }
    }
}

/// The objects over `bin`'s floor, as seen with `noise`.
pub fn observe(model: &Model, state: &State, objects: &[BodyId], bin: &BinDef, noise: ObservationNoise, rng: &mut Rng) -> Observation {
    let mut seen = Vec::new();
    for (id, &b) in objects.iter().enumerate() {
        let i = b as usize;
        let position = state.body_position(model, b);
        if !bin.over_floor(position) || position.z > bin.wall_height + 0.3 {
            continue;
        }
        let rotation = state.body_rotation[i];
        let half = model.body_shape()[i].world_half_extents(rotation);
        let jitter = Vec3::new(
            rng.gaussian(0.0, noise.position as f64) as f32,
            rng.gaussian(0.0, noise.position as f64) as f32,
            rng.gaussian(0.0, noise.position as f64) as f32,
        );
        let error = rng.gaussian(0.0, noise.yaw as f64) as f32;
        let yaw = footprint_yaw(rotation) + error;
        let footprint = model.body_shape()[i].world_half_extents(Quat::from_rotation_z(-yaw) * rotation).truncate();
        let seen_rotation = Quat::from_rotation_z(error) * rotation;
        seen.push(ObservedObject {
            id: id as u32,
            position: position + jitter,
            rotation: seen_rotation,
            half_extents: half,
            yaw,
            footprint,
            rounded: super::curved_sides(&model.body_shape()[i].def),
            crown: super::Crown::of(&model.body_shape()[i].def, seen_rotation),
        });
    }
    Observation {
        objects: seen,
        floor_min: bin.inner_min(),
        floor_max: bin.inner_max(),
        rim: bin.wall_height,
        kind: super::ObservationKind::Poses,
        missed: Vec::new(),
        tcp_yaw: 0.0,
    }
}

/// The yaw of the body axis that lies flattest (a box on a face: one of its sides).
fn footprint_yaw(rotation: Quat) -> f32 {
    let flattest = [Vec3::X, Vec3::Y, Vec3::Z].map(|a| rotation * a).into_iter().min_by(|a, b| a.z.abs().total_cmp(&b.z.abs())).unwrap_or(Vec3::X);
    flattest.y.atan2(flattest.x)
}
