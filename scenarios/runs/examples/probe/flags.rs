//! The probe's command line: positional arguments, and `--name value` flags (a flag with no
//! value, or followed by another flag, is on).

use runs::sweep::settings;
use scenarios::params::{Setting, TrialParams};

pub struct Flags {
    pairs: Vec<(String, String)>,
}

impl Flags {
    /// Splits `args` (after the subcommand) into positional arguments and flags.
    pub fn parse(args: &[String]) -> (Vec<String>, Flags) {
        let (mut positional, mut pairs) = (Vec::new(), Vec::new());
        let mut i = 0;
        while i < args.len() {
            match args[i].strip_prefix("--") {
                Some(name) => {
                    let value = args.get(i + 1).filter(|v| !v.starts_with("--"));
                    pairs.push((name.replace('-', "_"), value.cloned().unwrap_or_else(|| "1".into())));
                    i += if value.is_some() { 2 } else { 1 };
                }
                None => {
                    positional.push(args[i].clone());
                    i += 1;
                }
            }
        }
        (positional, Flags { pairs })
    }

    /// A flag's value, the last one given.
    pub fn var(&self, name: &str) -> Result<String, std::env::VarError> {
        self.pairs.iter().rev().find(|(k, _)| k == name).map(|(_, v)| v.clone()).ok_or(std::env::VarError::NotPresent)
    }

    /// `--set n_objects=6,strategy=barrett_paper`: settings by their sweep-file names, checked
    /// as a sweep's `[overrides]` are.
    pub fn params(&self) -> TrialParams {
        let text = self.var("set").unwrap_or_default();
        let values: Vec<_> = text
            .split(',')
            .filter(|kv| !kv.is_empty())
            .map(|kv| {
                let (name, value) = kv.split_once('=').expect("--set takes name=value pairs");
                let setting = Setting::from_name(name).unwrap_or_else(|| panic!("--set: unknown setting '{name}'"));
                let value = match (value.parse::<i64>(), value.parse::<f64>(), value.parse::<bool>()) {
                    (Ok(i), _, _) => toml::Value::Integer(i),
                    (_, Ok(x), _) => toml::Value::Float(x),
                    (_, _, Ok(on)) => toml::Value::Boolean(on),
                    _ => toml::Value::String(value.to_string()),
                };
                settings::parse(setting, &value).unwrap_or_else(|e| panic!("--set: {e}"))
            })
            .collect();
        TrialParams::of(&values)
    }
}
