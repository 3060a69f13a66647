//! Finding contacts geometrically, for dumps without a pair or wall contact dump.
//!
//! Architecture invariant: works on plain arrays of centres (m) and radii (m) and a subset of
//! row indices to consider; knows nothing of files, materials or conductances. Pair search is
//! O(n) with a cell list whose cell is the largest diameter in the subset.
//!
//! [`find_pairs`] searches the cells one of two ways. When the grid over the subset's bounding
//! box has at most about 8 cells per particle (a bed), the particles are bucketed by a
//! counting sort and each one, in row order, tests the 27 cells around its own (nine runs of
//! three cells adjacent in memory, branch-free) for partners of higher row: the contacts come
//! out sorted by `(i, j)` without a sort, and chunks of queries run on the calling rayon pool
//! with the same result for any number of threads. Otherwise (a few particles far apart) the
//! occupied cells are sorted and searched with a half stencil (a cell and its 13 forward
//! neighbours). [`find_pairs_periodic`] runs the same search over the particles wrapped into
//! the cell and their images within one diameter of the periodic faces, each pair's overlap
//! from its nearest image.
//!
//! Every overlap is within 1e-12 (relative) of the exact value for the given doubles: one
//! below [`EXACT_BELOW`] of the sum of the radii is recomputed exactly ([`exact_overlap`],
//! `rca_model::compensated::gap`; docs/numerics.md §1).

mod periodic;

pub use periodic::{MAX_TILT, PeriodicCell, PeriodicError, find_pairs_periodic, minimum_image};
use rca_scene::Geometry;

/// Two touching particles (row indices, `i < j`) and their overlap in m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairContact {
    /// First row.
    pub i: u32,
    /// Second row.
    pub j: u32,
    /// `r_i + r_j − |x_i − x_j| > 0`, m.
    pub delta: f64,
}

/// A particle touching a surface and the overlap `r − distance` in m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceContact {
    /// Particle row.
    pub i: u32,
    /// Overlap with the surface, m (`≥ r` when the centre is on or behind it).
    pub delta: f64,
}

/// All touching pairs among `subset` (row indices into `pos` and `radius`), sorted by
/// `(i, j)`. Pairs at exactly zero overlap are not contacts.
///
/// Cell list with cells of the largest diameter. When the grid over the subset's bounding
/// box is not much larger than the subset (a bed), particles are bucketed by a counting sort
/// and each particle, in row order, looks for partners of higher row in the 27 cells around
/// its own (nine runs of three cells adjacent in memory), so the contacts come out sorted
/// without a sort. Otherwise (a few particles far apart) the occupied cells are sorted and
/// searched.
pub fn find_pairs(pos: &[[f64; 3]], radius: &[f64], subset: &[u32]) -> Vec<PairContact> {
    if subset.len() < 2 {
        return Vec::new();
    }
    let r_max = subset
        .iter()
        .map(|&k| radius[k as usize])
        .fold(0.0f64, f64::max);
    let cell = 2.0 * r_max;
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &k in subset {
        for d in 0..3 {
            lo[d] = lo[d].min(pos[k as usize][d]);
            hi[d] = hi[d].max(pos[k as usize][d]);
        }
    }
    let dims: [u64; 3] = [0, 1, 2].map(|d| ((hi[d] - lo[d]) / cell).floor() as u64 + 1);
    let n_cells = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
    let grid = Grid { lo, cell, dims };
    if n_cells <= 8 * subset.len() as u64 + 4096 {
        find_pairs_dense(pos, radius, subset, &grid)
    } else {
        find_pairs_sparse(pos, radius, subset, &grid)
    }
}

/// The cell grid over a subset's bounding box (m).
struct Grid {
    lo: [f64; 3],
    cell: f64,
    dims: [u64; 3],
}

impl Grid {
    fn cell_of(&self, p: &[f64; 3]) -> [u64; 3] {
        // `p ≥ lo`, so truncation is the floor (and avoids a libm call per coordinate).
        [0, 1, 2].map(|d| (((p[d] - self.lo[d]) / self.cell) as u64).min(self.dims[d] - 1))
    }

    fn linear(&self, c: [u64; 3]) -> u64 {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }
}

/// Squared distance (m²), symmetric to the bit in its arguments.
#[inline]
fn dist2(pa: &[f64; 3], pb: &[f64; 3]) -> f64 {
    (pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2) + (pa[2] - pb[2]).powi(2)
}

pub use rca_model::compensated::EXACT_BELOW;

/// A candidate pair's squared distance is compared with `(r_a + r_b)²` widened by this factor,
/// so that a pair whose exact overlap is a hair above zero is not lost to the rounding of the
/// two squares (a few ε each) before [`overlap`] decides.
const NEAR: f64 = 1.0 + 1e-14;

/// Overlap `r_a + r_b − |x_a − x_b|` (m) if positive, with a relative error below 1e-12 for any
/// overlap (the exact path below [`EXACT_BELOW`]). Symmetric to the bit in `a` and `b`, and the
/// same test as the branch-free one of the dense search.
#[inline]
fn overlap(pa: &[f64; 3], pb: &[f64; 3], ra: f64, rb: f64) -> Option<f64> {
    let d2 = dist2(pa, pb);
    let sum = ra + rb;
    if d2 < sum * sum * NEAR {
        let mut delta = sum - d2.sqrt();
        if delta < EXACT_BELOW * sum {
            delta = exact_overlap(pa, pb, ra, rb);
        }
        if delta > 0.0 {
            return Some(delta);
        }
    }
    None
}

/// `r_a + r_b − |x_b − x_a|` (m) to a few ulps of itself, from the coordinates as given.
#[cold]
pub fn exact_overlap(pa: &[f64; 3], pb: &[f64; 3], ra: f64, rb: f64) -> f64 {
    use rca_model::compensated::{gap, two_diff, two_sum};
    gap(two_sum(ra, rb), &[0, 1, 2].map(|k| two_diff(pb[k], pa[k])))
}

/// The search over a grid not much larger than the subset ([`find_pairs`]): particles
/// bucketed by cell, then queried in row order against the 27 cells around their own, in
/// chunks on the calling rayon pool.
fn find_pairs_dense(
    pos: &[[f64; 3]],
    radius: &[f64],
    subset: &[u32],
    grid: &Grid,
) -> Vec<PairContact> {
    let cells: Vec<u32> = subset
        .iter()
        .map(|&k| grid.linear(grid.cell_of(&pos[k as usize])) as u32)
        .collect();
    let buckets = Buckets::new(pos, radius, subset, &cells, grid.dims.map(|d| d as usize));
    // Queries in row order, so that each row's partners of higher row are all found when it
    // is visited and the output is sorted by (i, j).
    let mut queries: Vec<(u32, u32)> = subset.iter().copied().zip(cells).collect();
    if !queries.is_sorted_by_key(|q| q.0) {
        queries.sort_unstable_by_key(|q| q.0);
    }
    // The queries in chunks on the calling rayon pool (one chunk on one thread); the chunks'
    // contacts concatenated in order are those of one pass.
    let threads = rayon::current_num_threads();
    let per = if threads > 1 {
        queries.len().div_ceil(4 * threads).max(8192)
    } else {
        queries.len()
    };
    use rayon::prelude::*;
    let mut parts: Vec<Vec<PairContact>> = queries
        .par_chunks(per.max(1))
        .map(|chunk| buckets.search(pos, radius, chunk))
        .collect();
    if parts.len() == 1 {
        parts.pop().unwrap_or_default()
    } else {
        parts.concat()
    }
}

/// A subset's particles bucketed by cell (a counting sort), with their positions (m) and
/// radii (m) copied in bucket order, so that the candidates of a run of cells lie together.
struct Buckets {
    /// Grid dimensions, cells.
    dims: [usize; 3],
    /// The particles of cell `c` are `start[c]..start[c + 1]`.
    start: Vec<u32>,
    /// Centre of each bucketed particle, m.
    pos: Vec<[f64; 3]>,
    /// Radius of each bucketed particle, m.
    radius: Vec<f64>,
    /// Row of each bucketed particle.
    row: Vec<u32>,
}

impl Buckets {
    /// The particles of `subset`, whose linear cells are `cells`, in a grid of `dims`.
    fn new(
        pos: &[[f64; 3]],
        radius: &[f64],
        subset: &[u32],
        cells: &[u32],
        dims: [usize; 3],
    ) -> Self {
        let [nx, ny, nz] = dims;
        // Counting sort by cell: the particles of cell c are start[c]..start[c + 1].
        let mut start = vec![0u32; nx * ny * nz + 1];
        for &c in cells {
            start[c as usize + 1] += 1;
        }
        for c in 0..nx * ny * nz {
            start[c + 1] += start[c];
        }
        let mut next = start.clone();
        let mut bucket_pos = vec![[0.0; 3]; subset.len()];
        let mut bucket_r = vec![0.0; subset.len()];
        let mut bucket_row = vec![0u32; subset.len()];
        for (s, &k) in subset.iter().enumerate() {
            let at = &mut next[cells[s] as usize];
            let b = *at as usize;
            *at += 1;
            bucket_pos[b] = pos[k as usize];
            bucket_r[b] = radius[k as usize];
            bucket_row[b] = k;
        }
        Buckets {
            dims,
            start,
            pos: bucket_pos,
            radius: bucket_r,
            row: bucket_row,
        }
    }

    /// The nine runs of cells (bucket ranges) around linear cell `c`, how many of them there
    /// are (fewer at the grid's faces), and how many candidates they hold.
    fn runs_around(&self, c: usize) -> ([(usize, usize); 9], usize, usize) {
        let [nx, ny, nz] = self.dims;
        let (cx, cy, cz) = (c % nx, (c / nx) % ny, c / (nx * ny));
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
        let mut runs = [(0usize, 0usize); 9];
        let (mut n_runs, mut n_candidates) = (0, 0);
        for z in cz.saturating_sub(1)..=(cz + 1).min(nz - 1) {
            for y in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                let row = (z * ny + y) * nx;
                let run = (
                    self.start[row + x0] as usize,
                    self.start[row + x1 + 1] as usize,
                );
                n_candidates += run.1 - run.0;
                runs[n_runs] = run;
                n_runs += 1;
            }
        }
        (runs, n_runs, n_candidates)
    }

    /// The contacts of the queries `chunk` (`(row, linear cell)`, in row order) with partners
    /// of higher row, sorted by `(i, j)`; `pos` and `radius` (m) are indexed by row.
    fn search(&self, pos: &[[f64; 3]], radius: &[f64], chunk: &[(u32, u32)]) -> Vec<PairContact> {
        let mut out = Vec::with_capacity(chunk.len() + chunk.len() / 8);
        let mut found: Vec<(u32, u32)> = Vec::new();
        for &(i, c) in chunk {
            let (pi, ri) = (&pos[i as usize], radius[i as usize]);
            let (runs, n_runs, n_candidates) = self.runs_around(c as usize);
            // Every candidate is tested and written; only partners of higher row within reach
            // advance the count. Whether a candidate touches is unpredictable, so a branch per
            // candidate would cost more than the arithmetic.
            found.clear();
            found.resize(n_candidates, (0, 0));
            let mut n = 0;
            for &(b0, b1) in &runs[..n_runs] {
                for b in b0..b1 {
                    let j = self.row[b];
                    let d2 = dist2(pi, &self.pos[b]);
                    let sum = ri + self.radius[b];
                    found[n] = (j, b as u32);
                    n += usize::from((j > i) & (d2 < sum * sum * NEAR));
                }
            }
            found.truncate(n);
            found.sort_unstable_by_key(|f| f.0);
            out.extend(found.iter().filter_map(|&(j, b)| {
                let b = b as usize;
                overlap(pi, &self.pos[b], ri, self.radius[b]).map(|delta| PairContact {
                    i,
                    j,
                    delta,
                })
            }));
        }
        out
    }
}

fn find_pairs_sparse(
    pos: &[[f64; 3]],
    radius: &[f64],
    subset: &[u32],
    grid: &Grid,
) -> Vec<PairContact> {
    let dims = grid.dims;
    // Particles sorted by cell, with their cell's linear index.
    let mut keyed: Vec<(u64, u32)> = subset
        .iter()
        .map(|&k| (grid.linear(grid.cell_of(&pos[k as usize])), k))
        .collect();
    keyed.sort_unstable();
    // Occupied cells: (linear index, start, end) into `keyed`.
    let mut occupied: Vec<(u64, u32, u32)> = Vec::new();
    let mut start = 0;
    for k in 1..=keyed.len() {
        if k == keyed.len() || keyed[k].0 != keyed[start].0 {
            occupied.push((keyed[start].0, start as u32, k as u32));
            start = k;
        }
    }
    let sorted_pos: Vec<[f64; 3]> = keyed.iter().map(|&(_, k)| pos[k as usize]).collect();
    let sorted_r: Vec<f64> = keyed.iter().map(|&(_, k)| radius[k as usize]).collect();
    // The 13 forward neighbours of a cell (half of the 26); with the cell itself, each pair
    // is examined once.
    let mut offsets: Vec<[i64; 3]> = Vec::with_capacity(13);
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                if (dz, dy, dx) > (0, 0, 0) {
                    offsets.push([dx, dy, dz]);
                }
            }
        }
    }
    let mut out = Vec::new();
    let test = |a: usize, b: usize, out: &mut Vec<PairContact>| {
        if let Some(delta) = overlap(&sorted_pos[a], &sorted_pos[b], sorted_r[a], sorted_r[b]) {
            let (i, j) = (keyed[a].1, keyed[b].1);
            out.push(PairContact {
                i: i.min(j),
                j: i.max(j),
                delta,
            });
        }
    };
    for &(c, s0, e0) in &occupied {
        let (s0, e0) = (s0 as usize, e0 as usize);
        for a in s0..e0 {
            for b in a + 1..e0 {
                test(a, b, &mut out);
            }
        }
        let cx = c % dims[0];
        let cy = (c / dims[0]) % dims[1];
        let cz = c / (dims[0] * dims[1]);
        for o in &offsets {
            let (x, y, z) = (cx as i64 + o[0], cy as i64 + o[1], cz as i64 + o[2]);
            if x < 0
                || y < 0
                || z < 0
                || x >= dims[0] as i64
                || y >= dims[1] as i64
                || z >= dims[2] as i64
            {
                continue;
            }
            let key = grid.linear([x as u64, y as u64, z as u64]);
            let Ok(slot) = occupied.binary_search_by_key(&key, |o| o.0) else {
                continue;
            };
            let (s1, e1) = (occupied[slot].1 as usize, occupied[slot].2 as usize);
            for a in s0..e0 {
                for b in s1..e1 {
                    test(a, b, &mut out);
                }
            }
        }
    }
    out.sort_unstable_by_key(|c| (c.i, c.j));
    out
}

/// Particles of `subset` within their radius of `geometry`, in subset order.
pub fn find_surface_contacts(
    geometry: &Geometry,
    pos: &[[f64; 3]],
    radius: &[f64],
    subset: &[u32],
) -> Vec<SurfaceContact> {
    use rayon::prelude::*;
    // Chunks on the calling rayon pool; `collect` keeps the subset's order.
    subset
        .par_iter()
        .with_min_len(8192)
        .filter_map(|&k| {
            let delta = geometry.overlap(pos[k as usize], radius[k as usize]);
            (delta > 0.0).then_some(SurfaceContact { i: k, delta })
        })
        .collect()
}

/// One contact per particle, the deepest, from several rows per particle (a particle touching
/// several triangles of one mesh). Sorted by particle.
pub fn deepest_per_particle(mut rows: Vec<SurfaceContact>) -> Vec<SurfaceContact> {
    rows.sort_by(|a, b| a.i.cmp(&b.i).then(b.delta.total_cmp(&a.delta)));
    rows.dedup_by_key(|c| c.i);
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute_force(pos: &[[f64; 3]], radius: &[f64], subset: &[u32]) -> Vec<PairContact> {
        let mut rows = subset.to_vec();
        rows.sort_unstable();
        let mut slow = Vec::new();
        for (x, &a) in rows.iter().enumerate() {
            for &b in &rows[x + 1..] {
                // Every pair through the one overlap function: the search is under test here,
                // the overlap's arithmetic in `overlaps_are_exact_near_touching`.
                let (pa, pb) = (pos[a as usize], pos[b as usize]);
                if let Some(delta) = overlap(&pa, &pb, radius[a as usize], radius[b as usize]) {
                    slow.push(PairContact { i: a, j: b, delta });
                }
            }
        }
        slow
    }

    fn cloud(seed: u64, n: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let pos: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                [
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                    1e3 + rng.random::<f64>(),
                ]
            })
            .collect();
        let radius: Vec<f64> = (0..n).map(|_| 0.01 + 0.04 * rng.random::<f64>()).collect();
        (pos, radius)
    }

    #[test]
    fn cell_list_matches_brute_force_on_a_polydisperse_cloud() {
        let (pos, radius) = cloud(7, 2000);
        let subset: Vec<u32> = (0..2000u32).filter(|k| k % 3 != 0).collect();
        let slow = brute_force(&pos, &radius, &subset);
        assert!(slow.len() > 300, "{}", slow.len());
        // Same pairs, same overlaps to the bit.
        assert_eq!(find_pairs(&pos, &radius, &subset), slow);
    }

    #[test]
    fn subset_order_does_not_matter() {
        let (pos, radius) = cloud(8, 1500);
        let mut subset: Vec<u32> = (0..1500u32).filter(|k| k % 4 != 1).collect();
        subset.reverse();
        subset.swap(3, 400);
        assert_eq!(
            find_pairs(&pos, &radius, &subset),
            brute_force(&pos, &radius, &subset)
        );
    }

    #[test]
    fn parallel_search_equals_the_serial_one() {
        // Enough particles for several chunks of queries.
        let (pos, radius) = cloud(10, 60_000);
        let pos: Vec<[f64; 3]> = pos.iter().map(|p| [p[0] * 4.0, p[1] * 4.0, p[2]]).collect();
        let subset: Vec<u32> = (0..60_000u32).filter(|k| k % 5 != 2).collect();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| find_pairs(&pos, &radius, &subset))
        };
        let one = run(1);
        assert!(one.len() > 10_000, "{}", one.len());
        assert_eq!(one, run(3));
        assert!(one.windows(2).all(|w| (w[0].i, w[0].j) < (w[1].i, w[1].j)));
    }

    #[test]
    fn sparse_grid_matches_brute_force() {
        // Two clusters 1 km apart: the grid over both is far too large for a table.
        let (mut pos, radius) = cloud(9, 1200);
        for p in pos.iter_mut().skip(600) {
            p[0] += 1000.0;
        }
        let subset: Vec<u32> = (0..1200u32).collect();
        let slow = brute_force(&pos, &radius, &subset);
        assert!(slow.len() > 200, "{}", slow.len());
        assert_eq!(find_pairs(&pos, &radius, &subset), slow);
    }

    #[test]
    fn deepest_contact_wins() {
        let rows = vec![
            SurfaceContact { i: 4, delta: 1e-4 },
            SurfaceContact { i: 2, delta: 1e-5 },
            SurfaceContact { i: 4, delta: 3e-4 },
        ];
        assert_eq!(
            deepest_per_particle(rows),
            [
                SurfaceContact { i: 2, delta: 1e-5 },
                SurfaceContact { i: 4, delta: 3e-4 }
            ]
        );
    }
}
