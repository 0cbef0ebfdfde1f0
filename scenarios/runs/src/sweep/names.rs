//! The public names a sweep may use: objects from the catalogue (`scenarios::objects`), hands from
//! `scenarios::hands`, strategies from `scenarios::strategies`, with the one-line descriptions `mog
//! list` prints. Also the one "unknown name" message every error uses, with the nearest known
//! name (`objects::UnknownName`).

use scenarios::objects::{Catalogue, ObjectSet, UnknownName};

/// The three hands of SPEC section 5.
pub const HANDS: [&str; 3] = scenarios::hands::HAND_NAMES;

/// One line per hand for `mog list hands`.
pub const HAND_DOCS: [(&str, &str); 3] = [
    ("robotiq_2f85", "Robotiq 2F-85 parallel-jaw gripper on a UR5e: two fingers, stroke 0-85 mm, force-limited closing"),
    ("barrett_bh8", "Barrett hand (BH8): three fingers, one spread, breakaway clutches, tactile fingertips and palm"),
    ("softhand2", "Pisa/IIT SoftHand-2 on a Franka: anthropomorphic, 19 elastic joints, 2 synergies (surface scenario)"),
];

/// Every object name of the built-in catalogue, in its order (the 31 of SPEC section 4).
pub fn objects() -> Vec<&'static str> {
    Catalogue::builtin().names()
}

/// The 18 simulated objects (`*_s` sizes) of the paper grid.
pub fn simulated_objects() -> Vec<&'static str> {
    Catalogue::builtin().in_set(ObjectSet::Sim).map(|o| o.name.as_str()).collect()
}

/// The built-in strategies (`scenarios::strategies::STRATEGY_NAMES`), each with a line for `mog list`.
pub fn strategies() -> Vec<(&'static str, &'static str)> {
    let doc = |name: &str| match name {
        "topdown" => "top-down multi-object grasp planned from the observation and p (Robotiq, Barrett)",
        "sop" => "single-object picking, every hand (softhand2: its cluster-and-drag grasp of one); the t_SOG and t_sopt calibration",
        "cluster_drag" => "the softhand2 baseline: cluster k objects under the open hand, drag them in as it closes (surface scenario)",
        "barrett_paper" => {
            "the lab's Barrett routine (HANDS.md): a 120-degree tripod pre-grasp, then stochastic finger steps; \
             select with [overrides] strategy = \"barrett_paper\" (paper_spread sets the pre-grasp)"
        }
        _ => "",
    };
    scenarios::strategies::STRATEGY_NAMES.iter().map(|&n| (n, doc(n))).collect()
}

/// `unknown hand 'robotq'; did you mean 'robotiq_2f85'?` (or the known names when none is near)
pub fn unknown<'a>(what: &'static str, name: &str, known: impl IntoIterator<Item = &'a str>) -> String {
    UnknownName::new(what, name, known).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_catalogue_has_31_objects_18_simulated() {
        assert_eq!(objects().len(), 31);
        assert_eq!(simulated_objects().len(), 18);
    }

    #[test]
    fn typos_get_the_nearest_name() {
        assert!(unknown("hand", "barret_bh8", HANDS).contains("did you mean 'barrett_bh8'?"));
        assert!(unknown("hand", "robotiq", HANDS).contains("did you mean 'robotiq_2f85'?"));
        assert!(unknown("object", "cube_m", objects()).contains("did you mean 'cube_m_s'?"));
    }
}
