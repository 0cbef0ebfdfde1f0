//! Settle once, reuse many times: a thread-safe map from a scene's key to its settled scene.
//!
//! Two workers asking for the same key at once do not both settle it: the first builds while
//! the second waits on the same slot (a `OnceLock` per key); different keys build in
//! parallel. Errors are cached too, so a scene that cannot be built fails fast for every trial
//! that asks. The cache holds at most `capacity` scenes (a settled 30-object pile holds a model
//! and a state, some 50 kB) and evicts the least recently used one beyond that, so a sweep's
//! memory stays flat however many scene seeds it meets. Evicting changes no result: a scene
//! asked for again is settled again, to the same bits.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use super::{SceneBuildError, SceneSpec, SettledScene};
use crate::trial::Scenario;

/// What makes two scenes the same: the object, scenario, count, seed and object parameters as
/// fields, and everything else the spec holds (the object's shape, the layout, the settle
/// options, the engine settings) as their exact `Debug` text, which prints every float with
/// round-trip precision.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct SceneKey {
    pub object: String,
    pub scenario: Scenario,
    pub n_objects: u32,
    pub seed: u64,
    /// density, friction, restitution as bits
    pub params: [u32; 3],
    pub rest: String,
}

impl SceneKey {
    pub fn of(spec: &SceneSpec) -> SceneKey {
        let p = &spec.params;
        SceneKey {
            object: spec.object.name.clone(),
            scenario: spec.scenario,
            n_objects: spec.n_objects,
            seed: spec.seed,
            params: [p.density.to_bits(), p.friction.to_bits(), p.restitution.to_bits()],
            rest: format!("{:?}|{:?}|{:?}|{:?}", spec.object.shape, spec.layout, spec.settle, spec.settings),
        }
    }
}

type Slot = Arc<OnceLock<Result<Arc<SettledScene>, SceneBuildError>>>;

/// scenes a cache holds by default (some 13 MB of 30-object piles)
pub const SCENE_CACHE_CAPACITY: usize = 256;

pub struct SceneCache {
    /// each scene with the tick of its last use
    slots: Mutex<HashMap<SceneKey, (Slot, u64)>>,
    capacity: usize,
    tick: AtomicU64,
    hits: AtomicU64,
    misses: AtomicU64,
}

impl Default for SceneCache {
    fn default() -> Self {
        SceneCache::with_capacity(SCENE_CACHE_CAPACITY)
    }
}

impl SceneCache {
    pub fn new() -> SceneCache {
        SceneCache::default()
    }

    /// A cache that holds at most `capacity` scenes (at least one).
    pub fn with_capacity(capacity: usize) -> SceneCache {
        SceneCache { slots: Mutex::new(HashMap::new()), capacity: capacity.max(1), tick: AtomicU64::new(0), hits: AtomicU64::new(0), misses: AtomicU64::new(0) }
    }

    /// The settled scene of `spec`, built on first use.
    pub fn get(&self, spec: &SceneSpec) -> Result<Arc<SettledScene>, SceneBuildError> {
        let slot = {
            let mut slots = self.slots.lock().unwrap_or_else(|e| e.into_inner());
            let now = self.tick.fetch_add(1, Ordering::Relaxed);
            let entry = slots.entry(spec.key()).or_default();
            entry.1 = now;
            let slot = entry.0.clone();
            if slots.len() > self.capacity {
                // the least recently used goes; ticks are unique, so which one is fixed
                if let Some(oldest) = slots.iter().min_by_key(|(_, (_, used))| *used).map(|(k, _)| k.clone()) {
                    slots.remove(&oldest);
                }
            }
            slot
        };
        let mut built = false;
        let result = slot.get_or_init(|| {
            built = true;
            spec.build().map(Arc::new)
        });
        if built {
            self.misses.fetch_add(1, Ordering::Relaxed);
        } else {
            self.hits.fetch_add(1, Ordering::Relaxed);
        }
        result.clone()
    }

    /// scenes held
    pub fn len(&self) -> usize {
        self.slots.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// (hits, builds) since the cache was made
    pub fn stats(&self) -> (u64, u64) {
        (self.hits.load(Ordering::Relaxed), self.misses.load(Ordering::Relaxed))
    }

    pub fn clear(&self) {
        self.slots.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
}
