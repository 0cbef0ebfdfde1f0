//! Shape geometry the scene builders need and the engine does not give: exact support
//! distances (how far a rotated shape reaches along a direction), exact bounding boxes, and
//! the natural resting pose of an object on a floor.
//!
//! The support function of a convex shape S in a direction d is h(d) = max over p in S of
//! d . p. For a shape frame rotated by R, h(d) = h_local(R^T d), and with l = R^T d:
//!
//! - sphere: r |l|; box: |l| . half_extents; ellipsoid: |radii * l|;
//! - cylinder: hh |l_z| + r sqrt(l_x^2 + l_y^2) (the rim furthest along d);
//! - cone (base circle at z = -hh, apex at +hh): max(hh l_z, -hh l_z + r sqrt(l_x^2 + l_y^2));
//! - capsule: hh |l_z| + r |l|.
//!
//! The box of a shape at rotation R is [-h(-e_i), h(e_i)] per world axis e_i; unlike the
//! engine's broad-phase bounds it is exact and not centred (a cone's apex and base differ).
//!
//! The natural rest: among a shape's candidate resting poses (a box on each of its three
//! face pairs; a cylinder standing or on its side; a cone on its base or on its side; an
//! ellipsoid or capsule on each axis) the one whose centre of mass is lowest, which is where
//! a tossed object most likely ends. Ties go to the first candidate, so cubes and the
//! D30 H30 cylinder stand upright. The result for each catalogue object:
//! cuboids lie on their largest face, `cylin_l_r` (D26 H63) lies on its side, the other
//! cylinders stand, the thin cones lie on their side (a cone lies when sin(half angle) < 1/3,
//! which `cone_s_r`, D40 H56, does not), ellipsoids and the capsule lie with their long axis
//! horizontal.

use std::f32::consts::FRAC_PI_2;

use engine::model::Shape;
use engine::{Quat, ShapeDef, Vec3};

/// h(d): how far the shape, its frame at the origin and rotated by `rotation`, reaches along
/// the world direction `dir` (not necessarily unit; the result scales with |dir|) [m].
pub fn support(shape: &ShapeDef, rotation: Quat, dir: Vec3) -> f32 {
    let l = rotation.inverse() * dir;
    let radial = || (l.x * l.x + l.y * l.y).sqrt();
    match shape {
        ShapeDef::Sphere { radius } => radius * l.length(),
        ShapeDef::Box { half_extents } => l.abs().dot(*half_extents),
        ShapeDef::Cylinder { radius, half_height } => half_height * l.z.abs() + radius * radial(),
        ShapeDef::Cone { radius, half_height } => (half_height * l.z).max(-half_height * l.z + radius * radial()),
        ShapeDef::Capsule { radius, half_height } => half_height * l.z.abs() + radius * l.length(),
        ShapeDef::Ellipsoid { radii } => (*radii * l).length(),
        ShapeDef::Convex { points } => points.iter().map(|p| p.dot(l)).fold(f32::NEG_INFINITY, f32::max),
        ShapeDef::HalfSpace => f32::INFINITY,
    }
}

/// The exact world-axis box of the shape at `rotation`, relative to its frame origin: (lower,
/// upper) corners [m].
pub fn bounds(shape: &ShapeDef, rotation: Quat) -> (Vec3, Vec3) {
    let lower = Vec3::new(-support(shape, rotation, -Vec3::X), -support(shape, rotation, -Vec3::Y), -support(shape, rotation, -Vec3::Z));
    let upper = Vec3::new(support(shape, rotation, Vec3::X), support(shape, rotation, Vec3::Y), support(shape, rotation, Vec3::Z));
    (lower, upper)
}

/// A resting pose on a horizontal floor.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Rest {
    /// the shape frame's rotation (before any turn about the vertical)
    pub rotation: Quat,
    /// height of the shape frame's origin above the floor [m]
    pub origin_height: f32,
    /// height of the centre of mass above the floor [m]
    pub com_height: f32,
}

/// The candidate resting rotations of a shape, flat faces first.
pub fn rest_candidates(shape: &ShapeDef) -> Vec<Quat> {
    let on_x = Quat::from_rotation_y(FRAC_PI_2);
    let on_y = Quat::from_rotation_x(FRAC_PI_2);
    match shape {
        ShapeDef::Sphere { .. } | ShapeDef::Convex { .. } | ShapeDef::HalfSpace => vec![Quat::IDENTITY],
        ShapeDef::Box { .. } | ShapeDef::Ellipsoid { .. } => vec![Quat::IDENTITY, on_y, on_x],
        ShapeDef::Cylinder { .. } | ShapeDef::Capsule { .. } => vec![Quat::IDENTITY, on_y],
        ShapeDef::Cone { radius, half_height } => {
            // on its side a generatrix lies on the floor: the axis tips by 90 degrees plus the
            // half angle, apex down towards the floor line
            let half_angle = (radius / (2.0 * half_height)).atan();
            vec![Quat::IDENTITY, Quat::from_rotation_x(-(FRAC_PI_2 + half_angle))]
        }
    }
}

/// The natural rest by the rule at the top of this file.
pub fn natural_rest(shape: &ShapeDef) -> Rest {
    let local_com = Shape::new(shape).map(|s| s.local_com).unwrap_or(Vec3::ZERO);
    let mut best: Option<Rest> = None;
    for rotation in rest_candidates(shape) {
        let origin_height = support(shape, rotation, -Vec3::Z);
        let com_height = origin_height + (rotation * local_com).z;
        // a candidate must be lower by more than rounding to replace an earlier one
        if best.is_none_or(|b| com_height < b.com_height - 1e-6) {
            best = Some(Rest { rotation, origin_height, com_height });
        }
    }
    best.expect("every shape has a candidate")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_bounds_are_not_centred() {
        let cone = ShapeDef::Cone { radius: 0.01, half_height: 0.02 };
        let (lo, hi) = bounds(&cone, Quat::IDENTITY);
        assert!((lo - Vec3::new(-0.01, -0.01, -0.02)).length() < 1e-7);
        assert!((hi - Vec3::new(0.01, 0.01, 0.02)).length() < 1e-7);
        // apex down
        let (lo, hi) = bounds(&cone, Quat::from_rotation_x(std::f32::consts::PI));
        assert!((lo.z + 0.02).abs() < 1e-6 && (hi.z - 0.02).abs() < 1e-6);
    }

    #[test]
    fn support_of_a_turned_box_is_its_half_diagonal() {
        let b = ShapeDef::Box { half_extents: Vec3::new(0.02, 0.01, 0.005) };
        let q = Quat::from_rotation_z(std::f32::consts::FRAC_PI_4);
        let h = support(&b, q, Vec3::X);
        assert!((h - (0.02 + 0.01) * std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-6);
    }

    #[test]
    fn a_lying_cone_touches_the_floor_along_a_line() {
        let (r, hh) = (0.005, 0.015);
        let cone = ShapeDef::Cone { radius: r, half_height: hh };
        let rest = natural_rest(&cone);
        assert_ne!(rest.rotation, Quat::IDENTITY, "a thin cone lies on its side");
        // apex and the lowest base rim point are both on the floor
        let apex = rest.rotation * Vec3::new(0.0, 0.0, hh);
        assert!((apex.z + rest.origin_height).abs() < 1e-6);
        // centre of mass at 3/4 H sin(half angle) above the floor
        let alpha = (r / (2.0 * hh)).atan();
        assert!((rest.com_height - 0.75 * 2.0 * hh * alpha.sin()).abs() < 1e-6);
    }

    #[test]
    fn natural_rests_pick_the_lowest_centre_of_mass() {
        let tall = ShapeDef::Cylinder { radius: 0.013, half_height: 0.0315 };
        assert!((natural_rest(&tall).com_height - 0.013).abs() < 1e-6, "lies on its side");
        let squat = ShapeDef::Cylinder { radius: 0.018, half_height: 0.015 };
        assert_eq!(natural_rest(&squat).rotation, Quat::IDENTITY);
        let plate = ShapeDef::Box { half_extents: Vec3::new(0.015, 0.005, 0.015) };
        assert!((natural_rest(&plate).origin_height - 0.005).abs() < 1e-6, "a plate lies flat");
        let spheroid = ShapeDef::Ellipsoid { radii: Vec3::new(0.01, 0.01, 0.015) };
        assert!((natural_rest(&spheroid).origin_height - 0.01).abs() < 1e-6);
    }
}
