//! The `rca process` pipeline: find the dumps a scene names, read them frame by frame, turn
//! each timestep into a resistance row, and write the rows in timestep order.
//!
//! Architecture invariant: this crate glues the library crates together and owns the
//! per-frame policy (which contacts count, how electrodes attach, what an open circuit
//! reports); it does no parsing, geometry, graph or linear algebra of its own. Frames are
//! processed in parallel in bounded batches, so memory is bounded by the batch and output is
//! identical for any thread count.

mod check;
mod error;
mod frame;
mod inputs;
mod row;
mod run;
mod vtk;

pub use check::{CheckReport, check_first_frame, inspect_file};
pub use error::ProcessError;
pub use frame::{
    ContactCache, Field, FrameConfig, FrameInput, Mode, ParsedFrame, evaluate, parse_frame,
};
pub use inputs::{Inputs, default_scene_path, resolve_inputs, resolve_inputs_list};
pub use rca_schema::{Header, Layout, Status, fmt_f64};
pub use row::{FrameResult, ModeResult, Table, Timings};
pub use run::{RunEvent, RunOptions, RunSummary, Untouched, Variant, run};
pub use vtk::VtkSeries;
