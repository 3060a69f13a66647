//! The physical model of rca, written once and shared by the post-processor and the DEM reference.
//!
//! Everything here is a pure function of SI quantities (m, S/m, Pa); nothing knows about
//! dumps, graphs or matrices. The formulas are those of `MODEL.md` §1–2 (Reynolds et al. 2021,
//! eqs. 14–16) in their cancellation-free forms.

pub mod modulus;
pub mod resistance;

pub use modulus::{ElasticProps, effective_modulus, overlap_correction_factor};
pub use resistance::{
    DeepOverlapPolicy, HalfTerm, PairResistance, ResistanceError, pair_resistance,
    wall_half_resistance,
};
