//! The `rca process` pipeline: find the dumps a scene names, read them frame by frame, turn
//! each timestep into a resistance row, and write the rows in timestep order.
//!
//! Architecture invariant: this crate glues the library crates together and owns the
//! per-frame policy (which contacts count, how electrodes attach, what an open circuit
//! reports); it does no parsing, geometry, graph or linear algebra of its own. Frames are
//! processed in parallel in bounded batches, so memory is bounded by the batch and output is
//! identical for any thread count.

mod error;
mod frame;
mod inputs;
mod row;
mod run;

pub use error::ProcessError;
pub use frame::{FrameConfig, FrameInput, process_frame};
pub use inputs::{Inputs, default_scene_path, resolve_inputs};
pub use row::{CSV_COLUMNS, Row, Status, TIMING_COLUMNS, Timings};
pub use run::{RunEvent, RunOptions, RunSummary, run};
