//! The DEM core: particles, the Verlet neighbour list with per-contact tangential history,
//! walls with per-(particle, wall) history, gravity and the integrator.
//!
//! Determinism: pair forces are computed once per pair into a per-pair slot (in parallel,
//! each slot written by one task), then every particle sums its pairs in pair order, its walls
//! in wall order and gravity last; no atomics or thread-dependent reductions. So a step gives
//! the same bits for any number of threads.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::cells::{build_pairs, incidence};
use crate::contact::{ContactIn, ContactOut, ContactTable, hertz_history};
use crate::integrate;
use crate::vec3::{V3, ZERO, add_assign, dot, scale, sub, sub_assign};
use crate::walls::{Wall, WallHit};

const MIN_LEN: usize = 256;

/// Particle arrays (structure of arrays), in ascending id order.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Atom ids (unique, never reused).
    pub id: Vec<u32>,
    /// Atom types (1-based, as in LIGGGHTS).
    pub typ: Vec<u32>,
    /// Positions, m.
    pub x: Vec<V3>,
    /// Velocities, m/s.
    pub v: Vec<V3>,
    /// Angular velocities, rad/s.
    pub omega: Vec<V3>,
    /// Forces, N.
    pub f: Vec<V3>,
    /// Torques, N m.
    pub torque: Vec<V3>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Masses, kg.
    pub mass: Vec<f64>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// No particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
}

/// A touching pair for the contact dump.
#[derive(Clone, Copy, Debug)]
pub struct PairRow {
    /// Index of the first particle.
    pub i: usize,
    /// Index of the second.
    pub j: usize,
    /// Force on i from j, N.
    pub force: V3,
}

/// A touching particle–wall contact for the wall dump.
#[derive(Clone, Copy, Debug)]
pub struct WallRow {
    /// Particle index.
    pub i: usize,
    /// Wall index.
    pub wall: usize,
    /// Contact geometry.
    pub hit: WallHit,
    /// Force on the particle, N.
    pub force: V3,
}

/// The DEM state.
pub struct Engine {
    /// Particles.
    pub p: Particles,
    /// Contact coefficients.
    pub table: ContactTable,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Atom type of the walls (for the coefficient lookup).
    pub wall_type: u32,
    /// Gravitational acceleration, m/s².
    pub gravity: V3,
    /// Time step, s.
    pub dt: f64,
    /// Neighbour skin, m.
    pub skin: f64,
    /// Steps done.
    pub step: u64,
    /// Neighbour list builds done.
    pub n_builds: u64,
    pairs: Vec<(u32, u32)>,
    pair_ids: Vec<(u32, u32)>,
    shear: Vec<V3>,
    pair_out: Vec<Option<ContactOut>>,
    inc_start: Vec<usize>,
    inc: Vec<(u32, bool)>,
    x_build: Vec<V3>,
    wall_shear: Vec<V3>,
    wall_out: Vec<Option<(WallHit, V3)>>,
    dirty: bool,
}

impl Engine {
    /// An empty system.
    pub fn new(
        table: ContactTable,
        walls: Vec<Wall>,
        wall_type: u32,
        gravity: V3,
        dt: f64,
        skin: f64,
    ) -> Self {
        Engine {
            p: Particles::default(),
            table,
            walls,
            wall_type,
            gravity,
            dt,
            skin,
            step: 0,
            n_builds: 0,
            pairs: Vec::new(),
            pair_ids: Vec::new(),
            shear: Vec::new(),
            pair_out: Vec::new(),
            inc_start: vec![0],
            inc: Vec::new(),
            x_build: Vec::new(),
            wall_shear: Vec::new(),
            wall_out: Vec::new(),
            dirty: true,
        }
    }

    /// Adds a particle (id larger than every existing id; forces zero until the next force
    /// computation). Lengths m, velocities m/s, mass kg.
    pub fn add(&mut self, id: u32, typ: u32, x: V3, v: V3, radius: f64, mass: f64) {
        debug_assert!(self.p.id.last().is_none_or(|&l| l < id));
        let p = &mut self.p;
        p.id.push(id);
        p.typ.push(typ);
        p.x.push(x);
        p.v.push(v);
        p.omega.push(ZERO);
        p.f.push(ZERO);
        p.torque.push(ZERO);
        p.radius.push(radius);
        p.mass.push(mass);
        let nw = self.nw();
        self.wall_shear.extend(std::iter::repeat_n(ZERO, nw));
        self.wall_out.extend(std::iter::repeat_n(None, nw));
        self.dirty = true;
    }

    /// Removes the particles with `kill[i]`, keeping the order of the rest (and their
    /// contact histories).
    pub fn remove(&mut self, kill: &[bool]) {
        if !kill.iter().any(|&k| k) {
            return;
        }
        let nw = self.nw();
        fn keep<T: Copy>(v: &mut Vec<T>, kill: &[bool], stride: usize) {
            let mut w = 0;
            for i in 0..kill.len() {
                if !kill[i] {
                    for s in 0..stride {
                        v[w * stride + s] = v[i * stride + s];
                    }
                    w += 1;
                }
            }
            v.truncate(w * stride);
        }
        let p = &mut self.p;
        keep(&mut p.id, kill, 1);
        keep(&mut p.typ, kill, 1);
        keep(&mut p.x, kill, 1);
        keep(&mut p.v, kill, 1);
        keep(&mut p.omega, kill, 1);
        keep(&mut p.f, kill, 1);
        keep(&mut p.torque, kill, 1);
        keep(&mut p.radius, kill, 1);
        keep(&mut p.mass, kill, 1);
        keep(&mut self.wall_shear, kill, nw);
        keep(&mut self.wall_out, kill, nw);
        self.dirty = true;
    }

    /// Wall slots per particle (at least one, so the per-particle chunks exist).
    fn nw(&self) -> usize {
        self.walls.len().max(1)
    }

    fn rebuild(&mut self) {
        let old: HashMap<(u32, u32), V3> = self
            .pair_ids
            .iter()
            .zip(&self.shear)
            .filter(|(_, s)| **s != ZERO)
            .map(|(k, s)| (*k, *s))
            .collect();
        self.pairs = build_pairs(&self.p.x, &self.p.radius, self.skin);
        let id = &self.p.id;
        self.pair_ids = self
            .pairs
            .iter()
            .map(|&(i, j)| (id[i as usize], id[j as usize]))
            .collect();
        self.shear = self
            .pair_ids
            .iter()
            .map(|k| old.get(k).copied().unwrap_or(ZERO))
            .collect();
        self.pair_out = vec![None; self.pairs.len()];
        let (s, e) = incidence(self.p.len(), &self.pairs);
        self.inc_start = s;
        self.inc = e;
        self.x_build = self.p.x.clone();
        self.dirty = false;
        self.n_builds += 1;
    }

    fn needs_rebuild(&self) -> bool {
        if self.dirty {
            return true;
        }
        let trigger = 0.25 * self.skin * self.skin;
        self.p
            .x
            .par_iter()
            .zip(self.x_build.par_iter())
            .with_min_len(MIN_LEN)
            .any(|(a, b)| {
                let d = sub(*a, *b);
                dot(d, d) > trigger
            })
    }

    /// The force computation (`update` = advance the contact histories; LIGGGHTS' set-up
    /// computation at the start of a run does not).
    pub fn compute_forces(&mut self, update: bool) {
        if self.needs_rebuild() {
            self.rebuild();
        }
        let dt = self.dt;
        let table = &self.table;
        let p = &self.p;
        self.pairs
            .par_iter()
            .zip(self.shear.par_iter_mut())
            .zip(self.pair_out.par_iter_mut())
            .with_min_len(MIN_LEN)
            .for_each(|((&(i, j), s), out)| {
                let (i, j) = (i as usize, j as usize);
                let delta = sub(p.x[i], p.x[j]);
                let rsq = dot(delta, delta);
                let radsum = p.radius[i] + p.radius[j];
                if rsq < radsum * radsum {
                    let c = ContactIn {
                        delta,
                        r: rsq.sqrt(),
                        radi: p.radius[i],
                        radj: p.radius[j],
                        mi: p.mass[i],
                        mj: p.mass[j],
                        vrel: sub(p.v[i], p.v[j]),
                        omega_i: p.omega[i],
                        omega_j: p.omega[j],
                        itype: p.typ[i],
                        jtype: p.typ[j],
                        is_wall: false,
                    };
                    *out = Some(hertz_history(table, &c, s, update, dt));
                } else {
                    *s = ZERO;
                    *out = None;
                }
            });
        let nw = self.walls.len().max(1);
        let walls = &self.walls;
        let wall_type = self.wall_type;
        let gravity = self.gravity;
        let pair_out = &self.pair_out;
        let inc_start = &self.inc_start;
        let inc = &self.inc;
        let p = &mut self.p;
        let (x, v, omega, radius, mass, typ) = (&p.x, &p.v, &p.omega, &p.radius, &p.mass, &p.typ);
        p.f.par_iter_mut()
            .zip(p.torque.par_iter_mut())
            .zip(self.wall_shear.par_chunks_mut(nw))
            .zip(self.wall_out.par_chunks_mut(nw))
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(i, (((f, t), wsh), wout))| {
                let mut fi = ZERO;
                let mut ti = ZERO;
                for &(k, first) in &inc[inc_start[i]..inc_start[i + 1]] {
                    if let Some(o) = &pair_out[k as usize] {
                        if first {
                            add_assign(&mut fi, o.force);
                            add_assign(&mut ti, o.torque_i);
                        } else {
                            sub_assign(&mut fi, o.force);
                            add_assign(&mut ti, o.torque_j);
                        }
                    }
                }
                for (w, wall) in walls.iter().enumerate() {
                    match wall.hit(x[i], radius[i]) {
                        Some(hit) => {
                            let c = ContactIn {
                                delta: hit.delta,
                                r: hit.r,
                                radi: radius[i],
                                radj: 0.0,
                                mi: mass[i],
                                mj: 0.0,
                                vrel: v[i],
                                omega_i: omega[i],
                                omega_j: ZERO,
                                itype: typ[i],
                                jtype: wall_type,
                                is_wall: true,
                            };
                            let o = hertz_history(table, &c, &mut wsh[w], update, dt);
                            add_assign(&mut fi, o.force);
                            add_assign(&mut ti, o.torque_i);
                            wout[w] = Some((hit, o.force));
                        }
                        None => {
                            wsh[w] = ZERO;
                            wout[w] = None;
                        }
                    }
                }
                add_assign(&mut fi, scale(gravity, mass[i]));
                *f = fi;
                *t = ti;
            });
    }

    /// Set-up force computation before the first step of a run (no history update).
    pub fn setup(&mut self) {
        self.compute_forces(false);
    }

    /// First half of a step: integrate, advance the step counter. Particles may be added or
    /// removed between this and [`Engine::end_step`] (LIGGGHTS' `pre_exchange`).
    pub fn begin_step(&mut self) {
        let p = &mut self.p;
        integrate::initial(
            self.dt,
            &mut p.x,
            &mut p.v,
            &mut p.omega,
            &p.f,
            &p.torque,
            &p.radius,
            &p.mass,
        );
        self.step += 1;
    }

    /// Second half: neighbour check, forces, final integration.
    pub fn end_step(&mut self) {
        self.compute_forces(true);
        let p = &mut self.p;
        integrate::final_(
            self.dt,
            &mut p.v,
            &mut p.omega,
            &p.f,
            &p.torque,
            &p.radius,
            &p.mass,
        );
    }

    /// One full step.
    pub fn step(&mut self) {
        self.begin_step();
        self.end_step();
    }

    /// Translational kinetic energy `Σ ½ m v²`, J (LIGGGHTS thermo `ke` with `norm no`).
    pub fn kinetic_energy(&self) -> f64 {
        self.p
            .v
            .iter()
            .zip(&self.p.mass)
            .fold(0.0, |acc, (v, m)| acc + 0.5 * m * dot(*v, *v))
    }

    /// Rotational kinetic energy `Σ ½ (0.4 m r²) ω²`, J.
    pub fn rotational_energy(&self) -> f64 {
        (0..self.p.len()).fold(0.0, |acc, i| {
            acc + 0.5
                * 0.4
                * self.p.mass[i]
                * self.p.radius[i].powi(2)
                * dot(self.p.omega[i], self.p.omega[i])
        })
    }

    /// Touching pairs of the last force computation, in pair order.
    pub fn pair_rows(&self) -> Vec<PairRow> {
        self.pairs
            .iter()
            .zip(&self.pair_out)
            .filter_map(|(&(i, j), o)| {
                o.map(|o| PairRow {
                    i: i as usize,
                    j: j as usize,
                    force: o.force,
                })
            })
            .collect()
    }

    /// Wall contacts of the last force computation, by particle then wall.
    pub fn wall_rows(&self) -> Vec<WallRow> {
        let nw = self.walls.len().max(1);
        self.wall_out
            .iter()
            .enumerate()
            .filter_map(|(k, o)| {
                o.map(|(hit, force)| WallRow {
                    i: k / nw,
                    wall: k % nw,
                    hit,
                    force,
                })
            })
            .collect()
    }

    /// Tangential history of the wall contact of particle `i` with wall `w`, m.
    pub fn wall_shear(&self, i: usize, w: usize) -> V3 {
        self.wall_shear[i * self.walls.len().max(1) + w]
    }
}
