//! One source of geometry for a furnace run: from the parameters of a base case
//! (`docs/model.md` §6) and a linear scale factor, write the STL meshes of the 1/6 furnace
//! sector, the LIGGGHTS variables of the deck, and the `scene.toml` that `rca process` reads.
//!
//! Architecture invariant: everything geometric that LIGGGHTS and rca must agree on is
//! computed here once, in model units (full-scale length / scale); decks and scenes never
//! repeat a number by hand.
//!
//! The sector spans azimuth 0 … 60°. The electrode axis lies on the 0° plane at the pitch
//! radius, so the sector holds half of it; the 60° plane lies midway between two electrodes.

mod case;
mod mesh;
mod write;

pub use case::{CaseError, FurnaceCase, LoadCaseError, MESHES, Material, rayleigh_time};
pub use mesh::{Mesh, Triangle, sector_meshes};
pub use write::{WriteError, fill_count, scene_geometry, size_classes, write_all};

/// Neighbour-list skin of the furnace decks and of `rca dem`, as a multiple of the largest
/// particle radius (`g_skin_per_rmax` in `furnace.vars`).
pub const SKIN_PER_RMAX: f64 = 0.6;

/// Lower end of the prefill pour region, as a fraction of the burden height
/// (`g_prefill_floor`).
pub const PREFILL_FLOOR_PER_BURDEN: f64 = 0.4;

/// Gravitational acceleration along −z, m/s² (`g_gravity`).
pub const GRAVITY_M_S2: f64 = 9.81;

/// Reads a `case.toml` written by [`write_all`].
pub fn load_case(path: &std::path::Path) -> Result<FurnaceCase, LoadCaseError> {
    let path_buf = || path.to_path_buf();
    let text = std::fs::read_to_string(path).map_err(|source| LoadCaseError::Io {
        path: path_buf(),
        source,
    })?;
    let case: FurnaceCase = toml::from_str(&text).map_err(|source| LoadCaseError::Parse {
        path: path_buf(),
        source,
    })?;
    case.validate().map_err(|error| LoadCaseError::Invalid {
        path: path_buf(),
        error,
    })?;
    Ok(case)
}
