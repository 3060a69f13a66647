//! Finding contacts geometrically, for dumps without a pair or wall contact dump.
//!
//! Architecture invariant: works on plain arrays of centres (m) and radii (m) and a subset of
//! row indices to consider; knows nothing of files, materials or conductances. Pair search is
//! O(n) with a cell list whose cell is the largest diameter in the subset.

use std::collections::HashMap;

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
pub fn find_pairs(pos: &[[f64; 3]], radius: &[f64], subset: &[u32]) -> Vec<PairContact> {
    if subset.len() < 2 {
        return Vec::new();
    }
    let r_max = subset
        .iter()
        .map(|&k| radius[k as usize])
        .fold(0.0f64, f64::max);
    let cell = 2.0 * r_max;
    let mut lo = [f64::INFINITY; 3];
    for &k in subset {
        for d in 0..3 {
            lo[d] = lo[d].min(pos[k as usize][d]);
        }
    }
    let key =
        |p: &[f64; 3]| -> [i64; 3] { [0, 1, 2].map(|d| ((p[d] - lo[d]) / cell).floor() as i64) };
    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::with_capacity(subset.len());
    for &k in subset {
        cells.entry(key(&pos[k as usize])).or_default().push(k);
    }
    let mut out = Vec::new();
    for &a in subset {
        let pa = pos[a as usize];
        let ra = radius[a as usize];
        let c = key(&pa);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(members) = cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &b in members {
                        if b <= a {
                            continue;
                        }
                        let pb = pos[b as usize];
                        let d2 = (pa[0] - pb[0]).powi(2)
                            + (pa[1] - pb[1]).powi(2)
                            + (pa[2] - pb[2]).powi(2);
                        let sum = ra + radius[b as usize];
                        if d2 < sum * sum {
                            let delta = sum - d2.sqrt();
                            if delta > 0.0 {
                                out.push(PairContact { i: a, j: b, delta });
                            }
                        }
                    }
                }
            }
        }
    }
    out.sort_by_key(|c| (c.i, c.j));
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
