//! Many worlds of one model stepped in parallel: one world per task, one workspace per
//! worker, no locks. A world's result depends only on its own state, so any thread count
//! gives bit-identical states.

use rayon::prelude::*;

use crate::model::Model;
use crate::state::State;
use crate::step::{step, Workspace};

/// Steps every world `steps` times (fewer if it diverges).
pub fn step_worlds(model: &Model, states: &mut [State], steps: u64) {
    states.par_iter_mut().for_each_init(Workspace::new, |ws, state| {
        for _ in 0..steps {
            if !state.status.is_running() {
                break;
            }
            step(model, state, ws);
        }
    });
}
