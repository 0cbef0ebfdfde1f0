//! Contact geometry of one pair of shapes: the shape x shape dispatch.
//!
//! Fast paths we own for the pairs a pile is made of (sphere-sphere, sphere-box, and a
//! half-space against a sphere, box, capsule, cylinder, cone or ellipsoid); the ellipsoid against anything by
//! GJK/EPA on its support map, the normal refined against other shapes than ellipsoids (one
//! point: a smooth surface touches at one point); everything
//! else through parry3d's manifold generators, which clip polygonal features so flat faces
//! rest on flat faces with several points.
//!
//! The result is in the world frame, oriented from a to b, with up to 16 raw points; the
//! narrow phase reduces them to a manifold of at most four.

use glam::{Quat, Vec3};
use parry3d::math::Pose;
use parry3d::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};

use crate::model::{Shape, ShapeKind};

pub const MAX_RAW_POINTS: usize = 16;

#[derive(Copy, Clone, Debug, Default)]
pub struct RawPoint {
    /// point on a, world [m]
    pub on_a: Vec3,
    /// point on b, world [m]
    pub on_b: Vec3,
    /// signed distance along the normal [m]
    pub separation: f32,
    pub id: u64,
}

#[derive(Clone, Debug)]
pub struct RawContact {
    /// unit normal from a to b, world
    pub normal: Vec3,
    pub count: usize,
    pub points: [RawPoint; MAX_RAW_POINTS],
}

impl Default for RawContact {
    fn default() -> Self {
        RawContact { normal: Vec3::Z, count: 0, points: [RawPoint::default(); MAX_RAW_POINTS] }
    }
}

impl RawContact {
    fn clear(&mut self) {
        self.count = 0;
    }
    fn push(&mut self, on_a: Vec3, on_b: Vec3, separation: f32, id: u64) {
        if self.count < MAX_RAW_POINTS {
            self.points[self.count] = RawPoint { on_a, on_b, separation, id };
            self.count += 1;
        }
    }
    fn flip(&mut self) {
        self.normal = -self.normal;
        for p in &mut self.points[..self.count] {
            std::mem::swap(&mut p.on_a, &mut p.on_b);
            p.id = (p.id << 32) | (p.id >> 32);
        }
    }
}

/// A shape placed in the world: the shape frame's pose.
#[derive(Copy, Clone)]
pub struct Placed<'a> {
    pub shape: &'a Shape,
    pub position: Vec3,
    pub rotation: Quat,
}

/// Reusable scratch for parry's generators: only its allocation is reused, never its contents.
#[derive(Default)]
pub struct PairScratch {
    manifold: ContactManifold<(), ()>,
}

/// Contact between a and b within `prediction` [m]; `out.count == 0` when farther apart.
pub fn collide(a: Placed, b: Placed, prediction: f32, scratch: &mut PairScratch, out: &mut RawContact) {
    out.clear();
    use ShapeKind::*;
    // order the pair so each fast path sees its shapes in one order, then flip back
    let flip = match (a.shape.kind, b.shape.kind) {
        (Box, Sphere) | (Sphere | Box | Capsule | Cylinder | Cone | Ellipsoid, HalfSpace) => true,
        (HalfSpace | Ellipsoid, _) => false,
        (_, Ellipsoid) => true,
        _ => false,
    };
    let (a, b) = if flip { (b, a) } else { (a, b) };
    match (a.shape.kind, b.shape.kind) {
        (Sphere, Sphere) => sphere_sphere(a, b, prediction, out),
        (Sphere, Box) => sphere_box(a, b, prediction, out),
        (HalfSpace, Sphere) => halfspace_sphere(a, b, prediction, out),
        (HalfSpace, Box) => halfspace_box(a, b, prediction, out),
        (HalfSpace, Capsule) => halfspace_capsule(a, b, prediction, out),
        (HalfSpace, Cylinder) => halfspace_round_cap(a, b, prediction, Caps::Two, out),
        (HalfSpace, Cone) => halfspace_round_cap(a, b, prediction, Caps::BaseAndApex, out),
        (HalfSpace, Ellipsoid) => halfspace_ellipsoid(a, b, prediction, out),
        (Ellipsoid, _) => ellipsoid_convex(a, b, prediction, out),
        _ => with_parry(a, b, prediction, scratch, out),
    }
    if flip {
        out.flip();
    }
}

fn radius(p: &Placed) -> f32 {
    match p.shape.def {
        crate::model::ShapeDef::Sphere { radius } | crate::model::ShapeDef::Capsule { radius, .. } => radius,
        _ => 0.0,
    }
}

fn sphere_sphere(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let (ra, rb) = (radius(&a), radius(&b));
    let d = b.position - a.position;
    let dist = d.length();
    let separation = dist - ra - rb;
    if separation > prediction {
        return;
    }
    let n = if dist > 1e-9 { d / dist } else { Vec3::Z };
    out.normal = n;
    out.push(a.position + ra * n, b.position - rb * n, separation, 0);
}

fn sphere_box(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let r = radius(&a);
    let h = b.shape.local_half_extents;
    let inv = b.rotation.inverse();
    let c = inv * (a.position - b.position);
    let closest = c.clamp(-h, h);
    let (n_local, on_box, separation) = if closest != c {
        // centre outside the box: nearest surface point
        let d = c - closest;
        let dist = d.length();
        (d / dist, closest, dist - r)
    } else {
        // centre inside: push out through the nearest face
        let gap = h - c.abs();
        let axis = if gap.x < gap.y && gap.x < gap.z {
            0
        } else if gap.y < gap.z {
            1
        } else {
            2
        };
        let mut n = Vec3::ZERO;
        n[axis] = if c[axis] >= 0.0 { 1.0 } else { -1.0 };
        let mut p = c;
        p[axis] = h[axis] * n[axis];
        (n, p, -gap[axis] - r)
    };
    if separation > prediction {
        return;
    }
    // normal from the sphere (a) to the box (b)
    let n = -(b.rotation * n_local);
    let on_b = b.position + b.rotation * on_box;
    out.normal = n;
    out.push(a.position + r * n, on_b, separation, 0);
}

fn plane(p: &Placed) -> (Vec3, f32) {
    let n = p.rotation * Vec3::Z;
    (n, n.dot(p.position))
}

fn halfspace_sphere(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let (n, offset) = plane(&a);
    let r = radius(&b);
    let separation = n.dot(b.position) - offset - r;
    if separation > prediction {
        return;
    }
    out.normal = n;
    let on_b = b.position - r * n;
    out.push(on_b - separation * n, on_b, separation, 0);
}

/// Adds `on_b`, a point of b against the plane (`n`, `offset`), with its foot on the plane as
/// a's point, where it lies within `prediction` of the plane.
fn push_against_plane(out: &mut RawContact, (n, offset): (Vec3, f32), on_b: Vec3, prediction: f32, id: u64) {
    let separation = n.dot(on_b) - offset;
    if separation <= prediction {
        out.push(on_b - separation * n, on_b, separation, id);
    }
}

fn halfspace_box(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let plane = plane(&a);
    let h = b.shape.local_half_extents;
    out.normal = plane.0;
    for k in 0..8u64 {
        let corner = Vec3::new(if k & 1 == 0 { -h.x } else { h.x }, if k & 2 == 0 { -h.y } else { h.y }, if k & 4 == 0 { -h.z } else { h.z });
        push_against_plane(out, plane, b.position + b.rotation * corner, prediction, k);
    }
}

fn halfspace_capsule(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let plane = plane(&a);
    let r = radius(&b);
    let axis = b.rotation * Vec3::new(0.0, 0.0, b.shape.local_half_extents.z - r);
    out.normal = plane.0;
    for (k, end) in [b.position - axis, b.position + axis].into_iter().enumerate() {
        push_against_plane(out, plane, end - r * plane.0, prediction, k as u64);
    }
}

/// The ends of a shape with a round cap: a cylinder has a rim at either end, a cone a rim at
/// its base (local z = -half height) and its apex at +half height.
#[derive(Copy, Clone, PartialEq)]
enum Caps {
    Two,
    BaseAndApex,
}

/// Below this length of the plane normal's part across the axis (in the shape frame) a cap
/// counts as lying flat and its rim points are taken at fixed directions [sine of the tilt].
const FLAT_CAP: f32 = 0.005;

/// A half-space against a cylinder or cone, exactly: the deepest point of a round cap is on
/// its rim, straight down the cap's slope (`down`). Each rim contributes that point and three
/// more a quarter turn apart, so a cylinder lying on its side touches at the two ends of its
/// lowest line (a symmetric line contact) and a cap resting flat on four points of its rim.
/// A cap within `FLAT_CAP` of flat takes those four at the shape frame's fixed x and y
/// instead of turning them with `down`, whose direction is noise there, so a standing cylinder
/// keeps the same points (and their warm-started impulses) from step to step; the depth is
/// then short of the exact one by at most r FLAT_CAP (1 - cos 45 deg), 0.02 mm for r = 15 mm.
/// Elsewhere these are the points parry3d's manifold generator finds, to within rounding, at
/// a fraction of its cost: the ground is every pile's most common partner.
fn halfspace_round_cap(a: Placed, b: Placed, prediction: f32, caps: Caps, out: &mut RawContact) {
    let plane = plane(&a);
    let (r, hh) = (b.shape.local_half_extents.x, b.shape.local_half_extents.z);
    let n_local = b.rotation.inverse() * plane.0;
    let across = Vec3::new(n_local.x, n_local.y, 0.0);
    let tilt = across.length();
    // the rim's four points a quarter turn apart: from the one farthest down the plane's
    // normal (ids 0-3), or at the fixed axes where the cap lies flat (ids 4-7)
    let (quarters, first) = if tilt < FLAT_CAP {
        ([Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y], 4)
    } else {
        let down = -across / tilt;
        let side = Vec3::Z.cross(down);
        ([down, side, -down, -side], 0)
    };
    out.normal = plane.0;
    let rims: &[f32] = match caps {
        Caps::Two => &[-hh, hh],
        Caps::BaseAndApex => &[-hh],
    };
    for (cap, &z) in rims.iter().enumerate() {
        for (k, dir) in quarters.into_iter().enumerate() {
            let local = Vec3::new(0.0, 0.0, z) + r * dir;
            push_against_plane(out, plane, b.position + b.rotation * local, prediction, 8 * cap as u64 + first + k as u64);
        }
    }
    if caps == Caps::BaseAndApex {
        push_against_plane(out, plane, b.position + b.rotation * Vec3::new(0.0, 0.0, hh), prediction, 16);
    }
}

fn halfspace_ellipsoid(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let (n, offset) = plane(&a);
    let on_b = ellipsoid_support(&b, -n);
    let separation = n.dot(on_b) - offset;
    if separation > prediction {
        return;
    }
    out.normal = n;
    out.push(on_b - separation * n, on_b, separation, 0);
}

/// The point of ellipsoid `p` furthest along the world direction `d`, world [m].
fn ellipsoid_support(p: &Placed, d: Vec3) -> Vec3 {
    let e = p.shape.ellipsoid.as_ref().expect("ellipsoid shape");
    p.position + p.rotation * e.support(p.rotation.inverse() * d)
}

fn ellipsoid_convex(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    use parry3d::query::details::contact_support_map_support_map as epa;
    let ea = a.shape.ellipsoid.as_ref().expect("ellipsoid shape");
    let pose_a = a.shape.parry_pose(a.position, a.rotation);
    let pose_b = b.shape.parry_pose(b.position, b.rotation);
    let pos12 = pose_a.inv_mul(&pose_b);
    let support_map = b.shape.parry.as_ref().and_then(|shape| shape.as_support_map());
    let (normal, on_a, on_b, dist) = match (&b.shape.ellipsoid, support_map) {
        // two smooth ellipsoids are left to EPA: refining their pairs too made ellipsoid piles
        // 2.3 times dearer
        (Some(eb), _) => {
            let Some(c) = epa(&pos12, ea, eb, prediction) else { return };
            (pose_a.rotation * c.normal1, pose_a * c.point1, pose_b * c.point2, c.dist)
        }
        (None, Some(sb)) => {
            let Some(c) = epa(&pos12, ea, sb, prediction) else { return };
            let support_b = |d: Vec3| pose_b * sb.local_support_point(pose_b.rotation.inverse() * d);
            let (n, on_a, dist) = deepest_direction(|d| ellipsoid_support(&a, d), support_b, pose_a.rotation * c.normal1);
            (n, on_a, on_a + dist * n, dist)
        }
        (None, None) => return,
    };
    if dist <= prediction {
        out.normal = normal;
        out.push(on_a, on_b, dist, 0);
    }
}

/// The contact normal of a smooth body a against a convex body b, refined from EPA's estimate
/// `n0`: the direction that maximises the separation along it, s(n) = n . (b's furthest point
/// along -n - a's furthest point along n) (the distance when apart, minus the depth when
/// overlapping). EPA's normal is now and then far off: an ellipsoid (radii 20, 15, 10 mm)
/// resting 1-10 um deep in a box floor got normals 0.018 and 0.072 rad off the face's, along
/// which the two would overlap by 5 and 14 mm, and rocking on that floor its swing grew from
/// 1.30 to 1.49 rad/s over 4 s where on the exact plane it decays (`tests/round_shapes_rest.rs`).
/// A pattern search over the two tangent turns, from 0.02 rad down to 2e-5 (at most 64
/// rounds), accepts only gains in s, so it never does worse than EPA. Returns the normal, a's
/// point of contact and s there.
fn deepest_direction(support_a: impl Fn(Vec3) -> Vec3, support_b: impl Fn(Vec3) -> Vec3, n0: Vec3) -> (Vec3, Vec3, f32) {
    let separation = |n: Vec3| n.dot(support_b(-n) - support_a(n));
    let mut n = n0.normalize();
    let mut best = separation(n);
    let mut step = 0.02f32;
    // each round gains or halves the step: ten halvings and at most 54 gains of a step
    for _ in 0..64 {
        if step < 2e-5 {
            break;
        }
        let (t1, t2) = n.any_orthonormal_pair();
        // the best of the four turns (the first of equals), if it gains
        let better = [t1, -t1, t2, -t2]
            .into_iter()
            .map(|t| (n + step * t).normalize())
            .map(|m| (separation(m), m))
            .reduce(|top, x| if x.0 > top.0 { x } else { top })
            .filter(|&(s, _)| s > best);
        match better {
            Some((s, m)) => {
                best = s;
                n = m;
            }
            None => step *= 0.5,
        }
    }
    (n, support_a(n), best)
}

fn with_parry(a: Placed, b: Placed, prediction: f32, scratch: &mut PairScratch, out: &mut RawContact) {
    let (Some(sa), Some(sb)) = (&a.shape.parry, &b.shape.parry) else { return };
    let pose_a: Pose = a.shape.parry_pose(a.position, a.rotation);
    let pose_b: Pose = b.shape.parry_pose(b.position, b.rotation);
    let pos12 = pose_a.inv_mul(&pose_b);
    // parry seeds its search with the normal the manifold holds from the last call; left from
    // another pair, or another world stepped on this workspace, it would make the contact
    // depend on what was collided before, so every pair starts from none
    let manifold = &mut scratch.manifold;
    manifold.clear();
    manifold.local_n1 = Default::default();
    manifold.local_n2 = Default::default();
    let dispatcher = DefaultQueryDispatcher;
    if PersistentQueryDispatcher::<(), ()>::contact_manifold_convex_convex(&dispatcher, &pos12, sa.as_ref(), sb.as_ref(), None, None, prediction, manifold)
        .is_err()
    {
        return;
    }
    out.normal = pose_a.rotation * manifold.local_n1;
    for p in &manifold.points {
        if p.dist <= prediction {
            let id = ((p.fid1.0 as u64) << 32) | p.fid2.0 as u64;
            out.push(pose_a * p.local_p1, pose_b * p.local_p2, p.dist, id);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ShapeDef;

    fn halfspace() -> Shape {
        Shape::new(&ShapeDef::HalfSpace).unwrap()
    }

    /// Turns spread over the sphere of axes, from a fixed sequence.
    fn turns(count: usize) -> impl Iterator<Item = Quat> {
        (0..count).map(|k| {
            let t = k as f32 + 0.5;
            let axis = Vec3::new((t * 0.7548777).fract() - 0.5, (t * 0.5698403).fract() - 0.5, (t * 0.3176).fract() - 0.5).normalize();
            Quat::from_axis_angle(axis, 6.2831855 * (t * 0.618034).fract())
        })
    }

    fn on_ground(shape: &Shape, position: Vec3, rotation: Quat) -> RawContact {
        let ground = halfspace();
        let mut out = RawContact::default();
        let (a, b) = (Placed { shape: &ground, position: Vec3::ZERO, rotation: Quat::IDENTITY }, Placed { shape, position, rotation });
        collide(a, b, 0.01, &mut PairScratch::default(), &mut out);
        out
    }

    /// parry's exact signed distance between the ground and the shape
    fn parry_distance(shape: &Shape, position: Vec3, rotation: Quat) -> f32 {
        let ground = halfspace();
        let pose_a = ground.parry_pose(Vec3::ZERO, Quat::IDENTITY);
        let pose_b = shape.parry_pose(position, rotation);
        let c = parry3d::query::contact(&pose_a, ground.parry.as_deref().unwrap(), &pose_b, shape.parry.as_deref().unwrap(), 1.0).unwrap().unwrap();
        c.dist
    }

    #[test]
    fn cylinders_and_cones_on_the_ground_are_as_deep_as_parry_finds_them() {
        for def in [ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 }, ShapeDef::Cone { radius: 0.0175, half_height: 0.0175 }] {
            let shape = Shape::new(&def).unwrap();
            for (k, rotation) in turns(400).enumerate() {
                let position = Vec3::new(0.01, -0.02, 0.008 + 0.0001 * (k % 7) as f32);
                let expected = parry_distance(&shape, position, rotation);
                let out = on_ground(&shape, position, rotation);
                let deepest = out.points[..out.count].iter().map(|p| p.separation).fold(f32::INFINITY, f32::min);
                assert!(out.count > 0 && out.normal == Vec3::Z, "{def:?} turned {rotation:?}: no contact");
                // a cap lying flat gives its rim's fixed quarters, not its deepest point
                let tilt = (1.0 - (rotation * Vec3::Z).z.powi(2)).max(0.0).sqrt();
                let tolerance = if tilt < FLAT_CAP { 0.3 * shape.local_half_extents.x * FLAT_CAP } else { 2e-6 };
                assert!((deepest - expected).abs() < tolerance, "{def:?} turned {rotation:?}: deepest {deepest}, parry {expected}");
                for p in &out.points[..out.count] {
                    assert!((p.on_b.z - p.separation).abs() < 1e-6 && p.on_a.z.abs() < 1e-6, "{p:?}");
                }
            }
        }
    }

    #[test]
    fn a_lying_cylinder_touches_at_the_two_ends_of_its_lowest_line() {
        let shape = Shape::new(&ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 }).unwrap();
        for yaw in [0.0f32, 0.3, 1.2, 2.5] {
            let rotation = Quat::from_rotation_z(yaw) * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
            let centre = Vec3::new(0.02, 0.01, 0.015 - 0.0002);
            let out = on_ground(&shape, centre, rotation);
            assert_eq!(out.count, 2, "yaw {yaw}: {:?}", &out.points[..out.count]);
            let (p, q) = (out.points[0], out.points[1]);
            assert!((p.separation + 0.0002).abs() < 1e-6 && (q.separation + 0.0002).abs() < 1e-6, "{p:?} {q:?}");
            // symmetric about the centre, 60 mm apart along the axis
            let mid = 0.5 * (p.on_b + q.on_b);
            assert!((mid - (centre - Vec3::Z * 0.015)).length() < 1e-6, "{mid}");
            assert!(((p.on_b - q.on_b).length() - 0.06).abs() < 1e-6);
        }
    }

    #[test]
    fn a_standing_cylinder_and_a_cone_on_its_base_rest_on_four_points_of_the_rim() {
        for (def, below) in [(ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 }, 0.03), (ShapeDef::Cone { radius: 0.0175, half_height: 0.0175 }, 0.0175)]
        {
            let shape = Shape::new(&def).unwrap();
            // nearly upright: the points stay where they were
            for tilt in [0.0f32, 0.001, -0.002] {
                let (position, rotation) = (Vec3::new(0.0, 0.0, below - 0.0001), Quat::from_rotation_x(tilt));
                let out = on_ground(&shape, position, rotation);
                assert_eq!(out.count, 4, "{def:?} tilted {tilt}");
                let ids: Vec<u64> = out.points[..4].iter().map(|p| p.id).collect();
                assert_eq!(ids, [4, 5, 6, 7], "{def:?} tilted {tilt}");
                for p in &out.points[..4] {
                    let local = rotation.inverse() * (p.on_b - position);
                    assert!((local.truncate().length() - shape.local_half_extents.x).abs() < 1e-6 && (local.z + below).abs() < 1e-6, "{p:?}");
                    assert!((p.separation + 0.0001).abs() < 0.0176 * tilt.abs() + 1e-6, "{p:?}");
                }
            }
        }
    }

    #[test]
    fn a_cone_on_its_side_touches_along_its_slant_from_apex_to_rim() {
        let (r, hh) = (0.0175f32, 0.0175f32);
        let shape = Shape::new(&ShapeDef::Cone { radius: r, half_height: hh }).unwrap();
        // the axis tilted so the slant line from the apex to the base's rim lies flat
        let lean = (r / (2.0 * hh)).atan();
        let rotation = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2 + lean);
        let out = on_ground(&shape, Vec3::ZERO, rotation);
        let apex = rotation * Vec3::new(0.0, 0.0, hh);
        let rim = out.points[..out.count].iter().find(|p| p.id == 0).expect("the base's lowest rim point");
        let tip = out.points[..out.count].iter().find(|p| p.id == 16).expect("the apex");
        assert!((rim.separation - tip.separation).abs() < 1e-6, "{rim:?} {tip:?}");
        assert!((tip.on_b - apex).length() < 1e-6);
        assert!(((rim.on_b - tip.on_b).length() - (r * r + 4.0 * hh * hh).sqrt()).abs() < 1e-6);
    }
}
