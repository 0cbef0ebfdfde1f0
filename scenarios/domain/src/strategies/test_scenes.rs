//! What the strategies' unit tests build their observations from: 35 mm cubes on the default
//! bin's floor, and the built-in hands' envelopes.

use engine::{Quat, Vec3};
use glam::Vec2;

use super::{envelope, HandEnvelope, Observation, ObservedObject};

/// A 35 mm cube on the floor at (x, y), turned by `yaw`, as a pose estimate without noise.
pub fn cube_at(x: f32, y: f32, yaw: f32) -> ObservedObject {
    let h = 0.0175;
    let (c, s) = (yaw.cos().abs(), yaw.sin().abs());
    ObservedObject {
        id: 0,
        position: Vec3::new(x, y, h),
        rotation: Quat::from_rotation_z(yaw),
        half_extents: Vec3::new(h * (c + s), h * (c + s), h),
        yaw,
        footprint: Vec2::splat(h),
        rounded: false,
        crown: super::Crown::Flat,
    }
}

/// `objects` seen over the default source bin (0.30 x 0.20 m floor, 0.10 m rim).
pub fn observation(objects: Vec<ObservedObject>) -> Observation {
    Observation {
        objects,
        floor_min: Vec2::new(-0.15, -0.1),
        floor_max: Vec2::new(0.15, 0.1),
        rim: 0.1,
        kind: super::ObservationKind::Poses,
        missed: vec![],
        tcp_yaw: 0.0,
    }
}

/// The envelope of a built-in hand.
pub fn hand(name: &str) -> HandEnvelope {
    envelope(&crate::hands::HandParams::builtin(name).unwrap())
}
