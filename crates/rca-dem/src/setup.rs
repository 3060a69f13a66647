//! The run's input, read from what `rca furnace --out GEN` wrote for LIGGGHTS (one source of
//! truth): `case.toml` (dimensions, materials, size classes and mass fractions, the
//! consumption law, dt), `scene.toml` (the surfaces: analytic shape and mesh index),
//! `materials.liggghts` (the `fix property/global` lines — Young's modulus, Poisson ratio,
//! restitution and friction per type pair, exactly the values LIGGGHTS reads) and
//! `meshes/*.stl` (only for surfaces the scene gives without an analytic shape).
//! Lengths m, masses kg, times s.

use std::path::{Path, PathBuf};

use rca_furnace::FurnaceCase;
use rca_model::consumption::ConsumptionLaw;

use crate::contact::ContactTable;
use crate::error::DemError;
use crate::vec3::V3;
use crate::walls::{Shape, Wall, read_stl};

/// A particle template of the feed distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Template {
    /// Atom type.
    pub typ: u32,
    /// Index of the material in the case.
    pub material: usize,
    /// Radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Feed mass fraction of this template.
    pub mass_fraction: f64,
    /// Probability by number (LIGGGHTS' mass-based `particledistribution/discrete`
    /// converts mass fractions to number fractions: `p_k ∝ w_k/m_k`).
    pub number_prob: f64,
}

/// Everything the furnace run needs.
pub struct Furnace {
    /// The case (full-scale numbers; use `case.model()` for model units).
    pub case: FurnaceCase,
    /// The scene file (copied into the output).
    pub scene_path: PathBuf,
    /// Walls in mesh-index order.
    pub walls: Vec<Wall>,
    /// Contact coefficients per type pair.
    pub table: ContactTable,
    /// Atom type of the walls.
    pub wall_type: u32,
    /// Feed templates.
    pub templates: Vec<Template>,
    /// The consumption law.
    pub law: ConsumptionLaw,
    /// Tip sphere centre (m) and radius (m).
    pub tip: (V3, f64),
    /// Atom types consumed by reaction.
    pub reductant_types: Vec<u32>,
    /// Atom types consumed by melting.
    pub ore_types: Vec<u32>,
    /// Simulation box (LIGGGHTS `g_xlo … g_zhi`), m.
    pub box_lo: V3,
    /// Upper corner, m.
    pub box_hi: V3,
    /// Largest particle radius, m.
    pub rmax: f64,
    /// Time step, s.
    pub dt: f64,
}

fn property_line<'a>(text: &'a str, name: &str) -> Option<Vec<&'a str>> {
    text.lines().find_map(|l| {
        let t: Vec<&str> = l.split_whitespace().collect();
        (t.len() > 5 && t[0] == "fix" && t[3] == "property/global" && t[4] == name).then_some(t)
    })
}

fn numbers(t: &[&str], what: &str, path: &Path) -> Result<Vec<f64>, DemError> {
    t.iter()
        .map(|s| {
            s.parse::<f64>().map_err(|_| {
                DemError::Input(format!("{}: {what}: {s:?} is not a number", path.display()))
            })
        })
        .collect()
}

/// Reads GEN. `rolling_friction` (dimensionless) applies to every type pair when given.
pub fn load(gen_dir: &Path, rolling_friction: Option<f64>) -> Result<Furnace, DemError> {
    let case = rca_furnace::load_case(&gen_dir.join("case.toml"))
        .map_err(|e| DemError::Input(e.to_string()))?;
    if !(case.dt.is_finite() && case.dt > 0.0) {
        return Err(DemError::Input(format!(
            "{}: dt must be positive, got {}",
            gen_dir.join("case.toml").display(),
            case.dt
        )));
    }
    let scene_path = gen_dir.join("scene.toml");
    let scene = rca_scene::Scene::load(&scene_path)
        .map_err(|e| DemError::Input(format!("{}: {e}", scene_path.display())))?;

    let (table, wall_type) = contact_table(gen_dir, &case, rolling_friction)?;
    let walls = scene_walls(&scene, gen_dir)?;
    let templates = feed_templates(&case);
    let rmax = templates.iter().map(|t| t.radius).fold(0.0, f64::max);

    let law = ConsumptionLaw {
        theta_rxn: case.theta_rxn,
        theta_melt: case.theta_melt,
        pc_max: case.pc_max,
        pm_max: case.pm_max,
    };
    law.validate()
        .map_err(|e| DemError::Input(format!("consumption law: {e}")))?;
    let re = case.model(case.electrode_radius);
    let tip = (
        [
            case.model(case.pitch_radius),
            0.0,
            case.model(case.tip_height) + re,
        ],
        re,
    );
    let types = |want: bool| {
        case.materials
            .iter()
            .filter(|m| m.reductant == Some(want))
            .map(|m| m.atom_type)
            .collect::<Vec<_>>()
    };
    let (box_lo, box_hi) = simulation_box(&case, rmax);
    Ok(Furnace {
        reductant_types: types(true),
        ore_types: types(false),
        dt: case.dt,
        case,
        scene_path,
        walls,
        table,
        wall_type,
        templates,
        law,
        tip,
        box_lo,
        box_hi,
        rmax,
    })
}

/// The contact coefficients per type pair as LIGGGHTS reads them (the `fix property/global`
/// lines of GEN's `materials.liggghts`; `rolling_friction` dimensionless, for every pair), and
/// the atom type of the walls (the last type, after the case's materials).
fn contact_table(
    gen_dir: &Path,
    case: &FurnaceCase,
    rolling_friction: Option<f64>,
) -> Result<(ContactTable, u32), DemError> {
    let mpath = gen_dir.join("materials.liggghts");
    let text = std::fs::read_to_string(&mpath).map_err(DemError::io(&mpath))?;
    let get = |name: &str| {
        property_line(&text, name).ok_or_else(|| {
            DemError::Input(format!(
                "{}: no `fix … property/global {name}` line",
                mpath.display()
            ))
        })
    };
    let y = get("youngsModulus")?;
    let nu = get("poissonsRatio")?;
    let e = get("coefficientRestitution")?;
    let mu = get("coefficientFriction")?;
    let youngs = numbers(&y[6..], "youngsModulus", &mpath)?;
    let poisson = numbers(&nu[6..], "poissonsRatio", &mpath)?;
    let n = youngs.len();
    let ne: usize = e[6]
        .parse()
        .map_err(|_| DemError::Input(format!("{}: bad type count", mpath.display())))?;
    if ne != n || mu[6] != e[6] {
        return Err(DemError::Input(format!(
            "{}: {n} per-type values but {ne}×{ne} pair values",
            mpath.display()
        )));
    }
    let rest = numbers(&e[7..], "coefficientRestitution", &mpath)?;
    let fric = numbers(&mu[7..], "coefficientFriction", &mpath)?;
    let roll = rolling_friction.map(|r| vec![r; n * n]);
    if let Some(r) = rolling_friction
        && !(r.is_finite() && r >= 0.0)
    {
        return Err(DemError::Option(format!(
            "--rolling-friction must be >= 0, got {r}"
        )));
    }
    let table = ContactTable::new(&youngs, &poisson, &rest, &fric, roll.as_deref())?;
    let wall_type = case.materials.len() as u32 + 1;
    if wall_type as usize != n {
        return Err(DemError::Input(format!(
            "{}: {n} atom types, but the case has {} materials plus the wall type",
            mpath.display(),
            case.materials.len()
        )));
    }
    Ok((table, wall_type))
}

/// The walls of the scene in mesh-index order (surfaces without one last, by name): the
/// analytic shape where the scene gives one, else the STL file of GEN's `meshes/`.
fn scene_walls(scene: &rca_scene::Scene, gen_dir: &Path) -> Result<Vec<Wall>, DemError> {
    let mut surfaces: Vec<&rca_scene::Surface> = scene.surfaces.values().collect();
    surfaces.sort_by_key(|s| (s.mesh.unwrap_or(u32::MAX), s.name.clone()));
    let mut walls = Vec::new();
    for s in surfaces {
        let shape = match (s.geometry, s.mesh) {
            (Some(g), _) => Shape::Analytic(g),
            (None, Some(_)) => {
                let file = rca_furnace::MESHES
                    .iter()
                    .find(|(name, _)| *name == s.name)
                    .map(|(_, f)| *f)
                    .ok_or_else(|| {
                        DemError::Input(format!(
                            "surface {:?} has only a mesh index and no known STL file",
                            s.name
                        ))
                    })?;
                Shape::Mesh(read_stl(&gen_dir.join("meshes").join(file))?)
            }
            (None, None) => continue,
        };
        walls.push(Wall {
            name: s.name.clone(),
            mesh_id: s.mesh,
            shape,
        });
    }
    Ok(walls)
}

/// The feed templates: each material in its size classes of equal mass (as
/// `materials.liggghts`), with their number probabilities.
fn feed_templates(case: &FurnaceCase) -> Vec<Template> {
    let mut templates = Vec::new();
    for (k, m) in case.materials.iter().enumerate() {
        let classes = rca_furnace::size_classes(m.diameter);
        for d in &classes {
            let radius = 0.5 * d;
            let mass = m.density * 4.0 * std::f64::consts::PI / 3.0 * radius.powi(3);
            templates.push(Template {
                typ: m.atom_type,
                material: k,
                radius,
                mass,
                mass_fraction: m.mass_fraction / classes.len() as f64,
                number_prob: 0.0,
            });
        }
    }
    let z: f64 = templates.iter().map(|t| t.mass_fraction / t.mass).sum();
    for t in &mut templates {
        t.number_prob = t.mass_fraction / t.mass / z;
    }
    templates
}

/// The simulation box (LIGGGHTS `g_xlo … g_zhi`), m: the furnace sector with two largest
/// diameters (`rmax`: largest radius, m) of margin on every side.
fn simulation_box(case: &FurnaceCase, rmax: f64) -> (V3, V3) {
    let dmax = 2.0 * rmax;
    let rf = case.model(case.furnace_radius);
    let box_lo = [-2.0 * dmax; 3];
    let box_hi = [
        rf + 2.0 * dmax,
        rf * (std::f64::consts::PI / 3.0).sin() + 2.0 * dmax,
        case.top() + 2.0 * dmax,
    ];
    (box_lo, box_hi)
}
