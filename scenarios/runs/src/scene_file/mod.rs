//! Scene files: a world, its materials and its bodies in TOML, and `mog scene run`, which
//! simulates one and records it.
//!
//! ```toml
//! [world]
//! gravity = [0.0, 0.0, -9.81]
//! dt = 0.002
//! sleeping = true                      # false: no body ever sleeps
//! [[material]]
//! name = "wood"
//! friction = 0.5
//! restitution = 0.0
//! [[body]]
//! name = "cube"
//! type = "dynamic"                     # static | dynamic | kinematic
//! shape = { type = "box", half_extents = [0.0175, 0.0175, 0.0175] }
//! density = 1000.0                     # or mass = ...
//! position = [0.0, 0.0, 0.0175]
//! material = "wood"
//! [[hand]]
//! model = "robotiq_2f85"                # robotiq_2f85 | barrett_bh8 | softhand2
//! position = [0.0, 0.0, 0.2]           # TCP; the palm faces -z unless rotated
//! commands = [{ at = 0.5, close = true, force = 20.0 }]
//! ```
//!
//! The full format (every key, its default and unit) is in `data/scenes/README.md`.
//!
//! - `format`: the TOML tables as serde reads them; unknown keys are errors.
//! - `scene`: `Scene`, the file with names resolved, and `Scene::build` to the engine model.
//! - `hand`: `[[hand]]` tables, a hand model (`scenarios::hands`) and its timed commands.
//! - `run`: `run_scene`, the simulation loop and its recording.
//! - `error`: `SceneError`, one line naming the place and the problem, and its exit code.
//!
//! Reading a file checks syntax, keys, types and names; building the model checks values
//! (the engine's `ModelError`). A run builds the model before it creates any output, so a
//! bad scene never leaves files behind.

mod error;
mod format;
mod hand;
mod run;
mod scene;

pub use error::{ErrorKind, SceneError};
pub use hand::{hand_prefix, SceneHand};
pub use run::{run_scene, run_scene_file, RunOptions, RunSummary, DEFAULT_EVERY};
pub use scene::{Scene, DEFAULT_DENSITY, DEFAULT_FRICTION, DEFAULT_MATERIAL, DEFAULT_RESTITUTION};

/// exit code of a run whose world diverged (its tables are written)
pub const EXIT_DIVERGED: u8 = 3;
