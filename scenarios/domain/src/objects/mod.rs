//! The object catalogue of SPEC section 4: the 31 public object names, their published shapes
//! and sizes, and the physical defaults the benchmark chose for them.
//!
//! The catalogue lives in `data/objects.toml`, compiled into the binary (`Catalogue::builtin`);
//! a user's own file in the same format loads with `Catalogue::from_toml_str`. Sizes are in
//! millimetres in the file and become metres in the engine `ShapeDef`:
//!
//! | published | engine shape (local z is the axis of every axisymmetric shape) |
//! |---|---|
//! | cube, edge a | `Box { half_extents: [a/2, a/2, a/2] }` |
//! | sphere, D | `Sphere { radius: D/2 }` |
//! | cylinder, D H | `Cylinder { radius: D/2, half_height: H/2 }` |
//! | cuboid, L x W x H | `Box { half_extents: [L/2, W/2, H/2] }` (L along x, W along y, H along z) |
//! | cone, D H | `Cone { radius: D/2, half_height: H/2 }`, base at -z, apex at +z |
//! | ellipsoid, L S (a spheroid) | `Ellipsoid { radii: [S/2, S/2, L/2] }`: the long axis is z, like the other axisymmetric shapes |
//! | irregular, L40 D16 | `Capsule { radius: D/2, half_height: (L - D)/2 }` = radius 8 mm, half height 12 mm |
//!
//! Density, friction and restitution are not published. The file's `[defaults]` give density
//! 1000 kg/m^3, friction 0.5 (objects against the bins and one another) and restitution 0,
//! and a trial varies them through `ObjectParams`, a small value beside the shared
//! catalogue, never by editing the catalogue: a sweep's `density`, `friction` and
//! `restitution` settings reach it through `ObjectParams::with_overrides`.

mod format;
pub mod geometry;
mod names;

pub use names::{edit_distance, nearest, UnknownName};

use std::fmt;
use std::sync::OnceLock;

use engine::model::Shape;
use engine::{ShapeDef, Vec3};

use format::{CatalogueToml, SetToml, ShapeToml};

use crate::params::ObjectOverrides;

/// the built-in catalogue's text
pub const BUILTIN_TOML: &str = include_str!("../../../../data/objects.toml");

/// Which published set an object belongs to.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ObjectSet {
    /// the simulated set, names ending `_s`
    Sim,
    /// the real-world set (simulated here at its sizes), names ending `_r`
    Real,
    /// the irregular object, `irreg`
    Irregular,
}

impl ObjectSet {
    pub const ALL: [ObjectSet; 3] = [ObjectSet::Sim, ObjectSet::Real, ObjectSet::Irregular];
    pub fn name(self) -> &'static str {
        match self {
            ObjectSet::Sim => "sim",
            ObjectSet::Real => "real",
            ObjectSet::Irregular => "irregular",
        }
    }
}

/// An object's shape as published, lengths in millimetres.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum ObjectShape {
    Cube {
        edge: f32,
    },
    Sphere {
        diameter: f32,
    },
    Cylinder {
        diameter: f32,
        height: f32,
    },
    Cuboid {
        length: f32,
        width: f32,
        height: f32,
    },
    Cone {
        diameter: f32,
        height: f32,
    },
    /// a spheroid: the long axis and the two equal short axes, full lengths
    Ellipsoid {
        long: f32,
        short: f32,
    },
    /// the irregular pill: tip-to-tip length and diameter
    Capsule {
        length: f32,
        diameter: f32,
    },
}

impl ObjectShape {
    /// The shape family of SPEC section 4's table: cube, sphere, cylinder, cuboid, cone,
    /// ellipsoid, irregular.
    pub fn family(&self) -> &'static str {
        match self {
            ObjectShape::Cube { .. } => "cube",
            ObjectShape::Sphere { .. } => "sphere",
            ObjectShape::Cylinder { .. } => "cylinder",
            ObjectShape::Cuboid { .. } => "cuboid",
            ObjectShape::Cone { .. } => "cone",
            ObjectShape::Ellipsoid { .. } => "ellipsoid",
            ObjectShape::Capsule { .. } => "irregular",
        }
    }

    /// The size as SPEC section 4's table writes it: `30`, `D30`, `D30 H30`, `30x10x30`,
    /// `L30 S20`, `L40 D16` (millimetres).
    pub fn size_mm(&self) -> String {
        match *self {
            ObjectShape::Cube { edge } => mm(edge),
            ObjectShape::Sphere { diameter } => format!("D{}", mm(diameter)),
            ObjectShape::Cylinder { diameter, height } | ObjectShape::Cone { diameter, height } => format!("D{} H{}", mm(diameter), mm(height)),
            ObjectShape::Cuboid { length, width, height } => format!("{}x{}x{}", mm(length), mm(width), mm(height)),
            ObjectShape::Ellipsoid { long, short } => format!("L{} S{}", mm(long), mm(short)),
            ObjectShape::Capsule { length, diameter } => format!("L{} D{}", mm(length), mm(diameter)),
        }
    }

    /// The engine shape, in metres, by the table at the top of this file.
    pub fn shape_def(&self) -> ShapeDef {
        // divide (correctly rounded) rather than multiply by an inexact 0.001, so 107 mm is
        // exactly the f32 nearest 0.107 m
        let m = |v: f32| v / 1000.0;
        match *self {
            ObjectShape::Cube { edge } => ShapeDef::Box { half_extents: Vec3::splat(0.5 * m(edge)) },
            ObjectShape::Sphere { diameter } => ShapeDef::Sphere { radius: 0.5 * m(diameter) },
            ObjectShape::Cylinder { diameter, height } => ShapeDef::Cylinder { radius: 0.5 * m(diameter), half_height: 0.5 * m(height) },
            ObjectShape::Cuboid { length, width, height } => ShapeDef::Box { half_extents: 0.5 * Vec3::new(m(length), m(width), m(height)) },
            ObjectShape::Cone { diameter, height } => ShapeDef::Cone { radius: 0.5 * m(diameter), half_height: 0.5 * m(height) },
            ObjectShape::Ellipsoid { long, short } => ShapeDef::Ellipsoid { radii: 0.5 * Vec3::new(m(short), m(short), m(long)) },
            ObjectShape::Capsule { length, diameter } => ShapeDef::Capsule { radius: 0.5 * m(diameter), half_height: 0.5 * m(length - diameter) },
        }
    }

    /// Every length positive and finite; a capsule longer than it is wide; an ellipsoid's
    /// long axis at least its short one.
    fn check(&self) -> Result<(), String> {
        let lengths: Vec<(&str, f32)> = match *self {
            ObjectShape::Cube { edge } => vec![("edge", edge)],
            ObjectShape::Sphere { diameter } => vec![("diameter", diameter)],
            ObjectShape::Cylinder { diameter, height } | ObjectShape::Cone { diameter, height } => vec![("diameter", diameter), ("height", height)],
            ObjectShape::Cuboid { length, width, height } => vec![("length", length), ("width", width), ("height", height)],
            ObjectShape::Ellipsoid { long, short } => vec![("long", long), ("short", short)],
            ObjectShape::Capsule { length, diameter } => vec![("length", length), ("diameter", diameter)],
        };
        for (key, v) in lengths {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("shape: {key}: must be a positive length in millimetres, got {v}"));
            }
        }
        match *self {
            ObjectShape::Capsule { length, diameter } if length <= diameter => {
                Err(format!("shape: length: a capsule must be longer than its diameter, got length {length} and diameter {diameter}"))
            }
            ObjectShape::Ellipsoid { long, short } if long < short => Err(format!("shape: long: must be at least short, got long {long} and short {short}")),
            _ => Ok(()),
        }
    }
}

/// A length in millimetres as the published table writes it: `30`, `52`, `12.5`.
fn mm(v: f32) -> String {
    format!("{v}")
}

impl From<ShapeToml> for ObjectShape {
    fn from(s: ShapeToml) -> ObjectShape {
        match s {
            ShapeToml::Cube { edge } => ObjectShape::Cube { edge },
            ShapeToml::Sphere { diameter } => ObjectShape::Sphere { diameter },
            ShapeToml::Cylinder { diameter, height } => ObjectShape::Cylinder { diameter, height },
            ShapeToml::Cuboid { length, width, height } => ObjectShape::Cuboid { length, width, height },
            ShapeToml::Cone { diameter, height } => ObjectShape::Cone { diameter, height },
            ShapeToml::Ellipsoid { long, short } => ObjectShape::Ellipsoid { long, short },
            ShapeToml::Capsule { length, diameter } => ObjectShape::Capsule { length, diameter },
        }
    }
}

/// One object of the catalogue.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectDef {
    /// the public identifier users type: `cube_m_s`
    pub name: String,
    pub set: ObjectSet,
    /// the shape as published, in millimetres
    pub published: ObjectShape,
    /// the size as SPEC section 4 writes it, in millimetres: `D30 H30`
    pub size_mm: String,
    /// the engine shape, in metres
    pub shape: ShapeDef,
    /// default density [kg/m^3]
    pub density: f32,
    /// default Coulomb friction against the bins and against another object
    pub friction: f32,
    /// default coefficient of restitution
    pub restitution: f32,
}

impl ObjectDef {
    /// The object's default physical parameters, which a trial may override.
    pub fn params(&self) -> ObjectParams {
        ObjectParams { density: self.density, friction: self.friction, restitution: self.restitution }
    }

    /// The compiled engine shape (volume, bounds, inertia).
    pub fn compiled(&self) -> Shape {
        Shape::new(&self.shape).unwrap_or_else(|e| panic!("object '{}': shape does not build: {e}", self.name))
    }

    /// volume [m^3]
    pub fn volume(&self) -> f32 {
        self.compiled().volume
    }

    /// mass at a density [kg]
    pub fn mass(&self, params: &ObjectParams) -> f32 {
        self.volume() * params.density
    }
}

/// The physical parameters of the objects in one trial: the catalogue defaults, or a sweep's
/// override. Kept beside the shared catalogue, never written into it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ObjectParams {
    /// [kg/m^3]
    pub density: f32,
    /// Coulomb friction of an object against the bins and against another object
    pub friction: f32,
    /// coefficient of restitution in [0, 1]
    pub restitution: f32,
}

impl ObjectParams {
    /// These parameters with a sweep's `overrides` in place of theirs, checked.
    pub fn with_overrides(mut self, overrides: &ObjectOverrides) -> Result<ObjectParams, String> {
        if let Some(density) = overrides.density {
            self.density = density as f32;
        }
        if let Some(friction) = overrides.friction {
            self.friction = friction as f32;
        }
        if let Some(restitution) = overrides.restitution {
            self.restitution = restitution as f32;
        }
        self.check()?;
        Ok(self)
    }

    /// Density positive, friction zero or positive, restitution in [0, 1].
    pub fn check(&self) -> Result<(), String> {
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(format!("object.density: must be positive [kg/m^3], got {}", self.density));
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(format!("object.friction: must be zero or positive, got {}", self.friction));
        }
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(format!("object.restitution: must be in [0, 1], got {}", self.restitution));
        }
        Ok(())
    }
}

/// A catalogue file that cannot be read: where and what, on one line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CatalogueError(pub String);

impl fmt::Display for CatalogueError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CatalogueError {}

/// The objects, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Catalogue {
    objects: Vec<ObjectDef>,
}

impl Catalogue {
    /// The built-in catalogue (`data/objects.toml`), parsed once.
    pub fn builtin() -> &'static Catalogue {
        static BUILTIN: OnceLock<Catalogue> = OnceLock::new();
        BUILTIN.get_or_init(|| Catalogue::from_toml_str(BUILTIN_TOML, "data/objects.toml").unwrap_or_else(|e| panic!("the built-in catalogue: {e}")))
    }

    /// Reads a catalogue in the format of `data/objects.toml`; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Catalogue, CatalogueError> {
        let file: CatalogueToml = toml::from_str(text).map_err(|e| {
            let message = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(", ");
            match e.span() {
                Some(span) => {
                    let (line, col) = line_col(text, span.start);
                    CatalogueError(format!("{source}:{line}:{col}: {message}"))
                }
                None => CatalogueError(format!("{source}: {message}")),
            }
        })?;
        let d = &file.defaults;
        let mut objects: Vec<ObjectDef> = Vec::with_capacity(file.object.len());
        for (i, spanned) in file.object.iter().enumerate() {
            let (line, col) = line_col(text, spanned.span().start);
            let o = spanned.get_ref();
            let at = |what: String| CatalogueError(format!("{source}:{line}:{col}: object '{}' (#{i}): {what}", o.name));
            if o.name.is_empty() || !o.name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_') {
                return Err(at("name: must be lowercase letters, digits and '_'".into()));
            }
            if let Some(j) = objects.iter().position(|p| p.name == o.name) {
                return Err(at(format!("name: object #{j} already has this name")));
            }
            let published = ObjectShape::from(o.shape);
            published.check().map_err(at)?;
            let set = match o.set {
                SetToml::Sim => ObjectSet::Sim,
                SetToml::Real => ObjectSet::Real,
                SetToml::Irregular => ObjectSet::Irregular,
            };
            let def = ObjectDef {
                name: o.name.clone(),
                set,
                published,
                size_mm: published.size_mm(),
                shape: published.shape_def(),
                density: o.density.unwrap_or(d.density),
                friction: o.friction.unwrap_or(d.friction),
                restitution: o.restitution.unwrap_or(d.restitution),
            };
            def.params().check().map_err(|e| at(e.replace("object.", "")))?;
            objects.push(def);
        }
        Ok(Catalogue { objects })
    }

    /// The object of a name, or an error that suggests the nearest one.
    pub fn get(&self, name: &str) -> Result<&ObjectDef, UnknownName> {
        self.objects.iter().find(|o| o.name == name).ok_or_else(|| UnknownName::new("object", name, self.names()))
    }

    /// Every name, in file order.
    pub fn names(&self) -> Vec<&str> {
        self.objects.iter().map(|o| o.name.as_str()).collect()
    }

    pub fn objects(&self) -> &[ObjectDef] {
        &self.objects
    }

    /// The objects of one set, in file order.
    pub fn in_set(&self, set: ObjectSet) -> impl Iterator<Item = &ObjectDef> {
        self.objects.iter().filter(move |o| o.set == set)
    }

    pub fn len(&self) -> usize {
        self.objects.len()
    }

    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }
}

/// 1-based line and column of byte `offset` in `text` (columns in characters).
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |nl| nl + 1);
    (before.matches('\n').count() + 1, before[line_start..].chars().count() + 1)
}
