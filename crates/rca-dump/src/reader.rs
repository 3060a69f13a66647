//! Splitting a dump file into frames without parsing them, one frame in memory at a time.
//!
//! Gzip is recognised by its magic bytes, not by the file name. The rest of a plain file of up
//! to 64 MiB is read in one go into one allocation, an eighth larger than the file, so that
//! the buffer, handed back through `DumpSeries::recycle`, can take the next files' frames,
//! which differ in size by a little; larger files and gzip are read 4 MiB at a time.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::DumpError;

const MARKER: &[u8] = b"ITEM: TIMESTEP";
const BLOCK: usize = 1 << 22;

/// The bytes of one frame and where they came from.
#[derive(Clone, Debug)]
pub struct RawFrame {
    /// File the frame was read from.
    pub path: Arc<PathBuf>,
    /// 1-based line number of the frame's `ITEM: TIMESTEP` line.
    pub first_line: usize,
    /// Timestep (read from the second line; the full header is parsed later).
    pub timestep: u64,
    /// The frame's text, from `ITEM: TIMESTEP` up to (not including) the next frame.
    pub bytes: Vec<u8>,
    /// True if no frame follows in the same file.
    pub last_in_file: bool,
    /// What the bytes are.
    pub format: FrameFormat,
}

/// The form of a frame's bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FrameFormat {
    /// LIGGGHTS text (`ITEM: TIMESTEP` …).
    #[default]
    Text,
    /// A whole VTK file (legacy or XML) of particles; the timestep is from the file name.
    Vtk,
}

impl RawFrame {
    /// Whether this frame ends its file without the newline LIGGGHTS ends every line with:
    /// the file was cut short (or is still being written) and its last number may have lost
    /// digits.
    pub fn is_cut_short(&self) -> bool {
        self.last_in_file && !self.bytes.ends_with(b"\n")
    }

    /// The frame's parsed header (timestep, kind, row count, box, columns; for a VTK file,
    /// its point arrays are read to know them).
    pub fn header(&self) -> Result<crate::Header, DumpError> {
        match self.format {
            FrameFormat::Text => {
                crate::header::parse_header(&self.bytes, &self.path, self.first_line)
            }
            FrameFormat::Vtk => crate::vtk::header(self),
        }
    }

    /// Whether the frame holds its positions in single precision (VTK `Float32` points:
    /// about 7 significant digits, so overlaps are known to about 1e-7 of the coordinates).
    pub fn single_precision(&self) -> bool {
        self.format == FrameFormat::Vtk
            && crate::vtk::read_points(&self.bytes, &self.path).is_ok_and(|p| p.xyz_f32)
    }
}

/// Streams the frames of one file (plain text or gzip, detected from its first bytes).
pub struct FrameReader {
    path: Arc<PathBuf>,
    inner: Box<dyn Read + Send>,
    buf: Vec<u8>,
    /// Where the next frame starts in `buf`.
    start: usize,
    /// How far `buf[start..]` has been searched for the next marker.
    searched: usize,
    line: usize,
    eof: bool,
    failed: bool,
    deferred: Option<DumpError>,
    /// Bytes of a plain file not read yet (from its length when opened), `None` for gzip.
    unread: Option<u64>,
}

/// A plain file's remaining bytes up to this many are read in one go, into a buffer of the
/// right size: no reallocation while a frame of one file per frame is read, and at most this
/// much read ahead of the frames in flight for a multi-frame file.
const WHOLE: u64 = 64 << 20;

/// Opens a file, wrapping it in a gzip decoder when it starts with the gzip magic bytes.
pub(crate) fn open_maybe_gz(path: &Path) -> Result<Box<dyn Read + Send>, DumpError> {
    open_detected(path).map(|(r, _)| r)
}

/// [`open_maybe_gz`], and whether the file is gzip.
fn open_detected(path: &Path) -> Result<(Box<dyn Read + Send>, bool), DumpError> {
    let io = |source| DumpError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = BufReader::with_capacity(1 << 16, File::open(path).map_err(io)?);
    let mut magic = [0u8; 2];
    let n = read_full(&mut file, &mut magic).map_err(io)?;
    let file = std::io::Cursor::new(magic[..n].to_vec()).chain(file);
    if n == 2 && magic == [0x1f, 0x8b] {
        Ok((
            Box::new(BufReader::with_capacity(
                1 << 16,
                flate2::read::MultiGzDecoder::new(file),
            )),
            true,
        ))
    } else {
        Ok((Box::new(file), false))
    }
}

fn read_full(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

impl FrameReader {
    /// Opens `path` for reading frame by frame.
    pub fn open(path: &Path) -> Result<Self, DumpError> {
        Self::open_with(path, Vec::new())
    }

    /// [`open`](Self::open), reading into `buf` (emptied first; its capacity is reused).
    pub fn open_with(path: &Path, mut buf: Vec<u8>) -> Result<Self, DumpError> {
        buf.clear();
        let (inner, gz) = open_detected(path)?;
        let unread = if gz {
            None
        } else {
            std::fs::metadata(path).ok().map(|m| m.len())
        };
        Ok(FrameReader {
            path: Arc::new(path.to_path_buf()),
            inner,
            buf,
            start: 0,
            searched: 0,
            line: 1,
            eof: false,
            failed: false,
            deferred: None,
            unread,
        })
    }

    /// The file being read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn fill(&mut self) -> Result<(), DumpError> {
        if self.start > 0 && self.start * 2 >= self.buf.len() {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        // `read_to_end` on a bounded reader fills spare capacity without zeroing it first.
        // The rest of a plain file is read at once when it is small enough (one byte more, to
        // see the end without another allocation); a file that grows while being read (a run
        // being written) just takes more fills.
        let want = match self.unread {
            Some(left) if left > 0 && left < WHOLE => {
                let need = left as usize + 1;
                if self.buf.is_empty() && self.buf.capacity() < need {
                    // A new buffer (rather than a reallocation that would copy a recycled
                    // one's stale bytes), an eighth larger than this file, so that it can
                    // take the next files' frames, which differ in size by a little.
                    self.buf = Vec::with_capacity((need + need / 8).next_multiple_of(1 << 16));
                } else {
                    self.buf.reserve_exact(need);
                }
                need
            }
            _ => {
                self.buf.reserve(BLOCK);
                BLOCK
            }
        };
        let n = (&mut self.inner)
            .take(want as u64)
            .read_to_end(&mut self.buf)
            .map_err(|source| DumpError::Io {
                path: self.path.to_path_buf(),
                source,
            })?;
        // A bounded `read_to_end` stops short of its bound only at the end of the input, so
        // a short read is the end: no further fill (and no reallocation of an exact buffer).
        if n < want {
            self.eof = true;
        }
        if let Some(left) = &mut self.unread {
            *left = left.saturating_sub(n as u64);
        }
        Ok(())
    }

    /// Position (relative to `start`) of the next frame marker at a line start after the
    /// current frame's own marker, or `None` if the buffer holds no such marker yet.
    fn find_next(&mut self) -> Option<usize> {
        let hay = &self.buf[self.start..];
        let from = self.searched.max(1);
        // Rows are numbers and never hold a colon, so the colons are few (four per header)
        // and a one-byte search runs faster than a search for the whole marker.
        const HEAD: usize = 4; // "ITEM" before the colon
        for c in memchr::memchr_iter(b':', hay.get(from + HEAD..).unwrap_or(&[])) {
            let p = from + c; // where the marker would start
            if hay[p..].starts_with(MARKER) && hay[p - 1] == b'\n' {
                return Some(p);
            }
        }
        self.searched = hay.len().saturating_sub(MARKER.len());
        None
    }

    fn next_frame(&mut self) -> Result<Option<RawFrame>, DumpError> {
        // Skip blank space between frames or at the end of the file.
        loop {
            while self.start < self.buf.len() && self.buf[self.start].is_ascii_whitespace() {
                if self.buf[self.start] == b'\n' {
                    self.line += 1;
                }
                self.start += 1;
            }
            if self.start < self.buf.len() || self.eof {
                break;
            }
            self.fill()?;
        }
        if self.start >= self.buf.len() {
            return Ok(None);
        }
        while self.buf.len() - self.start < MARKER.len() && !self.eof {
            self.fill()?;
        }
        if self.line == 1 && !self.buf[self.start..].starts_with(MARKER) {
            match crate::vtk::sniff(&self.buf[self.start..]) {
                crate::vtk::Sniffed::Particles => return self.vtk_frame().map(Some),
                crate::vtk::Sniffed::Other => {
                    return Err(DumpError::syntax(
                        &self.path,
                        1,
                        "a VTK file without particles (LIGGGHTS' bounding-box file, or another dataset): not a frame",
                    ));
                }
                crate::vtk::Sniffed::NotVtk => {}
            }
        }
        if !self.buf[self.start..].starts_with(MARKER) {
            if self.line == 1
                && let Some(what) = other_format(&self.buf[self.start..])
            {
                return Err(DumpError::syntax(
                    &self.path,
                    1,
                    format!(
                        "{what}, not a LIGGGHTS dump; rca reads `dump custom` and `dump local` text (plain or gzip) and VTK particle files"
                    ),
                ));
            }
            let end = memchr::memchr(b'\n', &self.buf[self.start..])
                .map_or(self.buf.len(), |e| self.start + e);
            let found = String::from_utf8_lossy(&self.buf[self.start..end.min(self.start + 80)])
                .into_owned();
            return Err(DumpError::syntax(
                &self.path,
                self.line,
                format!("expected `ITEM: TIMESTEP` at the start of a frame, found {found:?}"),
            ));
        }
        self.searched = 0;
        let end = loop {
            if let Some(p) = self.find_next() {
                break Some(p);
            }
            if self.eof {
                break None;
            }
            self.fill()?;
        };
        let len = end.unwrap_or(self.buf.len() - self.start);
        let whole = self.start == 0 && len == self.buf.len();
        // The last frame of a buffer that starts with it is moved out, not copied (the usual
        // case of one file per frame).
        let bytes = if whole {
            std::mem::take(&mut self.buf)
        } else {
            self.buf[self.start..self.start + len].to_vec()
        };
        self.start = if whole { 0 } else { self.start + len };
        let first_line = self.line;
        let last_in_file = end.is_none();
        // Line numbers are needed only for a frame that follows in the same file.
        if !last_in_file {
            self.line += memchr::memchr_iter(b'\n', &bytes).count();
        }
        let timestep = quick_timestep(&bytes).ok_or_else(|| {
            DumpError::syntax(
                &self.path,
                first_line + 1,
                "expected a timestep (integer) after `ITEM: TIMESTEP`",
            )
        })?;
        Ok(Some(RawFrame {
            path: self.path.clone(),
            first_line,
            timestep,
            bytes,
            last_in_file,
            format: FrameFormat::Text,
        }))
    }

    /// The whole file as one VTK frame, its timestep from the file name.
    fn vtk_frame(&mut self) -> Result<RawFrame, DumpError> {
        while !self.eof {
            self.fill()?;
        }
        let (timestep, _) = crate::vtk::timestep_from_name(&self.path)?;
        let mut bytes = std::mem::take(&mut self.buf);
        bytes.drain(..self.start);
        self.start = 0;
        Ok(RawFrame {
            path: self.path.clone(),
            first_line: 1,
            timestep,
            bytes,
            last_in_file: true,
            format: FrameFormat::Vtk,
        })
    }
}

/// What a file that is not a dump is, from its first bytes, when that is recognisable.
pub(crate) fn other_format(head: &[u8]) -> Option<&'static str> {
    let text = String::from_utf8_lossy(&head[..head.len().min(512)]);
    Some(if head.starts_with(b"\x89HDF\r\n\x1a\n") {
        "an HDF5 file (LAMMPS `dump h5md`?)"
    } else if head.starts_with(b"CDF\x01") || head.starts_with(b"CDF\x02") {
        "a netCDF file (LAMMPS `dump netcdf`?)"
    } else if head.starts_with(b"solid") && text.contains("facet") {
        "an ASCII STL mesh"
    } else if text.trim_start().starts_with("<?xml") || text.trim_start().starts_with('<') {
        "an XML file that is not a VTK particle file"
    } else if head.iter().take(512).any(|&c| c == 0) {
        "a binary file (LAMMPS `dump_modify binary yes` dumps are not read; write text)"
    } else if text.starts_with("LAMMPS") || text.contains(" atoms\n") && text.contains("xlo xhi") {
        "a LAMMPS data file (write_data), not a dump"
    } else {
        return None;
    })
}

/// The integer on the line after `ITEM: TIMESTEP`.
fn quick_timestep(bytes: &[u8]) -> Option<u64> {
    let nl = memchr::memchr(b'\n', bytes)?;
    let rest = &bytes[nl + 1..];
    let end = memchr::memchr(b'\n', rest).unwrap_or(rest.len());
    std::str::from_utf8(&rest[..end]).ok()?.trim().parse().ok()
}

impl FrameReader {
    /// A reader that yields `e` and then nothing (used to defer an error to its frame).
    pub(crate) fn failed_with(e: DumpError) -> Self {
        FrameReader {
            path: Arc::new(PathBuf::new()),
            inner: Box::new(std::io::empty()),
            buf: Vec::new(),
            start: 0,
            searched: 0,
            line: 1,
            eof: true,
            failed: false,
            deferred: None,
            unread: None,
        }
        .with_error(e)
    }

    fn with_error(mut self, e: DumpError) -> Self {
        self.deferred = Some(e);
        self
    }
}

impl Iterator for FrameReader {
    type Item = Result<RawFrame, DumpError>;

    fn next(&mut self) -> Option<Self::Item> {
        if let Some(e) = self.deferred.take() {
            self.failed = true;
            return Some(Err(e));
        }
        if self.failed {
            return None;
        }
        let r = self.next_frame().transpose();
        if matches!(r, Some(Err(_))) {
            self.failed = true;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn frame(step: u64, rows: &[&str]) -> String {
        let mut s = format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z radius \n",
            rows.len()
        );
        for r in rows {
            s.push_str(r);
            s.push('\n');
        }
        s
    }

    #[test]
    fn splits_multi_frame_files_plain_and_gz() {
        let text = frame(0, &["1 1 0 0 0 1"])
            + &frame(10, &[])
            + &frame(20, &["1 1 0 0 0 1", "2 1 1 0 0 1"]);
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("d.txt");
        std::fs::write(&plain, &text).unwrap();
        let gz = dir.path().join("d.txt.gz");
        let mut enc =
            flate2::write::GzEncoder::new(File::create(&gz).unwrap(), flate2::Compression::fast());
        enc.write_all(text.as_bytes()).unwrap();
        enc.finish().unwrap();
        for p in [&plain, &gz] {
            let frames: Vec<RawFrame> = FrameReader::open(p).unwrap().map(|f| f.unwrap()).collect();
            assert_eq!(
                frames.iter().map(|f| f.timestep).collect::<Vec<_>>(),
                [0, 10, 20]
            );
            assert_eq!(
                frames.iter().map(|f| f.first_line).collect::<Vec<_>>(),
                [1, 11, 20]
            );
            assert_eq!(
                frames.iter().map(|f| f.last_in_file).collect::<Vec<_>>(),
                [false, false, true]
            );
            let joined: Vec<u8> = frames.iter().flat_map(|f| f.bytes.clone()).collect();
            assert_eq!(joined, text.as_bytes());
        }
    }

    #[test]
    fn a_one_frame_file_is_read_into_one_buffer_of_its_size() {
        // Larger than one read block, so a growing buffer would have reallocated.
        let rows: Vec<String> = (0..400_000)
            .map(|k| format!("{k} 1 0.5 0.5 0.5 0.01"))
            .collect();
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        let text = frame(3, &rows);
        assert!(text.len() > 2 * BLOCK);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("one.txt");
        std::fs::write(&p, &text).unwrap();
        let frames: Vec<RawFrame> = FrameReader::open(&p).unwrap().map(|f| f.unwrap()).collect();
        assert_eq!(frames.len(), 1);
        assert_eq!(frames[0].bytes, text.as_bytes());
        // One buffer of the file's size and an eighth for later frames (a second fill would
        // have grown it by half or more).
        let cap = frames[0].bytes.capacity();
        assert!(
            cap > text.len() && cap <= text.len() * 9 / 8 + (1 << 16),
            "{cap}"
        );
    }

    #[test]
    fn garbage_is_an_error_with_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x");
        std::fs::write(&p, "\nhello\n").unwrap();
        let e = FrameReader::open(&p)
            .unwrap()
            .next()
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(":2: expected `ITEM: TIMESTEP` at the start of a frame, found \"hello\""),
            "{e}"
        );
    }

    #[test]
    fn files_of_other_formats_are_named() {
        let dir = tempfile::tempdir().unwrap();
        for (bytes, want) in [
            (&b"\x89HDF\r\n\x1a\n\0\0"[..], "an HDF5 file"),
            (&b"CDF\x01\0\0\0"[..], "a netCDF file"),
            (
                &b"solid floor\n facet normal 0 0 1\n"[..],
                "an ASCII STL mesh",
            ),
            (&b"\x01\0\0\0\0\0\0\0\x05\0"[..], "a binary file"),
            (
                &b"<?xml version=\"1.0\"?>\n<svg/>\n"[..],
                "an XML file that is not a VTK",
            ),
        ] {
            let p = dir.path().join("x_1");
            std::fs::write(&p, bytes).unwrap();
            let e = FrameReader::open(&p)
                .unwrap()
                .next()
                .unwrap()
                .unwrap_err()
                .to_string();
            assert!(e.contains(want) && e.contains("not a LIGGGHTS dump"), "{e}");
        }
    }
}
