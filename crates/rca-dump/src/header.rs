//! The `ITEM:` header of one frame, parsed with nom.
//!
//! ```text
//! ITEM: TIMESTEP
//! 46000
//! ITEM: LABEL            (optional, from dump_modify label)
//! mylabel
//! ITEM: NUMBER OF ATOMS  (dump custom; dump local says ENTRIES or its label)
//! 2903
//! ITEM: BOX BOUNDS ff ff ff        (triclinic: BOX BOUNDS xy xz yz ff ff ff, 3 numbers a line)
//! -0.1 0.1
//! -0.1 0.1
//! -0.01 0.46
//! ITEM: ATOMS id type x y z radius (trailing space tolerated)
//! ```

use nom::{
    IResult, Parser,
    bytes::complete::{tag, take_till},
    character::complete::{digit1, space0, space1},
    combinator::{all_consuming, map_res, opt},
    multi::separated_list1,
    number::complete::double,
    sequence::{preceded, terminated},
};
use std::path::Path;

use crate::DumpError;

/// Which dump style a frame is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DumpKind {
    /// `dump custom` of atoms (`NUMBER OF ATOMS`, `ITEM: ATOMS`).
    Atoms,
    /// `dump local` (`NUMBER OF ENTRIES` or a label).
    Local,
}

/// Simulation box, in m. `tilt` is `Some([xy, xz, yz])` for triclinic boxes.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxBounds {
    /// Boundary flags per axis as written (`ff`, `pp`, `fm`, …).
    pub flags: Vec<String>,
    /// `[lo, hi]` per axis in m.
    pub bounds: [[f64; 2]; 3],
    /// Tilt factors for triclinic boxes, m.
    pub tilt: Option<[f64; 3]>,
}

impl BoxBounds {
    /// The cell itself: its lower corner `[xlo, ylo, zlo]`, edge lengths `[lx, ly, lz]` and
    /// tilt factors `[xy, xz, yz]`, m (LAMMPS' edge vectors `(lx, 0, 0)`, `(xy, ly, 0)`,
    /// `(xz, yz, lz)`). A triclinic dump's BOX BOUNDS are the bounding box of the tilted
    /// cell, so the cell's own bounds are `xlo = xlo_bound − min(0, xy, xz, xy + xz)`,
    /// `xhi = xhi_bound − max(0, xy, xz, xy + xz)`, `ylo = ylo_bound − min(0, yz)`, … (the
    /// inverse of LAMMPS' `dump custom` header); an orthogonal box is its bounds.
    pub fn cell(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let [xy, xz, yz] = self.tilt.unwrap_or([0.0; 3]);
        let [[xlb, xhb], [ylb, yhb], [zlo, zhi]] = self.bounds;
        let xlo = xlb - 0.0f64.min(xy).min(xz).min(xy + xz);
        let xhi = xhb - 0.0f64.max(xy).max(xz).max(xy + xz);
        let ylo = ylb - 0.0f64.min(yz);
        let yhi = yhb - 0.0f64.max(yz);
        (
            [xlo, ylo, zlo],
            [xhi - xlo, yhi - ylo, zhi - zlo],
            [xy, xz, yz],
        )
    }
}

/// A parsed frame header.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// DEM step number.
    pub timestep: u64,
    /// `ITEM: LABEL` text, when present.
    pub label: Option<String>,
    /// Dump style.
    pub kind: DumpKind,
    /// Rows announced.
    pub n_rows: usize,
    /// The box.
    pub box_bounds: BoxBounds,
    /// Column names of the data section.
    pub columns: Vec<String>,
    /// Byte offset of the first data row inside the frame.
    pub data_offset: usize,
    /// Number of header lines (the first data row is on frame line + this).
    pub header_lines: usize,
}

type Res<'a, T> = IResult<&'a [u8], T>;

fn uint(input: &[u8]) -> Res<'_, u64> {
    map_res(digit1, |d: &[u8]| {
        std::str::from_utf8(d).unwrap_or("x").parse::<u64>()
    })
    .parse(input)
}

fn token(input: &[u8]) -> Res<'_, &[u8]> {
    take_till(|c: u8| c == b' ' || c == b'\t' || c == b'\r')(input)
}

fn words(input: &[u8]) -> Res<'_, Vec<&[u8]>> {
    terminated(separated_list1(space1, token), space0).parse(input)
}

fn int_line(input: &[u8]) -> Res<'_, u64> {
    all_consuming(terminated(preceded(space0, uint), space0)).parse(input)
}

fn floats_line(input: &[u8]) -> Res<'_, Vec<f64>> {
    all_consuming(preceded(
        space0,
        terminated(separated_list1(space1, double), space0),
    ))
    .parse(input)
}

/// Splits `bytes` into lines, yielding (line without `\n`/`\r`, offset after it).
struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Lines<'a> {
    fn next_line(&mut self) -> Option<&'a [u8]> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let (line, adv) = match memchr::memchr(b'\n', rest) {
            Some(i) => (&rest[..i], i + 1),
            None => (rest, rest.len()),
        };
        self.pos += adv;
        Some(line.strip_suffix(b"\r").unwrap_or(line))
    }
}

fn lossy(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Parses the header of a frame starting at `bytes[0]`. `path` and `first_line` (1-based line
/// of `ITEM: TIMESTEP`) are for error messages only.
pub(crate) fn parse_header(
    bytes: &[u8],
    path: &Path,
    first_line: usize,
) -> Result<Header, DumpError> {
    let mut lines = HeaderLines {
        lines: Lines { bytes, pos: 0 },
        path,
        first_line,
        n: 0,
    };
    let timestep = read_timestep(&mut lines)?;
    let (label, kind) = read_label_and_kind(&mut lines)?;
    let n_rows = read_row_count(&mut lines)?;
    let box_bounds = read_box_bounds(&mut lines)?;
    let columns = read_columns(&mut lines, kind)?;
    Ok(Header {
        timestep,
        label,
        kind,
        n_rows,
        box_bounds,
        columns,
        data_offset: lines.lines.pos,
        header_lines: lines.n,
    })
}

/// The lines of a frame header, numbered for error messages.
struct HeaderLines<'a, 'p> {
    lines: Lines<'a>,
    path: &'p Path,
    /// Line number of the first line.
    first_line: usize,
    /// Lines read so far.
    n: usize,
}

impl<'a> HeaderLines<'a, '_> {
    /// The next line and its line number; past the last one, a truncated header that
    /// expected `what` there.
    fn next(&mut self, what: &str) -> Result<(&'a [u8], usize), DumpError> {
        let l = self
            .lines
            .next_line()
            .ok_or_else(|| DumpError::TruncatedHeader {
                path: self.path.to_path_buf(),
                line: self.first_line + self.n,
                expected: what.to_string(),
            })?;
        self.n += 1;
        Ok((l, self.first_line + self.n - 1))
    }

    /// The error of line `line`, which is `got` where `expected` should be.
    fn err(&self, line: usize, expected: &str, got: &[u8]) -> DumpError {
        DumpError::syntax(
            self.path,
            line,
            format!("expected {expected}, found {:?}", lossy(got)),
        )
    }
}

/// `ITEM: TIMESTEP` and the timestep on the next line.
fn read_timestep(lines: &mut HeaderLines) -> Result<u64, DumpError> {
    let (l, ln) = lines.next("ITEM: TIMESTEP")?;
    if l.trim_ascii_end() != b"ITEM: TIMESTEP" {
        return Err(lines.err(ln, "`ITEM: TIMESTEP`", l));
    }
    let (l, ln) = lines.next("the timestep")?;
    int_line(l)
        .map(|(_, v)| v)
        .map_err(|_| lines.err(ln, "a timestep (integer)", l))
}

/// The optional `ITEM: LABEL` and its text, then `ITEM: NUMBER OF …`, whose `ATOMS` means a
/// dump of atoms and anything else (`ENTRIES`, a label) a dump local.
fn read_label_and_kind(lines: &mut HeaderLines) -> Result<(Option<String>, DumpKind), DumpError> {
    let (mut l, mut ln) = lines.next("ITEM: NUMBER OF …")?;
    let mut label = None;
    if l.trim_ascii_end() == b"ITEM: LABEL" {
        let (t, _) = lines.next("the label")?;
        label = Some(lossy(t.trim_ascii()));
        (l, ln) = lines.next("ITEM: NUMBER OF …")?;
    }
    let count_what: Res<'_, &[u8]> =
        preceded(tag(&b"ITEM: NUMBER OF "[..]), take_till(|c| c == b'\r')).parse(l);
    let count_what = match count_what {
        Ok((_, w)) => w.trim_ascii(),
        Err(_) => {
            return Err(lines.err(
                ln,
                "`ITEM: NUMBER OF ATOMS` or `ITEM: NUMBER OF ENTRIES`",
                l,
            ));
        }
    };
    let kind = if count_what == b"ATOMS" {
        DumpKind::Atoms
    } else {
        DumpKind::Local
    };
    Ok((label, kind))
}

/// The number of rows, on the line after `ITEM: NUMBER OF …`.
fn read_row_count(lines: &mut HeaderLines) -> Result<usize, DumpError> {
    let (l, ln) = lines.next("the number of rows")?;
    let n_rows = int_line(l)
        .map(|(_, v)| v)
        .map_err(|_| lines.err(ln, "a row count (integer)", l))?;
    usize::try_from(n_rows).map_err(|_| lines.err(ln, "a row count that fits in memory", l))
}

/// `ITEM: BOX BOUNDS` with its boundary flags (after `xy xz yz` when the box is triclinic),
/// then one line per axis: `lo hi`, or `lo hi tilt` in a triclinic box.
fn read_box_bounds(lines: &mut HeaderLines) -> Result<BoxBounds, DumpError> {
    let (l, ln) = lines.next("ITEM: BOX BOUNDS")?;
    let flags: Res<'_, Vec<&[u8]>> =
        preceded(tag(&b"ITEM: BOX BOUNDS"[..]), preceded(space0, opt(words)))
            .map(|w| w.unwrap_or_default())
            .parse(l);
    let mut flags: Vec<String> = match flags {
        Ok((_, w)) => w.into_iter().filter(|w| !w.is_empty()).map(lossy).collect(),
        Err(_) => return Err(lines.err(ln, "`ITEM: BOX BOUNDS …`", l)),
    };
    let triclinic = flags.first().map(|f| f == "xy").unwrap_or(false);
    if triclinic {
        flags.drain(..3.min(flags.len()));
    }
    let mut bounds = [[0.0; 2]; 3];
    let mut tilt = [0.0; 3];
    for axis in 0..3 {
        let (l, ln) = lines.next("box bounds")?;
        let v = floats_line(l)
            .map(|(_, v)| v)
            .map_err(|_| lines.err(ln, "box bounds `lo hi`", l))?;
        let want = if triclinic { 3 } else { 2 };
        if v.len() != want {
            return Err(lines.err(ln, &format!("{want} numbers of box bounds"), l));
        }
        bounds[axis] = [v[0], v[1]];
        if triclinic {
            tilt[axis] = v[2];
        }
    }
    Ok(BoxBounds {
        flags,
        bounds,
        tilt: triclinic.then_some(tilt),
    })
}

/// The column names after `ITEM: ATOMS` (a dump of atoms) or `ITEM: ENTRIES` (a dump local,
/// which may name the item otherwise).
fn read_columns(lines: &mut HeaderLines, kind: DumpKind) -> Result<Vec<String>, DumpError> {
    let (l, ln) = lines.next("ITEM: ATOMS … or ITEM: ENTRIES …")?;
    let cols: Res<'_, (&[u8], Vec<&[u8]>)> =
        preceded(tag(&b"ITEM: "[..]), (terminated(token, space1), words)).parse(l);
    match cols {
        Ok((_, (item, w))) => {
            if kind == DumpKind::Atoms && item != b"ATOMS" {
                return Err(lines.err(ln, "`ITEM: ATOMS` followed by column names", l));
            }
            Ok(w.into_iter().filter(|w| !w.is_empty()).map(lossy).collect())
        }
        Err(_) => Err(lines.err(
            ln,
            "`ITEM: ATOMS` or `ITEM: ENTRIES` followed by column names",
            l,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_atoms_header_with_trailing_space_and_label() {
        let text = b"ITEM: TIMESTEP\n46000\nITEM: LABEL\nbed\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-0.1 0.1\n-0.1 0.1\n-0.01 0.46\nITEM: ATOMS id type x y z radius \n1 1 0 0 0 0.1 \n";
        let h = parse_header(text, Path::new("f"), 1).unwrap();
        assert_eq!(h.timestep, 46000);
        assert_eq!(h.label.as_deref(), Some("bed"));
        assert_eq!(h.kind, DumpKind::Atoms);
        assert_eq!(h.n_rows, 2);
        assert_eq!(h.columns, ["id", "type", "x", "y", "z", "radius"]);
        assert_eq!(h.box_bounds.bounds[2], [-0.01, 0.46]);
        assert_eq!(h.header_lines, 11);
        assert_eq!(&text[h.data_offset..h.data_offset + 2], b"1 ");
    }

    #[test]
    fn parses_local_and_triclinic() {
        let text = b"ITEM: TIMESTEP\n5\nITEM: NUMBER OF ENTRIES\n0\nITEM: BOX BOUNDS xy xz yz pp pp ff\n0 1 0.1\n0 1 0\n0 1 0\nITEM: ENTRIES c_p[1] c_p[2]\n";
        let h = parse_header(text, Path::new("f"), 1).unwrap();
        assert_eq!(h.kind, DumpKind::Local);
        assert_eq!(h.box_bounds.flags, ["pp", "pp", "ff"]);
        assert_eq!(h.box_bounds.tilt, Some([0.1, 0.0, 0.0]));
        assert_eq!(h.columns.len(), 2);
    }

    #[test]
    fn errors_name_the_line() {
        let text = b"ITEM: TIMESTEP\nabc\n";
        let e = parse_header(text, Path::new("dump.x"), 10)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("dump.x:11: expected a timestep"), "{e}");
        let text =
            b"ITEM: TIMESTEP\n1\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 x\n";
        let e = parse_header(text, Path::new("d"), 1)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("d:7: expected box bounds"), "{e}");
    }
}
