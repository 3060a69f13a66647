//! The DEM core: particles, the Verlet neighbour list with per-contact tangential history,
//! walls with per-(particle, wall) history, gravity and the integrator.
//!
//! Memory order: at every neighbour build the particles are re-sorted into cell order (the
//! particles' longest extent slowest, see `cells`), so that neighbours in space are
//! neighbours in memory; ids stay with their particles, and everything written out is in id
//! order.
//!
//! Determinism: every particle sums its pair forces in pair order — the pairs are sorted by
//! (i, j), so that is the order of the partner's index — then its walls in wall order and
//! gravity last; a pair's force is always computed from its i's side (the other side's is
//! bit for bit its negation). The particles are split into one block (a contiguous range,
//! a slab across the bed's longest extent) per thread; a block sweeps, in pair order, first
//! the pairs that reach it from earlier blocks (adding only to its own particle), then its
//! own rows (adding to both particles when both are its own). A pair across two blocks is so
//! computed twice, from the same inputs (the history of the receiving side is a copy taken
//! before the sweep), and the order per particle is the pair order whatever the blocks: the
//! same bits for any number of threads, with no atomics and no reduction whose order depends
//! on scheduling.

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cells::cell_order;
use crate::contact::{ContactIn, ContactOut, ContactTable, PairConst, hertz, hertz_with};
use crate::integrate;
use crate::vec3::{V3, ZERO, add_assign, dot, scale, sub, sub_assign};
use crate::walls::{Wall, WallHit};

mod state;
pub(crate) use state::EngineState;

/// Particles per parallel task.
const MIN_LEN: usize = 256;
/// Pairs per parallel task.
const PAIR_CHUNK: usize = 1024;

/// The steps a fast particle's reach is made for, and its largest reach in skins
/// ([`Engine::reach`]).
pub(crate) const REACH_STEPS: f64 = 150.0;
const REACH_CAP: f64 = 2.0;

/// Particle arrays (structure of arrays), in the engine's memory order (cell order at the
/// last neighbour build, particles added since then at the end); [`Engine::by_id`] gives the
/// id order.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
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

    /// Reorders every array: the k-th particle becomes the `order[k]`-th of before.
    fn permute(&mut self, order: &[u32]) {
        fn by<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32]) {
            *v = order
                .par_iter()
                .with_min_len(4 * MIN_LEN)
                .map(|&k| v[k as usize])
                .collect();
        }
        by(&mut self.id, order);
        by(&mut self.typ, order);
        by(&mut self.x, order);
        by(&mut self.v, order);
        by(&mut self.omega, order);
        by(&mut self.f, order);
        by(&mut self.torque, order);
        by(&mut self.radius, order);
        by(&mut self.mass, order);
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
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct WallSlot {
    /// Index into `Engine::walls`.
    wall: u32,
    /// Tangential history, m.
    shear: V3,
    /// Contact and force on the particle (N) of the last force computation.
    out: Option<(WallHit, V3)>,
}

/// A pair that reaches a block from an earlier one, with a copy of its state.
#[derive(Clone, Copy, Debug)]
struct Cross {
    pair: (u32, u32),
    radsum: f64,
    state: PairState,
}

/// Verlet lists: particle pairs (sorted by (i, j), i < j) and, per particle, the walls within
/// reach, both valid until some particle has moved farther than its reach from `x_build`;
/// indices are those of the current particle arrays (removals compact them, see
/// [`Engine::remove`]).
#[derive(Clone, Debug, Default)]
struct Lists {
    pairs: Vec<(u32, u32)>,
    /// `Ri + Rj` per pair, m.
    radsum: Vec<f64>,
    state: Vec<PairState>,
    /// Whether the pair touched in the last force computation (if not, its history is 0).
    touch: Vec<bool>,
    /// Force on i of the last force computation (touching pairs), N.
    force: Vec<V3>,
    /// CSR of the pair rows: the pairs `(i, ·)` are `row_start[i]..row_start[i + 1]`.
    row_start: Vec<u32>,
    /// CSR of the wall slots of each particle, in wall order.
    wall_start: Vec<u32>,
    walls: Vec<WallSlot>,
    /// Positions at the build, m.
    x_build: Vec<V3>,
    /// How far each particle may move from `x_build` before the lists are rebuilt, m (see
    /// [`Engine::reach`]).
    reach: Vec<f64>,
    /// Particle ranges of the thread blocks (`blocks[b]..blocks[b + 1]`).
    blocks: Vec<usize>,
    /// Per block, the pairs from earlier blocks into it, in pair order.
    cross: Vec<Vec<u32>>,
    /// Per block, the estimated work at the split and the seconds its tasks took since.
    block_work: Vec<u64>,
    block_time: Vec<f64>,
    /// Scratch for the velocities, spins and positions after the kicks.
    v_next: Vec<V3>,
    omega_next: Vec<V3>,
    x_next: Vec<V3>,
}

impl Lists {
    /// Particles the lists cover (those of the last build still present).
    fn len(&self) -> usize {
        self.x_build.len()
    }

    /// Row starts from the sorted pair list.
    fn index_rows(&mut self) {
        let pairs = &self.pairs;
        self.row_start = (0..self.len() + 1)
            .into_par_iter()
            .with_min_len(4 * MIN_LEN)
            .map(|i| pairs.partition_point(|p| (p.0 as usize) < i) as u32)
            .collect();
    }

    /// Blocks of about equal work, one per thread, and the pairs across them. The work of a
    /// row is estimated from its pairs, how many of them touched at the last force
    /// computation (a touching pair costs about ten times a separated one) and its walls: a
    /// pouring bed is dense below and sparse above, so equal pair counts would not balance.
    fn split(&mut self, threads: usize) {
        let n = self.len();
        let t = threads.clamp(1, n.max(1)).min(u16::MAX as usize);
        let mut blocks = vec![0usize; t + 1];
        if t > 1 {
            // Seconds per unit of estimated work of each block since the last split: the
            // estimate misses what the processor makes of it (and a block's pairs from the
            // one before), the measured times do not. The split moves no result: the sums
            // are the same bits for any blocks.
            let rate: Vec<f64> = if self.block_time.len() == t
                && self.block_time.iter().all(|&s| s > 0.0)
                && self.block_work.iter().all(|&w| w > 0)
            {
                (0..t)
                    .map(|b| self.block_time[b] / self.block_work[b] as f64)
                    .collect()
            } else {
                vec![1.0; t]
            };
            let old = std::mem::take(&mut self.blocks);
            let mut est = Vec::with_capacity(n);
            let mut work = Vec::with_capacity(n + 1);
            work.push(0.0f64);
            let mut acc = 0.0;
            let mut ob = 0;
            let (rs, ws, touch) = (&self.row_start, &self.wall_start, &self.touch);
            (0..n)
                .into_par_iter()
                .with_min_len(4 * MIN_LEN)
                .map(|i| {
                    let row = rs[i] as usize..rs[i + 1] as usize;
                    let touching = touch[row.clone()].iter().filter(|&&x| x).count();
                    let walls = (ws[i + 1] - ws[i]) as u64;
                    4 + row.len() as u64 + 9 * touching as u64 + 6 * walls
                })
                .collect_into_vec(&mut est);
            for (i, &e) in est.iter().enumerate() {
                while ob + 1 < t && old.get(ob + 1).is_some_and(|&b| i >= b) {
                    ob += 1;
                }
                acc += e as f64 * rate[ob];
                work.push(acc);
            }
            for b in 1..t {
                let want = acc * b as f64 / t as f64;
                blocks[b] = work.partition_point(|&w| w < want).min(n);
                blocks[b] = blocks[b].max(blocks[b - 1]);
            }
            blocks[t] = n;
            self.block_work = (0..t)
                .map(|b| est[blocks[b]..blocks[b + 1]].iter().sum())
                .collect();
        } else {
            self.block_work = vec![1];
        }
        blocks[t] = n;
        self.block_time = vec![0.0; t];
        let mut cross = vec![Vec::new(); t];
        if t > 1 {
            let mut owner = vec![0u16; n];
            for b in 0..t {
                owner[blocks[b]..blocks[b + 1]].fill(b as u16);
            }
            let owner = &owner;
            let parts: Vec<Vec<Vec<u32>>> = self
                .pairs
                .par_chunks(4 * PAIR_CHUNK)
                .enumerate()
                .map(|(c, chunk)| {
                    let mut mine = vec![Vec::new(); t];
                    for (q, &(i, j)) in chunk.iter().enumerate() {
                        let (bi, bj) = (owner[i as usize], owner[j as usize]);
                        if bi != bj {
                            mine[bj as usize].push((c * 4 * PAIR_CHUNK + q) as u32);
                        }
                    }
                    mine
                })
                .collect();
            for part in parts {
                for (b, ks) in part.into_iter().enumerate() {
                    cross[b].extend(ks);
                }
            }
        }
        self.blocks = blocks;
        self.cross = cross;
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
    /// The steps of motion a fast particle's reach is made for ([`Engine::reach`]; 0: every
    /// reach is half the skin, LIGGGHTS' rule, which the tests compare with).
    pub(crate) reach_steps: f64,
    /// Where the time went (wall clock, s).
    pub times: PhaseTimes,
    lists: Lists,
    /// Particles were added (or positions set from outside) since the last build.
    dirty: bool,
    /// Some particle moved farther than its reach since the last build (set by the drift).
    moved: bool,
    /// The next step's first half was done with this one's forces.
    drifted: bool,
}

/// Wall-clock seconds spent in the engine's phases.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PhaseTimes {
    /// Neighbour builds: cell sort, pair search, histories carried over, wall lists, blocks.
    pub rebuild_s: f64,
    /// The blocks' tasks: pair forces, walls, gravity and the kicks (and drifts) after them.
    pub forces_s: f64,
    /// Drifts done on their own (steps before a thermo row or a dump).
    pub drift_s: f64,
}

/// A pair's (id of i, id of j), tangential history (m) and touch flag (tests).
#[cfg(test)]
pub(crate) type PairHistory = ((u32, u32), V3, bool);
/// A wall slot's (particle id, wall) and tangential history, m (tests).
#[cfg(test)]
pub(crate) type WallHistory = ((u32, u32), V3);

/// What follows the force computation, per particle.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kick {
    /// Nothing (set-up force computation).
    None,
    /// The final half-kick.
    Final,
    /// The final half-kick and the next step's first half.
    FinalAndDrift,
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
            Some(hertz_with::<false>(
                table,
                &c,
                &pc,
                &mut st.shear,
                update,
                dt,
            ))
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

/// One task per block: its particles' forces and torques, its rows' pair data, and copies of
/// the pairs reaching it from earlier blocks.
struct Task<'a> {
    /// The block's particles are `lo..hi`.
    lo: usize,
    hi: usize,
    /// Forces (N) and torques (N m) of the block's particles.
    f: &'a mut [V3],
    t: &'a mut [V3],
    /// The block's pair rows: pairs, `Ri + Rj` (m), states, touch flags, forces on i (N).
    pairs: &'a [(u32, u32)],
    radsum: &'a [f64],
    state: &'a mut [PairState],
    touch: &'a mut [bool],
    force: &'a mut [V3],
    cross: Vec<Cross>,
    /// Wall slots of the block's particles (from `w0`).
    wslots: &'a mut [WallSlot],
    w0: u32,
    /// CSR of the wall slots of all particles (`Lists::wall_start`).
    wall_start: &'a [u32],
    /// Positions of all particles at the build, m, and how far each may move from it, m.
    x_build: &'a [V3],
    reach: &'a [f64],
    /// Velocities and spins after the half-kick, m/s and rad/s.
    v_next: &'a mut [V3],
    omega_next: &'a mut [V3],
    /// Positions after the next step's first half (when drifting), m.
    x_next: &'a mut [V3],
}

/// What every block's task reads besides its [`Task`]: the particles, the contact law, the
/// walls, and the constants of this force computation.
struct BlockInput<'a> {
    view: View<'a>,
    table: &'a ContactTable,
    walls: &'a [Wall],
    /// Atom type of the walls.
    wall_type: u32,
    /// Gravitational acceleration, m/s².
    gravity: V3,
    /// Time step `dt`, s; `dtf = dt / 2`, s; `dtfrotate = dtf / INERTIA`, s.
    dt: f64,
    dtf: f64,
    dtfrotate: f64,
    /// Advance the contact histories.
    update: bool,
    /// Do the final half-kick.
    integrate: bool,
    /// Do the next step's first half too.
    drift: bool,
    /// Keep each touching pair's force for the contact dump (steps whose end state is looked
    /// at; the others' would be overwritten unread, a store per contact and step saved).
    record: bool,
}

impl Lists {
    /// Cuts the arrays into one [`Task`] per block (`f`, `t`: the forces and torques of all
    /// particles; `drift`: the tasks also write the next step's positions, into `x_next`).
    /// The pairs reaching each block from earlier ones are copied here, before any sweep.
    fn block_tasks<'a>(
        &'a mut self,
        f: &'a mut [V3],
        t: &'a mut [V3],
        drift: bool,
    ) -> Vec<Task<'a>> {
        let l = self;
        let nb = l.blocks.len() - 1;
        let mut crosses: Vec<Vec<Cross>> = l
            .cross
            .iter()
            .map(|ks| {
                ks.iter()
                    .map(|&k| Cross {
                        pair: l.pairs[k as usize],
                        radsum: l.radsum[k as usize],
                        state: l.state[k as usize],
                    })
                    .collect()
            })
            .collect();
        let mut tasks = Vec::with_capacity(nb);
        let n = f.len();
        l.v_next.resize(n, ZERO);
        l.omega_next.resize(n, ZERO);
        l.x_next.resize(if drift { n } else { 0 }, ZERO);
        let (mut f, mut t) = (f, t);
        let (mut pairs, mut radsum) = (l.pairs.as_slice(), l.radsum.as_slice());
        let (mut state, mut touch, mut force) = (
            l.state.as_mut_slice(),
            l.touch.as_mut_slice(),
            l.force.as_mut_slice(),
        );
        let mut wslots = l.walls.as_mut_slice();
        let (mut vn, mut wn) = (l.v_next.as_mut_slice(), l.omega_next.as_mut_slice());
        let mut xn = l.x_next.as_mut_slice();
        let (wall_start, x_build) = (l.wall_start.as_slice(), l.x_build.as_slice());
        let reach = l.reach.as_slice();
        for b in 0..nb {
            let (lo, hi) = (l.blocks[b], l.blocks[b + 1]);
            let (p0, p1) = (l.row_start[lo] as usize, l.row_start[hi] as usize);
            let (w0, w1) = (wall_start[lo], wall_start[hi]);
            let cross = std::mem::take(&mut crosses[b]);
            let (fh, ft) = f.split_at_mut(hi - lo);
            let (th, tt) = t.split_at_mut(hi - lo);
            let (ph, pt) = pairs.split_at(p1 - p0);
            let (rh, rt) = radsum.split_at(p1 - p0);
            let (sh, st) = state.split_at_mut(p1 - p0);
            let (ch, ct) = touch.split_at_mut(p1 - p0);
            let (oh, ot) = force.split_at_mut(p1 - p0);
            let (wh, wt) = wslots.split_at_mut((w1 - w0) as usize);
            let (vh, vt) = vn.split_at_mut(hi - lo);
            let (mh, mt) = wn.split_at_mut(hi - lo);
            let (xh, xt) = xn.split_at_mut(if drift { hi - lo } else { 0 });
            tasks.push(Task {
                lo,
                hi,
                f: fh,
                t: th,
                pairs: ph,
                radsum: rh,
                state: sh,
                touch: ch,
                force: oh,
                cross,
                wslots: wh,
                w0,
                wall_start,
                x_build,
                reach,
                v_next: vh,
                omega_next: mh,
                x_next: xh,
            });
            (f, t, pairs, radsum, state, touch, force) = (ft, tt, pt, rt, st, ct, ot);
            (wslots, vn, wn, xn) = (wt, vt, mt, xt);
        }
        tasks
    }
}

/// A block's task: its pair sweeps, then, its particles being complete, their walls, gravity
/// and kicks. Returns whether one of its particles drifted farther than its reach from its
/// build position, and the task's wall-clock time, s.
#[inline(always)]
fn run_block(input: &BlockInput, task: Task) -> (bool, f64) {
    let started = Instant::now();
    let Task {
        lo,
        hi,
        f,
        t,
        pairs,
        radsum,
        state,
        touch,
        force,
        mut cross,
        wslots,
        w0,
        wall_start,
        x_build,
        reach,
        v_next,
        omega_next,
        x_next,
    } = task;
    let mut moved = false;
    f.fill(ZERO);
    t.fill(ZERO);
    sweep_cross(input, lo, &mut cross, f, t);
    sweep_rows(input, lo, hi, pairs, radsum, state, touch, force, f, t);
    // The block's particles are complete: walls in wall order, gravity last, then the
    // half-kick (into `v_next`: other blocks may still read the velocities).
    for q in 0..hi - lo {
        let i = lo + q;
        let mut fi = f[q];
        let mut ti = t[q];
        let ws = &mut wslots[(wall_start[i] - w0) as usize..(wall_start[i + 1] - w0) as usize];
        wall_forces(input, i, ws, &mut fi, &mut ti);
        add_assign(&mut fi, scale(input.gravity, input.view.mass[i]));
        f[q] = fi;
        t[q] = ti;
        if input.integrate {
            let build = (x_build, reach);
            moved |= kick_particle(input, i, q, fi, ti, build, v_next, omega_next, x_next);
        }
    }
    (moved, started.elapsed().as_secs_f64())
}

/// The pairs from earlier blocks, in pair order: only j is the block's (`f`, `t`: the
/// block's forces, N, and torques, N m, from particle `lo`); the history is a copy.
#[inline(always)]
fn sweep_cross(input: &BlockInput, lo: usize, cross: &mut [Cross], f: &mut [V3], t: &mut [V3]) {
    for c in cross {
        let mut was = true;
        if let Some(o) = pair_force(
            &input.view,
            input.table,
            c.pair,
            c.radsum,
            &mut c.state,
            &mut was,
            input.update,
            input.dt,
        ) {
            let j = c.pair.1 as usize - lo;
            sub_assign(&mut f[j], o.force);
            add_assign(&mut t[j], o.torque_j);
        }
    }
}

/// The block's own pair rows, in pair order (`f`, `t`: the block's forces, N, and torques,
/// N m, from particle `lo`): i is always the block's, j too when below `hi`. A touching
/// pair's force on i goes into `force`.
#[inline(always)]
fn sweep_rows(
    input: &BlockInput,
    lo: usize,
    hi: usize,
    pairs: &[(u32, u32)],
    radsum: &[f64],
    state: &mut [PairState],
    touch: &mut [bool],
    force: &mut [V3],
    f: &mut [V3],
    t: &mut [V3],
) {
    let (view, table, update, dt) = (&input.view, input.table, input.update, input.dt);
    for ((((&pair, &rs), st), tc), out) in pairs.iter().zip(radsum).zip(state).zip(touch).zip(force)
    {
        if let Some(o) = pair_force(view, table, pair, rs, st, tc, update, dt) {
            let (i, j) = (pair.0 as usize, pair.1 as usize);
            add_assign(&mut f[i - lo], o.force);
            add_assign(&mut t[i - lo], o.torque_i);
            if j < hi {
                sub_assign(&mut f[j - lo], o.force);
                add_assign(&mut t[j - lo], o.torque_j);
            }
            if input.record {
                *out = o.force;
            }
        }
    }
}

/// Adds the forces (N) and torques (N m) of particle `i`'s walls to `fi`, `ti`, in wall
/// order (`ws`: its wall slots; a slot out of contact has its history cleared).
#[inline(always)]
fn wall_forces(input: &BlockInput, i: usize, ws: &mut [WallSlot], fi: &mut V3, ti: &mut V3) {
    let view = &input.view;
    for slot in ws {
        match input.walls[slot.wall as usize].hit(view.x[i], view.radius[i]) {
            Some(hit) => {
                let c = ContactIn {
                    delta: hit.delta,
                    r: hit.r,
                    radi: view.radius[i],
                    radj: 0.0,
                    mi: view.mass[i],
                    mj: 0.0,
                    vrel: view.v[i],
                    omega_i: view.omega[i],
                    omega_j: ZERO,
                    itype: view.typ[i],
                    jtype: input.wall_type,
                    is_wall: true,
                };
                let o = hertz::<true>(input.table, &c, &mut slot.shear, input.update, input.dt);
                add_assign(fi, o.force);
                add_assign(ti, o.torque_i);
                slot.out = Some((hit, o.force));
            }
            None => {
                slot.shear = ZERO;
                slot.out = None;
            }
        }
    }
}

/// The final half-kick of particle `i` (the block's `q`-th) with its force `fi` (N) and
/// torque `ti` (N m), into `v_next` and `omega_next`; when drifting, also the next step's
/// first half with the same forces, into `x_next`. Returns whether it then is farther from
/// its build position than its reach (`build`: the positions at the build and the reaches,
/// m).
#[inline(always)]
fn kick_particle(
    input: &BlockInput,
    i: usize,
    q: usize,
    fi: V3,
    ti: V3,
    (x_build, reach): (&[V3], &[f64]),
    v_next: &mut [V3],
    omega_next: &mut [V3],
    x_next: &mut [V3],
) -> bool {
    let view = &input.view;
    let mut moved = false;
    let dtfm = input.dtf / view.mass[i];
    let dtirotate = input.dtfrotate / (view.radius[i] * view.radius[i] * view.mass[i]);
    let (mut v, mut w) = (view.v[i], view.omega[i]);
    for k in 0..3 {
        v[k] += dtfm * fi[k];
        w[k] += dtirotate * ti[k];
    }
    if input.drift {
        // The next step's first half, with the same forces.
        let mut xi = view.x[i];
        for k in 0..3 {
            v[k] += dtfm * fi[k];
            xi[k] += input.dt * v[k];
        }
        for k in 0..3 {
            w[k] += dtirotate * ti[k];
        }
        if let Some(b) = x_build.get(i) {
            let d = [xi[0] - b[0], xi[1] - b[1], xi[2] - b[2]];
            moved = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > reach[i] * reach[i];
        }
        x_next[q] = xi;
    }
    v_next[q] = v;
    omega_next[q] = w;
    moved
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
            reach_steps: REACH_STEPS,
            times: PhaseTimes::default(),
            lists: Lists::default(),
            dirty: true,
            moved: false,
            drifted: false,
        }
    }

    /// Adds a particle (id larger than every existing id; forces zero until the next force
    /// computation). Lengths m, velocities m/s, mass kg.
    pub fn add(&mut self, id: u32, typ: u32, x: V3, v: V3, radius: f64, mass: f64) {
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

    /// Particle indices in ascending id order.
    pub fn by_id(&self) -> Vec<usize> {
        let mut k: Vec<usize> = (0..self.p.len()).collect();
        k.sort_unstable_by_key(|&i| self.p.id[i]);
        k
    }

    /// Index of the particle with `id`, if present.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.p.id.iter().position(|&q| q == id)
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
                l.force[k] = l.force[q];
                k += 1;
            }
        }
        l.pairs.truncate(k);
        l.radsum.truncate(k);
        l.state.truncate(k);
        l.touch.truncate(k);
        l.force.truncate(k);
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
        keep(&mut l.reach, &kill[..nl]);
        l.index_rows();
        l.split(rayon::current_num_threads());
    }

    /// How far a particle moving at `v` (m/s) at a build may go before the next, m: half the
    /// skin (the pairs within `ri + rj + skin` then hold every contact until then), or for a
    /// particle already moving fast (a fed particle falling), the way it goes in
    /// [`REACH_STEPS`] steps at its speed and gravity's acceleration, at most [`REACH_CAP`]
    /// skins. Its pairs are then searched within `ri + rj + reach_i + reach_j` and its walls
    /// within `ri + max(skin, reach_i)`: the few fast particles get more partners, and stop
    /// setting the rebuilds (at 1/6 scale nearly every build was one of them crossing half the
    /// skin, with the bed still).
    fn reach(&self, v: V3) -> f64 {
        let half = 0.5 * self.skin;
        let t = self.reach_steps * self.dt;
        let g = dot(self.gravity, self.gravity).sqrt();
        let way = dot(v, v).sqrt() * t + 0.5 * g * t * t;
        if way > half {
            way.min(REACH_CAP * self.skin)
        } else {
            half
        }
    }

    /// Rebuilds the neighbour lists: re-sorts the particles into cell order, lists the pairs
    /// and walls within reach with the histories carried over, and splits the blocks.
    fn rebuild(&mut self) {
        let old = std::mem::take(&mut self.lists);
        // Cell order; `order[k]` is the old index of the new k-th particle.
        let cells = cell_order(&self.p.x, &self.p.radius, self.skin);
        self.p.permute(&cells.order);
        let order = &cells.order;
        let p = &self.p;
        let reach: Vec<f64> = p.v.iter().map(|&v| self.reach(v)).collect();
        let pairs = cells.pairs(&p.x, &p.radius, &reach);
        let np = pairs.len();
        let (radsum, state, touch) = pair_states(&self.table, p, &pairs, |_, i, j| {
            carry_over(&old, order[i], order[j])
        });
        let (wall_start, wslots) = wall_slots(&self.walls, p, self.skin, &reach, &old, order);
        let mut force = old.force;
        force.clear();
        force.resize(np, ZERO);
        self.lists = Lists {
            pairs,
            radsum,
            state,
            touch,
            force,
            row_start: Vec::new(),
            wall_start,
            walls: wslots,
            x_build: p.x.clone(),
            reach,
            blocks: old.blocks,
            cross: Vec::new(),
            block_work: old.block_work,
            block_time: old.block_time,
            v_next: old.v_next,
            omega_next: old.omega_next,
            x_next: old.x_next,
        };
        self.lists.index_rows();
        self.lists.split(rayon::current_num_threads());
        self.dirty = false;
        self.moved = false;
        self.n_builds += 1;
    }

    /// The force computation (`update` = advance the contact histories; LIGGGHTS' set-up
    /// computation at the start of a run does not).
    pub fn compute_forces(&mut self, update: bool) {
        self.forces(update, Kick::None);
    }

    /// Forces, then what `kick` asks of each particle right after its force is summed: the
    /// final half-kick of this step (`final_integrate` of [`integrate`]) and maybe the
    /// first half of the next (that of [`integrate::initial`]), in the same pass.
    fn forces(&mut self, update: bool, kick: Kick) {
        let integrate = kick != Kick::None;
        let drift = kick == Kick::FinalAndDrift;
        if self.dirty || self.moved || self.lists.len() != self.p.len() {
            let t = Instant::now();
            self.rebuild();
            self.times.rebuild_s += t.elapsed().as_secs_f64();
        }
        if self.lists.blocks.len() != rayon::current_num_threads().clamp(1, self.p.len().max(1)) + 1
        {
            self.lists.split(rayon::current_num_threads());
        }
        let dt = self.dt;
        let l = &mut self.lists;
        let p = &mut self.p;
        let dtf = 0.5 * dt;
        let input = BlockInput {
            view: View {
                x: &p.x,
                v: &p.v,
                omega: &p.omega,
                radius: &p.radius,
                mass: &p.mass,
                typ: &p.typ,
            },
            table: &self.table,
            walls: &self.walls,
            wall_type: self.wall_type,
            gravity: self.gravity,
            dt,
            dtf,
            dtfrotate: dtf / integrate::INERTIA,
            update,
            integrate,
            drift,
            record: !drift,
        };
        let tasks = l.block_tasks(&mut p.f, &mut p.torque, drift);
        let t_tasks = Instant::now();
        let done: Vec<(bool, f64)> = tasks
            .into_par_iter()
            .map(|task| run_block(&input, task))
            .collect();
        let moved = done.iter().any(|d| d.0);
        for (b, d) in done.iter().enumerate() {
            l.block_time[b] += d.1;
        }
        self.times.forces_s += t_tasks.elapsed().as_secs_f64();

        if integrate {
            std::mem::swap(&mut p.v, &mut l.v_next);
            std::mem::swap(&mut p.omega, &mut l.omega_next);
        }
        if drift {
            std::mem::swap(&mut p.x, &mut l.x_next);
            self.moved |= moved;
            self.drifted = true;
        }
    }

    /// Makes the next force computation rebuild the lists (tests compare it with what the
    /// compacted lists give).
    #[cfg(test)]
    pub(crate) fn invalidate_lists(&mut self) {
        self.dirty = true;
    }

    /// Every listed pair's history and touch flag by (id of i, id of j), and every wall slot's
    /// history by (id, wall), sorted (tests).
    #[cfg(test)]
    pub(crate) fn histories(&self) -> (Vec<PairHistory>, Vec<WallHistory>) {
        let l = &self.lists;
        let id = &self.p.id;
        let mut pairs: Vec<_> = l
            .pairs
            .iter()
            .enumerate()
            .map(|(k, &(i, j))| {
                (
                    (id[i as usize], id[j as usize]),
                    l.state[k].shear,
                    l.touch[k],
                )
            })
            .collect();
        pairs.sort_by_key(|p| p.0);
        let mut walls: Vec<_> = (0..l.len())
            .flat_map(|i| {
                l.walls[l.wall_start[i] as usize..l.wall_start[i + 1] as usize]
                    .iter()
                    .map(move |s| ((id[i], s.wall), s.shear))
            })
            .collect();
        walls.sort_by_key(|w| w.0);
        (pairs, walls)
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
        self.step += 1;
        if std::mem::take(&mut self.drifted) {
            return;
        }
        let t = Instant::now();
        let p = &mut self.p;
        let moved = integrate::initial(
            self.dt,
            &mut p.x,
            &mut p.v,
            &mut p.omega,
            &p.f,
            &p.torque,
            &p.radius,
            &p.mass,
            (&self.lists.x_build, &self.lists.reach),
        );
        self.moved |= moved;
        self.times.drift_s += t.elapsed().as_secs_f64();
    }

    /// Second half: neighbour check, forces, final integration.
    pub fn end_step(&mut self) {
        self.forces(true, Kick::Final);
    }

    /// [`Engine::end_step`], then already the integration of the next
    /// [`Engine::begin_step`] (which then only counts the step), in the same pass over the
    /// particles. For steps whose end state nobody looks at: positions and velocities are
    /// then those of the next step's first half.
    pub fn end_step_and_drift(&mut self) {
        self.forces(true, Kick::FinalAndDrift);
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

    /// Touching pairs of the last force computation, each from its lower id's side (`i`),
    /// sorted by (id of i, id of j).
    pub fn pair_rows(&self) -> Vec<PairRow> {
        let l = &self.lists;
        let id = &self.p.id;
        let mut rows: Vec<PairRow> = (0..l.pairs.len())
            .filter(|&k| l.touch[k])
            .map(|k| {
                let (i, j) = (l.pairs[k].0 as usize, l.pairs[k].1 as usize);
                let f = l.force[k];
                if id[i] < id[j] {
                    PairRow { i, j, force: f }
                } else {
                    PairRow {
                        i: j,
                        j: i,
                        force: [-f[0], -f[1], -f[2]],
                    }
                }
            })
            .collect();
        rows.sort_unstable_by_key(|r| (id[r.i], id[r.j]));
        rows
    }

    /// Wall contacts of the last force computation, by particle id, then wall.
    pub fn wall_rows(&self) -> Vec<WallRow> {
        let l = &self.lists;
        let mut rows: Vec<WallRow> = (0..l.len())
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
            .collect();
        rows.sort_unstable_by_key(|r| (self.p.id[r.i], r.wall));
        rows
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

/// The history (as seen from `a`'s side) and touch flag of the pair of old particles `a` and
/// `b`, if the old lists have it.
fn carry_over(old: &Lists, a: u32, b: u32) -> Option<(V3, bool)> {
    let (lo, hi) = (a.min(b), a.max(b));
    if hi as usize >= old.len() {
        return None;
    }
    let row = old.row_start[lo as usize] as usize..old.row_start[lo as usize + 1] as usize;
    // A row is sorted by j; a fast particle's row is long (see `Engine::reach`).
    let k = row.start + old.pairs[row].binary_search_by_key(&hi, |q| q.1).ok()?;
    let s = old.state[k].shear;
    Some((
        if a == lo { s } else { [-s[0], -s[1], -s[2]] },
        old.touch[k],
    ))
}

/// The constants of the new `pairs` (`Ri + Rj`, m; `R*`, `m*`, coefficient index) with the
/// tangential histories (m) and touch flags carried over from the `old` lists (`order[k]`:
/// the old index of the new k-th particle).
/// The constants of every pair (`Ri + Rj` in m, `R*`, `m*`, coefficient index) and its
/// history and touch flag from `history(k, i, j)` of pair `k` = `(i, j)` (none: 0, not
/// touching).
fn pair_states(
    table: &ContactTable,
    p: &Particles,
    pairs: &[(u32, u32)],
    history: impl Fn(usize, usize, usize) -> Option<(V3, bool)> + Sync,
) -> (Vec<f64>, Vec<PairState>, Vec<bool>) {
    let np = pairs.len();
    let mut radsum = vec![0.0; np];
    let mut state = vec![PairState::default(); np];
    let mut touch = vec![false; np];
    radsum
        .par_chunks_mut(PAIR_CHUNK)
        .zip(state.par_chunks_mut(PAIR_CHUNK))
        .zip(touch.par_chunks_mut(PAIR_CHUNK))
        .zip(pairs.par_chunks(PAIR_CHUNK))
        .enumerate()
        .for_each(|(chunk, (((rs, st), tc), new))| {
            for (q, (((&(i, j), r), s), t)) in new.iter().zip(rs).zip(st).zip(tc).enumerate() {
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
                if let Some((shear, was)) = history(chunk * PAIR_CHUNK + q, i, j) {
                    s.shear = shear;
                    *t = was;
                }
            }
        });
    (radsum, state, touch)
}

/// The wall slots of every particle, in wall order, with the tangential histories (m)
/// carried over from the `old` lists (`skin`, m; `reach`: how far each particle may move
/// before the next build, m; `order[k]`: the old index of the new k-th particle): the CSR
/// starts and the slots.
fn wall_slots(
    walls: &[Wall],
    p: &Particles,
    skin: f64,
    reach: &[f64],
    old: &Lists,
    order: &[u32],
) -> (Vec<u32>, Vec<WallSlot>) {
    // Walls within reach: the distance to a wall changes by at most the displacement
    // (every shape's distance is 1-Lipschitz), and a particle moves at most its reach
    // (mostly half the skin) before the next build, so `d < r + max(skin, reach)` keeps
    // every wall it can touch.
    let per: Vec<(Vec<u32>, Vec<WallSlot>)> = (0..p.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .fold(
            || (Vec::new(), Vec::new()),
            |(mut counts, mut slots): (Vec<u32>, Vec<WallSlot>), i| {
                let before = slots.len();
                let o = order[i] as usize;
                let prev: &[WallSlot] = if o < old.len() {
                    &old.walls[old.wall_start[o] as usize..old.wall_start[o + 1] as usize]
                } else {
                    &[]
                };
                for (w, wall) in walls.iter().enumerate() {
                    if wall.signed_distance(p.x[i]) < p.radius[i] + skin.max(reach[i]) {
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
    (wall_start, wslots)
}
