//! What the probes share: the `SET` environment variable.

use scenarios::params::{Setting, TrialParams};
use runs::sweep::settings;

/// `SET="n_objects=6,strategy=barrett_paper"`: settings by their sweep-file names, checked as
/// a sweep's `[overrides]` are.
pub fn params_from_env() -> TrialParams {
    let text = std::env::var("SET").unwrap_or_default();
    let values: Vec<_> = text
        .split(',')
        .filter(|kv| !kv.is_empty())
        .map(|kv| {
            let (name, value) = kv.split_once('=').expect("SET takes name=value pairs");
            let setting = Setting::from_name(name).unwrap_or_else(|| panic!("SET: unknown setting '{name}'"));
            let value = match (value.parse::<i64>(), value.parse::<f64>()) {
                (Ok(i), _) => toml::Value::Integer(i),
                (_, Ok(x)) => toml::Value::Float(x),
                _ => toml::Value::String(value.to_string()),
            };
            settings::parse(setting, &value).unwrap_or_else(|e| panic!("SET: {e}"))
        })
        .collect();
    TrialParams::of(&values)
}
