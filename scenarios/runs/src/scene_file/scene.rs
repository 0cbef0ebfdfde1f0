//! A scene read from its file: the world's settings, materials and bodies as engine
//! definitions, with every name resolved. Building the engine model from it checks the rest
//! (shape sizes, masses, quaternions, settings ranges).

use std::path::Path;

use engine::model::PairMaterial;
use engine::{BodyDef, BodyKind, MassDef, MaterialDef, MaterialId, Model, ModelBuilder, Quat, Settings, ShapeDef, State, Vec3};
use toml::Spanned;

use super::error::{self, at_span, SceneError};
use super::format::{BodyToml, SceneToml};
use super::hand::{read_hands, SceneHand};
use scenarios::hands::HandBodies;

/// name of the material a body gets when it names none
pub const DEFAULT_MATERIAL: &str = "default";
/// the default material, unless the file defines one called "default"
pub const DEFAULT_FRICTION: f32 = 0.5;
pub const DEFAULT_RESTITUTION: f32 = 0.0;
/// density of a dynamic body that gives neither density nor mass [kg/m^3]
pub const DEFAULT_DENSITY: f32 = 1000.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// where the scene came from, as errors name it (usually the path given by the user)
    pub source: String,
    /// the file's text, kept for the output metadata
    pub text: String,
    pub settings: Settings,
    /// the file's materials in file order, then "default" if a body uses it and the file
    /// does not define it
    pub materials: Vec<MaterialDef>,
    /// explicit pair values (a, b, values)
    pub material_pairs: Vec<(MaterialId, MaterialId, PairMaterial)>,
    /// bodies in file order; body `i` of the file is body `i` of the model
    pub bodies: Vec<BodyDef>,
    /// hands in file order; their bodies come after the file's bodies
    pub hands: Vec<SceneHand>,
}

impl Scene {
    /// Reads a scene file; `source` names it in errors (`scene.toml:3:9: body 'a' (#0): ...`).
    /// Checks syntax, keys, types and names; `build` checks the values. A hand's relative
    /// `params` path starts in the current directory.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Scene, SceneError> {
        Scene::from_toml_str_in(text, source, Path::new("."))
    }

    /// `from_toml_str` with relative hand `params` paths starting in `dir`.
    pub fn from_toml_str_in(text: &str, source: &str, dir: &Path) -> Result<Scene, SceneError> {
        let file: SceneToml = toml::from_str(text).map_err(|e| error::from_toml(source, text, &e))?;
        let here = |span: std::ops::Range<usize>, what: String| SceneError::input(format!("{}{what}", at_span(source, text, span)));

        let settings = file.world.settings();
        settings.validate().map_err(|e| SceneError::input(format!("{source}: world: {e}")))?;

        // materials, unique by name
        let mut materials: Vec<MaterialDef> = Vec::new();
        for (i, m) in file.material.iter().enumerate() {
            let name = m.name.get_ref();
            let at = |what: String| here(m.name.span(), format!("material '{name}' (#{i}): {what}"));
            if name.is_empty() {
                return Err(at("name: must not be empty".into()));
            }
            if let Some(j) = materials.iter().position(|d| &d.name == name) {
                return Err(at(format!("name: material #{j} already has this name")));
            }
            materials.push(MaterialDef { name: name.clone(), friction: m.friction, restitution: m.restitution, rolling: m.rolling, stiffness: m.stiffness });
        }
        let mut lookup = MaterialLookup { materials };

        // material pairs
        let mut material_pairs = Vec::new();
        for (i, p) in file.material_pair.iter().enumerate() {
            let pair = p.get_ref();
            let at = |what: String| here(p.span(), format!("material_pair #{i}: {what}"));
            let a = lookup.resolve(pair.a.get_ref()).map_err(|e| here(pair.a.span(), format!("material_pair #{i}: a: {e}")))?;
            let b = lookup.resolve(pair.b.get_ref()).map_err(|e| here(pair.b.span(), format!("material_pair #{i}: b: {e}")))?;
            let non_negative = |field: &str, value: f32, unit: &str| {
                if value.is_finite() && value >= 0.0 {
                    Ok(())
                } else {
                    Err(at(format!("{field}: must be zero or positive{unit}, got {value}")))
                }
            };
            non_negative("friction", pair.friction, "")?;
            if !(0.0..=1.0).contains(&pair.restitution) {
                return Err(at(format!("restitution: must be in [0, 1], got {}", pair.restitution)));
            }
            non_negative("rolling", pair.rolling, " [m]")?;
            non_negative("stiffness", pair.stiffness, " [N/m]")?;
            material_pairs.push((
                a,
                b,
                PairMaterial { friction: pair.friction, restitution: pair.restitution, rolling: pair.rolling, stiffness: pair.stiffness },
            ));
        }

        // bodies, unique by name (the name keys the output tables)
        let mut bodies: Vec<BodyDef> = Vec::with_capacity(file.body.len());
        for (i, spanned) in file.body.iter().enumerate() {
            let body = spanned.get_ref();
            let name = body.name.get_ref();
            if name.is_empty() {
                return Err(here(body.name.span(), format!("body #{i}: name: must not be empty")));
            }
            if let Some(j) = bodies.iter().position(|d| &d.name == name) {
                return Err(here(
                    body.name.span(),
                    format!("body '{name}' (#{i}): name: body #{j} already has this name; body names key the output, so they must be unique"),
                ));
            }
            let def = body_def(body, &mut lookup).map_err(|(span, what)| here(span.unwrap_or(spanned.span()), format!("body '{name}' (#{i}): {what}")))?;
            bodies.push(def);
        }

        // hands, whose bodies are named `<prefix>/<link>`
        let hands = read_hands(&file.hand, source, text, dir)?;
        for (i, spanned) in file.body.iter().enumerate() {
            let name = spanned.get_ref().name.get_ref();
            if let Some(h) = hands.iter().find(|h| name.starts_with(&format!("{}/", h.name))) {
                return Err(here(
                    spanned.get_ref().name.span(),
                    format!("body '{name}' (#{i}): name: names starting with '{}/' belong to the scene's hands", h.name),
                ));
            }
        }

        Ok(Scene { source: source.to_string(), text: text.to_string(), settings, materials: lookup.materials, material_pairs, bodies, hands })
    }

    /// Reads a scene file from disk; errors name the path as given.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::input(format!("{source}: cannot read the scene file: {e}")))?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Scene::from_toml_str_in(&text, &source, dir)
    }

    /// The engine model and its initial state. Errors are the engine's (`engine::ModelError`),
    /// prefixed with the file name: `scene.toml: body 'cube' (#1): shape.radius: ...`.
    pub fn build(&self) -> Result<(Model, State), SceneError> {
        let model = self.build_model()?;
        let state = State::new(&model);
        Ok((model, state))
    }

    /// The engine model alone.
    pub fn build_model(&self) -> Result<Model, SceneError> {
        self.build_with_hands().map(|(model, _)| model)
    }

    /// The engine model and, for each hand, which of its bodies and joints are the hand's.
    /// Each hand gets its own collision group, above every group the file's bodies use.
    pub fn build_with_hands(&self) -> Result<(Model, Vec<HandBodies>), SceneError> {
        let mut builder = ModelBuilder::new(self.settings.clone());
        for m in &self.materials {
            builder.add_material(m.clone());
        }
        for &(a, b, pair) in &self.material_pairs {
            builder.set_material_pair(a, b, pair);
        }
        for body in &self.bodies {
            builder.add_body(body.clone());
        }
        let first_group = self.bodies.iter().map(|b| b.group).max().unwrap_or(0) + 1;
        let hands =
            self.hands.iter().enumerate().map(|(i, h)| h.params.add_named(&mut builder, &h.name, h.position, h.rotation, first_group + i as u32)).collect();
        let model = builder.build().map_err(|e| SceneError::input(format!("{}: {e}", self.source)))?;
        Ok((model, hands))
    }
}

/// Material names to ids; "default" is added the first time it is asked for and missing.
struct MaterialLookup {
    materials: Vec<MaterialDef>,
}

impl MaterialLookup {
    fn resolve(&mut self, name: &str) -> Result<MaterialId, String> {
        if let Some(i) = self.materials.iter().position(|m| m.name == name) {
            return Ok(i as MaterialId);
        }
        if name == DEFAULT_MATERIAL {
            self.materials.push(MaterialDef::new(DEFAULT_MATERIAL, DEFAULT_FRICTION, DEFAULT_RESTITUTION));
            return Ok((self.materials.len() - 1) as MaterialId);
        }
        let mut known: Vec<String> = self.materials.iter().map(|m| format!("'{}'", m.name)).collect();
        if !self.materials.iter().any(|m| m.name == DEFAULT_MATERIAL) {
            known.push(format!("'{DEFAULT_MATERIAL}'"));
        }
        Err(format!("unknown material '{name}'; known materials: {}", known.join(", ")))
    }
}

/// The engine definition of one body; an error is (where, if more precise than the body
/// header, and `key: problem`).
fn body_def(body: &BodyToml, materials: &mut MaterialLookup) -> Result<BodyDef, (Option<std::ops::Range<usize>>, String)> {
    let kind = BodyKind::from(body.kind);
    let mut def = BodyDef::new(body.name.get_ref().clone(), kind, ShapeDef::from(&body.shape));

    // mass: dynamic bodies only, by density or by mass
    let not_dynamic = |key: &str, s: &Spanned<f32>| (Some(s.span()), format!("{key}: only a dynamic body has a mass; this body is {}", kind.name()));
    def.mass = match (kind, &body.density, &body.mass) {
        (BodyKind::Dynamic, Some(_), Some(m)) => return Err((Some(m.span()), "mass: give density or mass, not both".into())),
        (BodyKind::Dynamic, Some(d), None) => MassDef::Density(*d.get_ref()),
        (BodyKind::Dynamic, None, Some(m)) => MassDef::Mass(*m.get_ref()),
        (BodyKind::Dynamic, None, None) => MassDef::Density(DEFAULT_DENSITY),
        (_, Some(d), _) => return Err(not_dynamic("density", d)),
        (_, None, Some(m)) => return Err(not_dynamic("mass", m)),
        (_, None, None) => MassDef::Density(DEFAULT_DENSITY),
    };

    // pose and velocities; a static body cannot be given any motion
    def.position = Vec3::from_array(body.position.unwrap_or([0.0; 3]));
    def.rotation = body.rotation.map_or(Quat::IDENTITY, Quat::from_array);
    for (key, v) in [("velocity", &body.velocity), ("angular_velocity", &body.angular_velocity)] {
        let Some(v) = v else { continue };
        if kind == BodyKind::Static && v.get_ref().iter().any(|c| *c != 0.0) {
            return Err((Some(v.span()), format!("{key}: a static body cannot move; use type = \"kinematic\" for a body that moves at a set velocity")));
        }
    }
    def.velocity = Vec3::from_array(body.velocity.as_ref().map_or([0.0; 3], |v| *v.get_ref()));
    def.angular_velocity = Vec3::from_array(body.angular_velocity.as_ref().map_or([0.0; 3], |v| *v.get_ref()));

    // material and collision group
    def.material = match &body.material {
        Some(m) => materials.resolve(m.get_ref()).map_err(|e| (Some(m.span()), format!("material: {e}")))?,
        None => materials.resolve(DEFAULT_MATERIAL).expect("the default material always resolves"),
    };
    def.group = body.group.unwrap_or(0);
    Ok(def)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FLOOR: &str = "[[body]]\nname = \"floor\"\ntype = \"static\"\nshape = { type = \"halfspace\" }\n";

    fn scene(text: &str) -> Scene {
        Scene::from_toml_str(text, "t.toml").unwrap_or_else(|e| panic!("{e}"))
    }

    fn error(text: &str) -> String {
        Scene::from_toml_str(text, "t.toml").and_then(|s| s.build().map(|_| s)).expect_err("an error").message
    }

    #[test]
    fn world_keys_set_the_settings_of_the_same_name() {
        let s = scene("[world]\ngravity = [0, 0, -1.62]\ndt = 0.001\nsleeping = false\nsubsteps = 8\nfree_substeps = 2\ncontact_hertz = 60\nstatic_contact_hertz = 90.0\ncontact_damping_ratio = 2.0\ncontact_push_max_velocity = 0.25\nallowed_penetration = 0.0002\nspeculative_distance = 0.003\nrestitution_threshold = 0.5\nsleep_linear_velocity = 0.01\nsleep_angular_velocity = 0.2\ntime_to_sleep = 1.0\ndivergence_speed = 50.0\n");
        let expected = Settings {
            gravity: Vec3::new(0.0, 0.0, -1.62),
            dt: 0.001,
            substeps: 8,
            free_substeps: Some(2),
            contact_hertz: 60.0,
            static_contact_hertz: 90.0,
            contact_damping_ratio: 2.0,
            contact_push_max_velocity: 0.25,
            allowed_penetration: 0.0002,
            speculative_distance: 0.003,
            restitution_threshold: 0.5,
            sleeping: false,
            sleep_linear_velocity: 0.01,
            sleep_angular_velocity: 0.2,
            time_to_sleep: 1.0,
            divergence_speed: 50.0,
            ..Settings::default()
        };
        assert_eq!(s.settings, expected);
        assert_eq!(scene("").settings, Settings::default());
    }

    #[test]
    fn the_readme_world_table_lists_the_keys_there_are() {
        // each row `| `key` | ...` of the README's [world] table must be a key the file takes
        let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/scenes/README.md")).unwrap();
        let section = &readme[readme.find("### `[world]`").unwrap()..readme.find("### `[[material]]`").unwrap()];
        let mut keys = Vec::new();
        for line in section.lines().filter(|l| l.starts_with("| `")) {
            let key = line.split('`').nth(1).unwrap();
            let value = match key {
                "gravity" => "[0.0, 0.0, -1.0]",
                "sleeping" => "false",
                "substeps" | "free_substeps" => "2",
                _ => "0.01",
            };
            let s = Scene::from_toml_str(&format!("[world]\n{key} = {value}\n"), "README.md").unwrap_or_else(|e| panic!("{e}"));
            assert_ne!(s.settings, Settings::default(), "{key} changed nothing");
            keys.push(key);
        }
        assert_eq!(keys.len(), 16, "gravity, dt, sleeping and the 13 optional settings: {keys:?}");
    }

    #[test]
    fn a_body_without_material_gets_the_default_one() {
        // no materials in the file: "default" is added
        let s = scene(FLOOR);
        assert_eq!(s.materials, [MaterialDef::new("default", DEFAULT_FRICTION, DEFAULT_RESTITUTION)]);
        assert_eq!(s.bodies[0].material, 0);
        // materials in the file, one body without: "default" comes after them
        let s = scene(&format!("[[material]]\nname = \"ice\"\nfriction = 0.05\n{FLOOR}"));
        assert_eq!(s.materials.len(), 2);
        assert_eq!(s.bodies[0].material, 1);
        assert_eq!(s.build_model().unwrap().materials()[1].name, "default");
        // the file's own "default" is used as it is
        let s = scene(&format!("[[material]]\nname = \"ice\"\nfriction = 0.05\n[[material]]\nname = \"default\"\nfriction = 0.9\n{FLOOR}"));
        assert_eq!(s.materials.len(), 2);
        assert_eq!(s.bodies[0].material, 1);
        assert_eq!(s.materials[1].friction, 0.9);
        // no body needs it: not added
        let s = scene(&format!("[[material]]\nname = \"ice\"\nfriction = 0.05\n{FLOOR}material = \"ice\"\n"));
        assert_eq!(s.materials.len(), 1);
    }

    #[test]
    fn bodies_become_engine_definitions() {
        let s = scene(
            "[[material]]\nname = \"a\"\nfriction = 0.3\n[[material]]\nname = \"b\"\nfriction = 0.6\nrestitution = 0.5\n\
             [[material_pair]]\na = \"b\"\nb = \"a\"\nfriction = 1.0\n\
             [[body]]\nname = \"k\"\ntype = \"kinematic\"\nshape = { type = \"capsule\", radius = 0.01, half_height = 0.02 }\n\
             position = [1, 2, 3]\nrotation = [0.0, 0.0, 0.6, 0.8]\nvelocity = [0.1, 0, 0]\nangular_velocity = [0, 0, 1]\nmaterial = \"b\"\ngroup = 7\n\
             [[body]]\nname = \"d\"\ntype = \"dynamic\"\nshape = { type = \"convex\", points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]] }\nmass = 2.5\n",
        );
        let k = &s.bodies[0];
        assert_eq!(k.kind, BodyKind::Kinematic);
        assert_eq!(k.shape, ShapeDef::Capsule { radius: 0.01, half_height: 0.02 });
        assert_eq!((k.position, k.velocity, k.angular_velocity), (Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.1, 0.0, 0.0), Vec3::Z));
        assert_eq!(k.rotation, Quat::from_xyzw(0.0, 0.0, 0.6, 0.8));
        assert_eq!((k.material, k.group), (1, 7));
        let d = &s.bodies[1];
        assert_eq!(d.mass, MassDef::Mass(2.5));
        assert_eq!(d.material, 2, "the default material, after a and b");
        assert_eq!(s.material_pairs, [(1, 0, PairMaterial::new(1.0, 0.0))]);
        let model = s.build_model().unwrap();
        assert_eq!(model.combine_materials(0, 1).friction, 1.0);
        assert_eq!(model.body_index("d"), Some(1));
        let (_, state) = s.build().unwrap();
        assert_eq!(state.body_velocity[0], Vec3::new(0.1, 0.0, 0.0));
    }

    #[test]
    fn dynamic_bodies_default_to_the_default_density() {
        let s = scene("[[body]]\nname = \"s\"\ntype = \"dynamic\"\nshape = { type = \"sphere\", radius = 0.1 }\n");
        assert_eq!(s.bodies[0].mass, MassDef::Density(DEFAULT_DENSITY));
    }

    #[test]
    fn errors_name_the_place_and_the_problem() {
        let body = "[[body]]\nname = \"s\"\ntype = \"dynamic\"\nshape = { type = \"sphere\", radius = 0.1 }\n";
        let cases = [
            (format!("{body}material = \"x\"\n"), "t.toml:5:12: body 's' (#0): material: unknown material 'x'; known materials: 'default'"),
            (format!("{body}{body}"), "t.toml:6:8: body 's' (#1): name: body #0 already has this name; body names key the output, so they must be unique"),
            (format!("[[material]]\nname = \"m\"\nfriction = 1\n[[material]]\nname = \"m\"\nfriction = 1\n{body}"), "t.toml:5:8: material 'm' (#1): name: material #0 already has this name"),
            ("[[material_pair]]\na = \"default\"\nb = \"default\"\nfriction = 0.5\nrestitution = 2.0\n".to_string(), "t.toml:1:1: material_pair #0: restitution: must be in [0, 1], got 2"),
            (body.replace("radius = 0.1", "radius = 0.0"), "t.toml: body 's' (#0): shape.radius: must be a positive length in metres, got 0"),
            (body.replace("\"sphere\"", "\"ball\""), "t.toml:4:18: body 's' (#0): shape: unknown variant `ball`, expected one of `sphere`, `box`, `cylinder`, `cone`, `capsule`, `ellipsoid`, `convex`, `halfspace`"),
            (format!("{body}mass = -1.0\n"), "t.toml: body 's' (#0): mass: must be positive, got -1"),
            ("[[body]]\nname = \"\"\n".to_string(), "t.toml:1:1: body #0: missing field `type`"),
            ("[[body]]\nname = \"\"\ntype = \"static\"\nshape = { type = \"halfspace\" }\n".to_string(), "t.toml:2:8: body #0: name: must not be empty"),
            ("[world]\ndt = 0.5\n".to_string(), "t.toml: world: dt must be at most 0.05 s, got 0.5"),
        ];
        for (text, expected) in cases {
            assert_eq!(error(&text), expected, "for:\n{text}");
        }
    }
}
