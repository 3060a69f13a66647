//! Error-free transformations and a double-double accumulator, for residuals, currents and
//! series sums that must not lose the digits an ordinary sum would cancel.

/// `a + b = s + e` exactly (Knuth's TwoSum).
#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a · b = p + e` exactly (with a fused multiply-add).
#[inline]
pub(crate) fn two_prod(a: f64, b: f64) -> (f64, f64) {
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
