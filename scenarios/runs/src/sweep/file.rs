//! Sweep files: the cross product to run, in TOML, read into a `Sweep`.
//!
//! Reading checks syntax, keys and types (serde, unknown keys refused), then values: at least one
//! trial, known protocol and scenario names, targets where they belong, known settings with
//! valid values. Hand and object names are the trial runner's to check (`TrialRunner::validate`),
//! since a runner may know more than the baselines; `Sweep::at` gives them the place of a name
//! in the file for their error.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::names;
use super::settings::{self, Setting, SettingValue};
use super::SweepError;
use scenarios::params::TrialParams;
use scenarios::recording::Recording;
use scenarios::rng::name_key;
use scenarios::trial::{CellKey, Protocol, Scenario};

/// at most this many trials per cell (the trial id stride)
pub const MAX_TRIALS_PER_CELL: u32 = 1_000_000;

/// One `[[protocol]]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct ProtocolTargets {
    pub kind: Protocol,
    /// OPO: p values; APT: N_target values; PTA: `[0]`
    pub targets: Vec<u32>,
}

/// One `[overrides]` key: the setting and the values it sweeps (one value: applied to all).
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub setting: Setting,
    pub values: Vec<SettingValue>,
}

impl Override {
    /// more than one value: the cells differ by this setting
    pub fn is_swept(&self) -> bool {
        self.values.len() > 1
    }
}

/// A sweep, read and checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub name: String,
    pub seed: u64,
    /// trials per cell
    pub trials: u32,
    pub hands: Vec<String>,
    pub objects: Vec<String>,
    pub scenarios: Vec<Scenario>,
    pub protocols: Vec<ProtocolTargets>,
    /// in `Setting::ALL` order
    pub overrides: Vec<Override>,
    /// add the single-object calibration cells (OPO p = 1, APT 1) the metrics need
    pub calibrate: bool,
    /// what the trials record for datasets (`[record]`; all off by default)
    pub record: Recording,
    /// the file path, or `preset 'quick'`
    pub origin: String,
    /// the text as read
    pub text: String,
    /// byte ranges of keys and list items (`hands[1]`, `protocol[0].targets[2]`, `trials`)
    spans: BTreeMap<String, Range<usize>>,
}

/// A cell of the sweep: its key, which `[overrides]` combination, and its position.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// position in the sorted cell list; `trial_id = index * 1_000_000 + trial`
    pub index: u32,
    pub key: CellKey,
    /// index of the `[overrides]` combination, from 0
    pub variant: u32,
    /// the parameters of this variant, which every trial of the cell carries
    pub params: TrialParams,
    /// added for the metrics, not asked for by the file
    pub calibration: bool,
}

impl Cell {
    /// `opo/robotiq_2f85/cube_m_s/pile/2`: the text a trial's seed is derived from
    pub fn key_text(&self) -> String {
        key_text(&self.key)
    }

    /// `friction=0.3,counting=height`
    pub fn settings_text(&self) -> String {
        self.params.text()
    }
}

pub fn key_text(key: &CellKey) -> String {
    format!("{}/{}/{}/{}/{}", key.protocol.name(), key.hand, key.object, key.scenario.name(), key.target)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    name: Spanned<String>,
    seed: Spanned<u64>,
    trials: Spanned<i64>,
    hands: Spanned<Vec<Spanned<String>>>,
    objects: Spanned<Vec<Spanned<String>>>,
    scenarios: Spanned<Vec<Spanned<String>>>,
    protocol: Spanned<Vec<Spanned<RawProtocol>>>,
    #[serde(default)]
    overrides: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    calibrate: Option<bool>,
    #[serde(default)]
    record: Recording,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProtocol {
    kind: Spanned<String>,
    targets: Option<Spanned<Vec<Spanned<i64>>>>,
}

impl Sweep {
    /// whether some setting is swept, so that cells of one key differ by variant
    pub fn has_variants(&self) -> bool {
        self.overrides.iter().any(Override::is_swept)
    }

    /// Reads a sweep from TOML text; `origin` names it in errors (a path, `preset 'quick'`).
    pub fn from_toml(origin: &str, text: &str) -> Result<Sweep, SweepError> {
        let raw: RawSweep = toml::from_str(text).map_err(|e| toml_error(origin, text, &e))?;
        let mut spans = BTreeMap::new();
        let at = |span: Range<usize>, key: &str| at_span(origin, text, span, key);

        // trials
        let trials = *raw.trials.get_ref();
        spans.insert("trials".to_string(), raw.trials.span());
        if trials < 1 || trials > MAX_TRIALS_PER_CELL as i64 {
            return Err(SweepError::input(format!(
                "{}trials = {trials}: a cell needs between 1 and {MAX_TRIALS_PER_CELL} trials",
                at(raw.trials.span(), "trials")
            )));
        }

        // names, each list non-empty and without repeats
        let list = |key: &str, items: &Spanned<Vec<Spanned<String>>>, spans: &mut BTreeMap<String, Range<usize>>| -> Result<Vec<String>, SweepError> {
            if items.get_ref().is_empty() {
                return Err(SweepError::input(format!("{}the list is empty", at(items.span(), key))));
            }
            let mut out: Vec<String> = Vec::new();
            for (i, item) in items.get_ref().iter().enumerate() {
                let name = item.get_ref().clone();
                let here = format!("{key}[{i}]");
                if out.contains(&name) {
                    return Err(SweepError::input(format!("{}'{name}' is listed twice", at(item.span(), &here))));
                }
                spans.insert(here, item.span());
                out.push(name);
            }
            spans.insert(key.to_string(), items.span());
            Ok(out)
        };
        let hands = list("hands", &raw.hands, &mut spans)?;
        let objects = list("objects", &raw.objects, &mut spans)?;
        let scenario_names = list("scenarios", &raw.scenarios, &mut spans)?;
        let mut scenarios = Vec::new();
        for (i, name) in scenario_names.iter().enumerate() {
            let known: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
            let scenario = Scenario::from_name(name).ok_or_else(|| {
                SweepError::input(format!(
                    "{}{}",
                    at(spans[&format!("scenarios[{i}]")].clone(), &format!("scenarios[{i}]")),
                    names::unknown("scenario", name, known)
                ))
            })?;
            scenarios.push(scenario);
        }

        // protocols and their targets
        if raw.protocol.get_ref().is_empty() {
            return Err(SweepError::input(format!("{}no [[protocol]] table", at(raw.protocol.span(), "protocol"))));
        }
        let mut protocols: Vec<ProtocolTargets> = Vec::new();
        for (i, p) in raw.protocol.get_ref().iter().enumerate() {
            let here = format!("protocol[{i}]");
            let p = p.get_ref();
            let kind_name = p.kind.get_ref();
            let known: Vec<&str> = Protocol::ALL.iter().map(|p| p.name()).collect();
            let kind = Protocol::from_name(kind_name)
                .ok_or_else(|| SweepError::input(format!("{}{}", at(p.kind.span(), &format!("{here}.kind")), names::unknown("protocol", kind_name, known))))?;
            if protocols.iter().any(|q| q.kind == kind) {
                return Err(SweepError::input(format!(
                    "{}protocol '{kind_name}' has two [[protocol]] tables; list all its targets in one",
                    at(p.kind.span(), &format!("{here}.kind"))
                )));
            }
            let targets = match (kind, &p.targets) {
                (Protocol::Pta, None) => vec![0],
                (Protocol::Pta, Some(t)) => {
                    return Err(SweepError::input(format!("{}pta takes no targets: it empties the source bin", at(t.span(), &format!("{here}.targets")))));
                }
                (_, None) => return Err(SweepError::input(format!("{}{kind_name} needs `targets`, a list of object counts", at(p.kind.span(), &here)))),
                (_, Some(t)) => {
                    if t.get_ref().is_empty() {
                        return Err(SweepError::input(format!("{}the list is empty", at(t.span(), &format!("{here}.targets")))));
                    }
                    let mut out = Vec::new();
                    for (j, v) in t.get_ref().iter().enumerate() {
                        let key = format!("{here}.targets[{j}]");
                        let value = *v.get_ref();
                        if !(1..=10_000).contains(&value) {
                            return Err(SweepError::input(format!("{}target {value} must be between 1 and 10000 objects", at(v.span(), &key))));
                        }
                        if out.contains(&(value as u32)) {
                            return Err(SweepError::input(format!("{}target {value} is listed twice", at(v.span(), &key))));
                        }
                        spans.insert(key, v.span());
                        out.push(value as u32);
                    }
                    out
                }
            };
            spans.insert(here, raw.protocol.get_ref()[i].span());
            protocols.push(ProtocolTargets { kind, targets });
        }

        // overrides: documented settings only, a value or a non-empty list of them
        let mut overrides = Vec::new();
        for (key, value) in &raw.overrides {
            let name = key.get_ref();
            let here = format!("overrides.{name}");
            let known: Vec<&str> = Setting::ALL.iter().map(|s| s.name()).collect();
            let setting = Setting::from_name(name)
                .ok_or_else(|| SweepError::input(format!("{}{}", at(key.span(), "overrides"), names::unknown("setting", name, known))))?;
            let items: Vec<&toml::Value> = match value.get_ref() {
                toml::Value::Array(a) => a.iter().collect(),
                v => vec![v],
            };
            if items.is_empty() {
                return Err(SweepError::input(format!("{}the list is empty", at(value.span(), &here))));
            }
            let mut values = Vec::new();
            for item in items {
                let v = settings::parse(setting, item).map_err(|m| SweepError::input(format!("{}{m}", at(value.span(), &here))))?;
                if values.contains(&v) {
                    return Err(SweepError::input(format!("{}{} is listed twice", at(value.span(), &here), v.text())));
                }
                values.push(v);
            }
            spans.insert(here, value.span());
            overrides.push(Override { setting, values });
        }
        overrides.sort_by_key(|o| o.setting);
        // exploration's spreads do nothing without exploration: a sweep that sets them means it
        let explores = overrides.iter().any(|o| o.setting == Setting::Explore && o.values.contains(&SettingValue::Explore(true)));
        if let Some(o) = overrides.iter().find(|o| matches!(o.setting, Setting::ExplorePosition | Setting::ExploreYaw | Setting::ExploreOpening)) {
            if !explores {
                let here = format!("overrides.{}", o.setting.name());
                return Err(SweepError::input(format!(
                    "{}{} has no effect without explore = true; add it to [overrides]",
                    at(spans[&here].clone(), &here),
                    o.setting.name()
                )));
            }
        }

        Ok(Sweep {
            name: raw.name.into_inner(),
            seed: raw.seed.into_inner(),
            trials: trials as u32,
            hands,
            objects,
            scenarios,
            protocols,
            overrides,
            calibrate: raw.calibrate.unwrap_or(true),
            record: raw.record,
            origin: origin.to_string(),
            text: text.to_string(),
            spans,
        })
    }

    /// `sweep.toml:4:10: hands[1]: `: where a key or list item is, to start an error message
    /// (`hands[1]`, `objects[0]`, `protocol[0].targets[2]`, `overrides.friction`, `trials`).
    pub fn at(&self, key: &str) -> String {
        match self.spans.get(key) {
            Some(span) => at_span(&self.origin, &self.text, span.clone(), key),
            None => format!("{}: {key}: ", self.origin),
        }
    }

    /// The override combinations: every choice of one value per setting, the last setting
    /// changing fastest. One empty combination when there are no overrides.
    pub fn variants(&self) -> Vec<TrialParams> {
        let mut out = vec![TrialParams::default()];
        for o in &self.overrides {
            out = out.into_iter().flat_map(|params| o.values.iter().map(move |v| params.clone().with(*v))).collect();
        }
        out
    }

    /// Every cell of the sweep, sorted by key then variant: the cross product of protocols and
    /// their targets, hands, objects, scenarios and override combinations, plus (with
    /// `calibrate`) the single-object cells the metrics need that the file did not ask for:
    /// OPO p = 1 (t_SOG) for every hand, object and scenario with an OPO p > 1, APT or PTA cell,
    /// and APT 1 (t_sopt) for those with an APT or PTA cell.
    pub fn cells(&self) -> Vec<Cell> {
        let mut keys: BTreeMap<CellKey, bool> = BTreeMap::new();
        for p in &self.protocols {
            for &target in &p.targets {
                for hand in &self.hands {
                    for object in &self.objects {
                        for &scenario in &self.scenarios {
                            keys.insert(CellKey { protocol: p.kind, hand: hand.clone(), object: object.clone(), scenario, target }, false);
                        }
                    }
                }
            }
        }
        if self.calibrate {
            let needs_sog = self.protocols.iter().any(|p| p.kind != Protocol::Opo || p.targets.iter().any(|&t| t > 1));
            let needs_sopt = self.protocols.iter().any(|p| p.kind != Protocol::Opo);
            for hand in &self.hands {
                for object in &self.objects {
                    for &scenario in &self.scenarios {
                        let key = |protocol, target| CellKey { protocol, hand: hand.clone(), object: object.clone(), scenario, target };
                        if needs_sog {
                            keys.entry(key(Protocol::Opo, 1)).or_insert(true);
                        }
                        if needs_sopt {
                            keys.entry(key(Protocol::Apt, 1)).or_insert(true);
                        }
                    }
                }
            }
        }
        let variants = self.variants();
        let mut cells = Vec::with_capacity(keys.len() * variants.len());
        for (key, calibration) in keys {
            for (variant, params) in variants.iter().enumerate() {
                let index = cells.len() as u32;
                cells.push(Cell { index, key: key.clone(), variant: variant as u32, params: params.clone(), calibration });
            }
        }
        cells
    }

    /// What decides the trials, as text: seed, trials per cell, and every cell with its
    /// settings. Two sweeps with the same canonical text run the same trials (comments, key
    /// order and the name do not matter).
    pub fn canonical(&self) -> String {
        let mut s = format!("seed = {}\ntrials = {}\n", self.seed, self.trials);
        // a recorded sweep's parts hold another table: its results are not another's to resume
        if self.record.any() {
            s.push_str(&format!("record = {}\n", self.record.text()));
        }
        for c in self.cells() {
            s.push_str(&format!("{} {} [{}]\n", c.key_text(), c.variant, c.settings_text()));
        }
        s
    }

    /// 16 hex digits identifying the sweep's trials (FNV-1a of `canonical`).
    pub fn hash(&self) -> String {
        format!("{:016x}", name_key(&self.canonical()))
    }
}

/// `sweep.toml:4:10: hands[1]: `
fn at_span(origin: &str, text: &str, span: Range<usize>, key: &str) -> String {
    format!("{}{key}: ", crate::error::at_span(origin, text, span))
}

/// A toml error as one line: `sweep.toml:3:9: invalid type: ...`.
fn toml_error(origin: &str, text: &str, e: &toml::de::Error) -> SweepError {
    crate::error::from_toml(origin, text, e, |_| String::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use scenarios::protocols::Counting;

    const SMALL: &str = r#"
name = "small"
seed = 7
trials = 3
hands = ["robotiq_2f85", "barrett_bh8"]
objects = ["cube_m_s"]
scenarios = ["pile", "surface"]
[[protocol]]
kind = "opo"
targets = [2, 3]
[[protocol]]
kind = "pta"
[overrides]
friction = [0.3, 0.8]
counting = "height"
"#;

    #[test]
    fn a_sweep_reads_into_sorted_cells_with_calibration() {
        let s = Sweep::from_toml("small.toml", SMALL).unwrap();
        assert_eq!((s.seed, s.trials), (7, 3));
        assert_eq!(s.protocols[1], ProtocolTargets { kind: Protocol::Pta, targets: vec![0] });
        assert_eq!(s.overrides.iter().map(|o| o.setting).collect::<Vec<_>>(), [Setting::Friction, Setting::Counting]);
        let cells = s.cells();
        // (opo 1 calib, opo 2, opo 3, apt 1 calib, pta) x 2 hands x 2 scenarios x 2 variants
        assert_eq!(cells.len(), 5 * 2 * 2 * 2);
        assert!(cells.windows(2).all(|w| (&w[0].key, w[0].variant) < (&w[1].key, w[1].variant)));
        assert!(cells.iter().enumerate().all(|(i, c)| c.index as usize == i));
        let calib: Vec<_> = cells.iter().filter(|c| c.calibration).map(|c| (c.key.protocol, c.key.target)).collect();
        assert_eq!(calib.len(), 2 * 2 * 2 * 2);
        assert!(calib.iter().all(|k| *k == (Protocol::Opo, 1) || *k == (Protocol::Apt, 1)));
        assert_eq!(cells[0].settings_text(), "friction=0.3,counting=height");
        assert_eq!(cells[1].settings_text(), "friction=0.8,counting=height");
        assert_eq!(cells[0].params.values(), [SettingValue::Friction(0.3), SettingValue::Counting(Counting::Height)]);
    }

    #[test]
    fn the_hash_ignores_comments_and_order_but_not_seeds() {
        let a = Sweep::from_toml("a", SMALL).unwrap();
        let reordered = SMALL.replace(r#"hands = ["robotiq_2f85", "barrett_bh8"]"#, "# a comment\nhands = [\"barrett_bh8\", \"robotiq_2f85\"]");
        assert_eq!(a.hash(), Sweep::from_toml("b", &reordered).unwrap().hash());
        assert_ne!(a.hash(), Sweep::from_toml("c", &SMALL.replace("seed = 7", "seed = 8")).unwrap().hash());
    }

    fn err(text: &str) -> String {
        Sweep::from_toml("s.toml", text).unwrap_err().message
    }

    #[test]
    fn bad_values_are_placed_and_named() {
        assert_eq!(err(&SMALL.replace("trials = 3", "trials = 0")), "s.toml:4:10: trials: trials = 0: a cell needs between 1 and 1000000 trials");
        assert!(err(&SMALL.replace("\"opo\"", "\"opp\"")).starts_with("s.toml:9:8: protocol[0].kind: unknown protocol 'opp'; did you mean 'opo'?"));
        assert!(err(&SMALL.replace("\"surface\"", "\"surfce\"")).contains("scenarios[1]: unknown scenario 'surfce'; did you mean 'surface'?"));
        assert!(err(&SMALL.replace("friction =", "frictoin =")).contains("overrides: unknown setting 'frictoin'; did you mean 'friction'?"));
        assert!(err(&SMALL.replace("\"height\"", "\"tall\"")).contains("overrides.counting: counting = \"tall\" is not \"supported\" or \"height\""));
        assert!(err(&SMALL.replace("kind = \"pta\"", "kind = \"pta\"\ntargets = [3]")).contains("pta takes no targets"));
        assert!(err(&SMALL.replace("seed = 7", "seed = 7\ncolour = 1")).starts_with("s.toml:4:1: unknown field `colour`"));
        assert!(err(&SMALL.replace("trials = 3", "trials = = 3")).starts_with("s.toml:4:10: invalid string"));
        assert!(err(&format!("{SMALL}[record]\nimages = true\n")).contains("unknown field `images`, expected one of `observations`, `depth`, `hand`"));
        assert!(err(&SMALL.replace("counting = \"height\"", "explore_yaw = 0.2"))
            .contains("overrides.explore_yaw: explore_yaw has no effect without explore = true"));
        assert!(Sweep::from_toml("s.toml", &SMALL.replace("counting = \"height\"", "explore_yaw = 0.2\nexplore = [false, true]")).is_ok());
        assert!(err(&format!("{SMALL}[record]\ndepth = 1\n")).contains("invalid type: integer `1`, expected a boolean"));
    }

    #[test]
    fn record_is_off_by_default_and_changes_the_hash_only_when_on() {
        let plain = Sweep::from_toml("a", SMALL).unwrap();
        assert_eq!(plain.record, Recording::default());
        let off = Sweep::from_toml("b", &format!("{SMALL}[record]\ndepth = false\n")).unwrap();
        assert_eq!(plain.hash(), off.hash());
        let on = Sweep::from_toml("c", &format!("{SMALL}[record]\nobservations = true\nhand = true\n")).unwrap();
        assert_eq!(on.record, Recording { observations: true, depth: false, hand: true });
        assert_ne!(plain.hash(), on.hash());
    }
}
