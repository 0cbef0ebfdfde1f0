//! Building blocks shared by the hand builders: where a hand sits (its TCP pose), joints
//! defined from a world anchor and axis at the build pose, and forward kinematics by rotations
//! about fixed axes (the product of exponentials), which the builders use to find their TCP
//! and the controllers to turn an aperture into joint angles.
//!
//! Every hand is described in its TCP frame: origin at the tool centre point, the palm facing
//! -z (so an object in front of the palm has negative z), links at their fully open pose
//! (every joint at q = 0).

use engine::{BodyDef, BodyId, BodyKind, Frame, JointDef, JointKind, MassDef, MaterialDef, MaterialId, ModelBuilder, Quat, ShapeDef, Vec3};

use super::params::HandMaterialParams;

/// The world pose of a hand's TCP; maps TCP-frame coordinates to the world.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(super) struct Placement {
    pub position: Vec3,
    pub rotation: Quat,
}

impl Placement {
    pub fn point(&self, local: Vec3) -> Vec3 {
        self.position + self.rotation * local
    }
    pub fn rotation(&self, local: Quat) -> Quat {
        (self.rotation * local).normalize()
    }
    pub fn vector(&self, local: Vec3) -> Vec3 {
        self.rotation * local
    }
}

/// One body as built: its id and world pose at the build (fully open) configuration.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(super) struct Built {
    pub id: BodyId,
    pub position: Vec3,
    pub rotation: Quat,
}

/// Adds a body at a TCP-frame pose; returns its id and world pose.
#[allow(clippy::too_many_arguments)]
pub(super) fn add_body(
    builder: &mut ModelBuilder,
    at: &Placement,
    name: String,
    kind: BodyKind,
    shape: ShapeDef,
    mass: f32,
    material: MaterialId,
    group: u32,
    position: Vec3,
    rotation: Quat,
) -> Built {
    let (p, q) = (at.point(position), at.rotation(rotation));
    let mut def = BodyDef::new(name, kind, shape).at(p, q).with_material(material).in_group(group);
    if kind == BodyKind::Dynamic {
        def = def.with_mass(MassDef::Mass(mass));
    }
    Built { id: builder.add_body(def), position: p, rotation: q }
}

/// A hand's two materials: `{name}/{hand}/{pads}` for the links that touch objects (their
/// friction and rolling resistance) and `{name}/{hand}/palm`. Neither bounces.
pub(super) fn add_materials(builder: &mut ModelBuilder, m: &HandMaterialParams, name: &str, hand: &str, pads: &str) -> (MaterialId, MaterialId) {
    let pad = builder.add_material(MaterialDef {
        rolling: m.pad_rolling,
        stiffness: m.pad_stiffness,
        ..MaterialDef::new(format!("{name}/{hand}/{pads}"), m.pad_friction, 0.0)
    });
    let palm = builder.add_material(MaterialDef::new(format!("{name}/{hand}/palm"), m.palm_friction, 0.0));
    (pad, palm)
}

/// Adds a hand's kinematic palm: a box of `half_extents` whose front face (the one the
/// fingers stand out of, towards the TCP frame's -z) is centred at `face` in the TCP frame.
pub(super) fn add_palm(builder: &mut ModelBuilder, at: &Placement, name: &str, half_extents: Vec3, face: Vec3, material: MaterialId, group: u32) -> Built {
    let centre = face + Vec3::new(0.0, 0.0, half_extents.z);
    add_body(builder, at, format!("{name}/palm"), BodyKind::Kinematic, ShapeDef::Box { half_extents }, 0.0, material, group, centre, Quat::IDENTITY)
}

/// A rotation taking +z onto `axis` (unit).
fn z_onto(axis: Vec3) -> Quat {
    Quat::from_rotation_arc(Vec3::Z, axis.normalize())
}

/// A joint between two built bodies whose frames coincide, at the build pose, at the world
/// point `anchor` with z along the world `axis`: q = 0 at the build pose, and positive q turns
/// (revolute) or slides (prismatic) b about/along `axis` by the right-hand rule.
pub(super) fn joint(name: String, kind: JointKind, a: &Built, b: &Built, anchor: Vec3, axis: Vec3) -> JointDef {
    let r = z_onto(axis);
    let frame = |body: &Built| Frame::new(body.rotation.inverse() * (anchor - body.position), (body.rotation.inverse() * r).normalize());
    JointDef::new(name, kind, a.id, b.id, frame(a), frame(b))
}

/// A rotation by q about a fixed axis through a point (a revolute joint at its q = 0 pose).
#[derive(Copy, Clone, Debug, PartialEq)]
pub(super) struct Screw {
    pub point: Vec3,
    /// unit
    pub axis: Vec3,
}

impl Screw {
    fn apply(&self, q: f32, p: Vec3) -> Vec3 {
        self.point + Quat::from_axis_angle(self.axis, q) * (p - self.point)
    }
}

/// Where the point `p` of the last link of a serial chain goes at joint angles `q`: the
/// product of exponentials, the joint nearest the base applied last.
pub(super) fn forward(chain: &[Screw], q: &[f32], p: Vec3) -> Vec3 {
    chain.iter().zip(q).rev().fold(p, |p, (s, &q)| s.apply(q, p))
}

/// The x in [lo, hi] where the monotone f crosses zero (bisection, 40 halvings).
pub(super) fn bisect(lo: f32, hi: f32, f: impl Fn(f32) -> f32) -> f32 {
    let (mut lo, mut hi) = (lo, hi);
    let rising = f(hi) > f(lo);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == rising {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_kinematics_of_a_planar_two_link_arm() {
        // two unit links along +x, joints about +z at x = 0 and x = 1
        let chain = [Screw { point: Vec3::ZERO, axis: Vec3::Z }, Screw { point: Vec3::X, axis: Vec3::Z }];
        let tip = forward(&chain, &[std::f32::consts::FRAC_PI_2, std::f32::consts::FRAC_PI_2], Vec3::new(2.0, 0.0, 0.0));
        assert!((tip - Vec3::new(-1.0, 1.0, 0.0)).length() < 1e-6, "{tip:?}");
    }

    #[test]
    fn bisect_finds_the_root_either_way() {
        assert!((bisect(0.0, 2.0, |x| x * x - 2.0) - 2f32.sqrt()).abs() < 1e-6);
        assert!((bisect(0.0, 2.0, |x| 2.0 - x * x) - 2f32.sqrt()).abs() < 1e-6);
    }
}
