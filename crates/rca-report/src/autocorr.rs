//! The error of a window mean when successive frames are correlated.
//!
//! A DEM bed changes little from one dump to the next, so n frames hold fewer than n
//! independent values and `sd/√n` understates the error of their mean. The estimator here is
//! Sokal's automatic windowing of the integrated autocorrelation time (A. D. Sokal, "Monte
//! Carlo methods in statistical mechanics: foundations and new algorithms", Cargèse lectures
//! 1996, §3; N. Madras and A. D. Sokal, J. Stat. Phys. 50 (1988) 109):
//!
//! * `ρ(t) = C(t)/C(0)`, `C(t) = (1/n) Σ_{i<n−t} (x_i − x̄)(x_{i+t} − x̄)`;
//! * `τ(M) = ½ + Σ_{t=1..M} ρ(t)`, and `τ_int = τ(M)` for the smallest window `M ≥ c τ(M)`,
//!   `c = 5`;
//! * `n_eff = n / (2 τ_int)`, `sem = sd · √(2 τ_int / n) = sd / √n_eff`.
//!
//! White noise has `τ_int = ½`, so `sem = sd/√n`; an AR(1) series `x_i = φ x_{i−1} + e_i`
//! has `τ_int = ½ (1 + φ)/(1 − φ)`. `τ_int` is not let below ½ (no more independent values
//! than frames are claimed for an anticorrelated-looking short series).
//!
//! The estimate is flagged unreliable when the window condition is met nowhere up to `n/2`
//! (or [`MAX_WINDOW`] frames), or when `n < 50 τ_int`: then the series is too short for its own correlation time, and
//! `sem` is a lower bound rather than an estimate (Sokal: the relative error of `τ_int` is
//! about `√(2(2M + 1)/n)`). The values are taken in row order; frames left out of the
//! statistics (open circuits, failed frames) are simply skipped, which treats the remaining
//! frames as consecutive.

/// The window factor `c` of the automatic windowing.
pub const WINDOW_FACTOR: f64 = 5.0;
/// Series shorter than this many integrated autocorrelation times are flagged unreliable.
pub const MIN_LENGTH_IN_TAU: f64 = 50.0;
/// The longest window tried, in frames: beyond it (τ > 200 frames) the estimate is flagged
/// unreliable, and the cost stays below 1000 n operations for any series.
pub const MAX_WINDOW: usize = 1000;

/// Standard error of the mean of a correlated series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanError {
    /// Integrated autocorrelation time, in frames (½ for uncorrelated frames).
    pub tau_int: f64,
    /// Effective number of independent frames, `n / (2 τ_int)`.
    pub n_eff: f64,
    /// Standard error of the mean, in the unit of the values.
    pub sem: f64,
    /// Whether the series is long enough for its correlation time (see the module doc).
    pub reliable: bool,
}

/// The error of the mean of `x` (finite values, in order; `sd` their sample standard
/// deviation). `None` for fewer than two values.
pub fn mean_error(x: &[f64], sd: f64) -> Option<MeanError> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mean = x.iter().sum::<f64>() / nf;
    let d: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let c = |t: usize| {
        d[..n - t]
            .iter()
            .zip(&d[t..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / nf
    };
    let c0 = c(0);
    if c0.is_nan() || c0 <= 0.0 || sd == 0.0 {
        // A constant series: its mean is exact.
        return Some(MeanError {
            tau_int: 0.5,
            n_eff: nf,
            sem: 0.0,
            reliable: true,
        });
    }
    let mut tau = 0.5;
    let mut found = false;
    for m in 1..=(n / 2).min(MAX_WINDOW) {
        tau += c(m) / c0;
        if m as f64 >= WINDOW_FACTOR * tau {
            found = true;
            break;
        }
    }
    let tau = tau.max(0.5);
    let n_eff = nf / (2.0 * tau);
    Some(MeanError {
        tau_int: tau,
        n_eff,
        sem: sd / n_eff.sqrt(),
        reliable: found && nf >= MIN_LENGTH_IN_TAU * tau,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::Stats;

    /// SplitMix64 → standard normal numbers (Box–Muller), fixed seed.
    struct Normal(u64);
    impl Normal {
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn next(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        }
    }

    /// AR(1) with unit innovations, started in its stationary distribution.
    fn ar1(phi: f64, n: usize, rng: &mut Normal) -> Vec<f64> {
        let mut x = rng.next() / (1.0 - phi * phi).sqrt();
        (0..n)
            .map(|_| {
                let v = x;
                x = phi * x + rng.next();
                v
            })
            .collect()
    }

    #[test]
    fn ar1_ensembles_give_the_theoretical_error_of_the_mean() {
        // 400 series of 4000 frames per φ. Theory: var(x) = 1/(1 − φ²),
        // var(mean) ≈ var(x)(1 + φ)/((1 − φ) n), τ_int = ½(1 + φ)/(1 − φ).
        let mut rng = Normal(20261216);
        let (runs, n) = (400, 4000);
        for phi in [0.0, 0.5, 0.9] {
            let var_x = 1.0 / (1.0 - phi * phi);
            let sem_theory = (var_x * (1.0 + phi) / ((1.0 - phi) * n as f64)).sqrt();
            let tau_theory = 0.5 * (1.0 + phi) / (1.0 - phi);
            let (mut sems, mut means, mut taus, mut reliable) = (0.0, Vec::new(), 0.0, 0);
            for _ in 0..runs {
                let x = ar1(phi, n, &mut rng);
                let s = Stats::of(&x);
                let e = mean_error(&x, s.sd.expect("n > 1")).expect("n > 1");
                sems += e.sem / runs as f64;
                taus += e.tau_int / runs as f64;
                reliable += usize::from(e.reliable);
                means.push(s.mean.expect("n > 0"));
            }
            // The ensemble itself agrees with the theory (checks the test's generator)…
            let spread = Stats::of(&means).sd.expect("runs > 1");
            assert!(
                (spread / sem_theory - 1.0).abs() < 0.1,
                "φ {phi}: spread {spread} vs {sem_theory}"
            );
            // … and the estimate from one series, averaged, is within 5 % of it (the
            // windowed estimator is biased low by a few per cent at large τ).
            assert!(
                (sems / sem_theory - 1.0).abs() < 0.05,
                "φ {phi}: sem {sems} vs {sem_theory}"
            );
            assert!(
                (taus / tau_theory - 1.0).abs() < 0.08,
                "φ {phi}: τ {taus} vs {tau_theory}"
            );
            assert_eq!(reliable, runs, "φ {phi}: 4000 frames are plenty");
        }
    }

    #[test]
    fn white_noise_gives_sd_over_root_n() {
        let mut rng = Normal(7);
        let n = 2000;
        let mut ratio = 0.0;
        for _ in 0..200 {
            let x: Vec<f64> = (0..n).map(|_| rng.next()).collect();
            let sd = Stats::of(&x).sd.expect("n > 1");
            let e = mean_error(&x, sd).expect("n > 1");
            assert!(e.tau_int >= 0.5 && e.n_eff <= n as f64);
            ratio += e.sem / (sd / (n as f64).sqrt()) / 200.0;
        }
        assert!((ratio - 1.0).abs() < 0.03, "{ratio}");
    }

    #[test]
    fn hand_values_of_short_series() {
        // 1, 2, 3, 4: C(0) = 1.25, ρ(1) = 0.25, ρ(2) = −0.3; τ(1) = 0.75 > 1/5, τ(2) = 0.45
        // > 2/5: no window up to n/2 = 2, τ = max(0.45, ½) = ½, so sem = sd/2, unreliable.
        let x = [1.0, 2.0, 3.0, 4.0];
        let e = mean_error(&x, 1.2909944487358056).expect("n = 4");
        assert_eq!(e.tau_int, 0.5);
        assert_eq!(e.n_eff, 4.0);
        assert_eq!(e.sem, 1.2909944487358056 / 2.0);
        assert!(!e.reliable);
        // A slow ramp of 10 frames: ρ(1) = 0.7 … the window is never reached.
        let ramp: Vec<f64> = (0..10).map(f64::from).collect();
        let sd = Stats::of(&ramp).sd.expect("n = 10");
        let e = mean_error(&ramp, sd).expect("n = 10");
        // C(t)/C(0) for t = 1..5: 0.7, 0.4121…, 0.1484…, −0.0787…, −0.2575…
        let want = 0.5 + 0.7 + 0.412_121_212_121_212_1 + 0.148_484_848_484_848_5
            - 0.078_787_878_787_878_8
            - 0.257_575_757_575_757_6;
        assert!((e.tau_int - want).abs() < 1e-12, "{}", e.tau_int);
        assert!(!e.reliable);
        assert!((e.sem - sd * (2.0 * want / 10.0).sqrt()).abs() < 1e-12);
        // Constant series, single values.
        let c = mean_error(&[3.0; 5], 0.0).expect("n = 5");
        assert_eq!((c.sem, c.n_eff, c.reliable), (0.0, 5.0, true));
        assert!(mean_error(&[1.0], 0.0).is_none());
    }
}
