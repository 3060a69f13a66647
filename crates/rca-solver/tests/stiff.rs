//! Stiff and extreme networks against exact or double-double references. Each test prints the
//! error it measured (`cargo test -p rca-solver --test stiff -- --nocapture`), and asserts the
//! bound stated for its class in docs/numerics.md.

#![allow(clippy::unwrap_used)]

#[path = "common/dd.rs"]
mod dd;

use rand::{Rng, SeedableRng};
use rca_solver::{GroundedNetwork, SolveOptions, Terminal};

/// Nodes `0..n_free` free, `n_free` = source, `n_free + 1` = sink.
fn solve(n_free: usize, edges: &[(usize, usize, f64)]) -> rca_solver::Solution {
    build(n_free, edges)
        .solve(&SolveOptions::default())
        .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// An `n × n × m` simple-cubic lattice of nodes with a random material each (conductivity
/// 1 or `10^spread`), edge conductance the series combination of the two half-nodes; the
/// bottom layer tied to the source, the top one to the sink.
fn lattice(n: usize, m: usize, spread: f64, seed: u64) -> (usize, Vec<(usize, usize, f64)>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let id = |i: usize, j: usize, k: usize| (k * n + j) * n + i;
    let nodes = n * n * m;
    let sigma: Vec<f64> = (0..nodes)
        .map(|_| {
            if rng.random::<bool>() {
                1.0
            } else {
                10f64.powf(spread)
            }
        })
        .collect();
    let g = |a: usize, b: usize| 2.0 / (1.0 / sigma[a] + 1.0 / sigma[b]);
    let mut edges = Vec::new();
    for k in 0..m {
        for j in 0..n {
            for i in 0..n {
                let a = id(i, j, k);
                if i + 1 < n {
                    edges.push((a, id(i + 1, j, k), g(a, id(i + 1, j, k))));
                }
                if j + 1 < n {
                    edges.push((a, id(i, j + 1, k), g(a, id(i, j + 1, k))));
                }
                if k + 1 < m {
                    edges.push((a, id(i, j, k + 1), g(a, id(i, j, k + 1))));
                }
                if k == 0 {
                    edges.push((a, nodes, 2.0 * sigma[a]));
                }
                if k == m - 1 {
                    edges.push((a, nodes + 1, 2.0 * sigma[a]));
                }
            }
        }
    }
    (nodes, edges)
}

#[test]
fn conductivity_spread_on_a_lattice() {
    for spread in [0.0, 3.0, 6.0, 9.0, 12.0, 15.0] {
        let (n, edges) = lattice(5, 7, spread, 11);
        let s = solve(n, &edges);
        let r = dd::resistance_dd(n + 2, &edges, n, n + 1);
        let err = rel(s.resistance_ohm, r);
        println!(
            "lattice 5x5x7, spread 1e{spread}: rel error {err:.2e}, imbalance {:.2e}, residual {:.2e}",
            s.current_imbalance, s.residual
        );
        assert!(err < 1e-12, "spread 1e{spread}: {err:e}");
        assert!(
            s.current_imbalance < 1e-12,
            "spread 1e{spread}: imbalance {:e}",
            s.current_imbalance
        );
    }
}

/// A random geometric graph in the unit cube (a stand-in for a packing), conductances
/// log-uniform over `spread` decades, slabs at z < 0.1 and z > 0.9 tied to the terminals.
fn random_packing(n: usize, spread: f64, seed: u64) -> (usize, Vec<(usize, usize, f64)>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let p: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.random(), rng.random(), rng.random()])
        .collect();
    let cut = (6.0 / (n as f64 * 4.19)).cbrt(); // about 6 neighbours each
    let mut edges = Vec::new();
    let g = |rng: &mut rand::rngs::StdRng| 10f64.powf(rng.random::<f64>() * spread);
    for a in 0..n {
        for b in a + 1..n {
            let d2: f64 = (0..3).map(|k| (p[a][k] - p[b][k]).powi(2)).sum();
            if d2 < cut * cut {
                edges.push((a, b, g(&mut rng)));
            }
        }
        if p[a][2] < 0.1 {
            edges.push((a, n, g(&mut rng)));
        }
        if p[a][2] > 0.9 {
            edges.push((a, n + 1, g(&mut rng)));
        }
    }
    // Keep only what a terminal reaches (the network crate's job in the real pipeline).
    let mut adj = vec![Vec::new(); n + 2];
    for &(a, b, _) in &edges {
        adj[a].push(b);
        adj[b].push(a);
    }
    let mut seen = vec![false; n + 2];
    let mut stack = vec![n, n + 1];
    while let Some(v) = stack.pop() {
        if !std::mem::replace(&mut seen[v], true) {
            stack.extend(adj[v].iter().copied().filter(|&w| !seen[w]));
        }
    }
    let keep: Vec<usize> = (0..n).filter(|&v| seen[v]).collect();
    let mut index = vec![usize::MAX; n + 2];
    for (k, &v) in keep.iter().enumerate() {
        index[v] = k;
    }
    let m = keep.len();
    index[n] = m;
    index[n + 1] = m + 1;
    let edges = edges
        .into_iter()
        .filter(|&(a, b, _)| seen[a] && seen[b])
        .map(|(a, b, g)| (index[a], index[b], g))
        .collect();
    (m, edges)
}

#[test]
fn conductance_spread_on_a_random_packing() {
    for spread in [0.0, 3.0, 6.0, 9.0, 12.0, 15.0] {
        let (n, edges) = random_packing(400, spread, 5);
        let s = solve(n, &edges);
        let r = dd::resistance_dd(n + 2, &edges, n, n + 1);
        let err = rel(s.resistance_ohm, r);
        println!(
            "random graph, {n} nodes, spread 1e{spread}: rel error {err:.2e}, imbalance {:.2e}, residual {:.2e}",
            s.current_imbalance, s.residual
        );
        assert!(err < 1e-12, "spread 1e{spread}: {err:e}");
        assert!(
            s.current_imbalance < 1e-12,
            "spread 1e{spread}: imbalance {:e}",
            s.current_imbalance
        );
    }
}

#[test]
fn a_million_in_series() {
    let n = 1_000_000;
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let g: Vec<f64> = (0..=n)
        .map(|_| 10f64.powf(rng.random::<f64>() * 6.0))
        .collect();
    let mut edges: Vec<(usize, usize, f64)> = (0..n - 1).map(|k| (k, k + 1, g[k + 1])).collect();
    edges.push((n, 0, g[0]));
    edges.push((n - 1, n + 1, g[n]));
    let s = solve(n, &edges);
    // Exact: the sum of the resistances, in double-double.
    let mut sum = dd::Dd::ZERO;
    for &gi in &g {
        sum = sum.add(dd::Dd::from(1.0).div(dd::Dd::from(gi)));
    }
    let err = rel(s.resistance_ohm, sum.to_f64());
    println!(
        "1e6 in series, solved as a system: rel error {err:.2e}, imbalance {:.2e}",
        s.current_imbalance
    );
    // Potentials stored as doubles could not do this: their spacing near 0.5 V is 1.1e-16
    // while the drop across a stiff link is I/g ≈ 1e-11 V, so each link's current would be
    // known to ~1e-5 and R to ~3e-7 (measured before the solver kept its potentials in
    // double-double). Kirchhoff would still balance, so the imbalance could not reveal it.
    // rca-network also removes chains before the solve (series elimination).
    assert!(err < 1e-12, "{err:e}");
    assert!(s.current_imbalance < 1e-12);
}

#[test]
fn star_complete_graph_and_touching_electrodes() {
    // Star: k leaves on a centre; even leaves tied to the source, odd ones to the sink.
    let k = 1000;
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    let mut edges = Vec::new();
    let (mut gs, mut gt) = (dd::Dd::ZERO, dd::Dd::ZERO);
    for leaf in 1..=k {
        let (a, b) = (
            10f64.powf(rng.random::<f64>() * 9.0),
            10f64.powf(rng.random::<f64>() * 9.0),
        );
        edges.push((0, leaf, a));
        edges.push((leaf, if leaf % 2 == 0 { k + 1 } else { k + 2 }, b));
        let (ad, bd) = (dd::Dd::from(a), dd::Dd::from(b));
        let series = ad.mul(bd).div(ad.add(bd));
        if leaf % 2 == 0 {
            gs = gs.add(series)
        } else {
            gt = gt.add(series)
        }
    }
    let s = solve(k + 1, &edges);
    let one = dd::Dd::from(1.0);
    let exact = one.div(gs).add(one.div(gt)).to_f64();
    println!(
        "star of {k}: rel error {:.2e}",
        rel(s.resistance_ohm, exact)
    );
    assert!(rel(s.resistance_ohm, exact) < 1e-13);

    // Complete graph K_n, all edges g: between two of its nodes R = 2/(n g).
    let n = 300;
    let mut edges = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            edges.push((a, b, 3.0));
        }
    }
    // Nodes 0 and 1 of K_n become the terminals n-2 and n-1 of the solver numbering.
    let relabel = |v: usize| match v {
        0 => n - 2,
        1 => n - 1,
        v => v - 2,
    };
    let e: Vec<_> = edges
        .iter()
        .map(|&(a, b, g)| (relabel(a), relabel(b), g))
        .collect();
    let s = solve(n - 2, &e);
    println!(
        "K_{n}: rel error {:.2e}",
        rel(s.resistance_ohm, 2.0 / (n as f64 * 3.0))
    );
    assert!(rel(s.resistance_ohm, 2.0 / (n as f64 * 3.0)) < 1e-13);
    // Nearly complete: drop every 7th edge; double-double reference.
    let e2: Vec<_> = e
        .iter()
        .enumerate()
        .filter(|(k, _)| k % 7 != 3)
        .map(|(_, &x)| x)
        .collect();
    let s = solve(n - 2, &e2);
    let r = dd::resistance_dd(n, &e2, n - 2, n - 1);
    println!(
        "nearly complete K_{n}: rel error {:.2e}",
        rel(s.resistance_ohm, r)
    );
    assert!(rel(s.resistance_ohm, r) < 1e-13);

    // Electrodes touching each other through one contact, alone and beside a path.
    let s = solve(0, &[(0, 1, 4.0)]);
    assert_eq!(s.resistance_ohm, 0.25);
    let s = solve(1, &[(1, 2, 4.0), (0, 1, 1.0), (0, 2, 1.0)]);
    assert!(rel(s.resistance_ohm, 1.0 / 4.5) < 1e-15);
}

fn build(n_free: usize, edges: &[(usize, usize, f64)]) -> GroundedNetwork {
    let (src, snk) = (n_free, n_free + 1);
    let mut b = GroundedNetwork::builder(n_free);
    for &(x, y, g) in edges {
        if x < n_free && y < n_free {
            b.edge(x, y, g);
        } else if x < n_free || y < n_free {
            let (a, t) = if x < n_free { (x, y) } else { (y, x) };
            b.terminal_edge(
                a,
                if t == src {
                    Terminal::Source
                } else {
                    Terminal::Sink
                },
                g,
            );
        } else {
            assert!((x == src && y == snk) || (x == snk && y == src));
            b.direct(g);
        }
    }
    b.build().unwrap()
}

#[test]
fn conjugate_gradients_report_their_error_honestly() {
    use rca_solver::Method;
    for (spread, max_iterations) in [(0.0, 20_000), (3.0, 20_000), (12.0, 3_000)] {
        let (n, edges) = random_packing(3000, spread, 21);
        let net = build(n, &edges);
        let direct = net.solve(&SolveOptions::default()).unwrap();
        let opts = SolveOptions {
            method: Method::Cg,
            max_iterations,
            ..Default::default()
        };
        let cg = net.solve(&opts).unwrap();
        let err = rel(cg.resistance_ohm, direct.resistance_ohm);
        println!(
            "CG, {n} nodes, spread 1e{spread}: {} iterations, converged {}, estimate {:.1e}, actual error {err:.1e}",
            cg.refinement_steps, cg.converged, cg.error_estimate
        );
        println!(
            "    imbalance {:.1e} (Cholesky: {:.1e})",
            cg.current_imbalance, direct.current_imbalance
        );
        assert_eq!(cg.method, Method::Cg);
        // The estimate is the half-width of a rigorous bracket (Dirichlet and Thomson), so
        // it must hold whether or not CG converged.
        assert!(
            err <= cg.error_estimate + 4.0 * f64::EPSILON,
            "error {err:e} beyond estimate {:e}",
            cg.error_estimate
        );
        if cg.converged {
            assert!(err <= opts.tolerance, "claimed converged but error {err:e}");
        } else {
            assert!(cg.error_estimate > opts.tolerance);
        }
        if spread == 0.0 {
            assert!(cg.converged, "a uniform network must converge");
        }
        if spread == 12.0 {
            assert!(
                !cg.converged,
                "Jacobi-CG is not expected to converge on 12 decades in 3000 iterations"
            );
        }
    }
}

#[test]
fn symbolic_analysis_is_reused_for_a_repeated_pattern() {
    let cache = rca_solver::SymbolicCache::new();
    let (n, edges) = random_packing(500, 6.0, 4);
    let first = build(n, &edges)
        .solve_with(&SolveOptions::default(), Some(&cache))
        .unwrap();
    // Same pattern, conductances doubled: R halves, the analysis is reused.
    let doubled: Vec<_> = edges.iter().map(|&(a, b, g)| (a, b, 2.0 * g)).collect();
    let second = build(n, &doubled)
        .solve_with(&SolveOptions::default(), Some(&cache))
        .unwrap();
    assert_eq!(cache.hits(), 1);
    assert!(rel(second.resistance_ohm, first.resistance_ohm / 2.0) < 1e-15);
    // A different pattern is analysed afresh.
    let (n2, edges2) = random_packing(500, 6.0, 5);
    build(n2, &edges2)
        .solve_with(&SolveOptions::default(), Some(&cache))
        .unwrap();
    assert_eq!(cache.hits(), 1);
}
