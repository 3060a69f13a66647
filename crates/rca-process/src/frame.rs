//! One timestep: parsed dumps → contacts → conductances → network → resistance row.

use std::time::Instant;

use rca_contacts::{SurfaceContact, deepest_per_particle, find_pairs, find_surface_contacts};
use rca_dump::{
    AtomFrame, LocalLayout, RawFrame, WallFrame, parse_atoms, parse_pairs, parse_walls,
};
use rca_model::{pair_resistance, wall_half_resistance};
use rca_network::{Attachment, ContactNetwork, Reduction};
use rca_scene::{ElectrodeContact, Scene, Surface};
use rca_solver::{SolveOptions, SymbolicCache};

use crate::ProcessError;
use crate::row::{Row, Status, Timings};

/// Everything a frame needs from the run, shared by all frames.
#[derive(Clone, Copy, Debug)]
pub struct FrameConfig<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Surface at 1 V.
    pub cathode: &'a Surface,
    /// Surface at 0 V.
    pub anode: &'a Surface,
    /// Layout of the pair contact dump, when there is one.
    pub pair_layout: Option<&'a LocalLayout>,
    /// Layout of the wall contact dump, when there is one.
    pub wall_layout: Option<&'a LocalLayout>,
    /// Full-furnace factors of this conduction mode.
    pub report: rca_scene::Report,
    /// Solver options.
    pub solve: SolveOptions,
    /// Symbolic analyses shared by the frames of a run.
    pub cache: Option<&'a SymbolicCache>,
}

/// The raw frames of one timestep.
#[derive(Clone, Debug)]
pub struct FrameInput {
    /// Atom dump frame.
    pub atoms: RawFrame,
    /// Pair contact frame of the same timestep.
    pub pairs: Option<RawFrame>,
    /// Wall contact frame of the same timestep.
    pub walls: Option<RawFrame>,
}

fn frame_err(atoms: &AtomFrame, msg: String) -> ProcessError {
    ProcessError::Frame {
        path: atoms.path.to_path_buf(),
        timestep: atoms.timestep,
        msg,
    }
}

/// Per-particle material data of a frame.
struct Particles {
    material: Vec<u32>,
    /// Conductivity in S/m, 0 for insulators.
    sigma: Vec<f64>,
    conductive: Vec<u32>,
}

fn classify(cfg: &FrameConfig<'_>, atoms: &AtomFrame) -> Result<Particles, ProcessError> {
    let n = atoms.ids.len();
    let mut material = Vec::with_capacity(n);
    let mut sigma = Vec::with_capacity(n);
    let mut conductive = Vec::new();
    for k in 0..n {
        let t = atoms.types[k];
        let m = cfg.scene.material_of_type(t).ok_or_else(|| {
            frame_err(atoms, format!(
                "particle {} (line {}) has atom type {t}, which no [materials] table of {} lists",
                atoms.ids[k], atoms.data_line + k, cfg.scene.path.display()))
        })?;
        let s = cfg.scene.materials[m].conductivity.unwrap_or(0.0);
        if s > 0.0 {
            conductive.push(k as u32);
        }
        material.push(m as u32);
        sigma.push(s);
    }
    Ok(Particles {
        material,
        sigma,
        conductive,
    })
}

/// Box length (m) of each periodic axis (`pp` boundary flags), `None` for the others.
fn periodic_lengths(atoms: &AtomFrame) -> Result<[Option<f64>; 3], ProcessError> {
    let b = &atoms.box_bounds;
    let mut out = [None; 3];
    for (axis, flag) in b.flags.iter().enumerate().take(3) {
        if flag.starts_with('p') {
            out[axis] = Some(b.bounds[axis][1] - b.bounds[axis][0]);
        }
    }
    if b.tilt.is_some() && out.iter().any(Option::is_some) {
        return Err(frame_err(
            atoms,
            "triclinic periodic boxes are not supported".to_string(),
        ));
    }
    Ok(out)
}

/// Conductive–conductive contacts `(i, j, δ_sim)` from the pair dump or from geometry.
fn pair_contacts(
    cfg: &FrameConfig<'_>,
    atoms: &AtomFrame,
    parts: &Particles,
    pairs: Option<rca_dump::PairFrame>,
) -> Result<Vec<(u32, u32, f64)>, ProcessError> {
    let periodic = periodic_lengths(atoms)?;
    let Some(p) = pairs else {
        if periodic.iter().any(Option::is_some) {
            return Err(frame_err(
                atoms,
                format!(
                    "the box is periodic ({}); the geometric contact search does not wrap around periodic boundaries, so name the pair contact dump in [dump] pair_contacts",
                    atoms.box_bounds.flags.join(" ")
                ),
            ));
        }
        return Ok(find_pairs(&atoms.pos, &atoms.radius, &parts.conductive)
            .into_iter()
            .map(|c| (c.i, c.j, c.delta))
            .collect());
    };
    let where_ = |k: usize| format!("{}:{}", p.path.display(), p.data_line + k);
    let lookup = |k: usize, id: u64| {
        atoms.index.get(id).ok_or_else(|| {
            frame_err(
                atoms,
                format!(
                    "pair contact at {} names particle id {id}, which is not in the atom dump",
                    where_(k)
                ),
            )
        })
    };
    let tol = cfg.scene.network.contact_mismatch_tolerance;
    let mut keyed: Vec<(u64, u64, usize)> = Vec::with_capacity(p.id_i.len());
    let mut out = Vec::new();
    for k in 0..p.id_i.len() {
        let (ida, idb) = (p.id_i[k], p.id_j[k]);
        if ida == idb {
            return Err(frame_err(
                atoms,
                format!(
                    "pair contact at {} joins particle {ida} to itself",
                    where_(k)
                ),
            ));
        }
        keyed.push((ida.min(idb), ida.max(idb), k));
        let a = lookup(k, ida)?;
        let b = lookup(k, idb)?;
        // The two sources are checked against each other for every contact, conductive or
        // not: a disagreement means the dumps do not describe the same state.
        let (pa, pb) = (atoms.pos[a], atoms.pos[b]);
        let (ra, rb) = (atoms.radius[a], atoms.radius[b]);
        let mut d2 = 0.0;
        for axis in 0..3 {
            let mut d = pa[axis] - pb[axis];
            if let Some(len) = periodic[axis] {
                d -= len * (d / len).round(); // minimum image
            }
            d2 += d * d;
        }
        let from_pos = ra + rb - d2.sqrt();
        let delta = match &p.delta {
            Some(d) => {
                let d = d[k];
                if (d - from_pos).abs() > tol * ra.min(rb) {
                    return Err(frame_err(
                        atoms,
                        format!(
                            "pair contact {ida}–{idb} at {}: the pair dump gives overlap {d:e} m but the atom positions give {from_pos:e} m; the dumps disagree (different timesteps, or positions written with too few digits?)",
                            where_(k)
                        ),
                    ));
                }
                d
            }
            None => from_pos,
        };
        if parts.sigma[a] == 0.0 || parts.sigma[b] == 0.0 {
            continue;
        }
        if delta > 0.0 {
            out.push((a.min(b) as u32, a.max(b) as u32, delta));
        }
    }
    keyed.sort_unstable();
    if let Some(w) = keyed
        .windows(2)
        .find(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1)
    {
        return Err(frame_err(
            atoms,
            format!(
                "pair contact {}–{} is listed twice, at {} and {}",
                w[0].0,
                w[0].1,
                where_(w[0].2),
                where_(w[1].2)
            ),
        ));
    }
    Ok(out)
}

/// Conductive particles touching `surface`, one contact each, with overlap in m (DEM).
fn surface_contacts(
    surface: &Surface,
    atoms: &AtomFrame,
    parts: &Particles,
    walls: Option<&WallFrame>,
) -> Result<Vec<SurfaceContact>, ProcessError> {
    if let (Some(mesh), Some(w)) = (surface.mesh, walls) {
        let mut rows = Vec::new();
        for k in 0..w.mesh.len() {
            if w.mesh[k] != mesh {
                continue;
            }
            let id = w.particle[k];
            let i = atoms.index.get(id).ok_or_else(|| frame_err(atoms, format!(
                "wall contact at {}:{} names particle id {id}, which is not in the atom dump",
                w.path.display(), w.data_line + k)))?;
            if parts.sigma[i] == 0.0 {
                continue;
            }
            let delta = match (&w.delta, &w.distance) {
                (Some(d), _) => d[k],
                (None, Some(dist)) => atoms.radius[i] - dist[k],
                (None, None) => {
                    return Err(frame_err(
                        atoms,
                        format!(
                            "the wall contact dump {} has neither delta nor pos columns",
                            w.path.display()
                        ),
                    ));
                }
            };
            if delta > 0.0 {
                rows.push(SurfaceContact { i: i as u32, delta });
            }
        }
        return Ok(deepest_per_particle(rows));
    }
    match &surface.geometry {
        Some(g) => Ok(find_surface_contacts(
            g,
            &atoms.pos,
            &atoms.radius,
            &parts.conductive,
        )),
        None => Err(frame_err(
            atoms,
            format!(
                "surface {:?} is given only by a mesh index; name the wall contact dump in [dump] wall_contacts or give the surface a shape",
                surface.name
            ),
        )),
    }
}

fn attachments(
    cfg: &FrameConfig<'_>,
    surface: &Surface,
    atoms: &AtomFrame,
    parts: &Particles,
    contacts: &[SurfaceContact],
    n_deep: &mut usize,
) -> Result<Vec<(u32, Attachment)>, ProcessError> {
    let mut out = Vec::with_capacity(contacts.len());
    for c in contacts {
        let i = c.i as usize;
        if cfg.scene.network.electrode_contact == ElectrodeContact::Ideal {
            out.push((c.i, Attachment::Ideal));
            continue;
        }
        let delta = c.delta
            * cfg
                .scene
                .wall_correction(parts.material[i] as usize, surface);
        if !delta.is_finite() {
            return Err(frame_err(
                atoms,
                format!(
                    "particle {}: wall contact with {:?} has no usable overlap",
                    atoms.ids[i], surface.name
                ),
            ));
        }
        let half = wall_half_resistance(
            atoms.radius[i],
            parts.sigma[i],
            delta,
            cfg.scene.network.deep_overlap,
        )
        .map_err(|e| {
            frame_err(
                atoms,
                format!(
                    "particle {} against surface {:?}: {e}",
                    atoms.ids[i], surface.name
                ),
            )
        })?;
        if let Some(h) = half {
            if h.deep {
                *n_deep += 1;
            }
            out.push((
                c.i,
                // A half-term too small to invert is an ideal contact for all purposes.
                if (1.0 / h.ohm).is_finite() {
                    Attachment::Conductance(1.0 / h.ohm)
                } else {
                    Attachment::Ideal
                },
            ));
        }
    }
    Ok(out)
}

/// `timestep · dt` in s. When `1/dt` is an integer (dt = 1.6e-4 s → 6250 steps per second),
/// divide by it instead, so that whole seconds print as such (14.0, not 14.000000000000002).
fn step_time(timestep: u64, dt: f64) -> f64 {
    let per_second = 1.0 / dt;
    let rounded = per_second.round();
    if rounded >= 1.0 && (per_second - rounded).abs() <= 1e-9 * rounded {
        timestep as f64 / rounded
    } else {
        timestep as f64 * dt
    }
}

/// Processes one timestep.
pub fn process_frame(cfg: &FrameConfig<'_>, input: &FrameInput) -> Result<Row, ProcessError> {
    let t0 = Instant::now();
    let atoms = parse_atoms(&input.atoms)?;
    let pairs = match (&input.pairs, cfg.pair_layout) {
        (Some(r), Some(l)) => Some(parse_pairs(r, l)?),
        _ => None,
    };
    let walls = match (&input.walls, cfg.wall_layout) {
        (Some(r), Some(l)) => Some(parse_walls(r, l)?),
        _ => None,
    };
    let t1 = Instant::now();

    let parts = classify(cfg, &atoms)?;
    let contacts = pair_contacts(cfg, &atoms, &parts, pairs)?;
    let scene = cfg.scene;
    let nm = scene.materials.len();
    let mut factor = vec![1.0; nm * nm];
    for a in 0..nm {
        for b in 0..nm {
            factor[a * nm + b] = scene.pair_correction(a, b);
        }
    }
    let mut n_deep = 0;
    let mut edges = Vec::with_capacity(contacts.len());
    for &(i, j, delta) in &contacts {
        let (a, b) = (i as usize, j as usize);
        let f = factor[parts.material[a] as usize * nm + parts.material[b] as usize];
        let res = pair_resistance(
            atoms.radius[a],
            atoms.radius[b],
            parts.sigma[a],
            parts.sigma[b],
            delta * f,
            scene.network.deep_overlap,
        )
        .map_err(|e| {
            frame_err(
                &atoms,
                format!("contact {}–{}: {e}", atoms.ids[a], atoms.ids[b]),
            )
        })?;
        if let Some(r) = res {
            if r.deep {
                n_deep += 1;
            }
            let g = 1.0 / r.ohm;
            if !g.is_finite() {
                return Err(frame_err(
                    &atoms,
                    format!(
                        "contact {}–{}: resistance {:e} Ω is too small to invert",
                        atoms.ids[a], atoms.ids[b], r.ohm
                    ),
                ));
            }
            edges.push((i, j, g));
        }
    }
    let cath = surface_contacts(cfg.cathode, &atoms, &parts, walls.as_ref())?;
    let anod = surface_contacts(cfg.anode, &atoms, &parts, walls.as_ref())?;
    let cathode = attachments(cfg, cfg.cathode, &atoms, &parts, &cath, &mut n_deep)?;
    let anode = attachments(cfg, cfg.anode, &atoms, &parts, &anod, &mut n_deep)?;
    let t2 = Instant::now();

    let net = ContactNetwork {
        n_nodes: atoms.ids.len(),
        edges,
        cathode,
        anode,
    };
    let n_contacts = net.edges.len();
    let (reduction, stats) = net
        .reduce()
        .map_err(|e| frame_err(&atoms, format!("contact network: {e}")))?;

    let t3 = Instant::now();

    let mut row = Row {
        timestep: atoms.timestep,
        time_s: scene.dump.dt.map(|dt| step_time(atoms.timestep, dt)),
        resistance_ohm: Some(f64::INFINITY),
        resistance_full_ohm: Some(f64::INFINITY),
        connected: false,
        status: Status::Open,
        n_particles: atoms.ids.len(),
        n_conductive: parts.conductive.len(),
        n_contacts,
        n_cathode: cath.len(),
        n_anode: anod.len(),
        n_network: stats.n_network,
        n_deep,
        solver: None,
        error_estimate: None,
        current_imbalance: None,
        residual: None,
        timings: Timings::default(),
    };
    match reduction {
        Reduction::Open => {}
        Reduction::Short { .. } => {
            row.resistance_ohm = Some(0.0);
            row.connected = true;
            row.status = Status::Short;
            row.current_imbalance = Some(0.0);
            row.residual = Some(0.0);
            row.error_estimate = Some(0.0);
        }
        Reduction::Connected { grounded, .. } => {
            let sol = grounded
                .solve_with(&cfg.solve, cfg.cache)
                .map_err(|e| frame_err(&atoms, format!("solve failed: {e}")))?;
            row.connected = true;
            row.solver = Some(sol.method);
            row.error_estimate = Some(sol.error_estimate);
            row.current_imbalance = Some(sol.current_imbalance);
            row.residual = Some(sol.residual);
            if sol.converged {
                row.status = Status::Ok;
                row.resistance_ohm = Some(sol.resistance_ohm);
            } else {
                // Not solved to the requested accuracy: say so instead of writing a number.
                row.status = Status::Inaccurate;
                row.resistance_ohm = None;
            }
        }
    }
    let rep = cfg.report;
    row.resistance_full_ohm = row
        .resistance_ohm
        .map(|r| r * rep.series / (rep.parallel * rep.length_scale));
    let t4 = Instant::now();
    row.timings = Timings {
        parse_s: (t1 - t0).as_secs_f64(),
        contacts_s: (t2 - t1).as_secs_f64(),
        graph_s: (t3 - t2).as_secs_f64(),
        solve_s: (t4 - t3).as_secs_f64(),
    };
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::step_time;

    #[test]
    fn step_times_are_exact_where_they_can_be() {
        assert_eq!(step_time(87500, 1.6e-4), 14.0);
        assert_eq!(step_time(50000, 2e-5), 1.0);
        assert_eq!(step_time(3, 0.3), 3.0 * 0.3);
        assert_eq!(step_time(0, 1e-5), 0.0);
    }
}
