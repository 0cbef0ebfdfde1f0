//! Contact geometry of one pair of shapes: the shape x shape dispatch.
//!
//! Fast paths we own for the pairs a pile is made of (sphere-sphere, sphere-box, and a
//! half-space against a sphere, box, capsule or ellipsoid); the ellipsoid against anything by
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
        (Box, Sphere) | (Sphere | Box | Capsule | Ellipsoid, HalfSpace) => true,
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

fn halfspace_box(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let (n, offset) = plane(&a);
    let h = b.shape.local_half_extents;
    out.normal = n;
    for k in 0..8u64 {
        let corner = Vec3::new(if k & 1 == 0 { -h.x } else { h.x }, if k & 2 == 0 { -h.y } else { h.y }, if k & 4 == 0 { -h.z } else { h.z });
        let on_b = b.position + b.rotation * corner;
        let separation = n.dot(on_b) - offset;
        if separation <= prediction {
            out.push(on_b - separation * n, on_b, separation, k);
        }
    }
}

fn halfspace_capsule(a: Placed, b: Placed, prediction: f32, out: &mut RawContact) {
    let (n, offset) = plane(&a);
    let r = radius(&b);
    let axis = b.rotation * Vec3::new(0.0, 0.0, b.shape.local_half_extents.z - r);
    out.normal = n;
    for (k, end) in [b.position - axis, b.position + axis].into_iter().enumerate() {
        let on_b = end - r * n;
        let separation = n.dot(on_b) - offset;
        if separation <= prediction {
            out.push(on_b - separation * n, on_b, separation, k as u64);
        }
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
