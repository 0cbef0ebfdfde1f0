//! The sweeps embedded in the binary (`data/presets/*.toml`): `quick`, the default of `mog run`,
//! `paper`, the full simulated grid, `dataset`, a recorded sweep for learned planners, and
//! `baselines`, issue 16's acceptance grid.

use super::file::Sweep;
use super::names;
use super::SweepError;

/// name, one line, the TOML text
pub const PRESETS: [(&str, &str, &str); 4] = [
    (
        "quick",
        "the default: every hand, 2 objects, both scenarios, every protocol, 2 trials per cell, 6-object scenes",
        include_str!("../../../../data/presets/quick.toml"),
    ),
    (
        "paper",
        "the full simulated grid: 3 hands, 18 objects, OPO 2-4, APT 5 and 10, PTA, 100 trials per cell",
        include_str!("../../../../data/presets/paper.toml"),
    ),
    (
        "dataset",
        "a recorded dataset: 3 hands, 8 objects, both scenarios, OPO 1-4, explore on, poses, depth images and hand signals, 50 trials per cell",
        include_str!("../../../../data/presets/dataset.toml"),
    ),
    (
        "baselines",
        "what the baselines achieve: 3 hands, 8 objects, both scenarios, OPO 1-4, APT 5 and 10, 20 trials per cell",
        include_str!("../../../../data/presets/baselines.toml"),
    ),
];

/// the preset `mog run` runs without arguments
pub const DEFAULT_PRESET: &str = "quick";

/// A preset by name; an unknown name is an error suggesting the nearest.
pub fn preset(name: &str) -> Result<Sweep, SweepError> {
    let names: Vec<&str> = PRESETS.iter().map(|p| p.0).collect();
    let (_, _, text) = PRESETS.iter().find(|p| p.0 == name).ok_or_else(|| SweepError::input(names::unknown("preset", name, names)))?;
    Sweep::from_toml(&format!("preset '{name}'"), text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::check_sweep;
    use scenarios::trial::{Protocol, Scenario};

    #[test]
    fn presets_read_and_check() {
        for (name, _, _) in PRESETS {
            let sweep = preset(name).unwrap();
            assert_eq!(sweep.name, name);
            let skipped = check_sweep(&sweep).unwrap();
            // only APT targets above what one layer of a large object holds are skipped
            let catalogue = scenarios::objects::Catalogue::builtin();
            for s in &skipped {
                let surface =
                    scenarios::scenes::default_count(catalogue.get(&s.cell.object).unwrap(), Scenario::Surface, &scenarios::scenes::Layout::default());
                assert!(s.cell.protocol == Protocol::Apt && s.cell.scenario == Scenario::Surface && s.cell.target > surface, "{name}: {s:?}");
            }
            match name {
                "quick" | "dataset" | "baselines" => assert!(skipped.is_empty(), "{name}: {skipped:?}"),
                _ => assert!(skipped.iter().any(|s| s.cell.object == "cuboid_l_s" && s.cell.target == 10), "{name}: {skipped:?}"),
            }
        }
        assert!(preset("quik").unwrap_err().message.contains("did you mean 'quick'?"));
        let dataset = preset("dataset").unwrap();
        assert!(dataset.record.observations && dataset.record.depth && dataset.record.hand);
        assert!(dataset.variants().iter().all(|v| v.explore == Some(true)));
    }

    #[test]
    fn the_paper_grid_has_its_calibration() {
        let sweep = preset("paper").unwrap();
        let cells = sweep.cells();
        // (calibration OPO 1 + OPO 2,3,4 + calibration APT 1 + APT 5,10 + PTA) x 3 hands x 18 objects x 2 scenarios
        assert_eq!(cells.len(), 8 * 3 * 18 * 2);
        assert_eq!(cells.iter().filter(|c| c.calibration).count(), 2 * 3 * 18 * 2);
        assert!(cells.iter().filter(|c| c.calibration).all(|c| c.key.target == 1 && matches!(c.key.protocol, Protocol::Opo | Protocol::Apt)));
    }
}
