//! Legacy VTK files (`# vtk DataFile Version 2.0 … 5.1`), ASCII or BINARY (big-endian values
//! right after their header line). Reads `POINTS` and the `POINT_DATA` arrays (`FIELD`,
//! `SCALARS`, `VECTORS`); cells and cell data are skipped by their announced sizes.

use std::path::Path;

use super::{Array, Points, Scalar};
use crate::DumpError;

/// A cursor over the file, with the line number for messages.
struct Cur<'a> {
    b: &'a [u8],
    pos: usize,
    line: usize,
    binary: bool,
    path: &'a Path,
}

impl<'a> Cur<'a> {
    fn err(&self, msg: impl Into<String>) -> DumpError {
        DumpError::syntax(self.path, self.line, msg)
    }

    /// The next non-blank line, trimmed.
    fn line(&mut self) -> Option<&'a str> {
        while self.pos < self.b.len() {
            let rest = &self.b[self.pos..];
            let end = memchr::memchr(b'\n', rest).unwrap_or(rest.len());
            let l = &rest[..end];
            self.pos += (end + 1).min(rest.len());
            self.line += 1;
            let t = std::str::from_utf8(l).unwrap_or("").trim();
            if !t.is_empty() {
                return Some(t);
            }
        }
        None
    }

    /// Consumes the next non-blank line if `f` accepts it.
    fn take_line_if(&mut self, f: impl Fn(&str) -> bool) -> bool {
        let save = (self.pos, self.line);
        match self.line() {
            Some(l) if f(l) => true,
            _ => {
                (self.pos, self.line) = save;
                false
            }
        }
    }

    /// `n` values of type `t` (whitespace-separated text, or raw big-endian bytes).
    fn values(&mut self, n: usize, t: Scalar, what: &str) -> Result<Vec<f64>, DumpError> {
        let mut out = Vec::with_capacity(n);
        if self.binary {
            let len = n * t.size();
            if self.pos + len > self.b.len() {
                return Err(self.err(format!(
                    "the file ends inside the binary data of {what} ({n} values announced)"
                )));
            }
            t.decode(&self.b[self.pos..self.pos + len], true, &mut out)
                .ok_or_else(|| self.err(format!("{what}: an integer too large for rca")))?;
            self.pos += len;
            return Ok(out);
        }
        while out.len() < n {
            let Some(l) = self.line() else {
                return Err(self.err(format!(
                    "the file ends after {} of the {n} values of {what}",
                    out.len()
                )));
            };
            for tok in l.split_ascii_whitespace() {
                let v: f64 = tok
                    .parse()
                    .map_err(|_| self.err(format!("{what}: expected a number, found {tok:?}")))?;
                out.push(v);
            }
        }
        if out.len() > n {
            return Err(self.err(format!(
                "{what}: {} values where {n} were announced",
                out.len()
            )));
        }
        Ok(out)
    }
}

/// Keeps an array if it is point data (cell data is read past and dropped).
fn keep(out: &mut Points, point_data: bool, name: String, ncomp: usize, values: Vec<f64>) {
    if point_data {
        out.arrays.push(Array {
            name,
            ncomp,
            values,
        });
    }
}

fn scalar(name: &str) -> Option<Scalar> {
    Some(match name.to_ascii_lowercase().as_str() {
        "bit" | "unsigned_char" => Scalar::U8,
        "char" => Scalar::I8,
        "unsigned_short" => Scalar::U16,
        "short" => Scalar::I16,
        "unsigned_int" => Scalar::U32,
        "int" => Scalar::I32,
        "unsigned_long" | "vtktypeuint64" => Scalar::U64,
        "long" | "vtktypeint64" | "vtkidtype" => Scalar::I64,
        "float" => Scalar::F32,
        "double" => Scalar::F64,
        _ => return None,
    })
}

fn num(c: &Cur, tok: Option<&str>, what: &str) -> Result<usize, DumpError> {
    tok.and_then(|t| t.parse().ok())
        .ok_or_else(|| c.err(format!("expected {what}")))
}

fn ty(c: &Cur, tok: Option<&str>) -> Result<Scalar, DumpError> {
    let t = tok.unwrap_or("");
    scalar(t).ok_or_else(|| c.err(format!("unknown VTK data type {t:?}")))
}

/// The first lines: version, title, ASCII/BINARY, DATASET; returns the dataset kind.
fn head<'a>(b: &'a [u8], path: &'a Path) -> Result<(Cur<'a>, String), DumpError> {
    let mut c = Cur {
        b,
        pos: 0,
        line: 0,
        binary: false,
        path,
    };
    c.line(); // # vtk DataFile Version x.y
    // The title line may be blank.
    let rest = &b[c.pos..];
    let end = memchr::memchr(b'\n', rest).unwrap_or(rest.len());
    c.pos += (end + 1).min(rest.len());
    c.line += 1;
    match c.line() {
        Some(f) if f.eq_ignore_ascii_case("ASCII") => c.binary = false,
        Some(f) if f.eq_ignore_ascii_case("BINARY") => c.binary = true,
        other => return Err(c.err(format!("expected ASCII or BINARY, found {other:?}"))),
    }
    let ds = c.line().unwrap_or("");
    let kind = ds
        .strip_prefix("DATASET")
        .map(|k| k.trim().to_ascii_uppercase())
        .ok_or_else(|| c.err(format!("expected `DATASET …`, found {ds:?}")))?;
    Ok((c, kind))
}

/// Skips a cell section of `VERTICES/LINES/POLYGONS/TRIANGLE_STRIPS/CELLS a b`: version 5
/// writes `OFFSETS type` and `CONNECTIVITY type` arrays of `a` and `b` values, earlier versions
/// `b` ints.
fn skip_cells(c: &mut Cur, a: usize, b: usize) -> Result<(), DumpError> {
    let save = (c.pos, c.line);
    match c.line() {
        Some(l) if l.starts_with("OFFSETS") => {
            let t = ty(c, l.split_ascii_whitespace().nth(1))?;
            c.values(a, t, "OFFSETS")?;
            let l = c.line().unwrap_or("");
            if !l.starts_with("CONNECTIVITY") {
                return Err(c.err(format!("expected CONNECTIVITY, found {l:?}")));
            }
            let t = ty(c, l.split_ascii_whitespace().nth(1))?;
            c.values(b, t, "CONNECTIVITY")?;
        }
        _ => {
            (c.pos, c.line) = save;
            c.values(b, Scalar::I32, "the cell list")?;
        }
    }
    Ok(())
}

/// Skips a `METADATA` block (VTK 9 writes one after some arrays): lines up to a blank one.
fn skip_metadata(c: &mut Cur) {
    while c.pos < c.b.len() {
        let rest = &c.b[c.pos..];
        let end = memchr::memchr(b'\n', rest).unwrap_or(rest.len());
        c.pos += (end + 1).min(rest.len());
        c.line += 1;
        if rest[..end].iter().all(u8::is_ascii_whitespace) {
            break;
        }
    }
}

/// Points and point arrays of a POLYDATA or UNSTRUCTURED_GRID file.
pub(super) fn read(b: &[u8], path: &Path) -> Result<Points, DumpError> {
    let (mut c, kind) = head(b, path)?;
    if kind != "POLYDATA" && kind != "UNSTRUCTURED_GRID" {
        return Err(c.err(format!(
            "a VTK {kind} dataset holds no particles (rca reads POLYDATA and UNSTRUCTURED_GRID)"
        )));
    }
    let mut out = Points::default();
    let mut n_points = None;
    // What a section's data belongs to: point data or something to skip.
    let mut in_point_data = false;
    while let Some(l) = c.line() {
        let mut t = l.split_ascii_whitespace();
        let key = t.next().unwrap_or("").to_ascii_uppercase();
        match key.as_str() {
            "POINTS" => {
                let n = num(&c, t.next(), "the number of points")?;
                let s = ty(&c, t.next())?;
                let v = c.values(3 * n, s, "POINTS")?;
                out.xyz = v.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
                out.xyz_f32 = s == Scalar::F32;
                n_points = Some(n);
            }
            "VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" | "CELLS" => {
                let a = num(&c, t.next(), "a cell count")?;
                let b = num(&c, t.next(), "a cell list size")?;
                skip_cells(&mut c, a, b)?;
            }
            "CELL_TYPES" => {
                let n = num(&c, t.next(), "a cell count")?;
                c.values(n, Scalar::I32, "CELL_TYPES")?;
            }
            "POINT_DATA" => in_point_data = true,
            "CELL_DATA" => in_point_data = false,
            "METADATA" => skip_metadata(&mut c),
            "FIELD" => {
                let _name = t.next();
                let k = num(&c, t.next(), "the number of field arrays")?;
                for _ in 0..k {
                    let l = c
                        .line()
                        .ok_or_else(|| c.err("the file ends inside a FIELD"))?;
                    let mut a = l.split_ascii_whitespace();
                    let name = a.next().unwrap_or("").to_string();
                    let ncomp = num(&c, a.next(), "the components of a field array")?;
                    let ntup = num(&c, a.next(), "the tuples of a field array")?;
                    let s = ty(&c, a.next())?;
                    let values = c.values(ncomp * ntup, s, &name)?;
                    keep(&mut out, in_point_data, name, ncomp, values);
                    if c.take_line_if(|l| l == "METADATA") {
                        skip_metadata(&mut c);
                    }
                }
            }
            "SCALARS" | "VECTORS" | "NORMALS" => {
                let name = t.next().unwrap_or("").to_string();
                let s = ty(&c, t.next())?;
                let ncomp = if key == "SCALARS" {
                    t.next().and_then(|x| x.parse().ok()).unwrap_or(1)
                } else {
                    3
                };
                if key == "SCALARS" {
                    c.take_line_if(|l| l.starts_with("LOOKUP_TABLE"));
                }
                let n = n_points.unwrap_or(0);
                let values = c.values(ncomp * n, s, &name)?;
                keep(&mut out, in_point_data, name, ncomp, values);
            }
            other => {
                return Err(c.err(format!(
                    "unexpected `{other}` in a legacy VTK file (rca reads POINTS, cells, POINT_DATA with FIELD, SCALARS and VECTORS)"
                )));
            }
        }
    }
    if n_points.is_none() {
        return Err(c.err("the VTK file has no POINTS"));
    }
    Ok(out)
}

/// The three coordinate arrays of a RECTILINEAR_GRID file.
pub(super) fn read_rectilinear(b: &[u8], path: &Path) -> Result<[Vec<f64>; 3], DumpError> {
    let (mut c, kind) = head(b, path)?;
    if kind != "RECTILINEAR_GRID" {
        return Err(c.err(format!("expected a RECTILINEAR_GRID, found {kind}")));
    }
    let mut out: [Vec<f64>; 3] = Default::default();
    while let Some(l) = c.line() {
        let mut t = l.split_ascii_whitespace();
        let key = t.next().unwrap_or("");
        let axis = match key {
            "X_COORDINATES" => 0,
            "Y_COORDINATES" => 1,
            "Z_COORDINATES" => 2,
            _ => continue,
        };
        let n = num(&c, t.next(), "a coordinate count")?;
        let s = ty(&c, t.next())?;
        out[axis] = c.values(n, s, key)?;
    }
    Ok(out)
}
