//! ParaView output (`--vtk DIR`): per frame and mode, the particles with their potentials and
//! currents, and the conducting contacts as lines carrying their current; a `.pvd` time
//! collection per mode and kind.
//!
//! Files are VTK XML unstructured grids (`.vtu`, ASCII, every float in shortest round-trip
//! form) so that any VTK reader (ParaView, `vtk`, `meshio`) loads them:
//! - `DIR/MODE/particles_STEP.vtu`: one vertex cell per particle; point data `id`, `type`,
//!   `material` (index into the scene's materials, in name order), `radius_m`, `in_network`
//!   (1 when the particle is in the component joining the electrodes), `potential_v` (NaN
//!   outside it), `current_a` (½ Σ|I| over the particle's contacts and electrode
//!   attachments: the current passing through it), `electrode_current_a` (current flowing
//!   into it from the electrodes);
//! - `DIR/MODE/contacts_STEP.vtu`: the same points, one line cell per conducting contact in
//!   that component; cell data `current_a` (from the line's first point to its second) and
//!   `conductance_s`;
//! - `DIR/MODE_particles.pvd`, `DIR/MODE_contacts.pvd`: the frames in time order (time in s
//!   when the scene gives `dt`, else the timestep).
//!
//! Currents are those at 1 V between the mode's cathode and anode; `MODE` is
//! `CATHODE-ANODE`. Conservation holds at every particle of the network:
//! `electrode_current_a + Σ(current into it over its lines) = 0` up to rounding.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use rca_dump::AtomFrame;
use rca_scene::{Mode, Scene};

use crate::ProcessError;
use crate::fmt_f64;
use crate::frame::Field;

/// Where a run's field files go.
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    /// File-name form of each mode (`CATHODE-ANODE`).
    modes: Vec<String>,
    dt: Option<f64>,
}

fn io_err(path: &Path, e: std::io::Error) -> ProcessError {
    ProcessError::Write {
        path: path.to_path_buf(),
        source: e,
    }
}

fn write_file(path: &Path, text: &str) -> Result<(), ProcessError> {
    // Through a temporary name, so a reader (ParaView polling, or a killed run) never sees
    // half a file.
    let tmp = path.with_extension("tmp");
    let mut f = std::fs::File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.flush())
        .map_err(|e| io_err(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

fn data_array(
    out: &mut String,
    ty: &str,
    name: &str,
    comps: usize,
    values: impl Iterator<Item = String>,
) {
    let comps = if comps > 1 {
        format!(" NumberOfComponents=\"{comps}\"")
    } else {
        String::new()
    };
    let _ = write!(
        out,
        "        <DataArray type=\"{ty}\" Name=\"{name}\"{comps} format=\"ascii\">\n         "
    );
    for (k, v) in values.enumerate() {
        out.push(' ');
        out.push_str(&v);
        if k % 12 == 11 {
            out.push_str("\n         ");
        }
    }
    out.push_str("\n        </DataArray>\n");
}

fn num(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else {
        fmt_f64(v)
    }
}

/// The start of a `.vtu` file: the XML header and a piece of `points` points and `cells`
/// cells (closed by [`VTU_TAIL`]).
fn vtu_head(points: usize, cells: usize) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n",
    );
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">"
    );
    s
}

/// The end of a `.vtu` file.
const VTU_TAIL: &str = "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";

/// The particles of one mode's field as a VTK unstructured grid of vertices: ids, types,
/// materials, radii (m), potentials (V), the current through each particle (A) and its
/// electrode current (A); `points` is the `<DataArray>` of the positions.
fn particles_vtu(
    atoms: &AtomFrame,
    material: &[i64],
    points: &str,
    f: &Field,
    through: &[f64],
) -> String {
    let n = atoms.ids.len();
    let mut s = vtu_head(n, n);
    s.push_str("      <PointData Scalars=\"potential_v\">\n");
    data_array(
        &mut s,
        "UInt64",
        "id",
        1,
        atoms.ids.iter().map(|v| v.to_string()),
    );
    data_array(
        &mut s,
        "Int32",
        "type",
        1,
        atoms.types.iter().map(|v| v.to_string()),
    );
    data_array(
        &mut s,
        "Int32",
        "material",
        1,
        material.iter().map(|v| v.to_string()),
    );
    data_array(
        &mut s,
        "Float64",
        "radius_m",
        1,
        atoms.radius.iter().map(|&v| num(v)),
    );
    data_array(
        &mut s,
        "UInt8",
        "in_network",
        1,
        f.potential_v
            .iter()
            .map(|v| u8::from(v.is_finite()).to_string()),
    );
    data_array(
        &mut s,
        "Float64",
        "potential_v",
        1,
        f.potential_v.iter().map(|&v| num(v)),
    );
    data_array(
        &mut s,
        "Float64",
        "current_a",
        1,
        through.iter().map(|&v| num(v)),
    );
    data_array(
        &mut s,
        "Float64",
        "electrode_current_a",
        1,
        f.electrode_current_a.iter().map(|&v| num(v)),
    );
    s.push_str("      </PointData>\n      <Points>\n");
    s.push_str(points);
    s.push_str("      </Points>\n      <Cells>\n");
    data_array(
        &mut s,
        "Int64",
        "connectivity",
        1,
        (0..n).map(|k| k.to_string()),
    );
    data_array(
        &mut s,
        "Int64",
        "offsets",
        1,
        (1..=n).map(|k| k.to_string()),
    );
    data_array(&mut s, "UInt8", "types", 1, (0..n).map(|_| "1".to_string()));
    s.push_str(VTU_TAIL);
    s
}

/// The contacts of one mode's field as a VTK unstructured grid of lines: the current (A) and
/// conductance (S) of each.
fn contacts_vtu(n: usize, points: &str, f: &Field, currents: &[f64]) -> String {
    let m = f.edges.len();
    let mut s = vtu_head(n, m);
    s.push_str("      <CellData Scalars=\"current_a\">\n");
    data_array(
        &mut s,
        "Float64",
        "current_a",
        1,
        currents.iter().map(|&v| num(v)),
    );
    data_array(
        &mut s,
        "Float64",
        "conductance_s",
        1,
        f.edges.iter().map(|e| num(e.2)),
    );
    s.push_str("      </CellData>\n      <Points>\n");
    s.push_str(points);
    s.push_str("      </Points>\n      <Cells>\n");
    data_array(
        &mut s,
        "Int64",
        "connectivity",
        1,
        f.edges
            .iter()
            .flat_map(|e| [e.0.to_string(), e.1.to_string()]),
    );
    data_array(
        &mut s,
        "Int64",
        "offsets",
        1,
        (1..=m).map(|k| (2 * k).to_string()),
    );
    data_array(&mut s, "UInt8", "types", 1, (0..m).map(|_| "3".to_string()));
    s.push_str(VTU_TAIL);
    s
}

impl VtkSeries {
    /// Creates `dir` and one subdirectory per mode.
    pub fn create(dir: &Path, scene: &Scene, modes: &[Mode]) -> Result<VtkSeries, ProcessError> {
        if let Some(m) = Mode::stems_collide(modes) {
            return Err(ProcessError::Input(format!(
                "--vtk: two modes would share the directory {}; rename a surface (its name with '-' collides)",
                dir.join(m).display()
            )));
        }
        let modes: Vec<String> = modes.iter().map(Mode::file_stem).collect();
        for m in &modes {
            let d = dir.join(m);
            std::fs::create_dir_all(&d).map_err(|e| io_err(&d, e))?;
        }
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            modes,
            dt: scene.dump.dt,
        })
    }

    /// Writes the files of one frame (`fields[k]` for mode `k`; `None`: nothing to write).
    pub fn write_frame(
        &self,
        atoms: &AtomFrame,
        scene: &Scene,
        fields: &[Option<Field>],
    ) -> Result<(), ProcessError> {
        let n = atoms.ids.len();
        let material: Vec<i64> = atoms
            .types
            .iter()
            .map(|&t| scene.material_of_type(t).map_or(-1, |m| m as i64))
            .collect();
        let mut points = String::new();
        data_array(
            &mut points,
            "Float64",
            "position_m",
            3,
            atoms.pos.iter().flat_map(|p| p.map(num)),
        );
        for (mode, field) in self.modes.iter().zip(fields) {
            let Some(f) = field else { continue };
            let mut through = vec![0.0; n];
            let currents: Vec<f64> = f
                .edges
                .iter()
                .map(|&(a, b, g)| g * (f.potential_v[a as usize] - f.potential_v[b as usize]))
                .collect();
            for (&(a, b, _), &i) in f.edges.iter().zip(&currents) {
                through[a as usize] += 0.5 * i.abs();
                through[b as usize] += 0.5 * i.abs();
            }
            for k in 0..n {
                through[k] += 0.5 * f.electrode_current_a[k].abs();
            }
            let d = self.dir.join(mode);
            let s = particles_vtu(atoms, &material, &points, f, &through);
            write_file(&d.join(format!("particles_{}.vtu", atoms.timestep)), &s)?;
            let s = contacts_vtu(n, &points, f, &currents);
            write_file(&d.join(format!("contacts_{}.vtu", atoms.timestep)), &s)?;
        }
        Ok(())
    }

    /// (Re)writes the `.pvd` collections, listing the frames whose files are in the directory
    /// (so a resumed or followed run, and frames without a field, are listed right).
    pub fn write_collections(&self) -> Result<(), ProcessError> {
        for mode in &self.modes {
            let d = self.dir.join(mode);
            let mut timesteps: Vec<u64> = std::fs::read_dir(&d)
                .map_err(|e| io_err(&d, e))?
                .filter_map(|e| {
                    let name = e.ok()?.file_name().into_string().ok()?;
                    name.strip_prefix("particles_")?
                        .strip_suffix(".vtu")?
                        .parse()
                        .ok()
                })
                .collect();
            timesteps.sort_unstable();
            for kind in ["particles", "contacts"] {
                let mut s = String::from(
                    "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
                );
                for &t in &timesteps {
                    let time = match self.dt {
                        Some(dt) => fmt_f64(crate::frame::step_time(t, dt)),
                        None => t.to_string(),
                    };
                    let _ = writeln!(
                        s,
                        "    <DataSet timestep=\"{time}\" part=\"0\" file=\"{mode}/{kind}_{t}.vtu\"/>"
                    );
                }
                s.push_str("  </Collection>\n</VTKFile>\n");
                write_file(&self.dir.join(format!("{mode}_{kind}.pvd")), &s)?;
            }
        }
        Ok(())
    }
}
