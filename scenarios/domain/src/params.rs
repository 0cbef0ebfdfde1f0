//! What a trial runs with beyond its cell: the sweep's `[overrides]`, read once into types
//! (`sweep::Setting` reads them from the file) and carried by every trial of the cell. A field
//! left `None` keeps its layer's default; that a field was set, not only its value, is kept,
//! because the tables name exactly the settings the sweep changed.
//!
//! The groups follow the layers that read them: `objects` the scene's objects, `scene` the
//! scene builder, the rest the protocol and the strategy. The shared model of a cell depends on
//! `objects` and `scene` only (`TrialParams::model_key`).

use crate::protocols::{Approach, Counting};
use crate::strategies::{ObservationKind, StrategyChoice};

/// The objects' material, replacing the catalogue's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjectOverrides {
    pub friction: Option<f64>,
    /// [kg/m^3]
    pub density: Option<f64>,
    pub restitution: Option<f64>,
}

/// The scene's size: how many objects, and the bins.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneOverrides {
    pub n_objects: Option<u32>,
    /// inner floor width (x) of both bins [m]
    pub bin_width: Option<f64>,
    /// inner floor depth (y) of both bins [m]
    pub bin_depth: Option<f64>,
    /// wall height of both bins [m]
    pub bin_wall_height: Option<f64>,
}

/// A trial's parameters beyond its cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialParams {
    pub objects: ObjectOverrides,
    pub scene: SceneOverrides,
    pub counting: Option<Counting>,
    pub observation: Option<ObservationKind>,
    /// most rounds of an APT or PTA trial
    pub round_limit: Option<u32>,
    /// standard deviation of the pose observation's position noise [m]
    pub noise_position: Option<f64>,
    /// standard deviation of the pose observation's yaw noise [rad]
    pub noise_yaw: Option<f64>,
    pub strategy: Option<StrategyChoice>,
    /// the angle between the Barrett's fingers 1 and 2 in the lab routine's pre-grasp [deg]
    pub paper_spread: Option<f64>,
    pub approach: Option<Approach>,
    /// most descents of one round
    pub approach_tries: Option<u32>,
    /// whether a single pick whose open hand would strike a wall drags its object off the walls
    /// first (default true)
    pub wall_drags: Option<bool>,
    /// perturb each executed grasp for datasets (`strategies::Explore`)
    pub explore: Option<bool>,
    /// exploration's standard deviation of the grasp position [m]
    pub explore_position: Option<f64>,
    /// exploration's standard deviation of the grasp yaw [rad]
    pub explore_yaw: Option<f64>,
    /// exploration's standard deviation of the opening [m]
    pub explore_opening: Option<f64>,
}

/// The parts of `TrialParams` a cell's built model depends on, as bits (a map key).
pub type ModelParamsKey = [Option<u64>; 7];

impl TrialParams {
    /// The parameters that change the scene or the model, and nothing else: trials that
    /// differ only in counting, noise or strategy share one model.
    pub fn model_key(&self) -> ModelParamsKey {
        let (o, s) = (&self.objects, &self.scene);
        let bits = |x: Option<f64>| x.map(f64::to_bits);
        [bits(o.friction), bits(o.density), bits(o.restitution), s.n_objects.map(u64::from), bits(s.bin_width), bits(s.bin_depth), bits(s.bin_wall_height)]
    }

    /// whether no setting is set (a sweep without `[overrides]`)
    pub fn is_default(&self) -> bool {
        *self == TrialParams::default()
    }

    pub fn counting(&self) -> Counting {
        self.counting.unwrap_or_default()
    }

    pub fn observation(&self) -> ObservationKind {
        self.observation.unwrap_or_default()
    }
}

/// A setting that takes one of a few words (`counting = "height"`): its words, in the order
/// `mog list settings` shows them, and the word of each value.
pub trait Word: Copy + Sized + 'static {
    const ALL: &'static [Self];
    fn name(self) -> &'static str;
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|w| w.name() == name)
    }
}

/// The settings a sweep's `[overrides]` table may set, by their names in the file.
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
    /// how the arm comes down to the grasp: "limited" (presses with at most the arm's
    /// `push_force`), "direct" (to the planned depth, whatever it meets) or "guarded" (stops
    /// once the objects push back with the arm's `guard_force`)
    Approach,
    /// most descents of one round: a descent stopped short of its depth backs off, and the
    /// strategy plans again from a new look away from where it was stopped
    ApproachTries,
    /// whether a single pick whose open hand would strike a bin wall first drags its object
    /// off the walls: true or false
    WallDrags,
    /// perturb every executed grasp (datasets): true or false
    Explore,
    /// exploration's standard deviation of the grasp position in x and y [m]
    ExplorePosition,
    /// exploration's standard deviation of the grasp yaw [rad]
    ExploreYaw,
    /// exploration's standard deviation of the opening [m]
    ExploreOpening,
}

impl Setting {
    pub const ALL: [Setting; 21] = [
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
        Setting::ApproachTries,
        Setting::WallDrags,
        Setting::Explore,
        Setting::ExplorePosition,
        Setting::ExploreYaw,
        Setting::ExploreOpening,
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
            Setting::ApproachTries => "approach_tries",
            Setting::WallDrags => "wall_drags",
            Setting::Explore => "explore",
            Setting::ExplorePosition => "explore_position",
            Setting::ExploreYaw => "explore_yaw",
            Setting::ExploreOpening => "explore_opening",
        }
    }

    pub fn from_name(name: &str) -> Option<Setting> {
        Setting::ALL.into_iter().find(|s| s.name() == name)
    }

    /// the words a word setting takes; empty for numbers
    pub fn choices(self) -> Vec<&'static str> {
        fn names<W: Word>() -> Vec<&'static str> {
            W::ALL.iter().map(|w| w.name()).collect()
        }
        match self {
            Setting::Counting => names::<Counting>(),
            Setting::Observation => names::<ObservationKind>(),
            Setting::Strategy => names::<StrategyChoice>(),
            Setting::Approach => names::<Approach>(),
            _ => Vec::new(),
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
                "how the arm comes down to the grasp: \"limited\" (default: the arm's force-limited descent; it presses on what the hand lands on with at most the arm's push_force, holds while the objects push back harder, and grasps where it stands once they have not given in 0.3 s), \"direct\" (to the planned depth, whatever it meets and however hard: a kinematic arm) or \"guarded\" (the arm's guarded move: it stops once the objects push the hand back up with the arm's guard_force; both forces in data/hands/*.toml)"
            }
            Setting::ApproachTries => {
                "most descents of one round, an integer from 1 to 100 (default 3): a descent the objects stop short of its depth backs off to its start, looks again and comes down where the strategy now plans, away from where it was stopped, all timed in t_approach; 1: one descent, the hand closes where it was stopped (rounds: descents)"
            }
            Setting::WallDrags => {
                "true (default): a single pick whose open hand would strike a bin wall first drags its object off the walls, the hand coming down on its top with the arm's guard_force and sliding it in force mode to where a grasp clears them (rounds: pushes 1, timed in t_approach); false: it grasps by the walls as planned"
            }
            Setting::Explore => {
                "true: every executed grasp is the plan with Gaussian errors on its x, y, yaw and opening, seeded per round, so datasets hold failures too (default false; rounds keep the plan in plan_x .. plan_aperture)"
            }
            Setting::ExplorePosition => "with explore: standard deviation of the grasp's x and y [m], >= 0 (default 0.005)",
            Setting::ExploreYaw => "with explore: standard deviation of the grasp's yaw [rad], >= 0 (default 0.1745, 10 degrees)",
            Setting::ExploreOpening => "with explore: standard deviation of the opening [m], >= 0 (default 0.005; SoftHand-2's pre-shape is kept)",
        }
    }
}

/// One setting with its value, checked: what a sweep's `[overrides]` lists, and what a
/// `TrialParams` reads back as (`TrialParams::values`).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum SettingValue {
    Friction(f64),
    Density(f64),
    Restitution(f64),
    NObjects(u32),
    Counting(Counting),
    Observation(ObservationKind),
    RoundLimit(u32),
    NoisePosition(f64),
    NoiseYaw(f64),
    Strategy(StrategyChoice),
    PaperSpread(f64),
    BinWidth(f64),
    BinDepth(f64),
    BinWallHeight(f64),
    Approach(Approach),
    ApproachTries(u32),
    WallDrags(bool),
    Explore(bool),
    ExplorePosition(f64),
    ExploreYaw(f64),
    ExploreOpening(f64),
}

impl SettingValue {
    pub fn setting(self) -> Setting {
        match self {
            SettingValue::Friction(_) => Setting::Friction,
            SettingValue::Density(_) => Setting::Density,
            SettingValue::Restitution(_) => Setting::Restitution,
            SettingValue::NObjects(_) => Setting::NObjects,
            SettingValue::Counting(_) => Setting::Counting,
            SettingValue::Observation(_) => Setting::Observation,
            SettingValue::RoundLimit(_) => Setting::RoundLimit,
            SettingValue::NoisePosition(_) => Setting::NoisePosition,
            SettingValue::NoiseYaw(_) => Setting::NoiseYaw,
            SettingValue::Strategy(_) => Setting::Strategy,
            SettingValue::PaperSpread(_) => Setting::PaperSpread,
            SettingValue::BinWidth(_) => Setting::BinWidth,
            SettingValue::BinDepth(_) => Setting::BinDepth,
            SettingValue::BinWallHeight(_) => Setting::BinWallHeight,
            SettingValue::Approach(_) => Setting::Approach,
            SettingValue::ApproachTries(_) => Setting::ApproachTries,
            SettingValue::WallDrags(_) => Setting::WallDrags,
            SettingValue::Explore(_) => Setting::Explore,
            SettingValue::ExplorePosition(_) => Setting::ExplorePosition,
            SettingValue::ExploreYaw(_) => Setting::ExploreYaw,
            SettingValue::ExploreOpening(_) => Setting::ExploreOpening,
        }
    }

    /// The value as a number, for the numeric settings (word settings have none).
    pub fn number(self) -> Option<f64> {
        match self {
            SettingValue::Friction(x)
            | SettingValue::Density(x)
            | SettingValue::Restitution(x)
            | SettingValue::NoisePosition(x)
            | SettingValue::NoiseYaw(x)
            | SettingValue::PaperSpread(x)
            | SettingValue::BinWidth(x)
            | SettingValue::BinDepth(x)
            | SettingValue::BinWallHeight(x)
            | SettingValue::ExplorePosition(x)
            | SettingValue::ExploreYaw(x)
            | SettingValue::ExploreOpening(x) => Some(x),
            SettingValue::NObjects(n) | SettingValue::RoundLimit(n) | SettingValue::ApproachTries(n) => Some(n as f64),
            SettingValue::Counting(_)
            | SettingValue::Observation(_)
            | SettingValue::Strategy(_)
            | SettingValue::Approach(_)
            | SettingValue::WallDrags(_)
            | SettingValue::Explore(_) => None,
        }
    }

    /// The value as the user wrote it: `0.3`, `30`, `height` (a whole number prints without
    /// a fraction, as f64's `Display` does).
    pub fn text(self) -> String {
        match self {
            SettingValue::Counting(w) => w.name().to_string(),
            SettingValue::Observation(w) => w.name().to_string(),
            SettingValue::Strategy(w) => w.name().to_string(),
            SettingValue::Approach(w) => w.name().to_string(),
            SettingValue::WallDrags(on) | SettingValue::Explore(on) => on.to_string(),
            numeric => numeric.number().map(|x| x.to_string()).unwrap_or_default(),
        }
    }
}

impl TrialParams {
    /// Parameters setting `values`, in order.
    pub fn of(values: &[SettingValue]) -> TrialParams {
        values.iter().fold(TrialParams::default(), |params, v| params.with(*v))
    }

    /// These parameters with `value` set (a later value of a setting replaces an earlier one).
    pub fn with(mut self, value: SettingValue) -> TrialParams {
        let (o, s) = (&mut self.objects, &mut self.scene);
        match value {
            SettingValue::Friction(x) => o.friction = Some(x),
            SettingValue::Density(x) => o.density = Some(x),
            SettingValue::Restitution(x) => o.restitution = Some(x),
            SettingValue::NObjects(n) => s.n_objects = Some(n),
            SettingValue::BinWidth(x) => s.bin_width = Some(x),
            SettingValue::BinDepth(x) => s.bin_depth = Some(x),
            SettingValue::BinWallHeight(x) => s.bin_wall_height = Some(x),
            SettingValue::Counting(w) => self.counting = Some(w),
            SettingValue::Observation(w) => self.observation = Some(w),
            SettingValue::RoundLimit(n) => self.round_limit = Some(n),
            SettingValue::NoisePosition(x) => self.noise_position = Some(x),
            SettingValue::NoiseYaw(x) => self.noise_yaw = Some(x),
            SettingValue::Strategy(w) => self.strategy = Some(w),
            SettingValue::PaperSpread(x) => self.paper_spread = Some(x),
            SettingValue::Approach(w) => self.approach = Some(w),
            SettingValue::ApproachTries(n) => self.approach_tries = Some(n),
            SettingValue::WallDrags(on) => self.wall_drags = Some(on),
            SettingValue::Explore(on) => self.explore = Some(on),
            SettingValue::ExplorePosition(x) => self.explore_position = Some(x),
            SettingValue::ExploreYaw(x) => self.explore_yaw = Some(x),
            SettingValue::ExploreOpening(x) => self.explore_opening = Some(x),
        }
        self
    }

    /// The settings these parameters set, in `Setting::ALL` order.
    pub fn values(&self) -> Vec<SettingValue> {
        let (o, s) = (&self.objects, &self.scene);
        [
            o.friction.map(SettingValue::Friction),
            o.density.map(SettingValue::Density),
            o.restitution.map(SettingValue::Restitution),
            s.n_objects.map(SettingValue::NObjects),
            self.counting.map(SettingValue::Counting),
            self.observation.map(SettingValue::Observation),
            self.round_limit.map(SettingValue::RoundLimit),
            self.noise_position.map(SettingValue::NoisePosition),
            self.noise_yaw.map(SettingValue::NoiseYaw),
            self.strategy.map(SettingValue::Strategy),
            self.paper_spread.map(SettingValue::PaperSpread),
            s.bin_width.map(SettingValue::BinWidth),
            s.bin_depth.map(SettingValue::BinDepth),
            s.bin_wall_height.map(SettingValue::BinWallHeight),
            self.approach.map(SettingValue::Approach),
            self.approach_tries.map(SettingValue::ApproachTries),
            self.wall_drags.map(SettingValue::WallDrags),
            self.explore.map(SettingValue::Explore),
            self.explore_position.map(SettingValue::ExplorePosition),
            self.explore_yaw.map(SettingValue::ExploreYaw),
            self.explore_opening.map(SettingValue::ExploreOpening),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// `counting=height,friction=0.3`: the settings set, in the sweep file's names and
    /// `Setting::ALL` order (empty when none); the tables' `settings` column.
    pub fn text(&self) -> String {
        self.values().iter().map(|v| format!("{}={}", v.setting().name(), v.text())).collect::<Vec<_>>().join(",")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every setting reads back from the parameters it was written into, in `ALL` order.
    #[test]
    fn every_setting_reads_back_in_all_order() {
        let values = [
            SettingValue::Friction(0.3),
            SettingValue::Density(900.0),
            SettingValue::Restitution(0.2),
            SettingValue::NObjects(5),
            SettingValue::Counting(Counting::Height),
            SettingValue::Observation(ObservationKind::Depth),
            SettingValue::RoundLimit(3),
            SettingValue::NoisePosition(0.002),
            SettingValue::NoiseYaw(0.01),
            SettingValue::Strategy(StrategyChoice::BarrettPaper),
            SettingValue::PaperSpread(150.0),
            SettingValue::BinWidth(0.35),
            SettingValue::BinDepth(0.25),
            SettingValue::BinWallHeight(0.12),
            SettingValue::Approach(Approach::Guarded),
            SettingValue::ApproachTries(2),
            SettingValue::WallDrags(false),
            SettingValue::Explore(true),
            SettingValue::ExplorePosition(0.004),
            SettingValue::ExploreYaw(0.2),
            SettingValue::ExploreOpening(0.003),
        ];
        assert_eq!(values.map(|v| v.setting()), Setting::ALL);
        let params = values.iter().rev().fold(TrialParams::default(), |p, v| p.with(*v));
        assert_eq!(params.values(), values);
        assert_eq!(TrialParams::default().text(), "");
        let two = TrialParams::default().with(SettingValue::Counting(Counting::Height)).with(SettingValue::Friction(0.3));
        assert_eq!(two.text(), "friction=0.3,counting=height");
        assert_eq!(two.counting(), Counting::Height);
        assert_eq!(two.observation(), ObservationKind::Poses);
    }

    /// The model is shared across what does not change it, and only that.
    #[test]
    fn the_model_key_ignores_protocol_and_strategy_settings() {
        let base = TrialParams::default().with(SettingValue::NObjects(6));
        let other =
            base.clone().with(SettingValue::Counting(Counting::Height)).with(SettingValue::NoiseYaw(0.1)).with(SettingValue::Approach(Approach::Guarded));
        assert_eq!(base.model_key(), other.model_key());
        assert_ne!(base.model_key(), base.clone().with(SettingValue::Friction(0.3)).model_key());
        assert_ne!(base.model_key(), base.clone().with(SettingValue::BinDepth(0.3)).model_key());
    }
}
