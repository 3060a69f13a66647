//! One timestep: parsed dumps → contacts → conductances → network → one result per
//! conduction mode (and, in a sweep, per scene variant).
//!
//! A frame is parsed once ([`parse_frame`]); [`evaluate`] then turns it into resistances for a
//! scene. Contacts depend only on which materials conduct, so they are found once per
//! distinct conductive set ([`ContactCache`]) and reused by every mode and sweep value.
//!
//! The per-frame policy lives here: only contacts between conductive particles count; they
//! come from the pair dump, whose overlaps are checked against the atom positions with the
//! minimum image, or else from geometry (`rca_contacts`, nearest images in a periodic box,
//! orthogonal or triclinic); electrode contacts come from the wall dump or the surface shapes
//! and attach through a conductance or ideally (`ElectrodeContact`); the optional interface
//! terms are added in series; a mode reports open, short or inaccurate as such, and with its
//! report factors. Each solved system can be written as Matrix Market (`--export-matrix`).
//! The per-contact and per-particle loops run on the calling rayon pool in chunks of 8 192
//! items whose results are joined in order, so a frame's result, and its first error, do not
//! depend on the number of threads.

use std::time::Instant;

use rayon::prelude::*;

use rca_contacts::{
    PeriodicCell, SurfaceContact, deepest_per_particle, find_pairs_periodic, find_surface_contacts,
};
use rca_dump::{
    AtomFrame, LocalLayout, PairFrame, RawFrame, WallFrame, parse_atoms, parse_pairs, parse_walls,
};
use rca_model::interface::{effective_radius, hertz_contact_radius, with_interface_terms};
use rca_model::{pair_resistance, wall_half_resistance};
use rca_network::{Attachment, ContactNetwork, Reduction, ReductionPlan};
use rca_scene::{ElectrodeContact, Scene, Surface};
use rca_solver::{SolveOptions, SymbolicCache};

use crate::ProcessError;
use crate::Status;
use crate::row::{FrameResult, ModeResult, Timings};

pub use rca_scene::Mode;

/// Per-particle fields of one mode, for field output (`--vtk`).
#[derive(Clone, Debug)]
pub struct Field {
    /// Potential of each particle in V (cathode 1 V, anode 0 V); NaN for particles outside the
    /// component that joins the electrodes.
    pub potential_v: Vec<f64>,
    /// Conducting contacts `(a, b, g)` between particles (rows), conductance in S.
    pub edges: Vec<(u32, u32, f64)>,
    /// Current in A flowing from the electrodes into each particle (cathode minus anode
    /// attachment), at 1 V across the mode.
    pub electrode_current_a: Vec<f64>,
}

/// Everything a frame needs from the run, shared by all frames.
#[derive(Clone, Copy, Debug)]
pub struct FrameConfig<'a> {
    /// Layout of the pair contact dump, when there is one.
    pub pair_layout: Option<&'a LocalLayout>,
    /// Layout of the wall contact dump, when there is one.
    pub wall_layout: Option<&'a LocalLayout>,
    /// Solver options.
    pub solve: SolveOptions,
    /// Symbolic analyses shared by the frames of a run.
    pub cache: Option<&'a SymbolicCache>,
    /// Also compute each mode's [`Field`] (a second, unpruned solve).
    pub fields: bool,
    /// Radius (m) per atom type from the scene's materials, for atom dumps without a radius
    /// column; `(type, radius, material name)`.
    pub type_radius: &'a [(u32, Option<f64>, String)],
    /// The scene's periodic axes (`[dump] periodic`), for atom files that carry no boundary
    /// flags (VTK).
    pub periodic: [bool; 3],
    /// Write each solved system here, `STEP_CATHODE-ANODE.mtx` and `…_rhs.mtx`
    /// ([`rca_solver::GroundedNetwork::write_matrix_market`]).
    pub export_matrix: Option<&'a std::path::Path>,
}

/// `(type, radius, material)` of every type the scene's materials name, for
/// [`FrameConfig::type_radius`].
pub fn type_radii(scene: &Scene) -> Vec<(u32, Option<f64>, String)> {
    scene
        .materials
        .iter()
        .flat_map(|m| m.types.iter().map(|&t| (t, m.radius, m.name.clone())))
        .collect()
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

/// The parsed dumps of one timestep.
#[derive(Debug)]
pub struct ParsedFrame {
    /// Atoms.
    pub atoms: AtomFrame,
    /// Pair contacts, when dumped.
    pub pairs: Option<PairFrame>,
    /// Wall contacts, when dumped.
    pub walls: Option<WallFrame>,
    /// Seconds spent parsing.
    pub parse_s: f64,
}

fn frame_err(atoms: &AtomFrame, msg: String) -> ProcessError {
    ProcessError::Frame {
        path: atoms.path.to_path_buf(),
        timestep: atoms.timestep,
        msg,
    }
}

/// Parses the dumps of one timestep.
pub fn parse_frame(cfg: &FrameConfig<'_>, input: &FrameInput) -> Result<ParsedFrame, ProcessError> {
    let t0 = Instant::now();
    let mut atoms = parse_atoms(&input.atoms)?;
    if input.atoms.format == rca_dump::FrameFormat::Vtk {
        for (k, p) in cfg.periodic.iter().enumerate() {
            if *p {
                atoms.box_bounds.flags[k] = "pp".to_string();
            }
        }
    }
    if !atoms.radius_from_dump {
        radii_from_scene(&mut atoms, cfg.type_radius)?;
    }
    let pairs = match (&input.pairs, cfg.pair_layout) {
        (Some(r), Some(l)) => Some(parse_pairs(r, l)?),
        _ => None,
    };
    let walls = match (&input.walls, cfg.wall_layout) {
        (Some(r), Some(l)) => Some(parse_walls(r, l)?),
        _ => None,
    };
    Ok(ParsedFrame {
        atoms,
        pairs,
        walls,
        parse_s: t0.elapsed().as_secs_f64(),
    })
}

/// The radii of a dump without a radius column, from the materials of the particles' types.
fn radii_from_scene(
    atoms: &mut AtomFrame,
    types: &[(u32, Option<f64>, String)],
) -> Result<(), ProcessError> {
    for k in 0..atoms.ids.len() {
        let t = atoms.types[k];
        let r = match types.iter().find(|e| e.0 == t) {
            Some((_, Some(r), _)) => *r,
            Some((_, None, name)) => {
                return Err(frame_err(
                    atoms,
                    format!(
                        "the atom dump has no radius column, and materials.{name} (type {t}) gives no `radius` (m); add one, or dump the radius"
                    ),
                ));
            }
            None => {
                return Err(frame_err(
                    atoms,
                    format!(
                        "the atom dump has no radius column, and atom type {t} (particle {}) is in no material",
                        atoms.ids[k]
                    ),
                ));
            }
        };
        atoms.radius[k] = r;
    }
    atoms.radius_from_dump = true;
    Ok(())
}

/// Contacts of a frame for one set of conductive materials.
struct Contacts {
    /// Which materials conduct, and the pair-dump check's tolerance (the cache key: a sweep
    /// value that changes either finds the contacts again).
    conducts: Vec<bool>,
    tolerance: f64,
    /// Material index of each particle.
    material: Vec<u32>,
    /// Rows of the conductive particles.
    conductive: Vec<u32>,
    /// Conductive–conductive contacts `(i, j, δ_sim in m)`.
    pairs: Vec<(u32, u32, f64)>,
    /// Conductive particles touching each surface, keyed by the whole surface (a sweep of
    /// its shape or mesh finds them again).
    surfaces: Vec<(Surface, Vec<SurfaceContact>)>,
    /// Reduction plans by mode (its index in the run's modes): the graph work of a mode, reused by every sweep value
    /// whose contacts and ideal attachments are the same.
    plans: Vec<(usize, ReductionPlan)>,
}

/// Contacts already found in this frame, by conductive set.
#[derive(Default)]
pub struct ContactCache {
    sets: Vec<Contacts>,
}

fn classify(scene: &Scene, atoms: &AtomFrame) -> Result<(Vec<u32>, Vec<bool>), ProcessError> {
    let conducts: Vec<bool> = scene
        .materials
        .iter()
        .map(|m| m.conductivity.is_some_and(|s| s > 0.0))
        .collect();
    let material: Vec<u32> = atoms
        .types
        .par_iter()
        .with_min_len(PAR_CHUNK)
        .map(|&t| scene.material_of_type(t).map_or(u32::MAX, |m| m as u32))
        .collect();
    if let Some(k) = material.iter().position(|&m| m == u32::MAX) {
        let t = atoms.types[k];
        return Err(frame_err(
            atoms,
            format!(
                "particle {} (line {}) has atom type {t}, which no [materials] table of {} lists",
                atoms.ids[k],
                atoms.data_line + k,
                scene.path.display()
            ),
        ));
    }
    Ok((material, conducts))
}

/// The cell and its periodic axes (`pp` boundary flags); orthogonal or triclinic.
fn periodic_cell(atoms: &AtomFrame) -> Result<PeriodicCell, ProcessError> {
    let b = &atoms.box_bounds;
    let periodic = [0, 1, 2].map(|k| b.flags.get(k).is_some_and(|f| f.starts_with('p')));
    let (lo, len, tilt) = b.cell();
    let cell = PeriodicCell {
        lo,
        len,
        tilt,
        periodic,
    };
    if cell.any() {
        cell.check_tilt()
            .map_err(|e| frame_err(atoms, e.to_string()))?;
    }
    Ok(cell)
}

/// Conductive–conductive contacts `(i, j, δ_sim)` from the pair dump or from geometry (nearest
/// images in a periodic box).
fn pair_contacts(
    scene: &Scene,
    atoms: &AtomFrame,
    is_conductive: &dyn Fn(usize) -> bool,
    conductive: &[u32],
    pairs: Option<&PairFrame>,
) -> Result<Vec<(u32, u32, f64)>, ProcessError> {
    // The cell once per frame.
    let cell = periodic_cell(atoms)?;
    let Some(p) = pairs else {
        let found = find_pairs_periodic(&atoms.pos, &atoms.radius, conductive, &cell)
            .map_err(|e| frame_err(atoms, e.to_string()))?;
        return Ok(found.into_iter().map(|c| (c.i, c.j, c.delta)).collect());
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
    let tol = scene.network.contact_mismatch_tolerance;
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
        let from_pos = cell.overlap(pb, pa, ra, rb);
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
        if !is_conductive(a) || !is_conductive(b) {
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
    is_conductive: &dyn Fn(usize) -> bool,
    conductive: &[u32],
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
            if !is_conductive(i) {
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
            conductive,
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

impl ContactCache {
    /// The contacts of `frame` for `scene`'s conductive set, finding them on first use, with
    /// the surface contacts of every surface `modes` name.
    fn get(
        &mut self,
        scene: &Scene,
        modes: &[Mode],
        frame: &ParsedFrame,
    ) -> Result<&Contacts, ProcessError> {
        let k = self.index(scene, modes, frame)?;
        Ok(&self.sets[k])
    }

    /// [`get`](Self::get), as an index into `sets`.
    fn index(
        &mut self,
        scene: &Scene,
        modes: &[Mode],
        frame: &ParsedFrame,
    ) -> Result<usize, ProcessError> {
        let atoms = &frame.atoms;
        let (material, conducts) = classify(scene, atoms)?;
        let tolerance = scene.network.contact_mismatch_tolerance;
        let pos = match self
            .sets
            .iter()
            .position(|c| c.conducts == conducts && c.tolerance == tolerance)
        {
            Some(p) => p,
            None => {
                let is_conductive = |k: usize| conducts[material[k] as usize];
                let conductive: Vec<u32> = (0..material.len() as u32)
                    .filter(|&k| is_conductive(k as usize))
                    .collect();
                let pairs = pair_contacts(
                    scene,
                    atoms,
                    &is_conductive,
                    &conductive,
                    frame.pairs.as_ref(),
                )?;
                self.sets.push(Contacts {
                    conducts: conducts.clone(),
                    tolerance,
                    material,
                    conductive,
                    pairs,
                    surfaces: Vec::new(),
                    plans: Vec::new(),
                });
                self.sets.len() - 1
            }
        };
        let set = &mut self.sets[pos];
        for m in modes {
            for name in [&m.cathode, &m.anode] {
                let surface = scene.surface(name)?;
                if set.surfaces.iter().any(|(s, _)| s == surface) {
                    continue;
                }
                let is_conductive = |k: usize| set.conducts[set.material[k] as usize];
                let found = surface_contacts(
                    surface,
                    atoms,
                    &is_conductive,
                    &set.conductive,
                    frame.walls.as_ref(),
                )?;
                set.surfaces.push((surface.clone(), found));
            }
        }
        Ok(pos)
    }
}

impl ContactCache {
    /// Conductive particles touching each surface `modes` name, for `scene`.
    pub fn surface_counts(
        &mut self,
        scene: &Scene,
        modes: &[Mode],
        frame: &ParsedFrame,
    ) -> Result<Vec<(String, usize)>, ProcessError> {
        let set = self.get(scene, modes, frame)?;
        Ok(set
            .surfaces
            .iter()
            .map(|(s, c)| (s.name.clone(), c.len()))
            .collect())
    }
}

fn attachments(
    scene: &Scene,
    surface: &Surface,
    atoms: &AtomFrame,
    contacts: &Contacts,
    sigma: &[f64],
    found: &[SurfaceContact],
    n_deep: &mut usize,
) -> Result<Vec<(u32, Attachment)>, ProcessError> {
    let mut out = Vec::with_capacity(found.len());
    for c in found {
        let i = c.i as usize;
        if scene.network.electrode_contact == ElectrodeContact::Ideal {
            out.push((c.i, Attachment::Ideal));
            continue;
        }
        let m = contacts.material[i] as usize;
        let delta = c.delta * scene.wall_correction(m, surface);
        if !delta.is_finite() {
            return Err(frame_err(
                atoms,
                format!(
                    "particle {}: wall contact with {:?} has no usable overlap",
                    atoms.ids[i], surface.name
                ),
            ));
        }
        let (r, s) = (atoms.radius[i], sigma[m]);
        let half = wall_half_resistance(r, s, delta, scene.network.deep_overlap).map_err(|e| {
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
            let ohm = with_interface_terms(
                h.ohm,
                scene.network.holm_constriction,
                s,
                f64::INFINITY,
                scene.wall_film(m, surface),
                || hertz_contact_radius(r, delta),
            );
            out.push((
                c.i,
                // A half-term too small to invert is an ideal contact for all purposes.
                if (1.0 / ohm).is_finite() {
                    Attachment::Conductance(1.0 / ohm)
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
pub(crate) fn step_time(timestep: u64, dt: f64) -> f64 {
    let per_second = 1.0 / dt;
    let rounded = per_second.round();
    if rounded >= 1.0 && (per_second - rounded).abs() <= 1e-9 * rounded {
        timestep as f64 / rounded
    } else {
        timestep as f64 * dt
    }
}

/// Contacts `(a, b, g)` between rows, conductance in S.
type Edges = Vec<(u32, u32, f64)>;

/// Conductances of the pair contacts of `contacts` under `scene` (S), with the number of
/// deep overlaps.
fn pair_conductances(
    scene: &Scene,
    atoms: &AtomFrame,
    contacts: &Contacts,
    sigma: &[f64],
) -> Result<(Edges, usize), ProcessError> {
    let nm = scene.materials.len();
    let mut factor = vec![1.0; nm * nm];
    let mut film = vec![0.0; nm * nm];
    for a in 0..nm {
        for b in 0..nm {
            factor[a * nm + b] = scene.pair_correction(a, b);
            film[a * nm + b] = scene.pair_film(a, b);
        }
    }
    let holm = scene.network.holm_constriction;
    // Contacts in chunks on the calling rayon pool; a chunk stops at its first bad contact,
    // and the first chunk in order with one reports it, so the error is the first in order.
    let chunk = |pairs: &[(u32, u32, f64)]| -> Result<(Edges, usize), ProcessError> {
        let mut n_deep = 0;
        let mut edges = Vec::with_capacity(pairs.len());
        for &(i, j, delta) in pairs {
            let (a, b) = (i as usize, j as usize);
            let (ma, mb) = (contacts.material[a] as usize, contacts.material[b] as usize);
            let delta = delta * factor[ma * nm + mb];
            let (ra, rb) = (atoms.radius[a], atoms.radius[b]);
            let res = pair_resistance(
                ra,
                rb,
                sigma[ma],
                sigma[mb],
                delta,
                scene.network.deep_overlap,
            )
            .map_err(|e| {
                frame_err(
                    atoms,
                    format!("contact {}–{}: {e}", atoms.ids[a], atoms.ids[b]),
                )
            })?;
            if let Some(r) = res {
                if r.deep {
                    n_deep += 1;
                }
                let ohm = with_interface_terms(
                    r.ohm,
                    holm,
                    sigma[ma],
                    sigma[mb],
                    film[ma * nm + mb],
                    || hertz_contact_radius(effective_radius(ra, rb), delta),
                );
                let g = 1.0 / ohm;
                if !g.is_finite() {
                    return Err(frame_err(
                        atoms,
                        format!(
                            "contact {}–{}: resistance {:e} Ω is too small to invert",
                            atoms.ids[a], atoms.ids[b], ohm
                        ),
                    ));
                }
                edges.push((i, j, g));
            }
        }
        Ok((edges, n_deep))
    };
    let parts: Vec<Result<(Edges, usize), ProcessError>> =
        contacts.pairs.par_chunks(PAR_CHUNK).map(chunk).collect();
    let mut edges = Edges::new();
    let mut n_deep = 0;
    for p in parts {
        let (e, d) = p?;
        if edges.is_empty() {
            edges = e;
        } else {
            edges.extend_from_slice(&e);
        }
        n_deep += d;
    }
    Ok((edges, n_deep))
}

/// Items per chunk of the per-contact and per-particle loops run on the rayon pool.
const PAR_CHUNK: usize = 8192;

/// Potentials of every particle from an unpruned reduction's solution.
fn field_of(
    net: &ContactNetwork,
    cfg: &FrameConfig<'_>,
    atoms: &AtomFrame,
) -> Result<Field, ProcessError> {
    let n = net.n_nodes;
    let mut potential_v = vec![f64::NAN; n];
    // Ideally attached particles sit at their electrode's potential.
    for (list, v) in [(&net.cathode, 1.0), (&net.anode, 0.0)] {
        for &(row, a) in list {
            if a == Attachment::Ideal {
                potential_v[row as usize] = v;
            }
        }
    }
    let (reduction, _) = net
        .reduce_with(false)
        .map_err(|e| frame_err(atoms, format!("contact network: {e}")))?;
    if !matches!(reduction, Reduction::Connected { .. }) {
        // Open: no particle is in a network, ideally attached ones included.
        potential_v.fill(f64::NAN);
    }
    if let Reduction::Connected { grounded, nodes } = reduction {
        let opts = SolveOptions {
            keep_potentials: true,
            ..cfg.solve
        };
        let sol = grounded
            .solve_with(&opts, cfg.cache)
            .map_err(|e| frame_err(atoms, format!("field solve failed: {e}")))?;
        if let Some(p) = sol.potentials {
            for (k, &row) in nodes.iter().enumerate() {
                potential_v[row as usize] = p[k];
            }
        }
    }
    let mut electrode_current_a = vec![0.0; n];
    for (list, v) in [(&net.cathode, 1.0), (&net.anode, 0.0)] {
        for &(row, a) in list {
            let p = potential_v[row as usize];
            if let Attachment::Conductance(g) = a
                && p.is_finite()
            {
                // Into the particle: g (V_electrode − V_particle).
                electrode_current_a[row as usize] += g * (v - p);
            }
        }
    }
    // An ideally attached particle's total intake from the electrodes is what leaves it
    // through its contacts (conservation at the particle; its potential is fixed).
    let mut ideal = vec![false; n];
    for &(row, a) in net.cathode.iter().chain(&net.anode) {
        if a == Attachment::Ideal {
            ideal[row as usize] = true;
            electrode_current_a[row as usize] = 0.0;
        }
    }
    for &(x, y, g) in &net.edges {
        let (x, y) = (x as usize, y as usize);
        let (px, py) = (potential_v[x], potential_v[y]);
        if px.is_finite() && py.is_finite() {
            if ideal[x] {
                electrode_current_a[x] += g * (px - py);
            }
            if ideal[y] {
                electrode_current_a[y] += g * (py - px);
            }
        }
    }
    let edges = net
        .edges
        .iter()
        .copied()
        .filter(|&(a, b, _)| {
            potential_v[a as usize].is_finite() && potential_v[b as usize].is_finite()
        })
        .collect();
    Ok(Field {
        potential_v,
        edges,
        electrode_current_a,
    })
}

/// Writes the system of one frame and mode into `dir` (`STEP_CATHODE-ANODE.mtx`, `…_rhs.mtx`).
fn export_matrix(
    dir: &std::path::Path,
    atoms: &AtomFrame,
    mode: &Mode,
    grounded: &rca_solver::GroundedNetwork,
) -> Result<(), ProcessError> {
    let stem = format!("{}_{}", atoms.timestep, mode.file_stem());
    let path = dir.join(format!("{stem}.mtx"));
    let rhs_path = dir.join(format!("{stem}_rhs.mtx"));
    let write = || -> std::io::Result<()> {
        let mut m = std::io::BufWriter::new(std::fs::File::create(&path)?);
        let mut r = std::io::BufWriter::new(std::fs::File::create(&rhs_path)?);
        grounded.write_matrix_market(&mut m, &mut r)?;
        use std::io::Write;
        m.flush()?;
        r.flush()
    };
    write().map_err(|e| frame_err(atoms, format!("{}: {e}", path.display())))
}

/// One mode of a frame, for [`solve_mode`].
struct ModeInput<'a> {
    /// Its index in the run's modes (the key of its reduction plan).
    k: usize,
    mode: &'a Mode,
    /// Pair contacts handled by the deep-overlap policy.
    pair_deep: usize,
    /// The plans made so far for this set of contacts.
    known: &'a [(usize, ReductionPlan)],
}

/// One mode of a frame: the electrodes attached to `net`, the network reduced (replaying a
/// known plan, or making one and adding it to `new_plans`), solved, and reported; `timings`
/// gets the stages' seconds.
#[allow(clippy::too_many_arguments)]
fn solve_mode(
    cfg: &FrameConfig<'_>,
    scene: &Scene,
    atoms: &AtomFrame,
    contacts: &Contacts,
    sigma: &[f64],
    m: &ModeInput,
    net: &mut ContactNetwork,
    timings: &mut Timings,
    new_plans: &mut Vec<(usize, ReductionPlan)>,
) -> Result<(ModeResult, Option<Field>), ProcessError> {
    let mode = m.mode;
    let t2 = Instant::now();
    let cathode = scene.surface(&mode.cathode)?;
    let anode = scene.surface(&mode.anode)?;
    let found = |surface: &Surface| {
        contacts
            .surfaces
            .iter()
            .find(|(s, _)| s == surface)
            .map(|(_, c)| c.as_slice())
            .unwrap_or_default()
    };
    let (cath, anod) = (found(cathode), found(anode));
    let mut n_deep = m.pair_deep;
    net.cathode = attachments(scene, cathode, atoms, contacts, sigma, cath, &mut n_deep)?;
    net.anode = attachments(scene, anode, atoms, contacts, sigma, anod, &mut n_deep)?;
    let t3 = Instant::now();
    timings.contacts_s += (t3 - t2).as_secs_f64();
    // The graph work is done once per mode and set of contacts; sweep values replay it.
    let known = m
        .known
        .iter()
        .find(|(k, p)| *k == m.k && p.matches(net, true));
    let reduced = match known {
        Some((_, plan)) => plan.apply(net),
        None => net.plan(true).and_then(|plan| {
            let r = plan.apply(net);
            new_plans.push((m.k, plan));
            r
        }),
    };
    let (reduction, stats) =
        reduced.map_err(|e| frame_err(atoms, format!("contact network: {e}")))?;
    let t4 = Instant::now();
    timings.graph_s += (t4 - t3).as_secs_f64();
    let mut row = ModeResult {
        resistance_ohm: Some(f64::INFINITY),
        resistance_full_ohm: Some(f64::INFINITY),
        connected: false,
        status: Status::Open,
        n_cathode: cath.len(),
        n_anode: anod.len(),
        n_network: stats.n_network,
        n_deep,
        solver: None,
        error_estimate: None,
        current_imbalance: None,
        residual: None,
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
            if let Some(dir) = cfg.export_matrix {
                export_matrix(dir, atoms, mode, &grounded)?;
            }
            let sol = grounded
                .solve_with(&cfg.solve, cfg.cache)
                .map_err(|e| frame_err(atoms, format!("solve failed: {e}")))?;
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
    let rep = scene.report_for(&mode.cathode, &mode.anode);
    row.resistance_full_ohm = row
        .resistance_ohm
        .map(|r| r * rep.series / (rep.parallel * rep.length_scale));
    // No field for a short (nothing to solve) or for potentials that missed the tolerance.
    let field = if cfg.fields && matches!(row.status, Status::Ok | Status::Open) {
        Some(field_of(net, cfg, atoms)?)
    } else {
        None
    };
    timings.solve_s += t4.elapsed().as_secs_f64();
    Ok((row, field))
}

/// Resistances of a parsed frame under `scene`, one per mode, with the modes' fields when
/// `cfg.fields` is set.
pub fn evaluate(
    cfg: &FrameConfig<'_>,
    scene: &Scene,
    modes: &[Mode],
    frame: &ParsedFrame,
    cache: &mut ContactCache,
) -> Result<(FrameResult, Vec<Option<Field>>), ProcessError> {
    let t1 = Instant::now();
    let atoms = &frame.atoms;
    let set = cache.index(scene, modes, frame)?;
    let contacts = &cache.sets[set];
    let sigma: Vec<f64> = scene
        .materials
        .iter()
        .map(|m| m.conductivity.unwrap_or(0.0))
        .collect();
    let (edges, pair_deep) = pair_conductances(scene, atoms, contacts, &sigma)?;
    let mut timings = Timings {
        parse_s: frame.parse_s,
        contacts_s: (Instant::now() - t1).as_secs_f64(),
        ..Timings::default()
    };
    let mut result = FrameResult {
        timestep: atoms.timestep,
        time_s: scene.dump.dt.map(|dt| step_time(atoms.timestep, dt)),
        n_particles: atoms.ids.len(),
        n_conductive: contacts.conductive.len(),
        n_contacts: edges.len(),
        modes: Vec::with_capacity(modes.len()),
        timings,
    };
    let mut fields = Vec::with_capacity(modes.len());
    let mut net = ContactNetwork {
        n_nodes: atoms.ids.len(),
        edges,
        cathode: Vec::new(),
        anode: Vec::new(),
    };
    let mut new_plans = Vec::new();
    for (k, mode) in modes.iter().enumerate() {
        let m = ModeInput {
            k,
            mode,
            pair_deep,
            known: &contacts.plans,
        };
        let (row, field) = solve_mode(
            cfg,
            scene,
            atoms,
            contacts,
            &sigma,
            &m,
            &mut net,
            &mut timings,
            &mut new_plans,
        )?;
        fields.push(field);
        result.modes.push(row);
    }
    result.timings = timings;
    cache.sets[set].plans.extend(new_plans);
    Ok((result, fields))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rca_model::interface::holm_constriction;

    const R: f64 = 0.01;
    const SIGMA: f64 = 5000.0;
    /// Overlaps of the column: bottom plane–A, A–B, B–top plane, m.
    const D_BOTTOM: f64 = 2e-4;
    const D_PAIR: f64 = 3e-4;
    const D_TOP: f64 = 1e-4;

    /// z of the top plane, m.
    const Z_TOP: f64 = (R - D_BOTTOM) + 2.0 * R - D_PAIR + R - D_TOP;

    /// The planes `bottom` (z = 0) and `top`, one conductive material of `sigma` S/m.
    fn scene_of(sigma: f64, extra: &str) -> Scene {
        Scene::parse(
            &format!(
                "[dump]\ndt = 1e-5\n\n[materials.coke]\ntypes = [1]\nconductivity = {sigma:?}\n\n[surfaces.bottom]\nplane = {{ point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}\n\n[surfaces.top]\nplane = {{ point = [0.0, 0.0, {Z_TOP:e}], normal = [0.0, 0.0, -1.0] }}\n{extra}\n"
            ),
            std::path::Path::new("t.toml"),
        )
        .expect("scene")
    }

    /// Two coke spheres stacked between the planes; `gap` (m) lifts the upper sphere (a
    /// positive gap opens the column). Returns the scene, the frame and the spheres' z (m).
    fn column(gap: f64, extra: &str) -> (Scene, ParsedFrame, [f64; 2]) {
        let za = R - D_BOTTOM;
        let zb = za + 2.0 * R - D_PAIR + gap;
        let scene = scene_of(SIGMA, extra);
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("atoms.liggghts");
        let text = format!(
            "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\nITEM: ATOMS id type x y z radius\n1 1 0 0 {za:.17e} {R:e}\n2 1 0 0 {zb:.17e} {R:e}\n"
        );
        std::fs::write(&path, text).expect("write");
        let raw = rca_dump::FrameReader::open(&path)
            .expect("open")
            .next()
            .expect("a frame")
            .expect("read");
        let radii = type_radii(&scene);
        let parsed = parse_frame(
            &config(&radii),
            &FrameInput {
                atoms: raw,
                pairs: None,
                walls: None,
            },
        )
        .expect("parse");
        (scene, parsed, [za, zb])
    }

    fn config(radii: &[(u32, Option<f64>, String)]) -> FrameConfig<'_> {
        FrameConfig {
            pair_layout: None,
            wall_layout: None,
            solve: SolveOptions::default(),
            cache: None,
            fields: false,
            type_radius: radii,
            periodic: [false; 3],
            export_matrix: None,
        }
    }

    fn modes(names: &[&str]) -> Vec<Mode> {
        names
            .iter()
            .map(|n| Mode::parse(n).expect("mode"))
            .collect()
    }

    fn run(scene: &Scene, frame: &ParsedFrame, names: &[&str]) -> FrameResult {
        let radii = type_radii(scene);
        let mut cache = ContactCache::default();
        evaluate(&config(&radii), scene, &modes(names), frame, &mut cache)
            .expect("evaluate")
            .0
    }

    /// The three resistors of the column, in series, from rca-model's terms.
    fn series_ohm(scene: &Scene, z: [f64; 2]) -> f64 {
        let policy = scene.network.deep_overlap;
        let d_pair = 2.0 * R - (z[1] - z[0]);
        let half = |d: f64| {
            wall_half_resistance(R, SIGMA, d, policy)
                .expect("term")
                .expect("touches")
                .ohm
        };
        let pair = pair_resistance(R, R, SIGMA, SIGMA, d_pair, policy)
            .expect("term")
            .expect("touches")
            .ohm;
        half(D_BOTTOM) + pair + half(D_TOP)
    }

    #[test]
    fn a_column_is_its_three_contacts_in_series() {
        let (scene, frame, z) = column(0.0, "");
        let r = run(&scene, &frame, &["bottom:top", "top:bottom"]);
        assert_eq!((r.n_particles, r.n_conductive, r.n_contacts), (2, 2, 1));
        let want = series_ohm(&scene, z);
        for m in &r.modes {
            assert_eq!(m.status, Status::Ok);
            assert!(m.connected);
            assert_eq!((m.n_cathode, m.n_anode, m.n_deep), (1, 1, 0));
            let got = m.resistance_ohm.expect("solved");
            assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
            // No report factors: the full-furnace value is the model's.
            assert_eq!(m.resistance_full_ohm, m.resistance_ohm);
        }
        assert_eq!(r.time_s, Some(step_time(100, 1e-5)));
    }

    #[test]
    fn a_gap_is_an_open_circuit_not_a_number() {
        let (scene, frame, _) = column(5e-4, "");
        let r = run(&scene, &frame, &["bottom:top"]);
        let m = &r.modes[0];
        assert_eq!(r.n_contacts, 0);
        assert_eq!(m.status, Status::Open);
        assert!(!m.connected);
        assert_eq!(m.resistance_ohm, Some(f64::INFINITY));
        assert_eq!((m.n_cathode, m.n_anode, m.n_network), (1, 1, 0));
        assert_eq!(m.residual, None);
    }

    #[test]
    fn report_factors_scale_the_full_furnace_value_per_mode() {
        let report = "[report]\nlength_scale = 2.0\nparallel = 3.0\nseries = 5.0\n";
        let (scene, frame, _) = column(0.0, report);
        // A mode's own factors apply in both directions (which surface is at 1 V does not
        // change the furnace's geometry).
        let own = format!("{report}\n[report.modes.\"top:bottom\"]\nparallel = 1.0\n");
        let (per_mode, _, _) = column(0.0, &own);
        for (scene, parallel) in [(&scene, 3.0), (&per_mode, 1.0)] {
            let r = run(scene, &frame, &["bottom:top", "top:bottom"]);
            for m in &r.modes {
                let model = m.resistance_ohm.expect("solved");
                assert_eq!(m.resistance_full_ohm, Some(model * 5.0 / (parallel * 2.0)));
            }
        }
    }

    #[test]
    fn holm_constriction_adds_one_term_per_contact() {
        let (plain, frame, z) = column(0.0, "");
        let (holm, _, _) = column(0.0, "[network]\nconstriction = \"holm\"\n");
        let base = run(&plain, &frame, &["bottom:top"]).modes[0]
            .resistance_ohm
            .expect("solved");
        let with = run(&holm, &frame, &["bottom:top"]).modes[0]
            .resistance_ohm
            .expect("solved");
        let d_pair = 2.0 * R - (z[1] - z[0]);
        let wall = |d: f64| holm_constriction(SIGMA, f64::INFINITY, hertz_contact_radius(R, d));
        let pair = holm_constriction(
            SIGMA,
            SIGMA,
            hertz_contact_radius(effective_radius(R, R), d_pair),
        );
        let want = base + wall(D_BOTTOM) + pair + wall(D_TOP);
        assert!((with - want).abs() <= 1e-12 * want, "{with} vs {want}");
    }

    #[test]
    fn sweep_values_replay_the_graph_work_and_scale_with_conductivity() {
        let (scene, frame, _) = column(0.0, "");
        let twice = scene_of(2.0 * SIGMA, "");
        let radii = type_radii(&scene);
        let cfg = config(&radii);
        let ms = modes(&["bottom:top", "top:bottom"]);
        let mut cache = ContactCache::default();
        let one = evaluate(&cfg, &scene, &ms, &frame, &mut cache)
            .expect("one")
            .0;
        let two = evaluate(&cfg, &twice, &ms, &frame, &mut cache)
            .expect("two")
            .0;
        // One set of contacts (the same conductive materials), one plan per mode, replayed.
        assert_eq!(cache.sets.len(), 1);
        let keys: Vec<usize> = cache.sets[0].plans.iter().map(|(k, _)| *k).collect();
        assert_eq!(keys, [0, 1]);
        assert_eq!(one.modes[1].resistance_ohm, one.modes[0].resistance_ohm);
        let (a, b) = (
            one.modes[0].resistance_ohm.expect("solved"),
            two.modes[0].resistance_ohm.expect("solved"),
        );
        assert!((a / b - 2.0).abs() <= 1e-13, "{a} / {b}");
    }

    #[test]
    fn step_times_are_exact_where_they_can_be() {
        assert_eq!(step_time(87500, 1.6e-4), 14.0);
        assert_eq!(step_time(50000, 2e-5), 1.0);
        assert_eq!(step_time(3, 0.3), 3.0 * 0.3);
        assert_eq!(step_time(0, 1e-5), 0.0);
    }
}
