//! The per-world state: everything that changes while a world is simulated, in
//! structure-of-arrays columns, plus the contact cache that carries impulses from one step to
//! the next for warm starting. Cheap to clone; the model it belongs to is shared.

mod body_state;
mod contacts;
mod status;
mod transfer;

pub use body_state::BodyState;
pub use contacts::{PairContact, TOUCHING};
pub use status::{DivergenceReason, Status};

use glam::{Quat, Vec3};

use crate::collide::Manifold;
use crate::model::{BodyId, BodyKind, JointId, Model, MotorCommand};

/// Accumulated impulses of one joint, kept for warm starting [N s or N m s].
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct JointImpulses {
    /// anchor lock, world
    pub linear: Vec3,
    /// orientation lock, world
    pub angular: Vec3,
    pub motor: f32,
    pub spring: f32,
    pub lower: f32,
    pub upper: f32,
}

impl JointImpulses {
    /// every impulse times `k` (the same impulses over a sub-step `k` times as long)
    pub fn scaled(self, k: f32) -> JointImpulses {
        JointImpulses {
            linear: self.linear * k,
            angular: self.angular * k,
            motor: self.motor * k,
            spring: self.spring * k,
            lower: self.lower * k,
            upper: self.upper * k,
        }
    }
}

#[derive(Clone, Debug)]
pub struct State {
    /// simulated time [s]
    pub time: f64,
    /// steps taken
    pub step: u64,
    pub status: Status,
    /// world centre of mass [m], one per body
    pub body_center: Vec<Vec3>,
    /// world orientation of the body (shape) frame, one per body
    pub body_rotation: Vec<Quat>,
    /// world velocity of the centre of mass [m/s], one per body
    pub body_velocity: Vec<Vec3>,
    /// world angular velocity [rad/s], one per body
    pub body_angular_velocity: Vec<Vec3>,
    /// how long the body has been below the sleep speeds [s], one per body
    pub(crate) body_sleep_time: Vec<f32>,
    /// whether the body is simulated this step; static bodies are never awake (`is_awake`)
    pub(crate) body_awake: Vec<bool>,
    /// contact cache: one manifold per touching (or nearly touching) pair, sorted by (a, b)
    /// (`contacts` reads it)
    pub(crate) manifolds: Vec<Manifold>,

    /// what each joint's motor is asked to do; controllers set it between steps
    pub joint_motor: Vec<MotorCommand>,
    /// rest position of each joint's spring [rad or m]; controllers move it
    pub joint_spring_rest: Vec<f32>,
    /// warm-start impulses, one per joint
    pub joint_impulses: Vec<JointImpulses>,
    /// joint coordinate after the last step [rad or m]
    pub joint_position: Vec<f32>,
    /// its rate [rad/s or m/s]
    pub joint_velocity: Vec<f32>,
    /// motor effort in the last sub-step [N m or N]
    pub joint_motor_effort: Vec<f32>,
    /// spring effort in the last sub-step [N m or N]
    pub joint_spring_effort: Vec<f32>,
    /// warm-start impulse of each coupling
    pub coupling_impulse: Vec<f32>,
}

impl State {
    /// The state a model starts in: the bodies' initial poses and velocities, all awake.
    pub fn new(model: &Model) -> State {
        let n = model.body_count();
        let mut state = State {
            time: 0.0,
            step: 0,
            status: Status::Running,
            body_center: Vec::with_capacity(n),
            body_rotation: Vec::with_capacity(n),
            body_velocity: Vec::with_capacity(n),
            body_angular_velocity: Vec::with_capacity(n),
            body_sleep_time: vec![0.0; n],
            body_awake: Vec::with_capacity(n),
            manifolds: Vec::new(),
            joint_motor: vec![MotorCommand::Off; model.joints.len()],
            joint_spring_rest: vec![0.0; model.joints.len()],
            joint_impulses: vec![JointImpulses::default(); model.joints.len()],
            joint_position: vec![0.0; model.joints.len()],
            joint_velocity: vec![0.0; model.joints.len()],
            joint_motor_effort: vec![0.0; model.joints.len()],
            joint_spring_effort: vec![0.0; model.joints.len()],
            coupling_impulse: vec![0.0; model.couplings.len()],
        };
        for (i, init) in model.body_initial.iter().enumerate() {
            let moving = model.body_kind[i] != BodyKind::Static;
            state.body_center.push(init.position + init.rotation * model.body_local_com[i]);
            state.body_rotation.push(init.rotation);
            state.body_velocity.push(if moving { init.velocity } else { Vec3::ZERO });
            state.body_angular_velocity.push(if moving { init.angular_velocity } else { Vec3::ZERO });
            state.body_awake.push(moving);
        }
        state
    }

    /// Position of a body's shape frame [m].
    pub fn body_position(&self, model: &Model, body: BodyId) -> Vec3 {
        let i = body as usize;
        self.body_center[i] - self.body_rotation[i] * model.body_local_com[i]
    }

    /// Moves a body's shape frame to a pose (teleport); wakes it.
    pub fn set_body_pose(&mut self, model: &Model, body: BodyId, position: Vec3, rotation: Quat) {
        let i = body as usize;
        let rotation = rotation.normalize();
        self.body_rotation[i] = rotation;
        self.body_center[i] = position + rotation * model.body_local_com[i];
        self.wake(model, body);
    }

    /// Sets a body's centre-of-mass velocity and angular velocity; wakes it. For a kinematic
    /// body this is how it is driven.
    pub fn set_body_velocity(&mut self, model: &Model, body: BodyId, velocity: Vec3, angular_velocity: Vec3) {
        let i = body as usize;
        if model.body_kind[i] == BodyKind::Static {
            return;
        }
        self.body_velocity[i] = velocity;
        self.body_angular_velocity[i] = angular_velocity;
        if velocity != Vec3::ZERO || angular_velocity != Vec3::ZERO {
            self.wake(model, body);
        }
    }

    pub fn wake(&mut self, model: &Model, body: BodyId) {
        let i = body as usize;
        if model.body_kind[i] != BodyKind::Static {
            self.body_awake[i] = true;
            self.body_sleep_time[i] = 0.0;
        }
    }

    /// Sets a joint's motor command; wakes the joint's bodies.
    pub fn set_joint_motor(&mut self, model: &Model, joint: JointId, command: MotorCommand) {
        let j = &model.joints[joint as usize];
        if self.joint_motor[joint as usize] != command {
            self.joint_motor[joint as usize] = command;
            self.wake(model, j.body_a);
            self.wake(model, j.body_b);
        }
    }

    /// Moves a joint's spring rest position; wakes the joint's bodies.
    pub fn set_joint_spring_rest(&mut self, model: &Model, joint: JointId, rest: f32) {
        let j = &model.joints[joint as usize];
        if self.joint_spring_rest[joint as usize] != rest {
            self.joint_spring_rest[joint as usize] = rest;
            self.wake(model, j.body_a);
            self.wake(model, j.body_b);
        }
    }

    /// Total contact normal force on a body in the last sub-step [N]: a tactile reading.
    pub fn body_normal_force(&self, model: &Model, body: BodyId) -> f32 {
        let h = model.settings.substep_dt();
        self.manifolds.iter().filter(|m| m.a == body || m.b == body).flat_map(|m| m.points().iter()).map(|p| p.normal_impulse).sum::<f32>() / h
    }

    /// Contact normal force between two bodies in the last sub-step [N].
    pub fn pair_normal_force(&self, model: &Model, a: BodyId, b: BodyId) -> f32 {
        let key = (a.min(b), a.max(b));
        let h = model.settings.substep_dt();
        match self.manifolds.binary_search_by(|m| m.key().cmp(&key)) {
            Ok(i) => self.manifolds[i].points().iter().map(|p| p.normal_impulse).sum::<f32>() / h,
            Err(_) => 0.0,
        }
    }

    /// Contact points in the cache that are touching (separation <= 0).
    pub fn contact_count(&self) -> usize {
        self.manifolds.iter().map(|m| m.points().iter().filter(|p| p.separation <= 0.0).count()).sum()
    }

    /// Deepest overlap over all contacts [m], zero when nothing overlaps.
    pub fn max_penetration(&self) -> f32 {
        self.manifolds.iter().flat_map(|m| m.points().iter()).fold(0.0f32, |acc, p| acc.max(-p.separation))
    }

    /// Kinetic energy of the dynamic bodies [J].
    pub fn kinetic_energy(&self, model: &Model) -> f64 {
        let mut energy = 0.0f64;
        for i in 0..model.body_count() {
            if model.body_kind[i] != BodyKind::Dynamic {
                continue;
            }
            let v = self.body_velocity[i];
            let w = self.body_angular_velocity[i];
            let r = glam::Mat3::from_quat(self.body_rotation[i]);
            let inertia = r * model.body_inertia[i] * r.transpose();
            energy += 0.5 * (model.body_mass[i] * v.length_squared()) as f64 + 0.5 * w.dot(inertia * w) as f64;
        }
        energy
    }

    /// Number of dynamic bodies awake.
    pub fn awake_count(&self, model: &Model) -> usize {
        (0..model.body_count()).filter(|&i| model.body_kind[i] == BodyKind::Dynamic && self.body_awake[i]).count()
    }
}
