//! Insertion: LIGGGHTS `fix insert/pack` (choke feeding through the feed ports: top a region
//! up to a volume fraction) and `fix insert/rate/region` (the prefill), both with
//! `overlapcheck yes all_in yes`. The number to insert follows `fix_insert_pack.cpp`
//! (`calc_ninsert_this`): `n = ⌊(φ V_region − V_occupied)/⟨V⟩ + U⌋`, `V_occupied` the volume of
//! the particles wholly inside the region, `⟨V⟩` the number-weighted mean template volume;
//! positions are drawn uniformly in the region (shrunk by the radius) and tried at most
//! `n · MAX_ATTEMPT` times in total (`x_v_omega`). Templates are drawn by number probability.
//! Lengths m, volumes m³.

use std::f64::consts::PI;

use crate::engine::Engine;
use crate::rng::Seq;
use crate::setup::Template;
use crate::vec3::{V3, dot, sub};

/// Insertion attempts per particle (LIGGGHTS' `maxattempt` default).
pub const MAX_ATTEMPT: usize = 50;

/// An insertion region.
#[derive(Clone, Debug)]
pub enum Region {
    /// A vertical cylinder (a feed port).
    Cylinder {
        /// Axis `[x, y]`, m.
        axis: [f64; 2],
        /// Radius, m.
        radius: f64,
        /// Bottom, m.
        zlo: f64,
        /// Top, m.
        zhi: f64,
    },
    /// The deck's `pfslab`: the sector between heights, inside the vessel with clearance,
    /// on the burden side of both symmetry planes, outside the electrode with clearance.
    Sector {
        /// Vessel radius minus clearance, m.
        rv: f64,
        /// Clearance from the 0° plane, m.
        y_min: f64,
        /// Unit normal of the 60° plane (burden side positive).
        n60: [f64; 2],
        /// Electrode axis `[x, y]`, m.
        el_axis: [f64; 2],
        /// Tip sphere centre height, m.
        el_cz: f64,
        /// Electrode radius plus clearance, m.
        el_r: f64,
        /// Bottom and top, m.
        z: [f64; 2],
        /// Bounding box `[lo, hi]`, m.
        bbox: [V3; 2],
    },
}

impl Region {
    /// Whether a sphere of radius `r` at `x` lies wholly inside (`all_in yes`).
    pub fn contains_sphere(&self, x: V3, r: f64) -> bool {
        match self {
            Region::Cylinder {
                axis,
                radius,
                zlo,
                zhi,
            } => {
                (x[0] - axis[0]).hypot(x[1] - axis[1]) <= radius - r
                    && x[2] >= zlo + r
                    && x[2] <= zhi - r
            }
            Region::Sector {
                rv,
                y_min,
                n60,
                el_axis,
                el_cz,
                el_r,
                z,
                ..
            } => {
                let rho = x[0].hypot(x[1]);
                let (dx, dy) = (x[0] - el_axis[0], x[1] - el_axis[1]);
                let erho = dx.hypot(dy);
                let el_d = if x[2] >= *el_cz {
                    erho - el_r
                } else {
                    erho.hypot(x[2] - el_cz) - el_r
                };
                rho <= rv - r
                    && x[2] >= z[0] + r
                    && x[2] <= z[1] - r
                    && x[1] >= y_min + r
                    && n60[0] * x[0] + n60[1] * x[1] >= r
                    && el_d >= r
            }
        }
    }

    fn bbox(&self) -> [V3; 2] {
        match self {
            Region::Cylinder {
                axis,
                radius,
                zlo,
                zhi,
            } => [
                [axis[0] - radius, axis[1] - radius, *zlo],
                [axis[0] + radius, axis[1] + radius, *zhi],
            ],
            Region::Sector { bbox, .. } => *bbox,
        }
    }

    /// Region volume, m³ (the cylinder exactly; the sector by a fixed-seed Monte Carlo
    /// estimate, used only for information).
    pub fn volume(&self) -> f64 {
        match self {
            Region::Cylinder {
                radius, zlo, zhi, ..
            } => PI * radius * radius * (zhi - zlo),
            Region::Sector { .. } => {
                let [lo, hi] = self.bbox();
                let mut rng = Seq::new(0, crate::rng::Stream::Prefill, u64::MAX);
                let n = 20_000;
                let inside = (0..n)
                    .filter(|_| {
                        let p = [0, 1, 2].map(|k| lo[k] + (hi[k] - lo[k]) * rng.next_f64());
                        self.contains_sphere(p, 0.0)
                    })
                    .count();
                (0..3).map(|k| hi[k] - lo[k]).product::<f64>() * inside as f64 / n as f64
            }
        }
    }

    fn random_point(&self, r: f64, rng: &mut Seq) -> Option<V3> {
        let [lo, hi] = self.bbox();
        for _ in 0..10_000 {
            let p = [0, 1, 2].map(|k| lo[k] + (hi[k] - lo[k]) * rng.next_f64());
            if self.contains_sphere(p, r) {
                return Some(p);
            }
        }
        None
    }
}

/// Picks a template index by number probability.
pub fn pick(templates: &[Template], u: f64) -> usize {
    let mut acc = 0.0;
    for (k, t) in templates.iter().enumerate() {
        acc += t.number_prob;
        if u < acc {
            return k;
        }
    }
    templates.len() - 1
}

/// Number-weighted mean template volume, m³.
pub fn volume_expect(templates: &[Template]) -> f64 {
    templates
        .iter()
        .map(|t| t.number_prob * 4.0 / 3.0 * PI * t.radius.powi(3))
        .sum()
}

/// Inserts up to `n` particles (templates drawn from `rng`) at random non-overlapping
/// positions in `region`, velocity `vel` (m/s), ids from `*next_id`. Returns the template
/// indices inserted, in insertion order.
pub fn insert(
    engine: &mut Engine,
    region: &Region,
    n: usize,
    templates: &[Template],
    vel: V3,
    next_id: &mut u32,
    rng: &mut Seq,
) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let chosen: Vec<usize> = (0..n).map(|_| pick(templates, rng.next_f64())).collect();
    let rmax_t = templates.iter().map(|t| t.radius).fold(0.0, f64::max);
    let [lo, hi] = region.bbox();
    // Existing particles that could overlap an inserted one.
    let mut near: Vec<(V3, f64)> = (0..engine.p.len())
        .filter(|&i| {
            let (x, r) = (engine.p.x[i], engine.p.radius[i] + rmax_t);
            (0..3).all(|k| x[k] >= lo[k] - r && x[k] <= hi[k] + r)
        })
        .map(|i| (engine.p.x[i], engine.p.radius[i]))
        .collect();
    let maxtry = n * MAX_ATTEMPT;
    let mut ntry = 0;
    let mut done = Vec::new();
    let mut k = 0;
    while ntry < maxtry && k < n {
        let t = &templates[chosen[k]];
        let mut placed = false;
        while !placed && ntry < maxtry {
            ntry += 1;
            let Some(pos) = region.random_point(t.radius, rng) else {
                break;
            };
            let free = near.iter().all(|(x, r)| {
                let d = sub(pos, *x);
                let s = r + t.radius;
                dot(d, d) >= s * s
            });
            if free {
                engine.add(*next_id, t.typ, pos, vel, t.radius, t.mass);
                *next_id += 1;
                near.push((pos, t.radius));
                done.push(chosen[k]);
                placed = true;
            }
        }
        k += 1;
    }
    done
}

/// How many particles `insert/pack` adds to bring `region` to solid fraction `phi`.
pub fn pack_count(
    engine: &Engine,
    region: &Region,
    phi: f64,
    templates: &[Template],
    u: f64,
) -> usize {
    // LIGGGHTS' insert/pack counts every particle whose centre is in the region (measured:
    // docs/cross_check.md), not only those wholly inside it.
    let occupied: f64 = (0..engine.p.len())
        .filter(|&i| region.contains_sphere(engine.p.x[i], 0.0))
        .map(|i| 4.0 / 3.0 * PI * engine.p.radius[i].powi(3))
        .sum();
    let n = ((phi * region.volume() - occupied) / volume_expect(templates) + u).floor();
    if n > 0.0 { n as usize } else { 0 }
}
