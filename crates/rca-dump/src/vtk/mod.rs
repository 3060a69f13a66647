//! VTK particle files as LIGGGHTS writes them (`dump custom/vtk`, `dump atom/vtk`,
//! `dump custom/vtm`): legacy files (`# vtk DataFile Version …`, ASCII or BINARY, POLYDATA or
//! UNSTRUCTURED_GRID) and XML files (`.vtp`, `.vtu`; ascii, binary or appended arrays, zlib or
//! LZ4 compressed or not; a `.vtm` multiblock names its particle block). Told apart by their
//! content, not their names (LIGGGHTS' `atom/vtk` writes XML into a `.vtk` file).
//!
//! A VTK file holds one frame and no timestep: the timestep is the last run of digits in the
//! file name (what LIGGGHTS puts in place of the `*`). The box is read from the companion file
//! LIGGGHTS writes beside each frame (`PREFIXboundingBox_STEP.vtk` or `.vtr`, or the vtm's
//! `Domain` block), with fixed boundaries: a VTK file carries no periodicity.
//!
//! vtkio (0.7.0-rc2) was tried first: it read the legacy and uncompressed XML files but
//! panicked on LIGGGHTS' zlib-compressed arrays, so this is a small reader of its own for the
//! subset the DEM codes write.

mod legacy;
#[cfg(test)]
mod tests;
mod xml;

use std::path::{Path, PathBuf};

use crate::header::{BoxBounds, DumpKind, Header};
use crate::parse::{AtomFrame, IdIndex, PairFrame};
use crate::{DumpError, RawFrame};

/// What a file is, from its first bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sniffed {
    /// A LIGGGHTS text dump (or anything else that is not VTK).
    NotVtk,
    /// A VTK file with particles (points).
    Particles,
    /// A VTK file without particles: LIGGGHTS' bounding-box companion (a rectilinear grid),
    /// or another dataset kind.
    Other,
}

/// Tells a VTK file from its first bytes (a few KiB are enough).
pub(crate) fn sniff(head: &[u8]) -> Sniffed {
    if head.starts_with(b"# vtk DataFile") {
        // The DATASET line is the fourth.
        let dataset = head
            .split(|&c| c == b'\n')
            .nth(3)
            .map(|l| String::from_utf8_lossy(l).trim().to_ascii_uppercase())
            .unwrap_or_default();
        return if dataset.ends_with("POLYDATA") || dataset.ends_with("UNSTRUCTURED_GRID") {
            Sniffed::Particles
        } else {
            Sniffed::Other
        };
    }
    let text = String::from_utf8_lossy(&head[..head.len().min(4096)]);
    let t = text.trim_start();
    if !(t.starts_with("<?xml") || t.starts_with("<VTKFile")) || !text.contains("<VTKFile") {
        return Sniffed::NotVtk;
    }
    let kind = text
        .split("<VTKFile")
        .nth(1)
        .and_then(|rest| rest.split("type=\"").nth(1))
        .and_then(|rest| rest.split('"').next())
        .unwrap_or("");
    match kind {
        "PolyData" | "UnstructuredGrid" | "vtkMultiBlockDataSet" => Sniffed::Particles,
        _ => Sniffed::Other,
    }
}

/// One named point array, as f64 (integers are exact up to 2^53).
#[derive(Clone, Debug)]
pub(crate) struct Array {
    pub name: String,
    /// Components per point.
    pub ncomp: usize,
    pub values: Vec<f64>,
}

/// The particles of a VTK file.
#[derive(Clone, Debug, Default)]
pub(crate) struct Points {
    /// `x y z` per point, m.
    pub xyz: Vec<[f64; 3]>,
    /// The points were stored as 32-bit floats (about 7 significant digits).
    pub xyz_f32: bool,
    pub arrays: Vec<Array>,
    /// Cell arrays (XML files): one value per cell, e.g. per contact line of
    /// `dump local/gran/vtk`.
    pub cell_arrays: Vec<Array>,
    /// The box, if the file says (a vtm's `Domain` block).
    pub box_bounds: Option<BoxBounds>,
}

/// The particles of the VTK file `path` whose bytes are `bytes`.
pub(crate) fn read_points(bytes: &[u8], path: &Path) -> Result<Points, DumpError> {
    if bytes.starts_with(b"# vtk DataFile") {
        legacy::read(bytes, path)
    } else {
        xml::read(bytes, path)
    }
}

/// The timestep of a VTK file: the last run of ASCII digits in its file name, extension (and
/// `.gz`) left out (`atoms_12500.vtp` → 12500, `dump0.vtk` → 0, `p.00100.vtu` → 100).
pub(crate) fn timestep_from_name(path: &Path) -> Result<(u64, std::ops::Range<usize>), DumpError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let base = name.strip_suffix(".gz").unwrap_or(&name);
    let stem_len = base.rfind('.').unwrap_or(base.len());
    let b = name.as_bytes();
    let end = (0..stem_len).rev().find(|&k| b[k].is_ascii_digit());
    let Some(end) = end else {
        return Err(DumpError::syntax(
            path,
            1,
            "a VTK file holds no timestep, and its name has no digits to take it from (LIGGGHTS writes the timestep in place of the `*` of the dump's file name)",
        ));
    };
    let start = (0..=end)
        .rev()
        .take_while(|&k| b[k].is_ascii_digit())
        .last()
        .unwrap_or(end);
    let step = name[start..=end].parse::<u64>().map_err(|e| {
        DumpError::syntax(
            path,
            1,
            format!("timestep {:?} from the file name: {e}", &name[start..=end]),
        )
    })?;
    Ok((step, start..end + 1))
}

/// The bounding-box companion LIGGGHTS writes beside a VTK frame, if it is there:
/// `PREFIXboundingBox_STEP.vtk` (legacy) or `.vtr` (XML), `PREFIX` the part of the name before
/// the timestep.
pub(crate) fn companion_box(path: &Path) -> Option<(PathBuf, BoxBounds)> {
    let (_, digits) = timestep_from_name(path).ok()?;
    let name = path.file_name()?.to_string_lossy().into_owned();
    let stem_end = digits.end;
    let base = format!(
        "{}boundingBox_{}",
        &name[..digits.start],
        &name[digits.start..stem_end]
    );
    for ext in ["vtk", "vtr"] {
        let p = path.with_file_name(format!("{base}.{ext}"));
        if let Ok(bytes) = std::fs::read(&p)
            && let Ok(b) = read_box(&bytes, &p)
        {
            return Some((p, b));
        }
    }
    None
}

/// The box of a rectilinear-grid file (LIGGGHTS' bounding box: two coordinates per axis).
pub(crate) fn read_box(bytes: &[u8], path: &Path) -> Result<BoxBounds, DumpError> {
    let coords = if bytes.starts_with(b"# vtk DataFile") {
        legacy::read_rectilinear(bytes, path)?
    } else {
        xml::read_rectilinear(bytes, path)?
    };
    let mut bounds = [[0.0; 2]; 3];
    for (k, c) in coords.iter().enumerate() {
        let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(DumpError::syntax(
                path,
                1,
                "the bounding box has no coordinates",
            ));
        }
        bounds[k] = [lo, hi];
    }
    Ok(BoxBounds {
        flags: vec!["ff".into(); 3],
        bounds,
        tilt: None,
    })
}

/// Numeric types of VTK arrays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    /// Bytes per value.
    pub(crate) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    /// Values from raw bytes (`big` = big-endian), as f64; `None` for an integer that f64
    /// cannot hold exactly.
    pub(crate) fn decode(self, raw: &[u8], big: bool, out: &mut Vec<f64>) -> Option<()> {
        let n = self.size();
        for c in raw.chunks_exact(n) {
            let mut b = [0u8; 8];
            b[..n].copy_from_slice(c);
            if big {
                b[..n].reverse();
            }
            let v = match self {
                Scalar::I8 => b[0] as i8 as f64,
                Scalar::U8 => b[0] as f64,
                Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
                Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
                Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                Scalar::I64 => {
                    let v = i64::from_le_bytes(b);
                    if v.unsigned_abs() > 1 << 53 {
                        return None;
                    }
                    v as f64
                }
                Scalar::U64 => {
                    let v = u64::from_le_bytes(b);
                    if v > 1 << 53 {
                        return None;
                    }
                    v as f64
                }
                Scalar::F64 => f64::from_le_bytes(b),
            };
            out.push(v);
        }
        Some(())
    }
}

/// Particle ids, atom types and radii (m).
type Columns = (Vec<u64>, Vec<u32>, Vec<f64>);

/// The particle columns rca needs, from a file's point arrays.
pub(crate) fn particle_columns(p: &Points, path: &Path) -> Result<Columns, DumpError> {
    let names: Vec<&str> = p.arrays.iter().map(|a| a.name.as_str()).collect();
    let find = |want: &[&str]| p.arrays.iter().find(|a| want.contains(&a.name.as_str()));
    let missing = |what: &str| {
        DumpError::syntax(
            path,
            1,
            format!(
                "the VTK file has no `{what}` point array (arrays: {}); rca needs id, type and radius (or diameter) with the points",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(" ")
                }
            ),
        )
    };
    let n = p.xyz.len();
    let scalar = |a: &Array| -> Result<(), DumpError> {
        if a.ncomp != 1 || a.values.len() != n {
            return Err(DumpError::syntax(
                path,
                1,
                format!(
                    "point array `{}` has {} components and {} values for {n} points; expected one value per point",
                    a.name,
                    a.ncomp,
                    a.values.len()
                ),
            ));
        }
        Ok(())
    };
    let id = find(&["id"]).ok_or_else(|| missing("id"))?;
    let ty = find(&["type"]).ok_or_else(|| missing("type"))?;
    // `atom/vtk` calls them radii.
    let (r, scale) = match find(&["radius", "radii"]) {
        Some(a) => (a, 1.0),
        None => (find(&["diameter"]).ok_or_else(|| missing("radius"))?, 0.5),
    };
    for a in [id, ty, r] {
        scalar(a)?;
    }
    let mut ids = Vec::with_capacity(n);
    let mut types = Vec::with_capacity(n);
    for k in 0..n {
        let (i, t) = (id.values[k], ty.values[k]);
        let whole = |v: f64| v >= 0.0 && v.fract() == 0.0;
        if !(whole(i) && whole(t) && t <= u32::MAX as f64) {
            return Err(DumpError::syntax(
                path,
                1,
                format!("point {k}: id {i} or type {t} is not a non-negative integer"),
            ));
        }
        ids.push(i as u64);
        types.push(t as u32);
    }
    let radius = r.values.iter().map(|v| v * scale).collect();
    Ok((ids, types, radius))
}

/// The box of a VTK frame: the file's own (a vtm's Domain block), the bounding-box companion,
/// or else the particles' extent (centre ± radius), all with fixed boundaries.
fn box_of(p: &Points, radius: &[f64], path: &Path) -> BoxBounds {
    if let Some(b) = &p.box_bounds {
        return b.clone();
    }
    if let Some((_, b)) = companion_box(path) {
        return b;
    }
    let mut bounds = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
    for (x, r) in p.xyz.iter().zip(radius) {
        for k in 0..3 {
            bounds[k][0] = bounds[k][0].min(x[k] - r);
            bounds[k][1] = bounds[k][1].max(x[k] + r);
        }
    }
    if p.xyz.is_empty() {
        bounds = [[0.0, 0.0]; 3];
    }
    BoxBounds {
        flags: vec!["ff".into(); 3],
        bounds,
        tilt: None,
    }
}

/// The frame of a VTK particle file, with the checks of the text reader (finite positions,
/// radius > 0, unique ids); messages name the point (0-based, in file order) and its id.
pub(crate) fn atoms(raw: &RawFrame) -> Result<AtomFrame, DumpError> {
    let path = raw.path.as_path();
    let p = read_points(&raw.bytes, path)?;
    let (ids, types, radius) = particle_columns(&p, path)?;
    for (k, (x, r)) in p.xyz.iter().zip(&radius).enumerate() {
        if !(x.iter().all(|v| v.is_finite()) && r.is_finite() && *r > 0.0) {
            return Err(DumpError::Frame {
                path: path.to_path_buf(),
                timestep: raw.timestep,
                msg: format!(
                    "point {k} (id {}): position {x:?} and radius {r} must be finite, radius > 0",
                    ids[k]
                ),
            });
        }
    }
    let index = IdIndex::build(&ids).map_err(|(id, a, b)| DumpError::Frame {
        path: path.to_path_buf(),
        timestep: raw.timestep,
        msg: format!("duplicate particle id {id} (points {a} and {b})"),
    })?;
    Ok(AtomFrame {
        path: raw.path.clone(),
        data_line: 1,
        timestep: raw.timestep,
        box_bounds: box_of(&p, &radius, path),
        ids,
        types,
        pos: p.xyz,
        radius,
        radius_from_dump: true,
        index,
    })
}

/// The contacts of a `dump local/gran/vtk` file of `compute pair/gran/local`: one line cell
/// per contact with the cell arrays `id1`, `id2` and, when the compute has it, `delta` (m).
pub(crate) fn pairs(raw: &RawFrame) -> Result<PairFrame, DumpError> {
    let path = raw.path.as_path();
    let p = read_points(&raw.bytes, path)?;
    let find = |n: &str| p.cell_arrays.iter().find(|a| a.name == n && a.ncomp == 1);
    let (Some(i), Some(j)) = (find("id1"), find("id2")) else {
        let names: Vec<&str> = p.cell_arrays.iter().map(|a| a.name.as_str()).collect();
        return Err(DumpError::syntax(
            path,
            1,
            format!(
                "a VTK file where a pair contact dump was expected, without the `id1` and `id2` cell arrays of `dump local/gran/vtk` (cell arrays: {})",
                if names.is_empty() {
                    "none".into()
                } else {
                    names.join(" ")
                }
            ),
        ));
    };
    let n = i.values.len();
    let ids = |a: &Array| -> Result<Vec<u64>, DumpError> {
        if a.values.len() != n {
            return Err(DumpError::syntax(
                path,
                1,
                "cell arrays of different lengths",
            ));
        }
        a.values
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                if v >= 0.0 && v.fract() == 0.0 && v < 9.007_199_254_740_992e15 {
                    Ok(v as u64)
                } else {
                    Err(DumpError::syntax(
                        path,
                        1,
                        format!("contact {k}: particle id {v} is not a non-negative integer"),
                    ))
                }
            })
            .collect()
    };
    let delta = match find("delta") {
        Some(d) if d.values.len() == n => Some(d.values.clone()),
        Some(_) => {
            return Err(DumpError::syntax(
                path,
                1,
                "cell arrays of different lengths",
            ));
        }
        None => None,
    };
    Ok(PairFrame {
        path: raw.path.clone(),
        data_line: 1,
        timestep: raw.timestep,
        id_i: ids(i)?,
        id_j: ids(j)?,
        delta,
    })
}

/// A header for a VTK frame (for `rca inspect` and the checks): its points, arrays and box.
pub(crate) fn header(raw: &RawFrame) -> Result<Header, DumpError> {
    let path = raw.path.as_path();
    let p = read_points(&raw.bytes, path)?;
    let radius = particle_columns(&p, path).map(|c| c.2).unwrap_or_default();
    let mut columns = vec!["x".to_string(), "y".into(), "z".into()];
    for a in &p.arrays {
        if a.ncomp == 1 {
            columns.push(a.name.clone());
        } else {
            columns.extend((1..=a.ncomp).map(|k| format!("{}[{k}]", a.name)));
        }
    }
    Ok(Header {
        timestep: raw.timestep,
        label: None,
        kind: DumpKind::Atoms,
        n_rows: p.xyz.len(),
        box_bounds: box_of(&p, &radius, path),
        columns,
        data_offset: 0,
        header_lines: 0,
    })
}

#[cfg(test)]
mod name_tests {
    use super::*;

    #[test]
    fn timestep_is_the_last_digits_of_the_name() {
        let t = |s: &str| timestep_from_name(Path::new(s)).map(|x| x.0).ok();
        assert_eq!(t("post/atoms_12500.vtp"), Some(12500));
        assert_eq!(t("dump0.vtk"), Some(0));
        assert_eq!(t("run2/p.00100.vtu"), Some(100));
        assert_eq!(t("run2_atoms_7.vtk"), Some(7));
        assert_eq!(t("atoms.vtk"), None);
    }

    #[test]
    fn sniffing_by_content() {
        assert_eq!(
            sniff(b"# vtk DataFile Version 5.1\nx\nASCII\nDATASET POLYDATA\n"),
            Sniffed::Particles
        );
        assert_eq!(
            sniff(b"# vtk DataFile Version 5.1\nx\nBINARY\nDATASET RECTILINEAR_GRID\n"),
            Sniffed::Other
        );
        assert_eq!(
            sniff(b"<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">"),
            Sniffed::Particles
        );
        assert_eq!(
            sniff(b"<?xml version=\"1.0\"?>\n<VTKFile type=\"RectilinearGrid\">"),
            Sniffed::Other
        );
        assert_eq!(sniff(b"ITEM: TIMESTEP\n0\n"), Sniffed::NotVtk);
        assert_eq!(sniff(b"<?xml version=\"1.0\"?><svg>"), Sniffed::NotVtk);
    }
}
