//! The scene: what the DEM simulated and how rca should read it (`scene.toml`, documented key
//! by key in `docs/scene.md`).
//!
//! Architecture invariant: the scene is plain data plus the surface geometry (signed
//! distances). It parses and validates the TOML — unknown keys are errors — and resolves
//! materials per atom type; it reads no dumps and builds no networks, so that other engines
//! (the DEM reference mode, `rca dem`) read the same file.

mod file;
mod geometry;
mod mode;
mod resolved;
mod sweep;

pub use file::SceneError;
pub use geometry::{CylinderGeom, ElectrodeGeom, Geometry, PlaneGeom};
pub use mode::Mode;
pub use resolved::{DumpSpec, ElectrodeContact, Material, NetworkSpec, Report, Scene, Surface};
pub use sweep::{SweepSpec, ValuesError, key_unit, parse_sweep, parse_values};
