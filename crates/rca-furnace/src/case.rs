//! Base cases of the two papers, in full-scale SI units.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// Parameters that do not describe a buildable sector ([`FurnaceCase::validate`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// A length or the scale that is zero, negative or not finite.
    #[error("{name} must be positive, got {value}")]
    NotPositive {
        /// `scale`, `furnace radius`, `electrode radius` or `burden height`.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A tip height that is negative or not finite, m.
    #[error("tip height must be >= 0 m, got {0}")]
    TipHeight(f64),
    /// The electrode reaches the furnace wall.
    #[error("the electrode does not fit inside the furnace radius")]
    ElectrodeOutside,
    /// The electrode reaches the 60° plane.
    #[error("the electrode crosses the 60° symmetry plane; increase the pitch radius")]
    ElectrodeCrossesSymmetry,
    /// The tip is not below the burden's top.
    #[error("the electrode tip is above the burden")]
    TipAboveBurden,
    /// Feed mass fractions whose sum is not 1.
    #[error("material mass fractions sum to {0}, not 1")]
    MassFractions(f64),
    /// A diameter range that is empty or not positive, m.
    #[error("{material}: diameter range {range:?} is not valid")]
    Diameter {
        /// The material's name.
        material: String,
        /// The range given, m.
        range: (f64, f64),
    },
}

/// A `case.toml` that cannot be read ([`load_case`](crate::load_case)).
#[derive(Debug, thiserror::Error)]
pub enum LoadCaseError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// TOML syntax error, wrong type or unknown key.
    #[error("{}: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// toml's error, with line and column.
        source: toml::de::Error,
    },
    /// The parameters do not describe a buildable sector.
    #[error("{}: {error}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        error: CaseError,
    },
}

/// A burden material of a case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name used in the scene (`[materials.NAME]`).
    pub name: String,
    /// LIGGGHTS atom type.
    pub atom_type: u32,
    /// Particle diameter range in m (a uniform size distribution; equal bounds = monodisperse).
    pub diameter: (f64, f64),
    /// Particle density in kg/m³.
    pub density: f64,
    /// Feed mass fraction.
    pub mass_fraction: f64,
    /// Electrical conductivity in S/m; `None` = insulator.
    pub conductivity: Option<f64>,
    /// Real Young's modulus in Pa.
    pub youngs_modulus: f64,
    /// Real Poisson's ratio.
    pub poisson_ratio: f64,
    /// Consumed as reductant (`true`) or as ore by melting (`false`); `None` = never consumed.
    pub reductant: Option<bool>,
    /// Static friction against its own kind.
    pub friction: f64,
    /// Restitution against its own kind.
    pub restitution: f64,
}

/// A furnace case at full scale, as `case.toml` holds it (with the time step the deck uses).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FurnaceCase {
    /// Short name (`base` or `three_material`).
    pub name: String,
    /// Furnace vessel radius `R_f`, m.
    pub furnace_radius: f64,
    /// Electrode radius `R_e`, m.
    pub electrode_radius: f64,
    /// Electrode pitch circle radius, m.
    pub pitch_radius: f64,
    /// Height of the electrode tip's lowest point above the bath `H_e`, m.
    pub tip_height: f64,
    /// Maximum burden height `H_f`, m (feed ports end here).
    pub burden_height: f64,
    /// Radii of the feed-port rings, m.
    pub feed_rings: Vec<f64>,
    /// Radius of a feed port (charge chute), m.
    pub feed_port_radius: f64,
    /// Materials.
    pub materials: Vec<Material>,
    /// Young's modulus the DEM uses for every particle and wall, Pa.
    pub dem_youngs_modulus: f64,
    /// Poisson's ratio the DEM uses.
    pub dem_poisson_ratio: f64,
    /// Dimensionless reaction temperature θ_rxn.
    pub theta_rxn: f64,
    /// Dimensionless melting temperature θ_melt.
    pub theta_melt: f64,
    /// Peak reductant consumption rate, 1/s.
    pub pc_max: f64,
    /// Peak ore consumption rate, 1/s.
    pub pm_max: f64,
    /// Linear scale reduction of the model: model length = full length / scale.
    pub scale: f64,
    /// DEM time step, s (set when the files are written).
    #[serde(default)]
    pub dt: f64,
}

/// Mesh files in the order of the deck's single `fix wall/gran mesh` (their 0-based index is
/// the mesh id in the wall contact dump), with the scene surface each one is.
pub const MESHES: [(&str, &str); 5] = [
    ("base", "base.stl"),
    ("electrode", "electrode.stl"),
    ("symmetry", "symmetry.stl"),
    ("electrode_plane", "electrode_plane.stl"),
    ("wall", "wall.stl"),
];

/// Rayleigh time in s of a sphere of radius `r` (m), density `rho` (kg/m³), Young's modulus
/// `y` (Pa) and Poisson ratio `nu`: `π r √(ρ/G) / (0.1631 ν + 0.8766)`, `G = Y / (2(1 + ν))`.
pub fn rayleigh_time(r: f64, rho: f64, y: f64, nu: f64) -> f64 {
    let g = y / (2.0 * (1.0 + nu));
    std::f64::consts::PI * r * (rho / g).sqrt() / (0.1631 * nu + 0.8766)
}

impl FurnaceCase {
    /// The DEM time step of `rca furnace` without `--dt`, s: 15 % of the Rayleigh time of the
    /// smallest particle (with the DEM's modulus), rounded down to two significant digits so
    /// that it reads well in decks and scenes.
    pub fn default_dt(&self) -> f64 {
        let t = self
            .materials
            .iter()
            .map(|m| {
                rayleigh_time(
                    0.5 * m.diameter.0,
                    m.density,
                    self.dem_youngs_modulus,
                    self.dem_poisson_ratio,
                )
            })
            .fold(f64::INFINITY, f64::min);
        let raw = 0.15 * t;
        let mag = 10f64.powf(raw.log10().floor() - 1.0);
        (raw / mag).floor() * mag
    }

    /// Reynolds et al. 2021, Table 1: two materials, 20 mm particles, tip at 0.75 m.
    pub fn base() -> Self {
        FurnaceCase {
            name: "base".into(),
            furnace_radius: 6.0,
            electrode_radius: 0.75,
            pitch_radius: 2.25,
            tip_height: 0.75,
            burden_height: 3.5,
            feed_rings: vec![1.5, 4.0],
            // Not given in the first paper; the second paper's charge chute radius.
            feed_port_radius: 0.44,
            materials: vec![
                Material {
                    name: "reductant".into(),
                    atom_type: 1,
                    diameter: (0.02, 0.02),
                    density: 900.0,
                    mass_fraction: 0.2,
                    conductivity: Some(5000.0),
                    youngs_modulus: 400e6,
                    poisson_ratio: 0.25,
                    reductant: Some(true),
                    friction: 0.75,
                    restitution: 0.75,
                },
                Material {
                    name: "ore".into(),
                    atom_type: 2,
                    diameter: (0.02, 0.02),
                    density: 1800.0,
                    mass_fraction: 0.8,
                    conductivity: None,
                    youngs_modulus: 400e6,
                    poisson_ratio: 0.25,
                    reductant: Some(false),
                    friction: 0.75,
                    restitution: 0.75,
                },
            ],
            dem_youngs_modulus: 5e6,
            dem_poisson_ratio: 0.25,
            theta_rxn: 0.45,
            theta_melt: 0.7,
            pc_max: 0.3,
            pm_max: 0.3,
            scale: 2.0,
            dt: 0.0,
        }
    }

    /// Baumgartner, Reynolds & Akdogan, Tables II–III: pellets, anthracite and flux; tip at
    /// 1.5 m, burden 4.8 m, chute radius 0.44 m, σ = 7500 S/m, model scaled down 5×. The
    /// paper gives a reductant feed fraction of 0.2; the split of the rest between pellets
    /// and flux is not given (0.7 / 0.1 here). Flux is consumed like ore.
    pub fn three_material() -> Self {
        let mut c = FurnaceCase::base();
        c.name = "three_material".into();
        c.tip_height = 1.5;
        c.burden_height = 4.8;
        c.scale = 5.0;
        c.materials = vec![
            Material {
                name: "pellets".into(),
                atom_type: 1,
                diameter: (0.010, 0.015),
                density: 3948.0,
                mass_fraction: 0.7,
                conductivity: None,
                youngs_modulus: 70.5e9,
                poisson_ratio: 0.25,
                reductant: Some(false),
                friction: 0.724,
                restitution: 0.48,
            },
            Material {
                name: "anthracite".into(),
                atom_type: 2,
                diameter: (0.015, 0.030),
                density: 1050.0,
                mass_fraction: 0.2,
                conductivity: Some(7500.0),
                youngs_modulus: 5.57e9,
                poisson_ratio: 0.22,
                reductant: Some(true),
                friction: 0.87,
                restitution: 0.39,
            },
            Material {
                name: "flux".into(),
                atom_type: 3,
                diameter: (0.020, 0.040),
                density: 2604.0,
                mass_fraction: 0.1,
                conductivity: None,
                youngs_modulus: 85e9,
                poisson_ratio: 0.17,
                reductant: Some(false),
                friction: 1.0,
                restitution: 0.37,
            },
        ];
        c
    }

    /// A case by name.
    pub fn by_name(name: &str) -> Option<Self> {
        match name {
            "base" => Some(Self::base()),
            "three_material" => Some(Self::three_material()),
            _ => None,
        }
    }

    /// A full-scale length in model units (m).
    pub fn model(&self, full: f64) -> f64 {
        full / self.scale
    }

    /// Height of the top of the model (meshes and electrode), m, model units: the burden
    /// height plus one electrode radius of headroom.
    pub fn top(&self) -> f64 {
        self.model(self.burden_height + self.electrode_radius)
    }

    /// Feed ports: (x, y) centres in model units, one per ring at 30° azimuth.
    pub fn feed_ports(&self) -> Vec<[f64; 2]> {
        let a = std::f64::consts::PI / 6.0;
        self.feed_rings
            .iter()
            .map(|&r| [self.model(r) * a.cos(), self.model(r) * a.sin()])
            .collect()
    }

    /// Checks the parameters describe a buildable sector.
    pub fn validate(&self) -> Result<(), CaseError> {
        let pos = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(CaseError::NotPositive { name, value })
            }
        };
        pos("scale", self.scale)?;
        pos("furnace radius", self.furnace_radius)?;
        pos("electrode radius", self.electrode_radius)?;
        pos("burden height", self.burden_height)?;
        if !(self.tip_height.is_finite() && self.tip_height >= 0.0) {
            return Err(CaseError::TipHeight(self.tip_height));
        }
        if self.pitch_radius + self.electrode_radius >= self.furnace_radius {
            return Err(CaseError::ElectrodeOutside);
        }
        if self.pitch_radius * (std::f64::consts::PI / 3.0).sin() <= self.electrode_radius {
            return Err(CaseError::ElectrodeCrossesSymmetry);
        }
        if self.tip_height >= self.burden_height {
            return Err(CaseError::TipAboveBurden);
        }
        let total: f64 = self.materials.iter().map(|m| m.mass_fraction).sum();
        if (total - 1.0).abs() > 1e-9 {
            return Err(CaseError::MassFractions(total));
        }
        for m in &self.materials {
            if !(m.diameter.0 > 0.0 && m.diameter.1 >= m.diameter.0) {
                return Err(CaseError::Diameter {
                    material: m.name.clone(),
                    range: m.diameter,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_cases_are_named() {
        let base = FurnaceCase::base();
        assert_eq!(base.validate(), Ok(()));
        let msg = |f: &dyn Fn(&mut FurnaceCase)| {
            let mut c = base.clone();
            f(&mut c);
            c.validate().unwrap_err().to_string()
        };
        assert_eq!(msg(&|c| c.scale = -2.0), "scale must be positive, got -2");
        assert_eq!(
            msg(&|c| c.tip_height = f64::NAN),
            "tip height must be >= 0 m, got NaN"
        );
        assert_eq!(
            msg(&|c| c.tip_height = c.burden_height),
            "the electrode tip is above the burden"
        );
        assert_eq!(
            msg(&|c| c.materials[0].diameter = (0.02, 0.01)),
            format!(
                "{}: diameter range (0.02, 0.01) is not valid",
                base.materials[0].name
            )
        );
        let mut heavy = base.clone();
        heavy.materials[0].mass_fraction += 0.5;
        let total: f64 = heavy.materials.iter().map(|m| m.mass_fraction).sum();
        assert_eq!(
            heavy.validate().unwrap_err().to_string(),
            format!("material mass fractions sum to {total}, not 1")
        );
    }

    #[test]
    fn default_dt_is_fifteen_percent_of_the_smallest_rayleigh_time() {
        // A 10 mm radius sphere of 1800 kg/m³ at Y = 5 MPa, ν = 0.25: G = 2 MPa,
        // π · 0.01 · √(1800 / 2e6) / (0.1631 · 0.25 + 0.8766) = 1.0274e-3 s.
        let t = rayleigh_time(0.01, 1800.0, 5e6, 0.25);
        assert!((t - 1.0274e-3).abs() < 1e-7, "{t}");
        let mut case = FurnaceCase::base();
        case.dem_youngs_modulus = 5e6;
        case.dem_poisson_ratio = 0.25;
        let smallest = case
            .materials
            .iter()
            .map(|m| rayleigh_time(0.5 * m.diameter.0, m.density, 5e6, 0.25))
            .fold(f64::INFINITY, f64::min);
        let dt = case.default_dt();
        // Rounded down to two significant digits.
        assert!(
            dt <= 0.15 * smallest && dt > 0.9 * 0.15 * smallest,
            "{dt} vs {smallest}"
        );
        let digits = dt / 10f64.powf(dt.log10().floor() - 1.0);
        assert!((digits - digits.round()).abs() < 1e-9, "{dt}");
    }
}
