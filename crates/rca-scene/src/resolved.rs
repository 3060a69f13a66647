//! The validated scene: materials by atom type, surfaces, dumps, network options (including
//! `constriction` and `[network.films]`), `[report]` and its modes, and the modulus factors.
//!
//! Validation covers the combinations the pipeline relies on, each refused with the key it is
//! about: the DEM's Young's modulus and Poisson ratio given together, a material's real moduli
//! only with the DEM's, `dump.*_keywords` only with the matching `dump.*_contacts`, and a
//! surface given only by a mesh index only with `dump.wall_contacts`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rca_model::{DeepOverlapPolicy, ElasticProps, overlap_correction_factor};

use crate::file::{
    RawDump, RawElastic, RawMaterial, RawNetwork, RawReport, RawScene, RawSurface, SceneError,
};
use crate::geometry::Geometry;

/// Which files hold which dumps (`[dump]`).
#[derive(Clone, Debug, PartialEq)]
pub struct DumpSpec {
    /// Seconds per DEM step; `None` leaves `time_s` empty.
    pub dt: Option<f64>,
    /// Globs of atom dumps, relative to the dump directory; `None` = sniff every file.
    pub atoms: Option<Vec<String>>,
    /// Globs of `compute pair/gran/local` dumps.
    pub pair_contacts: Option<Vec<String>>,
    /// Keywords given to that compute (default: LIGGGHTS' own default set).
    pub pair_keywords: Option<Vec<String>>,
    /// Globs of `compute wall/gran/local` dumps.
    pub wall_contacts: Option<Vec<String>>,
    /// Keywords given to that compute.
    pub wall_keywords: Option<Vec<String>>,
    /// Periodic axes for atom files that do not say (VTK): `[x, y, z]`.
    pub periodic: [bool; 3],
}

/// A material (`[materials.NAME]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Table name.
    pub name: String,
    /// LIGGGHTS atom types.
    pub types: Vec<u32>,
    /// Electrical conductivity in S/m; `None` = insulator.
    pub conductivity: Option<f64>,
    /// Particle radius in m, for atom dumps without a radius column (`dump atom`); `None` =
    /// the dump must give it.
    pub radius: Option<f64>,
    /// Moduli the DEM used, if known.
    pub sim: Option<ElasticProps>,
    /// Real moduli (default: the DEM's, i.e. no correction).
    pub real: Option<ElasticProps>,
}

/// A surface (`[surfaces.NAME]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Table name.
    pub name: String,
    /// Analytic shape, if given.
    pub geometry: Option<Geometry>,
    /// Mesh index in the wall contact dump, if given.
    pub mesh: Option<u32>,
    /// Moduli of the wall in the DEM, if known.
    pub sim: Option<ElasticProps>,
    /// Real moduli of the wall (default: the DEM's).
    pub real: Option<ElasticProps>,
}

/// Factors turning the model's resistance into a full-furnace value (`[report]`):
/// `resistance_full = resistance · series / (parallel · length_scale)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    /// Full size over model size (a similar body's resistance scales as 1/L). Default 1.
    pub length_scale: f64,
    /// Identical model paths in parallel in the full furnace. Default 1.
    pub parallel: f64,
    /// Paths in series in the full furnace. Default 1.
    pub series: f64,
}

/// How particle–electrode contacts conduct (`[network] electrode_contact`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElectrodeContact {
    /// The particle's half-term against a flat wall (docs/model.md §3.5). Default.
    HalfTerm,
    /// The particle is at the electrode's potential.
    Ideal,
}

/// Network options (`[network]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetworkSpec {
    /// Electrode contact model.
    pub electrode_contact: ElectrodeContact,
    /// Deep-overlap policy for pair and wall contacts.
    pub deep_overlap: DeepOverlapPolicy,
    /// Largest allowed disagreement between a pair dump's `delta` and the overlap from the
    /// atom positions, as a fraction of the smaller radius. Default 1e-3.
    pub contact_mismatch_tolerance: f64,
    /// Add Holm's constriction resistance to every contact (`constriction = "holm"`; default
    /// `"none"`, as in the papers).
    pub holm_constriction: bool,
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file it was read from.
    pub path: PathBuf,
    /// `[dump]`.
    pub dump: DumpSpec,
    /// `[materials.*]`, in name order.
    pub materials: Vec<Material>,
    /// `[surfaces.*]` by name.
    pub surfaces: BTreeMap<String, Surface>,
    /// `[report]`: the default factors.
    pub report: Report,
    /// `[report.modes."CATHODE:ANODE"]`: factors for one conduction mode, keys not given
    /// there taken from `[report]`.
    pub report_modes: BTreeMap<(String, String), Report>,
    /// `[network]`.
    pub network: NetworkSpec,
    /// `[network.films]`: areal film resistivity in Ω·m² of each contact kind that has one —
    /// `(material, material)` pairs (both orders) and `(material, surface)`.
    films: BTreeMap<(String, String), f64>,
    type_material: BTreeMap<u32, usize>,
    /// `type_material` as a table for the small type numbers LIGGGHTS uses (looked up once
    /// per particle per frame); `u32::MAX` = no material.
    type_table: Vec<u32>,
}

fn positive(path: &Path, key: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::Invalid {
            path: path.to_path_buf(),
            message: format!("{key} must be a positive number, got {v}"),
        })
    }
}

fn poisson(path: &Path, key: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() && v > -1.0 && v < 0.5 {
        Ok(v)
    } else {
        Err(SceneError::Invalid {
            path: path.to_path_buf(),
            message: format!("{key} must be in (-1, 0.5), got {v}"),
        })
    }
}

/// Builds (sim, real) elastic props for a material or surface table.
fn elastic(
    path: &Path,
    table: &str,
    global: &RawElastic,
    sim_y: Option<f64>,
    sim_nu: Option<f64>,
    y: Option<f64>,
    nu: Option<f64>,
) -> Result<(Option<ElasticProps>, Option<ElasticProps>), SceneError> {
    let sim_y = sim_y.or(global.youngs_modulus);
    let sim_nu = sim_nu.or(global.poisson_ratio);
    let invalid = |message: String| SceneError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    let sim = match (sim_y, sim_nu) {
        (Some(y), Some(nu)) => Some(ElasticProps {
            youngs_modulus: positive(path, &format!("{table}: DEM youngs_modulus"), y)?,
            poisson_ratio: poisson(path, &format!("{table}: DEM poisson_ratio"), nu)?,
        }),
        (Some(_), None) => {
            return Err(invalid(format!(
                "{table}: the DEM's youngs_modulus is known but not its poisson_ratio; set [simulation] poisson_ratio or {table}.sim_poisson_ratio"
            )));
        }
        (None, Some(_)) => {
            return Err(invalid(format!(
                "{table}: the DEM's poisson_ratio is given without its youngs_modulus; set [simulation] youngs_modulus or {table}.sim_youngs_modulus"
            )));
        }
        (None, None) => None,
    };
    let real = match y.or(nu.and(sim.map(|s| s.youngs_modulus))) {
        None if nu.is_some() => {
            return Err(invalid(format!(
                "{table}: poisson_ratio (the real value) needs the DEM's moduli too: set [simulation] youngs_modulus and poisson_ratio"
            )));
        }
        None => None,
        Some(y) => {
            let Some(sim) = sim else {
                return Err(SceneError::Invalid {
                    path: path.to_path_buf(),
                    message: format!(
                        "{table}: youngs_modulus (the real value) needs the value the DEM used, to correct overlaps: set [simulation] youngs_modulus or {table}.sim_youngs_modulus"
                    ),
                });
            };
            Some(ElasticProps {
                youngs_modulus: positive(path, &format!("{table}.youngs_modulus"), y)?,
                poisson_ratio: poisson(
                    path,
                    &format!("{table}.poisson_ratio"),
                    nu.unwrap_or(sim.poisson_ratio),
                )?,
            })
        }
    };
    Ok((sim, real))
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Scene::parse(&text, path)
    }

    /// Parses and validates scene text; `path` is for messages.
    ///
    /// The sections are checked in this order, which decides the error reported when
    /// several apply: `dump.dt`, materials, surfaces, mesh indices, report, report modes,
    /// network (films included), the rest of `[dump]`.
    pub fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
        let raw: RawScene = toml::from_str(text).map_err(|e| SceneError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().replace('\n', "\n  "),
        })?;
        if let Some(dt) = raw.dump.dt {
            positive(path, "dump.dt", dt)?;
        }
        let (materials, type_material) = parse_materials(path, &raw)?;
        let surfaces = parse_surfaces(path, &raw)?;
        check_meshes_unique(path, &surfaces)?;
        let report = parse_report(path, &raw.report)?;
        let report_modes = parse_report_modes(path, &raw.report, report, &surfaces)?;
        let (network, films) = parse_network(path, &raw.network, &raw.materials, &surfaces)?;
        let dump = parse_dump(path, raw.dump, &surfaces)?;
        Ok(Scene {
            path: path.to_path_buf(),
            dump,
            materials,
            surfaces,
            report,
            report_modes,
            network,
            films,
            type_table: type_table(&type_material),
            type_material,
        })
    }

    /// The report factors for the mode `cathode → anode`.
    pub fn report_for(&self, cathode: &str, anode: &str) -> Report {
        // A mode's factors do not depend on which surface is at the higher potential.
        let key = |a: &str, b: &str| (a.to_string(), b.to_string());
        self.report_modes
            .get(&key(cathode, anode))
            .or_else(|| self.report_modes.get(&key(anode, cathode)))
            .copied()
            .unwrap_or(self.report)
    }

    /// Film resistivity in Ω·m² between materials `a` and `b` (indices into
    /// [`Scene::materials`]), 0 when `[network.films]` gives none.
    pub fn pair_film(&self, a: usize, b: usize) -> f64 {
        let key = (
            self.materials[a].name.clone(),
            self.materials[b].name.clone(),
        );
        self.films.get(&key).copied().unwrap_or(0.0)
    }

    /// Film resistivity in Ω·m² between material `m` and `surface`, 0 when none is given.
    pub fn wall_film(&self, m: usize, surface: &Surface) -> f64 {
        let key = (self.materials[m].name.clone(), surface.name.clone());
        self.films.get(&key).copied().unwrap_or(0.0)
    }

    /// Index into [`Scene::materials`] of an atom type.
    pub fn material_of_type(&self, t: u32) -> Option<usize> {
        match self.type_table.get(t as usize) {
            Some(&m) if m != u32::MAX => Some(m as usize),
            Some(_) => None,
            None if t < 4096 => None,
            None => self.type_material.get(&t).copied(),
        }
    }

    /// The surface called `name`, or [`SceneError::UnknownSurface`] listing the scene's
    /// surfaces.
    pub fn surface(&self, name: &str) -> Result<&Surface, SceneError> {
        self.surfaces
            .get(name)
            .ok_or_else(|| SceneError::UnknownSurface {
                path: self.path.clone(),
                name: name.to_string(),
                known: self.surfaces.keys().cloned().collect(),
            })
    }

    /// Overlap correction factor `(Y*_sim / Y*_real)^{2/3}` for a contact between materials
    /// `a` and `b` (indices into [`Scene::materials`]); 1 when the DEM moduli are unknown.
    pub fn pair_correction(&self, a: usize, b: usize) -> f64 {
        let (ma, mb) = (&self.materials[a], &self.materials[b]);
        match (ma.sim, mb.sim) {
            (Some(sa), Some(sb)) => {
                overlap_correction_factor(sa, sb, ma.real.unwrap_or(sa), mb.real.unwrap_or(sb))
            }
            _ => 1.0,
        }
    }

    /// Overlap correction factor for material `m` against `surface` (docs/model.md §2, the wall
    /// with its own moduli); 1 when a DEM modulus is unknown.
    pub fn wall_correction(&self, m: usize, surface: &Surface) -> f64 {
        let mat = &self.materials[m];
        match (mat.sim, surface.sim) {
            (Some(sa), Some(sw)) => overlap_correction_factor(
                sa,
                sw,
                mat.real.unwrap_or(sa),
                surface.real.unwrap_or(sw),
            ),
            _ => 1.0,
        }
    }
}

/// A [`SceneError::Invalid`] about the file `path`.
fn invalid(path: &Path, message: String) -> SceneError {
    SceneError::Invalid {
        path: path.to_path_buf(),
        message,
    }
}

/// Film resistivities in Ω·m² by contact kind, as [`Scene`] keeps them.
type Films = BTreeMap<(String, String), f64>;

/// `[materials.*]` in name order, and the index into them of each atom type. A type may
/// belong to one material only.
fn parse_materials(
    path: &Path,
    raw: &RawScene,
) -> Result<(Vec<Material>, BTreeMap<u32, usize>), SceneError> {
    let mut materials = Vec::new();
    let mut type_material = BTreeMap::new();
    for (name, m) in &raw.materials {
        let table = format!("materials.{name}");
        if m.types.is_empty() {
            return Err(invalid(
                path,
                format!("{table}.types is empty; list the LIGGGHTS atom types of this material"),
            ));
        }
        for &t in &m.types {
            if let Some(&other) = type_material.get(&t) {
                let other: &Material = &materials[other];
                return Err(invalid(
                    path,
                    format!(
                        "atom type {t} is in both materials.{} and {table}",
                        other.name
                    ),
                ));
            }
            type_material.insert(t, materials.len());
        }
        materials.push(parse_material(path, &table, name, m, &raw.simulation)?);
    }
    Ok((materials, type_material))
}

/// One material table (`table` = `materials.NAME`), its atom types already checked:
/// conductivity in S/m, moduli in Pa (`simulation` = `[simulation]`, the DEM's defaults),
/// radius in m.
fn parse_material(
    path: &Path,
    table: &str,
    name: &str,
    m: &RawMaterial,
    simulation: &RawElastic,
) -> Result<Material, SceneError> {
    let conductivity = m
        .conductivity
        .map(|s| positive(path, &format!("{table}.conductivity"), s))
        .transpose()?;
    let (sim, real) = elastic(
        path,
        table,
        simulation,
        m.sim_youngs_modulus,
        m.sim_poisson_ratio,
        m.youngs_modulus,
        m.poisson_ratio,
    )?;
    let radius = m
        .radius
        .map(|r| positive(path, &format!("{table}.radius"), r))
        .transpose()?;
    Ok(Material {
        name: name.to_string(),
        types: m.types.clone(),
        conductivity,
        radius,
        sim,
        real,
    })
}

/// `[surfaces.*]` by name: shape, mesh index and moduli (Pa) of each.
fn parse_surfaces(path: &Path, raw: &RawScene) -> Result<BTreeMap<String, Surface>, SceneError> {
    let mut surfaces = BTreeMap::new();
    for (name, s) in &raw.surfaces {
        let table = format!("surfaces.{name}");
        let geometry = surface_geometry(path, &table, s)?;
        let (sim, real) = elastic(
            path,
            &table,
            &raw.simulation,
            s.sim_youngs_modulus,
            s.sim_poisson_ratio,
            s.youngs_modulus,
            s.poisson_ratio,
        )?;
        surfaces.insert(
            name.clone(),
            Surface {
                name: name.clone(),
                geometry,
                mesh: s.mesh,
                sim,
                real,
            },
        );
    }
    Ok(surfaces)
}

/// The analytic shape of a surface table (`table` = `surfaces.NAME`), checked, or `None`
/// for a surface given only by a mesh index. At most one shape, and a shape or a mesh.
fn surface_geometry(
    path: &Path,
    table: &str,
    s: &RawSurface,
) -> Result<Option<Geometry>, SceneError> {
    let shapes: Vec<Geometry> = [
        s.plane.map(Geometry::Plane),
        s.electrode.map(Geometry::Electrode),
        s.cylinder.map(Geometry::Cylinder),
    ]
    .into_iter()
    .flatten()
    .collect();
    if shapes.len() > 1 {
        return Err(invalid(
            path,
            format!(
                "{table} has {} shapes; give one of plane, electrode, cylinder",
                shapes.len()
            ),
        ));
    }
    if shapes.is_empty() && s.mesh.is_none() {
        return Err(invalid(
            path,
            format!("{table} needs a shape (plane, electrode or cylinder) or a mesh index"),
        ));
    }
    shapes
        .first()
        .map(|&g| checked_shape(path, table, g))
        .transpose()
}

/// A shape with finite numbers and positive radii (m); a plane's normal is made unit.
fn checked_shape(path: &Path, table: &str, shape: Geometry) -> Result<Geometry, SceneError> {
    match shape {
        Geometry::Plane(mut p) => {
            let n = (p.normal[0].powi(2) + p.normal[1].powi(2) + p.normal[2].powi(2)).sqrt();
            if !(n.is_finite() && n > 0.0) || p.point.iter().any(|v| !v.is_finite()) {
                return Err(invalid(
                    path,
                    format!("{table}.plane needs a finite point and a non-zero normal"),
                ));
            }
            p.normal = p.normal.map(|c| c / n);
            Ok(Geometry::Plane(p))
        }
        Geometry::Electrode(e) => {
            positive(path, &format!("{table}.electrode.radius"), e.radius)?;
            if !(e.tip_z.is_finite() && e.axis.iter().all(|v| v.is_finite())) {
                return Err(invalid(
                    path,
                    format!("{table}.electrode needs finite axis and tip_z"),
                ));
            }
            Ok(Geometry::Electrode(e))
        }
        Geometry::Cylinder(c) => {
            positive(path, &format!("{table}.cylinder.radius"), c.radius)?;
            if !c.axis.iter().all(|v| v.is_finite()) {
                return Err(invalid(
                    path,
                    format!("{table}.cylinder needs a finite axis"),
                ));
            }
            Ok(Geometry::Cylinder(c))
        }
    }
}

/// Refuses a mesh index claimed by two surfaces (the second in name order is named last).
fn check_meshes_unique(
    path: &Path,
    surfaces: &BTreeMap<String, Surface>,
) -> Result<(), SceneError> {
    let mut meshes = BTreeMap::new();
    for s in surfaces.values() {
        if let Some(m) = s.mesh
            && let Some(other) = meshes.insert(m, s.name.clone())
        {
            return Err(invalid(
                path,
                format!(
                    "mesh {m} is claimed by both surfaces.{other} and surfaces.{}",
                    s.name
                ),
            ));
        }
    }
    Ok(())
}

/// `[report]`: the default full-furnace factors.
fn parse_report(path: &Path, r: &RawReport) -> Result<Report, SceneError> {
    Ok(Report {
        length_scale: positive(path, "report.length_scale", r.length_scale)?,
        parallel: positive(path, "report.parallel", r.parallel)?,
        series: positive(path, "report.series", r.series)?,
    })
}

/// `[report.modes."CATHODE:ANODE"]` by `(cathode, anode)`: each names two surfaces of the
/// scene, and keys it does not give are taken from `report`.
fn parse_report_modes(
    path: &Path,
    r: &RawReport,
    report: Report,
    surfaces: &BTreeMap<String, Surface>,
) -> Result<BTreeMap<(String, String), Report>, SceneError> {
    let mut report_modes = BTreeMap::new();
    for (key, m) in &r.modes {
        let mode = crate::Mode::parse(key)
            .map_err(|e| invalid(path, format!("report.modes.{key:?}: {e}")))?;
        let (c, a) = (mode.cathode.as_str(), mode.anode.as_str());
        for s in [c, a] {
            if !surfaces.contains_key(s) {
                return Err(invalid(
                    path,
                    format!("report.modes.{key:?}: no surface named {s:?}"),
                ));
            }
        }
        if c == a {
            let e = SceneError::SameSurface(c.to_string());
            return Err(invalid(path, format!("report.modes.{key:?}: {e}")));
        }
        let table = format!("report.modes.{key:?}");
        let get = |v: Option<f64>, d: f64, k: &str| {
            positive(path, &format!("{table}.{k}"), v.unwrap_or(d))
        };
        report_modes.insert(
            (c.to_string(), a.to_string()),
            Report {
                length_scale: get(m.length_scale, report.length_scale, "length_scale")?,
                parallel: get(m.parallel, report.parallel, "parallel")?,
                series: get(m.series, report.series, "series")?,
            },
        );
    }
    Ok(report_modes)
}

/// `[network]`: the contact options, then `[network.films]` (checked before
/// `contact_mismatch_tolerance`), against the scene's `materials` and `surfaces`.
fn parse_network(
    path: &Path,
    n: &RawNetwork,
    materials: &BTreeMap<String, RawMaterial>,
    surfaces: &BTreeMap<String, Surface>,
) -> Result<(NetworkSpec, Films), SceneError> {
    let electrode_contact = match n.electrode_contact.as_deref() {
        None | Some("half") | Some("half_term") => ElectrodeContact::HalfTerm,
        Some("ideal") => ElectrodeContact::Ideal,
        Some(o) => {
            return Err(invalid(
                path,
                format!("network.electrode_contact = {o:?}; expected \"half\" or \"ideal\""),
            ));
        }
    };
    let deep_overlap = match n.deep_overlap.as_deref() {
        None | Some("clamp") => DeepOverlapPolicy::Clamp,
        Some("reject") => DeepOverlapPolicy::Reject,
        Some(o) => {
            return Err(invalid(
                path,
                format!("network.deep_overlap = {o:?}; expected \"clamp\" or \"reject\""),
            ));
        }
    };
    let holm_constriction = match n.constriction.as_deref() {
        None | Some("none") => false,
        Some("holm") => true,
        Some(o) => {
            return Err(invalid(
                path,
                format!("network.constriction = {o:?}; expected \"none\" or \"holm\""),
            ));
        }
    };
    let films = parse_films(path, &n.films, materials, surfaces)?;
    let tol = n.contact_mismatch_tolerance.unwrap_or(1e-3);
    positive(path, "network.contact_mismatch_tolerance", tol)?;
    let network = NetworkSpec {
        electrode_contact,
        deep_overlap,
        contact_mismatch_tolerance: tol,
        holm_constriction,
    };
    Ok((network, films))
}

/// `[network.films]`: each `"MATERIAL:MATERIAL"` or `"MATERIAL:SURFACE"` with its areal
/// resistivity in Ω·m² (≥ 0), stored under both orders of the pair; a pair given twice
/// (in either order) is refused.
fn parse_films(
    path: &Path,
    raw_films: &BTreeMap<String, f64>,
    materials: &BTreeMap<String, RawMaterial>,
    surfaces: &BTreeMap<String, Surface>,
) -> Result<Films, SceneError> {
    let mut films = BTreeMap::new();
    for (key, &rho) in raw_films {
        let table = format!("network.films.{key:?}");
        let Some((a, b)) = key.split_once(':') else {
            return Err(invalid(
                path,
                format!("{table}: name a film as \"MATERIAL:MATERIAL\" or \"MATERIAL:SURFACE\""),
            ));
        };
        let is_material = |n: &str| materials.contains_key(n);
        if !is_material(a) {
            return Err(invalid(path, format!("{table}: no material named {a:?}")));
        }
        if !is_material(b) && !surfaces.contains_key(b) {
            return Err(invalid(
                path,
                format!("{table}: no material or surface named {b:?}"),
            ));
        }
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(invalid(
                path,
                format!("{table} must be a film resistivity ≥ 0 in Ω·m², got {rho}"),
            ));
        }
        for k in [
            (a.to_string(), b.to_string()),
            (b.to_string(), a.to_string()),
        ] {
            if films.insert(k, rho).is_some() && a != b {
                return Err(invalid(
                    path,
                    format!("{table}: the film between {a} and {b} is given twice"),
                ));
            }
        }
    }
    Ok(films)
}

/// `[dump]` (its `dt` is checked first, in [`Scene::parse`]): periodic axes, keywords only
/// with their contact files, and the wall contact dump whenever a surface has no shape.
fn parse_dump(
    path: &Path,
    d: RawDump,
    surfaces: &BTreeMap<String, Surface>,
) -> Result<DumpSpec, SceneError> {
    let periodic = periodic_axes(path, d.periodic.as_deref())?;
    for (kw, files, name) in [
        (&d.pair_keywords, &d.pair_contacts, "pair"),
        (&d.wall_keywords, &d.wall_contacts, "wall"),
    ] {
        if kw.is_some() && files.is_none() {
            return Err(invalid(
                path,
                format!(
                    "dump.{name}_keywords is given but dump.{name}_contacts is not; name the {name} contact dump files or remove the keywords"
                ),
            ));
        }
    }
    if d.wall_contacts.is_none()
        && let Some(s) = surfaces.values().find(|s| s.geometry.is_none())
    {
        return Err(invalid(
            path,
            format!(
                "surfaces.{} is given only by a mesh index, so it needs the wall contact dump: set dump.wall_contacts (or give the surface a shape)",
                s.name
            ),
        ));
    }
    Ok(DumpSpec {
        dt: d.dt,
        atoms: d.atoms,
        pair_contacts: d.pair_contacts,
        pair_keywords: d.pair_keywords,
        wall_contacts: d.wall_contacts,
        wall_keywords: d.wall_keywords,
        periodic,
    })
}

/// `dump.periodic` as `[x, y, z]` flags; no list = none periodic.
fn periodic_axes(path: &Path, axes: Option<&[String]>) -> Result<[bool; 3], SceneError> {
    let mut periodic = [false; 3];
    for a in axes.into_iter().flatten() {
        match a.as_str() {
            "x" => periodic[0] = true,
            "y" => periodic[1] = true,
            "z" => periodic[2] = true,
            other => {
                return Err(invalid(
                    path,
                    format!(
                        "dump.periodic: unknown axis {other:?}; give some of \"x\", \"y\", \"z\""
                    ),
                ));
            }
        }
    }
    Ok(periodic)
}

/// [`Scene`]'s `type_table`: the material index of each atom type below 4096, `u32::MAX`
/// for a type of no material; as long as the largest such type needs.
fn type_table(type_material: &BTreeMap<u32, usize>) -> Vec<u32> {
    let max = type_material.keys().copied().filter(|&t| t < 4096).max();
    let mut table = vec![u32::MAX; max.map_or(0, |m| m as usize + 1)];
    for (&t, &m) in type_material.range(..4096) {
        table[t as usize] = m as u32;
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    const ISSUE_EXAMPLE: &str = r#"
[dump]
dt = 2e-5
atoms = ["dump*.liggghts"]
pair_contacts = ["pairs*.local"]
pair_keywords = ["pos", "id", "force", "contactArea", "delta"]
wall_contacts = ["walls*.local"]
wall_keywords = ["pos", "id", "force", "contactArea", "delta"]

[simulation]
youngs_modulus = 5e6
poisson_ratio = 0.25

[materials.reductant]
types = [1]
conductivity = 5000.0
youngs_modulus = 400e6
poisson_ratio = 0.25

[materials.ore]
types = [2]

[surfaces.electrode]
electrode = { axis = [2.25, 0.0], tip_z = 0.75, radius = 0.75 }
mesh = 1

[surfaces.base]
plane = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }

[report]
length_scale = 2.0
parallel = 2
series = 2
"#;

    fn parse(t: &str) -> Result<Scene, SceneError> {
        Scene::parse(t, Path::new("scene.toml"))
    }

    #[test]
    fn issue_example_parses() {
        let s = parse(ISSUE_EXAMPLE).unwrap();
        assert_eq!(s.dump.dt, Some(2e-5));
        assert_eq!(s.materials.len(), 2);
        let red = s.material_of_type(1).unwrap();
        let ore = s.material_of_type(2).unwrap();
        assert_eq!(s.materials[red].conductivity, Some(5000.0));
        assert_eq!(s.materials[ore].conductivity, None);
        assert!((s.pair_correction(red, red) - 0.0539).abs() < 5e-5);
        assert_eq!(s.pair_correction(ore, ore), 1.0);
        // The pairwise Y* mixes reductant (400 MPa) and ore (DEM value, 5 MPa).
        let mixed = s.pair_correction(red, ore);
        let expect = ((1.0 + 5.0f64 / 400.0) / 2.0).powf(2.0 / 3.0);
        assert!((mixed - expect).abs() < 1e-14, "{mixed} vs {expect}");
        assert_eq!(
            s.report,
            Report {
                length_scale: 2.0,
                parallel: 2.0,
                series: 2.0
            }
        );
        assert!(s.surface("electrode").unwrap().mesh == Some(1));
        assert!(
            s.surface("bath")
                .unwrap_err()
                .to_string()
                .contains("defines base, electrode")
        );
    }

    #[test]
    fn misspelt_keys_are_rejected_with_the_expected_ones() {
        let e = parse(&ISSUE_EXAMPLE.replace("conductivity = 5000.0", "condutivity = 5000.0"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown field `condutivity`")
                && e.contains("`conductivity`")
                && e.contains("line 16"),
            "{e}"
        );
        let e = parse("[dumps]\ndt = 1\n").unwrap_err().to_string();
        assert!(e.contains("unknown field `dumps`"), "{e}");
    }

    #[test]
    fn report_modes_are_parsed_as_the_command_line_parses_modes() {
        // One parser (`Mode::parse`): `a:b:c` is refused here as for `--pair`.
        let surfaces = "[surfaces.a]\nplane = { point = [0,0,0], normal = [0,0,1] }\n[surfaces.b]\nplane = { point = [0,0,1], normal = [0,0,-1] }\n";
        let ok = parse(&format!("{surfaces}[report.modes.\"a:b\"]\nparallel = 2\n")).unwrap();
        assert_eq!(ok.report_modes.len(), 1);
        for bad in ["a:b:c", "a", ":b"] {
            let e = parse(&format!(
                "{surfaces}[report.modes.\"{bad}\"]\nparallel = 2\n"
            ))
            .unwrap_err()
            .to_string();
            assert!(e.contains("CATHODE:ANODE"), "{bad}: {e}");
        }
        // A mode from a surface to itself is refused here as by `check_modes`.
        let e = parse(&format!("{surfaces}[report.modes.\"a:a\"]\nparallel = 2\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with("report.modes.\"a:a\": cathode and anode are both \"a\"; name two different surfaces"),
            "{e}"
        );
    }

    #[test]
    fn invalid_values() {
        let e = parse("[materials.a]\ntypes = [1]\nyoungs_modulus = 1e9\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs the value the DEM used"), "{e}");
        let e = parse("[materials.a]\ntypes = [1]\n[materials.b]\ntypes = [1]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("atom type 1 is in both"), "{e}");
        let e = parse("[surfaces.s]\nplane = { point = [0,0,0], normal = [0,0,0] }\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("non-zero normal"), "{e}");
        let e = parse("[materials.a]\ntypes = [1]\nconductivity = -1.0\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("materials.a.conductivity must be a positive number"),
            "{e}"
        );
        let e = parse("[surfaces.s]\nmesh = 2\n").unwrap_err().to_string();
        assert!(e.contains("needs the wall contact dump"), "{e}");
        let e = parse("[dump]\npair_keywords = [\"id\"]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("pair_contacts is not"), "{e}");
        let e = parse("[simulation]\nyoungs_modulus = 5e6\n[materials.a]\ntypes = [1]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not its poisson_ratio"), "{e}");
        let e = parse("[materials.a]\ntypes = [1]\npoisson_ratio = 0.3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs the DEM's moduli"), "{e}");
        // A real Poisson ratio alone changes Y* (the real Young's modulus is the DEM's).
        let s = parse("[simulation]\nyoungs_modulus = 5e6\npoisson_ratio = 0.25\n[materials.a]\ntypes = [1]\npoisson_ratio = 0.45\n").unwrap();
        let expect = ((1.0f64 - 0.45 * 0.45) / (1.0 - 0.0625)).powf(2.0 / 3.0);
        assert!((s.pair_correction(0, 0) - expect).abs() < 1e-15);
        let e = parse("[network]\nelectrode_contact = \"perfect\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected \"half\" or \"ideal\""), "{e}");
    }
}
