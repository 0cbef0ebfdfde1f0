//! Exact ray casts against the axisymmetric shapes, in the shape's own frame (axis z, the
//! frame at the middle of the axis), for the camera. parry3d casts cylinders, cones and
//! capsules through its generic support-map routine, which in 0.31 can report hits well
//! outside the shape near its silhouette (a ray passing 6 mm from a 35 mm cylinder "hit" it);
//! these closed forms cannot. Boxes, spheres and convex hulls still go to parry3d (its box
//! and sphere casts are closed forms too), ellipsoids to `Ellipsoid::cast_ray`.
//!
//! Each function returns the smallest t in [0, max_t] with `origin + t dir` on the surface, 0
//! when the origin is inside (a solid cast), and nothing when the ray misses. Lateral surfaces
//! are quadrics in t; caps are planes; every root is kept only if it lies on the finite part of
//! its surface.
//!
//! Precision: a camera 0.6 m from a 1 cm shape makes the quadric's coefficients large and its
//! discriminant small, and f32 loses digits to cancellation. `cast` therefore first moves the
//! ray's origin forward to two bounding radii before the ray's closest approach to the shape
//! (still outside it, so nothing is skipped), solves there, and adds the distance back.

use engine::{ShapeDef, Vec3};

/// A closed-form cast: (radius, half height, origin, dir, max_t) to the hit's t.
type Cast = fn(f32, f32, Vec3, Vec3, f32) -> Option<f32>;

/// The cast of a cylinder, cone or capsule (`None` for any other shape), with the origin moved
/// up close first (see the top of this file).
pub fn cast(shape: &ShapeDef, origin: Vec3, dir: Vec3, max_t: f32) -> Option<f32> {
    let (f, radius, half_height): (Cast, f32, f32) = match *shape {
        ShapeDef::Cylinder { radius, half_height } => (cylinder, radius, half_height),
        ShapeDef::Cone { radius, half_height } => (cone, radius, half_height),
        ShapeDef::Capsule { radius, half_height } => (capsule, radius, half_height),
        _ => return None,
    };
    let bound = (radius * radius + half_height * half_height).sqrt() + radius;
    let dd = dir.length_squared();
    let closest = -origin.dot(dir) / dd;
    let t0 = (closest - 2.0 * bound / dd.sqrt()).max(0.0);
    f(radius, half_height, origin + t0 * dir, dir, max_t - t0).map(|t| t + t0)
}

/// Smallest admissible root of a t^2 + 2 b t + c = 0 for which `keep(t)` holds.
fn quadric(a: f32, b: f32, c: f32, keep: impl Fn(f32) -> bool) -> Option<f32> {
    if a.abs() < 1e-12 {
        // linear: 2 b t + c = 0
        if b.abs() < 1e-20 {
            return None;
        }
        let t = -c / (2.0 * b);
        return (t >= 0.0 && keep(t)).then_some(t);
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = ((-b - s) / a, (-b + s) / a);
    let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
    [t0, t1].into_iter().find(|&t| t >= 0.0 && keep(t))
}

/// The nearest of two optional hits.
fn nearer(a: Option<f32>, b: Option<f32>) -> Option<f32> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// Hit of the disc of `radius` at height `z` (normal along z).
fn disc(origin: Vec3, dir: Vec3, z: f32, radius: f32) -> Option<f32> {
    if dir.z.abs() < 1e-12 {
        return None;
    }
    let t = (z - origin.z) / dir.z;
    let p = origin + t * dir;
    (t >= 0.0 && p.x * p.x + p.y * p.y <= radius * radius).then_some(t)
}

/// A solid cylinder of `radius` from z = -half_height to +half_height.
pub fn cylinder(radius: f32, half_height: f32, origin: Vec3, dir: Vec3, max_t: f32) -> Option<f32> {
    let (o, d) = (origin, dir);
    if o.x * o.x + o.y * o.y <= radius * radius && o.z.abs() <= half_height {
        return Some(0.0);
    }
    let side = quadric(d.x * d.x + d.y * d.y, o.x * d.x + o.y * d.y, o.x * o.x + o.y * o.y - radius * radius, |t| (o.z + t * d.z).abs() <= half_height);
    let caps = nearer(disc(o, d, half_height, radius), disc(o, d, -half_height, radius));
    nearer(side, caps).filter(|&t| t <= max_t)
}

/// A solid cone: base disc of `radius` at z = -half_height, apex at z = +half_height.
pub fn cone(radius: f32, half_height: f32, origin: Vec3, dir: Vec3, max_t: f32) -> Option<f32> {
    let (o, d, h) = (origin, dir, half_height);
    // radius at height z is k (h - z)
    let k = radius / (2.0 * h);
    let k2 = k * k;
    let inside = |p: Vec3| p.z >= -h && p.z <= h && p.x * p.x + p.y * p.y <= k2 * (h - p.z) * (h - p.z);
    if inside(o) {
        return Some(0.0);
    }
    let w = h - o.z;
    let lateral = quadric(d.x * d.x + d.y * d.y - k2 * d.z * d.z, o.x * d.x + o.y * d.y + k2 * w * d.z, o.x * o.x + o.y * o.y - k2 * w * w, |t| {
        let z = o.z + t * d.z;
        (-h..=h).contains(&z)
    });
    nearer(lateral, disc(o, d, -h, radius)).filter(|&t| t <= max_t)
}

/// A solid capsule: the points within `radius` of the segment z in [-half_height, half_height].
pub fn capsule(radius: f32, half_height: f32, origin: Vec3, dir: Vec3, max_t: f32) -> Option<f32> {
    let (o, d, h) = (origin, dir, half_height);
    let r2 = radius * radius;
    let axis_point = |p: Vec3| Vec3::new(0.0, 0.0, p.z.clamp(-h, h));
    if (o - axis_point(o)).length_squared() <= r2 {
        return Some(0.0);
    }
    let side = quadric(d.x * d.x + d.y * d.y, o.x * d.x + o.y * d.y, o.x * o.x + o.y * o.y - r2, |t| (o.z + t * d.z).abs() <= h);
    let ball = |centre: Vec3| {
        let oc = o - centre;
        quadric(d.dot(d), oc.dot(d), oc.dot(oc) - r2, |_| true)
    };
    let ends = nearer(ball(Vec3::new(0.0, 0.0, h)), ball(Vec3::new(0.0, 0.0, -h)));
    nearer(side, ends).filter(|&t| t <= max_t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_down_onto_each_top() {
        let down = -Vec3::Z;
        let o = Vec3::new(0.001, 0.002, 1.0);
        assert!((cylinder(0.01, 0.02, o, down, 10.0).unwrap() - 0.98).abs() < 1e-6);
        assert!((capsule(0.01, 0.02, Vec3::new(0.0, 0.0, 1.0), down, 10.0).unwrap() - 0.97).abs() < 1e-6);
        assert!((cone(0.01, 0.02, Vec3::new(0.0, 0.0, 1.0), down, 10.0).unwrap() - 0.98).abs() < 1e-6);
        // off the apex the cone is lower: at 2.5 mm out, a quarter of the way down its 40 mm
        let t = cone(0.01, 0.02, Vec3::new(0.0025, 0.0, 1.0), down, 10.0).unwrap();
        assert!((t - 0.99).abs() < 1e-6, "{t}");
    }

    #[test]
    fn sideways_onto_the_lateral_surfaces() {
        let o = Vec3::new(-1.0, 0.0, 0.0);
        let (cyl, con, cap) = (
            ShapeDef::Cylinder { radius: 0.01, half_height: 0.02 },
            ShapeDef::Cone { radius: 0.01, half_height: 0.02 },
            ShapeDef::Capsule { radius: 0.01, half_height: 0.02 },
        );
        assert!((cast(&cyl, o, Vec3::X, 10.0).unwrap() - 0.99).abs() < 1e-6);
        assert!((cast(&cap, o, Vec3::X, 10.0).unwrap() - 0.99).abs() < 1e-6);
        // the cone at its mid-height has half its base radius
        assert!((cast(&con, o, Vec3::X, 10.0).unwrap() - 0.995).abs() < 1e-6);
        // without moving the origin up, f32 cancellation costs about a micrometre here
        assert!((cone(0.01, 0.02, o, Vec3::X, 10.0).unwrap() - 0.995).abs() < 1e-5);
        assert_eq!(cast(&ShapeDef::Sphere { radius: 0.01 }, o, Vec3::X, 10.0), None);
        // from below, onto the base
        assert!((cone(0.01, 0.02, Vec3::new(0.0, 0.0, -1.0), Vec3::Z, 10.0).unwrap() - 0.98).abs() < 1e-6);
    }

    #[test]
    fn near_misses_miss() {
        // a ray 6 mm clear of a 17.5 mm cylinder's rim (the parry3d false hit this file avoids)
        let o = Vec3::new(0.0236, -0.5, 0.0);
        assert_eq!(cylinder(0.0175, 0.0175, o, Vec3::Y, 10.0), None);
        assert_eq!(cone(0.0175, 0.0175, o, Vec3::Y, 10.0), None);
        assert_eq!(capsule(0.0175, 0.0175, o, Vec3::Y, 10.0), None);
        // beyond max_t
        assert_eq!(cylinder(0.01, 0.02, Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, 0.5), None);
        // inside
        assert_eq!(capsule(0.01, 0.02, Vec3::ZERO, Vec3::X, 1.0), Some(0.0));
    }

    #[test]
    fn hits_lie_on_the_surface_and_nothing_before_them_is_inside() {
        // random rays at the three shapes; check each hit against the inside tests
        let mut rng = crate::rng::Rng::new(7);
        let (r, h) = (0.012f32, 0.02f32);
        let inside_cyl = |p: Vec3| p.x * p.x + p.y * p.y <= r * r && p.z.abs() <= h;
        let inside_cone = |p: Vec3| p.z.abs() <= h && (p.x * p.x + p.y * p.y).sqrt() <= r * (h - p.z) / (2.0 * h);
        let inside_caps = |p: Vec3| (p - Vec3::new(0.0, 0.0, p.z.clamp(-h, h))).length() <= r;
        let shapes: [(Cast, &dyn Fn(Vec3) -> bool); 3] = [(cylinder, &inside_cyl), (cone, &inside_cone), (capsule, &inside_caps)];
        let (mut hits, mut grazing) = ([0; 3], [0; 3]);
        for _ in 0..3000 {
            let o = Vec3::new(rng.range_f32(-0.1, 0.1), rng.range_f32(-0.1, 0.1), rng.range_f32(-0.1, 0.1));
            if o.length() < 0.05 {
                continue;
            }
            let target = Vec3::new(rng.range_f32(-0.02, 0.02), rng.range_f32(-0.02, 0.02), rng.range_f32(-0.03, 0.03));
            let d = (target - o).normalize();
            for (k, (cast, inside)) in shapes.iter().enumerate() {
                let hit = cast(r, h, o, d, 1.0);
                // sample the ray up to the hit (or its whole length on a miss): never inside
                let end = hit.unwrap_or(0.25);
                for i in 0..200 {
                    let t = end * i as f32 / 200.0 * 0.999;
                    assert!(!inside(o + t * d), "shape {k}: inside before the hit at t {t} (hit {hit:?})");
                }
                if let Some(t) = hit {
                    hits[k] += 1;
                    // just past the hit is inside, except for rays that graze an edge
                    if !inside(o + (t + 1e-4) * d) {
                        grazing[k] += 1;
                    }
                }
            }
        }
        assert!(hits.iter().all(|&n| n > 300), "{hits:?}");
        assert!(hits.iter().zip(&grazing).all(|(&n, &g)| g * 100 <= n), "hits {hits:?}, not entering {grazing:?}");
    }
}
