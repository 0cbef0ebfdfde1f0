//! The seam between the sweep layer and whatever runs a trial.
//!
//! A `TrialRunner` is shared by every worker thread (`&self`, hence `Sync`): the immutable part
//! (catalogue, hand models, settled-scene recipes). Each worker thread makes one `Worker` with
//! `worker()` and hands it to every trial it runs: the per-worker scratch (an
//! `engine::Workspace`, buffers, a cache of settled scenes) reused across trials, never shared.
//! The record must depend on the spec alone, never on what a worker ran before; that is what
//! makes a sweep's results the same for any thread count, sharding or resume.

use super::file::Sweep;
use super::names;
use super::SweepError;
use scenarios::objects::Catalogue;
use scenarios::params::SceneOverrides;
use scenarios::scenes::{trial_count, Layout};
use scenarios::trial::{CellKey, Protocol, Scenario, TrialRecord, TrialSpec};

/// Runs trials of a sweep. Implemented by the protocol runners of the benchmark, and by test
/// doubles.
pub trait TrialRunner: Sync {
    /// per-worker reusable scratch, made once per worker thread
    type Worker: Send;

    /// A fresh worker state.
    fn worker(&self) -> Self::Worker;

    /// Runs one trial. A trial that fails in the simulation reports it in its status
    /// (`diverged`, ...); a panic is a bug and stops the sweep (finished parts are kept).
    fn run(&self, spec: &TrialSpec, worker: &mut Self::Worker) -> TrialRecord;

    /// Checks a sweep before anything runs or is written: names it does not know and impossible
    /// values are an error (`SweepError::input`, starting with `sweep.at(key)`); cells it cannot
    /// do are returned with the reason, and are recorded as `skipped` without running.
    fn validate(&self, sweep: &Sweep) -> Result<Vec<SkippedCell>, SweepError>;

    /// a short name recorded in the files' metadata (`mogbench.runner`)
    fn name(&self) -> &str;

    /// whether its records are made up rather than simulated (a test double): the report
    /// says so above its numbers
    fn synthetic(&self) -> bool {
        false
    }
}

/// A cell a runner cannot do, for every override variant of it.
#[derive(Clone, Debug, PartialEq)]
pub struct SkippedCell {
    pub cell: CellKey,
    pub reason: String,
    /// the `[overrides]` variant skipped (`None`: every variant of the cell)
    pub variant: Option<u32>,
}

/// Objects in a cell's scene when the sweep does not set `n_objects`: what the trial runner
/// builds (`scenes::trial_count`: 30 in a pile, 12 on a surface, fewer for large objects, an
/// APT pile at least the target plus 5); for a name outside the catalogue, 30 or 12.
pub fn default_n_objects(object: &str, scenario: Scenario, protocol: Protocol, target: u32, scene: &SceneOverrides) -> u32 {
    match Catalogue::builtin().get(object) {
        Ok(def) => trial_count(def, scenario, protocol, target, &Layout::default().with_overrides(scene)),
        Err(_) => match scenario {
            Scenario::Pile => 30,
            Scenario::Surface => 12,
        },
    }
}

/// The checks every runner of the built-in catalogue makes (`sweep::names`): hands and objects
/// it knows (with the nearest name suggested), no target above an `n_objects` the file sets,
/// and the cells whose target is above what their scene holds by default, skipped with the
/// reason. Which cells a hand cannot do is the runner's to add.
pub fn check_sweep(sweep: &Sweep) -> Result<Vec<SkippedCell>, SweepError> {
    for (i, hand) in sweep.hands.iter().enumerate() {
        if !names::HANDS.contains(&hand.as_str()) {
            let key = format!("hands[{i}]");
            return Err(SweepError::input(format!("{}{}", sweep.at(&key), names::unknown("hand", hand, names::HANDS))));
        }
    }
    let objects = names::objects();
    for (i, object) in sweep.objects.iter().enumerate() {
        if !objects.contains(&object.as_str()) {
            let key = format!("objects[{i}]");
            return Err(SweepError::input(format!("{}{}", sweep.at(&key), names::unknown("object", object, objects.iter().copied()))));
        }
    }

    // targets against an n_objects the file sets: the user's number, so an error
    for variant in sweep.variants() {
        let Some(n) = variant.scene.n_objects else { continue };
        // the count is the same in every scene: the message names the first
        let (Some(scenario), Some(object)) = (sweep.scenarios.first(), sweep.objects.first()) else { continue };
        for (i, p) in sweep.protocols.iter().enumerate() {
            for (j, &target) in p.targets.iter().enumerate() {
                if target > n {
                    let key = format!("protocol[{i}].targets[{j}]");
                    return Err(SweepError::input(format!(
                        "{}{} target {target} is more than the {n} objects of the {object} {} scene (n_objects in [overrides]); lower the target or raise n_objects",
                        sweep.at(&key),
                        p.kind.name(),
                        scenario.name()
                    )));
                }
            }
        }
    }

    // targets against the scene's own count: a grid (a preset) may ask for more than a
    // scene can hold, such as APT 10 on a surface of large objects; those cells are skipped
    let mut skipped = Vec::new();
    for cell in sweep.cells() {
        if cell.params.scene.n_objects.is_some() {
            continue;
        }
        let k = &cell.key;
        let n = default_n_objects(&k.object, k.scenario, k.protocol, k.target, &cell.params.scene);
        if k.target > n {
            let reason = format!(
                "{} target {} is more than the {n} objects a {} scene of {} holds by default; set n_objects to change it",
                k.protocol.name(),
                k.target,
                k.scenario.name(),
                k.object
            );
            skipped.push(SkippedCell { cell: k.clone(), reason, variant: Some(cell.variant) });
        }
    }
    Ok(skipped)
}
