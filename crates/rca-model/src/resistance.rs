//! Constriction resistance of touching spheres (docs/model.md §1, eq. 14) and of a sphere against
//! a flat conducting wall (docs/model.md §3.5).
//!
//! For spheres `i`, `j` with radii `r_i`, `r_j`, centre distance `r_ij` and overlap
//! `δ = r_i + r_j − r_ij > 0`, the contact plane lies at `d_i` from centre `i`, and
//!
//! ```text
//! Ω_ij = artanh(d_i/r_i)/(π σ_i r_i) + artanh(d_j/r_j)/(π σ_j r_j)
//! ```
//!
//! As `δ → 0`, `d_i/r_i → 1` and `1 − d_i/r_i` computed by subtraction loses every digit. We
//! never form it: with `s_i = r_i − d_i = δ (r_ij + r_j − r_i)/(2 r_ij)` (an exact identity),
//!
//! ```text
//! artanh(d_i/r_i) = ½ ln((2 r_i − s_i)/s_i)
//! ```
//!
//! which is accurate to a few ulps for any `δ/r` down to the smallest normal number.
//!
//! **Deep overlap.** When `d_i ≤ 0` (a small sphere whose centre is past the contact plane,
//! `r_ij² ≤ r_j² − r_i²`, including full containment) the half-term of `i` would be zero or
//! negative. [`DeepOverlapPolicy::Clamp`] (the default) moves the contact plane to the centre of
//! `i`: the half-term of `i` is 0 and that of `j` is `artanh(r_ij/r_j)/(π σ_j r_j)`. This is
//! continuous at `d_i = 0` and always positive. [`DeepOverlapPolicy::Reject`] makes it an error.

use std::f64::consts::PI;

/// What to do with a contact whose geometry gives a non-positive half-resistance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DeepOverlapPolicy {
    /// Clamp the contact plane to the centre of the deep particle (see the module docs) and
    /// flag the contact as deep so it can be counted.
    #[default]
    Clamp,
    /// Return [`ResistanceError::DeepOverlap`].
    Reject,
}

/// Errors from the resistance formulas. The caller adds file, frame and particle ids.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ResistanceError {
    /// A radius that is zero, negative or not finite.
    #[error("radius must be positive and finite, got {0} m")]
    BadRadius(f64),
    /// A conductivity that is zero, negative or not finite.
    #[error("conductivity must be positive and finite, got {0} S/m")]
    BadConductivity(f64),
    /// An overlap or distance that is NaN or infinite.
    #[error("overlap must be finite, got {0} m")]
    BadOverlap(f64),
    /// The two centres coincide (or the overlap exceeds the sum of radii).
    #[error("coincident centres: centre distance {0} m")]
    CoincidentCentres(f64),
    /// Deep overlap under [`DeepOverlapPolicy::Reject`].
    #[error("deep overlap: the contact plane is at or behind a particle centre (d/r = {0})")]
    DeepOverlap(f64),
}

/// A contact resistance and whether the deep-overlap policy was applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairResistance {
    /// Resistance in Ω; `> 0` and finite for touching spheres.
    pub ohm: f64,
    /// True when the geometry was deep and [`DeepOverlapPolicy::Clamp`] was applied.
    pub deep: bool,
}

/// A particle-side half-term against a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfTerm {
    /// Resistance in Ω; `0` means an ideal contact (the deep policy put the plane at the centre).
    pub ohm: f64,
    /// True when the centre was on or behind the wall and the policy was applied.
    pub deep: bool,
}

/// `artanh(1 − u)` for `0 < u < 2`, computed without forming `1 − u` where it would cancel.
fn artanh_one_minus(u: f64) -> f64 {
    if u < 0.5 {
        0.5 * ((2.0 - u) / u).ln()
    } else {
        // (2 − u)/u = 1 + 2(1 − u)/u; here 1 − u is exact (Sterbenz) for u in [0.5, 2].
        0.5 * (2.0 * (1.0 - u) / u).ln_1p()
    }
}

fn check_radius(r: f64) -> Result<(), ResistanceError> {
    if r.is_finite() && r > 0.0 {
        Ok(())
    } else {
        Err(ResistanceError::BadRadius(r))
    }
}

fn check_sigma(s: f64) -> Result<(), ResistanceError> {
    if s.is_finite() && s > 0.0 {
        Ok(())
    } else {
        Err(ResistanceError::BadConductivity(s))
    }
}

/// Resistance in Ω between two touching spheres (eq. 14), from their radii `r_i`, `r_j` (m),
/// conductivities `sigma_i`, `sigma_j` (S/m) and overlap `delta = r_i + r_j − r_ij` (m).
///
/// Passing the overlap rather than the centre distance is what keeps tiny overlaps exact: a
/// DEM's own `delta` output carries all its digits, while `r_i + r_j − r_ij` would not.
/// Returns `Ok(None)` when `delta ≤ 0` (not touching: zero conductance).
pub fn pair_resistance(
    r_i: f64,
    r_j: f64,
    sigma_i: f64,
    sigma_j: f64,
    delta: f64,
    policy: DeepOverlapPolicy,
) -> Result<Option<PairResistance>, ResistanceError> {
    check_radius(r_i)?;
    check_radius(r_j)?;
    check_sigma(sigma_i)?;
    check_sigma(sigma_j)?;
    if !delta.is_finite() {
        return Err(ResistanceError::BadOverlap(delta));
    }
    if delta <= 0.0 {
        return Ok(None);
    }
    let r_ij = (r_i + r_j) - delta;
    if r_ij.is_nan() || r_ij <= 0.0 {
        return Err(ResistanceError::CoincidentCentres(r_ij));
    }
    // s = r − d for each side; s_i + s_j = δ exactly in real arithmetic.
    let s_i = delta * ((r_ij + r_j) - r_i) / (2.0 * r_ij);
    let s_j = delta * ((r_ij + r_i) - r_j) / (2.0 * r_ij);
    let deep_i = s_i >= r_i;
    let deep_j = s_j >= r_j;
    if deep_i || deep_j {
        if policy == DeepOverlapPolicy::Reject {
            let d_over_r = if deep_i {
                1.0 - s_i / r_i
            } else {
                1.0 - s_j / r_j
            };
            return Err(ResistanceError::DeepOverlap(d_over_r));
        }
        // The contact plane moves to the centre of the deep sphere; the other sphere's
        // half-term is evaluated at d = r_ij (< its radius in both deep cases).
        let (r_o, sigma_o) = if deep_i {
            (r_j, sigma_j)
        } else {
            (r_i, sigma_i)
        };
        let x = r_ij / r_o;
        let half = 0.5 * ((r_o + r_ij) / (r_o - r_ij)).ln() / (PI * sigma_o * r_o);
        debug_assert!(x < 1.0);
        return Ok(Some(PairResistance {
            ohm: half,
            deep: true,
        }));
    }
    let half_i = artanh_one_minus(s_i / r_i) / (PI * sigma_i * r_i);
    let half_j = artanh_one_minus(s_j / r_j) / (PI * sigma_j * r_j);
    Ok(Some(PairResistance {
        ohm: half_i + half_j,
        deep: false,
    }))
}

/// Half-term resistance in Ω of a sphere of radius `r` (m) and conductivity `sigma` (S/m)
/// against a flat wall, with overlap `delta = r − d` (m), `d` the centre-to-wall distance:
/// `artanh(d/r)/(π σ r)` (docs/model.md §3.5, the wall as an infinite flat body).
///
/// `Ok(None)` when `delta ≤ 0` (not touching). A centre on or behind the wall (`delta ≥ r`)
/// is deep: under `Clamp` it gives an ideal contact (`ohm = 0`, `deep = true`).
pub fn wall_half_resistance(
    r: f64,
    sigma: f64,
    delta: f64,
    policy: DeepOverlapPolicy,
) -> Result<Option<HalfTerm>, ResistanceError> {
    check_radius(r)?;
    check_sigma(sigma)?;
    if !delta.is_finite() {
        return Err(ResistanceError::BadOverlap(delta));
    }
    if delta <= 0.0 {
        return Ok(None);
    }
    if delta >= r {
        return match policy {
            DeepOverlapPolicy::Reject => Err(ResistanceError::DeepOverlap(1.0 - delta / r)),
            DeepOverlapPolicy::Clamp => Ok(Some(HalfTerm {
                ohm: 0.0,
                deep: true,
            })),
        };
    }
    let ohm = artanh_one_minus(delta / r) / (PI * sigma * r);
    Ok(Some(HalfTerm { ohm, deep: false }))
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLAMP: DeepOverlapPolicy = DeepOverlapPolicy::Clamp;

    fn pair(r_i: f64, r_j: f64, dist: f64) -> f64 {
        pair_resistance(r_i, r_j, 1.0, 1.0, r_i + r_j - dist, CLAMP)
            .unwrap()
            .unwrap()
            .ohm
    }

    /// Eq. 14 evaluated the naive way, for comparison where it is well conditioned.
    fn naive(r_i: f64, r_j: f64, s_i: f64, s_j: f64, r_ij: f64) -> f64 {
        let d_i = (r_i * r_i - r_j * r_j + r_ij * r_ij) / (2.0 * r_ij);
        let d_j = r_ij - d_i;
        (d_i / r_i).atanh() / (PI * s_i * r_i) + (d_j / r_j).atanh() / (PI * s_j * r_j)
    }

    #[test]
    fn issue_reference_values() {
        // Unit conductivity: r = 1, 1 at distance 1.99 → 1.90635; r = 1, 2 at 2.99 → 1.4714.
        assert!(
            (pair(1.0, 1.0, 1.99) - 1.90635).abs() < 5e-6,
            "{}",
            pair(1.0, 1.0, 1.99)
        );
        assert!(
            (pair(1.0, 2.0, 2.99) - 1.4714).abs() < 5e-5,
            "{}",
            pair(1.0, 2.0, 2.99)
        );
        // Closed form for equal spheres: 2 artanh(1 − δ/2)/π.
        let exact = 2.0 * (1.0f64 - 0.005).atanh() / PI;
        assert!((pair(1.0, 1.0, 1.99) - exact).abs() / exact < 1e-14);
    }

    #[test]
    fn agrees_with_naive_form_where_it_is_well_conditioned() {
        for &(ri, rj, dist, si, sj) in &[
            (1.0, 1.0, 1.5, 2.0, 3.0),
            (0.01, 0.012, 0.02, 5000.0, 10.0),
            (1.0, 3.0, 3.2, 1.0, 1.0),
        ] {
            let fast = pair_resistance(ri, rj, si, sj, ri + rj - dist, CLAMP)
                .unwrap()
                .unwrap();
            let slow = naive(ri, rj, si, sj, dist);
            assert!((fast.ohm - slow).abs() / slow < 1e-13, "{ri} {rj} {dist}");
            assert!(!fast.deep);
        }
    }

    #[test]
    fn tiny_overlap_is_finite_and_accurate() {
        // δ = 1e-12 r: asymptotically Ω ≈ 2·½ ln(4/δ')/π with δ' = δ/2 per side for equal
        // spheres: artanh(1 − u) = ½ ln((2 − u)/u), u = δ/(2r).
        let r = 1.0;
        let delta = 1e-12;
        let got = pair_resistance(r, r, 1.0, 1.0, delta, CLAMP)
            .unwrap()
            .unwrap()
            .ohm;
        let u = delta / 2.0;
        let exact = 2.0 * 0.5 * ((2.0 - u) / u).ln() / PI;
        assert!(got.is_finite());
        assert!((got - exact).abs() / exact < 1e-14, "{got} vs {exact}");
        // The naive form has lost every digit by then.
        let naive_val = naive(r, r, 1.0, 1.0, 2.0 * r - delta);
        assert!((naive_val - exact).abs() / exact > 1e-6);
    }

    #[test]
    fn not_touching_gives_none() {
        assert_eq!(
            pair_resistance(1.0, 1.0, 1.0, 1.0, 0.0, CLAMP).unwrap(),
            None
        );
        assert_eq!(
            pair_resistance(1.0, 1.0, 1.0, 1.0, -1e-3, CLAMP).unwrap(),
            None
        );
        assert_eq!(wall_half_resistance(1.0, 1.0, 0.0, CLAMP).unwrap(), None);
    }

    #[test]
    fn deep_overlap_is_positive_clamped_and_continuous() {
        // r_i = 0.1 inside r_j = 1: deep when r_ij² ≤ 1 − 0.01.
        let (ri, rj) = (0.1f64, 1.0f64);
        let boundary: f64 = (rj * rj - ri * ri).sqrt();
        let just_out = pair_resistance(ri, rj, 1.0, 1.0, ri + rj - boundary * (1.0 + 1e-9), CLAMP)
            .unwrap()
            .unwrap();
        let just_in = pair_resistance(ri, rj, 1.0, 1.0, ri + rj - boundary * (1.0 - 1e-9), CLAMP)
            .unwrap()
            .unwrap();
        assert!(!just_out.deep && just_in.deep);
        assert!((just_out.ohm - just_in.ohm).abs() / just_in.ohm < 1e-6);
        for dist in [0.5, 0.1, 0.01, 1e-6] {
            let res = pair_resistance(ri, rj, 1.0, 1.0, ri + rj - dist, CLAMP)
                .unwrap()
                .unwrap();
            assert!(
                res.deep && res.ohm > 0.0 && res.ohm.is_finite(),
                "{dist}: {res:?}"
            );
        }
        // Same answer with the roles swapped.
        let a = pair_resistance(ri, rj, 2.0, 3.0, 0.6, CLAMP)
            .unwrap()
            .unwrap();
        let b = pair_resistance(rj, ri, 3.0, 2.0, 0.6, CLAMP)
            .unwrap()
            .unwrap();
        assert_eq!(a, b);
        assert!(matches!(
            pair_resistance(ri, rj, 1.0, 1.0, 0.6, DeepOverlapPolicy::Reject),
            Err(ResistanceError::DeepOverlap(_))
        ));
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(pair_resistance(0.0, 1.0, 1.0, 1.0, 0.1, CLAMP).is_err());
        assert!(pair_resistance(1.0, -1.0, 1.0, 1.0, 0.1, CLAMP).is_err());
        assert!(pair_resistance(1.0, 1.0, 1.0, 1.0, f64::NAN, CLAMP).is_err());
        assert!(pair_resistance(1.0, 1.0, 0.0, 1.0, 0.1, CLAMP).is_err());
        assert!(matches!(
            pair_resistance(1.0, 1.0, 1.0, 1.0, 2.0, CLAMP),
            Err(ResistanceError::CoincidentCentres(_))
        ));
    }

    #[test]
    fn wall_half_term() {
        // d = 0.9 r: artanh(0.9)/(π σ r).
        let h = wall_half_resistance(0.5, 2.0, 0.05, CLAMP)
            .unwrap()
            .unwrap();
        let exact = 0.9f64.atanh() / (PI * 2.0 * 0.5);
        assert!((h.ohm - exact).abs() / exact < 1e-14);
        // The wall term is half of the pair term of two equal spheres at the same plane.
        let p = pair_resistance(0.5, 0.5, 2.0, 2.0, 0.1, CLAMP)
            .unwrap()
            .unwrap();
        assert!((2.0 * h.ohm - p.ohm).abs() / p.ohm < 1e-14);
        let deep = wall_half_resistance(0.5, 2.0, 0.6, CLAMP).unwrap().unwrap();
        assert_eq!(
            deep,
            HalfTerm {
                ohm: 0.0,
                deep: true
            }
        );
        assert!(wall_half_resistance(0.5, 2.0, 0.6, DeepOverlapPolicy::Reject).is_err());
    }
}
