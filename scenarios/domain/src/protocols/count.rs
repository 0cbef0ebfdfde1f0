//! Counting the objects in the hand (SPEC 2.1) by one of two rules, recorded with the result:
//!
//! - `supported` (the SPEC's): the object's lowest point is above the source bin's rim, and it
//!   touches a hand link or rests on objects that do (a walk over the contact graph from the
//!   hand's links through object-object contacts that carry load);
//! - `height` (the lab's code): the object's centre is above the rim, no contact check.

use std::collections::VecDeque;

use engine::{BodyId, Model, State};

use crate::params::Word;

#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum Counting {
    #[default]
    Supported,
    Height,
}

impl Word for Counting {
    const ALL: &'static [Counting] = &[Counting::Supported, Counting::Height];
    fn name(self) -> &'static str {
        match self {
            Counting::Supported => "supported",
            Counting::Height => "height",
        }
    }
}

/// lowest point of a body [m]
fn bottom(model: &Model, state: &State, b: BodyId) -> f32 {
    let i = b as usize;
    state.body_position(model, b).z - model.body_shape()[i].world_half_extents(state.body_rotation[i]).z
}

/// The objects held, by `rule`, among `objects`, for a hand of `links` over a bin of rim
/// height `rim`.
pub fn held(model: &Model, state: &State, objects: &[BodyId], links: &[BodyId], rim: f32, rule: Counting) -> Vec<BodyId> {
    match rule {
        Counting::Height => objects.iter().copied().filter(|&b| state.body_position(model, b).z > rim).collect(),
        Counting::Supported => {
            let lifted: Vec<BodyId> = objects.iter().copied().filter(|&b| bottom(model, state, b) > rim).collect();
            carried(state, &lifted, links)
        }
    }
}

/// The objects the hand carries, wherever they are: those touching one of `links` with load,
/// and those resting on them (a walk over the contact graph through object-object contacts
/// that carry load). Only `objects` (sorted) are walked; the result is sorted.
pub fn carried(state: &State, objects: &[BodyId], links: &[BodyId]) -> Vec<BodyId> {
    let is_object = |b: BodyId| objects.binary_search(&b).is_ok();
    let is_link = |b: BodyId| links.contains(&b);
    let mut supported: Vec<BodyId> = Vec::new();
    let mut queue: VecDeque<BodyId> = VecDeque::new();
    for m in state.contacts().filter(|c| c.pressing) {
        for (x, y) in [(m.a, m.b), (m.b, m.a)] {
            if is_link(x) && is_object(y) && !supported.contains(&y) {
                supported.push(y);
                queue.push_back(y);
            }
        }
    }
    while let Some(o) = queue.pop_front() {
        for other in state.contacts().filter(|c| c.pressing).filter_map(|c| c.other(o)) {
            if is_object(other) && !supported.contains(&other) {
                supported.push(other);
                queue.push_back(other);
            }
        }
    }
    supported.sort_unstable();
    supported
}

/// The objects (sorted) that one of `links` presses on: the hand's grip, in the bin or out of
/// it, without what merely rests on the gripped objects. Sorted.
pub fn touching_hand(state: &State, objects: &[BodyId], links: &[BodyId]) -> Vec<BodyId> {
    let mut out: Vec<BodyId> = state
        .contacts()
        .filter(|c| c.pressing)
        .filter_map(|m| match (links.contains(&m.a), links.contains(&m.b)) {
            (true, false) => Some(m.b),
            (false, true) => Some(m.a),
            _ => None,
        })
        .filter(|b| objects.binary_search(b).is_ok())
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}
