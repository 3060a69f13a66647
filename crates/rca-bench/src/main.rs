//! `rca-bench`: inputs for the benchmarks and accuracy tables, generated from a seed.
//!
//! - `frames`: burden-like LIGGGHTS dumps (two materials, a realistic conductive fraction,
//!   overlaps like a settled bed, a base plane and an electrode), with or without a pair
//!   contact dump, text or gzip, plus their `scene.toml`.
//! - `factor`: rca's solve of one exported system against faer's sparse Cholesky called
//!   directly (docs/numerics.md §8).
//! - `solver`: relative error of R against wall time per solver and tolerance, over network
//!   sizes and conductance spreads (the table of docs/accuracy.md).

mod factor;
mod frames;
mod rng;
mod solver;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "rca-bench",
    about = "Benchmark inputs and accuracy tables for rca"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write synthetic burden frames and their scene.
    Frames(frames::FramesArgs),
    /// Solver error against run time, as a Markdown table on stdout.
    Solver(solver::SolverArgs),
    /// rca's solve of an exported system against faer's Cholesky called directly.
    Factor(factor::FactorArgs),
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Frames(a) => frames::run(a),
        Command::Solver(a) => solver::run(a),
        Command::Factor(a) => factor::run(a),
    }
}
