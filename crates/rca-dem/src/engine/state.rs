//! The engine's state between two steps, for checkpoints: what the next steps read and a
//! restart cannot recompute the same bits of. The particles stay in their memory order and
//! the neighbour lists as they are (the pair order is the summation order, and a rebuild at
//! another step would re-sort the particles), with the contact histories; the pair
//! constants, row index and thread blocks are recomputed from them (the constants are the
//! same bits, the blocks move no result).

use serde::{Deserialize, Serialize};

use super::{Engine, Lists, PhaseTimes, WallSlot, pair_states};
use crate::engine::Particles;
use crate::vec3::V3;

/// An [`Engine`]'s state after a step (see the module docs).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct EngineState {
    p: Particles,
    step: u64,
    n_builds: u64,
    times: PhaseTimes,
    /// The pairs, their tangential histories (m), touch flags and last forces (N).
    pairs: Vec<(u32, u32)>,
    shear: Vec<V3>,
    touch: Vec<bool>,
    force: Vec<V3>,
    /// The wall slots (CSR) and the positions at the last build, m.
    wall_start: Vec<u32>,
    walls: Vec<WallSlot>,
    x_build: Vec<V3>,
    /// How far each particle may move from its build position, m.
    reach: Vec<f64>,
    dirty: bool,
    moved: bool,
    drifted: bool,
}

impl EngineState {
    /// Steps done.
    pub(crate) fn step(&self) -> u64 {
        self.step
    }

    /// The largest particle id (`None`: no particle).
    pub(crate) fn max_id(&self) -> Option<u32> {
        self.p.id.iter().copied().max()
    }
}

impl Engine {
    /// The state to continue from (any time between two steps).
    pub(crate) fn snapshot(&self) -> EngineState {
        let l = &self.lists;
        EngineState {
            p: self.p.clone(),
            step: self.step,
            n_builds: self.n_builds,
            times: self.times,
            pairs: l.pairs.clone(),
            shear: l.state.iter().map(|s| s.shear).collect(),
            touch: l.touch.clone(),
            force: l.force.clone(),
            wall_start: l.wall_start.clone(),
            walls: l.walls.clone(),
            x_build: l.x_build.clone(),
            reach: l.reach.clone(),
            dirty: self.dirty,
            moved: self.moved,
            drifted: self.drifted,
        }
    }

    /// Continues from `s` (a [`Engine::snapshot`] of an engine with the same walls and
    /// contact table): the next steps give the bits the snapshotted engine's would. Checks
    /// that `s` is consistent in itself and with the table and walls, and says what is not.
    pub(crate) fn restore(&mut self, s: EngineState) -> Result<(), String> {
        check(&s, self.table.ntypes(), self.walls.len())?;
        let (radsum, state, touch) = pair_states(&self.table, &s.p, &s.pairs, |k, _, _| {
            Some((s.shear[k], s.touch[k]))
        });
        debug_assert_eq!(touch, s.touch);
        self.p = s.p;
        self.step = s.step;
        self.n_builds = s.n_builds;
        self.times = s.times;
        self.lists = Lists {
            pairs: s.pairs,
            radsum,
            state,
            touch,
            force: s.force,
            wall_start: s.wall_start,
            walls: s.walls,
            x_build: s.x_build,
            reach: s.reach,
            ..Lists::default()
        };
        self.lists.index_rows();
        self.lists.split(rayon::current_num_threads());
        self.dirty = s.dirty;
        self.moved = s.moved;
        self.drifted = s.drifted;
        Ok(())
    }
}

/// What of `s` is out of shape (lengths, indices, order, types in `1..=ntypes`, wall
/// indices below `nwalls`), if anything: the force pass indexes with these unchecked.
fn check(s: &EngineState, ntypes: usize, nwalls: usize) -> Result<(), String> {
    let p = &s.p;
    let n = p.id.len();
    let lens = [
        ("type", p.typ.len()),
        ("position", p.x.len()),
        ("velocity", p.v.len()),
        ("angular velocity", p.omega.len()),
        ("force", p.f.len()),
        ("torque", p.torque.len()),
        ("radius", p.radius.len()),
        ("mass", p.mass.len()),
    ];
    if let Some((what, len)) = lens.iter().find(|(_, len)| *len != n) {
        return Err(format!("{len} particle {what} values for {n} particle ids"));
    }
    if let Some(i) = (0..n).find(|&i| p.typ[i] == 0 || p.typ[i] as usize > ntypes) {
        return Err(format!(
            "particle {} has type {}, the materials have types 1 to {ntypes}",
            p.id[i], p.typ[i]
        ));
    }
    let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
    if let Some(i) = (0..n).find(|&i| {
        !(finite(&p.x[i])
            && finite(&p.v[i])
            && finite(&p.omega[i])
            && finite(&p.f[i])
            && finite(&p.torque[i]))
    }) {
        return Err(format!(
            "particle {} has a position, velocity, spin, force or torque that is not finite",
            p.id[i]
        ));
    }
    if let Some(i) = (0..n).find(|&i| !(p.radius[i] > 0.0 && p.mass[i] > 0.0)) {
        return Err(format!(
            "particle {} has radius {} m and mass {} kg",
            p.id[i], p.radius[i], p.mass[i]
        ));
    }
    let nl = s.x_build.len();
    if nl > n {
        return Err(format!("neighbour lists of {nl} particles for {n}"));
    }
    if s.reach.len() != nl {
        return Err(format!(
            "{} neighbour reaches for the lists of {nl} particles",
            s.reach.len()
        ));
    }
    // A reach that is not a positive finite length would keep a list past its validity.
    if let Some(k) = s.reach.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(format!(
            "particle {} has a neighbour reach of {} m",
            p.id[k], s.reach[k]
        ));
    }
    if !s.x_build.iter().all(finite) || !s.shear.iter().chain(&s.force).all(finite) {
        return Err("neighbour lists with positions or histories that are not finite".into());
    }
    if let Some(w) = s.walls.iter().find(|w| !finite(&w.shear)) {
        return Err(format!(
            "wall slot of wall {} with a history that is not finite",
            w.wall
        ));
    }
    let np = s.pairs.len();
    if s.shear.len() != np || s.touch.len() != np || s.force.len() != np {
        return Err(format!(
            "{np} pairs with {} histories, {} touch flags and {} forces",
            s.shear.len(),
            s.touch.len(),
            s.force.len()
        ));
    }
    if let Some(&(i, j)) = s
        .pairs
        .iter()
        .find(|&&(i, j)| !(i < j && (j as usize) < nl))
    {
        return Err(format!("pair ({i}, {j}) of a list of {nl} particles"));
    }
    if let Some(k) = (1..np).find(|&k| s.pairs[k - 1] >= s.pairs[k]) {
        return Err(format!("pairs not in order at pair {k}"));
    }
    let ws = &s.wall_start;
    if ws.len() != nl + 1
        || ws[0] != 0
        || ws.windows(2).any(|w| w[0] > w[1])
        || ws[nl] as usize != s.walls.len()
    {
        return Err(format!(
            "wall slot index of {} entries for {nl} particles and {} slots",
            ws.len(),
            s.walls.len()
        ));
    }
    if let Some(w) = s.walls.iter().find(|w| w.wall as usize >= nwalls) {
        return Err(format!(
            "wall slot of wall {}, the scene has {nwalls}",
            w.wall
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damaged state is refused with what is wrong, never indexed out of bounds.
    #[test]
    fn damaged_states_are_refused() {
        let mut s = EngineState {
            p: Particles::default(),
            step: 0,
            n_builds: 0,
            times: PhaseTimes::default(),
            pairs: vec![],
            shear: vec![],
            touch: vec![],
            force: vec![],
            wall_start: vec![0],
            walls: vec![],
            x_build: vec![],
            reach: vec![],
            dirty: false,
            moved: false,
            drifted: false,
        };
        assert_eq!(check(&s, 2, 1), Ok(()));
        for i in 0..2 {
            s.p.id.push(i + 1);
            s.p.typ.push(1);
            s.p.x.push([0.0; 3]);
            s.p.v.push([0.0; 3]);
            s.p.omega.push([0.0; 3]);
            s.p.f.push([0.0; 3]);
            s.p.torque.push([0.0; 3]);
            s.p.radius.push(0.01);
            s.p.mass.push(0.001);
            s.x_build.push([0.0; 3]);
            s.reach.push(0.001);
            s.wall_start.push(0);
        }
        s.pairs.push((0, 1));
        s.shear.push([0.0; 3]);
        s.touch.push(true);
        s.force.push([0.0; 3]);
        assert_eq!(check(&s, 2, 1), Ok(()));
        let bad = |f: &dyn Fn(&mut EngineState), want: &str| {
            let mut t = s.clone();
            f(&mut t);
            let e = check(&t, 2, 1).expect_err(want);
            assert!(e.contains(want), "{e:?} should say {want:?}");
        };
        bad(
            &|t| {
                t.p.mass.pop();
            },
            "1 particle mass values for 2",
        );
        bad(&|t| t.p.typ[1] = 3, "particle 2 has type 3");
        bad(&|t| t.p.radius[0] = f64::NAN, "particle 1 has radius NaN");
        bad(
            &|t| t.p.x[1][2] = f64::INFINITY,
            "particle 2 has a position",
        );
        bad(
            &|t| t.shear[0][0] = f64::NAN,
            "histories that are not finite",
        );
        bad(&|t| t.pairs[0] = (1, 2), "pair (1, 2) of a list of 2");
        bad(&|t| t.pairs[0] = (1, 0), "pair (1, 0)");
        bad(&|t| t.touch.clear(), "0 touch flags");
        bad(
            &|t| {
                t.pairs.push((0, 1));
                t.shear.push([0.0; 3]);
                t.touch.push(false);
                t.force.push([0.0; 3]);
            },
            "pairs not in order at pair 1",
        );
        bad(&|t| t.wall_start[2] = 1, "wall slot index");
        bad(
            &|t| {
                t.wall_start[2] = 1;
                t.walls.push(WallSlot {
                    wall: 1,
                    shear: [0.0; 3],
                    out: None,
                });
            },
            "wall slot of wall 1, the scene has 1",
        );
        bad(
            &|t| t.x_build.push([0.0; 3]),
            "neighbour lists of 3 particles for 2",
        );
        bad(
            &|t| {
                t.reach.pop();
            },
            "1 neighbour reaches for the lists of 2",
        );
        bad(
            &|t| t.reach[1] = 0.0,
            "particle 2 has a neighbour reach of 0 m",
        );
        bad(
            &|t| t.reach[0] = f64::NAN,
            "particle 1 has a neighbour reach of NaN",
        );
    }
}
