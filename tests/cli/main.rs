//! End-to-end tests: every test runs the `rca` binary on dumps written to a temporary
//! directory or on the committed LIGGGHTS fixtures, and checks the CSV it writes.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::type_complexity)]

mod analytic;
mod bad_input;
mod common;
mod corpus;
mod dem;
mod exact_overlap;
mod export_matrix;
mod extreme;
mod liggghts;
mod liggghts_fix;
mod modes;
mod periodic;
mod random_packing;
mod reliability;
mod report;
mod schema;
mod threads_large;
mod vtk;
mod vtk_input;
