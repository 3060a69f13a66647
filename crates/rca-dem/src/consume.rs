//! Consumption around the electrode tip (docs/model.md §5) with the rate law of
//! `rca_model::consumption` — the same code the LIGGGHTS fix `consume/electrode` is tested
//! against. Every `every` steps each reductant or ore particle is removed with probability
//! `1 − exp(−p · every · dt)`, `p` from its distance to the nearest tip; the uniform number is
//! a hash of (seed, step, particle id), so the outcome does not depend on threads or on the
//! particle order.

use rayon::prelude::*;

use rca_model::consumption::{ConsumptionLaw, removal_probability};

use crate::engine::Particles;
use crate::rng::{Stream, uniform};
use crate::vec3::{V3, norm, sub};

/// The consumption fix.
#[derive(Clone, Debug)]
pub struct Consumer {
    /// The law.
    pub law: ConsumptionLaw,
    /// Tip sphere centres (m) and radii (m).
    pub tips: Vec<(V3, f64)>,
    /// Types consumed at the reductant rate.
    pub reductant: Vec<u32>,
    /// Types consumed at the ore rate.
    pub ore: Vec<u32>,
    /// Steps between passes.
    pub every: u64,
    /// Seed.
    pub seed: u64,
}

impl Consumer {
    /// Removal rate (1/s) of a particle of type `typ` at `x` (m); 0 for other types.
    pub fn rate(&self, typ: u32, x: V3) -> f64 {
        let delta = self
            .tips
            .iter()
            .map(|(c, r)| norm(sub(x, *c)) / r)
            .fold(f64::INFINITY, f64::min);
        let rates = self.law.rates(delta);
        if self.reductant.contains(&typ) {
            rates.reductant
        } else if self.ore.contains(&typ) {
            rates.ore
        } else {
            0.0
        }
    }

    /// The particles removed by the pass at `step` (dt in s).
    pub fn pass(&self, step: u64, p: &Particles, dt: f64) -> Vec<bool> {
        let h = self.every as f64 * dt;
        (0..p.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                let rate = self.rate(p.typ[i], p.x[i]);
                rate > 0.0
                    && uniform(self.seed, Stream::Consume, step, p.id[i] as u64)
                        < removal_probability(rate, h)
            })
            .collect()
    }
}
