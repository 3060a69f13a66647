//! `rca dem`: a native soft-sphere DEM reference mode for rca, an independent cross-check of
//! the LIGGGHTS furnace deck (`liggghts_inputs/furnace/in.furnace`). It reads what
//! `rca furnace --out GEN` wrote for LIGGGHTS, runs the same contact law (LIGGGHTS
//! `gran model hertz tangential history`, see [`contact`]), walls, feed and consumption, and
//! writes LIGGGHTS-format dumps that `rca process` reads unchanged. See `docs/dem.md`.
//!
//! Determinism contract: for a given input, options and seed every file a run writes (the
//! dumps, `scene.toml`, `dem_log.csv`) is byte-identical for any thread count, and
//! `log.furnace` differs only in its thread-count and timing lines: no float reduction
//! depends on scheduling (how the force pass keeps this is in [`engine`]), and random numbers
//! are hashes of the seed, a stream and counters such as the step and the particle id
//! ([`rng`]).

pub mod cells;
mod checkpoint;
pub mod consume;
pub mod contact;
pub mod engine;
mod error;
pub mod feed;
pub mod integrate;
pub mod output;
pub mod rng;
pub mod setup;
mod sim;
pub mod vec3;
pub mod walls;

#[cfg(test)]
mod physics_tests;

pub use checkpoint::FILE as CHECKPOINT_FILE;
pub use error::DemError;
pub use sim::{DemConfig, LOCK_FILE, Progress, Summary, run, run_with_progress};
