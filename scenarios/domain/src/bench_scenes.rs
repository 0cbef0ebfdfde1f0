//! The standard benchmark pile scenes (issue 2): P30, P30-spheres, P30-cylinders and P100.
//!
//! Each scene is first a neutral description, `SceneDesc`: a list of bodies (name, kind,
//! shape, pose) plus the world's constants. Everything else is built from that one list, so
//! the things compared in a benchmark cannot drift apart:
//!
//! - `build_model` turns it into our `engine::Model`;
//! - `benches/piles.rs` turns it into a rapier3d world;
//! - `SceneDesc::to_toml` writes it in the project's scene-file format (the committed
//!   `data/scenes/<name>.toml`, checked against this code by a test).
//!
//! Geometry, common to all four: z up, gravity -9.81 m/s^2, the ground plane z = 0 is also
//! the bin floor. An open static bin of four 0.01 m thick wall boxes stands on the ground
//! just outside an inner floor W x D centred at the origin; the two walls across x run the
//! full outer depth (D + 2 t) so the corners are closed, the two across y fit between them.
//! Objects start on a grid of nx x ny per layer, 0.056 m apart in x and y and centred on the
//! origin; layer L has its centres at z = 0.03 + 0.05 L. Object k (numbered layer-major, then
//! y, then x) is turned by Rz(37 k deg) * Rx(8 deg ((k mod 3) - 1)): a tilt of -8, 0 or +8
//! degrees about its own x, then a turn about world z. With 35 mm objects nothing overlaps
//! at the start (a tilted, turned cube reaches at most 26.4 mm from its centre in x-y and
//! 19.8 mm in z, against half-spacings of 28 mm and 25 mm).
//!
//! Materials: density 1000 kg/m^3, friction 0.5 for every pair, no restitution. dt 2 ms,
//! 1000 steps, sleeping off.

use std::fmt::Write as _;

use engine::{BodyDef, BodyKind, MassDef, MaterialDef, Model, ModelBuilder, Quat, Settings, ShapeDef, Vec3};

/// grid spacing in x and in y [m]
pub const GRID_SPACING: f32 = 0.056;
/// height of the first layer's centres [m]
pub const FIRST_LAYER_Z: f32 = 0.03;
/// distance between layers [m]
pub const LAYER_SPACING: f32 = 0.05;
/// bin wall thickness [m]
pub const WALL_THICKNESS: f32 = 0.01;
/// the objects' size: edge of the cubes, diameter and height of spheres and cylinders [m]
pub const OBJECT_SIZE: f32 = 0.035;

/// One of the standard scenes.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum BenchScene {
    /// 30 cubes of 35 mm in a 0.30 x 0.20 bin, walls 0.10 tall
    P30,
    /// P30 with 35 mm spheres
    P30Spheres,
    /// P30 with cylinders D 35 mm H 35 mm
    P30Cylinders,
    /// 100 cubes of 35 mm in a 0.30 x 0.25 bin, walls 0.15 tall
    P100,
}

/// The kind of object a pile is made of.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PileObject {
    Cube,
    Sphere,
    Cylinder,
}

impl PileObject {
    /// body names are `<prefix>_<k>`
    pub fn prefix(self) -> &'static str {
        match self {
            PileObject::Cube => "cube",
            PileObject::Sphere => "sphere",
            PileObject::Cylinder => "cylinder",
        }
    }

    /// The shape, in our convention (a cylinder's axis is local z).
    pub fn shape(self) -> ShapeDef {
        let h = 0.5 * OBJECT_SIZE;
        match self {
            PileObject::Cube => ShapeDef::Box { half_extents: Vec3::splat(h) },
            PileObject::Sphere => ShapeDef::Sphere { radius: h },
            PileObject::Cylinder => ShapeDef::Cylinder { radius: h, half_height: h },
        }
    }
}

/// The parameters a pile scene is made from.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PileSpec {
    /// inner floor width (x) and depth (y) [m]
    pub floor: [f32; 2],
    /// wall height above the ground [m]
    pub wall_height: f32,
    /// objects per row (x), rows per layer (y), layers
    pub grid: [u32; 3],
    pub object: PileObject,
}

impl BenchScene {
    pub const ALL: [BenchScene; 4] = [BenchScene::P30, BenchScene::P30Spheres, BenchScene::P30Cylinders, BenchScene::P100];

    /// The scene's name on the command line, in file names and in result tables.
    pub fn name(self) -> &'static str {
        match self {
            BenchScene::P30 => "p30",
            BenchScene::P30Spheres => "p30_spheres",
            BenchScene::P30Cylinders => "p30_cylinders",
            BenchScene::P100 => "p100",
        }
    }

    /// The scene of a name (`p30`, `p30_spheres`, `p30_cylinders`, `p100`; `-` for `_` is
    /// accepted too).
    pub fn from_name(name: &str) -> Option<BenchScene> {
        let name = name.trim().to_ascii_lowercase().replace('-', "_");
        BenchScene::ALL.into_iter().find(|s| s.name() == name)
    }

    pub fn spec(self) -> PileSpec {
        let p30 = |object| PileSpec { floor: [0.30, 0.20], wall_height: 0.10, grid: [5, 3, 2], object };
        match self {
            BenchScene::P30 => p30(PileObject::Cube),
            BenchScene::P30Spheres => p30(PileObject::Sphere),
            BenchScene::P30Cylinders => p30(PileObject::Cylinder),
            BenchScene::P100 => PileSpec { floor: [0.30, 0.25], wall_height: 0.15, grid: [5, 4, 5], object: PileObject::Cube },
        }
    }

    pub fn describe(self) -> SceneDesc {
        SceneDesc::pile(self.name(), &self.spec())
    }
}

impl std::fmt::Display for BenchScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One body, as every consumer of the description needs it. The pose is the shape frame's,
/// in our conventions (a cylinder's axis is local z).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyDesc {
    pub name: String,
    pub kind: BodyKind,
    pub shape: ShapeDef,
    /// [m]
    pub position: Vec3,
    pub rotation: Quat,
}

/// A whole scene, engine-neutral.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    pub name: String,
    /// [m/s^2]
    pub gravity: Vec3,
    /// time step [s]
    pub dt: f32,
    /// steps a benchmark run takes
    pub steps: u64,
    /// density of every dynamic body [kg/m^3]
    pub density: f32,
    /// friction coefficient of every pair
    pub friction: f32,
    /// restitution of every pair
    pub restitution: f32,
    /// half the inner floor, x and y [m]
    pub floor_half_extents: [f32; 2],
    /// wall height above the ground [m]
    pub wall_height: f32,
    /// the ground first, then the four walls, then the objects
    pub bodies: Vec<BodyDesc>,
}

/// Orientation of grid object `k`: Rz(37 k deg) * Rx(8 deg ((k mod 3) - 1)).
pub fn grid_rotation(k: u32) -> Quat {
    // reduce the turn to [0, 360) in integers so large k lose no precision
    let turn = ((37 * k) % 360) as f32;
    let tilt = 8.0 * ((k % 3) as f32 - 1.0);
    Quat::from_rotation_z(turn.to_radians()) * Quat::from_rotation_x(tilt.to_radians())
}

impl SceneDesc {
    /// The pile scene of `spec`: ground, bin, grid of objects.
    pub fn pile(name: &str, spec: &PileSpec) -> SceneDesc {
        let [w, d] = spec.floor;
        let (t, hz) = (WALL_THICKNESS, 0.5 * spec.wall_height);
        let mut bodies = Vec::new();
        let mut add = |name: String, kind, shape, position, rotation| bodies.push(BodyDesc { name, kind, shape, position, rotation });

        // ground: the plane z = 0, solid below
        add("floor".into(), BodyKind::Static, ShapeDef::HalfSpace, Vec3::ZERO, Quat::IDENTITY);

        // walls from z = 0 to the wall height, just outside the inner floor; the x walls
        // run the outer depth and close the corners
        let x_wall = ShapeDef::Box { half_extents: Vec3::new(0.5 * t, 0.5 * d + t, hz) };
        let y_wall = ShapeDef::Box { half_extents: Vec3::new(0.5 * w, 0.5 * t, hz) };
        let (xo, yo) = (0.5 * w + 0.5 * t, 0.5 * d + 0.5 * t);
        add("wall_px".into(), BodyKind::Static, x_wall.clone(), Vec3::new(xo, 0.0, hz), Quat::IDENTITY);
        add("wall_nx".into(), BodyKind::Static, x_wall, Vec3::new(-xo, 0.0, hz), Quat::IDENTITY);
        add("wall_py".into(), BodyKind::Static, y_wall.clone(), Vec3::new(0.0, yo, hz), Quat::IDENTITY);
        add("wall_ny".into(), BodyKind::Static, y_wall, Vec3::new(0.0, -yo, hz), Quat::IDENTITY);

        // the grid, layer-major, then y, then x
        let [nx, ny, layers] = spec.grid;
        let centre = |i: u32, n: u32| (i as f32 - 0.5 * (n as f32 - 1.0)) * GRID_SPACING;
        let mut k = 0;
        for layer in 0..layers {
            for iy in 0..ny {
                for ix in 0..nx {
                    let p = Vec3::new(centre(ix, nx), centre(iy, ny), FIRST_LAYER_Z + LAYER_SPACING * layer as f32);
                    add(format!("{}_{k}", spec.object.prefix()), BodyKind::Dynamic, spec.object.shape(), p, grid_rotation(k));
                    k += 1;
                }
            }
        }

        SceneDesc {
            name: name.into(),
            gravity: Vec3::new(0.0, 0.0, -9.81),
            dt: 0.002,
            steps: 1000,
            density: 1000.0,
            friction: 0.5,
            restitution: 0.0,
            floor_half_extents: [0.5 * w, 0.5 * d],
            wall_height: spec.wall_height,
            bodies,
        }
    }

    /// Number of dynamic bodies.
    pub fn dynamic_count(&self) -> usize {
        self.bodies.iter().filter(|b| b.kind == BodyKind::Dynamic).count()
    }

    /// Our solver settings for this scene: the engine defaults with the scene's gravity and
    /// time step, sleeping off.
    pub fn settings(&self) -> Settings {
        Settings { gravity: self.gravity, dt: self.dt, sleeping: false, ..Settings::default() }
    }

    /// Whether a point counts as in the bin: over the inner floor and below the wall tops.
    pub fn is_inside(&self, p: Vec3) -> bool {
        let [hx, hy] = self.floor_half_extents;
        p.x.abs() < hx && p.y.abs() < hy && p.z < self.wall_height
    }

    /// The scene in the project's scene-file format (`data/scenes/<name>.toml`).
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Standard benchmark scene '{}': {} dynamic bodies, {} steps of {} s.", self.name, self.dynamic_count(), self.steps, self.dt);
        let _ = writeln!(s, "# Generated from scenarios/domain/src/bench_scenes.rs by `cargo bench --bench piles -- --write-scenes`; do not edit.");
        let _ = writeln!(s);
        let _ = writeln!(s, "[world]");
        let _ = writeln!(s, "gravity = {}", vec3(self.gravity));
        let _ = writeln!(s, "dt = {}", num(self.dt));
        let _ = writeln!(s, "sleeping = false");
        let _ = writeln!(s);
        let _ = writeln!(s, "[[material]]");
        let _ = writeln!(s, "name = \"default\"");
        let _ = writeln!(s, "friction = {}", num(self.friction));
        let _ = writeln!(s, "restitution = {}", num(self.restitution));
        for b in &self.bodies {
            let _ = writeln!(s);
            let _ = writeln!(s, "[[body]]");
            let _ = writeln!(s, "name = \"{}\"", b.name);
            let _ = writeln!(s, "type = \"{}\"", b.kind.name());
            let _ = writeln!(s, "shape = {}", shape_toml(&b.shape));
            if b.kind == BodyKind::Dynamic {
                let _ = writeln!(s, "density = {}", num(self.density));
            }
            let _ = writeln!(s, "position = {}", vec3(b.position));
            let r = b.rotation;
            let _ = writeln!(s, "rotation = [{}, {}, {}, {}]", num(r.x), num(r.y), num(r.z), num(r.w));
            let _ = writeln!(s, "material = \"default\"");
        }
        s
    }
}

/// Our model of a scene, with `settings` as given (`SceneDesc::settings` for the standard).
pub fn build_model(scene: &SceneDesc, settings: Settings) -> Model {
    let mut b = ModelBuilder::new(settings);
    let m = b.add_material(MaterialDef::new("default", scene.friction, scene.restitution));
    for body in &scene.bodies {
        let def = BodyDef::new(body.name.clone(), body.kind, body.shape.clone())
            .at(body.position, body.rotation)
            .with_material(m)
            .with_mass(MassDef::Density(scene.density));
        b.add_body(def);
    }
    b.build().unwrap_or_else(|e| panic!("standard scene '{}' does not build: {e}", scene.name))
}

/// A TOML float: shortest round-trip digits, always with a decimal point.
fn num(v: f32) -> String {
    // -0.0 and 0.0 read the same; write one
    let v = if v == 0.0 { 0.0 } else { v };
    let s = format!("{v}");
    if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

fn vec3(v: Vec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

fn shape_toml(shape: &ShapeDef) -> String {
    match shape {
        ShapeDef::HalfSpace => "{ type = \"halfspace\" }".into(),
        ShapeDef::Box { half_extents } => format!("{{ type = \"box\", half_extents = {} }}", vec3(*half_extents)),
        ShapeDef::Sphere { radius } => {
            format!("{{ type = \"sphere\", radius = {} }}", num(*radius))
        }
        ShapeDef::Cylinder { radius, half_height } => format!("{{ type = \"cylinder\", radius = {}, half_height = {} }}", num(*radius), num(*half_height)),
        other => unreachable!("the standard scenes use no {other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::{State, Workspace};

    #[test]
    fn scenes_have_the_issue_counts() {
        let counts: Vec<usize> = BenchScene::ALL.iter().map(|s| s.describe().dynamic_count()).collect();
        assert_eq!(counts, [30, 30, 30, 100]);
        for s in BenchScene::ALL {
            let d = s.describe();
            assert_eq!(d.bodies.len(), d.dynamic_count() + 5, "{s}: ground and four walls");
            assert_eq!(BenchScene::from_name(s.name()), Some(s));
        }
    }

    #[test]
    fn grid_rotation_turns_then_tilts() {
        // k = 4: turn 148 deg, no tilt; k = 5: turn 185 deg, tilt +8 deg about body x
        let q = grid_rotation(4);
        assert!(q.abs_diff_eq(Quat::from_rotation_z(148f32.to_radians()), 1e-6));
        let q = grid_rotation(5);
        let body_y = q * Vec3::Y;
        assert!((body_y.z - 8f32.to_radians().sin()).abs() < 1e-6, "tilt lifts body y: {body_y}");
        assert!((grid_rotation(0) * Vec3::Y).z < 0.0, "k = 0 tilts by -8 deg");
    }

    #[test]
    fn nothing_overlaps_at_the_start() {
        for s in BenchScene::ALL {
            let d = s.describe();
            let model = build_model(&d, d.settings());
            let mut state = State::new(&model);
            let mut ws = Workspace::new();
            engine::update_contacts(&model, &mut state, &mut ws);
            assert_eq!(state.max_penetration(), 0.0, "{s}: bodies overlap at the start");
            assert_eq!(state.contact_count(), 0, "{s}: bodies touch at the start");
            for b in d.bodies.iter().filter(|b| b.kind == BodyKind::Dynamic) {
                let [hx, hy] = d.floor_half_extents;
                assert!(b.position.x.abs() + 0.0265 < hx && b.position.y.abs() + 0.0265 < hy, "{s}: {} starts outside the floor", b.name);
            }
        }
    }

    /// If this fails, regenerate the files with `cargo bench --bench piles -- --write-scenes`
    /// and commit them.
    #[test]
    fn committed_scene_files_are_current() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes");
        for s in BenchScene::ALL {
            let path = dir.join(format!("{}.toml", s.name()));
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(text == s.describe().to_toml(), "{} is stale: run `cargo bench --bench piles -- --write-scenes`", path.display());
        }
    }

    #[test]
    fn scene_file_is_valid_toml() {
        let text = BenchScene::P30Cylinders.describe().to_toml();
        let value: toml::Value = toml::from_str(&text).expect("valid TOML");
        let bodies = value["body"].as_array().unwrap();
        assert_eq!(bodies.len(), 35);
        assert_eq!(bodies[5]["shape"]["type"].as_str(), Some("cylinder"));
        assert_eq!(bodies[5]["rotation"].as_array().unwrap().len(), 4);
    }
}
