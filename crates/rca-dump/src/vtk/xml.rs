//! XML VTK files: `PolyData` (`.vtp`), `UnstructuredGrid` (`.vtu`), `RectilinearGrid`
//! (`.vtr`, LIGGGHTS' bounding box) and `vtkMultiBlockDataSet` (`.vtm`, whose `Particles`
//! block is read and whose `Domain` block gives the box). Arrays may be `ascii`, `binary`
//! (base64 with a byte-count header) or `appended` (raw or base64), uncompressed or compressed
//! by zlib or LZ4 in blocks (`vtkZLibDataCompressor`, `vtkLZ4DataCompressor`), with 32- or
//! 64-bit headers and either byte order. Several `Piece`s are concatenated.

use std::io::Read;
use std::path::Path;

use base64::Engine as _;
use quick_xml::events::{BytesStart, Event};

use super::{Array, Points, Scalar};
use crate::DumpError;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Compressor {
    None,
    Zlib,
    Lz4,
}

/// What the `VTKFile` element says about the encoding.
#[derive(Clone, Copy, Debug)]
struct Enc {
    big: bool,
    header: Scalar,
    compressor: Compressor,
}

#[derive(Clone, Debug)]
enum Format {
    Ascii,
    Binary,
    Appended(usize),
}

/// One `DataArray` with its text.
#[derive(Clone, Debug)]
struct Raw {
    ty: Scalar,
    name: String,
    ncomp: usize,
    format: Format,
    text: Vec<u8>,
    /// Where it sits: in `Points`, `PointData`, `Coordinates`, or elsewhere.
    place: Place,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Place {
    Points,
    PointData,
    CellData,
    Coordinates,
    Other,
}

/// A parsed file: its type, encoding, arrays per piece, multiblock entries and appended data.
struct Parsed {
    kind: String,
    enc: Enc,
    pieces: Vec<Vec<Raw>>,
    /// The `NumberOfPoints` each `Piece` declares (`None`: absent or not a number).
    declared_points: Vec<Option<usize>>,
    /// `(name, file)` of each multiblock `DataSet`.
    datasets: Vec<(String, String)>,
    /// Bytes after the `_` of `AppendedData`, and whether they are base64.
    appended: Option<(usize, bool)>,
}

fn err(path: &Path, msg: impl Into<String>) -> DumpError {
    DumpError::syntax(path, 1, msg)
}

fn attr(e: &BytesStart, key: &[u8]) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == key)
        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
}

fn scalar(name: &str) -> Option<Scalar> {
    Some(match name {
        "Int8" | "Char" => Scalar::I8,
        "UInt8" | "UChar" | "Bit" => Scalar::U8,
        "Int16" | "Short" => Scalar::I16,
        "UInt16" | "UShort" => Scalar::U16,
        "Int32" | "Int" => Scalar::I32,
        "UInt32" | "UInt" => Scalar::U32,
        "Int64" | "Long" | "IdType" => Scalar::I64,
        "UInt64" | "ULong" => Scalar::U64,
        "Float32" | "Float" => Scalar::F32,
        "Float64" | "Double" => Scalar::F64,
        _ => return None,
    })
}

/// Reads the XML of a VTK file: its type and encoding, the `DataArray`s of each `Piece` with
/// their text, the multiblock `DataSet`s, and where the appended data starts.
fn parse(bytes: &[u8], path: &Path) -> Result<Parsed, DumpError> {
    // Appended raw data is not XML: parse up to it, and find the data after its `_`.
    let cut = memchr::memmem::find(bytes, b"<AppendedData");
    let head = &bytes[..cut.unwrap_or(bytes.len())];
    let appended = cut.map(|at| appended_start(bytes, at, path)).transpose()?;
    let mut reader = quick_xml::Reader::from_reader(head);
    let mut buf = Vec::new();
    let mut out = Parsed::new(appended);
    let mut walk = Walk {
        place: Place::Other,
        current: None,
        inner: 0,
    };
    loop {
        let ev = match reader.read_event_into(&mut buf) {
            Ok(ev) => ev,
            // The cut before appended data leaves elements open.
            Err(_) if cut.is_some() => break,
            Err(e) => {
                return Err(err(
                    path,
                    format!(
                        "not a readable XML VTK file (byte {}): {e}",
                        reader.buffer_position()
                    ),
                ));
            }
        };
        match ev {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(ev, Event::Empty(_));
                walk.start(e, empty, &mut out, path)?;
            }
            Event::Text(t) => walk.text(&t),
            Event::End(e) => walk.end(e.name().as_ref(), &mut out),
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    if out.kind.is_empty() {
        return Err(err(path, "an XML file without a <VTKFile> element"));
    }
    Ok(out)
}

/// Where the data of the `<AppendedData` element at `bytes[at..]` starts (just after its `_`
/// marker), and whether it is base64 (anything but `encoding="raw"`).
fn appended_start(bytes: &[u8], at: usize, path: &Path) -> Result<(usize, bool), DumpError> {
    let tag_end = memchr::memchr(b'>', &bytes[at..])
        .map(|k| at + k + 1)
        .ok_or_else(|| err(path, "unterminated <AppendedData> tag"))?;
    let tag = String::from_utf8_lossy(&bytes[at..tag_end]);
    let base64 = !tag.contains("encoding=\"raw\"");
    let us = memchr::memchr(b'_', &bytes[tag_end..])
        .map(|k| tag_end + k + 1)
        .ok_or_else(|| err(path, "<AppendedData> without its `_` marker"))?;
    Ok((us, base64))
}

impl Parsed {
    /// Nothing read yet: no type, uncompressed little-endian arrays with 32-bit headers (the
    /// defaults until a `VTKFile` element says otherwise), and the appended data's start.
    fn new(appended: Option<(usize, bool)>) -> Self {
        Parsed {
            kind: String::new(),
            enc: Enc {
                big: false,
                header: Scalar::U32,
                compressor: Compressor::None,
            },
            pieces: Vec::new(),
            declared_points: Vec::new(),
            datasets: Vec::new(),
            appended,
        }
    }
}

/// Where [`parse`]'s walk through the XML events stands.
struct Walk {
    /// The section a `DataArray` starting now belongs to.
    place: Place,
    /// The `DataArray` whose text is being read.
    current: Option<Raw>,
    /// Depth inside the current DataArray (its InformationKey children carry no data).
    inner: usize,
}

impl Walk {
    /// A start element, or an empty one (`empty`: no text and no end event follow).
    fn start(
        &mut self,
        e: &BytesStart,
        empty: bool,
        out: &mut Parsed,
        path: &Path,
    ) -> Result<(), DumpError> {
        if self.current.is_some() {
            // A child of the DataArray (VTK 9's InformationKey): an empty one has no end.
            if !empty {
                self.inner += 1;
            }
            return Ok(());
        }
        match e.name().as_ref() {
            b"VTKFile" => {
                out.kind = attr(e, b"type").unwrap_or_default();
                out.enc = encoding(e, path)?;
            }
            b"Piece" => {
                out.pieces.push(Vec::new());
                out.declared_points
                    .push(attr(e, b"NumberOfPoints").and_then(|n| n.trim().parse().ok()));
            }
            b"Points" => self.place = Place::Points,
            b"PointData" => self.place = Place::PointData,
            b"Coordinates" => self.place = Place::Coordinates,
            b"CellData" => self.place = Place::CellData,
            b"Verts" | b"Lines" | b"Strips" | b"Polys" | b"Cells" => self.place = Place::Other,
            b"DataSet" => {
                if let Some(f) = attr(e, b"file") {
                    out.datasets.push((attr(e, b"name").unwrap_or_default(), f));
                }
            }
            b"DataArray" => {
                let raw = data_array(e, self.place, path)?;
                if empty {
                    push(out, raw);
                } else {
                    self.current = Some(raw);
                    self.inner = 0;
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Text: the current `DataArray`'s own (not its children's) is kept.
    fn text(&mut self, t: &[u8]) {
        if self.inner == 0
            && let Some(c) = self.current.as_mut()
        {
            c.text.extend_from_slice(t);
        }
    }

    /// The end of element `name`: of the current `DataArray` (which is then complete), of one
    /// of its children, or of a section.
    fn end(&mut self, name: &[u8], out: &mut Parsed) {
        if self.current.is_some() {
            if self.inner > 0 {
                self.inner -= 1;
            } else if name == b"DataArray"
                && let Some(c) = self.current.take()
            {
                push(out, c);
            }
        } else if matches!(
            name,
            b"Points" | b"PointData" | b"Coordinates" | b"CellData"
        ) {
            self.place = Place::Other;
        }
    }
}

/// The encoding a `VTKFile` element declares: byte order, header integers, compressor.
fn encoding(e: &BytesStart, path: &Path) -> Result<Enc, DumpError> {
    let compressor = match attr(e, b"compressor").as_deref() {
        None | Some("") => Compressor::None,
        Some("vtkZLibDataCompressor") => Compressor::Zlib,
        Some("vtkLZ4DataCompressor") => Compressor::Lz4,
        Some(other) => {
            return Err(err(
                path,
                format!(
                    "arrays compressed by {other}: rca reads uncompressed, zlib and LZ4 (LIGGGHTS: dump_modify … compressor zlib)"
                ),
            ));
        }
    };
    Ok(Enc {
        big: attr(e, b"byte_order").as_deref() == Some("BigEndian"),
        header: match attr(e, b"header_type").as_deref() {
            Some("UInt64") => Scalar::U64,
            _ => Scalar::U32,
        },
        compressor,
    })
}

/// The `DataArray` element `e` in section `place`: its type, name, components and format,
/// with its text still to come.
fn data_array(e: &BytesStart, place: Place, path: &Path) -> Result<Raw, DumpError> {
    let tname = attr(e, b"type").unwrap_or_default();
    let ty =
        scalar(&tname).ok_or_else(|| err(path, format!("DataArray of unknown type {tname:?}")))?;
    let format = match attr(e, b"format").as_deref() {
        Some("binary") => Format::Binary,
        Some("appended") => Format::Appended(
            attr(e, b"offset")
                .and_then(|o| o.trim().parse().ok())
                .ok_or_else(|| err(path, "appended DataArray without an offset"))?,
        ),
        _ => Format::Ascii,
    };
    Ok(Raw {
        ty,
        name: attr(e, b"Name").unwrap_or_default(),
        ncomp: attr(e, b"NumberOfComponents")
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or(1),
        format,
        text: Vec::new(),
        place,
    })
}

fn push(out: &mut Parsed, raw: Raw) {
    if out.pieces.is_empty() {
        out.pieces.push(Vec::new());
        out.declared_points.push(None);
    }
    if let Some(p) = out.pieces.last_mut() {
        p.push(raw);
    }
}

/// An unsigned header integer at the start of `b`.
fn uint(b: &[u8], h: Scalar, big: bool) -> Option<usize> {
    let mut v = Vec::with_capacity(1);
    h.decode(b.get(..h.size())?, big, &mut v)?;
    v.first().map(|&x| x as usize)
}

/// Base64 text that may be several encodings one after the other (VTK encodes a compressed
/// array's header and its blocks separately, so padding can sit in the middle): each segment
/// up to its padding is decoded on its own, and the bytes joined.
fn b64(s: &[u8], path: &Path, what: &str) -> Result<Vec<u8>, DumpError> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    let mut rest = s;
    while !rest.is_empty() {
        let end = match rest.iter().position(|&c| c == b'=') {
            Some(k) => k + rest[k..].iter().take_while(|&&c| c == b'=').count(),
            None => rest.len(),
        };
        let seg = &rest[..end];
        let got = base64::engine::general_purpose::STANDARD
            .decode(seg)
            .map_err(|e| err(path, format!("{what}: bad base64 data: {e}")))?;
        out.extend_from_slice(&got);
        rest = &rest[end..];
    }
    Ok(out)
}

/// The data bytes of one array from its binary form (already out of base64): a byte count
/// and the data, or, compressed, `[nblocks, block size, last block size, compressed sizes…]`
/// and the blocks. Bytes after the array's own are ignored (appended data runs on).
fn unpack(raw: &[u8], enc: Enc, path: &Path, what: &str) -> Result<Vec<u8>, DumpError> {
    let hs = enc.header.size();
    let short = || err(path, format!("{what}: the binary data ends early"));
    let at = |k: usize| uint(raw.get(k * hs..).unwrap_or(&[]), enc.header, enc.big);
    if enc.compressor == Compressor::None {
        let n = at(0).ok_or_else(short)?;
        return raw.get(hs..hs + n).map(<[u8]>::to_vec).ok_or_else(short);
    }
    let nb = at(0).ok_or_else(short)?;
    let block = at(1).ok_or_else(short)?;
    let last = at(2).ok_or_else(short)?;
    let mut out = Vec::with_capacity(nb.saturating_mul(block).min(1 << 30));
    let mut pos = (3 + nb) * hs;
    for k in 0..nb {
        let csize = at(3 + k).ok_or_else(short)?;
        let chunk = raw.get(pos..pos + csize).ok_or_else(short)?;
        pos += csize;
        let size = if k + 1 == nb && last != 0 {
            last
        } else {
            block
        };
        match enc.compressor {
            Compressor::Zlib => {
                let before = out.len();
                flate2::read::ZlibDecoder::new(chunk)
                    .take(size as u64)
                    .read_to_end(&mut out)
                    .map_err(|e| err(path, format!("{what}: bad zlib block {k}: {e}")))?;
                if out.len() - before != size {
                    return Err(short());
                }
            }
            Compressor::Lz4 => {
                let d = lz4_flex::block::decompress(chunk, size)
                    .map_err(|e| err(path, format!("{what}: bad LZ4 block {k}: {e}")))?;
                if d.len() != size {
                    return Err(short());
                }
                out.extend_from_slice(&d);
            }
            Compressor::None => unreachable!("handled above"),
        }
    }
    Ok(out)
}

/// The values of one array.
fn values(p: &Parsed, raw: &Raw, bytes: &[u8], path: &Path) -> Result<Vec<f64>, DumpError> {
    let what = format!("DataArray {:?}", raw.name);
    let data = match &raw.format {
        Format::Ascii => {
            let text = std::str::from_utf8(&raw.text)
                .map_err(|_| err(path, format!("{what}: ascii data that is not text")))?;
            return text
                .split_ascii_whitespace()
                .map(|t| {
                    t.parse::<f64>()
                        .map_err(|_| err(path, format!("{what}: expected a number, found {t:?}")))
                })
                .collect();
        }
        Format::Binary => {
            let s: Vec<u8> = raw
                .text
                .iter()
                .copied()
                .filter(|c| !c.is_ascii_whitespace())
                .collect();
            unpack(&b64(&s, path, &what)?, p.enc, path, &what)?
        }
        Format::Appended(off) => {
            let (start, base64) = p.appended.ok_or_else(|| {
                err(
                    path,
                    format!("{what} is appended, but there is no <AppendedData>"),
                )
            })?;
            let s = bytes
                .get(start + off..)
                .ok_or_else(|| err(path, format!("{what}: offset {off} is past the end")))?;
            if base64 {
                // Up to the end of the base64 text (the arrays after this one included).
                let end = s
                    .iter()
                    .position(|c| !(c.is_ascii_alphanumeric() || matches!(c, b'+' | b'/' | b'=')))
                    .unwrap_or(s.len());
                unpack(&b64(&s[..end], path, &what)?, p.enc, path, &what)?
            } else {
                unpack(s, p.enc, path, &what)?
            }
        }
    };
    let mut out = Vec::with_capacity(data.len() / raw.ty.size());
    if data.len() % raw.ty.size() != 0 {
        return Err(err(
            path,
            format!(
                "{what}: {} bytes is not a whole number of values",
                data.len()
            ),
        ));
    }
    raw.ty
        .decode(&data, p.enc.big, &mut out)
        .ok_or_else(|| err(path, format!("{what}: an integer too large for rca")))?;
    Ok(out)
}

/// Points and point arrays of a `PolyData`, `UnstructuredGrid` or multiblock file.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Points, DumpError> {
    let p = parse(bytes, path)?;
    match p.kind.as_str() {
        "PolyData" | "UnstructuredGrid" => {}
        "vtkMultiBlockDataSet" => return read_multiblock(&p, path),
        other => {
            return Err(err(
                path,
                format!(
                    "a VTK {other} file holds no particles (rca reads PolyData, UnstructuredGrid and multiblock files)"
                ),
            ));
        }
    }
    let mut out = Points::default();
    let mut seen_points = false;
    for (k, piece) in p.pieces.iter().enumerate() {
        let before = out.xyz.len();
        for raw in piece {
            match raw.place {
                Place::Points => {
                    let v = values(&p, raw, bytes, path)?;
                    if raw.ncomp != 3 || v.len() % 3 != 0 {
                        return Err(err(path, "Points must have 3 components"));
                    }
                    out.xyz
                        .extend(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                    out.xyz_f32 |= raw.ty == Scalar::F32;
                    seen_points = true;
                }
                Place::PointData | Place::CellData => {
                    let v = values(&p, raw, bytes, path)?;
                    let list = if raw.place == Place::PointData {
                        &mut out.arrays
                    } else {
                        &mut out.cell_arrays
                    };
                    match list.iter_mut().find(|a| a.name == raw.name) {
                        Some(a) => a.values.extend(v),
                        None => list.push(Array {
                            name: raw.name.clone(),
                            ncomp: raw.ncomp,
                            values: v,
                        }),
                    }
                }
                _ => {}
            }
        }
        // What a piece declares is what must have been read: an array lost in the walk
        // (or a file cut inside its Points) is an error, not a frame with fewer particles.
        if let Some(Some(n)) = p.declared_points.get(k)
            && *n != out.xyz.len() - before
        {
            return Err(err(
                path,
                format!(
                    "piece {} declares {n} points (NumberOfPoints) and its Points hold {}",
                    k + 1,
                    out.xyz.len() - before
                ),
            ));
        }
    }
    if !seen_points && !p.pieces.iter().all(Vec::is_empty) {
        return Err(err(path, "the VTK file has no Points"));
    }
    Ok(out)
}

/// A multiblock file: the `Particles` block (else the first PolyData/UnstructuredGrid block),
/// with the box from the `Domain` block.
fn read_multiblock(p: &Parsed, path: &Path) -> Result<Points, DumpError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let is_particles = |f: &str| f.ends_with(".vtu") || f.ends_with(".vtp");
    let block = p
        .datasets
        .iter()
        .find(|(n, f)| n == "Particles" && is_particles(f))
        .or_else(|| p.datasets.iter().find(|(_, f)| is_particles(f)))
        .ok_or_else(|| {
            err(
                path,
                "the multiblock file names no particle block (a .vtu or .vtp DataSet)",
            )
        })?;
    let file = dir.join(&block.1);
    let bytes = std::fs::read(&file).map_err(|source| DumpError::Io {
        path: file.clone(),
        source,
    })?;
    let mut pts = read(&bytes, &file)?;
    if let Some((_, f)) = p
        .datasets
        .iter()
        .find(|(n, f)| n == "Domain" || f.ends_with(".vtr"))
    {
        let bf = dir.join(f);
        if let Ok(b) = std::fs::read(&bf) {
            pts.box_bounds = Some(super::read_box(&b, &bf)?);
        }
    }
    Ok(pts)
}

/// The coordinate arrays of a `RectilinearGrid` file.
pub(super) fn read_rectilinear(bytes: &[u8], path: &Path) -> Result<[Vec<f64>; 3], DumpError> {
    let p = parse(bytes, path)?;
    if p.kind != "RectilinearGrid" {
        return Err(err(
            path,
            format!("expected a RectilinearGrid, found {}", p.kind),
        ));
    }
    let coords: Vec<&Raw> = p
        .pieces
        .iter()
        .flatten()
        .filter(|r| r.place == Place::Coordinates)
        .collect();
    if coords.len() != 3 {
        return Err(err(path, "a RectilinearGrid needs three coordinate arrays"));
    }
    Ok([
        values(&p, coords[0], bytes, path)?,
        values(&p, coords[1], bytes, path)?,
        values(&p, coords[2], bytes, path)?,
    ])
}
