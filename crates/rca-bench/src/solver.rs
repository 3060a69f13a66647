//! Relative error of R against wall time, per solver and tolerance, on random 3-D contact
//! graphs (mean degree ≈ 6, conductances log-uniform over `spread` decades, electrodes as two
//! slabs), the setting of the solver measurements in the project's spec.
//!
//! Reference: the default path (Cholesky with double-double refinement), whose error is at
//! round-off on every case checked against a double-double dense solve
//! (crates/rca-solver/tests/stiff.rs).

use std::time::Instant;

use crate::rng::Rng;
use anyhow::Result;
use clap::Args;
use rca_solver::{GroundedNetwork, Method, SolveOptions, Terminal};

/// Options of `rca-bench solver`.
#[derive(Args)]
pub struct SolverArgs {
    /// Numbers of nodes.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1000,10000,100000,1000000"
    )]
    sizes: Vec<usize>,
    /// Conductance spreads, in decades.
    #[arg(long, value_delimiter = ',', default_value = "0,6,12")]
    spreads: Vec<f64>,
    /// Seed.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Skip the CG rows above this many nodes (they run to the iteration limit on stiff
    /// networks, minutes per row at 1e6).
    #[arg(long, default_value_t = usize::MAX)]
    max_cg_size: usize,
}

fn network(n: usize, spread: f64, seed: u64) -> GroundedNetwork {
    let mut rng = Rng(seed);
    let pos: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.next(), rng.next(), rng.next()])
        .collect();
    // Pairs closer than `cut` (≈ 6 neighbours): spheres of radius cut/2 that overlap.
    let cut = (6.0 / (n as f64 * 4.0 / 3.0 * std::f64::consts::PI)).cbrt();
    let radius = vec![0.5 * cut; n];
    let all: Vec<u32> = (0..n as u32).collect();
    let pairs = rca_contacts::find_pairs(&pos, &radius, &all);
    let g = |rng: &mut Rng| 10f64.powf(rng.next() * spread);
    // Keep the nodes a terminal reaches.
    let mut adj = vec![Vec::new(); n];
    for c in &pairs {
        adj[c.i as usize].push(c.j as usize);
        adj[c.j as usize].push(c.i as usize);
    }
    let mut seen = vec![false; n];
    let mut stack: Vec<usize> = (0..n)
        .filter(|&v| pos[v][2] < 0.05 || pos[v][2] > 0.95)
        .collect();
    while let Some(v) = stack.pop() {
        if !std::mem::replace(&mut seen[v], true) {
            stack.extend(adj[v].iter().copied().filter(|&w| !seen[w]));
        }
    }
    let mut index = vec![usize::MAX; n];
    let mut m = 0;
    for v in 0..n {
        if seen[v] {
            index[v] = m;
            m += 1;
        }
    }
    let mut b = GroundedNetwork::builder(m);
    for c in &pairs {
        let (i, j) = (c.i as usize, c.j as usize);
        if seen[i] && seen[j] {
            b.edge(index[i], index[j], g(&mut rng));
        }
    }
    for v in 0..n {
        if seen[v] && pos[v][2] < 0.05 {
            b.terminal_edge(index[v], Terminal::Source, g(&mut rng));
        }
        if seen[v] && pos[v][2] > 0.95 {
            b.terminal_edge(index[v], Terminal::Sink, g(&mut rng));
        }
    }
    b.build()
        .unwrap_or_else(|e| panic!("generated network invalid: {e}"))
}

/// Prints the table.
pub fn run(args: SolverArgs) -> Result<()> {
    println!(
        "| unknowns | spread | method | time (s) | rel. error of R | error estimate | converged |"
    );
    println!("|---|---|---|---|---|---|---|");
    for &n in &args.sizes {
        for &spread in &args.spreads {
            let net = network(n, spread, args.seed);
            let methods: [(&str, SolveOptions); 5] = [
                (
                    "cholesky + dd refinement (default)",
                    SolveOptions::default(),
                ),
                (
                    "cholesky, no refinement",
                    SolveOptions {
                        method: Method::Cholesky,
                        max_refinement: 0,
                        ..Default::default()
                    },
                ),
                (
                    "jacobi-cg, tol 1e-6",
                    SolveOptions {
                        method: Method::Cg,
                        tolerance: 1e-6,
                        max_iterations: 20_000,
                        ..Default::default()
                    },
                ),
                (
                    "jacobi-cg, tol 1e-9",
                    SolveOptions {
                        method: Method::Cg,
                        tolerance: 1e-9,
                        max_iterations: 20_000,
                        ..Default::default()
                    },
                ),
                (
                    "jacobi-cg, tol 1e-12",
                    SolveOptions {
                        method: Method::Cg,
                        tolerance: 1e-12,
                        max_iterations: 20_000,
                        ..Default::default()
                    },
                ),
            ];
            let mut reference = f64::NAN;
            for (k, (name, opts)) in methods.iter().enumerate() {
                if opts.method == Method::Cg && n > args.max_cg_size {
                    continue;
                }
                let t = Instant::now();
                let s = net.solve(opts)?;
                let secs = t.elapsed().as_secs_f64();
                if k == 0 {
                    reference = s.resistance_ohm;
                }
                let err = ((s.resistance_ohm - reference) / reference).abs();
                let err = if k == 0 {
                    "(reference)".to_string()
                } else {
                    format!("{err:.1e}")
                };
                println!(
                    "| {} | 1e{spread} | {name} | {secs:.3} | {err} | {:.1e} | {} |",
                    net.n_free(),
                    s.error_estimate,
                    if s.converged { "yes" } else { "**no**" }
                );
            }
        }
    }
    Ok(())
}
