//! Narrow phase: contact manifolds for the broad phase's pairs, merged with the cache so that
//! pairs of sleeping bodies keep their manifolds untouched and every new point inherits the
//! impulses of the point with the same features last step.

use glam::{Quat, Vec3};

use super::broad::{is_active, BroadPhase};
use super::manifold::{ContactPoint, Manifold, MAX_MANIFOLD_POINTS};
use super::pair::{collide, PairScratch, Placed, RawContact, RawPoint};
use crate::model::{Model, ShapeKind};
use crate::state::State;

#[derive(Default)]
pub struct NarrowPhase {
    pub broad: BroadPhase,
    /// speculative margin of each body this step [m]
    pub margin: Vec<f32>,
    scratch: PairScratch,
    raw: RawContact,
    next: Vec<Manifold>,
}

impl NarrowPhase {
    /// Replaces `state.manifolds` with this step's manifolds.
    pub fn update(&mut self, model: &Model, state: &mut State) {
        let settings = &model.settings;
        let dt = settings.dt;
        // how far each body can travel in one step, plus half the fixed speculative distance
        self.margin.clear();
        for i in 0..model.body_count() {
            let reach = if is_active(model, state, i) {
                let r = model.body_shape[i].bounding_radius.min(1.0);
                (state.body_velocity[i].length() + state.body_angular_velocity[i].length() * r) * dt
            } else {
                0.0
            };
            self.margin.push(0.5 * settings.speculative_distance + reach);
        }
        self.broad.update(model, state, &self.margin);

        // merge the sorted candidate pairs with the sorted cache
        self.next.clear();
        let old = std::mem::take(&mut state.manifolds);
        let mut k = 0;
        let pairs = std::mem::take(&mut self.broad.pairs);
        for &(a, b) in &pairs {
            while k < old.len() && old[k].key() < (a, b) {
                self.keep_if_resting(model, state, &old[k]);
                k += 1;
            }
            let previous = (k < old.len() && old[k].key() == (a, b)).then(|| &old[k]);
            self.collide_pair(model, state, a as usize, b as usize, previous);
            if previous.is_some() {
                k += 1;
            }
        }
        while k < old.len() {
            self.keep_if_resting(model, state, &old[k]);
            k += 1;
        }
        self.broad.pairs = pairs;
        state.manifolds = std::mem::replace(&mut self.next, old);
    }

    /// A cached manifold whose bodies both rest keeps its points and impulses as they are.
    fn keep_if_resting(&mut self, model: &Model, state: &State, m: &Manifold) {
        if !is_active(model, state, m.a as usize) && !is_active(model, state, m.b as usize) {
            self.next.push(m.clone());
        }
    }

    fn collide_pair(&mut self, model: &Model, state: &State, a: usize, b: usize, previous: Option<&Manifold>) {
        let now = |i: usize| placed(model, i, state.body_center[i], state.body_rotation[i]);
        let prediction = self.margin[a] + self.margin[b];
        let (pa, pb) = (now(a), now(b));
        let inv_rot_a = pa.rotation.inverse();
        let relative_position = inv_rot_a * (pb.position - pa.position);
        let relative_rotation = inv_rot_a * pb.rotation;
        let rolling = rolls(model, a, b);
        if let Some(old) = previous {
            if old.point_count > 0
                && !rolling
                && old.relative_position.distance_squared(relative_position) < REUSE_DISTANCE * REUSE_DISTANCE
                && old.relative_rotation.dot(relative_rotation).abs() > REUSE_COS_HALF_ANGLE
            {
                self.reuse(state, &pa, &pb, old);
                return;
            }
        }
        // a rolling pair is collided half a step ahead (`Ahead`)
        let half = 0.5 * model.settings.dt;
        let ahead = rolling.then(|| [Ahead::of(state, a, half), Ahead::of(state, b, half)]);
        let (ca, cb, centre_a, centre_b) = match &ahead {
            Some([ha, hb]) => (placed(model, a, ha.center, ha.rotation), placed(model, b, hb.center, hb.rotation), ha.center, hb.center),
            None => (pa, pb, state.body_center[a], state.body_center[b]),
        };
        collide(ca, cb, prediction, &mut self.scratch, &mut self.raw);
        if self.raw.count == 0 {
            return;
        }
        let chosen = reduce(&self.raw);
        let material = model.combine_materials(model.body_material[a], model.body_material[b]);
        let mut manifold = Manifold {
            a: a as u32,
            b: b as u32,
            normal: self.raw.normal,
            friction: material.friction,
            restitution: material.restitution,
            rolling: material.rolling,
            stiffness: material.stiffness,
            rolling_impulse: Vec3::ZERO,
            point_count: chosen.len() as u8,
            point: [ContactPoint::default(); MAX_MANIFOLD_POINTS],
            local_normal: inv_rot_a * self.raw.normal,
            relative_position,
            relative_rotation,
        };
        let (inv_rot_a, inv_rot_b) = (ca.rotation.inverse(), cb.rotation.inverse());
        for (slot, raw) in manifold.point.iter_mut().zip(chosen.iter()) {
            let p: &RawPoint = &self.raw.points[*raw];
            // solve at the midpoint so both anchors see the same lever arm
            let at = 0.5 * (p.on_a + p.on_b);
            let (anchor_a, anchor_b) = (at - centre_a, at - centre_b);
            // found half a step ahead: carried back to the step's start along the pair's normal
            // velocity, as the solver's sub-step estimate expects
            let separation = match &ahead {
                Some([ha, hb]) => p.separation - half * (hb.point_velocity(anchor_b) - ha.point_velocity(anchor_a)).dot(self.raw.normal),
                None => p.separation,
            };
            *slot = ContactPoint {
                anchor_a,
                anchor_b,
                separation,
                normal_impulse: 0.0,
                tangent_impulse: Vec3::ZERO,
                local_a: inv_rot_a * (p.on_a - ca.position),
                local_b: inv_rot_b * (p.on_b - cb.position),
                id: p.id,
            };
        }
        if let Some(old) = previous {
            manifold.warm_start_from(old);
        }
        self.next.push(manifold);
    }

    /// Moves last step's manifold with its bodies: same points and impulses, new anchors and
    /// separations. Valid while the pair has hardly moved relative to when it was computed.
    fn reuse(&mut self, state: &State, pa: &Placed, pb: &Placed, old: &Manifold) {
        let (a, b) = (old.a as usize, old.b as usize);
        let mut m = old.clone();
        let normal = pa.rotation * m.local_normal;
        m.normal = normal;
        for p in m.points_mut() {
            let on_a = pa.position + pa.rotation * p.local_a;
            let on_b = pb.position + pb.rotation * p.local_b;
            p.separation = (on_b - on_a).dot(normal);
            let mid = 0.5 * (on_a + on_b);
            p.anchor_a = mid - state.body_center[a];
            p.anchor_b = mid - state.body_center[b];
        }
        self.next.push(m);
    }
}

/// Body `i`'s shape with its centre of mass at `center`, turned by `rotation`.
fn placed(model: &Model, i: usize, center: Vec3, rotation: Quat) -> Placed<'_> {
    Placed { shape: &model.body_shape[i], position: center - rotation * model.body_local_com[i], rotation }
}

/// Whether the pair rolls: its contact point moves over a curved surface as the bodies roll,
/// where a ball, capsule or ellipsoid takes part, or a cylinder or cone lies on the ground.
/// Such pairs are collided every step, half a step ahead (`Ahead`), never reused: a reused
/// manifold keeps its points fixed on both bodies, and on a rolling ball the kept point lags
/// behind the true one, below and behind the centre, and the normal force there spins the
/// ball up (a negative rolling resistance of up to `REUSE_DISTANCE`): a ball set rolling at
/// 1 cm/s on the ground sped up to 4.4 cm/s in 3 s, two balls pushed apart by a 0.1 mm
/// overlap to 4.5 cm/s, a lying cylinder at 1 cm/s to 3.8 cm/s in 4 s, and a woken pile of 30
/// balls never fell asleep (`tests/round_shapes_rest.rs`).
///
/// Other pairs of cylinders and cones keep the reuse: recomputed every step, parry's general
/// manifold jittered under the SoftHand-2's grip on a cylinder (its fingers never stalled),
/// and colliding cylinders and cones with one another every step as well made no pile sleep
/// sooner. Woken settled piles of 30 (seeds 1 to 3, 5 s, a temporary test), before and after
/// cylinders and cones on the ground rolled here: cylinders 28, 10 and 14 awake after 5 s
/// with kinetic energy 2.4-7.7e-6 J, then two piles asleep within 1 and 3 s and 5 awake in
/// the third at 2.5e-7 J; cones 23-26 awake at 5-12e-6 J, then 5-8 at 1.1-1.4e-8 J.
fn rolls(model: &Model, a: usize, b: usize) -> bool {
    let (ka, kb) = (model.body_shape[a].kind, model.body_shape[b].kind);
    let curved = |k: ShapeKind| matches!(k, ShapeKind::Sphere | ShapeKind::Capsule | ShapeKind::Ellipsoid);
    let round_side = |k: ShapeKind| matches!(k, ShapeKind::Cylinder | ShapeKind::Cone);
    let on_ground = |k: ShapeKind, other: ShapeKind| round_side(k) && other == ShapeKind::HalfSpace;
    curved(ka) || curved(kb) || on_ground(ka, kb) || on_ground(kb, ka)
}

/// A body half a step ahead, moved at the velocities it starts the step with: where a rolling
/// pair is collided. The solver keeps a point's lever arms fixed for a whole step, while on a
/// curved surface the true contact moves over the bodies as they roll: on a rocking ellipsoid
/// it runs ahead of where it was at the step's start, so levers taken there lag, make the
/// restoring torque too large while it swings back and too small while it swings out, and
/// feed the rocking with energy in proportion to the step (radii 20, 15, 10 mm rocking at 3
/// rad/s on the floor: +27 uJ in 5 s at dt = 2 ms, +4.6 at 1 ms, +1.4 at 0.5 ms). Levers
/// taken at the middle of the step are early for half of it and late for the other half, and
/// the gain cancels (`tests/round_shapes_rest.rs`).
struct Ahead {
    /// centre of mass [m]
    center: Vec3,
    rotation: Quat,
    velocity: Vec3,
    angular_velocity: Vec3,
}

impl Ahead {
    fn of(state: &State, i: usize, half: f32) -> Ahead {
        let (velocity, angular_velocity) = (state.body_velocity[i], state.body_angular_velocity[i]);
        Ahead {
            center: state.body_center[i] + half * velocity,
            rotation: Quat::from_scaled_axis(half * angular_velocity) * state.body_rotation[i],
            velocity,
            angular_velocity,
        }
    }

    /// velocity of the body's point at `r` from its centre [m/s]
    fn point_velocity(&self, r: Vec3) -> Vec3 {
        self.velocity + self.angular_velocity.cross(r)
    }
}

/// A manifold is reused while b has moved less than this relative to a since its geometry was
/// computed [m] ...
const REUSE_DISTANCE: f32 = 1e-4;
/// ... and turned by less than 0.005 rad (cosine of the half angle).
const REUSE_COS_HALF_ANGLE: f32 = 0.999_996_9;

/// Picks at most four points that keep the contact's support area: the deepest, the one
/// farthest from it, the one farthest from the line of those two, and the one that adds the
/// most area on the other side. Returns indices into `raw.points`, in a fixed order.
fn reduce(raw: &RawContact) -> arrayvec_lite::Indices {
    let pts = &raw.points[..raw.count];
    let mut out = arrayvec_lite::Indices::default();
    if pts.len() <= MAX_MANIFOLD_POINTS {
        for i in 0..pts.len() {
            out.push(i);
        }
        return out;
    }
    let pos = |i: usize| pts[i].on_a;
    let n = raw.normal;
    let deepest = (0..pts.len()).min_by(|&i, &j| pts[i].separation.total_cmp(&pts[j].separation)).unwrap();
    let farthest = |score: &dyn Fn(Vec3) -> f32, skip: &[usize]| {
        (0..pts.len()).filter(|i| !skip.contains(i)).max_by(|&i, &j| score(pos(i)).total_cmp(&score(pos(j))).then(j.cmp(&i))).unwrap()
    };
    let p0 = pos(deepest);
    let second = farthest(&|p| (p - p0).length_squared(), &[deepest]);
    let p1 = pos(second);
    let area = |p: Vec3| (p1 - p0).cross(p - p0).dot(n);
    let third = farthest(&|p| area(p).abs(), &[deepest, second]);
    let side = area(pos(third)).signum();
    let p2 = pos(third);
    let fourth = farthest(
        &|p| {
            // area added beyond the triangle, on the side opposite the third point
            let a01 = -side * area(p);
            let a12 = -side * (p2 - p1).cross(p - p1).dot(n);
            let a20 = -side * (p0 - p2).cross(p - p2).dot(n);
            a01.max(a12).max(a20)
        },
        &[deepest, second, third],
    );
    for i in [deepest, second, third, fourth] {
        out.push(i);
    }
    out
}

mod arrayvec_lite {
    use super::MAX_MANIFOLD_POINTS;

    #[derive(Default)]
    pub struct Indices {
        len: usize,
        items: [usize; MAX_MANIFOLD_POINTS],
    }

    impl Indices {
        pub fn push(&mut self, i: usize) {
            self.items[self.len] = i;
            self.len += 1;
        }
        pub fn len(&self) -> usize {
            self.len
        }
        pub fn iter(&self) -> std::slice::Iter<'_, usize> {
            self.items[..self.len].iter()
        }
    }
}
