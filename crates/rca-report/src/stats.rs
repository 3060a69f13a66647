//! Count, mean, sample standard deviation, minimum and maximum of the finite values of a
//! column. Non-finite values (`inf` of an open circuit, `nan`, an empty field) are counted
//! in `n_excluded` and take no part in the rest.

/// Statistics of one column over one group's window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Finite values.
    pub n: usize,
    /// Values left out: `inf`, `-inf`, `nan` or empty.
    pub n_excluded: usize,
    /// Arithmetic mean of the finite values (`None` when `n = 0`).
    pub mean: Option<f64>,
    /// Sample standard deviation, √(Σ(x − mean)² / (n − 1)) (`None` when `n < 2`).
    pub sd: Option<f64>,
    /// Smallest finite value.
    pub min: Option<f64>,
    /// Largest finite value.
    pub max: Option<f64>,
}

impl Stats {
    /// Statistics of `values`. The mean is a compensated (Neumaier) sum divided by n; the
    /// variance is the corrected two-pass formula (Σd² − (Σd)²/n)/(n − 1) with d = x − mean,
    /// which removes the rounding error of the mean to first order and cannot cancel
    /// catastrophically as the one-pass Σx² − n·mean² does.
    pub fn of(values: &[f64]) -> Stats {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let n = finite.len();
        let n_excluded = values.len() - n;
        if n == 0 {
            return Stats {
                n,
                n_excluded,
                mean: None,
                sd: None,
                min: None,
                max: None,
            };
        }
        // Work on values scaled by a power of two near the largest magnitude (exact), so that
        // sums and squares of values near ±1.8e308 do not overflow.
        let big = finite.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let scale = if big > 0.0 {
            2f64.powi(big.log2().floor() as i32)
        } else {
            1.0
        };
        let scaled: Vec<f64> = finite.iter().map(|x| x / scale).collect();
        let mean_s = neumaier_sum(scaled.iter().copied()) / n as f64;
        let mean = mean_s * scale;
        let sd = (n >= 2).then(|| {
            let d = neumaier_sum(scaled.iter().map(|x| x - mean_s));
            let d2 = neumaier_sum(scaled.iter().map(|x| (x - mean_s) * (x - mean_s)));
            ((d2 - d * d / n as f64) / (n - 1) as f64).max(0.0).sqrt() * scale
        });
        let min = finite.iter().copied().fold(f64::INFINITY, f64::min);
        let max = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Stats {
            n,
            n_excluded,
            mean: Some(mean),
            sd,
            min: Some(min),
            max: Some(max),
        }
    }
}

/// Σ values with Neumaier's compensation (error about one rounding of the result).
fn neumaier_sum(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut comp) = (0.0f64, 0.0f64);
    for v in values {
        let t = sum + v;
        comp += if sum.abs() >= v.abs() {
            (sum - t) + v
        } else {
            (v - t) + sum
        };
        sum = t;
    }
    sum + comp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed() {
        // mean 2.5; Σ(x − 2.5)² = 5, 5/3 = 1.666…, √ = 1.2909944487358056.
        let s = Stats::of(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.n, 4);
        assert_eq!(s.mean, Some(2.5));
        assert_eq!(s.sd, Some(1.2909944487358056));
        assert_eq!((s.min, s.max), (Some(1.0), Some(4.0)));
    }

    #[test]
    fn non_finite_excluded_and_counted() {
        let s = Stats::of(&[f64::INFINITY, 1.0, f64::NAN, 3.0, f64::NEG_INFINITY]);
        assert_eq!((s.n, s.n_excluded), (2, 3));
        assert_eq!(s.mean, Some(2.0));
        assert_eq!(s.sd, Some(std::f64::consts::SQRT_2));
        let one = Stats::of(&[7.0, f64::INFINITY]);
        assert_eq!(
            (one.n, one.n_excluded, one.mean, one.sd),
            (1, 1, Some(7.0), None)
        );
        let none = Stats::of(&[f64::NAN]);
        assert_eq!((none.n, none.mean, none.min), (0, None, None));
    }

    #[test]
    fn values_near_the_top_of_f64_do_not_overflow() {
        // ±1e308: sums and squares overflow unless scaled first (sd was reported as 0).
        let s = Stats::of(&[1e308, -1e308]);
        assert_eq!(s.mean, Some(0.0));
        let sd = s.sd.expect("n = 2");
        assert!(
            (sd - 1e308 * std::f64::consts::SQRT_2).abs() < 1e-15 * sd,
            "{sd}"
        );
        let t = Stats::of(&[1e308, 1e308, 1e308]);
        assert_eq!((t.mean, t.sd), (Some(1e308), Some(0.0)));
    }

    #[test]
    fn large_offset_does_not_cancel() {
        // Values 1e9 + {1, 2, 3, 4}: the one-pass formula loses every digit here.
        let v: Vec<f64> = (1..=4).map(|i| 1e9 + i as f64).collect();
        let s = Stats::of(&v);
        assert_eq!(s.mean, Some(1e9 + 2.5));
        let sd = s.sd.expect("n = 4");
        assert!((sd - 1.2909944487358056).abs() < 1e-15 * 1e9, "{sd}");
        assert!((sd - 1.2909944487358056).abs() < 1e-12, "{sd}");
    }
}
