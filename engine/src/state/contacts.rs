//! Reading the contact cache: which pairs touch, how hard they pressed in the last sub-step,
//! and along which normal. Consumers read contacts through this, never the cache itself.

use glam::Vec3;

use super::State;
use crate::collide::Manifold;
use crate::model::BodyId;

/// A contact point this close or closer counts as touching [m]: the cache also keeps points
/// a little apart (speculative contacts), which press on nothing.
pub const TOUCHING: f32 = 1e-4;

/// One pair in the contact cache after a step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PairContact {
    /// the pair, with a < b
    pub a: BodyId,
    pub b: BodyId,
    /// unit normal from a to b, world frame
    pub normal: Vec3,
    /// the normal impulse over the pair's points in the last sub-step [N s]
    pub normal_impulse: f32,
    /// some point touches (within `TOUCHING`) and pressed: the pair carries load
    pub pressing: bool,
}

impl PairContact {
    fn of(m: &Manifold) -> PairContact {
        let points = m.points();
        PairContact {
            a: m.a,
            b: m.b,
            normal: m.normal,
            normal_impulse: points.iter().map(|p| p.normal_impulse).sum(),
            pressing: points.iter().any(|p| p.separation <= TOUCHING && p.normal_impulse > 0.0),
        }
    }

    /// the other body of the pair, if `body` is one of them
    pub fn other(&self, body: BodyId) -> Option<BodyId> {
        if self.a == body {
            Some(self.b)
        } else if self.b == body {
            Some(self.a)
        } else {
            None
        }
    }
}

impl State {
    /// Every pair in the contact cache, sorted by (a, b).
    pub fn contacts(&self) -> impl Iterator<Item = PairContact> + '_ {
        self.manifolds.iter().map(PairContact::of)
    }
}
