//! `data/objects.toml` as serde reads it. Every table rejects keys it does not know; lengths
//! are millimetres, as published.

use serde::Deserialize;
use toml::Spanned;

/// The whole file.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "an object catalogue")]
pub(super) struct CatalogueToml {
    pub defaults: DefaultsToml,
    #[serde(default)]
    pub object: Vec<Spanned<ObjectToml>>,
}

/// `[defaults]`: what every object gets unless its own table says otherwise.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a [defaults] table")]
pub(super) struct DefaultsToml {
    /// [kg/m^3]
    pub density: f32,
    pub friction: f32,
    pub restitution: f32,
}

/// `[[object]]`
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "an [[object]] table")]
pub(super) struct ObjectToml {
    pub name: String,
    pub set: SetToml,
    pub shape: ShapeToml,
    pub density: Option<f32>,
    pub friction: Option<f32>,
    pub restitution: Option<f32>,
}

#[derive(Deserialize, Debug, Copy, Clone, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(super) enum SetToml {
    Sim,
    Real,
    Irregular,
}

/// `shape = { type = "...", ... }` in millimetres.
#[derive(Deserialize, Debug, Copy, Clone, PartialEq)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields, expecting = "a shape table such as { type = \"cube\", edge = 30 }")]
pub(super) enum ShapeToml {
    Cube { edge: f32 },
    Sphere { diameter: f32 },
    Cylinder { diameter: f32, height: f32 },
    Cuboid { length: f32, width: f32, height: f32 },
    Cone { diameter: f32, height: f32 },
    Ellipsoid { long: f32, short: f32 },
    Capsule { length: f32, diameter: f32 },
}
