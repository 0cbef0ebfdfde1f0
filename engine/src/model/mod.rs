//! The immutable model: bodies, shapes, materials and settings, shared (`Arc<Model>`) by every
//! world that simulates it. What changes during a simulation lives in `State`.
//!
//! Columns are named `{object}_{attribute}`: cold data (names, kinds) beside warm data (mass
//! properties) that the step reads every time.

mod ellipsoid;
mod joint;
mod settings;
mod shape;

pub use ellipsoid::Ellipsoid;
pub use joint::{CouplingDef, Frame, JointDef, JointId, JointKind, MotorCommand, SpringDef};
pub use settings::Settings;
pub use shape::{Shape, ShapeDef, ShapeError, ShapeKind};

use glam::{Mat3, Quat, Vec3};

/// How a body moves.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// never moves; infinite mass
    Static,
    /// moves under forces and contacts
    Dynamic,
    /// moves at the velocity it is given; infinite mass, pushes dynamic bodies
    Kinematic,
}

impl BodyKind {
    pub fn name(self) -> &'static str {
        match self {
            BodyKind::Static => "static",
            BodyKind::Dynamic => "dynamic",
            BodyKind::Kinematic => "kinematic",
        }
    }
}

/// How a dynamic body's mass is given.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum MassDef {
    /// [kg/m^3]
    Density(f32),
    /// [kg]
    Mass(f32),
}

/// A surface material. Pairs combine by the rule in `Model::combine_materials`.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDef {
    pub name: String,
    /// Coulomb friction coefficient
    pub friction: f32,
    /// coefficient of restitution in [0, 1]
    pub restitution: f32,
    /// rolling resistance [m]: the lever arm of the torque, up to `rolling` times the normal
    /// force, by which the contact patch resists the pair rolling on each other (zero: point
    /// contacts that roll freely); see `solver::rolling`
    pub rolling: f32,
    /// contact stiffness [N/m]: a contact of this surface is at least this stiff at each of its
    /// points, whatever the masses of the pair (zero: the solver's default softness, which
    /// scales with the pair's mass; see `solver::contact::ContactStep::softness`). A light
    /// link pressing hard (a fingertip of a few grams under tens of newtons) needs it.
    pub stiffness: f32,
}

impl MaterialDef {
    /// A material of `friction` and `restitution` that rolls freely and has the solver's
    /// default contact softness.
    pub fn new(name: impl Into<String>, friction: f32, restitution: f32) -> Self {
        MaterialDef { name: name.into(), friction, restitution, rolling: 0.0, stiffness: 0.0 }
    }
}

pub type MaterialId = u32;
pub type BodyId = u32;

/// One body as a user describes it. Pose is the shape frame's; velocities are world-frame and
/// of the centre of mass.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyDef {
    pub name: String,
    pub kind: BodyKind,
    pub shape: ShapeDef,
    pub mass: MassDef,
    pub material: MaterialId,
    pub position: Vec3,
    pub rotation: Quat,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    /// bodies that share a non-zero group never collide with one another (a hand's links)
    pub group: u32,
}

impl BodyDef {
    pub fn new(name: impl Into<String>, kind: BodyKind, shape: ShapeDef) -> Self {
        BodyDef {
            name: name.into(),
            kind,
            shape,
            mass: MassDef::Density(1000.0),
            material: 0,
            position: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            group: 0,
        }
    }
    pub fn at(mut self, position: Vec3, rotation: Quat) -> Self {
        self.position = position;
        self.rotation = rotation;
        self
    }
    pub fn with_material(mut self, material: MaterialId) -> Self {
        self.material = material;
        self
    }
    pub fn with_mass(mut self, mass: MassDef) -> Self {
        self.mass = mass;
        self
    }
    pub fn with_velocity(mut self, velocity: Vec3, angular_velocity: Vec3) -> Self {
        self.velocity = velocity;
        self.angular_velocity = angular_velocity;
        self
    }
    pub fn in_group(mut self, group: u32) -> Self {
        self.group = group;
        self
    }
}

/// A model that cannot be built: which body or material, which field, what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError(pub String);

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

/// Friction and restitution of one pair of materials, after combining.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PairMaterial {
    pub friction: f32,
    pub restitution: f32,
    /// rolling resistance [m]
    pub rolling: f32,
    /// contact stiffness [N/m] (zero: the solver's default)
    pub stiffness: f32,
}

impl PairMaterial {
    /// A pair of `friction` and `restitution` that rolls freely and has the solver's default
    /// contact softness.
    pub fn new(friction: f32, restitution: f32) -> Self {
        PairMaterial { friction, restitution, rolling: 0.0, stiffness: 0.0 }
    }
}

/// A built world description, shared read-only by every state of it: its fields are the
/// engine's, read through the accessors below, so nothing can undo what `build` checked.
pub struct Model {
    pub(crate) settings: Settings,
    pub(crate) materials: Vec<MaterialDef>,
    /// explicit pair values that replace the combining rule, sorted by (a, b) with a <= b
    pub(crate) material_pairs: Vec<(MaterialId, MaterialId, PairMaterial)>,

    /// body name, one per body
    pub(crate) body_name: Vec<String>,
    pub(crate) body_kind: Vec<BodyKind>,
    pub(crate) body_shape: Vec<Shape>,
    pub(crate) body_material: Vec<MaterialId>,
    pub(crate) body_group: Vec<u32>,
    /// mass [kg]; zero for static and kinematic bodies
    pub(crate) body_mass: Vec<f32>,
    /// inverse mass [1/kg]; zero for static and kinematic bodies
    pub(crate) body_inv_mass: Vec<f32>,
    /// inverse inertia about the centre of mass in the body frame [1/(kg m^2)]
    pub(crate) body_inv_inertia: Vec<Mat3>,
    /// inertia about the centre of mass in the body frame [kg m^2]; zero when not dynamic
    pub(crate) body_inertia: Vec<Mat3>,
    /// the body-frame inertia is a multiple of the identity (cubes, spheres): it is the same
    /// in every frame, and free rotation has no gyroscopic term
    pub(crate) body_isotropic: Vec<bool>,
    /// centre of mass in the body (shape) frame [m]
    pub(crate) body_local_com: Vec<Vec3>,
    /// the pose and velocity each world starts from
    pub(crate) body_initial: Vec<BodyInitial>,
    /// indices of the half-space bodies, which the broad phase pairs with everything
    pub(crate) half_spaces: Vec<BodyId>,
    pub(crate) joints: Vec<JointDef>,
    pub(crate) couplings: Vec<CouplingDef>,
    /// body pairs joined by a joint never collide, sorted (a < b)
    pub(crate) jointed_pairs: Vec<(BodyId, BodyId)>,
}

/// A body's starting pose (shape frame) and velocity (centre of mass, world frame).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BodyInitial {
    pub position: Vec3,
    pub rotation: Quat,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
}

impl Model {
    // read-only views of the columns
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
    pub fn materials(&self) -> &[MaterialDef] {
        &self.materials
    }
    pub fn material_pairs(&self) -> &[(MaterialId, MaterialId, PairMaterial)] {
        &self.material_pairs
    }
    pub fn body_name(&self) -> &[String] {
        &self.body_name
    }
    pub fn body_kind(&self) -> &[BodyKind] {
        &self.body_kind
    }
    pub fn body_shape(&self) -> &[Shape] {
        &self.body_shape
    }
    pub fn body_material(&self) -> &[MaterialId] {
        &self.body_material
    }
    pub fn body_group(&self) -> &[u32] {
        &self.body_group
    }
    pub fn body_mass(&self) -> &[f32] {
        &self.body_mass
    }
    pub fn body_inv_mass(&self) -> &[f32] {
        &self.body_inv_mass
    }
    pub fn body_inv_inertia(&self) -> &[Mat3] {
        &self.body_inv_inertia
    }
    pub fn body_inertia(&self) -> &[Mat3] {
        &self.body_inertia
    }
    pub fn body_isotropic(&self) -> &[bool] {
        &self.body_isotropic
    }
    pub fn body_local_com(&self) -> &[Vec3] {
        &self.body_local_com
    }
    pub fn body_initial(&self) -> &[BodyInitial] {
        &self.body_initial
    }
    pub fn half_spaces(&self) -> &[BodyId] {
        &self.half_spaces
    }
    pub fn joints(&self) -> &[JointDef] {
        &self.joints
    }
    pub fn couplings(&self) -> &[CouplingDef] {
        &self.couplings
    }
    pub fn jointed_pairs(&self) -> &[(BodyId, BodyId)] {
        &self.jointed_pairs
    }

    pub fn body_count(&self) -> usize {
        self.body_kind.len()
    }

    pub fn joint_index(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(|i| i as JointId)
    }

    pub fn body_index(&self, name: &str) -> Option<BodyId> {
        self.body_name.iter().position(|n| n == name).map(|i| i as BodyId)
    }

    /// Friction is the geometric mean of the two (a slippery surface stays slippery against
    /// anything, as in Box2D); restitution the larger of the two (a bouncy ball bounces on
    /// clay); rolling resistance the larger of the two (the softer surface sets the patch);
    /// stiffness that of the two surfaces in series where both set one, else the one set. An
    /// explicit pair from `ModelBuilder::set_material_pair` wins over both.
    pub fn combine_materials(&self, a: MaterialId, b: MaterialId) -> PairMaterial {
        let key = (a.min(b), a.max(b));
        if let Ok(i) = self.material_pairs.binary_search_by(|p| (p.0, p.1).cmp(&key)) {
            return self.material_pairs[i].2;
        }
        let (ma, mb) = (&self.materials[a as usize], &self.materials[b as usize]);
        let stiffness = match (ma.stiffness, mb.stiffness) {
            (ka, kb) if ka > 0.0 && kb > 0.0 => ka * kb / (ka + kb),
            (ka, kb) => ka.max(kb),
        };
        PairMaterial {
            friction: (ma.friction * mb.friction).sqrt(),
            restitution: ma.restitution.max(mb.restitution),
            rolling: ma.rolling.max(mb.rolling),
            stiffness,
        }
    }
}

/// `what`'s `field` must be finite and zero or positive; `unit` follows the rule in the error.
fn non_negative(what: &str, field: &str, value: f32, unit: &str) -> Result<(), ModelError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ModelError(format!("{what}: {field} must be zero or positive{unit}, got {value}")))
    }
}

/// Collects definitions and checks them once, so a built model is always valid.
pub struct ModelBuilder {
    settings: Settings,
    materials: Vec<MaterialDef>,
    material_pairs: Vec<(MaterialId, MaterialId, PairMaterial)>,
    bodies: Vec<BodyDef>,
    joints: Vec<JointDef>,
    couplings: Vec<CouplingDef>,
}

impl ModelBuilder {
    pub fn new(settings: Settings) -> Self {
        ModelBuilder { settings, materials: Vec::new(), material_pairs: Vec::new(), bodies: Vec::new(), joints: Vec::new(), couplings: Vec::new() }
    }

    pub fn add_material(&mut self, def: MaterialDef) -> MaterialId {
        self.materials.push(def);
        (self.materials.len() - 1) as MaterialId
    }

    pub fn material_id(&self, name: &str) -> Option<MaterialId> {
        self.materials.iter().position(|m| m.name == name).map(|i| i as MaterialId)
    }

    pub fn set_material_pair(&mut self, a: MaterialId, b: MaterialId, pair: PairMaterial) {
        let key = (a.min(b), a.max(b));
        self.material_pairs.retain(|p| (p.0, p.1) != key);
        self.material_pairs.push((key.0, key.1, pair));
    }

    pub fn add_body(&mut self, def: BodyDef) -> BodyId {
        self.bodies.push(def);
        (self.bodies.len() - 1) as BodyId
    }

    pub fn add_joint(&mut self, def: JointDef) -> JointId {
        self.joints.push(def);
        (self.joints.len() - 1) as JointId
    }

    pub fn joint_mut(&mut self, joint: JointId) -> &mut JointDef {
        &mut self.joints[joint as usize]
    }

    pub fn add_coupling(&mut self, def: CouplingDef) -> u32 {
        self.couplings.push(def);
        (self.couplings.len() - 1) as u32
    }

    pub fn bodies(&self) -> &[BodyDef] {
        &self.bodies
    }

    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.settings
    }

    pub fn build(mut self) -> Result<Model, ModelError> {
        self.settings.validate().map_err(|e| ModelError(format!("world: {e}")))?;
        if self.materials.is_empty() {
            self.materials.push(MaterialDef::new("default", 0.5, 0.0));
        }
        for m in &self.materials {
            let what = format!("material '{}'", m.name);
            non_negative(&what, "friction", m.friction, "")?;
            if !(0.0..=1.0).contains(&m.restitution) {
                return Err(ModelError(format!("{what}: restitution must be in [0, 1], got {}", m.restitution)));
            }
            non_negative(&what, "rolling", m.rolling, " [m]")?;
            non_negative(&what, "stiffness", m.stiffness, " [N/m]")?;
        }
        for &(a, b, pair) in &self.material_pairs {
            let names = |i: MaterialId| self.materials.get(i as usize).map(|m| m.name.clone());
            let (Some(na), Some(nb)) = (names(a), names(b)) else {
                return Err(ModelError(format!("material pair ({a}, {b}): no such material")));
            };
            if !(pair.friction.is_finite() && pair.friction >= 0.0) || !(0.0..=1.0).contains(&pair.restitution) {
                return Err(ModelError(format!(
                    "material pair '{na}'/'{nb}': friction must be zero or positive and restitution in [0, 1], got {} and {}",
                    pair.friction, pair.restitution
                )));
            }
            let what = format!("material pair '{na}'/'{nb}'");
            non_negative(&what, "rolling", pair.rolling, " [m]")?;
            non_negative(&what, "stiffness", pair.stiffness, " [N/m]")?;
        }
        self.material_pairs.sort_by_key(|p| (p.0, p.1));
        let n = self.bodies.len();
        let mut model = Model {
            settings: self.settings,
            materials: self.materials,
            material_pairs: self.material_pairs,
            body_name: Vec::with_capacity(n),
            body_kind: Vec::with_capacity(n),
            body_shape: Vec::with_capacity(n),
            body_material: Vec::with_capacity(n),
            body_group: Vec::with_capacity(n),
            body_mass: Vec::with_capacity(n),
            body_inv_mass: Vec::with_capacity(n),
            body_inv_inertia: Vec::with_capacity(n),
            body_inertia: Vec::with_capacity(n),
            body_isotropic: Vec::with_capacity(n),
            body_local_com: Vec::with_capacity(n),
            body_initial: Vec::with_capacity(n),
            half_spaces: Vec::new(),
            joints: Vec::new(),
            couplings: Vec::new(),
            jointed_pairs: Vec::new(),
        };
        for (i, def) in self.bodies.into_iter().enumerate() {
            let at = |field: &str, msg: String| ModelError(format!("body '{}' (#{i}): {field}: {msg}", def.name));
            let shape = Shape::new(&def.shape).map_err(|e| at(&format!("shape.{}", e.field), e.message))?;
            if def.material as usize >= model.materials.len() {
                return Err(at("material", format!("no material #{}", def.material)));
            }
            if !def.position.is_finite() {
                return Err(at("position", format!("must be finite, got {:?}", def.position.to_array())));
            }
            let len = def.rotation.length();
            if !(len.is_finite() && (len - 1.0).abs() < 1e-3) {
                return Err(at("rotation", format!("must be a unit quaternion [x, y, z, w], got {:?} (length {len})", def.rotation.to_array())));
            }
            if !def.velocity.is_finite() || !def.angular_velocity.is_finite() {
                return Err(at("velocity", "must be finite".into()));
            }
            if shape.kind == ShapeKind::HalfSpace && def.kind != BodyKind::Static {
                return Err(at("type", format!("a halfspace must be static, got {}", def.kind.name())));
            }
            let (mass, inv_mass, inertia) = match def.kind {
                BodyKind::Dynamic => {
                    let mass = match def.mass {
                        MassDef::Density(d) if d.is_finite() && d > 0.0 => d * shape.volume,
                        MassDef::Mass(m) if m.is_finite() && m > 0.0 => m,
                        MassDef::Density(d) => return Err(at("density", format!("must be positive, got {d}"))),
                        MassDef::Mass(m) => return Err(at("mass", format!("must be positive, got {m}"))),
                    };
                    (mass, 1.0 / mass, shape.unit_inertia * mass)
                }
                _ => (0.0, 0.0, Mat3::ZERO),
            };
            let inv_inertia = if mass > 0.0 { inertia.inverse() } else { Mat3::ZERO };
            if shape.kind == ShapeKind::HalfSpace {
                model.half_spaces.push(i as BodyId);
            }
            let rotation = def.rotation.normalize();
            model.body_initial.push(BodyInitial { position: def.position, rotation, velocity: def.velocity, angular_velocity: def.angular_velocity });
            model.body_local_com.push(shape.local_com);
            model.body_name.push(def.name);
            model.body_kind.push(def.kind);
            model.body_shape.push(shape);
            model.body_material.push(def.material);
            model.body_group.push(def.group);
            model.body_mass.push(mass);
            model.body_inv_mass.push(inv_mass);
            model.body_inv_inertia.push(inv_inertia);
            model.body_inertia.push(inertia);
            let diagonal = Mat3::from_diagonal(Vec3::splat(inertia.x_axis.x));
            model.body_isotropic.push(inertia == diagonal);
        }
        check_joints(&self.joints, &self.couplings, n)?;
        model.jointed_pairs = self.joints.iter().map(|j| (j.body_a.min(j.body_b), j.body_a.max(j.body_b))).collect();
        model.jointed_pairs.sort_unstable();
        model.jointed_pairs.dedup();
        model.joints = self.joints;
        model.couplings = self.couplings;
        Ok(model)
    }
}

fn check_joints(joints: &[JointDef], couplings: &[CouplingDef], bodies: usize) -> Result<(), ModelError> {
    for (i, j) in joints.iter().enumerate() {
        let at = |msg: String| ModelError(format!("joint '{}' (#{i}): {msg}", j.name));
        for (field, b) in [("body_a", j.body_a), ("body_b", j.body_b)] {
            if b as usize >= bodies {
                return Err(at(format!("{field}: no body #{b}")));
            }
        }
        if j.body_a == j.body_b {
            return Err(at(format!("body_a and body_b are the same body #{}", j.body_a)));
        }
        if let Some((lo, hi)) = j.limits {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(at(format!("limits: need lower <= upper, got [{lo}, {hi}]")));
            }
        }
        if !(j.motor_max_effort.is_finite() && j.motor_max_effort >= 0.0) {
            return Err(at(format!("motor_max_effort: must be zero or positive, got {}", j.motor_max_effort)));
        }
        if let Some(s) = j.spring {
            if !(s.stiffness >= 0.0 && s.damping >= 0.0 && s.max_effort >= 0.0) || !s.stiffness.is_finite() || !s.damping.is_finite() {
                return Err(at(format!("spring: stiffness, damping and max_effort must be zero or positive, got {s:?}")));
            }
        }
        if j.kind == JointKind::Fixed && (j.limits.is_some() || j.motor_max_effort > 0.0 || j.spring.is_some()) {
            return Err(at("a fixed joint has no limits, motor or spring".into()));
        }
    }
    for (i, c) in couplings.iter().enumerate() {
        let at = |msg: String| ModelError(format!("coupling '{}' (#{i}): {msg}", c.name));
        for (field, jid) in [("driver", c.driver), ("follower", c.follower)] {
            match joints.get(jid as usize) {
                None => return Err(at(format!("{field}: no joint #{jid}"))),
                Some(j) if j.kind == JointKind::Fixed => return Err(at(format!("{field}: joint '{}' is fixed", j.name))),
                _ => {}
            }
        }
        if c.driver == c.follower {
            return Err(at("driver and follower are the same joint".into()));
        }
        if !c.ratio.is_finite() || !c.offset.is_finite() || !(c.max_effort > 0.0) {
            return Err(at(format!(
                "ratio and offset must be finite and max_effort positive, got ratio {} offset {} max_effort {}",
                c.ratio, c.offset, c.max_effort
            )));
        }
    }
    Ok(())
}
