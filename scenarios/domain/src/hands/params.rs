//! Hand parameter files (`data/hands/<model>.toml`): reading, and the parts every hand has.
//!
//! A file is TOML with a top-level `model = "<name>"` and the model's tables; every key is
//! required and unknown keys are errors, so a file says everything the model uses. Each value
//! carries its source in a comment (see `data/hands/README.md`); a test checks that none is
//! missing.

use engine::motion::MotionLimits;
use serde::de::DeserializeOwned;
use serde::Deserialize;

use super::HandError;
use crate::trial::Scenario;

/// `[arm]`: the default Cartesian limits of TCP moves (the arm the hand is mounted on).
#[derive(Deserialize, Copy, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArmParams {
    /// [m/s]
    pub speed: f32,
    /// [m/s^2]
    pub acceleration: f32,
    /// [rad/s]
    pub angular_speed: f32,
    /// [rad/s^2]
    pub angular_acceleration: f32,
    /// a guarded descent stops once the hand's contact force passes this [N]: the arm's
    /// force-limited move, which keeps fingers landing on a pile from driving into it
    pub guard_force: f32,
    /// a force-limited descent presses on what the hand lands on with at most this [N]: the
    /// arm's tool force limit, beyond which it holds still until what it presses on gives
    pub push_force: f32,
}

impl ArmParams {
    pub fn limits(&self) -> MotionLimits {
        MotionLimits { speed: self.speed, acceleration: self.acceleration, angular_speed: self.angular_speed, angular_acceleration: self.angular_acceleration }
    }

    pub(super) fn validate(&self) -> Result<(), String> {
        self.limits().validate().map_err(|e| format!("arm.{e}"))?;
        positive("arm.guard_force", self.guard_force)?;
        positive("arm.push_force", self.push_force)?;
        if self.push_force < self.guard_force {
            return Err(format!("arm.push_force: must be at least arm.guard_force ({} N), got {} N", self.guard_force, self.push_force));
        }
        Ok(())
    }
}

/// `[baseline]`: what the benchmark's baseline does with this hand (SPEC section 6), which the
/// strategies, the protocols and the sweep ask instead of the hand's name.
#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BaselineParams {
    /// the strategy family: `topdown` (single-object picking at p = 1) or `cluster_drag`
    pub strategy: BaselineStrategy,
    /// the most objects a transfer round (APT, PTA) aims for
    pub max_p: u32,
    /// the scenarios the baseline is for; cells of the others are skipped
    pub scenarios: Vec<Scenario>,
}

/// The baselines of SPEC section 6.
#[derive(Deserialize, Copy, Clone, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BaselineStrategy {
    /// the top-down multi-object grasp planned from the observation and p
    Topdown,
    /// cluster, push and drag (the SoftHand-2's)
    ClusterDrag,
}

impl BaselineParams {
    pub(super) fn validate(&self) -> Result<(), String> {
        if !(1..=10).contains(&self.max_p) {
            return Err(format!("baseline.max_p: must be in [1, 10], got {}", self.max_p));
        }
        if self.scenarios.is_empty() {
            return Err("baseline.scenarios: must name at least one of \"pile\", \"surface\"".into());
        }
        Ok(())
    }
}

/// `[material]`: friction of the links that touch objects and of the palm. Restitution is
/// zero: hands do not bounce what they grasp.
#[derive(Deserialize, Copy, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HandMaterialParams {
    /// Coulomb friction of the pads or finger links
    pub pad_friction: f32,
    /// rolling resistance of the pads or finger links [m] (`engine::MaterialDef::rolling`):
    /// a rubber pad's contact patch keeps a held ball from rolling out
    pub pad_rolling: f32,
    /// contact stiffness of the pads or finger links [N/m] (`engine::MaterialDef::stiffness`;
    /// 0: the solver's default, which scales with the link's mass)
    pub pad_stiffness: f32,
    pub palm_friction: f32,
}

impl HandMaterialParams {
    pub(super) fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("material.pad_friction", self.pad_friction),
            ("material.pad_rolling", self.pad_rolling),
            ("material.pad_stiffness", self.pad_stiffness),
            ("material.palm_friction", self.palm_friction),
        ] {
            non_negative(name, v)?;
        }
        Ok(())
    }
}

/// `name` must be positive and finite.
pub(super) fn positive(name: &str, v: f32) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{name}: must be positive, got {v}"))
    }
}

/// The stall detection every hand's drive has: a speed below which a link counts as stopped,
/// for at least one step.
pub(super) fn stall_detection(stall_speed: f32, stall_steps: u32) -> Result<(), String> {
    non_negative("drive.stall_speed", stall_speed)?;
    if stall_steps == 0 {
        return Err("drive.stall_steps: must be at least 1".into());
    }
    Ok(())
}

pub(super) fn non_negative(name: &str, v: f32) -> Result<(), String> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(format!("{name}: must be zero or positive, got {v}"))
    }
}

/// `lo <= v <= hi`, all finite.
pub(super) fn within(name: &str, v: f32, lo: f32, hi: f32, unit: &str) -> Result<(), String> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!("{name}: must be in [{lo}, {hi}] {unit}, got {v}"))
    }
}

/// The `model` key of a parameter file and the rest of its tables.
pub(super) fn split_model(text: &str, source: &str) -> Result<(String, toml::Table), HandError> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| HandError(format!("{source}: {}", one_line(&e.to_string()))))?;
    let model = match table.remove("model") {
        Some(toml::Value::String(s)) => s,
        Some(other) => return Err(HandError(format!("{source}: model: expected a string, got {other}"))),
        None => return Err(HandError(format!("{source}: missing key `model` (one of {})", super::valid_names()))),
    };
    Ok((model, table))
}

/// The tables of one model's file as its parameter struct.
pub(super) fn parse<P: DeserializeOwned>(table: toml::Table, source: &str) -> Result<P, HandError> {
    P::deserialize(toml::Value::Table(table)).map_err(|e| HandError(format!("{source}: {}", one_line(&e.to_string()))))
}

fn one_line(s: &str) -> String {
    s.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ")
}
