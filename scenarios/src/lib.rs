//! The multi-object grasping benchmark built on the mogbench engine: scene files, standard
//! scenes, outputs, and (as it grows) objects, hands, strategies, protocols, metrics, sweeps.

pub mod bench_scenes;
pub mod camera;
pub mod error;
pub mod fuzz_piles;
pub mod hands;
pub mod metrics;
pub mod objects;
pub mod output;
pub mod params;
pub mod protocols;
pub mod report;
pub mod rng;
pub mod scene_file;
pub mod scenes;
pub mod strategies;
pub mod sweep;
pub mod trial;
