//! The grounded (Dirichlet-reduced) Laplacian and its solution.
//!
//! Free nodes `0..n_free`; two terminals, the source at potential 1 V and the sink at 0 V.
//! The reduced Laplacian `A` (free × free) is symmetric positive definite exactly when every
//! free node is connected to a terminal, which [`GroundedNetworkBuilder::build`] checks.
//!
//! **Accuracy.** `A v = b` (source 1 V, sink 0 V) is solved with the factor and refined with
//! the potentials kept in double-double: the residual is evaluated in flux form,
//! `r_i = Σ_j g_ij (x_j − x_i) + Σ_t g_it (φ_t − x_i)` (φ_t the terminal potentials), with
//! double-double differences, exact products and double-double sums (the assembled diagonal
//! is never used), and each correction is solved with the factor, finished by
//! factor-preconditioned CG when the factor is not accurate enough (conductance contrasts
//! near 1/ε). Refinement takes at most [`SolveOptions::max_refinement`] steps (default 10) and
//! stops at the first step that does not decrease the residual. The currents `Σ g (1 − x)` out
//! of the source and `Σ g x` into the sink are double-double sums over the double-double
//! potentials, so the reported `current_imbalance` is a true Kirchhoff check of the refined
//! solution, not of the factor's round-off, and `R = 2 / (I_source + I_sink)`
//! (docs/numerics.md §4).

use faer::Par;
use faer::prelude::*;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};

use crate::factor::{Factor, SymbolicCache, analyse};

use crate::compensated::Dd;

/// One of the two fixed-potential nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Terminal {
    /// At 1 V.
    Source,
    /// At 0 V.
    Sink,
}

/// Why a network cannot be solved.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SolveError {
    /// An edge names a node `≥ n_free`.
    #[error("edge {edge} names node {node}, but the network has {n_free} free nodes")]
    NodeOutOfRange {
        /// Edge index in insertion order.
        edge: usize,
        /// The offending node.
        node: usize,
        /// Number of free nodes.
        n_free: usize,
    },
    /// A conductance that is not finite and positive, or an edge from a node to itself.
    #[error(
        "edge {edge} has conductance {g} S between nodes {a} and {b}; conductances must be finite and positive between distinct nodes"
    )]
    BadEdge {
        /// Edge index.
        edge: usize,
        /// Endpoint.
        a: usize,
        /// Endpoint.
        b: usize,
        /// Conductance in S.
        g: f64,
    },
    /// Free nodes with no path to either terminal: the system would be singular.
    #[error("{count} free nodes (for example node {example}) are connected to neither terminal")]
    Floating {
        /// How many.
        count: usize,
        /// One of them.
        example: usize,
    },
    /// No path from source to sink: the resistance is infinite. Callers usually treat this
    /// as an open circuit before building.
    #[error("source and sink are not connected")]
    Disconnected,
    /// faer could not factor the matrix.
    #[error("sparse Cholesky failed: {0}")]
    Factorization(String),
}

/// Which linear solver to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Cholesky unless its factor would exceed [`SolveOptions::max_factor_bytes`].
    Auto,
    /// Sparse Cholesky with mixed-precision refinement (the default path).
    Cholesky,
    /// Jacobi-preconditioned conjugate gradients on the flux-form operator, for frames too
    /// large to factor; it stops on an estimate of the error in R.
    Cg,
}

/// Options of [`GroundedNetwork::solve`].
#[derive(Clone, Copy, Debug)]
pub struct SolveOptions {
    /// Solver choice (default [`Method::Auto`]).
    pub method: Method,
    /// Largest acceptable relative error estimate of R (default 1e-9); a solve that cannot
    /// reach it is reported with `converged = false`.
    pub tolerance: f64,
    /// `Auto` uses CG when the Cholesky factor would take more bytes than this (default
    /// 4 GiB).
    pub max_factor_bytes: usize,
    /// Maximum CG iterations (default 100 000).
    pub max_iterations: usize,
    /// Maximum iterative-refinement steps (default 10; it stops earlier once the residual
    /// stops decreasing).
    pub max_refinement: usize,
    /// Keep the node potentials in the [`Solution`] (default false).
    pub keep_potentials: bool,
    /// Threads for the factorisation and triangular solves (default `Par::Seq`: callers
    /// that process frames in parallel want one thread per frame, and a sequential
    /// factorisation gives the same bits for any number of frames in flight).
    pub par: Par,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            method: Method::Auto,
            tolerance: 1e-9,
            max_factor_bytes: 4 << 30,
            max_iterations: 100_000,
            max_refinement: 10,
            keep_potentials: false,
            par: Par::Seq,
        }
    }
}

/// The result of a solve, for 1 V between source and sink.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Two-terminal resistance in Ω.
    pub resistance_ohm: f64,
    /// Current out of the source in A.
    pub current_source: f64,
    /// Current into the sink in A.
    pub current_sink: f64,
    /// `|I_source − I_sink| / I`, the Kirchhoff check.
    pub current_imbalance: f64,
    /// Normwise relative backward error `‖b − A x‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)`.
    pub residual: f64,
    /// Refinement steps (Cholesky) or iterations (CG) taken.
    pub refinement_steps: usize,
    /// The method that produced this solution.
    pub method: Method,
    /// Estimated relative error of `resistance_ohm`: for Cholesky the larger of the Kirchhoff
    /// imbalance and the backward error after refinement; for CG the relative half-width of
    /// a rigorous Dirichlet/Thomson bracket of R. Never below half an ulp.
    pub error_estimate: f64,
    /// Whether `error_estimate ≤ tolerance`.
    pub converged: bool,
    /// Potentials of the free nodes in V, when asked for.
    pub potentials: Option<Vec<f64>>,
}

/// A resistor network with every free node connected to a terminal.
#[derive(Clone, Debug)]
pub struct GroundedNetwork {
    pub(crate) n_free: usize,
    pub(crate) edges: Vec<(u32, u32, f64)>,
    pub(crate) terminal_edges: [Vec<(u32, f64)>; 2],
    pub(crate) direct: f64,
}

/// Collects edges; [`GroundedNetworkBuilder::build`] validates them.
#[derive(Clone, Debug, Default)]
pub struct GroundedNetworkBuilder {
    n_free: usize,
    edges: Vec<(usize, usize, f64)>,
    terminal_edges: [Vec<(usize, f64)>; 2],
    direct: Vec<f64>,
}

impl GroundedNetworkBuilder {
    /// An edge of conductance `g` (S) between free nodes `a` and `b`.
    pub fn edge(&mut self, a: usize, b: usize, g: f64) -> &mut Self {
        self.edges.push((a, b, g));
        self
    }

    /// An edge of conductance `g` (S) between free node `a` and a terminal.
    pub fn terminal_edge(&mut self, a: usize, t: Terminal, g: f64) -> &mut Self {
        self.terminal_edges[t as usize].push((a, g));
        self
    }

    /// A conductance `g` (S) directly between source and sink.
    pub fn direct(&mut self, g: f64) -> &mut Self {
        self.direct.push(g);
        self
    }

    /// Validates node ranges and conductances and checks that no free node floats.
    pub fn build(&self) -> Result<GroundedNetwork, SolveError> {
        let n = self.n_free;
        let src = n;
        let snk = n + 1;
        // The same union-find as rca-network's connectivity check (petgraph's).
        let mut uf = petgraph::unionfind::UnionFind::<u32>::new(n + 2);
        let mut edges = Vec::with_capacity(self.edges.len());
        let check_g = |edge: usize, a: usize, b: usize, g: f64| {
            if !(g.is_finite() && g > 0.0) || a == b {
                Err(SolveError::BadEdge { edge, a, b, g })
            } else {
                Ok(())
            }
        };
        let range = |edge: usize, node: usize| {
            if node >= n {
                Err(SolveError::NodeOutOfRange {
                    edge,
                    node,
                    n_free: n,
                })
            } else {
                Ok(())
            }
        };
        for (k, &(a, b, g)) in self.edges.iter().enumerate() {
            range(k, a)?;
            range(k, b)?;
            check_g(k, a, b, g)?;
            uf.union(a as u32, b as u32);
            edges.push((a as u32, b as u32, g));
        }
        let mut terminal_edges = [Vec::new(), Vec::new()];
        let mut k = self.edges.len();
        for (t, list) in self.terminal_edges.iter().enumerate() {
            let node = if t == 0 { src } else { snk };
            for &(a, g) in list {
                range(k, a)?;
                check_g(k, a, node, g)?;
                uf.union(a as u32, node as u32);
                terminal_edges[t].push((a as u32, g));
                k += 1;
            }
        }
        let mut direct = 0.0;
        for &g in &self.direct {
            check_g(k, src, snk, g)?;
            uf.union(src as u32, snk as u32);
            direct += g;
            k += 1;
        }
        let (rs, rt) = (uf.find_mut(src as u32), uf.find_mut(snk as u32));
        if rs != rt {
            return Err(SolveError::Disconnected);
        }
        let floating: Vec<usize> = (0..n).filter(|&i| uf.find_mut(i as u32) != rs).collect();
        if let Some(&example) = floating.first() {
            return Err(SolveError::Floating {
                count: floating.len(),
                example,
            });
        }
        Ok(GroundedNetwork {
            n_free: n,
            edges,
            terminal_edges,
            direct,
        })
    }
}

/// Lower triangle of the reduced Laplacian in CSC form, plus what refinement needs.
struct Assembled {
    matrix: SparseColMat<u32, f64>,
    /// `Σ_j |A_ij|` per row, for the backward error.
    row_abs: Vec<f64>,
}

impl GroundedNetwork {
    /// Starts a network of `n_free` free nodes.
    pub fn builder(n_free: usize) -> GroundedNetworkBuilder {
        GroundedNetworkBuilder {
            n_free,
            ..Default::default()
        }
    }

    /// Number of free nodes (unknowns).
    pub fn n_free(&self) -> usize {
        self.n_free
    }

    /// Number of edges between free nodes.
    pub fn n_edges(&self) -> usize {
        self.edges.len()
    }

    /// Writes the grounded Laplacian `A` that [`GroundedNetwork::solve`] factors (lower
    /// triangle, `%%MatrixMarket matrix coordinate real symmetric`, 1-based, `%.17g`) to
    /// `matrix`, and the right-hand side `b` (each node's conductance to the 1 V terminal;
    /// `array real general`) to `rhs`, for other solvers to be timed or checked on the same
    /// system `A x = b`.
    pub fn write_matrix_market(
        &self,
        matrix: &mut dyn std::io::Write,
        rhs: &mut dyn std::io::Write,
    ) -> std::io::Result<()> {
        let a = self.assemble().matrix;
        let n = self.n_free;
        let (cp, ri, v) = (a.symbolic().col_ptr(), a.symbolic().row_idx(), a.val());
        writeln!(matrix, "%%MatrixMarket matrix coordinate real symmetric")?;
        writeln!(
            matrix,
            "% rca: grounded Laplacian of a contact network (S), lower triangle"
        )?;
        writeln!(matrix, "{n} {n} {}", v.len())?;
        for j in 0..n {
            for k in cp[j] as usize..cp[j + 1] as usize {
                writeln!(matrix, "{} {} {:e}", ri[k] + 1, j + 1, v[k])?;
            }
        }
        let mut b = vec![0.0; n];
        for &(i, g) in &self.terminal_edges[0] {
            b[i as usize] += g;
        }
        writeln!(rhs, "%%MatrixMarket matrix array real general")?;
        writeln!(
            rhs,
            "% rca: conductance of each node to the 1 V terminal (S)"
        )?;
        writeln!(rhs, "{n} 1")?;
        for x in b {
            writeln!(rhs, "{x:e}")?;
        }
        Ok(())
    }

    fn assemble(&self) -> Assembled {
        let n = self.n_free;
        let mut diag = vec![0.0; n];
        let mut row_abs = vec![0.0; n];
        let mut count = vec![1u32; n]; // the diagonal
        for &(a, b, g) in &self.edges {
            diag[a as usize] += g;
            diag[b as usize] += g;
            row_abs[a as usize] += g;
            row_abs[b as usize] += g;
            count[a.min(b) as usize] += 1;
        }
        for list in &self.terminal_edges {
            for &(a, g) in list {
                diag[a as usize] += g;
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0u32);
        for c in &count {
            col_ptr.push(col_ptr.last().copied().unwrap_or(0) + c);
        }
        let nnz = col_ptr[n] as usize;
        let mut rows = vec![0u32; nnz];
        let mut vals = vec![0.0; nnz];
        let mut fill: Vec<u32> = col_ptr[..n].to_vec();
        for j in 0..n {
            rows[fill[j] as usize] = j as u32;
            vals[fill[j] as usize] = diag[j];
            fill[j] += 1;
        }
        for &(a, b, g) in &self.edges {
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            let f = &mut fill[lo as usize];
            rows[*f as usize] = hi;
            vals[*f as usize] = -g;
            *f += 1;
        }
        // Sort each column by row and merge parallel edges.
        let mut out_ptr = Vec::with_capacity(n + 1);
        out_ptr.push(0u32);
        let mut out_rows = Vec::with_capacity(nnz);
        let mut out_vals = Vec::with_capacity(nnz);
        let mut scratch: Vec<(u32, f64)> = Vec::new();
        for j in 0..n {
            let (s, e) = (col_ptr[j] as usize, col_ptr[j + 1] as usize);
            scratch.clear();
            scratch.extend(rows[s..e].iter().copied().zip(vals[s..e].iter().copied()));
            scratch.sort_by_key(|&(r, _)| r);
            for &(r, v) in &scratch {
                if out_rows.len() > out_ptr[j] as usize && out_rows.last() == Some(&r) {
                    if let Some(last) = out_vals.last_mut() {
                        *last += v;
                    }
                } else {
                    out_rows.push(r);
                    out_vals.push(v);
                }
            }
            out_ptr.push(out_rows.len() as u32);
        }
        for i in 0..n {
            row_abs[i] += diag[i];
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, out_ptr, None, out_rows);
        Assembled {
            matrix: SparseColMat::new(symbolic, out_vals),
            row_abs,
        }
    }

    /// Flux-form residual `r_i = b_i − (A x)_i` of the potentials `x = hi + lo` (source 1 V,
    /// sink 0 V): `Σ_j g_ij (x_j − x_i)` with the differences, products and sums in
    /// double-double. Returns it rounded to f64, and `‖r‖∞`.
    fn residual(&self, hi: &[f64], lo: &[f64], r: &mut [f64]) -> f64 {
        let mut acc = vec![Dd::default(); self.n_free];
        for &(a, b, g) in &self.edges {
            let (a, b) = (a as usize, b as usize);
            let d = Dd::diff(hi[b], lo[b], hi[a], lo[a]);
            acc[a].add_scaled(g, d);
            acc[b].add_scaled(-g, d);
        }
        for (t, list) in self.terminal_edges.iter().enumerate() {
            let phi = if t == 0 { 1.0 } else { 0.0 };
            for &(a, g) in list {
                let a = a as usize;
                acc[a].add_scaled(g, Dd::diff(phi, 0.0, hi[a], lo[a]));
            }
        }
        let mut norm: f64 = 0.0;
        for (ri, a) in r.iter_mut().zip(&acc) {
            *ri = a.value();
            norm = norm.max(ri.abs());
        }
        norm
    }

    /// `y = A x` in flux form, `y_i = Σ_j g_ij (x_i − x_j) + Σ_t g_it x_i`: the diagonal is
    /// never formed, so a weak contact beside a strong one keeps its weight (in `A_ii = 1e15 +
    /// 1` the 1 would be lost).
    pub(crate) fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for &(a, b, g) in &self.edges {
            let (a, b) = (a as usize, b as usize);
            let f = g * (x[a] - x[b]);
            y[a] += f;
            y[b] -= f;
        }
        for list in &self.terminal_edges {
            for &(a, g) in list {
                y[a as usize] += g * x[a as usize];
            }
        }
    }

    /// Solves `A d = r` for a refinement correction: the Cholesky solve, then, when that is
    /// not accurate (conductance contrasts near 1/ε make the factor of the assembled matrix
    /// inexact), conjugate gradients on the flux-form operator preconditioned by the factor.
    fn correction(&self, llt: &Factor, r: &[f64]) -> Vec<f64> {
        let n = r.len();
        let solve = |v: &[f64]| {
            let mut m = Mat::<f64>::from_fn(n, 1, |i, _| v[i]);
            llt.solve_in_place(m.as_mut());
            (0..n).map(|i| m[(i, 0)]).collect::<Vec<f64>>()
        };
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let norm = |a: &[f64]| a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut d = solve(r);
        let mut ad = vec![0.0; n];
        self.apply(&d, &mut ad);
        let mut res: Vec<f64> = r.iter().zip(&ad).map(|(a, b)| a - b).collect();
        let target = 1e-10 * norm(r);
        if norm(&res) <= target {
            return d;
        }
        let mut z = solve(&res);
        let mut p = z.clone();
        let mut rz = dot(&res, &z);
        let mut ap = vec![0.0; n];
        for _ in 0..100 {
            self.apply(&p, &mut ap);
            let pap = dot(&p, &ap);
            if pap.is_nan() || pap <= 0.0 || !rz.is_finite() {
                break;
            }
            let alpha = rz / pap;
            for i in 0..n {
                d[i] += alpha * p[i];
                res[i] -= alpha * ap[i];
            }
            if norm(&res) <= target {
                break;
            }
            z = solve(&res);
            let rz_new = dot(&res, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            for i in 0..n {
                p[i] = z[i] + beta * p[i];
            }
        }
        d
    }

    /// Currents (A) out of the source, `Σ g (1 − x_i)`, and into the sink, `Σ g x_i`, each
    /// plus the direct edge, from double-double potentials, in double-double.
    pub(crate) fn terminal_currents(&self, hi: &[f64], lo: &[f64]) -> (f64, f64) {
        let mut out = [Dd::default(), Dd::default()];
        for (t, list) in self.terminal_edges.iter().enumerate() {
            for &(a, g) in list {
                let a = a as usize;
                let d = if t == 0 {
                    Dd::diff(1.0, 0.0, hi[a], lo[a])
                } else {
                    Dd::diff(hi[a], lo[a], 0.0, 0.0)
                };
                out[t].add_scaled(g, d);
            }
            out[t].add(self.direct);
        }
        (out[0].value(), out[1].value())
    }

    /// Factors the reduced Laplacian and solves for 1 V between the terminals.
    ///
    /// The potentials are kept in double-double and refined against the flux-form residual
    /// (mixed-precision iterative refinement): a double potential near 0.5 V cannot resolve a
    /// drop of 1e-12 V across a very conductive contact, and the current through it would be
    /// wrong in its fourth digit; in double-double it keeps sixteen.
    pub fn solve(&self, opts: &SolveOptions) -> Result<Solution, SolveError> {
        self.solve_with(opts, None)
    }

    /// [`GroundedNetwork::solve`], reusing symbolic analyses from `cache` when the sparsity
    /// pattern has been seen before.
    pub fn solve_with(
        &self,
        opts: &SolveOptions,
        cache: Option<&SymbolicCache>,
    ) -> Result<Solution, SolveError> {
        let n = self.n_free;
        if n == 0 {
            // Only direct source–sink conductance (the builder guarantees it is positive).
            return Ok(Solution {
                resistance_ohm: 1.0 / self.direct,
                current_source: self.direct,
                current_sink: self.direct,
                current_imbalance: 0.0,
                residual: 0.0,
                refinement_steps: 0,
                method: Method::Cholesky,
                error_estimate: 0.5 * f64::EPSILON,
                converged: true,
                potentials: opts.keep_potentials.then(Vec::new),
            });
        }
        if opts.method == Method::Cg {
            return Ok(self.solve_cg(opts));
        }
        let asm = self.assemble();
        let symbolic = analyse(&asm.matrix, cache)?;
        if opts.method == Method::Auto && Factor::bytes(&symbolic) > opts.max_factor_bytes {
            return Ok(self.solve_cg(opts));
        }
        let llt = Factor::new(&asm.matrix, symbolic, opts.par)?;
        let mut b = Mat::<f64>::zeros(n, 1);
        for &(a, g) in &self.terminal_edges[0] {
            b[(a as usize, 0)] += g;
        }
        let b_norm = (0..n).map(|i| b[(i, 0)].abs()).fold(0.0, f64::max);
        let a_norm = asm.row_abs.iter().copied().fold(0.0, f64::max);
        let mut x = b.clone();
        llt.solve_in_place(x.as_mut());
        let mut hi: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
        let mut lo = vec![0.0; n];
        let mut r = vec![0.0; n];
        let mut rnorm = self.residual(&hi, &lo, &mut r);
        let mut steps = 0;
        while steps < opts.max_refinement && rnorm > 0.0 {
            let d = self.correction(&llt, &r);
            let (mut th, mut tl) = (hi.clone(), lo.clone());
            for i in 0..n {
                let s = Dd::diff(th[i], tl[i], -d[i], 0.0);
                th[i] = s.hi();
                tl[i] = s.lo();
            }
            let mut r_trial = vec![0.0; n];
            let tnorm = self.residual(&th, &tl, &mut r_trial);
            steps += 1;
            if tnorm >= rnorm {
                break;
            }
            (hi, lo, r, rnorm) = (th, tl, r_trial, tnorm);
        }
        let x_norm = hi.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let denom = a_norm * x_norm + b_norm;
        let residual = if denom > 0.0 { rnorm / denom } else { 0.0 };
        let (i_source, i_sink) = self.terminal_currents(&hi, &lo);
        let mean = 0.5 * (i_source + i_sink);
        let imbalance = (i_source - i_sink).abs() / mean;
        // R itself is rounded to a double: no estimate below half an ulp.
        let error_estimate = imbalance.max(residual).max(0.5 * f64::EPSILON);
        Ok(Solution {
            resistance_ohm: 1.0 / mean,
            current_source: i_source,
            current_sink: i_sink,
            current_imbalance: imbalance,
            residual,
            refinement_steps: steps,
            method: Method::Cholesky,
            error_estimate,
            converged: error_estimate <= opts.tolerance,
            potentials: opts
                .keep_potentials
                .then(|| hi.iter().zip(&lo).map(|(h, l)| h + l).collect()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn solve(b: &GroundedNetworkBuilder) -> Solution {
        b.build().unwrap().solve(&SolveOptions::default()).unwrap()
    }

    #[test]
    fn series_chain() {
        // source –1– 0 –2– 1 –3– 2 –4– sink: 1 + 1/2 + 1/3 + 1/4 Ω.
        let mut b = GroundedNetwork::builder(3);
        b.terminal_edge(0, Terminal::Source, 1.0)
            .edge(0, 1, 2.0)
            .edge(1, 2, 3.0)
            .terminal_edge(2, Terminal::Sink, 4.0);
        let s = solve(&b);
        let exact = 1.0 + 0.5 + 1.0 / 3.0 + 0.25;
        assert!(
            (s.resistance_ohm - exact).abs() / exact < 1e-15,
            "{}",
            s.resistance_ohm
        );
        assert!(s.current_imbalance < 1e-15);
    }

    #[test]
    fn wheatstone_bridge_and_parallel_edges() {
        // Balanced bridge: the middle edge carries nothing. Parallel duplicate edges add.
        let mut b = GroundedNetwork::builder(2);
        b.terminal_edge(0, Terminal::Source, 1.0)
            .terminal_edge(1, Terminal::Source, 0.5)
            .terminal_edge(1, Terminal::Source, 0.5)
            .terminal_edge(0, Terminal::Sink, 1.0)
            .terminal_edge(1, Terminal::Sink, 1.0)
            .edge(0, 1, 7.0)
            .direct(0.25);
        let s = solve(&b);
        // Two branches of 2 Ω in parallel, and 4 Ω direct: 1/(0.5 + 0.5 + 0.25).
        assert!((s.resistance_ohm - 0.8).abs() < 1e-15);
    }

    #[test]
    fn rejects_floating_and_bad_edges() {
        let mut b = GroundedNetwork::builder(3);
        b.terminal_edge(0, Terminal::Source, 1.0)
            .terminal_edge(0, Terminal::Sink, 1.0)
            .edge(1, 2, 1.0);
        assert_eq!(
            b.build().unwrap_err(),
            SolveError::Floating {
                count: 2,
                example: 1
            }
        );
        let mut b = GroundedNetwork::builder(1);
        b.terminal_edge(0, Terminal::Source, 1.0);
        assert_eq!(b.build().unwrap_err(), SolveError::Disconnected);
        let mut b = GroundedNetwork::builder(1);
        b.edge(0, 0, 1.0);
        assert!(matches!(b.build(), Err(SolveError::BadEdge { .. })));
        let mut b = GroundedNetwork::builder(1);
        b.terminal_edge(0, Terminal::Source, f64::NAN);
        assert!(matches!(b.build(), Err(SolveError::BadEdge { .. })));
        let mut b = GroundedNetwork::builder(1);
        b.edge(0, 3, 1.0);
        assert!(matches!(
            b.build(),
            Err(SolveError::NodeOutOfRange { node: 3, .. })
        ));
    }

    /// A random connected graph with conductances over `spread` decades, compared with a dense
    /// LU solve of the full Laplacian (an independent assembly and factorisation).
    #[test]
    fn random_stiff_network_matches_dense_and_balances() {
        for (seed, spread) in [(1u64, 0.0), (2, 6.0), (3, 12.0)] {
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            let n = 300;
            let mut b = GroundedNetwork::builder(n);
            let mut full = Mat::<f64>::zeros(n + 2, n + 2);
            let add = |full: &mut Mat<f64>, a: usize, c: usize, g: f64| {
                full[(a, a)] += g;
                full[(c, c)] += g;
                full[(a, c)] -= g;
                full[(c, a)] -= g;
            };
            let g_of = |rng: &mut rand::rngs::StdRng| 10f64.powf(rng.random::<f64>() * spread);
            for i in 1..n {
                let j = rng.random_range(0..i);
                let g = g_of(&mut rng);
                b.edge(i, j, g);
                add(&mut full, i, j, g);
            }
            for _ in 0..2 * n {
                let i = rng.random_range(0..n);
                let j = rng.random_range(0..n);
                if i != j {
                    let g = g_of(&mut rng);
                    b.edge(i, j, g);
                    add(&mut full, i, j, g);
                }
            }
            for t in 0..10 {
                let g = g_of(&mut rng);
                b.terminal_edge(t, Terminal::Source, g);
                add(&mut full, t, n, g);
                let g = g_of(&mut rng);
                b.terminal_edge(n - 1 - t, Terminal::Sink, g);
                add(&mut full, n - 1 - t, n + 1, g);
            }
            let s = solve(&b);
            // Dense: fix V_source = 1, V_sink = 0 by replacing their rows.
            let mut a = full.clone();
            let mut rhs = Mat::<f64>::zeros(n + 2, 1);
            for k in [n, n + 1] {
                for j in 0..n + 2 {
                    a[(k, j)] = 0.0;
                }
                a[(k, k)] = 1.0;
            }
            rhs[(n, 0)] = 1.0;
            let v = a.partial_piv_lu().solve(&rhs);
            let mut i_src = 0.0;
            for j in 0..n + 2 {
                if j != n {
                    i_src -= full[(n, j)] * (1.0 - v[(j, 0)]);
                }
            }
            let r_dense = 1.0 / i_src;
            let rel = (s.resistance_ohm - r_dense).abs() / r_dense;
            // The dense reference itself loses accuracy with the spread (κ up to ~1e14).
            let tol = if spread > 10.0 { 1e-4 } else { 1e-10 };
            assert!(
                rel < tol,
                "spread {spread}: sparse {} dense {r_dense} rel {rel:e}",
                s.resistance_ohm
            );
            assert!(
                s.current_imbalance < 1e-12,
                "spread {spread}: imbalance {:e}",
                s.current_imbalance
            );
            assert!(
                s.residual < 1e-15,
                "spread {spread}: residual {:e}",
                s.residual
            );
        }
    }
}
