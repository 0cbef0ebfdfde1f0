//! Timed hand commands: what a scene file's `commands = [...]` says, applied to a
//! `HandController` when the simulated time reaches each command's `at`.

use engine::motion::MotionLimits;
use engine::{ModelBuilder, Quat, Settings, Vec3};

use super::{HandController, HandError, HandParams, Opening};

/// One command to a hand.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum HandCommand {
    /// `HandController::open`
    Open(Opening),
    /// `HandController::set_spread` (barrett_bh8) [rad]
    Spread(f32),
    /// `HandController::close_with`: grip force [N] and closing speed [m/s], each optional
    Close { force: Option<f32>, speed: Option<f32> },
    /// `HandController::move_to`, with the arm's default limits except the speed [m/s] and
    /// acceleration [m/s^2] given
    MoveTo { position: Vec3, rotation: Option<Quat>, speed: Option<f32>, acceleration: Option<f32> },
    /// `HandController::release`
    Release,
}

/// A command and when to give it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TimedCommand {
    /// simulated time [s]
    pub at: f64,
    pub command: HandCommand,
}

/// A hand's commands in time order, and how many have been given.
#[derive(Clone, Debug, PartialEq)]
pub struct HandScript {
    commands: Vec<TimedCommand>,
    next: usize,
}

impl HandScript {
    /// The commands, sorted by time (stable: commands at the same time keep their order).
    pub fn new(mut commands: Vec<TimedCommand>) -> HandScript {
        commands.sort_by(|a, b| a.at.total_cmp(&b.at));
        HandScript { commands, next: 0 }
    }

    pub fn commands(&self) -> &[TimedCommand] {
        &self.commands
    }

    /// Gives `controller` every command due at `time` [s] not yet given.
    pub fn apply_due(&mut self, controller: &mut HandController, time: f64) -> Result<(), HandError> {
        while let Some(c) = self.commands.get(self.next) {
            // commands are due at the step that starts at their time (within rounding)
            if c.at > time + 1e-9 {
                break;
            }
            self.next += 1;
            apply(controller, c)?;
        }
        Ok(())
    }

    /// Checks every command against a model's ranges by giving them all, in order, to a
    /// controller of a scratch copy of the hand; the error is the first bad command's index
    /// and what is wrong with it.
    pub fn check(&self, params: &HandParams) -> Result<(), (usize, HandError)> {
        let mut builder = ModelBuilder::new(Settings::default());
        let hand = params.add_to(&mut builder, Vec3::ZERO, Quat::IDENTITY, 1);
        let mut controller = HandController::new(std::sync::Arc::new(hand));
        for (k, c) in self.commands.iter().enumerate() {
            apply(&mut controller, c).map_err(|e| (k, e))?;
        }
        Ok(())
    }
}

fn apply(controller: &mut HandController, c: &TimedCommand) -> Result<(), HandError> {
    match c.command {
        HandCommand::Open(opening) => controller.open(opening),
        HandCommand::Spread(angle) => controller.set_spread(angle),
        HandCommand::Close { force, speed } => controller.close_with(force, speed),
        HandCommand::Release => {
            controller.release();
            Ok(())
        }
        HandCommand::MoveTo { position, rotation, speed, acceleration } => {
            let defaults = controller.hand().params.arm_limits();
            let limits = MotionLimits { speed: speed.unwrap_or(defaults.speed), acceleration: acceleration.unwrap_or(defaults.acceleration), ..defaults };
            controller.move_to(position, rotation, Some(limits), c.at as f32).map(|_| ())
        }
    }
}
