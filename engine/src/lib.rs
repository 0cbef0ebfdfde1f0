//! mogbench's physics engine: a batch structure-of-arrays rigid-body and contact solver made
//! for piles of convex primitives and simple hand kinematics.
//!
//! - `model`: the immutable model (bodies, shapes, materials, settings), built once from
//!   `*Def` descriptions and shared by every world.
//! - `state`: one world's mutable state (body columns, contact cache).
//! - `step`: `step(&model, &mut state, &mut workspace)`, the pipeline of stages.
//! - `collide`, `solver`: the stages' kernels.
//! - `batch`: many worlds in parallel with rayon, deterministic for any thread count.
//!
//! The engine knows bodies, shapes, materials, contacts and joints; nothing of bins, hands
//! as products, protocols or metrics.

pub mod batch;
pub mod collide;
pub mod model;
pub mod motion;
pub mod solver;
pub mod state;
pub mod step;
mod world;

pub use glam::{Mat3, Quat, Vec3};
pub use model::{
    BodyDef, BodyId, BodyKind, CouplingDef, Frame, JointDef, JointId, JointKind, MassDef, MaterialDef, MaterialId, Model, ModelBuilder, ModelError,
    MotorCommand, Settings, ShapeDef, SpringDef,
};
pub use solver::Kernels;
pub use state::{State, Status};
pub use step::{step, update_contacts, Workspace};
pub use world::World;
