//! Finding contacts geometrically, for dumps without a pair or wall contact dump.
//!
//! Architecture invariant: works on plain arrays of centres (m) and radii (m) and a subset of
//! row indices to consider; knows nothing of files, materials or conductances. Pair search is
//! O(n) with a cell list whose cell is the largest diameter in the subset.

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
/// Cell list with cells of the largest diameter: particles are sorted by cell (a
/// dense grid when the bed fills its bounding box, the occupied cells only otherwise), and
/// each cell is checked against itself and its 13 forward neighbours, so each pair is
/// examined once.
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
    let cell_of = |p: &[f64; 3]| -> [u64; 3] {
        [0, 1, 2].map(|d| (((p[d] - lo[d]) / cell).floor() as u64).min(dims[d] - 1))
    };
    let linear = |c: [u64; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    // Particles sorted by cell, with their cell's linear index.
    let mut keyed: Vec<(u64, u32)> = subset
        .iter()
        .map(|&k| (linear(cell_of(&pos[k as usize])), k))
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
    // Cell lookup: a dense table when the grid is not much larger than the bed, binary
    // search over the occupied cells otherwise.
    let dense: Option<Vec<u32>> = (n_cells <= 8 * subset.len() as u64 + 4096).then(|| {
        let mut t = vec![u32::MAX; n_cells as usize];
        for (slot, &(c, _, _)) in occupied.iter().enumerate() {
            t[c as usize] = slot as u32;
        }
        t
    });
    let find = |c: u64| -> Option<usize> {
        match &dense {
            Some(t) => {
                let s = t[c as usize];
                (s != u32::MAX).then_some(s as usize)
            }
            None => occupied.binary_search_by_key(&c, |o| o.0).ok(),
        }
    };
    let sorted_pos: Vec<[f64; 3]> = keyed.iter().map(|&(_, k)| pos[k as usize]).collect();
    let sorted_r: Vec<f64> = keyed.iter().map(|&(_, k)| radius[k as usize]).collect();
    // The 13 forward neighbours of a cell (half of the 26), plus the cell itself.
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
        let (pa, pb) = (sorted_pos[a], sorted_pos[b]);
        let d2 = (pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2) + (pa[2] - pb[2]).powi(2);
        let sum = sorted_r[a] + sorted_r[b];
        if d2 < sum * sum {
            let delta = sum - d2.sqrt();
            if delta > 0.0 {
                let (i, j) = (keyed[a].1, keyed[b].1);
                out.push(PairContact {
                    i: i.min(j),
                    j: i.max(j),
                    delta,
                });
            }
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
            let Some(slot) = find(linear([x as u64, y as u64, z as u64])) else {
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
    subset
        .iter()
        .filter_map(|&k| {
            let r = radius[k as usize];
            let delta = r - geometry.distance(pos[k as usize]);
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

    #[test]
    fn cell_list_matches_brute_force_on_a_polydisperse_cloud() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let n = 2000;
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
        let subset: Vec<u32> = (0..n as u32).filter(|k| k % 3 != 0).collect();
        let fast = find_pairs(&pos, &radius, &subset);
        let mut slow = Vec::new();
        for (x, &a) in subset.iter().enumerate() {
            for &b in &subset[x + 1..] {
                let (pa, pb) = (pos[a as usize], pos[b as usize]);
                let d =
                    ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2) + (pa[2] - pb[2]).powi(2))
                        .sqrt();
                let delta = radius[a as usize] + radius[b as usize] - d;
                if delta > 0.0 {
                    slow.push((a, b));
                }
            }
        }
        assert!(slow.len() > 300, "{}", slow.len());
        assert_eq!(fast.iter().map(|c| (c.i, c.j)).collect::<Vec<_>>(), slow);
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
