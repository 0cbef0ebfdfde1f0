//! What the benchmark asks of a hand comes from its file's `[baseline]`, not its name: a hand
//! file that changes the baseline changes which strategy runs, how many a transfer round aims
//! for and which scenarios are skipped, and a bad `[baseline]` is refused naming the key.

use scenarios::hands::{BaselineStrategy, HandParams};
use scenarios::strategies::{default_for, envelope};
use scenarios::trial::Scenario;

const ROBOTIQ: &str = include_str!("../../../data/hands/robotiq_2f85.toml");
const SOFTHAND: &str = include_str!("../../../data/hands/softhand2.toml");

fn with_baseline(text: &str, old: &str, new: &str) -> Result<HandParams, String> {
    assert!(text.contains(old), "the shipped file no longer says {old:?}");
    HandParams::from_toml_str(&text.replace(old, new), "test.toml").map_err(|e| e.0)
}

#[test]
fn the_shipped_hands_declare_their_baselines() {
    let robotiq = envelope(&HandParams::builtin("robotiq_2f85").unwrap());
    let barrett = envelope(&HandParams::builtin("barrett_bh8").unwrap());
    let softhand = envelope(&HandParams::builtin("softhand2").unwrap());
    assert_eq!((robotiq.baseline, robotiq.max_p), (BaselineStrategy::Topdown, 2));
    assert_eq!((barrett.baseline, barrett.max_p), (BaselineStrategy::Topdown, 3));
    assert_eq!((softhand.baseline, softhand.max_p), (BaselineStrategy::ClusterDrag, 3));
    for s in Scenario::ALL {
        assert!(robotiq.baseline_supports(s) && barrett.baseline_supports(s));
    }
    assert!(softhand.baseline_supports(Scenario::Surface) && !softhand.baseline_supports(Scenario::Pile));
    assert_eq!(default_for(&robotiq, 1).name(), "sop");
    assert_eq!(default_for(&robotiq, 2).name(), "topdown");
    assert_eq!(default_for(&softhand, 2).name(), "cluster_drag");
    let pile = default_for(&softhand, 2).unsuitable(&softhand, Scenario::Pile);
    assert_eq!(pile.as_deref(), Some("the softhand2 baseline (cluster, push and drag, SPEC section 6) is for the surface scenario only"));
    assert_eq!(default_for(&softhand, 2).unsuitable(&softhand, Scenario::Surface), None);
}

#[test]
fn a_hand_file_changes_what_its_baseline_does() {
    let three = envelope(&with_baseline(ROBOTIQ, "max_p = 2", "max_p = 3").unwrap());
    assert_eq!(three.max_p, 3);
    let softhand_on_piles = envelope(&with_baseline(SOFTHAND, "scenarios = [\"surface\"]", "scenarios = [\"surface\", \"pile\"]").unwrap());
    assert_eq!(default_for(&softhand_on_piles, 2).unsuitable(&softhand_on_piles, Scenario::Pile), None);
    let surface_only = envelope(&with_baseline(ROBOTIQ, "scenarios = [\"pile\", \"surface\"]", "scenarios = [\"surface\"]").unwrap());
    assert!(!surface_only.baseline_supports(Scenario::Pile));
}

#[test]
fn a_bad_baseline_is_refused_naming_the_key() {
    let e = with_baseline(ROBOTIQ, "max_p = 2", "max_p = 0").unwrap_err();
    assert_eq!(e, "test.toml: baseline.max_p: must be in [1, 10], got 0");
    let e = with_baseline(ROBOTIQ, "scenarios = [\"pile\", \"surface\"]", "scenarios = []").unwrap_err();
    assert!(e.starts_with("test.toml: baseline.scenarios: must name at least one"), "{e}");
    let e = with_baseline(ROBOTIQ, "strategy = \"topdown\"", "strategy = \"grab\"").unwrap_err();
    assert!(e.contains("unknown variant `grab`") && e.contains("topdown"), "{e}");
    let e = with_baseline(ROBOTIQ, "scenarios = [\"pile\", \"surface\"]", "scenarios = [\"piles\"]").unwrap_err();
    assert!(e.contains("unknown variant `piles`"), "{e}");
}
