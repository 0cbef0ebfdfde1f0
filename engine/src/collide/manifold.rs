//! Contact manifolds: the points two bodies touch at, with one normal, kept in the state
//! between steps so each point's impulses warm-start the next step.

use glam::{Quat, Vec3};

use crate::model::BodyId;

/// Most points a manifold keeps; four span any flat face contact.
pub const MAX_MANIFOLD_POINTS: usize = 4;

#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct ContactPoint {
    /// contact point on a, relative to a's centre of mass, world frame [m]
    pub anchor_a: Vec3,
    /// contact point on b, relative to b's centre of mass, world frame [m]
    pub anchor_b: Vec3,
    /// signed distance along the normal, negative when the bodies overlap [m]
    pub separation: f32,
    /// accumulated normal impulse of the last step [N s]
    pub normal_impulse: f32,
    /// accumulated friction impulse of the last step, world frame [N s]; kept as a vector
    /// rather than in a tangent basis because the basis of a near-horizontal normal can
    /// flip between steps
    pub tangent_impulse: Vec3,
    /// the contact point on a and on b in their shape frames, for reusing the manifold while
    /// the pair's relative pose stays put [m]
    pub local_a: Vec3,
    pub local_b: Vec3,
    /// the pair of features (vertex, edge, face of a and of b) that made this point
    pub id: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Manifold {
    /// the pair, with a < b
    pub a: BodyId,
    pub b: BodyId,
    /// unit normal from a to b, world frame
    pub normal: Vec3,
    /// combined friction coefficient of the pair
    pub friction: f32,
    /// combined restitution of the pair
    pub restitution: f32,
    /// combined rolling resistance of the pair [m]
    pub rolling: f32,
    /// combined contact stiffness of the pair [N/m] (zero: the solver's default)
    pub stiffness: f32,
    /// accumulated rolling-resistance angular impulse of the last step, world frame [N m s]
    pub rolling_impulse: Vec3,
    pub point_count: u8,
    pub point: [ContactPoint; MAX_MANIFOLD_POINTS],
    /// the normal in a's shape frame
    pub local_normal: Vec3,
    /// pose of b's shape frame in a's when the geometry was computed
    pub relative_position: Vec3,
    pub relative_rotation: Quat,
}

impl Manifold {
    pub fn points(&self) -> &[ContactPoint] {
        &self.point[..self.point_count as usize]
    }

    pub fn points_mut(&mut self) -> &mut [ContactPoint] {
        &mut self.point[..self.point_count as usize]
    }

    pub fn key(&self) -> (BodyId, BodyId) {
        (self.a, self.b)
    }

    /// Copies impulses from the previous step's manifold of the same pair: by feature id,
    /// and for single-point manifolds (smooth shapes, whose ids carry no information) by
    /// position.
    pub fn warm_start_from(&mut self, old: &Manifold) {
        let old_points = old.points();
        let single = self.point_count == 1 && old_points.len() == 1;
        for p in self.points_mut() {
            let matched = if single {
                let q = &old_points[0];
                ((p.anchor_a - q.anchor_a).length_squared() < 1e-6).then_some(q)
            } else {
                old_points.iter().find(|q| q.id == p.id)
            };
            if let Some(q) = matched {
                p.normal_impulse = q.normal_impulse;
                p.tangent_impulse = q.tangent_impulse;
            }
        }
        self.rolling_impulse = old.rolling_impulse;
    }
}

/// Tangent basis from a normal, the same for the same normal so that stored friction impulses
/// keep their meaning from step to step.
pub fn tangent_basis(n: Vec3) -> (Vec3, Vec3) {
    n.any_orthonormal_pair()
}
