//! The iterative path: Jacobi-preconditioned conjugate gradients on the flux-form operator,
//! for frames whose Cholesky factor would not fit in memory (about 20 bytes per edge instead
//! of the factor's fill).
//!
//! **Stopping and the error estimate.** The relative residual is a misleading test on stiff
//! networks (a residual of 3e-6 has come with R 38 % wrong). CG instead stops on the error in
//! what we report. For potentials `x` with the terminals fixed, the dissipated power
//! `E(x) = Σ g (Δx)²` (1 V applied) satisfies `E(x) = I* + ‖x − v*‖²_A` (Dirichlet's
//! principle), so `R = 1/E(x)` is a lower bound of the true resistance whose relative error
//! is `‖e‖²_A / I*`. The Strakoš–Tichý estimate `‖e_k‖²_A ≈ Σ_{j=k}^{k+d−1} α_j r_jᵀ z_j`
//! (d = 25 extra iterations) estimates it from quantities CG already has; the iteration stops
//! when that estimate divided by `E` is below a tenth of the tolerance, or at the iteration
//! limit, in which case the solution says it has not converged.

use crate::compensated::Dd;
use crate::grounded::{GroundedNetwork, Method, Solution, SolveOptions};

/// Iterations of delay of the error estimate.
const DELAY: usize = 25;

impl GroundedNetwork {
    /// Dissipated power (W) for 1 V with the free potentials `x`: `Σ g (Δx)²` over every edge,
    /// compensated.
    fn energy(&self, x: &[f64]) -> f64 {
        let mut e = Dd::default();
        for &(a, b, g) in &self.edges {
            let d = x[a as usize] - x[b as usize];
            e.add_prod(g * d, d);
        }
        for (t, list) in self.terminal_edges.iter().enumerate() {
            let phi = if t == 0 { 1.0 } else { 0.0 };
            for &(a, g) in list {
                let d = phi - x[a as usize];
                e.add_prod(g * d, d);
            }
        }
        e.add(self.direct);
        e.value()
    }

    pub(crate) fn solve_cg(&self, opts: &SolveOptions) -> Solution {
        let n = self.n_free;
        let mut diag = vec![0.0; n];
        for &(a, b, g) in &self.edges {
            diag[a as usize] += g;
            diag[b as usize] += g;
        }
        let mut b = vec![0.0; n];
        for (t, list) in self.terminal_edges.iter().enumerate() {
            for &(a, g) in list {
                diag[a as usize] += g;
                if t == 0 {
                    b[a as usize] += g;
                }
            }
        }
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
        let mut x = vec![0.0; n];
        let mut r = b.clone();
        let mut z: Vec<f64> = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
        let mut p = z.clone();
        let mut gamma = dot(&r, &z);
        let mut ap = vec![0.0; n];
        // α_j γ_j of the last DELAY iterations.
        let mut window: std::collections::VecDeque<f64> = std::collections::VecDeque::new();
        let mut estimate = f64::INFINITY;
        let mut iterations = 0;
        while iterations < opts.max_iterations {
            self.apply(&p, &mut ap);
            let pap = dot(&p, &ap);
            if pap.is_nan() || pap <= 0.0 || gamma <= 0.0 {
                break;
            }
            let alpha = gamma / pap;
            for i in 0..n {
                x[i] += alpha * p[i];
                r[i] -= alpha * ap[i];
            }
            iterations += 1;
            window.push_back(alpha * gamma);
            if window.len() > DELAY {
                window.pop_front();
            }
            if window.len() == DELAY {
                let energy_error: f64 = window.iter().sum();
                estimate = energy_error / self.energy(&x).max(f64::MIN_POSITIVE);
                if estimate <= 0.1 * opts.tolerance {
                    // The energy converges twice as fast as the currents: go on until
                    // Kirchhoff holds too.
                    let (s, t) = self.terminal_currents(&x, &vec![0.0; n]);
                    if (s - t).abs() / (0.5 * (s + t)) <= opts.tolerance {
                        break;
                    }
                }
            }
            for i in 0..n {
                z[i] = r[i] / diag[i];
            }
            let gamma_new = dot(&r, &z);
            let beta = gamma_new / gamma;
            gamma = gamma_new;
            for i in 0..n {
                p[i] = z[i] + beta * p[i];
            }
        }
        let energy = self.energy(&x);
        let lo = vec![0.0; n];
        let (i_source, i_sink) = self.terminal_currents(&x, &lo);
        let mean = 0.5 * (i_source + i_sink);
        let rnorm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let a_norm = diag.iter().fold(0.0f64, |m, v| m.max(2.0 * v));
        let b_norm = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let x_norm = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let residual = rnorm / (a_norm * x_norm + b_norm).max(f64::MIN_POSITIVE);
        // Two independent tests must pass: the energy-error estimate, which can be optimistic
        // while CG stagnates, and Kirchhoff's law at the terminals.
        let imbalance = (i_source - i_sink).abs() / mean;
        // R itself is rounded to a double: no estimate below half an ulp.
        let error_estimate = estimate.max(imbalance).max(0.5 * f64::EPSILON);
        Solution {
            resistance_ohm: 1.0 / energy,
            current_source: i_source,
            current_sink: i_sink,
            current_imbalance: imbalance,
            residual,
            refinement_steps: iterations,
            method: Method::Cg,
            error_estimate,
            converged: error_estimate <= opts.tolerance,
            potentials: opts.keep_potentials.then(|| x.clone()),
        }
    }
}
