//! `rca dem`: a native soft-sphere DEM reference mode for rca, an independent cross-check of
//! the LIGGGHTS furnace deck (`liggghts_inputs/furnace/in.furnace`). It reads what
//! `rca furnace --out GEN` wrote for LIGGGHTS, runs the same contact law (LIGGGHTS
//! `gran model hertz tangential history`, see [`contact`]), walls, feed and consumption, and
//! writes LIGGGHTS-format dumps that `rca process` reads unchanged. See `docs/dem.md`.
//!
//! Determinism contract: for a given input, options and seed the dumps and `dem_log.csv` are
//! byte-identical for any thread count (the log's thread-count and timing lines differ) (no float reduction depends on scheduling; random
//! numbers are hashes of (seed, step, id)).

pub mod cells;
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

pub use error::DemError;
pub use sim::{DemConfig, Progress, Summary, run, run_with_progress};
