//! Particle consumption around electrode tips (docs/model.md §5; Reynolds et al. 2021, eqs. 7,
//! 10–13). Written once here and used by the Rust DEM; the LIGGGHTS fix
//! (`liggghts_inputs/consume/`) implements the same law in C++ and is tested against this one.
//!
//! The tip is a sphere of radius `R_e` (m); `δ = r/R_e ≥ 1` is the dimensionless distance
//! from its centre. With power `P/P0 = δ⁻⁴` and temperature `θ = 2/δ − 1/δ²`:
//!
//! ```text
//! θ < θ_rxn:            p_c = 0,               p_m = 0
//! θ_rxn ≤ θ < θ_melt:   p_c = p_c,max δ⁻⁴,     p_m = 0
//! θ ≥ θ_melt:           p_c = p_c,max δ⁻⁴,     p_m = p_m,max (θ − θ_melt)/(1 − θ_melt)
//! ```
//!
//! Rates are "particles per particle per second" (1/s); a candidate is removed in a step of
//! `Δt` seconds with probability `1 − exp(−p Δt)`. Points inside the tip sphere (`δ < 1`) are
//! taken at `δ = 1`. With several tips the nearest one is used; since every rate decreases
//! with `δ`, that is also the largest rate.

/// Parameters of the consumption law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsumptionLaw {
    /// Dimensionless reaction temperature `θ_rxn` (base case 0.45).
    pub theta_rxn: f64,
    /// Dimensionless ore melting temperature `θ_melt` (base case 0.7), `θ_rxn ≤ θ_melt < 1`.
    pub theta_melt: f64,
    /// Peak reductant consumption rate `p_c,max` in 1/s (base case 0.3).
    pub pc_max: f64,
    /// Peak ore consumption rate `p_m,max` in 1/s (base case 0.3).
    pub pm_max: f64,
}

/// Consumption rates at one point, 1/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// Reductant (reaction) rate `p_c`, 1/s.
    pub reductant: f64,
    /// Ore (melting) rate `p_m`, 1/s.
    pub ore: f64,
}

/// A [`ConsumptionLaw`] whose parameters are out of range ([`ConsumptionLaw::validate`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LawError {
    /// The temperatures are not ordered `0 < θ_rxn ≤ θ_melt < 1`.
    #[error(
        "need 0 < theta_rxn <= theta_melt < 1, got theta_rxn = {theta_rxn}, theta_melt = {theta_melt}"
    )]
    Temperatures {
        /// The reaction temperature given.
        theta_rxn: f64,
        /// The melting temperature given.
        theta_melt: f64,
    },
    /// A peak rate that is negative or not finite.
    #[error("{name} must be a finite rate >= 0 (1/s), got {value}")]
    Rate {
        /// `pc_max` or `pm_max`.
        name: &'static str,
        /// The rate given, 1/s.
        value: f64,
    },
}

/// Dimensionless temperature `θ = 2/δ − 1/δ²` (1 at the tip surface, → 0 far away).
pub fn theta(delta: f64) -> f64 {
    let d = delta.max(1.0);
    (2.0 * d - 1.0) / (d * d)
}

/// The `δ ≥ 1` at which `θ` takes the value `theta` (0 < θ ≤ 1): `(1 + √(1 − θ))/θ`.
pub fn zone_radius(theta: f64) -> f64 {
    (1.0 + (1.0 - theta).sqrt()) / theta
}

/// Probability that a particle with rate `p` (1/s) is removed in `dt` seconds:
/// `1 − exp(−p dt)`, computed with `expm1` so tiny `p dt` keeps its digits.
pub fn removal_probability(p: f64, dt: f64) -> f64 {
    -(-p * dt).exp_m1()
}

impl ConsumptionLaw {
    /// The base case of Reynolds et al. 2021, Table 1.
    pub const BASE_CASE: ConsumptionLaw = ConsumptionLaw {
        theta_rxn: 0.45,
        theta_melt: 0.7,
        pc_max: 0.3,
        pm_max: 0.3,
    };

    /// Checks `0 < θ_rxn ≤ θ_melt < 1` and non-negative finite rates.
    pub fn validate(&self) -> Result<(), LawError> {
        if !(self.theta_rxn > 0.0 && self.theta_rxn <= self.theta_melt && self.theta_melt < 1.0) {
            return Err(LawError::Temperatures {
                theta_rxn: self.theta_rxn,
                theta_melt: self.theta_melt,
            });
        }
        for (name, v) in [("pc_max", self.pc_max), ("pm_max", self.pm_max)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(LawError::Rate { name, value: v });
            }
        }
        Ok(())
    }

    /// Rates at dimensionless distance `delta` from the tip centre.
    pub fn rates(&self, delta: f64) -> Rates {
        let d = delta.max(1.0);
        let th = theta(d);
        if th < self.theta_rxn {
            return Rates {
                reductant: 0.0,
                ore: 0.0,
            };
        }
        let d2 = d * d;
        let reductant = self.pc_max / (d2 * d2);
        let ore = if th >= self.theta_melt {
            self.pm_max * (th - self.theta_melt) / (1.0 - self.theta_melt)
        } else {
            0.0
        };
        Rates { reductant, ore }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zone_radii_of_the_base_case() {
        // docs/model.md §5: δ_melt = 2.211 (θ_melt 0.7), δ_rxn = 3.870 (θ_rxn 0.45).
        assert!(
            (zone_radius(0.7) - 2.211).abs() < 5e-4,
            "{}",
            zone_radius(0.7)
        );
        assert!(
            (zone_radius(0.45) - 3.870).abs() < 5e-4,
            "{}",
            zone_radius(0.45)
        );
        for th in [0.1, 0.45, 0.7, 0.99] {
            assert!((theta(zone_radius(th)) - th).abs() < 1e-15);
        }
    }

    #[test]
    fn rates_by_zone() {
        let law = ConsumptionLaw::BASE_CASE;
        assert_eq!(law.rates(0.5), law.rates(1.0));
        let tip = law.rates(1.0);
        assert_eq!(
            tip,
            Rates {
                reductant: 0.3,
                ore: 0.3
            }
        );
        let mid = law.rates(3.0); // θ = 5/9 ≈ 0.556: reaction only
        assert_eq!(mid.ore, 0.0);
        assert!((mid.reductant - 0.3 / 81.0).abs() < 1e-17);
        let melt = law.rates(1.5); // θ = 8/9
        assert!((melt.ore - 0.3 * (8.0 / 9.0 - 0.7) / 0.3).abs() < 1e-15);
        assert_eq!(
            law.rates(4.0),
            Rates {
                reductant: 0.0,
                ore: 0.0
            }
        ); // θ = 7/16 < 0.45
        assert!(law.validate().is_ok());
        assert!(
            ConsumptionLaw {
                theta_melt: 0.3,
                ..law
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn law_errors_name_the_values() {
        let law = ConsumptionLaw::BASE_CASE;
        let melt = ConsumptionLaw {
            theta_melt: 0.3,
            ..law
        };
        assert_eq!(
            melt.validate().unwrap_err().to_string(),
            "need 0 < theta_rxn <= theta_melt < 1, got theta_rxn = 0.45, theta_melt = 0.3"
        );
        let rate = ConsumptionLaw {
            pm_max: f64::NAN,
            ..law
        };
        assert_eq!(
            rate.validate().unwrap_err().to_string(),
            "pm_max must be a finite rate >= 0 (1/s), got NaN"
        );
    }

    #[test]
    fn removal_probability_keeps_small_values() {
        assert_eq!(removal_probability(0.0, 1.0), 0.0);
        let p = removal_probability(0.3, 2e-5);
        assert!((p - 6e-6 * (1.0 - 3e-6)).abs() < 1e-16);
        assert!((removal_probability(1e6, 1.0) - 1.0).abs() < 1e-15);
    }
}
