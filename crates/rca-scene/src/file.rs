//! The TOML file as written, before validation. Every table rejects unknown keys.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Deserialize;

use crate::geometry::{CylinderGeom, ElectrodeGeom, PlaneGeom};

/// Errors loading a scene, or in what is asked of it (surfaces, conduction modes, sweeps).
/// Messages about the file name it and, for syntax, the line and column; those about the
/// command line quote what was given.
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
    /// No surface of that name ([`Scene::surface`](crate::Scene::surface)).
    #[error("{}: no surface named {name:?}; the scene defines {}", path.display(), list_or_none(known))]
    UnknownSurface {
        /// The scene file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// The surfaces the scene defines, in order.
        known: Vec<String>,
    },
    /// A conduction mode not written `CATHODE:ANODE` ([`Mode::parse`](crate::Mode::parse)).
    #[error("{0:?}: name a conduction mode as CATHODE:ANODE, e.g. electrode:base")]
    ModeSyntax(String),
    /// A conduction mode whose cathode and anode are the same surface.
    #[error("cathode and anode are both {0:?}; name two different surfaces")]
    SameSurface(String),
    /// A conduction mode given twice.
    #[error("the mode {} is given twice", .0.name())]
    DuplicateMode(crate::Mode),
    /// A `--set` without `=` ([`parse_sweep`](crate::parse_sweep)).
    #[error("--set {0:?}: expected KEY=VALUES, e.g. reductant.conductivity=2500..10000:7")]
    SweepSyntax(String),
    /// A `--set KEY=VALUES` whose values do not parse.
    #[error("--set {spec:?}: {reason}")]
    SweepValues {
        /// The whole `KEY=VALUES` given.
        spec: String,
        /// What is wrong with the values.
        reason: crate::ValuesError,
    },
}

fn list_or_none(names: &[String]) -> String {
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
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
