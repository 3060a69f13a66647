//! Neighbour search: a cell list (cells at least as wide as `2 r_max + skin`) builds a Verlet
//! list of pairs closer than `ri + rj + (reach_i + reach_j)`, where a particle's reach is how
//! far it may move before the next build: `skin/2` for all but the particles already moving
//! fast at the build, which get more (`Engine::reach`). With every reach `skin/2` this is
//! LAMMPS/LIGGGHTS `neighbor SKIN bin` with `neigh_modify delay 0 check yes`. O(n) per build.
//!
//! Output order is fixed — pairs sorted by (i, j), i < j, indices into the particle arrays —
//! whatever the thread count, because each particle's partners are collected and sorted on
//! their own and concatenated in particle order.

use rayon::prelude::*;

use crate::vec3::V3;

/// Particles per parallel task of the pair search.
const CHUNK: usize = 512;

/// The cell grid over a set of particles: cells at least `2 r_max + skin` wide, widened if
/// needed so that there are at most ~8 cells per particle (a few far-flung particles must not
/// make it huge). Cells are numbered along the particles' shortest extent fastest and their
/// longest slowest, so that a contiguous range of the cell order (a thread's block) is a slab
/// across the longest extent: the smallest cut, hence the fewest pairs between blocks (a
/// furnace bed is wide and shallow: about 1.0 × 0.85 × 0.4 m at scale 1/6, where slabs in z
/// cut 2.5 times the area of slabs in x). Grid coordinates (`lo`, `d`, [`Grid::cell3`]) are
/// in that order: index 0 the fastest axis.
struct Grid {
    /// The space axis of each grid coordinate (fastest first).
    axes: [usize; 3],
    lo: V3,
    cs: f64,
    d: [usize; 3],
}

impl Grid {
    fn new(x: &[V3], radius: &[f64], skin: f64) -> Self {
        let n = x.len();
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
        // Axes by extent, shortest first (ties in axis order): a stable sort of three.
        let mut axes = [0, 1, 2];
        axes.sort_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])));
        let (lo, hi) = (axes.map(|k| lo[k]), axes.map(|k| hi[k]));
        let dims = |cs: f64| -> [usize; 3] {
            [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cs).floor() as usize) + 1)
        };
        let mut d = dims(cs);
        while (d[0] as f64) * (d[1] as f64) * (d[2] as f64) > 8.0 * n as f64 + 64.0 {
            cs *= 1.5;
            d = dims(cs);
        }
        Grid { axes, lo, cs, d }
    }

    /// The grid coordinates of position `p` (m), fastest axis first.
    fn cell3(&self, p: &V3) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            (((p[self.axes[k]] - self.lo[k]) / self.cs).floor() as usize).min(self.d[k] - 1)
        })
    }

    fn lin(&self, c: [usize; 3]) -> usize {
        (c[2] * self.d[1] + c[1]) * self.d[0] + c[0]
    }

    fn ncell(&self) -> usize {
        self.d[0] * self.d[1] * self.d[2]
    }

    /// Stable counting sort of the particles by cell: `(order, start)`, `order[k]` the index
    /// of the k-th particle in cell order, `start[c]..start[c + 1]` the places of cell `c`.
    fn sort(&self, x: &[V3]) -> (Vec<u32>, Vec<u32>) {
        let cells: Vec<u32> = x
            .par_iter()
            .with_min_len(CHUNK)
            .map(|p| self.lin(self.cell3(p)) as u32)
            .collect();
        let ncell = self.ncell();
        let mut start = vec![0u32; ncell + 1];
        for &c in &cells {
            start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; x.len()];
        for (i, &c) in cells.iter().enumerate() {
            order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        (order, start)
    }
}

/// The particles in cell order (see `Grid`: the longest extent slowest; the given order
/// within a cell): neighbours in space are then mostly neighbours in memory, and a contiguous
/// range of the order is a slab across the longest extent.
pub struct CellOrder {
    /// `order[k]` is the index of the k-th particle in cell order.
    pub order: Vec<u32>,
    grid: Grid,
    start: Vec<u32>,
}

/// Sorts the particles into cell order for a search within `ri + rj + skin`.
pub fn cell_order(x: &[V3], radius: &[f64], skin: f64) -> CellOrder {
    if x.is_empty() {
        return CellOrder {
            order: Vec::new(),
            grid: Grid {
                axes: [0, 1, 2],
                lo: [0.0; 3],
                cs: 1.0,
                d: [1; 3],
            },
            start: vec![0, 0],
        };
    }
    let grid = Grid::new(x, radius, skin);
    let (order, start) = grid.sort(x);
    CellOrder { order, grid, start }
}

impl CellOrder {
    /// The pairs `(i, j)`, `i < j`, closer than `ri + rj + (reach_i + reach_j)`, sorted, for
    /// the particles once permuted by `order` (`x`, `radius`, `reach` in the new order; m).
    /// With every reach at most `skin/2` (the `skin` of [`cell_order`]) this is
    /// [`build_pairs`]: every partner `j > i` lies in i's cell after it or in one of the 13
    /// cells that follow it in the cell numbering; those come as five runs of memory in
    /// increasing order (i's row of cells from i on; then the next row; then the three rows
    /// of the next layer), so each row of pairs comes out sorted, with no sort and no `j > i`
    /// test. A particle whose `r + reach` exceeds half a cell ("wide": one moving fast at the
    /// build) may have partners farther than the next cell: those are searched in every cell
    /// within its range and merged in.
    pub fn pairs(&self, x: &[V3], radius: &[f64], reach: &[f64]) -> Vec<(u32, u32)> {
        let n = x.len();
        if n < 2 {
            return Vec::new();
        }
        let (grid, start) = (&self.grid, &self.start);
        let d = grid.d;
        let chunks: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut out = Vec::new();
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let ci = grid.cell3(&x[i]);
                    let xi = x[i];
                    // The cells of i's run along the fastest grid axis.
                    let x_lo = ci[0].saturating_sub(1);
                    let x_hi = (ci[0] + 1).min(d[0] - 1);
                    let mut scan = |a: usize, b: usize| {
                        for j in a..b {
                            let cut = radius[i] + radius[j] + (reach[i] + reach[j]);
                            let dd = [xi[0] - x[j][0], xi[1] - x[j][1], xi[2] - x[j][2]];
                            if dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2] < cut * cut {
                                out.push((i as u32, j as u32));
                            }
                        }
                    };
                    let row = |cy: usize, cz: usize| (cz * d[1] + cy) * d[0];
                    let r0 = row(ci[1], ci[2]);
                    scan(i + 1, start[r0 + x_hi + 1] as usize);
                    if ci[1] + 1 < d[1] {
                        let r = row(ci[1] + 1, ci[2]);
                        scan(start[r + x_lo] as usize, start[r + x_hi + 1] as usize);
                    }
                    if ci[2] + 1 < d[2] {
                        for cy in ci[1].saturating_sub(1)..=(ci[1] + 1).min(d[1] - 1) {
                            let r = row(cy, ci[2] + 1);
                            scan(start[r + x_lo] as usize, start[r + x_hi + 1] as usize);
                        }
                    }
                }
                out
            })
            .collect();
        let pairs = concat(chunks);
        let wide = self.wide_pairs(x, radius, reach);
        if wide.is_empty() {
            pairs
        } else {
            merge(&pairs, &wide)
        }
    }

    /// The pairs of the wide particles (see [`CellOrder::pairs`]) that the search of
    /// adjacent cells does not see, sorted as `(min, max)`: partners in cells two or more
    /// apart along some axis. The adjacent search examines every pair of particles in the
    /// same or adjacent cells (whichever comes first in memory finds the other), so the two
    /// sets are disjoint; a pair of two wide particles is kept from the first's side.
    fn wide_pairs(&self, x: &[V3], radius: &[f64], reach: &[f64]) -> Vec<(u32, u32)> {
        let (grid, start) = (&self.grid, &self.start);
        let half_cell = 0.5 * grid.cs;
        let wide: Vec<usize> = (0..x.len())
            .filter(|&i| radius[i] + reach[i] > half_cell)
            .collect();
        if wide.is_empty() {
            // Most builds: no particle moving fast.
            return Vec::new();
        }
        let mut is_wide = vec![false; x.len()];
        for &i in &wide {
            is_wide[i] = true;
        }
        let far = (0..x.len())
            .map(|i| radius[i] + reach[i])
            .fold(0.0, f64::max);
        let d = grid.d;
        let mut out: Vec<(u32, u32)> = wide
            .par_iter()
            .with_min_len(64)
            .fold(Vec::new, |mut out, &i| {
                let xi = x[i];
                let ci = grid.cell3(&xi);
                // The cells within i's largest range (no partner is farther than that):
                // along the slow axes those whose distance from i is below it, and in each
                // row the run of cells within what is left of it.
                let range = radius[i] + reach[i] + far;
                let u = [0, 1, 2].map(|k| xi[grid.axes[k]] - grid.lo[k]);
                let gap = |k: usize, c: usize| {
                    let a = c as f64 * grid.cs;
                    (a - u[k]).max(u[k] - (a + grid.cs)).max(0.0)
                };
                let k = (range / grid.cs).ceil() as usize;
                let span = |a: usize| ci[a].saturating_sub(k)..=(ci[a] + k).min(d[a] - 1);
                for cz in span(2) {
                    let gz = gap(2, cz);
                    for cy in span(1) {
                        let gy = gap(1, cy);
                        let rest = range * range - gz * gz - gy * gy;
                        if rest <= 0.0 {
                            continue;
                        }
                        let w = rest.sqrt();
                        // Truncation is the floor of these non-negative quotients.
                        let x_lo = ((u[0] - w).max(0.0) / grid.cs) as usize;
                        let x_hi = (((u[0] + w) / grid.cs) as usize).min(d[0] - 1);
                        let row = (cz * d[1] + cy) * d[0];
                        let mut run = |a: usize, b: usize| {
                            for j in start[row + a] as usize..start[row + b + 1] as usize {
                                if is_wide[j] && j < i {
                                    continue;
                                }
                                let cut = radius[i] + radius[j] + (reach[i] + reach[j]);
                                let dd = [xi[0] - x[j][0], xi[1] - x[j][1], xi[2] - x[j][2]];
                                if dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2] < cut * cut {
                                    out.push((i.min(j) as u32, i.max(j) as u32));
                                }
                            }
                        };
                        if cz.abs_diff(ci[2]) <= 1 && cy.abs_diff(ci[1]) <= 1 {
                            // The adjacent cells of this row are the adjacent search's.
                            if ci[0] >= x_lo + 2 {
                                run(x_lo, ci[0] - 2);
                            }
                            if ci[0] + 2 <= x_hi {
                                run(ci[0] + 2, x_hi);
                            }
                        } else if x_lo <= x_hi {
                            run(x_lo, x_hi);
                        }
                    }
                }
                out
            })
            .reduce(Vec::new, |mut a, b| {
                a.extend(b);
                a
            });
        out.par_sort_unstable();
        out
    }
}

/// The union of two sorted lists of pairs without duplicates, sorted.
fn merge(a: &[(u32, u32)], b: &[(u32, u32)]) -> Vec<(u32, u32)> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

/// The chunks' pairs, in chunk order.
fn concat(chunks: Vec<Vec<(u32, u32)>>) -> Vec<(u32, u32)> {
    let mut pairs = Vec::with_capacity(chunks.iter().map(Vec::len).sum());
    for c in chunks {
        pairs.extend(c);
    }
    pairs
}

/// Pairs `(i, j)`, `i < j`, within `ri + rj + skin`, sorted. `x` in m.
pub fn build_pairs(x: &[V3], radius: &[f64], skin: f64) -> Vec<(u32, u32)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let grid = Grid::new(x, radius, skin);
    let d = grid.d;
    let cell_of = |p: &V3| grid.cell3(p);
    // Positions and radii copied in cell order, so that a cell's candidates are contiguous
    // (already so when the particles are in cell order).
    let (order, start) = grid.sort(x);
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
                        // The three cells along the fastest grid axis are adjacent in the cell
                        // order: one run.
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
    concat(chunks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, uniform};

    /// The pairs of a cell-order search (indices in cell order), checked to be sorted
    /// without duplicates, as sorted `(min, max)` pairs of the particles' indices before the
    /// sort.
    fn in_input_order(co: &CellOrder, sorted: &[(u32, u32)]) -> Vec<(u32, u32)> {
        assert!(
            sorted.windows(2).all(|w| w[0] < w[1]),
            "sorted, no duplicates"
        );
        let mut back: Vec<(u32, u32)> = sorted
            .iter()
            .map(|&(a, b)| {
                let (a, b) = (co.order[a as usize], co.order[b as usize]);
                (a.min(b), a.max(b))
            })
            .collect();
        back.sort_unstable();
        back
    }

    #[test]
    fn cell_list_equals_brute_force() {
        // Cubes, and boxes longest in each of the axes (the grid numbers its cells along the
        // shortest extent fastest: every order of the axes is searched).
        let cases = [
            (500usize, 0.2, [1.0, 1.0, 1.0]),
            (2000, 0.5, [1.0, 1.0, 1.0]),
            (50, 3.0, [1.0, 1.0, 1.0]),
            (1500, 0.5, [2.5, 1.0, 0.4]),
            (1500, 0.5, [0.4, 2.5, 1.0]),
            (1500, 0.5, [1.0, 0.4, 2.5]),
        ];
        for (n, spread, stretch) in cases {
            let mut x = Vec::new();
            let mut r = Vec::new();
            for k in 0..n as u64 {
                x.push(
                    [0usize, 1, 2]
                        .map(|c| stretch[c] * spread * uniform(1, Stream::Feed, k, c as u64)),
                );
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
            assert_eq!(got, want, "n = {n}, stretch {stretch:?}");
            // The cell-order search on the permuted particles finds the same pairs.
            let co = cell_order(&x, &r, skin);
            let xs: Vec<V3> = co.order.iter().map(|&k| x[k as usize]).collect();
            let rs: Vec<f64> = co.order.iter().map(|&k| r[k as usize]).collect();
            let half = vec![0.5 * skin; n];
            let got = in_input_order(&co, &co.pairs(&xs, &rs, &half));
            assert_eq!(got, want, "cell order, n = {n}, stretch {stretch:?}");
            // The longest extent is numbered slowest (blocks are slabs across it), the
            // shortest fastest.
            if stretch != [1.0; 3] {
                let g = Grid::new(&x[8..], &r[8..], skin);
                let by_extent = |k: usize| stretch[g.axes[k]];
                assert!(
                    by_extent(0) < by_extent(1) && by_extent(1) < by_extent(2),
                    "{:?}",
                    g.axes
                );
            }
        }
    }

    /// Particles with reaches of up to 8 skins (fast at the build) have partners cells away:
    /// the cell-order search finds exactly the pairs within `ri + rj + (reach_i + reach_j)`,
    /// those in cells two or more apart among them.
    #[test]
    fn wide_reaches_equal_brute_force() {
        for (n, spread, stretch, every) in [
            (1500usize, 0.3, [1.0, 1.0, 1.0], 7u64),
            (2000, 0.5, [2.5, 1.0, 0.4], 3),
            (800, 0.25, [0.4, 1.0, 2.5], 20),
        ] {
            let x: Vec<V3> = (0..n as u64)
                .map(|k| {
                    [0usize, 1, 2]
                        .map(|c| stretch[c] * spread * uniform(2, Stream::Feed, k, c as u64))
                })
                .collect();
            let r: Vec<f64> = (0..n as u64)
                .map(|k| 0.005 + 0.01 * uniform(2, Stream::Prefill, k, 0))
                .collect();
            let skin = 0.004;
            let reach: Vec<f64> = (0..n as u64)
                .map(|k| {
                    let u = uniform(2, Stream::Prefill, k, 1);
                    if k % every == 1 {
                        (0.5 + 7.5 * u) * skin
                    } else {
                        0.5 * skin
                    }
                })
                .collect();
            let co = cell_order(&x, &r, skin);
            let mut want = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    let d = crate::vec3::norm(crate::vec3::sub(x[i], x[j]));
                    if d < r[i] + r[j] + (reach[i] + reach[j]) {
                        want.push((i as u32, j as u32));
                    }
                }
            }
            let apart = want
                .iter()
                .filter(|&&(i, j)| {
                    let (a, b) = (co.grid.cell3(&x[i as usize]), co.grid.cell3(&x[j as usize]));
                    (0..3).any(|k| a[k].abs_diff(b[k]) >= 2)
                })
                .count();
            assert!(apart > 5, "pairs in cells two apart: {apart}");
            let by = |v: &[f64]| -> Vec<f64> { co.order.iter().map(|&k| v[k as usize]).collect() };
            let xs: Vec<V3> = co.order.iter().map(|&k| x[k as usize]).collect();
            let got = in_input_order(&co, &co.pairs(&xs, &by(&r), &by(&reach)));
            assert_eq!(got, want, "n = {n}, stretch {stretch:?}");
        }
    }
}
