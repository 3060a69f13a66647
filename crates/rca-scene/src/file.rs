//! The TOML file as written, before validation. Every table rejects unknown keys.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Deserialize;

use crate::geometry::{CylinderGeom, ElectrodeGeom, PlaneGeom};

/// Errors loading a scene. Messages name the file and, for syntax, the line and column.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The scene file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// TOML syntax error, wrong type, or unknown key.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The scene file.
        path: PathBuf,
        /// toml's message, with line, column and the expected keys.
        message: String,
    },
    /// Values that parse but do not make a valid scene.
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The scene file.
        path: PathBuf,
        /// What is wrong, naming the key.
        message: String,
    },
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScene {
    #[serde(default)]
    pub dump: RawDump,
    #[serde(default)]
    pub simulation: RawElastic,
    #[serde(default)]
    pub materials: BTreeMap<String, RawMaterial>,
    #[serde(default)]
    pub surfaces: BTreeMap<String, RawSurface>,
    #[serde(default)]
    pub report: RawReport,
    #[serde(default)]
    pub network: RawNetwork,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDump {
    pub dt: Option<f64>,
    pub atoms: Option<Vec<String>>,
    pub pair_contacts: Option<Vec<String>>,
    pub pair_keywords: Option<Vec<String>>,
    pub wall_contacts: Option<Vec<String>>,
    pub wall_keywords: Option<Vec<String>>,
    pub periodic: Option<Vec<String>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawElastic {
    pub youngs_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMaterial {
    pub types: Vec<u32>,
    pub conductivity: Option<f64>,
    pub radius: Option<f64>,
    pub youngs_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
    pub sim_youngs_modulus: Option<f64>,
    pub sim_poisson_ratio: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSurface {
    pub plane: Option<PlaneGeom>,
    pub electrode: Option<ElectrodeGeom>,
    pub cylinder: Option<CylinderGeom>,
    pub mesh: Option<u32>,
    pub youngs_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
    pub sim_youngs_modulus: Option<f64>,
    pub sim_poisson_ratio: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawReport {
    #[serde(default = "one")]
    pub length_scale: f64,
    #[serde(default = "one")]
    pub parallel: f64,
    #[serde(default = "one")]
    pub series: f64,
    #[serde(default)]
    pub modes: BTreeMap<String, RawReportMode>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawReportMode {
    pub length_scale: Option<f64>,
    pub parallel: Option<f64>,
    pub series: Option<f64>,
}

impl Default for RawReport {
    fn default() -> Self {
        RawReport {
            length_scale: 1.0,
            parallel: 1.0,
            series: 1.0,
            modes: BTreeMap::new(),
        }
    }
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawNetwork {
    pub electrode_contact: Option<String>,
    pub deep_overlap: Option<String>,
    pub contact_mismatch_tolerance: Option<f64>,
    pub constriction: Option<String>,
    #[serde(default)]
    pub films: BTreeMap<String, f64>,
}
