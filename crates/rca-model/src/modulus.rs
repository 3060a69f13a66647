//! Young's-modulus correction of DEM overlaps (docs/model.md §2, eqs. 15–16).
//!
//! DEM runs use a softened Young's modulus, so overlaps are too large. Holding the Hertz
//! normal force `F = 4/3 Y* sqrt(R*) δ^{3/2}` fixed, the overlap scales as `Y*^{-2/3}`:
//!
//! ```text
//! 1/Y*_ij = (1 − ν_i²)/Y_i + (1 − ν_j²)/Y_j
//! δ_true  = δ_sim · (Y*_sim / Y*_true)^{2/3}
//! ```

/// Elastic properties of one body (a particle material or a wall).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticProps {
    /// Young's modulus in Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio (dimensionless).
    pub poisson_ratio: f64,
}

impl ElasticProps {
    /// The compliance `(1 − ν²)/Y` in 1/Pa.
    pub fn compliance(&self) -> f64 {
        (1.0 - self.poisson_ratio * self.poisson_ratio) / self.youngs_modulus
    }
}

/// Effective (pairwise) modulus `Y*` in Pa of two bodies in contact: `1/Y* = Σ (1 − ν²)/Y`.
pub fn effective_modulus(a: ElasticProps, b: ElasticProps) -> f64 {
    1.0 / (a.compliance() + b.compliance())
}

/// The factor `(Y*_sim / Y*_true)^{2/3}` that maps a DEM overlap to the overlap the real
/// materials would have under the same Hertz force.
///
/// `sim_*` are the moduli the DEM used; `true_*` the real ones. Equal moduli give exactly 1.
pub fn overlap_correction_factor(
    sim_i: ElasticProps,
    sim_j: ElasticProps,
    true_i: ElasticProps,
    true_j: ElasticProps,
) -> f64 {
    let ratio = effective_modulus(sim_i, sim_j) / effective_modulus(true_i, true_j);
    if ratio == 1.0 {
        1.0
    } else {
        ratio.powf(2.0 / 3.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn props(y: f64, nu: f64) -> ElasticProps {
        ElasticProps {
            youngs_modulus: y,
            poisson_ratio: nu,
        }
    }

    #[test]
    fn base_case_factor_is_0_0539() {
        // docs/model.md §2: Y_sim = 5 MPa, Y_true = 400 MPa, ν = 0.25 for both → (5/400)^{2/3}.
        let sim = props(5e6, 0.25);
        let tru = props(400e6, 0.25);
        let f = overlap_correction_factor(sim, sim, tru, tru);
        assert!((f - (5.0f64 / 400.0).powf(2.0 / 3.0)).abs() < 1e-15);
        assert!((f - 0.0539).abs() < 5e-5, "{f}");
    }

    #[test]
    fn pairwise_modulus_mixes_both_materials() {
        // A reductant (400 MPa) against a 40 MPa body: Y* is the harmonic combination, not
        // either material's own value.
        let a = props(400e6, 0.25);
        let b = props(40e6, 0.3);
        let y = effective_modulus(a, b);
        let expect = 1.0 / ((1.0 - 0.0625) / 400e6 + (1.0 - 0.09) / 40e6);
        assert!((y - expect).abs() / expect < 1e-15);
        let sim = props(5e6, 0.25);
        let f = overlap_correction_factor(sim, sim, a, b);
        let ysim = 1.0 / (2.0 * (1.0 - 0.0625) / 5e6);
        assert!((f - (ysim / expect).powf(2.0 / 3.0)).abs() < 1e-15);
    }
}
