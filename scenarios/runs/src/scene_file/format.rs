//! The scene file as TOML tables: what serde reads, before any name is resolved or value
//! checked. Every table rejects keys it does not know, so a misspelt key is an error, not a
//! silently ignored line. The key names here are promises to users; see `data/scenes/README.md`.

use engine::{BodyKind, Settings, ShapeDef, Vec3};
use serde::Deserialize;
use toml::Spanned;

/// The whole file.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a scene file")]
pub(super) struct SceneToml {
    #[serde(default)]
    pub world: WorldToml,
    #[serde(default)]
    pub material: Vec<MaterialToml>,
    #[serde(default)]
    pub material_pair: Vec<Spanned<MaterialPairToml>>,
    #[serde(default)]
    pub body: Vec<Spanned<BodyToml>>,
    #[serde(default)]
    pub hand: Vec<Spanned<HandToml>>,
}

/// `[world]`: every key optional, defaults from `engine::Settings::default()`; each key sets
/// the `Settings` field of the same name.
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields, expecting = "a [world] table")]
pub(super) struct WorldToml {
    pub gravity: Option<[f32; 3]>,
    pub dt: Option<f32>,
    pub sleeping: Option<bool>,
    pub substeps: Option<u32>,
    pub free_substeps: Option<u32>,
    pub contact_hertz: Option<f32>,
    pub static_contact_hertz: Option<f32>,
    pub contact_damping_ratio: Option<f32>,
    pub contact_push_max_velocity: Option<f32>,
    pub allowed_penetration: Option<f32>,
    pub speculative_distance: Option<f32>,
    pub restitution_threshold: Option<f32>,
    pub sleep_linear_velocity: Option<f32>,
    pub sleep_angular_velocity: Option<f32>,
    pub time_to_sleep: Option<f32>,
    pub divergence_speed: Option<f32>,
}

impl WorldToml {
    /// The engine defaults with every key the file gives replaced.
    pub fn settings(&self) -> Settings {
        let mut s = Settings::default();
        macro_rules! set {
            ($($field:ident),*) => { $( if let Some(v) = self.$field { s.$field = v; } )* };
        }
        set!(
            dt,
            sleeping,
            substeps,
            contact_hertz,
            static_contact_hertz,
            contact_damping_ratio,
            contact_push_max_velocity,
            allowed_penetration,
            speculative_distance,
            restitution_threshold,
            sleep_linear_velocity,
            sleep_angular_velocity,
            time_to_sleep,
            divergence_speed
        );
        if let Some(g) = self.gravity {
            s.gravity = Vec3::from_array(g);
        }
        s.free_substeps = self.free_substeps.or(s.free_substeps);
        s
    }
}

/// `[[material]]`
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a [[material]] table")]
pub(super) struct MaterialToml {
    pub name: Spanned<String>,
    pub friction: f32,
    #[serde(default)]
    pub restitution: f32,
    #[serde(default)]
    pub rolling: f32,
    #[serde(default)]
    pub stiffness: f32,
}

/// `[[material_pair]]`: friction and restitution for one pair, replacing the combining rule.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a [[material_pair]] table")]
pub(super) struct MaterialPairToml {
    pub a: Spanned<String>,
    pub b: Spanned<String>,
    pub friction: f32,
    #[serde(default)]
    pub restitution: f32,
    #[serde(default)]
    pub rolling: f32,
    #[serde(default)]
    pub stiffness: f32,
}

/// `[[body]]`
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a [[body]] table")]
pub(super) struct BodyToml {
    pub name: Spanned<String>,
    #[serde(rename = "type")]
    pub kind: KindToml,
    pub shape: ShapeToml,
    pub density: Option<Spanned<f32>>,
    pub mass: Option<Spanned<f32>>,
    pub position: Option<[f32; 3]>,
    pub rotation: Option<[f32; 4]>,
    pub velocity: Option<Spanned<[f32; 3]>>,
    pub angular_velocity: Option<Spanned<[f32; 3]>>,
    pub material: Option<Spanned<String>>,
    pub group: Option<u32>,
}

#[derive(Deserialize, Debug, Copy, Clone, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(super) enum KindToml {
    Static,
    Dynamic,
    Kinematic,
}

impl From<KindToml> for BodyKind {
    fn from(k: KindToml) -> BodyKind {
        match k {
            KindToml::Static => BodyKind::Static,
            KindToml::Dynamic => BodyKind::Dynamic,
            KindToml::Kinematic => BodyKind::Kinematic,
        }
    }
}

/// `shape = { type = "...", ... }`; lengths in metres, checked by the engine.
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields, expecting = "a shape table such as { type = \"sphere\", radius = 0.02 }")]
pub(super) enum ShapeToml {
    Sphere {
        radius: f32,
    },
    Box {
        half_extents: [f32; 3],
    },
    Cylinder {
        radius: f32,
        half_height: f32,
    },
    Cone {
        radius: f32,
        half_height: f32,
    },
    Capsule {
        radius: f32,
        half_height: f32,
    },
    Ellipsoid {
        radii: [f32; 3],
    },
    Convex {
        points: Vec<[f32; 3]>,
    },
    /// a struct variant, so that stray keys are rejected
    Halfspace {},
}

impl From<&ShapeToml> for ShapeDef {
    fn from(s: &ShapeToml) -> ShapeDef {
        match *s {
            ShapeToml::Sphere { radius } => ShapeDef::Sphere { radius },
            ShapeToml::Box { half_extents } => ShapeDef::Box { half_extents: Vec3::from_array(half_extents) },
            ShapeToml::Cylinder { radius, half_height } => ShapeDef::Cylinder { radius, half_height },
            ShapeToml::Cone { radius, half_height } => ShapeDef::Cone { radius, half_height },
            ShapeToml::Capsule { radius, half_height } => ShapeDef::Capsule { radius, half_height },
            ShapeToml::Ellipsoid { radii } => ShapeDef::Ellipsoid { radii: Vec3::from_array(radii) },
            ShapeToml::Convex { ref points } => ShapeDef::Convex { points: points.iter().map(|p| Vec3::from_array(*p)).collect() },
            ShapeToml::Halfspace {} => ShapeDef::HalfSpace,
        }
    }
}

/// `[[hand]]`: a hand model (`scenarios::hands`) placed by its TCP, and timed commands.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a [[hand]] table")]
pub(super) struct HandToml {
    pub model: Spanned<String>,
    /// a parameter file like `data/hands/<model>.toml`, relative to the scene file
    pub params: Option<Spanned<String>>,
    pub position: Option<[f32; 3]>,
    pub rotation: Option<Spanned<[f32; 4]>>,
    #[serde(default)]
    pub commands: Vec<Spanned<CommandToml>>,
}

/// One entry of `commands = [...]`: `at` and one action (`open`, `close`, `move_to`,
/// `spread` or `release`) with its options.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a hand command such as { at = 1.0, close = true }")]
pub(super) struct CommandToml {
    pub at: f64,
    pub open: Option<OpenToml>,
    pub close: Option<bool>,
    pub move_to: Option<[f32; 3]>,
    pub spread: Option<f32>,
    pub release: Option<bool>,
    pub force: Option<f32>,
    pub speed: Option<f32>,
    pub acceleration: Option<f32>,
    pub rotation: Option<[f32; 4]>,
}

/// `open = 0.085` (an aperture in metres) or `open = [close, preshape]` (synergy values).
#[derive(Deserialize, Debug, Copy, Clone, PartialEq)]
#[serde(untagged, expecting = "an aperture in metres or a pre-shape [close, preshape]")]
pub(super) enum OpenToml {
    Aperture(f32),
    Synergies([f32; 2]),
}
