//! Moving bodies' state between worlds and putting bodies to rest: what a consumer that
//! settles a scene once and starts many trials from it needs, without writing the state's
//! sleep and contact bookkeeping itself.

use std::ops::Range;

use glam::Vec3;

use super::State;
use crate::model::{BodyId, BodyKind, Model};

impl State {
    /// Copies bodies `from` of `source` into this state's bodies from `to` on, `model` being
    /// this state's model: poses, velocities, sleep timers and flags, and the contact cache
    /// among the copied bodies, impulses and all, so that the first step warm-starts as the
    /// source's next step would have. Contacts between a copied body and any other body of
    /// this state are left to the next step's collision; the rest of this state is untouched.
    /// The bodies must be the same in both models (shapes, masses, order).
    pub fn copy_bodies_from(&mut self, model: &Model, source: &State, from: Range<BodyId>, to: BodyId) {
        let end = to + (from.end - from.start);
        assert!(end as usize <= self.body_center.len(), "copy_bodies_from: bodies {to}..{end} are not all in this state");
        let shift = |b: BodyId| b - from.start + to;
        for b in from.clone() {
            let (i, j) = (b as usize, shift(b) as usize);
            self.body_center[j] = source.body_center[i];
            self.body_rotation[j] = source.body_rotation[i];
            self.body_velocity[j] = source.body_velocity[i];
            self.body_angular_velocity[j] = source.body_angular_velocity[i];
            self.body_sleep_time[j] = source.body_sleep_time[i];
            self.body_awake[j] = source.body_awake[i] && model.body_kind[j] != BodyKind::Static;
        }
        // the cache stays sorted by pair: drop the range's own pairs, add the source's
        let copied = |b: BodyId| (to..end).contains(&b);
        self.manifolds.retain(|m| !(copied(m.a) && copied(m.b)));
        let within = |b: BodyId| from.contains(&b);
        for m in source.manifolds.iter().filter(|m| within(m.a) && within(m.b)) {
            let mut m = m.clone();
            m.a = shift(m.a);
            m.b = shift(m.b);
            self.manifolds.push(m);
        }
        self.manifolds.sort_by_key(|m| m.key());
    }

    /// Stops a dynamic body and puts it to sleep as if it had been still for the model's
    /// `time_to_sleep`: it stays asleep until something wakes it.
    pub fn put_to_sleep(&mut self, model: &Model, body: BodyId) {
        let i = body as usize;
        if model.body_kind[i] != BodyKind::Dynamic {
            return;
        }
        self.body_velocity[i] = Vec3::ZERO;
        self.body_angular_velocity[i] = Vec3::ZERO;
        self.body_awake[i] = false;
        self.body_sleep_time[i] = self.body_sleep_time[i].max(model.settings.time_to_sleep);
    }

    /// Whether a body is simulated in the next step.
    pub fn is_awake(&self, body: BodyId) -> bool {
        self.body_awake[body as usize]
    }
}
