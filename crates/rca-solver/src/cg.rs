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
//! (d = 50 iterations of delay) is a cheap pre-check: once it is below 1 % of the tolerance,
//! every d iterations a rigorous bracket is computed — `1/E(x) ≤ R*` (Dirichlet) and, from
//! the branch currents made exactly divergence-free along a spanning tree, `R* ≤ Σ f²/g / J²`
//! (Thomson) — and CG stops when its relative half-width is within the tolerance. The
//! reported R is the bracket's midpoint and its error estimate the half-width over the lower
//! bound, so the estimate bounds the actual error; at the iteration limit the solution says
//! it has not converged.

use crate::compensated::Dd;
use crate::grounded::{GroundedNetwork, Method, Solution, SolveOptions};

/// Iterations of delay of the error estimate.
const DELAY: usize = 50;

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

    /// A rigorous bracket `[R_low, R_high]` of the resistance from approximate potentials.
    ///
    /// `R_low = 1/E(x)` (Dirichlet: the power of any potentials with the terminals fixed is at
    /// least `I*`). For `R_high` (Thomson: the power `Σ f²/g` of any flow obeying Kirchhoff's
    /// current law at every free node, with total current `J`, is at least `J² R*`) the
    /// branch currents `g Δx` are made exactly divergence-free by routing each node's
    /// imbalance to a terminal along a breadth-first spanning tree.
    pub(crate) fn bracket(&self, x: &[f64]) -> (f64, f64) {
        let n = self.n_free;
        let (src, snk) = (n, n + 1);
        // All edges as (a, b, g) over n + 2 nodes, flows from a to b.
        let mut all: Vec<(usize, usize, f64)> = self
            .edges
            .iter()
            .map(|&(a, b, g)| (a as usize, b as usize, g))
            .collect();
        for (t, list) in self.terminal_edges.iter().enumerate() {
            for &(a, g) in list {
                all.push(if t == 0 {
                    (src, a as usize, g)
                } else {
                    (a as usize, snk, g)
                });
            }
        }
        let pot = |v: usize| {
            if v == src {
                1.0
            } else if v == snk {
                0.0
            } else {
                x[v]
            }
        };
        let mut flow: Vec<f64> = all.iter().map(|&(a, b, g)| g * (pot(a) - pot(b))).collect();
        let mut adj = vec![Vec::new(); n + 2];
        for (k, &(a, b, _)) in all.iter().enumerate() {
            adj[a].push(k);
            adj[b].push(k);
        }
        // Breadth-first tree from both terminals.
        let mut parent_edge = vec![usize::MAX; n + 2];
        let mut seen = vec![false; n + 2];
        let mut order = Vec::with_capacity(n);
        let mut queue = std::collections::VecDeque::from([src, snk]);
        seen[src] = true;
        seen[snk] = true;
        while let Some(v) = queue.pop_front() {
            for &k in &adj[v] {
                let w = if all[k].0 == v { all[k].1 } else { all[k].0 };
                if !seen[w] {
                    seen[w] = true;
                    parent_edge[w] = k;
                    order.push(w);
                    queue.push_back(w);
                }
            }
        }
        let mut out = vec![0.0; n + 2];
        for (k, &(a, b, _)) in all.iter().enumerate() {
            out[a] += flow[k];
            out[b] -= flow[k];
        }
        for &v in order.iter().rev() {
            let k = parent_edge[v];
            let excess = out[v];
            let p = if all[k].0 == v { all[k].1 } else { all[k].0 };
            // Reduce v's outflow to zero through its tree edge; the parent takes it over.
            if all[k].0 == v {
                flow[k] -= excess;
            } else {
                flow[k] += excess;
            }
            out[v] = 0.0;
            out[p] += excess;
        }
        let mut power = Dd::default();
        let mut current = Dd::default();
        for (k, &(a, _, g)) in all.iter().enumerate() {
            power.add_prod(flow[k] / g, flow[k]);
            if a == src {
                current.add(flow[k]);
            }
        }
        power.add(self.direct);
        current.add(self.direct);
        let j = current.value();
        (1.0 / self.energy(x), power.value() / (j * j))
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
                let estimate = energy_error / self.energy(&x).max(f64::MIN_POSITIVE);
                if estimate <= 0.01 * opts.tolerance && iterations % DELAY == 0 {
                    // The cheap estimate can be optimistic while CG stagnates: stop only
                    // when the rigorous bracket is narrow enough too.
                    let (low, high) = self.bracket(&x);
                    if 0.5 * (high - low) / low <= opts.tolerance {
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
        let (low, high) = self.bracket(&x);
        let lo = vec![0.0; n];
        let (i_source, i_sink) = self.terminal_currents(&x, &lo);
        let mean = 0.5 * (i_source + i_sink);
        let rnorm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let a_norm = diag.iter().fold(0.0f64, |m, v| m.max(2.0 * v));
        let b_norm = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let x_norm = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let residual = rnorm / (a_norm * x_norm + b_norm).max(f64::MIN_POSITIVE);
        // The reported R is the middle of the rigorous bracket and its error estimate the
        // bracket's half-width (relative), never below half an ulp.
        let imbalance = (i_source - i_sink).abs() / mean;
        let resistance = 0.5 * (low + high);
        // |mid − R*| ≤ (high − low)/2 and R* ≥ low.
        let half_width = if high.is_finite() && low.is_finite() && low > 0.0 {
            0.5 * (high - low) / low
        } else {
            f64::INFINITY
        };
        let error_estimate = half_width.max(0.5 * f64::EPSILON);
        Solution {
            resistance_ohm: resistance,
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
