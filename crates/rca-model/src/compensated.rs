//! Error-free transformations and a double-double accumulator, for residuals, currents and
//! series sums that must not lose the digits an ordinary sum would cancel, and for overlaps
//! of near-touching spheres computed exactly from their coordinates ([`gap`]).

/// `a + b = s + e` exactly (Knuth's TwoSum).
#[inline]
pub fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a − b = s + e` exactly.
#[inline]
pub fn two_diff(a: f64, b: f64) -> (f64, f64) {
    two_sum(a, -b)
}

/// `a · b = p + e` exactly (with a fused multiply-add).
#[inline]
pub fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// A double-double accumulator: the value is `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dd {
    hi: f64,
    lo: f64,
}

impl Dd {
    /// Adds `x` exactly up to double-double precision.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let (s, e) = two_sum(self.hi, x);
        let (hi, lo) = two_sum(s, e + self.lo);
        self.hi = hi;
        self.lo = lo;
    }

    /// Adds the exact product `a · b`.
    #[inline]
    pub fn add_prod(&mut self, a: f64, b: f64) {
        let (p, e) = two_prod(a, b);
        let (s, e2) = two_sum(self.hi, p);
        let (hi, lo) = two_sum(s, e2 + e + self.lo);
        self.hi = hi;
        self.lo = lo;
    }

    /// Adds `g · d` for a double-double `d` (the `hi` product exactly, the `lo` one rounded).
    #[inline]
    pub fn add_scaled(&mut self, g: f64, d: Dd) {
        self.add_prod(g, d.hi);
        self.add(g * d.lo);
    }

    /// `(a_hi + a_lo) − (b_hi + b_lo)` in double-double.
    #[inline]
    pub fn diff(a_hi: f64, a_lo: f64, b_hi: f64, b_lo: f64) -> Dd {
        let (s, e) = two_sum(a_hi, -b_hi);
        let e = e + (a_lo - b_lo);
        let hi = s + e;
        Dd {
            hi,
            lo: e - (hi - s),
        }
    }

    /// The low part (`|lo| ≤ ulp(hi)/2`).
    #[inline]
    pub fn lo(self) -> f64 {
        self.lo
    }

    /// The high part.
    #[inline]
    pub fn hi(self) -> f64 {
        self.hi
    }

    /// The value rounded to f64.
    #[inline]
    pub fn value(self) -> f64 {
        self.hi + self.lo
    }
}

/// Below this fraction of the lengths it comes from, an overlap is recomputed exactly from the
/// coordinates ([`gap`], [`dot`]); above it the plain double result is already within 1e-12
/// of the exact one. For two spheres the plain overlap's absolute error is at most about
/// 6 ε (r_a + r_b) (each coordinate difference, square, sum and the square root correctly
/// rounded), and 6 ε / 1e-3 ≈ 7e-13; the surface shapes and periodic images scale it by the
/// lengths their own arithmetic rounds at. Real beds have most overlaps above it, so the exact
/// path costs little (docs/numerics.md §7).
pub const EXACT_BELOW: f64 = 1e-3;

/// `S − |d|` (m) for a length `S = s.0 + s.1` and a vector `d` whose components are given
/// exactly as `hi + lo` pairs (from [`two_diff`] of the coordinates), with a relative error of
/// a few ulps however small the result is against `S`: `(S² − |d|²) / (S + |d|)`, the
/// numerator in double-double (its error is a few `ε² S²`, so the quotient's relative error is
/// `≈ 2ε + ε² S / gap`). The overlap of two spheres is `gap(two_sum(r_a, r_b), [two_diff(x_b,
/// x_a), …])`.
pub fn gap(s: (f64, f64), d: &[(f64, f64)]) -> f64 {
    let mut num = Dd::default();
    num.add_prod(s.0, s.0);
    // (h + l)² = h² + 2hl + l²; l² ≤ ε² h² / 4 is below the double-double's own rounding.
    num.add(2.0 * s.0 * s.1);
    let mut norm2 = 0.0;
    for &(h, l) in d {
        num.add_prod(-h, h);
        num.add(-2.0 * h * l);
        norm2 += h * h;
    }
    num.value() / (s.0 + s.1 + norm2.sqrt())
}

/// `Σ a_k b_k` with the `a_k` given exactly as `hi + lo` pairs, in double-double: a signed
/// distance `(p − q) · n` to a plane, exact for the given doubles up to `ε²` of its terms.
pub fn dot(a: &[(f64, f64)], b: &[f64]) -> Dd {
    let mut acc = Dd::default();
    for (&(h, l), &x) in a.iter().zip(b) {
        acc.add_prod(h, x);
        acc.add(l * x);
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_what_a_plain_sum_loses() {
        let mut d = Dd::default();
        let mut plain = 0.0;
        for x in [1e16, 1.0, -1e16, 1.0] {
            d.add(x);
            plain += x;
        }
        assert_eq!(d.value(), 2.0);
        assert_ne!(plain, 2.0);
        let mut p = Dd::default();
        p.add_prod(1.0 + f64::EPSILON, 1.0 - f64::EPSILON);
        p.add(-1.0);
        assert_eq!(p.value(), -f64::EPSILON * f64::EPSILON);
    }
}
