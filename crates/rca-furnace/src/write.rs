//! Writing the meshes (ASCII STL), the LIGGGHTS include files and the scene: `meshes/*.stl`
//! (the five sector surfaces, in the order of `MESHES`), `furnace.vars` (the deck's
//! variables), `materials.liggghts` (the `fix property/global` lines, particle templates and
//! size distribution), `case.toml` (the full-scale case these files were made from, which
//! `rca dem` reads) and `scene.toml` (shapes and mesh indices, dump globs, dt, and the report
//! modes `electrode:base` and `electrode:symmetry`).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rca_scene::{CylinderGeom, ElectrodeGeom, Geometry, PlaneGeom};

use crate::case::{FurnaceCase, MESHES};
use crate::mesh::{Mesh, sector_meshes};

/// Errors writing the files.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The case parameters are not valid.
    #[error("invalid furnace parameters: {0}")]
    Invalid(String),
    /// A file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
}

/// The analytic shape of each sector surface, in model units.
pub fn scene_geometry(case: &FurnaceCase) -> BTreeMap<&'static str, Geometry> {
    let a = std::f64::consts::PI / 3.0;
    let mut g = BTreeMap::new();
    g.insert(
        "base",
        Geometry::Plane(PlaneGeom {
            point: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
        }),
    );
    g.insert(
        "electrode",
        Geometry::Electrode(ElectrodeGeom {
            axis: [case.model(case.pitch_radius), 0.0],
            tip_z: case.model(case.tip_height),
            radius: case.model(case.electrode_radius),
        }),
    );
    g.insert(
        "symmetry",
        Geometry::Plane(PlaneGeom {
            point: [0.0; 3],
            normal: [a.sin(), -a.cos(), 0.0],
        }),
    );
    g.insert(
        "electrode_plane",
        Geometry::Plane(PlaneGeom {
            point: [0.0; 3],
            normal: [0.0, 1.0, 0.0],
        }),
    );
    g.insert(
        "wall",
        Geometry::Cylinder(CylinderGeom {
            axis: [0.0, 0.0],
            radius: case.model(case.furnace_radius),
        }),
    );
    g
}

fn stl(mesh: &Mesh) -> String {
    let mut s = format!("solid {}\n", mesh.name);
    for t in &mesh.triangles {
        let n = t.normal();
        let _ = writeln!(
            s,
            "  facet normal {:.9e} {:.9e} {:.9e}\n    outer loop",
            n[0], n[1], n[2]
        );
        for v in t.0 {
            let _ = writeln!(s, "      vertex {:.12e} {:.12e} {:.12e}", v[0], v[1], v[2]);
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    let _ = writeln!(s, "endsolid {}", mesh.name);
    s
}

fn toml_f(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

/// Three sizes spanning a diameter range (one if monodisperse), m.
pub fn size_classes(d: (f64, f64)) -> Vec<f64> {
    if d.0 == d.1 {
        vec![d.0]
    } else {
        vec![d.0, 0.5 * (d.0 + d.1), d.1]
    }
}

/// Number of particles (feed composition, diameters as in the case) in a bed of solid
/// fraction `solid` filling the sector up to `height_fraction` of the maximum burden height,
/// outside the electrode. The deck's prefill uses it (divided by `dfac³`).
pub fn fill_count(case: &FurnaceCase, height_fraction: f64, solid: f64) -> f64 {
    use std::f64::consts::PI;
    let rf = case.model(case.furnace_radius);
    let re = case.model(case.electrode_radius);
    let tip = case.model(case.tip_height);
    let h = height_fraction * case.model(case.burden_height);
    let centre = tip + re;
    // Half of the electrode lies in the sector.
    let electrode = if h <= tip {
        0.0
    } else if h <= centre {
        let c = h - tip;
        0.5 * PI * c * c * (3.0 * re - c) / 3.0
    } else {
        0.5 * (2.0 / 3.0 * PI * re.powi(3) + PI * re * re * (h - centre))
    };
    let volume = PI / 6.0 * rf * rf * h - electrode;
    let (mut number, mut solid_volume) = (0.0, 0.0);
    for m in &case.materials {
        let classes = size_classes(m.diameter);
        for d in &classes {
            let v = PI / 6.0 * d.powi(3);
            let n = m.mass_fraction / classes.len() as f64 / (m.density * v);
            number += n;
            solid_volume += n * v;
        }
    }
    (solid * volume / (solid_volume / number)).round()
}

/// LIGGGHTS `variable … equal` lines for everything geometric, in model units (m, s).
fn vars(case: &FurnaceCase, dt: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `rca furnace` for case {:?} at scale 1/{}: do not edit; regenerate.",
        case.name, case.scale
    );
    let _ = writeln!(
        s,
        "# Lengths in m (model units), times in s. Mesh ids: base 0, electrode 1, symmetry 2, electrode_plane 3, wall 4."
    );
    let mut v = |name: &str, value: f64| {
        let _ = writeln!(s, "variable {name} equal {value:.17e}");
    };
    let rf = case.model(case.furnace_radius);
    let re = case.model(case.electrode_radius);
    v("g_scale", case.scale);
    v("g_dt", dt);
    v("g_rf", rf);
    v("g_re", re);
    v("g_pitch", case.model(case.pitch_radius));
    v("g_tip_z", case.model(case.tip_height));
    v("g_tip_cz", case.model(case.tip_height) + re);
    v("g_burden", case.model(case.burden_height));
    v("g_top", case.top());
    v("g_port_r", case.model(case.feed_port_radius));
    v("g_skin_per_rmax", crate::SKIN_PER_RMAX);
    v("g_prefill_floor", crate::PREFILL_FLOOR_PER_BURDEN);
    v("g_gravity", crate::GRAVITY_M_S2);
    let dmax = case
        .materials
        .iter()
        .map(|m| m.diameter.1)
        .fold(0.0, f64::max);
    v("g_dmax", dmax);
    v("g_xlo", -2.0 * dmax);
    v("g_xhi", rf + 2.0 * dmax);
    v("g_ylo", -2.0 * dmax);
    v(
        "g_yhi",
        rf * (std::f64::consts::PI / 3.0).sin() + 2.0 * dmax,
    );
    v("g_zlo", -2.0 * dmax);
    v("g_zhi", case.top() + 2.0 * dmax);
    let ports = case.feed_ports();
    v("g_nports", ports.len() as f64);
    for (k, p) in ports.iter().enumerate() {
        v(&format!("g_port{}_x", k + 1), p[0]);
        v(&format!("g_port{}_y", k + 1), p[1]);
    }
    v("g_ntypes", case.materials.len() as f64 + 1.0);
    v("g_nfill", fill_count(case, 0.5, 0.58));
    let _ = writeln!(
        s,
        "# Consumption law (docs/model.md §5): index variables, so `-var pm_max 0.4` overrides."
    );
    for (name, value) in [
        ("theta_rxn", case.theta_rxn),
        ("theta_melt", case.theta_melt),
        ("pc_max", case.pc_max),
        ("pm_max", case.pm_max),
    ] {
        let _ = writeln!(s, "variable {name} index {value}");
    }
    s
}

/// `fix property/global` lines, particle templates and the size distribution.
fn materials_include(case: &FurnaceCase) -> String {
    let mut s = String::new();
    header_and_moduli_lines(&mut s, case);
    pair_coefficient_lines(&mut s, case);
    let red_frac = feed_variable_lines(&mut s, case);
    template_lines(&mut s, case, red_frac);
    type_variable_lines(&mut s, case);
    s
}

/// Appends the header naming the atom types (walls are the type after the materials) and
/// the DEM's Young's modulus (Pa) and Poisson ratio of every type, walls included.
fn header_and_moduli_lines(s: &mut String, case: &FurnaceCase) {
    let n = case.materials.len();
    let wall_type = n + 1;
    let _ = writeln!(
        s,
        "# Written by `rca furnace` for case {:?}. Atom types: {}; type {wall_type} = walls.",
        case.name,
        case.materials
            .iter()
            .map(|m| format!("{} = {}", m.atom_type, m.name))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        s,
        "# DEM moduli for every type (the real ones are in scene.toml, for the overlap correction)."
    );
    let per_type = |f: &dyn Fn(usize) -> f64| {
        (0..=n)
            .map(f)
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let _ = writeln!(
        s,
        "fix m1 all property/global youngsModulus peratomtype {}",
        per_type(&|_| case.dem_youngs_modulus)
    );
    let _ = writeln!(
        s,
        "fix m2 all property/global poissonsRatio peratomtype {}",
        per_type(&|_| case.dem_poisson_ratio)
    );
}

/// Appends the coefficients of restitution and friction of every pair of types, walls
/// included (`peratomtypepair`, row-major over the types).
fn pair_coefficient_lines(s: &mut String, case: &FurnaceCase) {
    let n = case.materials.len();
    // Cross-material pairs take the mean of the two materials' own values (the papers give
    // only some cross values); walls take the first material's.
    let prop = |k: usize, f: &dyn Fn(&crate::Material) -> f64| {
        f(&case.materials[if k < n { k } else { 0 }])
    };
    let pair = |f: &dyn Fn(&crate::Material) -> f64| {
        let mut v = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                v.push(format!("{}", 0.5 * (prop(i, f) + prop(j, f))));
            }
        }
        v.join(" ")
    };
    let _ = writeln!(
        s,
        "fix m3 all property/global coefficientRestitution peratomtypepair {} {}",
        n + 1,
        pair(&|m| m.restitution)
    );
    let _ = writeln!(
        s,
        "fix m4 all property/global coefficientFriction peratomtypepair {} {}",
        n + 1,
        pair(&|m| m.friction)
    );
}

/// Appends the feed's `index` variables (`xc`, `dfac`, `rho_NAME`) and returns the case's
/// reductant mass fraction (the default of `xc`).
fn feed_variable_lines(s: &mut String, case: &FurnaceCase) -> f64 {
    // Feed composition, densities and sizes are `index` variables, so `-var` overrides them:
    // `xc` is the reductant mass fraction (the other materials share the rest in their base
    // proportions), `dfac` scales every diameter, `rho_NAME` is a density in kg/m³.
    let red_frac: f64 = case
        .materials
        .iter()
        .filter(|m| m.reductant == Some(true))
        .map(|m| m.mass_fraction)
        .sum();
    let _ = writeln!(s, "variable xc index {red_frac}");
    let _ = writeln!(s, "variable dfac index 1.0");
    for m in &case.materials {
        let _ = writeln!(s, "variable rho_{} index {}", m.name, m.density);
    }
    red_frac
}

/// Appends one particle template per size class of each material (radius in m times
/// `dfac`, share of the feed mass in terms of `xc`) and the size distribution over them;
/// `red_frac` is the case's reductant mass fraction.
fn template_lines(s: &mut String, case: &FurnaceCase, red_frac: f64) {
    // Templates: each material in up to three size classes of equal mass.
    let primes = [
        15485863u64,
        15485867,
        32452843,
        32452867,
        49979687,
        49979693,
        67867967,
        67867979,
        86028121,
        86028157,
    ];
    let mut k = 0;
    let mut dist = Vec::new();
    for m in &case.materials {
        let classes = size_classes(m.diameter);
        let share = if m.reductant == Some(true) {
            format!("v_xc*{}", m.mass_fraction / red_frac / classes.len() as f64)
        } else {
            format!(
                "(1-v_xc)*{}",
                m.mass_fraction / (1.0 - red_frac) / classes.len() as f64
            )
        };
        for d in &classes {
            k += 1;
            let _ = writeln!(s, "variable r_pts{k} equal {:.17e}*v_dfac", 0.5 * d);
            let _ = writeln!(s, "variable x_pts{k} equal {share}");
            let _ = writeln!(
                s,
                "fix pts{k} all particletemplate/sphere {} atom_type {} density constant ${{rho_{}}} radius constant ${{r_pts{k}}}",
                primes[(k - 1) % primes.len()],
                m.atom_type,
                m.name
            );
            dist.push(format!("pts{k} ${{x_pts{k}}}"));
        }
    }
    let _ = writeln!(
        s,
        "# Mass-fraction based, as LIGGGHTS' plain `discrete` is."
    );
    let _ = writeln!(
        s,
        "fix pdd all particledistribution/discrete 1000003 {k} {}",
        dist.join(" ")
    );
}

/// Appends `g_rmax` (the largest particle radius in m, times `dfac`), the reductant and
/// ore atom types, and the wall type.
fn type_variable_lines(s: &mut String, case: &FurnaceCase) {
    let wall_type = case.materials.len() + 1;
    let _ = writeln!(
        s,
        "variable g_rmax equal {:.17e}*v_dfac",
        0.5 * case
            .materials
            .iter()
            .map(|m| m.diameter.1)
            .fold(0.0, f64::max)
    );
    let reductant: Vec<String> = case
        .materials
        .iter()
        .filter(|m| m.reductant == Some(true))
        .map(|m| m.atom_type.to_string())
        .collect();
    let ore: Vec<String> = case
        .materials
        .iter()
        .filter(|m| m.reductant == Some(false))
        .map(|m| m.atom_type.to_string())
        .collect();
    let _ = writeln!(
        s,
        "variable g_reductant_types string \"{}\"",
        reductant.join(" ")
    );
    let _ = writeln!(s, "variable g_ore_types string \"{}\"", ore.join(" "));
    let _ = writeln!(s, "variable g_wall_type equal {wall_type}");
}

fn scene(case: &FurnaceCase, dt: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `rca furnace` for case {:?} at scale 1/{}; lengths in m (model units).",
        case.name, case.scale
    );
    let _ = writeln!(
        s,
        "# Mesh indices follow the deck's single `fix wall/gran mesh` (base 0, electrode 1, symmetry 2, electrode_plane 3, wall 4).\n"
    );
    let _ = writeln!(
        s,
        "[dump]\ndt = {}\natoms = [\"atoms_*.liggghts\"]\npair_contacts = [\"pairs_*.local\"]\npair_keywords = [\"pos\", \"id\", \"force\", \"contactArea\", \"delta\"]\nwall_contacts = [\"walls_*.local\"]\nwall_keywords = [\"pos\", \"id\", \"force\", \"contactArea\", \"delta\"]\n",
        toml_f(dt)
    );
    let _ = writeln!(
        s,
        "[simulation]\nyoungs_modulus = {}\npoisson_ratio = {}\n",
        toml_f(case.dem_youngs_modulus),
        toml_f(case.dem_poisson_ratio)
    );
    for m in &case.materials {
        let _ = writeln!(s, "[materials.{}]\ntypes = [{}]", m.name, m.atom_type);
        if let Some(c) = m.conductivity {
            let _ = writeln!(s, "conductivity = {}", toml_f(c));
        }
        let _ = writeln!(
            s,
            "youngs_modulus = {}\npoisson_ratio = {}\n",
            toml_f(m.youngs_modulus),
            toml_f(m.poisson_ratio)
        );
    }
    let geo = scene_geometry(case);
    for (mesh_id, (name, _)) in MESHES.iter().enumerate() {
        let _ = writeln!(s, "[surfaces.{name}]");
        match geo[name] {
            Geometry::Plane(p) => {
                let _ = writeln!(
                    s,
                    "plane = {{ point = [{}, {}, {}], normal = [{}, {}, {}] }}",
                    toml_f(p.point[0]),
                    toml_f(p.point[1]),
                    toml_f(p.point[2]),
                    toml_f(p.normal[0]),
                    toml_f(p.normal[1]),
                    toml_f(p.normal[2])
                );
            }
            Geometry::Electrode(e) => {
                let _ = writeln!(
                    s,
                    "electrode = {{ axis = [{}, {}], tip_z = {}, radius = {} }}",
                    toml_f(e.axis[0]),
                    toml_f(e.axis[1]),
                    toml_f(e.tip_z),
                    toml_f(e.radius)
                );
            }
            Geometry::Cylinder(c) => {
                let _ = writeln!(
                    s,
                    "cylinder = {{ axis = [{}, {}], radius = {} }}",
                    toml_f(c.axis[0]),
                    toml_f(c.axis[1]),
                    toml_f(c.radius)
                );
            }
        }
        let _ = writeln!(s, "mesh = {mesh_id}\n");
    }
    let _ = writeln!(
        s,
        "# Full-furnace values: the model is 1/{} scale; a 1/6 sector holds half an electrode.",
        case.scale
    );
    let _ = writeln!(s, "[report]\nlength_scale = {}\n", toml_f(case.scale));
    let _ = writeln!(
        s,
        "# Electrode-bath-electrode: two half-electrode sectors in parallel per electrode, two electrodes in series."
    );
    let _ = writeln!(
        s,
        "[report.modes.\"electrode:base\"]\nparallel = 2.0\nseries = 2.0\n"
    );
    let _ = writeln!(
        s,
        "# Electrode-to-electrode: this sector to the midplane, in series with its mirror image."
    );
    let _ = writeln!(
        s,
        "[report.modes.\"electrode:symmetry\"]\nparallel = 1.0\nseries = 2.0"
    );
    s
}

fn write(path: &Path, text: &str) -> Result<(), WriteError> {
    std::fs::write(path, text).map_err(|source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `meshes/*.stl`, `furnace.vars`, `materials.liggghts`, `case.toml` (the case itself,
/// which `rca dem` reads) and `scene.toml` into `out`.
/// `dt` (s) is the DEM time step the deck will use (it goes into both the deck and the
/// scene). Returns the files written.
pub fn write_all(
    case: &FurnaceCase,
    segments: usize,
    dt: f64,
    out: &Path,
) -> Result<Vec<PathBuf>, WriteError> {
    case.validate()
        .map_err(|e| WriteError::Invalid(e.to_string()))?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(WriteError::Invalid(format!(
            "dt must be positive, got {dt}"
        )));
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| WriteError::Io { path, source }
    };
    let mesh_dir = out.join("meshes");
    std::fs::create_dir_all(&mesh_dir).map_err(io(&mesh_dir))?;
    let mut written = Vec::new();
    for (mesh, (name, file)) in sector_meshes(case, segments).iter().zip(MESHES) {
        debug_assert_eq!(mesh.name, name);
        let p = mesh_dir.join(file);
        write(&p, &stl(mesh))?;
        written.push(p);
    }
    let mut with_dt = case.clone();
    with_dt.dt = dt;
    let case_toml = format!(
        "# Written by `rca furnace`: the full-scale case (SI units) these files were made from.\n# The Rust DEM (`rca dem`) reads it with the meshes and scene.toml.\n{}",
        toml::to_string(&with_dt)
            .map_err(|e| WriteError::Invalid(format!("serialising the case: {e}")))?
    );
    for (file, text) in [
        ("case.toml", case_toml),
        ("furnace.vars", vars(case, dt)),
        ("materials.liggghts", materials_include(case)),
        ("scene.toml", scene(case, dt)),
    ] {
        let p = out.join(file);
        write(&p, &text)?;
        written.push(p);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_it_writes_loads_and_matches_the_geometry() {
        for case in [FurnaceCase::base(), FurnaceCase::three_material()] {
            let dir = tempfile::tempdir().unwrap();
            let files = write_all(&case, 16, 1e-5, dir.path()).unwrap();
            assert_eq!(files.len(), 9);
            let back = crate::load_case(&dir.path().join("case.toml")).unwrap();
            assert_eq!(
                back,
                crate::FurnaceCase {
                    dt: 1e-5,
                    ..case.clone()
                }
            );
            let scene = rca_scene::Scene::load(&dir.path().join("scene.toml")).unwrap();
            let geo = scene_geometry(&case);
            for (k, (name, _)) in MESHES.iter().enumerate() {
                let s = scene.surface(name).unwrap();
                assert_eq!(s.mesh, Some(k as u32));
                let g = s.geometry.unwrap();
                // Same shape: compare distances at a few points.
                for p in [[0.3, 0.2, 0.1], [1.0, 0.5, 0.7], [0.9, 0.01, 0.3]] {
                    assert!(
                        (g.distance(p) - geo[name].distance(p)).abs() < 1e-15,
                        "{name}"
                    );
                }
            }
            let eb = scene.report_for("electrode", "base");
            assert_eq!(
                (eb.parallel, eb.series, eb.length_scale),
                (2.0, 2.0, case.scale)
            );
            let ee = scene.report_for("electrode", "symmetry");
            assert_eq!((ee.parallel, ee.series), (1.0, 2.0));
            let vars = std::fs::read_to_string(dir.path().join("furnace.vars")).unwrap();
            assert!(vars.contains("variable g_tip_cz equal"));
        }
    }
}
