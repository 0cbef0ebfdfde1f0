//! The hot per-body record the solver reads and writes in every sub-step: velocities and the
//! pose change since the start of the step. Box2D v3 keeps the same split (`b2BodyState`):
//! the full pose is applied once, at the end of the step, so the inner loop touches one cache
//! line per body.

use bytemuck::{Pod, Zeroable};
use glam::{Quat, Vec3};

#[repr(C)]
#[derive(Copy, Clone, Debug, Pod, Zeroable)]
pub struct BodyState {
    /// rotation since the start of the step
    pub dq: Quat,
    /// centre-of-mass velocity [m/s]
    pub v: Vec3,
    /// angular velocity [rad/s]
    pub w: Vec3,
    /// centre-of-mass displacement since the start of the step [m]
    pub dp: Vec3,
    /// inverse mass [1/kg]; zero for static, kinematic and sleeping bodies
    pub inv_mass: f32,
    /// 1 when gravity and integration apply (awake dynamic), 2 when only integration applies
    /// (kinematic), 0 otherwise
    pub motion: u32,
    _pad: u32,
}

const _: () = assert!(std::mem::size_of::<BodyState>() == 64);

impl BodyState {
    pub const FIXED: BodyState = BodyState { dq: Quat::IDENTITY, v: Vec3::ZERO, w: Vec3::ZERO, dp: Vec3::ZERO, inv_mass: 0.0, motion: 0, _pad: 0 };
    pub const MOTION_NONE: u32 = 0;
    pub const MOTION_DYNAMIC: u32 = 1;
    pub const MOTION_KINEMATIC: u32 = 2;

    pub fn moving(v: Vec3, w: Vec3, inv_mass: f32, motion: u32) -> BodyState {
        BodyState { dq: Quat::IDENTITY, v, w, dp: Vec3::ZERO, inv_mass, motion, _pad: 0 }
    }

    /// whether the body moves this step (awake dynamic, or kinematic in motion): a constraint
    /// between two that do not has nothing to solve
    #[inline(always)]
    pub fn moves(&self) -> bool {
        self.motion != BodyState::MOTION_NONE
    }
}
