//! The two scenarios of SPEC section 1 as scenes: the workspace (ground, source and target
//! bins), the objects, and their settled poses, built deterministically from a seed.
//!
//! - **pile**: `n` identical objects dropped from random poses over the source bin
//!   (`placement::pile_poses`) and settled until at rest (`settle`);
//! - **surface**: `n` identical objects in one layer on the source bin's floor, at random
//!   non-overlapping positions and random yaw, each on its natural face
//!   (`placement::surface_poses`), settled briefly.
//!
//! A scene is built in two halves so that a hand can join it:
//!
//! 1. `add_scene(builder, ...)` adds the ground, the bins and the objects to an
//!    `engine::ModelBuilder` and returns their body ids (`SceneBodies`). The hand layer calls
//!    the same function (through `SettledScene::add_to`) on the builder that also gets the
//!    hand, before or after the hand's bodies.
//! 2. `SceneSpec::build` builds a model of the scene alone, settles it once, and keeps the
//!    result: a `SettledScene` with the objects' settled poses and the settled engine state.
//!    `SettledScene::restore` writes that state (poses, velocities, sleep, contact cache with
//!    its warm-start impulses) into a state of any model built with `add_to`, so a trial
//!    starts from the settled pile exactly, with its sleeping objects still asleep.
//!
//! Settling costs far more than anything else in setting up a trial, and many trials can share
//! one scene: `SceneCache` settles once per `SceneKey` (object, scenario, count, seed, object
//! parameters, and the rest of the spec) and hands out `Arc<SettledScene>`s.
//!
//! Materials: `add_scene` adds a bin material (the layout's `bin_friction`, restitution 0) for
//! the ground and walls and an object material (the trial's `ObjectParams`), with an explicit
//! object-bin pair at the objects' friction and restitution, so "friction 0.5 between objects
//! and bins" holds whatever the combining rule; two objects meet at the objects' friction.
//!
//! Seeds: placement draws from `Rng::derived(seed, [name_key("scenes.placement")])`, re-drops
//! from `[name_key("scenes.redrop")]`; the seed
//! is the scene's, which the protocol layer derives from the sweep seed and what the scene is
//! for (`rng::derive`), never from the order trials run in.

mod cache;
pub mod layout;
pub mod placement;
pub mod settle;

pub use cache::{SceneCache, SceneKey};
pub use layout::{BinBodies, BinDef, Layout};
pub use settle::{settle, SettleOptions, SettleReport, SettleStatus};

use std::fmt;
use std::ops::Range;
use std::sync::Arc;

use engine::model::PairMaterial;
use engine::{BodyDef, BodyId, BodyKind, MassDef, MaterialDef, MaterialId, Model, ModelBuilder, Quat, Settings, ShapeDef, State, Vec3, Workspace};

use crate::objects::geometry::bounds;
use crate::objects::{ObjectDef, ObjectParams};
use crate::rng::{name_key, Rng};
use crate::trial::{Protocol, Scenario};

/// A body pose: the shape frame's position [m] and rotation.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Pose {
    pub position: Vec3,
    pub rotation: Quat,
}

/// The default number of objects: for a pile 30 (several layers of the 25-40 mm objects), for
/// a surface 12; fewer for large objects, so that a pile's objects fill at most 35% of the
/// source bin up to its rim and a surface's footprints cover at most 30% of its floor; never
/// fewer than 5 (pile) or 3 (surface).
pub fn default_count(object: &ObjectDef, scenario: Scenario, layout: &Layout) -> u32 {
    match scenario {
        Scenario::Pile => {
            let fit = (0.35 * layout.source.volume() / object.volume()).floor() as u32;
            fit.clamp(5, 30)
        }
        Scenario::Surface => {
            let fit = (0.30 * layout.source.floor_area() / placement::footprint_area(&object.shape)).floor() as u32;
            fit.clamp(3, 12)
        }
    }
}

/// The objects in a trial's scene when the sweep does not set them: `default_count`, and for
/// an APT pile at least the target plus a margin of 5 (SPEC section 4), so that the target can
/// be reached despite misses; a surface holds what fits in one layer, and PTA empties
/// whatever there is.
pub fn trial_count(object: &ObjectDef, scenario: Scenario, protocol: Protocol, target: u32, layout: &Layout) -> u32 {
    let base = default_count(object, scenario, layout);
    match (protocol, scenario) {
        (Protocol::Apt, Scenario::Pile) => base.max(target + 5),
        _ => base,
    }
}

/// Everything a scene is built from.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSpec {
    pub object: ObjectDef,
    pub scenario: Scenario,
    pub n_objects: u32,
    /// the scene's seed
    pub seed: u64,
    pub params: ObjectParams,
    pub layout: Layout,
    pub settle: SettleOptions,
    /// the engine settings of the settling run; a trial's model should use the same ones
    pub settings: Settings,
}

impl SceneSpec {
    /// The defaults: `default_count` objects, the catalogue's parameters, the default layout,
    /// the scenario's settle options, the engine's default settings (sleeping on).
    pub fn new(object: &ObjectDef, scenario: Scenario, seed: u64) -> SceneSpec {
        let layout = Layout::default();
        SceneSpec {
            object: object.clone(),
            scenario,
            n_objects: default_count(object, scenario, &layout),
            seed,
            params: object.params(),
            layout,
            settle: match scenario {
                Scenario::Pile => SettleOptions::pile(),
                Scenario::Surface => SettleOptions::surface(),
            },
            settings: Settings::default(),
        }
    }

    pub fn with_count(mut self, n_objects: u32) -> SceneSpec {
        self.n_objects = n_objects;
        self
    }

    pub fn with_params(mut self, params: ObjectParams) -> SceneSpec {
        self.params = params;
        self
    }

    /// The cache key of this spec.
    pub fn key(&self) -> SceneKey {
        SceneKey::of(self)
    }

    pub fn check(&self) -> Result<(), SceneBuildError> {
        let fail = |m: String| SceneBuildError(format!("scene '{}' {} n={} seed={}: {m}", self.object.name, self.scenario.name(), self.n_objects, self.seed));
        if self.n_objects == 0 {
            return Err(fail("n_objects: must be at least 1".into()));
        }
        self.params.check().map_err(fail)?;
        self.layout.check().map_err(fail)?;
        self.settle.check().map_err(fail)?;
        self.settings.validate().map_err(|e| fail(format!("settings: {e}")))?;
        Ok(())
    }

    /// The starting poses of the objects (drop poses or floor poses).
    pub fn initial_poses(&self) -> Result<Vec<Pose>, SceneBuildError> {
        let mut rng = Rng::derived(self.seed, &[name_key("scenes.placement")]);
        let bin = &self.layout.source;
        match self.scenario {
            Scenario::Pile => Ok(placement::pile_poses(&self.object.shape, self.n_objects, bin, &mut rng)),
            Scenario::Surface => placement::surface_poses(&self.object.shape, self.n_objects, bin, &mut rng).map_err(|fitted| {
                SceneBuildError(format!(
                    "scene '{}' surface n={} seed={}: only {fitted} objects fit in one layer on the {:.2} x {:.2} m floor; ask for fewer",
                    self.object.name, self.n_objects, self.seed, bin.inner.x, bin.inner.y
                ))
            }),
        }
    }

    /// Builds the scene alone and settles it.
    pub fn build(&self) -> Result<SettledScene, SceneBuildError> {
        self.check()?;
        let drop_poses = self.initial_poses()?;
        let mut builder = ModelBuilder::new(self.settings.clone());
        let bodies = add_scene(&mut builder, &self.layout, &self.object, &self.params, &drop_poses);
        let model = Arc::new(builder.build().map_err(|e| SceneBuildError(format!("scene '{}': {e}", self.object.name)))?);
        let mut state = State::new(&model);
        let mut ws = Workspace::new();
        let mut report = settle(&model, &mut state, &mut ws, &self.settle);

        // objects that ended outside the bin go back in, onto what is there
        let mut rng = Rng::derived(self.seed, &[name_key("scenes.redrop")]);
        let bin = &self.layout.source;
        for _ in 0..self.settle.redrops {
            let outside: Vec<BodyId> = bodies.objects.iter().copied().filter(|&b| !bin.over_floor(state.body_position(&model, b))).collect();
            if outside.is_empty() || !state.status.is_running() {
                break;
            }
            let mut boxes: Vec<(Vec3, Vec3)> = bodies
                .objects
                .iter()
                .filter(|b| !outside.contains(b))
                .map(|&b| {
                    let (lo, hi) = bounds(&self.object.shape, state.body_rotation[b as usize]);
                    let p = state.body_position(&model, b);
                    (p + lo, p + hi)
                })
                .collect();
            for &b in &outside {
                let rotation = rng.rotation();
                let (lo, hi) = bounds(&self.object.shape, rotation);
                let position = placement::drop_position(lo, hi, bin, &boxes, &mut rng);
                boxes.push((position + lo, position + hi));
                state.set_body_pose(&model, b, position, rotation);
                state.set_body_velocity(&model, b, Vec3::ZERO, Vec3::ZERO);
            }
            let again = settle(&model, &mut state, &mut ws, &self.settle);
            report = SettleReport {
                time: report.time + again.time,
                steps: report.steps + again.steps,
                redropped: report.redropped + outside.len() as u32,
                wall_seconds: report.wall_seconds + again.wall_seconds,
                ..again
            };
        }
        let poses =
            bodies.objects.iter().map(|&b| Pose { position: state.body_position(&model, b), rotation: state.body_rotation[b as usize] }).collect::<Vec<_>>();
        let outside = poses.iter().enumerate().filter(|(_, p)| !self.layout.source.over_floor(p.position)).map(|(i, _)| i as u32).collect();
        Ok(SettledScene { spec: self.clone(), drop_poses, poses, outside, max_penetration: state.max_penetration(), report, model, state, bodies })
    }
}

/// A scene that cannot be built: which scene and why, on one line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneBuildError(pub String);

impl fmt::Display for SceneBuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SceneBuildError {}

/// The body ids of a scene in a model. The scene's bodies are contiguous, in the order ground,
/// source walls, target walls, objects.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneBodies {
    pub ground: BodyId,
    pub source: BinBodies,
    pub target: BinBodies,
    /// one per object, in the spec's order
    pub objects: Vec<BodyId>,
    pub bin_material: MaterialId,
    pub object_material: MaterialId,
}

impl SceneBodies {
    /// every body of the scene
    pub fn range(&self) -> Range<BodyId> {
        let end = self.objects.last().map_or(self.target.walls[3], |&b| b) + 1;
        self.ground..end
    }

    /// the static bodies: ground and the eight walls
    pub fn statics(&self) -> impl Iterator<Item = BodyId> + '_ {
        std::iter::once(self.ground).chain(self.source.walls).chain(self.target.walls)
    }
}

/// Adds the ground, both bins and the objects at `poses` to a builder, with the materials
/// described at the top of this file.
pub fn add_scene(builder: &mut ModelBuilder, layout: &Layout, object: &ObjectDef, params: &ObjectParams, poses: &[Pose]) -> SceneBodies {
    // materials
    let bin_material = builder.add_material(MaterialDef::new("bin", layout.bin_friction, 0.0));
    let object_material = builder.add_material(MaterialDef::new(format!("object_{}", object.name), params.friction, params.restitution));
    builder.set_material_pair(object_material, bin_material, PairMaterial::new(params.friction, params.restitution));

    // ground and bins
    let ground = builder.add_body(BodyDef::new("ground", BodyKind::Static, ShapeDef::HalfSpace).with_material(bin_material));
    let source = layout.source.add_to(builder, "source", bin_material);
    let target = layout.target.add_to(builder, "target", bin_material);

    // objects
    let objects = poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let def = BodyDef::new(format!("{}_{k}", object.name), BodyKind::Dynamic, object.shape.clone())
                .at(p.position, p.rotation)
                .with_material(object_material)
                .with_mass(MassDef::Density(params.density));
            builder.add_body(def)
        })
        .collect();
    SceneBodies { ground, source, target, objects, bin_material, object_material }
}

/// A settled scene: what it was built from, where the objects started and ended, and the
/// engine model and state of the settling run.
#[derive(Clone)]
pub struct SettledScene {
    pub spec: SceneSpec,
    /// where the objects started (drop or floor poses)
    pub drop_poses: Vec<Pose>,
    /// where they came to rest, one per object
    pub poses: Vec<Pose>,
    /// objects (indices into `poses`) whose frame origin ended outside the source bin's inner
    /// floor
    pub outside: Vec<u32>,
    /// deepest overlap at the end [m]
    pub max_penetration: f32,
    pub report: SettleReport,
    /// the model of the scene alone
    pub model: Arc<Model>,
    /// its settled state
    pub state: State,
    /// the scene's bodies in `model`
    pub bodies: SceneBodies,
}

impl fmt::Debug for SettledScene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SettledScene")
            .field("object", &self.spec.object.name)
            .field("scenario", &self.spec.scenario)
            .field("n_objects", &self.spec.n_objects)
            .field("seed", &self.spec.seed)
            .field("status", &self.report.status)
            .field("settle_time", &self.report.time)
            .field("outside", &self.outside)
            .finish()
    }
}

impl SettledScene {
    /// whether the scene came to rest before the time cap
    pub fn settled(&self) -> bool {
        self.report.status.settled()
    }

    /// simulated time the settling took [s]
    pub fn settle_time(&self) -> f64 {
        self.report.time
    }

    /// Adds this scene, objects at their settled poses, to a builder (which may hold a hand).
    pub fn add_to(&self, builder: &mut ModelBuilder) -> SceneBodies {
        add_scene(builder, &self.spec.layout, &self.spec.object, &self.spec.params, &self.poses)
    }

    /// Writes the settled state of the scene's bodies into `state`, a state of `model`, where
    /// `bodies` came from `add_to`: poses, velocities, sleep timers and flags, and the contact
    /// cache among the scene's bodies (with its impulses, so the first step warm-starts).
    /// The rest of `state` (a hand's bodies, its joints) is left as it is.
    pub fn restore(&self, bodies: &SceneBodies, model: &Model, state: &mut State) {
        let from = self.bodies.range();
        let to = bodies.range();
        assert_eq!(from.len(), to.len(), "restore: the scene bodies do not match (were they added with SettledScene::add_to?)");
        state.copy_bodies_from(model, &self.state, from, to.start);
    }

    /// A model of the scene alone, objects at their settled poses, and its restored state:
    /// what a hand-free consumer (a camera test, a viewer) needs.
    pub fn world(&self) -> (Arc<Model>, State) {
        let mut state = State::new(&self.model);
        self.restore(&self.bodies, &self.model, &mut state);
        (self.model.clone(), state)
    }

    /// Objects whose frame origin is inside the source bin (over its floor, below its rim).
    pub fn in_source(&self) -> usize {
        self.poses.iter().filter(|p| self.spec.layout.source.contains(p.position)).count()
    }
}
