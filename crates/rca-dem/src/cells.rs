//! Neighbour search: a cell list (cells at least as wide as the largest interaction range
//! `2 r_max + skin`) builds a Verlet list of pairs closer than `ri + rj + skin`; it is rebuilt
//! when some particle has moved more than `skin/2` since the last build (LAMMPS/LIGGGHTS
//! `neighbor SKIN bin` with `neigh_modify delay 0 check yes`). O(n) per build.
//!
//! Output order is fixed — pairs sorted by (i, j), i < j, indices into the particle arrays —
//! whatever the thread count, because each particle's partners are collected and sorted on
//! their own and concatenated in particle order.

use rayon::prelude::*;

use crate::vec3::V3;

/// Pairs `(i, j)`, `i < j`, within `ri + rj + skin`, sorted. `x` in m.
pub fn build_pairs(x: &[V3], radius: &[f64], skin: f64) -> Vec<(u32, u32)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = radius.iter().copied().fold(0.0, f64::max);
    let mut cs = 2.0 * rmax + skin;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in x {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    // Keep the grid at most ~8 cells per particle (a few far-flung particles must not make
    // it huge): widen the cells if needed.
    let dims = |cs: f64| -> [usize; 3] {
        [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cs).floor() as usize) + 1)
    };
    let mut d = dims(cs);
    while (d[0] as f64) * (d[1] as f64) * (d[2] as f64) > 8.0 * n as f64 + 64.0 {
        cs *= 1.5;
        d = dims(cs);
    }
    let cell_of = |p: &V3| -> [usize; 3] {
        [0, 1, 2].map(|k| (((p[k] - lo[k]) / cs).floor() as usize).min(d[k] - 1))
    };
    let ncell = d[0] * d[1] * d[2];
    let lin = |c: [usize; 3]| (c[2] * d[1] + c[1]) * d[0] + c[0];
    // Counting sort of particles by cell (stable: particle order within a cell).
    let cells: Vec<usize> = x.iter().map(|p| lin(cell_of(p))).collect();
    let mut start = vec![0usize; ncell + 1];
    for &c in &cells {
        start[c + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        order[fill[c]] = i as u32;
        fill[c] += 1;
    }
    let per: Vec<Vec<u32>> = (0..n)
        .into_par_iter()
        .with_min_len(64)
        .map(|i| {
            let c = cell_of(&x[i]);
            let mut out = Vec::new();
            for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                        if (0..3).any(|k| q[k] < 0 || q[k] >= d[k] as i64) {
                            continue;
                        }
                        let cc = lin([q[0] as usize, q[1] as usize, q[2] as usize]);
                        for &j in &order[start[cc]..start[cc + 1]] {
                            if (j as usize) <= i {
                                continue;
                            }
                            let j_ = j as usize;
                            let cut = radius[i] + radius[j_] + skin;
                            let dd = [x[i][0] - x[j_][0], x[i][1] - x[j_][1], x[i][2] - x[j_][2]];
                            if dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2] < cut * cut {
                                out.push(j);
                            }
                        }
                    }
                }
            }
            out.sort_unstable();
            out
        })
        .collect();
    let mut pairs = Vec::with_capacity(per.iter().map(Vec::len).sum());
    for (i, js) in per.into_iter().enumerate() {
        pairs.extend(js.into_iter().map(|j| (i as u32, j)));
    }
    pairs
}

/// For each particle, the pairs it belongs to, in pair order: CSR `(start, entries)` where
/// an entry is `(pair index, true if the particle is the pair's i)`.
pub fn incidence(n: usize, pairs: &[(u32, u32)]) -> (Vec<usize>, Vec<(u32, bool)>) {
    let mut start = vec![0usize; n + 1];
    for &(i, j) in pairs {
        start[i as usize + 1] += 1;
        start[j as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut entries = vec![(0u32, false); start[n]];
    for (p, &(i, j)) in pairs.iter().enumerate() {
        entries[fill[i as usize]] = (p as u32, true);
        fill[i as usize] += 1;
        entries[fill[j as usize]] = (p as u32, false);
        fill[j as usize] += 1;
    }
    (start, entries)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, uniform};

    #[test]
    fn cell_list_equals_brute_force() {
        for (n, spread) in [(500usize, 0.2), (2000, 0.5), (50, 3.0)] {
            let mut x = Vec::new();
            let mut r = Vec::new();
            for k in 0..n as u64 {
                x.push([0, 1, 2].map(|c| spread * uniform(1, Stream::Feed, k, c)));
                r.push(0.005 + 0.01 * uniform(1, Stream::Prefill, k, 0));
            }
            // One particle far away stresses the grid-size guard.
            x[7] = [100.0, -50.0, 3.0];
            let skin = 0.004;
            let got = build_pairs(&x, &r, skin);
            let mut want = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    let d = crate::vec3::norm(crate::vec3::sub(x[i], x[j]));
                    if d < r[i] + r[j] + skin {
                        want.push((i as u32, j as u32));
                    }
                }
            }
            assert!(n < 100 || !want.is_empty());
            assert_eq!(got, want, "n = {n}");
            let (s, e) = incidence(n, &got);
            assert_eq!(e.len(), 2 * got.len());
            for i in 0..n {
                for &(p, first) in &e[s[i]..s[i + 1]] {
                    let (a, b) = got[p as usize];
                    assert_eq!(if first { a } else { b } as usize, i);
                }
            }
        }
    }
}
