//! What the probes share: the `SET` environment variable.

/// `SET="scene.n_objects=6,strategy.name=1"`: overrides as `TrialSpec::overrides` takes them
/// (keys as `sweep::Setting::key` spells them, words as their index).
pub fn overrides_from_env() -> Vec<(String, f64)> {
    std::env::var("SET")
        .unwrap_or_default()
        .split(',')
        .filter(|kv| !kv.is_empty())
        .map(|kv| {
            let (k, v) = kv.split_once('=').expect("SET takes key=value pairs");
            (k.to_string(), v.parse().expect("SET values are numbers"))
        })
        .collect()
}
