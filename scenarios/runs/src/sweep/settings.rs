//! Reading the settings of a sweep's `[overrides]` table: each value checked against its
//! setting (`params::Setting`, the documented names) and made a typed `SettingValue`, which
//! `TrialParams::with` sets. Nothing past this reading sees a setting as text.

pub use scenarios::params::{Setting, SettingValue};

use scenarios::params::Word;
use scenarios::protocols::{Approach, Counting};
use scenarios::strategies::{ObservationKind, StrategyChoice};

/// Checks one value of `setting` from the sweep file.
pub fn parse(setting: Setting, value: &toml::Value) -> Result<SettingValue, String> {
    let name = setting.name();
    let number = || match value {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    let not_a_number = || format!("{name} must be a number, not {}", value.type_str());
    let in_range = |range: std::ops::RangeInclusive<f64>, unit: &str| match number() {
        Some(x) if range.contains(&x) => Ok(x),
        Some(x) => Err(format!("{name} = {x} must be between {} and {}{unit}", range.start(), range.end())),
        None => Err(not_a_number()),
    };
    let positive = || match number() {
        Some(x) if x.is_finite() && x > 0.0 => Ok(x),
        Some(x) => Err(format!("{name} = {x} must be a number above 0")),
        None => Err(not_a_number()),
    };
    let at_least_zero = || match number() {
        Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Some(x) => Err(format!("{name} = {x} must be a number of at least 0")),
        None => Err(not_a_number()),
    };
    let integer = |most: i64| match value {
        toml::Value::Integer(i) if (1..=most).contains(i) => Ok(*i as u32),
        toml::Value::Integer(i) => Err(format!("{name} = {i} must be between 1 and {most}")),
        _ => Err(format!("{name} must be an integer, not {}", value.type_str())),
    };
    let boolean = || match value {
        toml::Value::Boolean(on) => Ok(*on),
        _ => Err(format!("{name} must be true or false, not {}", value.type_str())),
    };
    match setting {
        Setting::Friction => positive().map(SettingValue::Friction),
        Setting::Density => positive().map(SettingValue::Density),
        Setting::Restitution => in_range(0.0..=1.0, "").map(SettingValue::Restitution),
        Setting::BinWidth => in_range(0.1..=2.0, " [m]").map(SettingValue::BinWidth),
        Setting::BinDepth => in_range(0.1..=2.0, " [m]").map(SettingValue::BinDepth),
        Setting::BinWallHeight => in_range(0.02..=0.5, " [m]").map(SettingValue::BinWallHeight),
        Setting::PaperSpread => match number() {
            Some(x) if x == 0.0 || (90.0..=180.0).contains(&x) => Ok(SettingValue::PaperSpread(x)),
            Some(x) => Err(format!(
                "paper_spread = {x} must be 0 or between 90 and 180 [deg] (at 90 fingers 1 and 2 stand 35 mm or more from where the three close to, below it farther still, and the hand soon cannot open around that point)"
            )),
            None => Err(not_a_number()),
        },
        Setting::NoisePosition => at_least_zero().map(SettingValue::NoisePosition),
        Setting::NoiseYaw => at_least_zero().map(SettingValue::NoiseYaw),
        Setting::RoundLimit => integer(100_000).map(SettingValue::RoundLimit),
        Setting::NObjects => integer(10_000).map(SettingValue::NObjects),
        Setting::Counting => word::<Counting>(name, value).map(SettingValue::Counting),
        Setting::Observation => word::<ObservationKind>(name, value).map(SettingValue::Observation),
        Setting::Strategy => word::<StrategyChoice>(name, value).map(SettingValue::Strategy),
        Setting::Approach => word::<Approach>(name, value).map(SettingValue::Approach),
        Setting::ApproachTries => integer(100).map(SettingValue::ApproachTries),
        Setting::WallDrags => boolean().map(SettingValue::WallDrags),
        Setting::Explore => boolean().map(SettingValue::Explore),
        Setting::ExplorePosition => at_least_zero().map(SettingValue::ExplorePosition),
        Setting::ExploreYaw => at_least_zero().map(SettingValue::ExploreYaw),
        Setting::ExploreOpening => at_least_zero().map(SettingValue::ExploreOpening),
    }
}

fn word<W: Word>(name: &str, value: &toml::Value) -> Result<W, String> {
    let quoted = W::ALL.iter().map(|w| format!("\"{}\"", w.name())).collect::<Vec<_>>().join(" or ");
    match value.as_str() {
        Some(text) => W::from_name(text).ok_or_else(|| format!("{name} = \"{text}\" is not {quoted}")),
        None => Err(format!("{name} must be {quoted}, not {}", value.type_str())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_become_their_enums_and_read_back() {
        let height = parse(Setting::Counting, &toml::Value::String("height".into())).unwrap();
        assert_eq!(height, SettingValue::Counting(Counting::Height));
        assert_eq!(height.text(), "height");
        assert_eq!(parse(Setting::Approach, &toml::Value::String("guarded".into())), Ok(SettingValue::Approach(Approach::Guarded)));
        assert_eq!(parse(Setting::NObjects, &toml::Value::Integer(30)), Ok(SettingValue::NObjects(30)));
        assert_eq!(parse(Setting::Friction, &toml::Value::Integer(1)), Ok(SettingValue::Friction(1.0)));
    }

    #[test]
    fn bad_values_name_the_setting() {
        let err = |s: Setting, v: toml::Value| parse(s, &v).unwrap_err();
        assert_eq!(err(Setting::Friction, toml::Value::Float(-1.0)), "friction = -1 must be a number above 0");
        assert_eq!(err(Setting::NObjects, toml::Value::Float(2.5)), "n_objects must be an integer, not float");
        assert_eq!(err(Setting::RoundLimit, toml::Value::Integer(0)), "round_limit = 0 must be between 1 and 100000");
        assert_eq!(err(Setting::Observation, toml::Value::String("rgb".into())), "observation = \"rgb\" is not \"depth\" or \"poses\"");
        assert_eq!(err(Setting::Counting, toml::Value::Integer(1)), "counting must be \"supported\" or \"height\", not integer");
        assert_eq!(err(Setting::BinWidth, toml::Value::Float(0.05)), "bin_width = 0.05 must be between 0.1 and 2 [m]");
        assert_eq!(err(Setting::BinWallHeight, toml::Value::Float(0.6)), "bin_wall_height = 0.6 must be between 0.02 and 0.5 [m]");
        assert_eq!(err(Setting::Restitution, toml::Value::Float(1.5)), "restitution = 1.5 must be between 0 and 1");
        assert_eq!(err(Setting::NoiseYaw, toml::Value::String("x".into())), "noise_yaw must be a number, not string");
        assert_eq!(parse(Setting::BinDepth, &toml::Value::Float(0.4)), Ok(SettingValue::BinDepth(0.4)));
        assert_eq!(err(Setting::Explore, toml::Value::String("yes".into())), "explore must be true or false, not string");
        assert_eq!(err(Setting::ExploreYaw, toml::Value::Float(-0.1)), "explore_yaw = -0.1 must be a number of at least 0");
        assert_eq!(parse(Setting::Explore, &toml::Value::Boolean(true)).map(|v| v.text()), Ok("true".to_string()));
    }
}
