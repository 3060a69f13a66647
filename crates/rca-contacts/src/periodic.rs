//! The pair search in a box that is periodic along some axes: minimum-image contacts, found by
//! the ordinary cell-list search over the particles and their images near the periodic faces.

use crate::{PairContact, find_pairs};

/// A periodic axis of the box: its lower bound and length, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicAxis {
    /// Lower bound of the box along the axis, m.
    pub lo: f64,
    /// Box length along the axis, m.
    pub len: f64,
}

/// `b − a` along each axis, the periodic ones reduced to the nearest image
/// (`d − L·round(d/L)`, the same arithmetic as the pair-dump consistency check).
pub fn minimum_image(a: [f64; 3], b: [f64; 3], periodic: &[Option<PeriodicAxis>; 3]) -> [f64; 3] {
    let mut d = [0.0; 3];
    for k in 0..3 {
        d[k] = b[k] - a[k];
        if let Some(p) = periodic[k] {
            d[k] -= p.len * (d[k] / p.len).round();
        }
    }
    d
}

/// All touching pairs among `subset`, as [`find_pairs`], with the distance of every pair that
/// of its nearest image along the `periodic` axes. Positions may lie outside the box (LIGGGHTS
/// remaps them only when it rebuilds its neighbour lists). Each pair is one contact: in a box
/// shorter than `2 (ri + rj)` along a periodic axis two images of one partner could both
/// touch, and only the nearest counts. Errors if a box length is not larger than the largest
/// diameter (a particle would touch its own image).
pub fn find_pairs_periodic(
    pos: &[[f64; 3]],
    radius: &[f64],
    subset: &[u32],
    periodic: &[Option<PeriodicAxis>; 3],
) -> Result<Vec<PairContact>, String> {
    if periodic.iter().all(Option::is_none) {
        return Ok(find_pairs(pos, radius, subset));
    }
    let r_max = subset
        .iter()
        .map(|&k| radius[k as usize])
        .fold(0.0f64, f64::max);
    let reach = 2.0 * r_max;
    for (k, p) in periodic.iter().enumerate() {
        if let Some(p) = p
            && !(p.len > reach && p.len.is_finite())
        {
            return Err(format!(
                "the box is {} m long along periodic axis {}, not more than the largest particle diameter ({reach} m): a particle would touch its own image",
                p.len,
                ["x", "y", "z"][k]
            ));
        }
    }
    // Wrapped into the box, then the images within `reach` of a periodic face.
    let wrap = |x: [f64; 3]| {
        let mut w = x;
        for k in 0..3 {
            if let Some(p) = periodic[k] {
                w[k] = p.lo + (x[k] - p.lo).rem_euclid(p.len);
            }
        }
        w
    };
    let mut apos = Vec::with_capacity(subset.len() * 2);
    let mut arad = Vec::with_capacity(subset.len() * 2);
    let mut orig: Vec<u32> = Vec::with_capacity(subset.len() * 2);
    let mut n_real = 0u32;
    for &k in subset {
        apos.push(wrap(pos[k as usize]));
        arad.push(radius[k as usize]);
        orig.push(k);
        n_real += 1;
    }
    for q in 0..subset.len() {
        let w = apos[q];
        // Shifts per axis: 0, and ±1 where the particle is within reach of a face.
        let shifts = |k: usize| -> Vec<f64> {
            let mut s = vec![0.0];
            if let Some(p) = periodic[k] {
                if w[k] < p.lo + reach {
                    s.push(p.len);
                }
                if w[k] > p.lo + p.len - reach {
                    s.push(-p.len);
                }
            }
            s
        };
        for sx in shifts(0) {
            for sy in shifts(1) {
                for sz in shifts(2) {
                    if sx == 0.0 && sy == 0.0 && sz == 0.0 {
                        continue;
                    }
                    apos.push([w[0] + sx, w[1] + sy, w[2] + sz]);
                    arad.push(arad[q]);
                    orig.push(subset[q]);
                }
            }
        }
    }
    let all: Vec<u32> = (0..apos.len() as u32).collect();
    let mut found: Vec<(u32, u32)> = find_pairs(&apos, &arad, &all)
        .into_iter()
        // A pair of two images is also found between a particle and an image.
        .filter(|c| c.i < n_real || c.j < n_real)
        .map(|c| {
            let (a, b) = (orig[c.i as usize], orig[c.j as usize]);
            (a.min(b), a.max(b))
        })
        .filter(|(a, b)| a != b)
        .collect();
    found.sort_unstable();
    found.dedup();
    // Overlaps from the nearest image of the positions as given, like the consistency check.
    Ok(found
        .into_iter()
        .filter_map(|(i, j)| {
            let d = minimum_image(pos[i as usize], pos[j as usize], periodic);
            let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let delta = radius[i as usize] + radius[j as usize] - dist;
            (delta > 0.0).then_some(PairContact { i, j, delta })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over all pairs with the minimum image.
    fn brute(pos: &[[f64; 3]], r: &[f64], per: &[Option<PeriodicAxis>; 3]) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let d = minimum_image(pos[i], pos[j], per);
                if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < r[i] + r[j] {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn equals_brute_force_minimum_image() {
        let mut s = 7u64;
        // Box lengths from a little above the largest diameter to several diameters, with
        // positions partly outside the box (not yet remapped).
        for (len, n) in [(0.0205, 6), (0.03, 20), (0.1, 400), (0.06, 200)] {
            for mask in [
                [true, false, false],
                [true, true, false],
                [true, true, true],
            ] {
                let per = mask.map(|p| p.then_some(PeriodicAxis { lo: -0.01, len }));
                let mut pos = Vec::new();
                let mut r = Vec::new();
                for _ in 0..n {
                    pos.push([0; 3].map(|_| -0.01 + (lcg(&mut s) * 1.1 - 0.05) * len));
                    r.push(0.006 + 0.004 * lcg(&mut s));
                }
                let subset: Vec<u32> = (0..n as u32).collect();
                let got: Vec<(u32, u32)> = find_pairs_periodic(&pos, &r, &subset, &per)
                    .unwrap()
                    .iter()
                    .map(|c| (c.i, c.j))
                    .collect();
                assert_eq!(got, brute(&pos, &r, &per), "len {len}, axes {mask:?}");
            }
        }
    }

    #[test]
    fn a_box_no_longer_than_a_diameter_is_refused() {
        let per = [Some(PeriodicAxis { lo: 0.0, len: 0.01 }), None, None];
        let e = find_pairs_periodic(&[[0.0; 3], [0.005, 0.0, 0.0]], &[0.005; 2], &[0, 1], &per);
        assert!(e.unwrap_err().contains("own image"));
    }
}
