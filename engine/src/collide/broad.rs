//! Broad phase: sort-and-sweep along world x over each body's bounding box grown by its
//! speculative margin. Built anew every step: for 10 to 500 bodies a sort is cheaper than
//! maintaining a tree, and a sort keyed by (min x, body index) is deterministic.
//! Static boxes (a bin's walls) are left out of the sweep and tested against each moving body
//! directly: a wall runs the length of its bin, so swept it passed over every object there
//! (a third of a pile trial's sweep). Half-spaces have unbounded boxes and are tested the same
//! way.

use glam::Vec3;

use crate::model::{BodyId, BodyKind, Model};
use crate::state::State;

#[derive(Default)]
pub struct BroadPhase {
    lower: Vec<Vec3>,
    upper: Vec<Vec3>,
    order: Vec<(f32, u32)>,
    /// static bodies other than half-spaces, and the moving bodies, this step
    statics: Vec<u32>,
    active: Vec<u32>,
    /// candidate pairs (a < b), sorted
    pub pairs: Vec<(BodyId, BodyId)>,
}

/// A body that moves this step: an awake dynamic body or a kinematic body in motion.
pub fn is_active(model: &Model, state: &State, i: usize) -> bool {
    model.body_kind[i] != BodyKind::Static && state.body_awake[i]
}

/// Whether two bodies may touch at all: one of them dynamic, not of one group (a hand's
/// links), not joined by a joint.
pub fn may_collide(model: &Model, a: usize, b: usize) -> bool {
    let dynamic = |i: usize| model.body_kind[i] == BodyKind::Dynamic;
    if !dynamic(a) && !dynamic(b) {
        return false;
    }
    if one_group(model, a, b) {
        return false;
    }
    let key = (a.min(b) as u32, a.max(b) as u32);
    model.jointed_pairs.binary_search(&key).is_err()
}

/// Whether two bodies belong to one group (a hand's links), whose members never collide.
fn one_group(model: &Model, a: usize, b: usize) -> bool {
    let group = model.body_group[a];
    group != 0 && group == model.body_group[b]
}

impl BroadPhase {
    /// Finds the pairs whose grown boxes overlap and of which at least one body is active.
    /// `margin` is each body's speculative margin [m].
    pub fn update(&mut self, model: &Model, state: &State, margin: &[f32]) {
        let n = model.body_count();
        self.lower.clear();
        self.upper.clear();
        self.order.clear();
        self.statics.clear();
        self.active.clear();
        self.pairs.clear();
        for i in 0..n {
            let shape = &model.body_shape[i];
            let origin = state.body_center[i] - state.body_rotation[i] * model.body_local_com[i];
            let half = shape.world_half_extents(state.body_rotation[i]) + Vec3::splat(margin[i]);
            self.lower.push(origin - half);
            self.upper.push(origin + half);
            if shape.kind == crate::model::ShapeKind::HalfSpace {
                continue;
            }
            if model.body_kind[i] == BodyKind::Static {
                self.statics.push(i as u32);
            } else {
                self.order.push((origin.x - half.x, i as u32));
                if is_active(model, state, i) {
                    self.active.push(i as u32);
                }
            }
        }
        self.order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));

        // sweep: each body against the later-starting ones until they start past its end
        for (k, &(_, i)) in self.order.iter().enumerate() {
            let i = i as usize;
            let (lo_i, hi_i) = (self.lower[i], self.upper[i]);
            let active_i = is_active(model, state, i);
            for &(start, j) in &self.order[k + 1..] {
                if start > hi_i.x {
                    break;
                }
                let j = j as usize;
                if !active_i && !is_active(model, state, j) {
                    continue;
                }
                // a hand's links overlap one another along x and never collide: rejected here
                // before their boxes are compared, they were most of the sweep's tests
                if one_group(model, i, j) {
                    continue;
                }
                let (lo_j, hi_j) = (self.lower[j], self.upper[j]);
                if lo_i.y > hi_j.y || lo_j.y > hi_i.y || lo_i.z > hi_j.z || lo_j.z > hi_i.z {
                    continue;
                }
                if may_collide(model, i, j) {
                    self.pairs.push((i.min(j) as BodyId, i.max(j) as BodyId));
                }
            }
        }

        // static boxes against every active body
        for &s in &self.statics {
            let s = s as usize;
            let (lo_s, hi_s) = (self.lower[s], self.upper[s]);
            for &i in &self.active {
                let i = i as usize;
                let apart = lo_s.cmpgt(self.upper[i]).any() || self.lower[i].cmpgt(hi_s).any();
                if !apart && may_collide(model, s, i) {
                    self.pairs.push((s.min(i) as BodyId, s.max(i) as BodyId));
                }
            }
        }

        // half-spaces against every active body whose box reaches below the plane
        for &h in &model.half_spaces {
            let h = h as usize;
            let normal = state.body_rotation[h] * Vec3::Z;
            let offset = normal.dot(state.body_center[h]);
            for &i in &self.active {
                let i = i as usize;
                if !may_collide(model, h, i) {
                    continue;
                }
                let centre = 0.5 * (self.lower[i] + self.upper[i]);
                let half = 0.5 * (self.upper[i] - self.lower[i]);
                if normal.dot(centre) - offset - normal.abs().dot(half) <= 0.0 {
                    self.pairs.push((i.min(h) as BodyId, i.max(h) as BodyId));
                }
            }
        }
        self.pairs.sort_unstable();
        self.pairs.dedup();
    }
}
