//! A random polydisperse packing against an independent reference: brute-force contacts
//! (nearest images, `d − L round(d/L)`, in a periodic box), the textbook form of eq. 14, and a
//! dense Gaussian elimination of the full Laplacian.

use crate::common::*;

/// R between the planes z = z0 (V = 1) and z = z1 (V = 0), computed densely; `period` gives
/// the box lengths along x and y when those are periodic.
fn dense_reference(
    parts: &[P],
    sigma_of: &dyn Fn(u32) -> f64,
    z0: f64,
    z1: f64,
    period: Option<[f64; 2]>,
) -> f64 {
    let cond: Vec<usize> = (0..parts.len())
        .filter(|&k| sigma_of(parts[k].kind) > 0.0)
        .collect();
    let n = cond.len();
    // Nodes 0..n particles, n = cathode, n + 1 = anode.
    let mut g = vec![vec![0.0f64; n + 2]; n + 2];
    let link = |g: &mut Vec<Vec<f64>>, a: usize, b: usize, c: f64| {
        g[a][b] += c;
        g[b][a] += c;
    };
    for (x, &a) in cond.iter().enumerate() {
        let (pa, ra, sa) = (parts[a].pos, parts[a].r, sigma_of(parts[a].kind));
        for (y, &b) in cond.iter().enumerate().skip(x + 1) {
            let (pb, rb, sb) = (parts[b].pos, parts[b].r, sigma_of(parts[b].kind));
            let mut d = [pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]];
            if let Some(l) = period {
                for k in 0..2 {
                    d[k] -= l[k] * (d[k] / l[k]).round();
                }
            }
            let rij = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if rij < ra + rb {
                let di = (ra * ra - rb * rb + rij * rij) / (2.0 * rij);
                let dj = rij - di;
                link(
                    &mut g,
                    x,
                    y,
                    1.0 / (half(di / ra, sa, ra) + half(dj / rb, sb, rb)),
                );
            }
        }
        let d_bottom = pa[2] - z0;
        assert!(
            d_bottom > 0.0 && z1 - pa[2] > 0.0,
            "the reference needs every centre between the planes"
        );
        if d_bottom < ra {
            link(&mut g, x, n, 1.0 / half(d_bottom / ra, sa, ra));
        }
        let d_top = z1 - pa[2];
        if d_top < ra {
            link(&mut g, x, n + 1, 1.0 / half(d_top / ra, sa, ra));
        }
    }
    // Keep the nodes reachable from a terminal (others would make the system singular).
    let mut seen = vec![false; n + 2];
    let mut stack = vec![n, n + 1];
    while let Some(v) = stack.pop() {
        if !std::mem::replace(&mut seen[v], true) {
            stack.extend((0..n + 2).filter(|&w| g[v][w] > 0.0 && !seen[w]));
        }
    }
    let free: Vec<usize> = (0..n).filter(|&v| seen[v]).collect();
    let m = free.len();
    // A v = b with A the Laplacian restricted to free nodes, b = conductance to the cathode.
    let mut a = vec![vec![0.0f64; m + 1]; m];
    for (i, &u) in free.iter().enumerate() {
        a[i][i] = g[u].iter().sum();
        for (j, &w) in free.iter().enumerate() {
            if i != j {
                a[i][j] = -g[u][w];
            }
        }
        a[i][m] = g[u][n];
    }
    let v = dense_solve(a);
    // Current into the anode.
    let i_anode: f64 = free
        .iter()
        .zip(&v)
        .map(|(&u, &vu)| g[u][n + 1] * vu)
        .sum::<f64>()
        + g[n][n + 1];
    1.0 / i_anode
}

/// 5 × 5 × 8 jittered spheres on a 20 mm lattice, three quarters conductive.
fn packing(seed: u64) -> Vec<P> {
    jittered_lattice([5, 5, 8], seed, 3)
}

/// rca's row for the packing between planes `z0` and `z1`, against the dense reference.
fn check_against_dense(seed: u64, parts: &[P], frame: String, period: Option<[f64; 2]>) {
    // Planes 8.5 mm from the outer layers' nominal centres: most end particles touch.
    let (z0, z1) = (0.0015, 0.01 + 7.0 * 0.02 + 0.0085);
    let materials =
        "[materials.coke]\ntypes = [1]\nconductivity = 5000.0\n[materials.ore]\ntypes = [2]\n";
    let dir = scratch(&plane_scene(materials, z0, z1, ""), &[frame]);
    let row = &process_ok(dir.path(), &[])[0];
    assert_eq!(
        row["connected"], "true",
        "seed {seed}: the packing should percolate"
    );
    let got = num(row, "resistance_ohm");
    let reference = dense_reference(
        parts,
        &|t| if t == 1 { 5000.0 } else { 0.0 },
        z0,
        z1,
        period,
    );
    let rel = (got - reference).abs() / reference;
    assert!(
        rel < 1e-10,
        "seed {seed}: rca {got} vs dense {reference} (rel {rel:e})"
    );
    assert!(
        num(row, "current_imbalance") < 1e-9,
        "seed {seed}: {}",
        row["current_imbalance"]
    );
    assert!(num(row, "residual") < 1e-14);
    assert!(
        num(row, "n_network") < num(row, "n_conductive"),
        "some conductive particles are pruned"
    );
}

#[test]
fn random_packing_matches_dense_reference_and_balances() {
    for seed in [1u64, 2, 3] {
        let parts = packing(seed);
        check_against_dense(seed, &parts, atoms_frame(0, &parts), None);
    }
}

#[test]
fn periodic_random_packing_matches_dense_reference() {
    // The same packings in a box periodic in x and y, 0.1 m (five lattice spacings) wide: the
    // outer columns touch their neighbours' images across the faces. The box is [0, 0.1] m, so
    // the jittered first column lies partly outside it, as LIGGGHTS' positions between
    // neighbour-list rebuilds do.
    for seed in [1u64, 2, 3] {
        let parts = packing(seed);
        let frame = atoms_frame(0, &parts).replace(
            "ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\n",
            "ITEM: BOX BOUNDS pp pp ff\n0 0.1\n0 0.1\n-1 1\n",
        );
        let reference_open = dense_reference(
            &parts,
            &|t| if t == 1 { 5000.0 } else { 0.0 },
            0.0015,
            0.1585,
            None,
        );
        let reference = dense_reference(
            &parts,
            &|t| if t == 1 { 5000.0 } else { 0.0 },
            0.0015,
            0.1585,
            Some([0.1, 0.1]),
        );
        // The faces carry current: the periodic box conducts better than the open one.
        assert!(
            reference < 0.95 * reference_open,
            "{reference} vs {reference_open}"
        );
        check_against_dense(seed, &parts, frame, Some([0.1, 0.1]));
    }
}
