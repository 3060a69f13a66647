//! The DEM core: particles, the Verlet neighbour list with per-contact tangential history,
//! walls with per-(particle, wall) history, gravity and the integrator.
//!
//! Determinism: every particle sums its pair forces in pair order — the pairs are sorted by
//! (i, j), so that is the order of the partner index — then its walls in wall order and
//! gravity last; each pair's force is computed once, from the lower index's side. Any way of
//! computing that keeps this order gives the same bits, and the step uses two:
//!
//! * the first block of the pair list (all of it on one thread) is swept serially and each
//!   force is added straight into both particles' sums: a particle's contributions arrive in
//!   pair order because the pairs are visited in order;
//! * the rest of the list is computed in parallel into per-pair slots, and each particle then
//!   adds the slots of its pairs past the first block, in pair order, to what the sweep gave.
//!
//! No atomics, no reduction whose order depends on scheduling: a step gives the same bits for
//! any number of threads, and the same as summing every pair from slots.

use rayon::prelude::*;

use crate::cells::{build_pairs, incidence};
use crate::contact::{ContactIn, ContactOut, ContactTable, PairConst, hertz, hertz_with};
use crate::integrate;
use crate::vec3::{V3, ZERO, add_assign, dot, scale, sub, sub_assign};
use crate::walls::{Wall, WallHit};

/// Particles per parallel task.
const MIN_LEN: usize = 256;
/// Pairs per parallel task.
const PAIR_CHUNK: usize = 1024;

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

/// The force of one touching pair, kept for the per-particle sums and the contact dump.
#[derive(Clone, Copy, Debug, Default)]
struct PairForce {
    /// On i, N (on j the opposite).
    force: V3,
    /// On i, N m (only for pairs summed from slots).
    torque_i: V3,
    /// On j, N m (only for pairs summed from slots).
    torque_j: V3,
}

/// A pair's history and constants.
#[derive(Clone, Copy, Debug, Default)]
struct PairState {
    /// Tangential history, m.
    shear: V3,
    /// `R*` (m), `m*` (kg), coefficient index.
    reff: f64,
    meff: f64,
    coef: u32,
}

/// A wall a particle may touch before the next neighbour build, with its contact history.
#[derive(Clone, Copy, Debug)]
struct WallSlot {
    /// Index into `Engine::walls`.
    wall: u32,
    /// Tangential history, m.
    shear: V3,
    /// Contact and force on the particle (N) of the last force computation.
    out: Option<(WallHit, V3)>,
}

/// Verlet lists: particle pairs (sorted by (i, j), i < j) and, per particle, the walls within
/// reach, both valid until some particle has moved half the skin from `x_build`; indices are
/// those of the current particle arrays (removals compact them, see [`Engine::remove`]).
#[derive(Clone, Debug, Default)]
struct Lists {
    pairs: Vec<(u32, u32)>,
    /// `Ri + Rj` per pair, m.
    radsum: Vec<f64>,
    state: Vec<PairState>,
    /// Whether the pair touched in the last force computation (if not, its history is 0).
    touch: Vec<bool>,
    out: Vec<PairForce>,
    /// CSR of the pairs of each particle, in pair order: `2 · pair + (particle is i)`.
    inc_start: Vec<u32>,
    inc: Vec<u32>,
    /// CSR of the wall slots of each particle, in wall order.
    wall_start: Vec<u32>,
    walls: Vec<WallSlot>,
    /// Positions at the build, m.
    x_build: Vec<V3>,
}

impl Lists {
    /// Particles the lists cover (those of the last build still present).
    fn len(&self) -> usize {
        self.x_build.len()
    }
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
    lists: Lists,
    /// Particles were added (or positions set from outside) since the last build.
    dirty: bool,
    /// Some particle moved more than half the skin since the last build (set by the drift).
    moved: bool,
}

/// What the pair forces read of the particles (so that the forces can be written meanwhile).
#[derive(Clone, Copy)]
struct View<'a> {
    x: &'a [V3],
    v: &'a [V3],
    omega: &'a [V3],
    radius: &'a [f64],
    mass: &'a [f64],
    typ: &'a [u32],
}

impl View<'_> {
    /// The contact of listed pair `(i, j)` if it touches (`radsum = Ri + Rj`, m).
    #[inline(always)]
    fn contact(&self, i: usize, j: usize, radsum: f64) -> Option<ContactIn> {
        let delta = sub(self.x[i], self.x[j]);
        let rsq = dot(delta, delta);
        if rsq < radsum * radsum {
            Some(ContactIn {
                delta,
                r: rsq.sqrt(),
                radi: self.radius[i],
                radj: self.radius[j],
                mi: self.mass[i],
                mj: self.mass[j],
                vrel: sub(self.v[i], self.v[j]),
                omega_i: self.omega[i],
                omega_j: self.omega[j],
                itype: self.typ[i],
                jtype: self.typ[j],
                is_wall: false,
            })
        } else {
            None
        }
    }
}

/// The force of pair `k` on its two particles, or `None` (history cleared) if it does not
/// touch.
#[inline(always)]
fn pair_force(
    view: &View,
    table: &ContactTable,
    (i, j): (u32, u32),
    radsum: f64,
    st: &mut PairState,
    touch: &mut bool,
    update: bool,
    dt: f64,
) -> Option<ContactOut> {
    match view.contact(i as usize, j as usize, radsum) {
        Some(c) => {
            let pc = PairConst {
                radsum,
                reff: st.reff,
                meff: st.meff,
                coef: st.coef,
            };
            *touch = true;
            Some(hertz_with::<false>(table, &c, &pc, &mut st.shear, update, dt))
        }
        None => {
            if *touch {
                st.shear = ZERO;
                *touch = false;
            }
            None
        }
    }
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
            lists: Lists::default(),
            dirty: true,
            moved: false,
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
        self.dirty = true;
    }

    /// Removes the particles with `kill[i]`, keeping the order of the rest (and their
    /// contact histories). The neighbour lists are compacted, not rebuilt: what remains is
    /// still a valid Verlet list, so the forces are those a rebuild would give.
    pub fn remove(&mut self, kill: &[bool]) {
        if !kill.iter().any(|&k| k) {
            return;
        }
        fn keep<T: Copy>(v: &mut Vec<T>, kill: &[bool]) {
            let mut w = 0;
            for i in 0..v.len() {
                if !kill[i] {
                    v[w] = v[i];
                    w += 1;
                }
            }
            v.truncate(w);
        }
        let p = &mut self.p;
        keep(&mut p.id, kill);
        keep(&mut p.typ, kill);
        keep(&mut p.x, kill);
        keep(&mut p.v, kill);
        keep(&mut p.omega, kill);
        keep(&mut p.f, kill);
        keep(&mut p.torque, kill);
        keep(&mut p.radius, kill);
        keep(&mut p.mass, kill);

        // New index of each listed particle (order kept, so pair order is kept).
        let l = &mut self.lists;
        let nl = l.len();
        let mut map = vec![u32::MAX; nl];
        let mut w = 0u32;
        for i in 0..nl {
            if !kill[i] {
                map[i] = w;
                w += 1;
            }
        }
        let mut k = 0;
        for q in 0..l.pairs.len() {
            let (i, j) = l.pairs[q];
            let (a, b) = (map[i as usize], map[j as usize]);
            if a != u32::MAX && b != u32::MAX {
                l.pairs[k] = (a, b);
                l.radsum[k] = l.radsum[q];
                l.state[k] = l.state[q];
                l.touch[k] = l.touch[q];
                l.out[k] = l.out[q];
                k += 1;
            }
        }
        l.pairs.truncate(k);
        l.radsum.truncate(k);
        l.state.truncate(k);
        l.touch.truncate(k);
        l.out.truncate(k);
        let mut start = Vec::with_capacity(w as usize + 1);
        start.push(0u32);
        let mut s = 0;
        for i in 0..nl {
            if !kill[i] {
                let (a, b) = (l.wall_start[i] as usize, l.wall_start[i + 1] as usize);
                l.walls.copy_within(a..b, s);
                s += b - a;
                start.push(s as u32);
            }
        }
        l.walls.truncate(s);
        l.wall_start = start;
        keep(&mut l.x_build, &kill[..nl]);
        let (s, e) = incidence(l.len(), &l.pairs);
        l.inc_start = s;
        l.inc = e;
    }

    fn rebuild(&mut self) {
        let p = &self.p;
        let old = std::mem::take(&mut self.lists);
        let pairs = build_pairs(&p.x, &p.radius, self.skin);
        let np = pairs.len();
        let mut radsum = vec![0.0; np];
        let mut state = vec![PairState::default(); np];
        let mut touch = vec![false; np];
        let table = &self.table;
        radsum
            .par_chunks_mut(PAIR_CHUNK)
            .zip(state.par_chunks_mut(PAIR_CHUNK))
            .zip(touch.par_chunks_mut(PAIR_CHUNK))
            .zip(pairs.par_chunks(PAIR_CHUNK))
            .for_each(|(((rs, st), tc), new)| {
                carry_over(&old, new, st, tc);
                for ((&(i, j), r), s) in new.iter().zip(rs).zip(st) {
                    let (i, j) = (i as usize, j as usize);
                    let c = ContactIn {
                        delta: ZERO,
                        r: 0.0,
                        radi: p.radius[i],
                        radj: p.radius[j],
                        mi: p.mass[i],
                        mj: p.mass[j],
                        vrel: ZERO,
                        omega_i: ZERO,
                        omega_j: ZERO,
                        itype: p.typ[i],
                        jtype: p.typ[j],
                        is_wall: false,
                    };
                    let pc = PairConst::new::<false>(table, &c);
                    *r = pc.radsum;
                    s.reff = pc.reff;
                    s.meff = pc.meff;
                    s.coef = pc.coef;
                }
            });
        let (inc_start, inc) = incidence(p.len(), &pairs);

        // Walls within reach: the distance to a wall changes by at most the displacement
        // (every shape's distance is 1-Lipschitz), and a particle moves at most half the skin
        // before the next build, so `d < r + skin` keeps every wall it can touch.
        let skin = self.skin;
        let walls = &self.walls;
        let per: Vec<(Vec<u32>, Vec<WallSlot>)> = (0..p.len())
            .into_par_iter()
            .with_min_len(MIN_LEN)
            .fold(
                || (Vec::new(), Vec::new()),
                |(mut counts, mut slots): (Vec<u32>, Vec<WallSlot>), i| {
                    let before = slots.len();
                    let prev: &[WallSlot] = if i < old.len() {
                        &old.walls[old.wall_start[i] as usize..old.wall_start[i + 1] as usize]
                    } else {
                        &[]
                    };
                    for (w, wall) in walls.iter().enumerate() {
                        if wall.signed_distance(p.x[i]) < p.radius[i] + skin {
                            let shear = prev
                                .iter()
                                .find(|s| s.wall == w as u32)
                                .map_or(ZERO, |s| s.shear);
                            slots.push(WallSlot {
                                wall: w as u32,
                                shear,
                                out: None,
                            });
                        }
                    }
                    counts.push((slots.len() - before) as u32);
                    (counts, slots)
                },
            )
            .collect();
        let mut wall_start = Vec::with_capacity(p.len() + 1);
        wall_start.push(0u32);
        let mut wslots = Vec::with_capacity(per.iter().map(|c| c.1.len()).sum());
        for (counts, slots) in per {
            for c in counts {
                let last = *wall_start.last().unwrap_or(&0);
                wall_start.push(last + c);
            }
            wslots.extend(slots);
        }
        let mut out = old.out;
        out.clear();
        out.resize(np, PairForce::default());
        self.lists = Lists {
            pairs,
            radsum,
            state,
            touch,
            out,
            inc_start,
            inc,
            wall_start,
            walls: wslots,
            x_build: p.x.clone(),
        };
        self.dirty = false;
        self.moved = false;
        self.n_builds += 1;
    }

    /// The force computation (`update` = advance the contact histories; LIGGGHTS' set-up
    /// computation at the start of a run does not).
    pub fn compute_forces(&mut self, update: bool) {
        self.forces(update, false);
    }

    /// Forces, and with `integrate` the final half-kick of each particle right after its
    /// force is summed (the same arithmetic as [`integrate::final_`], in one pass).
    fn forces(&mut self, update: bool, integrate: bool) {
        if self.dirty || self.moved || self.lists.len() != self.p.len() {
            self.rebuild();
        }
        let dt = self.dt;
        let table = &self.table;
        let l = &mut self.lists;
        let np = l.pairs.len();
        // The serial sweep's share: everything on one thread; on more, a little less than one
        // thread's part, since the slots of the rest are summed afterwards.
        let threads = rayon::current_num_threads();
        let first = if threads <= 1 {
            np
        } else {
            np * 9 / (10 * threads)
        };
        let p = &mut self.p;
        let view = View {
            x: &p.x,
            v: &p.v,
            omega: &p.omega,
            radius: &p.radius,
            mass: &p.mass,
            typ: &p.typ,
        };
        let (f, torque) = (&mut p.f, &mut p.torque);
        let (pairs0, pairs1) = l.pairs.split_at(first);
        let (rs0, rs1) = l.radsum.split_at(first);
        let (st0, st1) = l.state.split_at_mut(first);
        let (tc0, tc1) = l.touch.split_at_mut(first);
        let (out0, out1) = l.out.split_at_mut(first);
        rayon::join(
            || {
                f.iter_mut().for_each(|f| *f = ZERO);
                torque.iter_mut().for_each(|t| *t = ZERO);
                for ((((&pair, &radsum), st), tc), out) in
                    pairs0.iter().zip(rs0).zip(st0).zip(tc0).zip(out0)
                {
                    if let Some(o) = pair_force(&view, table, pair, radsum, st, tc, update, dt) {
                        let (i, j) = (pair.0 as usize, pair.1 as usize);
                        add_assign(&mut f[i], o.force);
                        add_assign(&mut torque[i], o.torque_i);
                        sub_assign(&mut f[j], o.force);
                        add_assign(&mut torque[j], o.torque_j);
                        out.force = o.force;
                    }
                }
            },
            || {
                pairs1
                    .par_iter()
                    .zip(rs1)
                    .zip(st1)
                    .zip(tc1)
                    .zip(out1)
                    .with_min_len(PAIR_CHUNK)
                    .for_each(|((((&pair, &radsum), st), tc), out)| {
                        if let Some(o) = pair_force(&view, table, pair, radsum, st, tc, update, dt)
                        {
                            *out = PairForce {
                                force: o.force,
                                torque_i: o.torque_i,
                                torque_j: o.torque_j,
                            };
                        }
                    });
            },
        );

        // Per particle: the slots of its pairs past the sweep, in pair order, then its walls
        // in wall order, gravity last.
        let walls = &self.walls;
        let wall_type = self.wall_type;
        let gravity = self.gravity;
        let (touch, out, inc_start, inc) = (&l.touch, &l.out, &l.inc_start, &l.inc);
        let wall_start = &l.wall_start;
        let n = self.p.len();
        let mut wall_chunks = Vec::with_capacity(n.div_ceil(MIN_LEN));
        let mut rest = l.walls.as_mut_slice();
        for a in (0..n).step_by(MIN_LEN) {
            let b = (a + MIN_LEN).min(n);
            let (head, tail) = rest.split_at_mut((wall_start[b] - wall_start[a]) as usize);
            wall_chunks.push(head);
            rest = tail;
        }
        let p = &mut self.p;
        let (x, radius, mass, typ) = (&p.x, &p.radius, &p.mass, &p.typ);
        let dtf = 0.5 * dt;
        let dtfrotate = dtf / integrate::INERTIA;
        let first = first as u32;
        p.f.par_chunks_mut(MIN_LEN)
            .zip(p.torque.par_chunks_mut(MIN_LEN))
            .zip(p.v.par_chunks_mut(MIN_LEN))
            .zip(p.omega.par_chunks_mut(MIN_LEN))
            .zip(wall_chunks.into_par_iter())
            .enumerate()
            .for_each(|(c, ((((f, t), v), omega), wslots))| {
                let a = c * MIN_LEN;
                let w0 = wall_start[a];
                for q in 0..f.len() {
                    let i = a + q;
                    let mut fi = f[q];
                    let mut ti = t[q];
                    let mine = &inc[inc_start[i] as usize..inc_start[i + 1] as usize];
                    let from = mine.partition_point(|&e| (e >> 1) < first);
                    for &e in &mine[from..] {
                        let k = (e >> 1) as usize;
                        if touch[k] {
                            let o = &out[k];
                            if e & 1 == 1 {
                                add_assign(&mut fi, o.force);
                                add_assign(&mut ti, o.torque_i);
                            } else {
                                sub_assign(&mut fi, o.force);
                                add_assign(&mut ti, o.torque_j);
                            }
                        }
                    }
                    let ws = &mut wslots
                        [(wall_start[i] - w0) as usize..(wall_start[i + 1] - w0) as usize];
                    for slot in ws {
                        match walls[slot.wall as usize].hit(x[i], radius[i]) {
                            Some(hit) => {
                                let c = ContactIn {
                                    delta: hit.delta,
                                    r: hit.r,
                                    radi: radius[i],
                                    radj: 0.0,
                                    mi: mass[i],
                                    mj: 0.0,
                                    vrel: v[q],
                                    omega_i: omega[q],
                                    omega_j: ZERO,
                                    itype: typ[i],
                                    jtype: wall_type,
                                    is_wall: true,
                                };
                                let o = hertz::<true>(table, &c, &mut slot.shear, update, dt);
                                add_assign(&mut fi, o.force);
                                add_assign(&mut ti, o.torque_i);
                                slot.out = Some((hit, o.force));
                            }
                            None => {
                                slot.shear = ZERO;
                                slot.out = None;
                            }
                        }
                    }
                    add_assign(&mut fi, scale(gravity, mass[i]));
                    f[q] = fi;
                    t[q] = ti;
                    if integrate {
                        let dtfm = dtf / mass[i];
                        for k in 0..3 {
                            v[q][k] += dtfm * fi[k];
                        }
                        let dtirotate = dtfrotate / (radius[i] * radius[i] * mass[i]);
                        for k in 0..3 {
                            omega[q][k] += dtirotate * ti[k];
                        }
                    }
                }
            });
    }

    /// Set-up force computation before the first step of a run (no history update). The
    /// neighbour lists are rebuilt, so positions set from outside since the last step count.
    pub fn setup(&mut self) {
        self.dirty = true;
        self.compute_forces(false);
    }

    /// First half of a step: integrate, advance the step counter. Particles may be added or
    /// removed between this and [`Engine::end_step`] (LIGGGHTS' `pre_exchange`).
    pub fn begin_step(&mut self) {
        let p = &mut self.p;
        let trigger = 0.25 * self.skin * self.skin;
        let moved = integrate::initial(
            self.dt,
            &mut p.x,
            &mut p.v,
            &mut p.omega,
            &p.f,
            &p.torque,
            &p.radius,
            &p.mass,
            (&self.lists.x_build, trigger),
        );
        self.moved |= moved;
        self.step += 1;
    }

    /// Second half: neighbour check, forces, final integration.
    pub fn end_step(&mut self) {
        self.forces(true, true);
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
        let l = &self.lists;
        (0..l.pairs.len())
            .filter(|&k| l.touch[k])
            .map(|k| PairRow {
                i: l.pairs[k].0 as usize,
                j: l.pairs[k].1 as usize,
                force: l.out[k].force,
            })
            .collect()
    }

    /// Wall contacts of the last force computation, by particle then wall.
    pub fn wall_rows(&self) -> Vec<WallRow> {
        let l = &self.lists;
        (0..l.len())
            .flat_map(|i| {
                l.walls[l.wall_start[i] as usize..l.wall_start[i + 1] as usize]
                    .iter()
                    .filter_map(move |s| {
                        s.out.map(|(hit, force)| WallRow {
                            i,
                            wall: s.wall as usize,
                            hit,
                            force,
                        })
                    })
            })
            .collect()
    }

    /// Tangential history of the wall contact of particle `i` with wall `w`, m (zero when the
    /// wall is out of reach).
    pub fn wall_shear(&self, i: usize, w: usize) -> V3 {
        let l = &self.lists;
        if i >= l.len() {
            return ZERO;
        }
        l.walls[l.wall_start[i] as usize..l.wall_start[i + 1] as usize]
            .iter()
            .find(|s| s.wall as usize == w)
            .map_or(ZERO, |s| s.shear)
    }
}

/// The histories (and touch flags) of `new` pairs, a sorted run of the new sorted list, taken
/// over from the `old` lists; pairs not in them start from zero.
fn carry_over(old: &Lists, new: &[(u32, u32)], st: &mut [PairState], touch: &mut [bool]) {
    let Some(first) = new.first() else {
        return;
    };
    let op = &old.pairs;
    let mut k = op.partition_point(|q| q < first);
    for ((s, t), q) in st.iter_mut().zip(touch).zip(new) {
        while k < op.len() && op[k] < *q {
            k += 1;
        }
        if k < op.len() && op[k] == *q {
            s.shear = old.state[k].shear;
            *t = old.touch[k];
        }
    }
}
