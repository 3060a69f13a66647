//! The pair search in a box that is periodic along some axes, orthogonal or triclinic:
//! minimum-image contacts, found by the ordinary cell-list search over the particles and their
//! images near the periodic faces.

use crate::{PairContact, find_pairs};

/// A simulation cell as LAMMPS and LIGGGHTS define it: the lower corner, the edge vectors
/// `a = (lx, 0, 0)`, `b = (xy, ly, 0)`, `c = (xz, yz, lz)` (m), and which of them are periodic.
/// An orthogonal box has zero tilts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicCell {
    /// Lower corner `[xlo, ylo, zlo]`, m.
    pub lo: [f64; 3],
    /// Edge lengths `[lx, ly, lz]`, m.
    pub len: [f64; 3],
    /// Tilt factors `[xy, xz, yz]`, m.
    pub tilt: [f64; 3],
    /// Periodic along `a`, `b`, `c` (x, y, z for an orthogonal box).
    pub periodic: [bool; 3],
}

impl PeriodicCell {
    /// A cell periodic nowhere: contacts are plain distances.
    pub const NONE: PeriodicCell = PeriodicCell {
        lo: [0.0; 3],
        len: [1.0; 3],
        tilt: [0.0; 3],
        periodic: [false; 3],
    };

    /// An orthogonal box.
    pub fn orthogonal(lo: [f64; 3], len: [f64; 3], periodic: [bool; 3]) -> Self {
        PeriodicCell {
            lo,
            len,
            tilt: [0.0; 3],
            periodic,
        }
    }

    /// Whether any axis is periodic.
    pub fn any(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    fn triclinic(&self) -> bool {
        self.tilt.iter().any(|&t| t != 0.0)
    }

    /// Edge vector `k` (0 = a, 1 = b, 2 = c), m.
    fn edge(&self, k: usize) -> [f64; 3] {
        let [lx, ly, lz] = self.len;
        let [xy, xz, yz] = self.tilt;
        [[lx, 0.0, 0.0], [xy, ly, 0.0], [xz, yz, lz]][k]
    }

    /// The cell's width across the two edges other than `k` (the distance between the faces
    /// that edge `k` crosses), m: `V / |e_i × e_j|`.
    fn width(&self, k: usize) -> f64 {
        if !self.triclinic() {
            return self.len[k];
        }
        let [lx, ly, lz] = self.len;
        let [xy, xz, yz] = self.tilt;
        match k {
            0 => {
                lx * ly * lz
                    / ((ly * lz).powi(2) + (xy * lz).powi(2) + (xy * yz - ly * xz).powi(2)).sqrt()
            }
            1 => ly * lz / (lz * lz + yz * yz).sqrt(),
            _ => lz,
        }
    }

    /// `b − a` with a multiple of the edge vectors taken off along each periodic axis, c
    /// first, then b, then a, as LAMMPS' `Domain::minimum_image`: `d −= round(d_k / l_k) e_k`
    /// (for an orthogonal box, `d − L round(d / L)` per axis). In a tilted cell that vector can
    /// be a little longer than the nearest image, so the images one edge away along the
    /// periodic axes (two when a tilt is past half its edge) are tried as well and the
    /// shortest is kept. With tilts within
    /// [`MAX_TILT`] of an edge this is the nearest image whenever that is nearer than the
    /// cell's narrowest periodic width (tested against enumeration), which covers every
    /// contact; farther pairs get a near image, not always the nearest.
    pub fn minimum_image(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        self.image(a, b).0
    }

    /// The nearest image's `b − a` ([`PeriodicCell::minimum_image`]) and the whole numbers of
    /// edges `n` taken off it: `d = (b − a) − Σ_k n_k e_k`.
    fn image(&self, a: [f64; 3], b: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let mut d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let mut shift = [0.0; 3];
        for k in (0..3).rev() {
            if self.periodic[k] {
                let n = (d[k] / self.len[k]).round();
                if n != 0.0 {
                    let e = self.edge(k);
                    for m in 0..3 {
                        d[m] -= n * e[m];
                    }
                    shift[k] = n;
                }
            }
        }
        if !self.triclinic() {
            return (d, shift);
        }
        let norm2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        // One edge either way suffices up to tilts of half an edge; past that (up to
        // MAX_TILT) the nearest image can be two edges away.
        let lean = [
            self.tilt[0] / self.len[0],
            self.tilt[1] / self.len[0],
            self.tilt[2] / self.len[1],
        ];
        let far = if lean.iter().any(|t| t.abs() > 0.5) {
            2
        } else {
            1
        };
        let steps = |k: usize| if self.periodic[k] { -far..=far } else { 0..=0 };
        let (mut best, mut best2, mut best_step) = (d, norm2(d), [0.0; 3]);
        for i in steps(0) {
            for j in steps(1) {
                for k in steps(2) {
                    if i == 0 && j == 0 && k == 0 {
                        continue;
                    }
                    let mut v = d;
                    for (n, e) in [(i, 0), (j, 1), (k, 2)] {
                        if n != 0 {
                            let e = self.edge(e);
                            for m in 0..3 {
                                v[m] -= n as f64 * e[m];
                            }
                        }
                    }
                    let v2 = norm2(v);
                    if v2 < best2 {
                        (best, best2, best_step) = (v, v2, [i, j, k].map(f64::from));
                    }
                }
            }
        }
        (best, [0, 1, 2].map(|k| shift[k] + best_step[k]))
    }

    /// Overlap `r_a + r_b − |d|` (m) of two spheres at their nearest image, within 1e-12 of
    /// the exact value (exact from the coordinates and the cell below [`crate::EXACT_BELOW`]
    /// of `r_a + r_b + |b − a|_∞`); negative when they do not touch.
    pub fn overlap(&self, a: [f64; 3], b: [f64; 3], ra: f64, rb: f64) -> f64 {
        let (d, shift) = self.image(a, b);
        let sum = ra + rb;
        let delta = sum - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        // Taking whole edges off `b − a` rounds at the size of `b − a`, not of `d`: the
        // plain result's error scales with the larger of the two.
        let raw = (0..3).map(|k| (b[k] - a[k]).abs()).fold(0.0, f64::max);
        if delta.abs() >= crate::EXACT_BELOW * (sum + raw) {
            return delta;
        }
        if shift == [0.0; 3] {
            return crate::exact_overlap(&a, &b, ra, rb);
        }
        use rca_model::compensated::{Dd, gap, two_diff, two_sum};
        // Each component `(b_m − a_m) − Σ_k n_k e_km` in double-double.
        let comp = [0, 1, 2].map(|m| {
            let (h, l) = two_diff(b[m], a[m]);
            let mut acc = Dd::default();
            acc.add(h);
            acc.add(l);
            for (k, &n) in shift.iter().enumerate() {
                if n != 0.0 {
                    acc.add_prod(-n, self.edge(k)[m]);
                }
            }
            (acc.hi(), acc.lo())
        });
        gap(two_sum(ra, rb), &comp)
    }

    /// [`PeriodicError::Tilt`] if a tilt is beyond [`MAX_TILT`] of its edge (the nearest
    /// image would not be found reliably).
    pub fn check_tilt(&self) -> Result<(), PeriodicError> {
        for (t, e, name) in [(0, 0, "xy"), (1, 0, "xz"), (2, 1, "yz")] {
            if self.tilt[t].abs() > MAX_TILT * self.len[e] {
                return Err(PeriodicError::Tilt {
                    name,
                    tilt: self.tilt[t],
                    edge: self.len[e],
                });
            }
        }
        Ok(())
    }

    /// `x` moved by whole edge vectors into the cell along the periodic axes (c, then b, then
    /// a), and its fractional coordinates there.
    fn wrap(&self, x: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let [xy, xz, yz] = self.tilt;
        let mut w = x;
        let mut frac = [0.0; 3];
        for k in (0..3).rev() {
            let rel = [w[0] - self.lo[0], w[1] - self.lo[1], w[2] - self.lo[2]];
            let lambda = match k {
                2 => rel[2] / self.len[2],
                1 => (rel[1] - yz * rel[2] / self.len[2]) / self.len[1],
                _ => {
                    let lc = rel[2] / self.len[2];
                    let lb = (rel[1] - yz * lc) / self.len[1];
                    (rel[0] - xy * lb - xz * lc) / self.len[0]
                }
            };
            let n = lambda.floor();
            if self.periodic[k] && n != 0.0 {
                let e = self.edge(k);
                for m in 0..3 {
                    w[m] -= n * e[m];
                }
                frac[k] = lambda - n;
            } else {
                frac[k] = lambda;
            }
        }
        (w, frac)
    }
}

/// A periodic cell the pair search cannot work in ([`PeriodicCell::check_tilt`],
/// [`find_pairs_periodic`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum PeriodicError {
    /// The cell is not wider than the largest particle diameter across a periodic axis: a
    /// particle would touch its own image.
    #[error(
        "{}, not more than the largest particle diameter ({diameter} m): a particle would touch its own image",
        if *triclinic {
            format!("the cell is {width} m wide across periodic edge {}", ["a", "b", "c"][*axis])
        } else {
            format!("the box is {width} m long along periodic axis {}", ["x", "y", "z"][*axis])
        }
    )]
    TooNarrow {
        /// The periodic axis (0, 1, 2: x, y, z, or edges a, b, c of a tilted cell).
        axis: usize,
        /// Whether the cell is tilted (the width is then across the edge, not along it).
        triclinic: bool,
        /// The cell's width there, m.
        width: f64,
        /// The largest diameter among the particles searched, m.
        diameter: f64,
    },
    /// A tilt beyond [`MAX_TILT`] of the edge it leans along.
    #[error(
        "the cell's tilt {name} = {tilt} m is {:.3} of its edge ({edge} m); tilts up to {MAX_TILT} of an edge are supported (LAMMPS keeps them within 0.5 unless `box tilt large`)",
        tilt.abs() / edge
    )]
    Tilt {
        /// `xy`, `xz` or `yz`.
        name: &'static str,
        /// The tilt, m.
        tilt: f64,
        /// The edge it leans along, m.
        edge: f64,
    },
}

/// The largest supported tilt, as a fraction of the edge it leans along (`|xy| / lx`,
/// `|xz| / lx`, `|yz| / ly`). LAMMPS keeps tilts within half an edge unless told `box tilt
/// large`, flipping the cell when a deformation takes them further, and a dump between two
/// flips can show a little more. Past half an edge [`PeriodicCell::minimum_image`] tries
/// images two edges away (one is not enough there); the limit keeps that search tested.
pub const MAX_TILT: f64 = 0.6;

/// `b − a`, reduced to the nearest image in `cell` ([`PeriodicCell::minimum_image`]).
pub fn minimum_image(a: [f64; 3], b: [f64; 3], cell: &PeriodicCell) -> [f64; 3] {
    cell.minimum_image(a, b)
}

/// All touching pairs among `subset`, as [`find_pairs`], with the distance of every pair that
/// of its nearest image in `cell`. Positions may lie outside the cell (LIGGGHTS remaps them
/// only when it rebuilds its neighbour lists). Each pair is one contact: in a cell narrower
/// than `2 (ri + rj)` two images of one partner could both touch, and only the nearest counts.
/// [`PeriodicError::TooNarrow`] if the cell is not wider than the largest diameter across a
/// periodic axis (a particle would touch its own image), [`PeriodicError::Tilt`] as
/// [`PeriodicCell::check_tilt`].
pub fn find_pairs_periodic(
    pos: &[[f64; 3]],
    radius: &[f64],
    subset: &[u32],
    cell: &PeriodicCell,
) -> Result<Vec<PairContact>, PeriodicError> {
    if !cell.any() {
        return Ok(find_pairs(pos, radius, subset));
    }
    let r_max = subset
        .iter()
        .map(|&k| radius[k as usize])
        .fold(0.0f64, f64::max);
    let reach = 2.0 * r_max;
    let width = [0, 1, 2].map(|k| cell.width(k));
    for k in 0..3 {
        if cell.periodic[k] && !(width[k] > reach && width[k].is_finite()) {
            return Err(PeriodicError::TooNarrow {
                axis: k,
                triclinic: cell.triclinic(),
                width: width[k],
                diameter: reach,
            });
        }
    }
    cell.check_tilt()?;
    let found = Images::new(pos, radius, subset, cell, &width, reach).pairs();
    // Overlaps from the nearest image of the positions as given, like the consistency check.
    Ok(found
        .into_iter()
        .filter_map(|(i, j)| {
            let (i_, j_) = (i as usize, j as usize);
            let delta = cell.overlap(pos[i_], pos[j_], radius[i_], radius[j_]);
            (delta > 0.0).then_some(PairContact { i, j, delta })
        })
        .collect())
}

/// The particles of a subset wrapped into a periodic cell, followed by their images near the
/// periodic faces: what the ordinary pair search runs over.
struct Images {
    /// Centres, the wrapped particles in subset order and then the images, m.
    pos: Vec<[f64; 3]>,
    /// Candidate radii, a little larger than the real ones, m.
    radius: Vec<f64>,
    /// Row of the particle each centre stands for.
    orig: Vec<u32>,
    /// Number of wrapped particles (the first centres).
    n_real: u32,
}

impl Images {
    /// The particles of `subset` wrapped into `cell`, and their images one edge away along
    /// each periodic edge whose face they are within `reach` of (m, the largest diameter;
    /// `width` is the cell's width across each edge, m).
    fn new(
        pos: &[[f64; 3]],
        radius: &[f64],
        subset: &[u32],
        cell: &PeriodicCell,
        width: &[f64; 3],
        reach: f64,
    ) -> Self {
        // Candidates with radii a little larger than the real ones, so that rounding in the
        // wrapped positions cannot lose a contact; the overlaps come from the positions as given.
        let grow = 1.0 + 1e-9;
        let mut apos = Vec::with_capacity(subset.len() * 2);
        let mut arad = Vec::with_capacity(subset.len() * 2);
        let mut orig: Vec<u32> = Vec::with_capacity(subset.len() * 2);
        let mut frac = Vec::with_capacity(subset.len());
        for &k in subset {
            let (w, f) = cell.wrap(pos[k as usize]);
            apos.push(w);
            frac.push(f);
            arad.push(radius[k as usize] * grow);
            orig.push(k);
        }
        let n_real = subset.len() as u32;
        let near = reach * grow;
        for q in 0..subset.len() {
            let (w, f) = (apos[q], frac[q]);
            let shifts = |k: usize| face_shifts(cell, k, f[k], width[k], near);
            let (sa, sb, sc) = (shifts(0), shifts(1), shifts(2));
            for &na in &sa {
                for &nb in &sb {
                    for &nc in &sc {
                        if na == 0.0 && nb == 0.0 && nc == 0.0 {
                            continue;
                        }
                        let mut g = w;
                        for (n, k) in [(na, 0), (nb, 1), (nc, 2)] {
                            if n != 0.0 {
                                let e = cell.edge(k);
                                for m in 0..3 {
                                    g[m] += n * e[m];
                                }
                            }
                        }
                        apos.push(g);
                        arad.push(arad[q]);
                        orig.push(subset[q]);
                    }
                }
            }
        }
        Images {
            pos: apos,
            radius: arad,
            orig,
            n_real,
        }
    }

    /// The pairs of rows `(i, j)`, `i < j`, sorted and each once, of which a particle and an
    /// image (or two particles) touch with the candidate radii.
    fn pairs(&self) -> Vec<(u32, u32)> {
        let n_real = self.n_real;
        let all: Vec<u32> = (0..self.pos.len() as u32).collect();
        let mut found: Vec<(u32, u32)> = find_pairs(&self.pos, &self.radius, &all)
            .into_iter()
            // A pair of two images is also found between a particle and an image.
            .filter(|c| c.i < n_real || c.j < n_real)
            .map(|c| {
                let (a, b) = (self.orig[c.i as usize], self.orig[c.j as usize]);
                (a.min(b), a.max(b))
            })
            .filter(|(a, b)| a != b)
            .collect();
        found.sort_unstable();
        found.dedup();
        found
    }
}

/// Shifts along edge `k` (whole edges) of the images of a particle at fractional coordinate
/// `f` along it, in a cell `width` (m) across it: 0, and ±1 where the particle is within
/// `near` (m) of a periodic face.
fn face_shifts(cell: &PeriodicCell, k: usize, f: f64, width: f64, near: f64) -> Vec<f64> {
    let mut s = vec![0.0];
    if cell.periodic[k] {
        if f * width < near {
            s.push(1.0);
        }
        if (1.0 - f) * width < near {
            s.push(-1.0);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over all pairs with the minimum image.
    fn brute(pos: &[[f64; 3]], r: &[f64], cell: &PeriodicCell) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let d = cell.minimum_image(pos[i], pos[j]);
                if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < r[i] + r[j] {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    /// The nearest image by enumeration of every image within `n` edges: `|d|`, m.
    fn nearest_by_enumeration(a: [f64; 3], b: [f64; 3], cell: &PeriodicCell, n: i32) -> f64 {
        let r = |k: usize| if cell.periodic[k] { -n..=n } else { 0..=0 };
        let mut best = f64::INFINITY;
        for i in r(0) {
            for j in r(1) {
                for k in r(2) {
                    let mut d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                    for (n, e) in [(i, 0), (j, 1), (k, 2)] {
                        let e = cell.edge(e);
                        for m in 0..3 {
                            d[m] += n as f64 * e[m];
                        }
                    }
                    best = best.min((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt());
                }
            }
        }
        best
    }

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    const MASKS: [[bool; 3]; 5] = [
        [true, false, false],
        [false, false, true],
        [true, true, false],
        [false, true, true],
        [true, true, true],
    ];

    #[test]
    fn equals_brute_force_minimum_image() {
        let mut s = 7u64;
        // Box lengths from a little above the largest diameter to several diameters, with
        // positions partly outside the box (not yet remapped).
        for (len, n) in [(0.0205, 6), (0.03, 20), (0.1, 400), (0.06, 200)] {
            for mask in MASKS {
                let cell = PeriodicCell::orthogonal([-0.01; 3], [len; 3], mask);
                let mut pos = Vec::new();
                let mut r = Vec::new();
                for _ in 0..n {
                    pos.push([0; 3].map(|_| -0.01 + (lcg(&mut s) * 1.1 - 0.05) * len));
                    r.push(0.006 + 0.004 * lcg(&mut s));
                }
                let subset: Vec<u32> = (0..n as u32).collect();
                let got: Vec<(u32, u32)> = find_pairs_periodic(&pos, &r, &subset, &cell)
                    .unwrap()
                    .iter()
                    .map(|c| (c.i, c.j))
                    .collect();
                assert_eq!(got, brute(&pos, &r, &cell), "len {len}, axes {mask:?}");
            }
        }
    }

    /// Random tilted cells (tilts up to the supported limit, either sign), positions inside and outside:
    /// the contact set equals the brute force, and each overlap is that of the nearest of all
    /// images within three edges.
    #[test]
    fn triclinic_cells_equal_enumeration_of_images() {
        let mut s = 11u64;
        let mut across = 0;
        for round in 0..60 {
            let len = [0; 3].map(|_| 0.04 + 0.05 * lcg(&mut s));
            let limit = if round % 2 == 0 { 0.5 } else { MAX_TILT };
            let tilt = [len[0], len[0], len[1]].map(|l| (2.0 * lcg(&mut s) - 1.0) * limit * l);
            let mask = MASKS[round % MASKS.len()];
            let cell = PeriodicCell {
                lo: [0.01, -0.02, 0.005],
                len,
                tilt,
                periodic: mask,
            };
            let (rmin, rmax) = (0.004, 0.0065);
            // Wider than a diameter across every periodic edge, as the search demands.
            if (0..3).any(|k| mask[k] && cell.width(k) <= 2.0 * rmax) {
                continue;
            }
            let n = 120;
            let mut pos = Vec::new();
            let mut r = Vec::new();
            for _ in 0..n {
                let f = [0; 3].map(|_| lcg(&mut s) * 1.3 - 0.15);
                let mut x = cell.lo;
                for k in 0..3 {
                    let e = cell.edge(k);
                    for m in 0..3 {
                        x[m] += f[k] * e[m];
                    }
                }
                pos.push(x);
                r.push(rmin + (rmax - rmin) * lcg(&mut s));
            }
            let subset: Vec<u32> = (0..n as u32).collect();
            let got = find_pairs_periodic(&pos, &r, &subset, &cell).unwrap();
            let mut want = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    let dist = nearest_by_enumeration(pos[i], pos[j], &cell, 3);
                    if dist < r[i] + r[j] {
                        want.push((i as u32, j as u32, r[i] + r[j] - dist));
                        let plain = (0..3).map(|m| (pos[j][m] - pos[i][m]).powi(2)).sum::<f64>();
                        if plain.sqrt() > r[i] + r[j] {
                            across += 1;
                        }
                    }
                }
            }
            assert_eq!(got.len(), want.len(), "round {round}: {cell:?}");
            for (c, w) in got.iter().zip(&want) {
                assert_eq!((c.i, c.j), (w.0, w.1), "round {round}");
                assert!(
                    (c.delta - w.2).abs() <= 1e-15,
                    "round {round}: {} vs {}",
                    c.delta,
                    w.2
                );
            }
            assert_eq!(
                got.iter().map(|c| (c.i, c.j)).collect::<Vec<_>>(),
                brute(&pos, &r, &cell),
                "round {round}"
            );
        }
        assert!(across > 200, "contacts across the periodic faces: {across}");
    }

    /// The reduced vector is the nearest image whenever that is nearer than the cell's
    /// narrowest periodic width (all a contact search needs), in cells tilted up to the
    /// supported 0.6 of an edge, for points up to four cells apart. (At 0.7 it is not.)
    #[test]
    fn minimum_image_is_the_nearest_of_all_images() {
        let mut s = 5u64;
        let (mut moved, mut near) = (0, 0);
        for round in 0..1000 {
            let len = [0; 3].map(|_| 0.05 + 0.1 * lcg(&mut s));
            let tilt = [len[0], len[0], len[1]].map(|l| (2.0 * lcg(&mut s) - 1.0) * MAX_TILT * l);
            let cell = PeriodicCell {
                lo: [0.0; 3],
                len,
                tilt,
                periodic: MASKS[round % MASKS.len()],
            };
            for _ in 0..50 {
                let a = [0; 3].map(|_| 0.2 * lcg(&mut s) - 0.05);
                let b = [0; 3].map(|_| 0.2 * lcg(&mut s) - 0.05);
                let d = cell.minimum_image(a, b);
                let got = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let want = nearest_by_enumeration(a, b, &cell, 9);
                let w_min = (0..3)
                    .filter(|&k| cell.periodic[k])
                    .map(|k| cell.width(k))
                    .fold(f64::INFINITY, f64::min);
                if want < w_min {
                    near += 1;
                    assert!((got - want).abs() <= 1e-15, "{cell:?}: {got} vs {want}");
                }
                let mut plain = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                for k in (0..3).rev() {
                    if cell.periodic[k] {
                        let n = (plain[k] / cell.len[k]).round();
                        let e = cell.edge(k);
                        for m in 0..3 {
                            plain[m] -= n * e[m];
                        }
                    }
                }
                if plain != d {
                    moved += 1;
                }
            }
        }
        // The search past the LAMMPS-style reduction matters in some of them.
        assert!(moved > 100, "{moved}");
        assert!(near > 20_000, "{near}");
    }

    #[test]
    fn tilts_past_half_an_edge_still_give_the_nearest_image() {
        // Found by review: tilts 0.595, 0.49 and 0.47 of their edges, the nearest image two
        // edges from the rounded one; overlap +4.4e-4 m, not −3.1e-4.
        let cell = PeriodicCell {
            lo: [0.0; 3],
            len: [0.0284, 0.1102, 0.0237],
            tilt: [0.0169, -0.014, 0.0518],
            periodic: [true; 3],
        };
        cell.check_tilt().unwrap();
        let (a, b) = ([0.0; 3], [-0.1926, -0.1791, 0.0830]);
        let want = nearest_by_enumeration(a, b, &cell, 12);
        let d = cell.minimum_image(a, b);
        let got = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        assert!((got - want).abs() <= 1e-15, "{got} vs {want}");
        assert!(cell.overlap(a, b, 0.0095, 0.0095) > 4e-4);
        // And at random, every tilt between 0.45 and 0.6 of its edge.
        let mut s = 17u64;
        for _ in 0..300 {
            let len = [0; 3].map(|_| 0.02 + 0.1 * lcg(&mut s));
            let sign = |s: &mut u64| if lcg(s) < 0.5 { -1.0 } else { 1.0 };
            let tilt =
                [len[0], len[0], len[1]].map(|l| sign(&mut s) * (0.45 + 0.15 * lcg(&mut s)) * l);
            let cell = PeriodicCell {
                lo: [0.0; 3],
                len,
                tilt,
                periodic: [true; 3],
            };
            let w_min = (0..3).map(|k| cell.width(k)).fold(f64::INFINITY, f64::min);
            for _ in 0..10 {
                let a = [0; 3].map(|_| 0.1 * lcg(&mut s) - 0.02);
                let b = [0; 3].map(|_| 0.1 * lcg(&mut s) - 0.02);
                let want = nearest_by_enumeration(a, b, &cell, 16);
                if want < w_min {
                    let d = cell.minimum_image(a, b);
                    let got = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    assert!((got - want).abs() <= 1e-15, "{cell:?}: {got} vs {want}");
                }
            }
        }
    }

    #[test]
    fn an_orthogonal_cell_reduces_as_before() {
        // `d − L round(d/L)` per periodic axis, bit for bit.
        let cell = PeriodicCell::orthogonal([0.0; 3], [0.3, 0.7, 1.1], [true, false, true]);
        let mut s = 3u64;
        for _ in 0..1000 {
            let a = [0; 3].map(|_| 4.0 * lcg(&mut s) - 2.0);
            let b = [0; 3].map(|_| 4.0 * lcg(&mut s) - 2.0);
            let got = cell.minimum_image(a, b);
            for k in 0..3 {
                let mut d = b[k] - a[k];
                if cell.periodic[k] {
                    d -= cell.len[k] * (d / cell.len[k]).round();
                }
                assert_eq!(got[k].to_bits(), d.to_bits());
            }
        }
    }

    #[test]
    fn a_box_no_longer_than_a_diameter_is_refused() {
        let cell = PeriodicCell::orthogonal([0.0; 3], [0.01, 1.0, 1.0], [true, false, false]);
        let e = find_pairs_periodic(&[[0.0; 3], [0.005, 0.0, 0.0]], &[0.005; 2], &[0, 1], &cell);
        assert!(e.unwrap_err().to_string().contains("own image"));
        // A tilted cell whose edges are long but whose width across them is not.
        let cell = PeriodicCell {
            lo: [0.0; 3],
            len: [0.1, 0.011, 0.1],
            tilt: [0.0, 0.0, 0.1],
            periodic: [false, true, false],
        };
        let e = find_pairs_periodic(&[[0.0; 3], [0.05, 0.0, 0.0]], &[0.005; 2], &[0, 1], &cell);
        let e = e.unwrap_err().to_string();
        assert!(e.contains("wide across periodic edge b"), "{e}");
        // A tilt past the supported fraction of its edge.
        let cell = PeriodicCell {
            lo: [0.0; 3],
            len: [0.1; 3],
            tilt: [0.07, 0.0, 0.0],
            periodic: [true; 3],
        };
        let e = find_pairs_periodic(&[[0.0; 3], [0.05, 0.0, 0.0]], &[0.005; 2], &[0, 1], &cell);
        let e = e.unwrap_err().to_string();
        assert!(e.contains("tilt xy = 0.07 m is 0.700 of its edge"), "{e}");
        assert_eq!(
            e,
            "the cell's tilt xy = 0.07 m is 0.700 of its edge (0.1 m); tilts up to 0.6 of an edge are supported (LAMMPS keeps them within 0.5 unless `box tilt large`)"
        );
        let narrow = |triclinic| PeriodicError::TooNarrow {
            axis: 1,
            triclinic,
            width: 0.011,
            diameter: 0.02,
        };
        assert_eq!(
            narrow(false).to_string(),
            "the box is 0.011 m long along periodic axis y, not more than the largest particle diameter (0.02 m): a particle would touch its own image"
        );
        assert_eq!(
            narrow(true).to_string(),
            "the cell is 0.011 m wide across periodic edge b, not more than the largest particle diameter (0.02 m): a particle would touch its own image"
        );
    }
}
