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

/// Particles per parallel task of the pair search.
const CHUNK: usize = 512;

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
    // Counting sort of particles by cell (stable: particle order within a cell), with the
    // positions and radii copied in cell order so that a cell's candidates are contiguous.
    let cells: Vec<u32> = x
        .par_iter()
        .with_min_len(CHUNK)
        .map(|p| lin(cell_of(p)) as u32)
        .collect();
    let mut start = vec![0u32; ncell + 1];
    for &c in &cells {
        start[c as usize + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        order[fill[c as usize] as usize] = i as u32;
        fill[c as usize] += 1;
    }
    let xs: Vec<V3> = order.iter().map(|&i| x[i as usize]).collect();
    let rs: Vec<f64> = order.iter().map(|&i| radius[i as usize]).collect();
    let chunks: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            let mut js: Vec<u32> = Vec::new();
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                js.clear();
                let ci = cell_of(&x[i]);
                let xi = x[i];
                let z = ci[2].saturating_sub(1)..=(ci[2] + 1).min(d[2] - 1);
                for cz in z {
                    for cy in ci[1].saturating_sub(1)..=(ci[1] + 1).min(d[1] - 1) {
                        // The three cells along x are adjacent in the cell order: one run.
                        let row = (cz * d[1] + cy) * d[0];
                        let a = start[row + ci[0].saturating_sub(1)] as usize;
                        let b = start[row + (ci[0] + 1).min(d[0] - 1) + 1] as usize;
                        for s in a..b {
                            let j = order[s];
                            if (j as usize) <= i {
                                continue;
                            }
                            let cut = radius[i] + rs[s] + skin;
                            let dd = [xi[0] - xs[s][0], xi[1] - xs[s][1], xi[2] - xs[s][2]];
                            if dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2] < cut * cut {
                                js.push(j);
                            }
                        }
                    }
                }
                js.sort_unstable();
                out.extend(js.iter().map(|&j| (i as u32, j)));
            }
            out
        })
        .collect();
    let mut pairs = Vec::with_capacity(chunks.iter().map(Vec::len).sum());
    for c in chunks {
        pairs.extend(c);
    }
    pairs
}

/// For each particle, the pairs it belongs to, in pair order: CSR `(start, entries)` where
/// an entry is `2 · pair index + 1` if the particle is the pair's i, `2 · pair index` if j.
pub fn incidence(n: usize, pairs: &[(u32, u32)]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for &(i, j) in pairs {
        start[i as usize + 1] += 1;
        start[j as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut entries = vec![0u32; start[n] as usize];
    for (p, &(i, j)) in pairs.iter().enumerate() {
        let p = p as u32;
        entries[fill[i as usize] as usize] = 2 * p + 1;
        fill[i as usize] += 1;
        entries[fill[j as usize] as usize] = 2 * p;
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
                for &q in &e[s[i] as usize..s[i + 1] as usize] {
                    let (a, b) = got[(q >> 1) as usize];
                    assert_eq!(if q & 1 == 1 { a } else { b } as usize, i);
                }
            }
        }
    }
}
