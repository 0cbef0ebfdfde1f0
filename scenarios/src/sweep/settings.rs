//! The settings a sweep's `[overrides]` table may set: documented names, each a number or one of
//! a few words. A trial receives them in `TrialSpec::overrides` as `(key, value)` pairs, the key
//! naming the layer that reads it (`friction` travels as `object.friction`, which
//! `objects::ObjectParams::apply_overrides` applies); words travel as the index of the word in
//! `Setting::choices` (`counting = "height"` is `("protocol.counting", 1.0)`), and
//! `Setting::text` turns a value back into what the user wrote.

use std::fmt::Write as _;

#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Setting {
    /// friction coefficient of the objects (against bins and each other), replacing the
    /// catalogue default
    Friction,
    /// object density [kg/m^3], replacing the catalogue default
    Density,
    /// object coefficient of restitution in [0, 1], replacing the catalogue default
    Restitution,
    /// objects in the scene at the start, replacing the scenario's default
    NObjects,
    /// the rule that counts q: "supported" (SPEC section 2.1) or "height" (the lab's)
    Counting,
    /// what the strategy observes: "depth" (the camera) or "poses" (a pose estimator)
    Observation,
    /// most rounds of an APT or PTA trial before it ends with `round_limit`
    RoundLimit,
    /// standard deviation of the pose observation's position noise [m]
    NoisePosition,
    /// standard deviation of the pose observation's yaw noise [rad]
    NoiseYaw,
    /// the grasp strategy: "planned" (the baselines of SPEC section 6) or "barrett_paper" (the
    /// lab's stochastic Barrett routine, barrett_bh8 only)
    Strategy,
    /// the angle between fingers 1 and 2 in the lab routine's pre-grasp [deg]
    PaperSpread,
    /// inner floor width (x) of both bins [m]
    BinWidth,
    /// inner floor depth (y) of both bins [m]
    BinDepth,
    /// wall height of both bins: the rim [m]
    BinWallHeight,
    /// how the arm comes down to the grasp: "direct" (to the planned depth, whatever it
    /// meets) or "guarded" (stops once the objects push back with the arm's `guard_force`)
    Approach,
}

impl Setting {
    pub const ALL: [Setting; 15] = [
        Setting::Friction,
        Setting::Density,
        Setting::Restitution,
        Setting::NObjects,
        Setting::Counting,
        Setting::Observation,
        Setting::RoundLimit,
        Setting::NoisePosition,
        Setting::NoiseYaw,
        Setting::Strategy,
        Setting::PaperSpread,
        Setting::BinWidth,
        Setting::BinDepth,
        Setting::BinWallHeight,
        Setting::Approach,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Setting::Friction => "friction",
            Setting::Density => "density",
            Setting::Restitution => "restitution",
            Setting::NObjects => "n_objects",
            Setting::Counting => "counting",
            Setting::Observation => "observation",
            Setting::RoundLimit => "round_limit",
            Setting::NoisePosition => "noise_position",
            Setting::NoiseYaw => "noise_yaw",
            Setting::Strategy => "strategy",
            Setting::PaperSpread => "paper_spread",
            Setting::BinWidth => "bin_width",
            Setting::BinDepth => "bin_depth",
            Setting::BinWallHeight => "bin_wall_height",
            Setting::Approach => "approach",
        }
    }

    pub fn from_name(name: &str) -> Option<Setting> {
        Setting::ALL.into_iter().find(|s| s.name() == name)
    }

    /// the key in `TrialSpec::overrides`: `<layer>.<name>`, the layer being what reads it
    pub fn key(self) -> &'static str {
        match self {
            Setting::Friction => "object.friction",
            Setting::Density => "object.density",
            Setting::Restitution => "object.restitution",
            Setting::NObjects => "scene.n_objects",
            Setting::Counting => "protocol.counting",
            Setting::Observation => "strategy.observation",
            Setting::RoundLimit => "protocol.round_limit",
            Setting::NoisePosition => "strategy.noise_position",
            Setting::NoiseYaw => "strategy.noise_yaw",
            Setting::Strategy => "strategy.name",
            Setting::PaperSpread => "strategy.paper_spread",
            Setting::BinWidth => "scene.bin_width",
            Setting::BinDepth => "scene.bin_depth",
            Setting::BinWallHeight => "scene.bin_wall_height",
            Setting::Approach => "protocol.approach",
        }
    }

    pub fn from_key(key: &str) -> Option<Setting> {
        Setting::ALL.into_iter().find(|s| s.key() == key)
    }

    /// the words a word setting takes, in code order; empty for numbers
    pub fn choices(self) -> &'static [&'static str] {
        match self {
            Setting::Counting => &["supported", "height"],
            Setting::Observation => &["depth", "poses"],
            Setting::Strategy => &["planned", "barrett_paper"],
            Setting::Approach => &["direct", "guarded"],
            _ => &[],
        }
    }

    /// one line for docs and `mog list settings`
    pub fn doc(self) -> &'static str {
        match self {
            Setting::Friction => "friction coefficient of the objects, > 0 (catalogue default 0.5)",
            Setting::Density => "object density [kg/m^3], > 0 (catalogue default 1000)",
            Setting::Restitution => "object coefficient of restitution, 0 to 1 (catalogue default)",
            Setting::NObjects => {
                "objects in the scene, an integer >= 1 (default: pile 30, surface 12 (fewer for large objects); an APT pile at least N_target + 5)"
            }
            Setting::Counting => "rule counting q: \"supported\" (SPEC, default) or \"height\"",
            Setting::Observation => "what the strategy sees: \"poses\" (a pose estimator, default) or \"depth\" (the camera)",
            Setting::RoundLimit => "most rounds of an APT or PTA trial, an integer >= 1 (default: three per object)",
            Setting::NoisePosition => "pose observation position noise, standard deviation [m], >= 0",
            Setting::NoiseYaw => "pose observation yaw noise, standard deviation [rad], >= 0",
            Setting::Strategy => "grasp strategy: \"planned\" (default) or \"barrett_paper\" (the lab's Barrett routine; other hands skip)",
            Setting::PaperSpread => {
                "barrett_paper's pre-grasp: the angle between fingers 1 and 2 [deg], 0 or 90 to 180 (default 120, the lab's: the three fingers 120 degrees apart; 0: side by side, as the planned grasp)"
            }
            Setting::BinWidth => "inner floor width (x) of both bins [m], 0.1 to 2 (default 0.30)",
            Setting::BinDepth => "inner floor depth (y) of both bins [m], 0.1 to 2 (default 0.20); the target bin stays 0.25 m beyond the source",
            Setting::BinWallHeight => "wall height of both bins, the rim [m], 0.02 to 0.5 (default 0.10)",
            Setting::Approach => {
                "how the arm comes down to the grasp: \"direct\" (default: to the planned depth, whatever it meets) or \"guarded\" (the arm's force-limited move: it stops once the objects push the hand back up with the arm's guard_force, data/hands/*.toml)"
            }
        }
    }

    /// Checks one value from the sweep file and gives its number.
    pub fn parse(self, value: &toml::Value) -> Result<f64, String> {
        let number = || match value {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        match self {
            Setting::Friction | Setting::Density => match number() {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                Some(x) => Err(format!("{} = {x} must be a number above 0", self.name())),
                None => Err(format!("{} must be a number, not {}", self.name(), value.type_str())),
            },
            Setting::Restitution => match number() {
                Some(x) if (0.0..=1.0).contains(&x) => Ok(x),
                Some(x) => Err(format!("restitution = {x} must be between 0 and 1")),
                None => Err(format!("restitution must be a number, not {}", value.type_str())),
            },
            Setting::BinWidth | Setting::BinDepth | Setting::BinWallHeight => {
                let range = if self == Setting::BinWallHeight { 0.02..=0.5 } else { 0.1..=2.0 };
                match number() {
                    Some(x) if range.contains(&x) => Ok(x),
                    Some(x) => Err(format!("{} = {x} must be between {} and {} [m]", self.name(), range.start(), range.end())),
                    None => Err(format!("{} must be a number, not {}", self.name(), value.type_str())),
                }
            }
            Setting::PaperSpread => match number() {
                Some(x) if x == 0.0 || (90.0..=180.0).contains(&x) => Ok(x),
                Some(x) => Err(format!(
                    "paper_spread = {x} must be 0 or between 90 and 180 [deg] (at 90 fingers 1 and 2 stand 35 mm or more from where the three close to, below it farther still, and the hand soon cannot open around that point)"
                )),
                None => Err(format!("paper_spread must be a number, not {}", value.type_str())),
            },
            Setting::NoisePosition | Setting::NoiseYaw => match number() {
                Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
                Some(x) => Err(format!("{} = {x} must be a number of at least 0", self.name())),
                None => Err(format!("{} must be a number, not {}", self.name(), value.type_str())),
            },
            Setting::RoundLimit => match value {
                toml::Value::Integer(i) if (1..=100_000).contains(i) => Ok(*i as f64),
                toml::Value::Integer(i) => Err(format!("round_limit = {i} must be between 1 and 100000")),
                _ => Err(format!("round_limit must be an integer, not {}", value.type_str())),
            },
            Setting::NObjects => match value {
                toml::Value::Integer(i) if (1..=10_000).contains(i) => Ok(*i as f64),
                toml::Value::Integer(i) => Err(format!("n_objects = {i} must be between 1 and 10000")),
                _ => Err(format!("n_objects must be an integer, not {}", value.type_str())),
            },
            Setting::Counting | Setting::Observation | Setting::Strategy | Setting::Approach => {
                let choices = self.choices();
                let quoted = choices.iter().map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(" or ");
                match value.as_str() {
                    Some(word) => match choices.iter().position(|c| *c == word) {
                        Some(code) => Ok(code as f64),
                        None => Err(format!("{} = \"{word}\" is not {quoted}", self.name())),
                    },
                    None => Err(format!("{} must be {quoted}, not {}", self.name(), value.type_str())),
                }
            }
        }
    }

    /// The value as the user wrote it: `0.3`, `30`, `height`.
    pub fn text(self, value: f64) -> String {
        match self.choices() {
            [] => {
                let mut s = String::new();
                let _ = write!(s, "{value}");
                s
            }
            words => words.get(value as usize).copied().unwrap_or("?").to_string(),
        }
    }
}

/// `counting=height,friction=0.3` for a trial's overrides (empty when none), in the sweep
/// file's names.
pub fn settings_text(overrides: &[(String, f64)]) -> String {
    overrides
        .iter()
        .map(|(key, value)| match Setting::from_key(key) {
            Some(s) => format!("{}={}", s.name(), s.text(*value)),
            None => format!("{key}={value}"),
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// The word a trial's overrides choose for `setting`, or `default` when not overridden.
pub fn word_setting(overrides: &[(String, f64)], setting: Setting, default: &'static str) -> &'static str {
    overrides.iter().rev().find(|(k, _)| k == setting.key()).and_then(|(_, v)| setting.choices().get(*v as usize).copied()).unwrap_or(default)
}

/// The number a trial's overrides give `setting`, if any.
pub fn number_setting(overrides: &[(String, f64)], setting: Setting) -> Option<f64> {
    overrides.iter().rev().find(|(k, _)| k == setting.key()).map(|(_, v)| *v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_travel_as_their_index_and_come_back() {
        let code = Setting::Counting.parse(&toml::Value::String("height".into())).unwrap();
        assert_eq!(code, 1.0);
        assert_eq!(Setting::Counting.text(code), "height");
        let o = vec![("protocol.counting".to_string(), code), ("object.friction".to_string(), 0.3)];
        assert_eq!(settings_text(&o), "counting=height,friction=0.3");
        assert_eq!(word_setting(&o, Setting::Counting, "supported"), "height");
        assert_eq!(word_setting(&o, Setting::Observation, "depth"), "depth");
        assert_eq!(number_setting(&o, Setting::Friction), Some(0.3));
    }

    #[test]
    fn bad_values_name_the_setting() {
        assert!(Setting::Friction.parse(&toml::Value::Float(-1.0)).unwrap_err().contains("friction = -1"));
        assert!(Setting::NObjects.parse(&toml::Value::Float(2.5)).unwrap_err().contains("integer"));
        assert!(Setting::Observation.parse(&toml::Value::String("rgb".into())).unwrap_err().contains("\"depth\" or \"poses\""));
        assert!(Setting::BinWidth.parse(&toml::Value::Float(0.05)).unwrap_err().contains("bin_width = 0.05 must be between 0.1 and 2"));
        assert!(Setting::BinWallHeight.parse(&toml::Value::Float(0.6)).unwrap_err().contains("bin_wall_height = 0.6"));
        assert_eq!(Setting::BinDepth.parse(&toml::Value::Float(0.4)), Ok(0.4));
    }
}
