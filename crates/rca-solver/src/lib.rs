//! Two-terminal resistance of a resistor network.
//!
//! Architecture invariant: this crate knows nodes, edges and conductances only — nothing of
//! particles, dumps or scenes — so it can be tested on analytic graphs. A [`GroundedNetwork`]
//! can only be built when every free node is connected to a terminal, so a singular
//! (floating) system cannot be expressed; [`GroundedNetwork::solve`] then factors the reduced
//! Laplacian with faer's sparse Cholesky and reports the Kirchhoff check and the residual.

mod cg;
use rca_model::compensated;
mod factor;
mod grounded;

pub use factor::SymbolicCache;
pub use grounded::{
    GroundedNetwork, GroundedNetworkBuilder, Method, Solution, SolveError, SolveOptions, Terminal,
};
