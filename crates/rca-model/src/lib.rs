//! The physical model of rca, written once so that every consumer (the post-processor, the
//! native DEM's consumption law, the LIGGGHTS fix's tests) uses the same formulas, and the
//! compensated arithmetic ([`compensated`]) that the solver, the network reduction and the
//! contact search share.
//!
//! Everything here is a pure function of SI quantities (m, S/m, Pa); nothing knows about
//! dumps, graphs or matrices. The formulas are those of `docs/model.md` §1–2 (Reynolds et al. 2021,
//! eqs. 14–16) in their cancellation-free forms.

pub mod compensated;
pub mod consumption;
pub mod interface;
pub mod modulus;

pub mod resistance;

pub use modulus::{ElasticProps, effective_modulus, overlap_correction_factor};
pub use resistance::{
    DeepOverlapPolicy, HalfTerm, PairResistance, ResistanceError, pair_resistance,
    wall_half_resistance,
};
