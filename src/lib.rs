pub use engine;
pub use runs;
pub use scenarios;
