//! Optional interface terms in series with a contact (off by default; `docs/model.md` §7).
//!
//! The papers' eq. 14 treats two touching spheres as truncated bodies joined over their
//! lens-shaped overlap and ignore the contact resistance at the shared surface (Reynolds et al.
//! 2021 §3, citing Dijs 1979 and Eidem et al. 2009). These are the two classical terms of
//! R. Holm, *Electric Contacts* (4th ed., Springer 1967, §4–§6) for a circular spot of radius
//! `a`:
//! - constriction of the current lines into the spot, between two half-spaces of
//!   conductivities σ_i and σ_j: `(1/σ_i + 1/σ_j) / (4a)`, i.e. `1/(2σa)` for one material;
//!   against a perfectly conducting electrode only the particle's half, `1/(4σa)`;
//! - a surface film of areal resistivity ρ_f (Ω·m²) over the spot: `ρ_f / (π a²)`.
//!
//! The spot radius is Hertz's, `a = √(r* δ)` with `r* = r_i r_j / (r_i + r_j)` (a wall: `r_i`)
//! and δ the (modulus-corrected) overlap, the radius of the pressed area of two elastic spheres.

/// Hertz contact radius `√(r* δ)` in m, for effective radius `r_eff_m` (m) and overlap `delta_m`
/// (m, > 0).
pub fn hertz_contact_radius(r_eff_m: f64, delta_m: f64) -> f64 {
    (r_eff_m * delta_m).sqrt()
}

/// Effective radius `r_i r_j / (r_i + r_j)` in m, written so that neither product overflows.
pub fn effective_radius(r_i: f64, r_j: f64) -> f64 {
    r_i / (1.0 + r_i / r_j)
}

/// Holm's constriction resistance in Ω of a spot of radius `a_m` between two bodies of
/// conductivities `sigma_i`, `sigma_j` (S/m); `f64::INFINITY` for a conductivity that is
/// infinite (a perfect conductor contributes nothing: pass `f64::INFINITY`).
pub fn holm_constriction(sigma_i: f64, sigma_j: f64, a_m: f64) -> f64 {
    (1.0 / sigma_i + 1.0 / sigma_j) / (4.0 * a_m)
}

/// Film resistance in Ω of a spot of radius `a_m` (m) covered by a film of areal resistivity
/// `rho_film` (Ω·m²).
pub fn film_resistance(rho_film: f64, a_m: f64) -> f64 {
    rho_film / (std::f64::consts::PI * a_m * a_m)
}

/// The scene's interface terms added to a contact's resistance `ohm` (Ω): Holm's constriction
/// when `holm`, then the film `rho_film` (Ω·m²), over the spot of radius `spot_m()` (m; only
/// evaluated when a term applies). `sigma_j` is `f64::INFINITY` for an electrode. The one
/// place both the pair and the wall contacts take the terms from, in this order of additions.
pub fn with_interface_terms(
    ohm: f64,
    holm: bool,
    sigma_i: f64,
    sigma_j: f64,
    rho_film: f64,
    spot_m: impl FnOnce() -> f64,
) -> f64 {
    if !(holm || rho_film > 0.0) {
        return ohm;
    }
    let a = spot_m();
    let mut ohm = ohm;
    if holm {
        ohm += holm_constriction(sigma_i, sigma_j, a);
    }
    ohm + film_resistance(rho_film, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holm_forms() {
        // One material: 1/(2σa).
        let (s, a) = (5000.0, 1e-4);
        assert!((holm_constriction(s, s, a) - 1.0 / (2.0 * s * a)).abs() < 1e-15);
        // Against a perfect conductor: half of that.
        assert!((holm_constriction(s, f64::INFINITY, a) - 1.0 / (4.0 * s * a)).abs() < 1e-15);
        // Two equal spheres r pressed by δ: r* = r/2, a = √(rδ/2).
        let (r, d) = (0.01, 1e-6);
        let a = hertz_contact_radius(effective_radius(r, r), d);
        assert!((a - (r * d / 2.0).sqrt()).abs() < 1e-18);
        // A wall is a sphere of infinite radius.
        assert_eq!(effective_radius(r, f64::INFINITY), r);
        assert!((film_resistance(1e-8, a) - 1e-8 / (std::f64::consts::PI * a * a)).abs() < 1e-12);
    }
}
