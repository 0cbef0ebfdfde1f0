//! The multi-object grasping benchmark's domain, built on the mogbench engine: the object set,
//! the hands, the pile and surface scenes, the strategies, the protocols that run one trial,
//! and the metrics. No files are written here: sweeps, tables and reports are the `runs`
//! crate's, the command line the `mog` crate's.

pub mod bench_scenes;
pub mod camera;
pub mod fuzz_piles;
pub mod hands;
pub mod metrics;
pub mod objects;
pub mod params;
pub mod protocols;
pub mod recording;
pub mod rng;
pub mod scenes;
pub mod strategies;
pub mod trial;
