//! Parsing one raw frame into columns: atoms, pair contacts, wall contacts.
//!
//! Each row goes first through the one-pass scanner (`number::scan_row`: tokens and numbers
//! in one sweep, the columns it skips eight bytes at a time); a row it declines (anything but
//! plain) goes to the full checks, which name the line. A frame of at least 32 768 rows on a
//! pool of two or more threads is cut at line ends into chunks of at least 16 384 rows (up to
//! four per thread), scanned in parallel, each chunk writing its own part of the columns.
//! Anything unusual (a declined row, a row count other than the header's, a missing last
//! newline) sends the whole frame to the sequential parse, so the columns and the errors do
//! not depend on the number of threads.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use crate::header::{BoxBounds, DumpKind, Header, parse_header};
use crate::layout::{LayoutError, LocalLayout, LocalSource};
use crate::number::{Column, parse_f64, parse_id, scan_row, split_row};
use crate::{DumpError, RawFrame};

/// Where the `id type x y z radius` columns are in a `dump custom` row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AtomColumns {
    /// Total columns.
    pub width: usize,
    /// `id`.
    pub id: usize,
    /// `type`.
    pub kind: usize,
    /// `x y z` (or `xu yu zu`).
    pub pos: [usize; 3],
    /// `radius`, or `diameter` when `is_diameter`; `None` when the dump has neither (`dump
    /// atom`): the radii are then NaN for the caller to set ([`AtomFrame::radius_from_dump`]).
    pub radius: Option<usize>,
    /// The size column is a diameter.
    pub is_diameter: bool,
    /// The positions are scaled (`xs ys zs` or `xsu ysu zsu`: fractions of the box edges).
    pub scaled: bool,
}

impl AtomColumns {
    /// Finds the columns rca needs among the names of `ITEM: ATOMS`.
    pub fn find(columns: &[String]) -> Result<Self, LayoutError> {
        let at = |names: &[&str]| columns.iter().position(|c| names.contains(&c.as_str()));
        let need = |names: &[&'static str]| {
            at(names).ok_or_else(|| LayoutError::NoAtomColumn {
                name: names[0],
                columns: columns.to_vec(),
            })
        };
        let id = need(&["id"])?;
        let kind = need(&["type"])?;
        let pos = [
            need(&["x", "xu", "xs", "xsu"])?,
            need(&["y", "yu", "ys", "ysu"])?,
            need(&["z", "zu", "zs", "zsu"])?,
        ];
        let is_scaled = |k: usize| columns[pos[k]].contains('s');
        let scaled = is_scaled(0);
        if (1..3).any(|k| is_scaled(k) != scaled) {
            return Err(LayoutError::MixedScaling(pos.map(|p| columns[p].clone())));
        }
        let (radius, is_diameter) = match (at(&["radius"]), at(&["diameter"])) {
            (Some(r), _) => (Some(r), false),
            (None, Some(d)) => (Some(d), true),
            (None, None) => (None, false),
        };
        Ok(AtomColumns {
            width: columns.len(),
            id,
            kind,
            pos,
            radius,
            is_diameter,
            scaled,
        })
    }
}

/// Positions from scaled coordinates (fractions of the box edge vectors) as LAMMPS'
/// `Domain::lamda2x` computes them: `x = lx·xs + xy·ys + xz·zs + xlo`, `y = ly·ys + yz·zs +
/// ylo`, `z = lz·zs + zlo`, with the cell of [`BoxBounds::cell`].
pub(crate) fn unscale(pos: &mut [[f64; 3]], b: &BoxBounds) {
    let ([xlo, ylo, zlo], [lx, ly, lz], [xy, xz, yz]) = b.cell();
    for p in pos {
        let [a, b, c] = *p;
        *p = [
            lx * a + xy * b + xz * c + xlo,
            ly * b + yz * c + ylo,
            lz * c + zlo,
        ];
    }
}

/// Maps particle ids to row indices.
#[derive(Clone, Debug)]
pub enum IdIndex {
    /// Ids are dense enough for a table: `slots[id − offset]` is the index or `u32::MAX`.
    Dense {
        /// Smallest id.
        offset: u64,
        /// Row index per id.
        slots: Vec<u32>,
    },
    /// Sparse ids.
    Sparse(HashMap<u64, u32>),
}

impl IdIndex {
    /// Builds the index; `Err((id, first_row, second_row))` on a duplicate id.
    pub fn build(ids: &[u64]) -> Result<Self, (u64, usize, usize)> {
        let (Some(&min), Some(&max)) = (ids.iter().min(), ids.iter().max()) else {
            return Ok(IdIndex::Dense {
                offset: 0,
                slots: Vec::new(),
            });
        };
        let span = max - min + 1;
        if span <= 4 * ids.len() as u64 + 1024 {
            let mut slots = vec![u32::MAX; span as usize];
            for (row, &id) in ids.iter().enumerate() {
                let s = &mut slots[(id - min) as usize];
                if *s != u32::MAX {
                    return Err((id, *s as usize, row));
                }
                *s = row as u32;
            }
            Ok(IdIndex::Dense { offset: min, slots })
        } else {
            let mut map = HashMap::with_capacity(ids.len());
            for (row, &id) in ids.iter().enumerate() {
                if let Some(prev) = map.insert(id, row as u32) {
                    return Err((id, prev as usize, row));
                }
            }
            Ok(IdIndex::Sparse(map))
        }
    }

    /// Row index of `id`.
    #[inline]
    pub fn get(&self, id: u64) -> Option<usize> {
        match self {
            IdIndex::Dense { offset, slots } => {
                let k = id.checked_sub(*offset)?;
                let s = *slots.get(usize::try_from(k).ok()?)?;
                (s != u32::MAX).then_some(s as usize)
            }
            IdIndex::Sparse(map) => map.get(&id).map(|&s| s as usize),
        }
    }
}

/// Particles of one `dump custom` frame (only the columns rca uses).
#[derive(Clone, Debug)]
pub struct AtomFrame {
    /// File it came from.
    pub path: Arc<PathBuf>,
    /// Line of the first data row (row `k` is on line `data_line + k`).
    pub data_line: usize,
    /// DEM step.
    pub timestep: u64,
    /// Simulation box.
    pub box_bounds: BoxBounds,
    /// Particle ids.
    pub ids: Vec<u64>,
    /// Atom types.
    pub types: Vec<u32>,
    /// Centres in m.
    pub pos: Vec<[f64; 3]>,
    /// Radii in m (NaN when not `radius_from_dump`).
    pub radius: Vec<f64>,
    /// The dump has a radius (or diameter) column. When it has none (`dump atom`), `radius`
    /// is NaN and the caller must set it (rca-process takes the scene's per-material radius).
    pub radius_from_dump: bool,
    /// id → row.
    pub index: IdIndex,
}

/// Contacts of one `compute pair/gran/local` frame.
#[derive(Clone, Debug)]
pub struct PairFrame {
    /// File it came from.
    pub path: Arc<PathBuf>,
    /// Line of the first data row.
    pub data_line: usize,
    /// DEM step.
    pub timestep: u64,
    /// First particle of each contact.
    pub id_i: Vec<u64>,
    /// Second particle.
    pub id_j: Vec<u64>,
    /// Overlap `r_i + r_j − |x_i − x_j|` in m, when the deck asked for `delta`.
    pub delta: Option<Vec<f64>>,
}

/// Contacts of one `compute wall/gran/local` frame.
#[derive(Clone, Debug)]
pub struct WallFrame {
    /// File it came from.
    pub path: Arc<PathBuf>,
    /// Line of the first data row.
    pub data_line: usize,
    /// DEM step.
    pub timestep: u64,
    /// 0-based mesh index in the mesh fix wall/gran.
    pub mesh: Vec<u32>,
    /// Particle id.
    pub particle: Vec<u64>,
    /// Overlap `r − d` with the triangle in m, when the deck asked for `delta`.
    pub delta: Option<Vec<f64>>,
    /// Distance from the contact point to the particle centre in m, when `pos` was asked for.
    pub distance: Option<Vec<f64>>,
}

fn header_of(raw: &RawFrame, want: DumpKind) -> Result<Header, DumpError> {
    if raw.format == crate::FrameFormat::Vtk {
        return Err(DumpError::syntax(
            &raw.path,
            1,
            "a VTK file where a wall contact dump was expected: LIGGGHTS' `dump local/gran/vtk` of a `compute wall/gran/local` writes the mesh and triangle ids but not the particle's (its id1, id2 arrays), so it cannot say which particle touches; dump the wall compute with `dump local` as text (pair contacts may come from `dump local/gran/vtk`)",
        ));
    }
    let h = parse_header(&raw.bytes, &raw.path, raw.first_line)?;
    if h.kind != want {
        let (w, g) = match want {
            DumpKind::Atoms => (
                "a dump custom of atoms (`ITEM: NUMBER OF ATOMS`)",
                "a dump local",
            ),
            DumpKind::Local => (
                "a dump local (`ITEM: NUMBER OF ENTRIES`)",
                "a dump custom of atoms",
            ),
        };
        return Err(DumpError::syntax(
            &raw.path,
            raw.first_line + 2,
            format!("expected {w}, found {g}"),
        ));
    }
    Ok(h)
}

/// Visits the data rows of a frame: each complete line is offered to `fast` first (which
/// takes a plain row whole and returns true), the others go to `f(state, row_index,
/// line_number, tokens)`. Handles the row-count and column-count checks and truncation.
fn for_rows<'a, T>(
    raw: &'a RawFrame,
    h: &Header,
    width: usize,
    state: &mut T,
    mut fast: impl FnMut(&mut T, &'a [u8]) -> bool,
    mut f: impl FnMut(&mut T, usize, usize, &[&'a [u8]]) -> Result<(), DumpError>,
) -> Result<(), DumpError> {
    let bytes = &raw.bytes[h.data_offset..];
    let data_line = raw.first_line + h.header_lines;
    let mut toks: Vec<&[u8]> = vec![&[][..]; width];
    let mut pos = 0;
    for row in 0..h.n_rows {
        let line_no = data_line + row;
        let truncated = || DumpError::Truncated {
            path: raw.path.to_path_buf(),
            line: raw.first_line,
            timestep: h.timestep,
            expected: h.n_rows,
            found: row,
        };
        if pos >= bytes.len() {
            return Err(truncated());
        }
        let (line, complete) = match memchr::memchr(b'\n', &bytes[pos..]) {
            Some(e) => (&bytes[pos..pos + e], true),
            None => (&bytes[pos..], false),
        };
        pos += line.len() + 1;
        if complete && fast(state, line) {
            continue;
        }
        let n = split_row(line, &mut toks);
        if n != width {
            if !complete && raw.last_in_file {
                return Err(truncated());
            }
            if n == 0 {
                return Err(DumpError::syntax(
                    &raw.path,
                    line_no,
                    format!(
                        "blank line where row {} of {} was expected",
                        row + 1,
                        h.n_rows
                    ),
                ));
            }
            return Err(DumpError::syntax(
                &raw.path,
                line_no,
                format!("expected {width} columns, found {n}"),
            ));
        }
        f(state, row, line_no, &toks)?;
    }
    let rest = bytes.get(pos..).unwrap_or(&[]);
    if let Some(extra) = rest.iter().position(|c| !c.is_ascii_whitespace()) {
        let line = data_line + h.n_rows + memchr::memchr_iter(b'\n', &rest[..extra]).count();
        return Err(DumpError::syntax(
            &raw.path,
            line,
            format!("more rows than the {} the header announces", h.n_rows),
        ));
    }
    Ok(())
}

/// Rows to reserve for a frame whose header announces `h.n_rows` rows of `width` columns: no
/// more than the bytes after the header can hold (a row of `width` tokens takes at least
/// `2·width` bytes with its separators and newline), so a corrupt row count is reported as a
/// truncated frame instead of exhausting memory.
fn row_capacity(raw: &RawFrame, h: &Header, width: usize) -> usize {
    let data = raw.bytes.len().saturating_sub(h.data_offset);
    h.n_rows.min(data / (2 * width.max(1)) + 1)
}

/// Rows per chunk below which a frame is parsed on one thread.
const PAR_ROWS: usize = 16_384;

/// A frame's data rows cut into chunks for the calling rayon pool, each chunk with its row
/// count: `None` when the pool has one thread or the frame is small, or when the lines do not
/// add up to the header's row count or the last one has no newline (the sequential parse then
/// says what is wrong).
fn par_chunks<'a>(raw: &'a RawFrame, h: &Header) -> Option<Vec<(&'a [u8], usize)>> {
    let threads = rayon::current_num_threads();
    if threads < 2 || h.n_rows < 2 * PAR_ROWS {
        return None;
    }
    let data = raw.bytes.get(h.data_offset..)?;
    if !data.ends_with(b"\n") {
        return None;
    }
    let k = (4 * threads).min(h.n_rows / PAR_ROWS).max(2);
    // Chunk boundaries just after a newline (or at the end).
    let mut cuts = vec![0];
    for c in 1..k {
        let at = (data.len() * c / k).max(*cuts.last()?);
        let end = memchr::memchr(b'\n', &data[at..]).map_or(data.len(), |e| at + e + 1);
        cuts.push(end);
    }
    cuts.push(data.len());
    use rayon::prelude::*;
    let chunks: Vec<(&[u8], usize)> = cuts
        .windows(2)
        .collect::<Vec<_>>()
        .par_iter()
        .map(|w| {
            let c = &data[w[0]..w[1]];
            (c, memchr::memchr_iter(b'\n', c).count())
        })
        .collect();
    (chunks.iter().map(|c| c.1).sum::<usize>() == h.n_rows).then_some(chunks)
}

/// `v` cut into consecutive parts of `counts[k]` items, one per chunk; an empty `v` (a column
/// not asked for) gives empty parts.
fn split_counts<'a, T>(mut v: &'a mut [T], counts: &[usize]) -> Vec<&'a mut [T]> {
    let asked = !v.is_empty();
    counts
        .iter()
        .map(|&c| {
            let (part, rest) = std::mem::take(&mut v).split_at_mut(if asked { c } else { 0 });
            v = rest;
            part
        })
        .collect()
}

/// The rows of a frame by the fast path alone, chunk by chunk (from [`par_chunks`], which
/// the caller asks first, before it allocates the columns: a header's row count is only
/// trusted once the chunks hold that many lines) in parallel: `row` turns one
/// line into one value, `store(part, k, value)` puts it at row `k` of a chunk's part of the
/// columns, and `parts(counts)` cuts the columns into one part per chunk (`counts[c]` rows
/// each), so every chunk writes straight into the final columns (no row buffer). `false`
/// when any row is not plain; the rows, when they come, are those the sequential parse
/// gives. The one parallel row loop of atom and local dumps.
fn par_rows<T, P: Send>(
    chunks: &[(&[u8], usize)],
    row: &(impl Fn(&[u8]) -> Option<T> + Sync),
    parts: impl FnOnce(&[usize]) -> Vec<P>,
    store: &(impl Fn(&mut P, usize, T) + Sync),
) -> bool {
    let counts: Vec<usize> = chunks.iter().map(|c| c.1).collect();
    let tasks: Vec<(&[u8], P)> = chunks.iter().map(|c| c.0).zip(parts(&counts)).collect();
    use rayon::prelude::*;
    tasks.into_par_iter().all(|(bytes, mut part)| {
        // Exactly `counts[c]` newline-ended lines (counted by `par_chunks`).
        let mut start = 0;
        for (k, end) in memchr::memchr_iter(b'\n', bytes).enumerate() {
            let Some(v) = row(&bytes[start..end]) else {
                return false;
            };
            store(&mut part, k, v);
            start = end + 1;
        }
        true
    })
}

/// One chunk's part of the atom columns (ids, types, positions, radii).
type AtomPart<'a> = (
    &'a mut [u64],
    &'a mut [u32],
    &'a mut [[f64; 3]],
    &'a mut [f64],
);

/// One chunk's part of the local columns (id 1, id 2, overlap, positions).
type LocalPart<'a> = (
    &'a mut [u64],
    &'a mut [u64],
    &'a mut [f64],
    &'a mut [[f64; 6]],
);

/// The rows of an atom frame by the fast path alone ([`par_rows`]), as columns.
fn par_atom_rows(
    raw: &RawFrame,
    h: &Header,
    row: &(impl Fn(&[u8]) -> Option<(u64, u32, [f64; 3], f64)> + Sync),
) -> Option<AtomRows> {
    let chunks = par_chunks(raw, h)?;
    let n = h.n_rows;
    let (mut ids, mut types, mut pos, mut radius) = (
        vec![0u64; n],
        vec![0u32; n],
        vec![[0.0f64; 3]; n],
        vec![0.0f64; n],
    );
    let ok = par_rows(
        &chunks,
        row,
        |counts| {
            split_counts(&mut ids, counts)
                .into_iter()
                .zip(split_counts(&mut types, counts))
                .zip(split_counts(&mut pos, counts))
                .zip(split_counts(&mut radius, counts))
                .map(|(((i, t), p), r)| (i, t, p, r))
                .collect()
        },
        &|part: &mut AtomPart, k, (id, ty, xyz, rad)| {
            let (i, t, p, r) = part;
            (i[k], t[k], p[k], r[k]) = (id, ty, xyz, rad)
        },
    );
    ok.then_some(AtomRows {
        ids,
        types,
        pos,
        radius,
    })
}

fn bad_number(raw: &RawFrame, line: usize, what: &str, tok: &[u8]) -> DumpError {
    DumpError::syntax(
        &raw.path,
        line,
        format!(
            "expected {what} (a finite number), found {:?}",
            String::from_utf8_lossy(tok)
        ),
    )
}

/// The columns of an atom frame as they are read.
struct AtomRows {
    ids: Vec<u64>,
    types: Vec<u32>,
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
}

impl AtomRows {
    fn with_capacity(n: usize) -> Self {
        AtomRows {
            ids: Vec::with_capacity(n),
            types: Vec::with_capacity(n),
            pos: Vec::with_capacity(n),
            radius: Vec::with_capacity(n),
        }
    }

    #[inline]
    fn push(&mut self, id: u64, ty: u32, p: [f64; 3], r: f64) {
        self.ids.push(id);
        self.types.push(ty);
        self.pos.push(p);
        self.radius.push(r);
    }
}

/// Parses a `dump custom` frame, keeping id, type, position and radius.
///
/// Checks: column count on every row, finite numbers, radius > 0, unique ids.
pub fn parse_atoms(raw: &RawFrame) -> Result<AtomFrame, DumpError> {
    if raw.format == crate::FrameFormat::Vtk {
        return crate::vtk::atoms(raw);
    }
    let h = header_of(raw, DumpKind::Atoms)?;
    let cols = AtomColumns::find(&h.columns).map_err(|e| {
        DumpError::syntax(
            &raw.path,
            raw.first_line + h.header_lines - 1,
            e.to_string(),
        )
    })?;
    let scale = if cols.is_diameter { 0.5 } else { 1.0 };
    // The fast path's plan: what to do with each column up to the last needed one.
    let needed: Vec<usize> = [cols.id, cols.kind, cols.pos[0], cols.pos[1], cols.pos[2]]
        .into_iter()
        .chain(cols.radius)
        .collect();
    let mut plan = vec![Column::Skip; needed.iter().max().map_or(0, |&m| m + 1)];
    plan[cols.id] = Column::Int(0);
    plan[cols.kind] = Column::Int(1);
    for k in 0..3 {
        plan[cols.pos[k]] = Column::Float(k);
    }
    if let Some(rc) = cols.radius {
        plan[rc] = Column::Float(3);
    }
    // Two roles in one column (a header naming a column twice) leave the slow path alone.
    let distinct = plan.iter().filter(|c| **c != Column::Skip).count() == needed.len();
    // One plain row, converted; `None` sends the row to the full checks.
    let row = |line: &[u8]| -> Option<(u64, u32, [f64; 3], f64)> {
        if !distinct {
            return None;
        }
        let (id, ty, p, r) = match cols.radius {
            Some(_) => {
                let ([id, ty], [x, y, z, r]) = scan_row::<2, 4>(line, &plan, cols.width)?;
                // What the slow path would report (a radius ≤ 0, or NaN) goes to it.
                let r = r * scale;
                if r.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                    return None;
                }
                (id, ty, [x, y, z], r)
            }
            None => {
                let ([id, ty], [x, y, z]) = scan_row::<2, 3>(line, &plan, cols.width)?;
                (id, ty, [x, y, z], f64::NAN)
            }
        };
        let ty = u32::try_from(ty).ok()?;
        Some((id, ty, p, r))
    };
    let fast = |rows: &mut AtomRows, line: &[u8]| match row(line) {
        Some((id, ty, p, r)) => {
            rows.push(id, ty, p, r);
            true
        }
        None => false,
    };
    let rows = match par_atom_rows(raw, &h, &row) {
        Some(rows) => rows,
        None => {
            let mut rows = AtomRows::with_capacity(row_capacity(raw, &h, cols.width));
            parse_atom_rows(raw, &h, &cols, scale, &mut rows, &fast)?;
            rows
        }
    };
    let AtomRows {
        ids,
        types,
        mut pos,
        radius,
    } = rows;
    if cols.scaled {
        unscale(&mut pos, &h.box_bounds);
    }
    let mut f = finish_atoms(raw, &h, ids, types, pos, radius)?;
    f.radius_from_dump = cols.radius.is_some();
    Ok(f)
}

/// The sequential parse of an atom frame's rows: the fast path, and the full checks for the
/// rows it declines.
fn parse_atom_rows(
    raw: &RawFrame,
    h: &Header,
    cols: &AtomColumns,
    scale: f64,
    rows: &mut AtomRows,
    fast: &impl Fn(&mut AtomRows, &[u8]) -> bool,
) -> Result<(), DumpError> {
    for_rows(raw, h, cols.width, rows, fast, |rows, _, line, t| {
        let id = parse_id(t[cols.id]).map_err(|e| {
            DumpError::syntax(
                &raw.path,
                line,
                format!(
                    "{}, found {:?}",
                    e.explain(),
                    String::from_utf8_lossy(t[cols.id])
                ),
            )
        })?;
        let ty = parse_id(t[cols.kind])
            .ok()
            .and_then(|v| u32::try_from(v).ok())
            .ok_or_else(|| {
                DumpError::syntax(
                    &raw.path,
                    line,
                    format!(
                        "expected an atom type, found {:?}",
                        String::from_utf8_lossy(t[cols.kind])
                    ),
                )
            })?;
        let mut p = [0.0; 3];
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            p[k] = parse_f64(t[cols.pos[k]])
                .ok_or_else(|| bad_number(raw, line, name, t[cols.pos[k]]))?;
        }
        let Some(rc) = cols.radius else {
            rows.push(id, ty, p, f64::NAN);
            return Ok(());
        };
        let r = parse_f64(t[rc]).ok_or_else(|| bad_number(raw, line, "the radius", t[rc]))? * scale;
        if r <= 0.0 {
            return Err(DumpError::syntax(
                &raw.path,
                line,
                format!("particle {id} has radius {r} m; radii must be positive"),
            ));
        }
        rows.push(id, ty, p, r);
        Ok(())
    })
}

/// The id index and the frame, from its columns.
fn finish_atoms(
    raw: &RawFrame,
    h: &Header,
    ids: Vec<u64>,
    types: Vec<u32>,
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
) -> Result<AtomFrame, DumpError> {
    let data_line = raw.first_line + h.header_lines;
    let index = IdIndex::build(&ids).map_err(|(id, a, b)| {
        DumpError::syntax(
            &raw.path,
            data_line + b,
            format!(
                "duplicate particle id {id} (first on line {})",
                data_line + a
            ),
        )
    })?;
    Ok(AtomFrame {
        path: raw.path.clone(),
        data_line,
        timestep: h.timestep,
        box_bounds: h.box_bounds.clone(),
        ids,
        types,
        pos,
        radius,
        radius_from_dump: true,
        index,
    })
}

struct LocalRows {
    h: Header,
    ids: [Vec<u64>; 2],
    delta: Option<Vec<f64>>,
    pos: Option<Vec<[f64; 6]>>,
}

/// The rows of a local dump frame laid out as `layout` (or as the part of it the header's
/// `c_ID[n]` names select): the two ids, the overlap when the layout has it, and the six
/// positions when it has them and `want_pos`.
fn parse_local(
    raw: &RawFrame,
    layout: &LocalLayout,
    want_pos: bool,
) -> Result<LocalRows, DumpError> {
    let h = header_of(raw, DumpKind::Local)?;
    let selected = select_columns(raw, &h, layout)?;
    let layout = selected.as_ref().unwrap_or(layout);
    check_column_count(raw, &h, layout)?;
    let want_delta = layout.delta.is_some();
    let want_pos = want_pos && layout.pos.is_some();
    let pos_base = pos_block(layout);
    let (plan, distinct) = local_plan(layout, want_delta, want_pos, pos_base);
    // One plain row, converted; `None` sends the row to the full checks.
    let row = |line: &[u8]| {
        if !distinct {
            return None;
        }
        scan_row::<2, 7>(line, &plan, layout.width)
    };
    if let Some(cols) = par_local_rows(raw, &h, want_delta, want_pos, &row) {
        let LocalCols { ids, delta, pos } = cols;
        return Ok(LocalRows { h, ids, delta, pos });
    }
    let fast = |rows: &mut LocalCols, line: &[u8]| match row(line) {
        Some((ints, floats)) => {
            rows.push(ints, floats);
            true
        }
        None => false,
    };
    let n = row_capacity(raw, &h, layout.width);
    let mut rows = LocalCols {
        ids: [Vec::with_capacity(n), Vec::with_capacity(n)],
        delta: want_delta.then(|| Vec::with_capacity(n)),
        pos: want_pos.then(|| Vec::with_capacity(n)),
    };
    parse_local_rows(raw, &h, layout, pos_base, &mut rows, &fast)
        .map_err(|e| selection_hint(e, selected.is_some(), layout.source))?;
    let LocalCols { ids, delta, pos } = rows;
    Ok(LocalRows { h, ids, delta, pos })
}

/// A row error of a dump whose header's `c_ID[n]` columns were read as a selection of the
/// scene's keywords, with what that assumed: when the deck's compute was given other
/// keywords (and the scene none), the columns mean something else and the error names a
/// value, not the cause.
fn selection_hint(e: DumpError, selected: bool, source: LocalSource) -> DumpError {
    match e {
        DumpError::Syntax { path, line, msg } if selected => DumpError::Syntax {
            path,
            line,
            msg: format!(
                "{msg} (the header's c_ID[n] columns were read as those columns of the scene's {0}, LIGGGHTS' default set if the scene gives none; if the deck's compute has other keywords, list them in [dump] {0})",
                keywords_setting(source)
            ),
        },
        e => e,
    }
}

/// The scene's setting that gives a compute's keywords (for error messages).
fn keywords_setting(source: LocalSource) -> &'static str {
    match source {
        LocalSource::Pair => "pair_keywords",
        LocalSource::Wall => "wall_keywords",
    }
}

/// The layout of a dump of some of the compute's columns (`c_ID[n]` names in the header) in
/// any order; `None` when the header names all of them in order, or not by `c_ID[n]`.
fn select_columns(
    raw: &RawFrame,
    h: &Header,
    layout: &LocalLayout,
) -> Result<Option<LocalLayout>, DumpError> {
    let header_line = raw.first_line + h.header_lines - 1;
    match crate::layout::compute_columns(&h.columns) {
        Some(cols) if cols.iter().any(|&c| c >= layout.width) => Err(DumpError::syntax(
            &raw.path,
            header_line,
            format!(
                "the dump names compute column {} but the scene's {} give {} columns; list the keywords the deck passed to the compute",
                cols.iter().max().map_or(0, |c| c + 1),
                keywords_setting(layout.source),
                layout.width
            ),
        )),
        Some(cols) if cols.iter().copied().ne(0..layout.width) => layout
            .select(&cols)
            .map(Some)
            .map_err(|e| DumpError::syntax(&raw.path, header_line, e.to_string())),
        _ => Ok(None),
    }
}

/// Checks that the header has as many columns as `layout`.
fn check_column_count(raw: &RawFrame, h: &Header, layout: &LocalLayout) -> Result<(), DumpError> {
    if h.columns.len() != layout.width {
        return Err(DumpError::syntax(
            &raw.path,
            raw.first_line + h.header_lines - 1,
            format!(
                "the dump has {} columns but the scene's {} give {}; list the keywords the deck passed to the compute",
                h.columns.len(),
                keywords_setting(layout.source),
                layout.width
            ),
        ));
    }
    Ok(())
}

/// The first of the six position columns: the layout's `pos` for a pair compute; three
/// columns before it for a wall compute (whose `pos` is the particle centre, after the
/// contact point).
fn pos_block(layout: &LocalLayout) -> Option<usize> {
    layout.pos.map(|c| {
        if layout.source == LocalSource::Wall {
            c - 3
        } else {
            c
        }
    })
}

/// The fast path's plan for a local dump: the two ids as integers, the overlap as float 0
/// and the six positions from `pos_base` as floats 1–6, when asked for; and whether every
/// column has at most one role (if not, every row takes the slow path).
fn local_plan(
    layout: &LocalLayout,
    want_delta: bool,
    want_pos: bool,
    pos_base: Option<usize>,
) -> (Vec<Column>, bool) {
    let mut needed: Vec<(usize, Column)> = vec![
        (layout.ids[0], Column::Int(0)),
        (layout.ids[1], Column::Int(1)),
    ];
    if let (Some(c), true) = (layout.delta, want_delta) {
        needed.push((c, Column::Float(0)));
    }
    if let (Some(base), true) = (pos_base, want_pos) {
        needed.extend((0..6).map(|k| (base + k, Column::Float(1 + k))));
    }
    let mut plan = vec![Column::Skip; needed.iter().map(|n| n.0 + 1).max().unwrap_or(0)];
    for &(c, role) in &needed {
        plan[c] = role;
    }
    let distinct = plan.iter().filter(|c| **c != Column::Skip).count() == needed.len();
    (plan, distinct)
}

/// The sequential parse of a local frame's rows into `rows` (whose overlap and positions are
/// `Some` when wanted): the fast path, and the full checks for the rows it declines.
fn parse_local_rows(
    raw: &RawFrame,
    h: &Header,
    layout: &LocalLayout,
    pos_base: Option<usize>,
    rows: &mut LocalCols,
    fast: &impl Fn(&mut LocalCols, &[u8]) -> bool,
) -> Result<(), DumpError> {
    for_rows(raw, h, layout.width, rows, fast, |rows, _, line, t| {
        for k in 0..2 {
            let tok = t[layout.ids[k]];
            let v = parse_id(tok).map_err(|e| {
                DumpError::syntax(
                    &raw.path,
                    line,
                    format!(
                        "column {}: {}, found {:?}",
                        layout.ids[k] + 1,
                        e.explain(),
                        String::from_utf8_lossy(tok)
                    ),
                )
            })?;
            rows.ids[k].push(v);
        }
        if let (Some(d), Some(c)) = (rows.delta.as_mut(), layout.delta) {
            d.push(parse_f64(t[c]).ok_or_else(|| bad_number(raw, line, "delta", t[c]))?);
        }
        if let (Some(p), Some(base)) = (rows.pos.as_mut(), pos_base) {
            let mut v = [0.0; 6];
            for k in 0..6 {
                v[k] = parse_f64(t[base + k])
                    .ok_or_else(|| bad_number(raw, line, "a position", t[base + k]))?;
            }
            p.push(v);
        }
        Ok(())
    })
}

/// The columns of a local dump as they are read.
struct LocalCols {
    ids: [Vec<u64>; 2],
    delta: Option<Vec<f64>>,
    pos: Option<Vec<[f64; 6]>>,
}

impl LocalCols {
    /// One row from the fast path's values (ids; overlap, then the six positions).
    fn push(&mut self, ints: [u64; 2], floats: [f64; 7]) {
        self.ids[0].push(ints[0]);
        self.ids[1].push(ints[1]);
        if let Some(d) = self.delta.as_mut() {
            d.push(floats[0]);
        }
        if let Some(p) = self.pos.as_mut() {
            p.push(six(&floats));
        }
    }
}

fn six(f: &[f64; 7]) -> [f64; 6] {
    [f[1], f[2], f[3], f[4], f[5], f[6]]
}

/// The rows of a local dump by the fast path alone ([`par_rows`]), as columns.
fn par_local_rows(
    raw: &RawFrame,
    h: &Header,
    want_delta: bool,
    want_pos: bool,
    row: &(impl Fn(&[u8]) -> Option<([u64; 2], [f64; 7])> + Sync),
) -> Option<LocalCols> {
    let chunks = par_chunks(raw, h)?;
    let n = h.n_rows;
    let (mut a, mut b) = (vec![0u64; n], vec![0u64; n]);
    let mut delta = vec![0.0f64; if want_delta { n } else { 0 }];
    let mut pos = vec![[0.0f64; 6]; if want_pos { n } else { 0 }];
    let ok = par_rows(
        &chunks,
        row,
        |counts| {
            split_counts(&mut a, counts)
                .into_iter()
                .zip(split_counts(&mut b, counts))
                .zip(split_counts(&mut delta, counts))
                .zip(split_counts(&mut pos, counts))
                .map(|(((a, b), d), p)| (a, b, d, p))
                .collect()
        },
        &|part: &mut LocalPart, k, (ints, floats): ([u64; 2], [f64; 7])| {
            let (a, b, d, p) = part;
            (a[k], b[k]) = (ints[0], ints[1]);
            if want_delta {
                d[k] = floats[0];
            }
            if want_pos {
                p[k] = six(&floats);
            }
        },
    );
    ok.then_some(LocalCols {
        ids: [a, b],
        delta: want_delta.then_some(delta),
        pos: want_pos.then_some(pos),
    })
}

/// Parses a `compute pair/gran/local` frame laid out as `layout`.
pub fn parse_pairs(raw: &RawFrame, layout: &LocalLayout) -> Result<PairFrame, DumpError> {
    if raw.format == crate::FrameFormat::Vtk {
        return crate::vtk::pairs(raw);
    }
    let rows = parse_local(raw, layout, false)?;
    let [id_i, id_j] = rows.ids;
    Ok(PairFrame {
        path: raw.path.clone(),
        data_line: raw.first_line + rows.h.header_lines,
        timestep: rows.h.timestep,
        id_i,
        id_j,
        delta: rows.delta,
    })
}

/// Parses a `compute wall/gran/local` frame laid out as `layout`.
pub fn parse_walls(raw: &RawFrame, layout: &LocalLayout) -> Result<WallFrame, DumpError> {
    let rows = parse_local(raw, layout, layout.delta.is_none())?;
    let [mesh, particle] = rows.ids;
    let data_line = raw.first_line + rows.h.header_lines;
    let mesh = mesh
        .into_iter()
        .enumerate()
        .map(|(k, m)| {
            u32::try_from(m).map_err(|_| {
                DumpError::syntax(
                    &raw.path,
                    data_line + k,
                    format!("mesh id {m} out of range"),
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let distance = rows.pos.map(|p| {
        p.iter()
            .map(|v| ((v[0] - v[3]).powi(2) + (v[1] - v[4]).powi(2) + (v[2] - v[5]).powi(2)).sqrt())
            .collect()
    });
    Ok(WallFrame {
        path: raw.path.clone(),
        data_line,
        timestep: rows.h.timestep,
        mesh,
        particle,
        delta: rows.delta,
        distance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(text: &str, last: bool) -> RawFrame {
        RawFrame {
            path: Arc::new(PathBuf::from("t.dump")),
            first_line: 1,
            timestep: 0,
            bytes: text.as_bytes().to_vec(),
            last_in_file: last,
            format: crate::FrameFormat::Text,
        }
    }

    /// A frame of `n` rows (radius in column 6 of 8), with `edit(row, line)` applied.
    fn big_frame(n: usize, edit: impl Fn(usize, String) -> String) -> String {
        let mut s = format!(
            "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z radius vx mass\n"
        );
        for k in 0..n {
            let x = (k as f64 * 0.618_033_988_749_895).fract();
            let line = format!(
                "{} {} {x:.17e} {:.17} {} 0.0{} -1.5e-3 2",
                k + 1,
                1 + k % 3,
                1.0 - x,
                k as f64 * 1e-5,
                5 + k % 4
            );
            s.push_str(&edit(k, line));
            s.push('\n');
        }
        s
    }

    fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(f)
    }

    #[test]
    fn chunked_parallel_parse_equals_the_sequential_one() {
        let n = 3 * PAR_ROWS + 17;
        // Plain rows; rows the fast path declines but that are valid (an id written as a
        // float, a tab, CR line ends); bad rows in the middle and at the end; a row too many.
        let cases: Vec<(&str, String)> = vec![
            ("plain", big_frame(n, |_, l| l)),
            (
                "unusual but valid",
                big_frame(n, |k, l| match k % 9973 {
                    5 => l.replacen(' ', ".0 ", 1),
                    6 => l.replace(' ', "\t"),
                    7 => l + "\r",
                    _ => l,
                }),
            ),
            (
                "bad number in the middle",
                big_frame(n, |k, l| {
                    if k == 2 * PAR_ROWS + 3 {
                        l.replacen(" 0.0", " 0.0.1", 1)
                    } else {
                        l
                    }
                }),
            ),
            (
                "negative radius near the end",
                big_frame(n, |k, l| {
                    if k == n - 2 {
                        l.replacen(" 0.0", " -0.0", 1)
                    } else {
                        l
                    }
                }),
            ),
            (
                "a row too many",
                big_frame(n, |_, l| l) + "9999999 1 0 0 0 1 0 0\n",
            ),
            (
                "a column short",
                big_frame(n, |k, l| {
                    if k == PAR_ROWS {
                        l.rsplit_once(' ').map_or(l.clone(), |(a, _)| a.to_string())
                    } else {
                        l
                    }
                }),
            ),
        ];
        // The plain frame does take the chunked path on several threads (and not on one).
        let plain = raw(&cases[0].1, true);
        let h = header_of(&plain, DumpKind::Atoms).unwrap();
        assert!(in_pool(3, || par_chunks(&plain, &h)).is_some_and(|c| c.len() >= 2));
        assert!(in_pool(1, || par_chunks(&plain, &h)).is_none());
        for (what, text) in cases {
            for last in [true, false] {
                let r = raw(&text, last);
                let one = in_pool(1, || parse_atoms(&r));
                let three = in_pool(3, || parse_atoms(&r));
                match (one, three) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(a.ids, b.ids, "{what}");
                        assert_eq!(a.types, b.types, "{what}");
                        assert_eq!(a.pos, b.pos, "{what}");
                        assert_eq!(a.radius, b.radius, "{what}");
                        assert_eq!(a.ids.len(), n, "{what}");
                    }
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
                    (a, b) => panic!(
                        "{what}: {:?} vs {:?}",
                        a.map(|f| f.ids.len()),
                        b.map(|f| f.ids.len())
                    ),
                }
            }
        }
        // The plain case is parsed, and the bad ones fail, where they should.
        let r = raw(
            &big_frame(n, |k, l| {
                if k == 2 * PAR_ROWS + 3 {
                    l.replacen(" 0.0", " 0.0.1", 1)
                } else {
                    l
                }
            }),
            true,
        );
        let e = in_pool(3, || parse_atoms(&r)).unwrap_err().to_string();
        assert!(e.contains(&format!(":{}:", 10 + 2 * PAR_ROWS + 3)), "{e}");
    }

    #[test]
    fn chunked_parallel_local_parse_equals_the_sequential_one() {
        let layout =
            LocalLayout::from_keywords(LocalSource::Pair, &["pos", "id", "delta"]).expect("layout");
        let n = 3 * PAR_ROWS + 5;
        let frame = |edit: &dyn Fn(usize, String) -> String| {
            let mut s = format!(
                "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ENTRIES\n{n}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ENTRIES {}\n",
                (1..=layout.width)
                    .map(|k| format!("c_p[{k}]"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            for k in 0..n {
                let line = format!(
                    "0.1 0.2 0.3 0.4 0.5 0.{} {} {} 0 {:.17e}",
                    k % 10,
                    k + 1,
                    k + 2,
                    (k as f64 + 0.5) * 1e-7
                );
                s.push_str(&edit(k, line));
                s.push('\n');
            }
            s
        };
        let plain = raw(&frame(&|_, l| l), true);
        let h = header_of(&plain, DumpKind::Local).unwrap();
        assert!(in_pool(3, || par_chunks(&plain, &h)).is_some_and(|c| c.len() >= 2));
        for (what, text) in [
            ("plain", frame(&|_, l| l)),
            (
                "float id",
                frame(&|k, l| {
                    if k == 40_000 {
                        l.replacen(" 0 ", ".0 0 ", 1)
                    } else {
                        l
                    }
                }),
            ),
            (
                "bad overlap",
                frame(&|k, l| if k == 2 * PAR_ROWS { l + "x" } else { l }),
            ),
        ] {
            let r = raw(&text, true);
            let one = in_pool(1, || parse_pairs(&r, &layout));
            let three = in_pool(3, || parse_pairs(&r, &layout));
            match (one, three) {
                (Ok(a), Ok(b)) => {
                    assert_eq!(
                        (&a.id_i, &a.id_j, &a.delta),
                        (&b.id_i, &b.id_j, &b.delta),
                        "{what}"
                    );
                    assert_eq!(a.id_i.len(), n, "{what}");
                }
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
                (a, b) => panic!(
                    "{what}: {:?} vs {:?}",
                    a.map(|f| f.id_i.len()),
                    b.map(|f| f.id_i.len())
                ),
            }
        }
    }

    const HEAD: &str = "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z radius vx \n";

    #[test]
    fn atoms_roundtrip() {
        let f = parse_atoms(&raw(
            &format!("{HEAD}5 1 0.1 0.2 0.3 0.01 9 \n3 2 1e-3 -2 3.25 0.02 0 \n"),
            true,
        ))
        .unwrap();
        assert_eq!(f.ids, [5, 3]);
        assert_eq!(f.types, [1, 2]);
        assert_eq!(f.pos[1], [1e-3, -2.0, 3.25]);
        assert_eq!(f.radius, [0.01, 0.02]);
        assert_eq!(f.index.get(3), Some(1));
        assert_eq!(f.index.get(4), None);
        assert_eq!(f.data_line, 10);
    }

    fn err(body: &str, last: bool) -> String {
        parse_atoms(&raw(&format!("{HEAD}{body}"), last))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn atoms_errors_name_line_and_cause() {
        assert_eq!(
            err("1 1 0 0 0 0.01 0\n1 1 0 0 1 0.01 0\n", true),
            "t.dump:11: duplicate particle id 1 (first on line 10)"
        );
        assert_eq!(
            err("1 1 0 0 0 0.01 0\n2 1 0 0 1 0.01\n", false),
            "t.dump:11: expected 7 columns, found 6"
        );
        assert_eq!(
            err("1 1 nan 0 0 0.01 0\n2 1 0 0 1 0.01 0\n", true),
            "t.dump:10: expected x (a finite number), found \"nan\""
        );
        assert_eq!(
            err("1 1 0 0 0 -0.01 0\n2 1 0 0 1 0.01 0\n", true),
            "t.dump:10: particle 1 has radius -0.01 m; radii must be positive"
        );
        assert_eq!(
            err("1 1 0 0 0 0.01 0\n2 1 0 0 1 0.01 0\n3 1 0 0 0 1 1\n", true),
            "t.dump:12: more rows than the 2 the header announces"
        );
        let t = parse_atoms(&raw(&format!("{HEAD}1 1 0 0 0 0.01 0\n2 1 0 0"), true)).unwrap_err();
        assert!(t.is_truncated(), "{t}");
        let t = parse_atoms(&raw(&format!("{HEAD}1 1 0 0 0 0.01 0\n"), true)).unwrap_err();
        assert!(t.is_truncated(), "{t}");
    }

    /// A header announcing more rows than could fit in memory made the parsers reserve that
    /// many rows up front: a `capacity overflow` panic, or for ~1e12 rows an allocation
    /// failure that aborts the process (reproduced with the `fuzz/` atom_dump target), instead
    /// of a truncated frame.
    #[test]
    fn huge_row_count_is_truncation_not_allocation() {
        for count in [
            "4611686018427387904",
            "999999999999",
            "18446744073709551615",
        ] {
            let text =
                HEAD.replace("ATOMS\n2\n", &format!("ATOMS\n{count}\n")) + "1 1 0 0 0 0.01 0\n";
            let e = parse_atoms(&raw(&text, true)).unwrap_err();
            assert!(e.is_truncated(), "{e}");
            let e = parse_atoms(&raw(&text, false)).unwrap_err();
            assert!(e.is_truncated(), "{e}");
        }
        let pl = LocalLayout::from_keywords(LocalSource::Pair, &["id", "delta"]).unwrap();
        let wl = LocalLayout::from_keywords(LocalSource::Wall, &["pos", "id"]).unwrap();
        for (layout, cols) in [(&pl, 4), (&wl, 9)] {
            let names: Vec<String> = (1..=cols).map(|k| format!("c_p[{k}]")).collect();
            let text = format!(
                "ITEM: TIMESTEP\n9\nITEM: NUMBER OF ENTRIES\n4611686018427387904\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ENTRIES {}\n{}\n",
                names.join(" "),
                vec!["1"; cols].join(" ")
            );
            let e = parse_pairs(&raw(&text, true), layout).unwrap_err();
            assert!(e.is_truncated(), "{e}");
            let e = parse_walls(&raw(&text, true), layout).unwrap_err();
            assert!(e.is_truncated(), "{e}");
        }
    }

    #[test]
    fn empty_frame_and_diameter() {
        let text = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z diameter \n";
        let f = parse_atoms(&raw(text, true)).unwrap();
        assert!(f.ids.is_empty());
        let text = text.replace("ATOMS\n0", "ATOMS\n1").to_string() + "1 1 0 0 0 0.5\n";
        assert_eq!(parse_atoms(&raw(&text, true)).unwrap().radius, [0.25]);
    }

    #[test]
    fn pair_and_wall_frames() {
        let pl = LocalLayout::from_keywords(
            LocalSource::Pair,
            &["pos", "id", "force", "contactArea", "delta"],
        )
        .unwrap();
        let text = "ITEM: TIMESTEP\n9\nITEM: NUMBER OF ENTRIES\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ENTRIES c_p[1] c_p[2] c_p[3] c_p[4] c_p[5] c_p[6] c_p[7] c_p[8] c_p[9] c_p[10] c_p[11] c_p[12] c_p[13] c_p[14] \n0 0 0 1 0 0 12 7 0 1 2 3 1e-5 1.5e-7 \n";
        let p = parse_pairs(&raw(text, true), &pl).unwrap();
        assert_eq!(
            (p.id_i[0], p.id_j[0], p.delta.as_ref().unwrap()[0]),
            (12, 7, 1.5e-7)
        );
        let wl = LocalLayout::from_keywords(
            LocalSource::Wall,
            &["pos", "id", "force", "contactArea", "delta"],
        )
        .unwrap();
        let w = parse_walls(&raw(&text.replace("12 7 0", "1 2 1732"), true), &wl).unwrap();
        assert_eq!((w.mesh[0], w.particle[0]), (1, 1732));
        let short = LocalLayout::from_keywords(LocalSource::Pair, &["id", "delta"]).unwrap();
        let e = parse_pairs(&raw(text, true), &short)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("compute column 14 but the scene's pair_keywords give 4 columns"),
            "{e}"
        );
        let e = parse_atoms(&raw(text, true)).unwrap_err().to_string();
        assert!(e.contains("expected a dump custom of atoms"), "{e}");
    }
}

#[cfg(test)]
mod scaled_tests {
    use super::*;

    fn raw(text: &str) -> RawFrame {
        RawFrame {
            path: Arc::new(PathBuf::from("t.dump")),
            first_line: 1,
            timestep: 0,
            bytes: text.as_bytes().to_vec(),
            last_in_file: true,
            format: crate::FrameFormat::Text,
        }
    }

    #[test]
    fn scaled_positions_in_orthogonal_and_triclinic_boxes() {
        let pts = [
            [0.01, 0.02, 0.03],
            [-0.004, 0.055, 0.09],
            [0.049, -0.001, 0.0],
        ];
        for (tilt, cols) in [
            ([0.0, 0.0, 0.0], "xs ys zs"),
            ([0.012, -0.007, 0.005], "xsu ysu zsu"),
        ] {
            let [xy, xz, yz] = tilt;
            let (xlo, xhi, ylo, yhi, zlo, zhi) = (-0.01, 0.05, 0.0, 0.06, 0.0, 0.1);
            let bounds = if tilt == [0.0; 3] {
                format!("ITEM: BOX BOUNDS pp pp ff\n{xlo} {xhi}\n{ylo} {yhi}\n{zlo} {zhi}\n")
            } else {
                let lo = xlo + 0.0f64.min(xy).min(xz).min(xy + xz);
                let hi = xhi + 0.0f64.max(xy).max(xz).max(xy + xz);
                format!(
                    "ITEM: BOX BOUNDS xy xz yz pp pp ff\n{lo} {hi} {xy}\n{} {} {xz}\n{zlo} {zhi} {yz}\n",
                    ylo + 0.0f64.min(yz),
                    yhi + 0.0f64.max(yz)
                )
            };
            let mut text = format!(
                "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\n{bounds}ITEM: ATOMS id type {cols} radius\n"
            );
            for (k, p) in pts.iter().enumerate() {
                let zs = (p[2] - zlo) / (zhi - zlo);
                let ys = (p[1] - ylo - yz * zs) / (yhi - ylo);
                let xs = (p[0] - xlo - xy * ys - xz * zs) / (xhi - xlo);
                text += &format!("{} 1 {xs:.17e} {ys:.17e} {zs:.17e} 0.005\n", k + 1);
            }
            let f = parse_atoms(&raw(&text)).unwrap();
            for (got, want) in f.pos.iter().zip(&pts) {
                for k in 0..3 {
                    assert!(
                        (got[k] - want[k]).abs() < 1e-16,
                        "{cols}: {got:?} vs {want:?}"
                    );
                }
            }
        }
        let mixed = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type xs y zs radius\n";
        let e = parse_atoms(&raw(mixed)).unwrap_err().to_string();
        assert!(e.contains("mixes scaled"), "{e}");
    }
}
