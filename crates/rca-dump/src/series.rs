//! A time-ordered stream of frames over many files (one file per frame, multi-frame files, or
//! a mix), read one frame at a time.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::header::{DumpKind, Header, parse_header};
use crate::reader::open_maybe_gz;
use crate::{DumpError, FrameReader, RawFrame};

/// Reads the header of the first frame of `path` (decompressing only its first bytes).
/// `Ok(None)` when the file is empty or is not a LIGGGHTS dump.
pub fn sniff_header(path: &Path) -> Result<Option<Header>, DumpError> {
    let mut head = Vec::with_capacity(1 << 16);
    open_maybe_gz(path)?
        .take(1 << 16)
        .read_to_end(&mut head)
        .map_err(|source| DumpError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    match crate::vtk::sniff(head.trim_ascii_start()) {
        crate::vtk::Sniffed::Particles => {
            let mut r = FrameReader::open(path)?;
            return Ok(match r.next() {
                Some(Ok(f)) => f.header().ok(),
                _ => None,
            });
        }
        crate::vtk::Sniffed::Other => return Ok(None),
        crate::vtk::Sniffed::NotVtk => {}
    }
    if !head.starts_with(b"ITEM: TIMESTEP") {
        return Ok(None);
    }
    Ok(parse_header(&head, path, 1).ok())
}

/// What the first bytes of `path` say about VTK.
fn sniff_vtk(path: &Path) -> Result<crate::vtk::Sniffed, DumpError> {
    let mut head = Vec::with_capacity(4096);
    open_maybe_gz(path)?
        .take(4096)
        .read_to_end(&mut head)
        .map_err(|source| DumpError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(crate::vtk::sniff(head.trim_ascii_start()))
}

/// A note for the user when `path` is a VTK file whose positions are single precision
/// (`Float32` points), `None` otherwise.
pub fn precision_note(path: &Path) -> Option<String> {
    if sniff_vtk(path).ok()? != crate::vtk::Sniffed::Particles {
        return None;
    }
    let mut r = FrameReader::open(path).ok()?;
    let f = r.next()?.ok()?;
    f.single_precision().then(|| {
        format!(
            "{}: the VTK file holds positions as 32-bit floats (about 7 significant digits), (legacy ASCII files print 6): overlaps taken from the contact dumps the scene names do not depend on them, but overlaps computed from these positions are known to about 1e-7 of the coordinates; for full precision dump the atoms as text (`dump custom … x y z radius` with `dump_modify format` %.17g) or name a pair contact dump",
            path.display()
        )
    })
}

/// The timestep of the first frame of `path`; `None` for an empty file. Only the first two
/// lines are read, so a frame cut short later in its header still gets a place in the series
/// (and is reported as truncated when parsed).
fn first_timestep(path: &Path) -> Result<Option<u64>, DumpError> {
    match sniff_vtk(path)? {
        crate::vtk::Sniffed::Particles => {
            return crate::vtk::timestep_from_name(path).map(|t| Some(t.0));
        }
        crate::vtk::Sniffed::Other => return Ok(None),
        crate::vtk::Sniffed::NotVtk => {}
    }
    let mut head = Vec::with_capacity(256);
    open_maybe_gz(path)?
        .take(256)
        .read_to_end(&mut head)
        .map_err(|source| DumpError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    // Blank, or the first bytes of a frame header still being written (the timestep line not
    // yet ended: its digits may be cut short): no frame yet.
    let short = head.len() < 256 && memchr::memchr_iter(b'\n', &head).count() < 2;
    if head.iter().all(u8::is_ascii_whitespace)
        || b"ITEM: TIMESTEP".starts_with(head.trim_ascii())
        || (short && head.starts_with(b"ITEM: TIMESTEP"))
    {
        return Ok(None);
    }
    let mut lines = head
        .split(|&c| c == b'\n')
        .skip_while(|l| l.trim_ascii().is_empty());
    if lines.next().map(|l| l.trim_ascii_end()) != Some(&b"ITEM: TIMESTEP"[..]) {
        let msg = match crate::reader::other_format(&head) {
            Some(what) => format!(
                "{what}, not a LIGGGHTS dump; rca reads `dump custom` and `dump local` text (plain or gzip) and VTK particle files"
            ),
            None => "not a LIGGGHTS dump: expected `ITEM: TIMESTEP`".to_string(),
        };
        return Err(DumpError::syntax(path, 1, msg));
    }
    let step = lines
        .next()
        .and_then(|l| std::str::from_utf8(l).ok())
        .and_then(|l| l.trim().parse().ok());
    match step {
        Some(t) => Ok(Some(t)),
        None => Err(DumpError::syntax(
            path,
            2,
            "expected a timestep (integer) after `ITEM: TIMESTEP`",
        )),
    }
}

/// The dump style of `path`, or `None` if it is not a dump (or is empty).
pub fn sniff_kind(path: &Path) -> Result<Option<DumpKind>, DumpError> {
    Ok(sniff_header(path)?.map(|h| h.kind))
}

/// Frames of several files in increasing timestep order.
///
/// Files are ordered by their first timestep; frames must then increase strictly across the
/// whole series (an overlap between files is an error naming both). Only one frame is held
/// ahead, to know whether the current one is the last of the series.
pub struct DumpSeries {
    files: Vec<PathBuf>,
    /// First timestep of each file.
    first: Vec<u64>,
    /// Files left out because they hold no frame.
    empty: Vec<PathBuf>,
    /// VTK files without particles left out (LIGGGHTS' bounding-box companions, which a
    /// glob like `atoms_*.vtk` also matches).
    companions: Vec<PathBuf>,
    next_file: usize,
    reader: Option<FrameReader>,
    ahead: Option<RawFrame>,
    last: Option<(u64, PathBuf)>,
    done: bool,
    /// Buffers of frames already processed, for the next files' frames (see [`recycle`]).
    ///
    /// [`recycle`]: DumpSeries::recycle
    spare: Vec<Vec<u8>>,
}

/// Buffers kept for reuse at most (a run has two batches of frames in flight).
const SPARE: usize = 16;

impl DumpSeries {
    /// Orders `files` by their first timestep. Files with no frame are left out.
    pub fn open(files: Vec<PathBuf>) -> Result<Self, DumpError> {
        let mut keyed = Vec::with_capacity(files.len());
        let mut empty = Vec::new();
        let mut companions = Vec::new();
        for f in files {
            if sniff_vtk(&f)? == crate::vtk::Sniffed::Other {
                companions.push(f);
                continue;
            }
            match first_timestep(&f)? {
                Some(t) => keyed.push((t, f)),
                None => empty.push(f),
            }
        }
        if keyed.is_empty()
            && let Some(c) = companions.first()
        {
            return Err(DumpError::syntax(
                c,
                1,
                "a VTK file without particles (LIGGGHTS' bounding-box companion, or another dataset): name the particle files (the dump's own, e.g. atoms_*.vtp)",
            ));
        }
        keyed.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        Ok(DumpSeries {
            first: keyed.iter().map(|(t, _)| *t).collect(),
            empty,
            companions,
            files: keyed.into_iter().map(|(_, f)| f).collect(),
            next_file: 0,
            reader: None,
            ahead: None,
            last: None,
            done: false,
            spare: Vec::new(),
        })
    }

    /// Takes back the bytes of a frame that is done with, to read a later file into: a frame's
    /// text is tens of MB, and reusing its buffer saves a page fault per 4 KiB and keeps the
    /// allocator from scattering buffers of slightly different sizes over the heap.
    /// Kept only while files remain to be opened (a buffer is taken per file), so frames
    /// cut from one multi-frame file are never hoarded.
    pub fn recycle(&mut self, bytes: Vec<u8>) {
        let files_left = self.files.len().saturating_sub(self.next_file);
        if self.spare.len() < SPARE.min(files_left) && bytes.capacity() > 0 {
            self.spare.push(bytes);
        }
    }

    /// Leaves out, without reading them, the leading files whose frames all have timesteps
    /// `≤ after` (known because the next file starts at `after + 1` or earlier: timesteps
    /// increase across the series). Resuming or following a run then costs the new files only.
    /// Call before the first frame is read; returns the number of files left out.
    pub fn skip_through(&mut self, after: u64) -> usize {
        if self.next_file > 0 || self.ahead.is_some() {
            return 0;
        }
        let mut k = 0;
        while k + 1 < self.files.len() && self.first[k + 1] <= after.saturating_add(1) {
            k += 1;
        }
        self.next_file = k;
        k
    }

    /// Files left out because they are empty (or blank).
    pub fn empty_files(&self) -> &[PathBuf] {
        &self.empty
    }

    /// VTK files without particles that were left out (bounding boxes).
    pub fn companion_files(&self) -> &[PathBuf] {
        &self.companions
    }

    /// Files in the order they are read.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    fn pull(&mut self) -> Result<Option<RawFrame>, DumpError> {
        loop {
            if let Some(r) = self.reader.as_mut() {
                match r.next() {
                    Some(f) => return f.map(Some),
                    None => self.reader = None,
                }
            }
            let Some(f) = self.files.get(self.next_file) else {
                return Ok(None);
            };
            self.next_file += 1;
            let buf = self.spare.pop().unwrap_or_default();
            self.reader = Some(FrameReader::open_with(f, buf)?);
        }
    }

    /// The next frame and whether it is the last of the whole series.
    pub fn next_frame(&mut self) -> Result<Option<(RawFrame, bool)>, DumpError> {
        if self.done {
            return Ok(None);
        }
        let cur = match self.ahead.take() {
            Some(f) => f,
            None => match self.pull() {
                Ok(Some(f)) => f,
                Ok(None) => {
                    self.done = true;
                    return Ok(None);
                }
                Err(e) => {
                    self.done = true;
                    return Err(e);
                }
            },
        };
        if let Some((t, p)) = &self.last
            && cur.timestep <= *t
        {
            self.done = true;
            let msg = if p.as_path() == cur.path.as_path() {
                format!(
                    "frame (line {}) does not come after timestep {t} earlier in the same file: the timesteps restart (reset_timestep, or a run appended to an old file?); rca needs increasing timesteps, so split the file where they restart or dump each run to files of its own",
                    cur.first_line
                )
            } else {
                format!(
                    "frame (line {}) does not come after timestep {t} of {}; frames must have increasing timesteps across files",
                    cur.first_line,
                    p.display()
                )
            };
            return Err(DumpError::Frame {
                path: cur.path.to_path_buf(),
                timestep: cur.timestep,
                msg,
            });
        }
        self.last = Some((cur.timestep, cur.path.to_path_buf()));
        match self.pull() {
            Ok(next) => {
                let is_last = next.is_none();
                self.ahead = next;
                Ok(Some((cur, is_last)))
            }
            // The error belongs to the next frame: report it on the next call.
            Err(e) => {
                self.pending_error(e);
                Ok(Some((cur, false)))
            }
        }
    }

    fn pending_error(&mut self, e: DumpError) {
        self.files.truncate(self.next_file);
        self.first.truncate(self.next_file);
        self.reader = Some(FrameReader::failed_with(e));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(step: u64) -> String {
        format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z radius\n"
        )
    }

    #[test]
    fn recycled_buffers_carry_nothing_over() {
        // Files of different sizes, each frame's buffer handed back before the next is read:
        // a larger buffer is reused, a smaller one replaced; every frame is its file's bytes.
        let dir = tempfile::tempdir().unwrap();
        let mut texts = Vec::new();
        for (k, pad) in [(1u64, 3000usize), (2, 100), (3, 9000), (4, 50)].into_iter() {
            let text = frame(k) + &" ".repeat(pad) + "\n";
            std::fs::write(dir.path().join(format!("d_{k}.txt")), &text).unwrap();
            texts.push(text);
        }
        let files = (1..=4)
            .map(|k| dir.path().join(format!("d_{k}.txt")))
            .collect();
        let mut series = DumpSeries::open(files).unwrap();
        let mut seen = Vec::new();
        while let Some((f, _)) = series.next_frame().unwrap() {
            seen.push(String::from_utf8(f.bytes.clone()).unwrap());
            series.recycle(f.bytes);
        }
        assert_eq!(seen, texts);
    }

    #[test]
    fn orders_per_frame_files_numerically_and_checks_overlap() {
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for step in [1000u64, 200, 30] {
            let p = dir.path().join(format!("atoms_{step}.liggghts"));
            std::fs::write(&p, frame(step)).unwrap();
            files.push(p);
        }
        let multi = dir.path().join("more.liggghts");
        std::fs::write(&multi, frame(2000) + &frame(3000)).unwrap();
        files.push(multi.clone());
        std::fs::write(dir.path().join("empty"), "").unwrap();
        files.push(dir.path().join("empty"));
        let mut s = DumpSeries::open(files.clone()).unwrap();
        let mut got = Vec::new();
        while let Some((f, last)) = s.next_frame().unwrap() {
            got.push((f.timestep, last));
        }
        assert_eq!(
            got,
            [
                (30, false),
                (200, false),
                (1000, false),
                (2000, false),
                (3000, true)
            ]
        );

        std::fs::write(&multi, frame(20) + &frame(3000)).unwrap();
        std::fs::write(&files[0], frame(1000) + &frame(2500)).unwrap();
        let mut s = DumpSeries::open(files).unwrap();
        let mut err = None;
        loop {
            match s.next_frame() {
                Ok(Some(_)) => {}
                Ok(None) => break,
                Err(e) => {
                    err = Some(e.to_string());
                    break;
                }
            }
        }
        let err = err.expect("overlap must be detected");
        // more.liggghts (20, 3000) is read first, then atoms_30 goes back in time.
        assert!(
            err.contains("atoms_30.liggghts: timestep 30")
                && err.contains("after timestep 3000 of")
                && err.contains("more.liggghts"),
            "{err}"
        );
    }

    #[test]
    fn skip_through_leaves_out_only_files_that_are_done() {
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for (name, steps) in [("a", vec![10, 20]), ("b", vec![30]), ("c", vec![40, 50])] {
            let p = dir.path().join(name);
            std::fs::write(&p, steps.iter().map(|&t| frame(t)).collect::<String>()).unwrap();
            files.push(p);
        }
        let steps = |after: u64| {
            let mut s = DumpSeries::open(files.clone()).unwrap();
            let skipped = s.skip_through(after);
            let mut out = Vec::new();
            while let Some((f, _)) = s.next_frame().unwrap() {
                out.push(f.timestep);
            }
            (skipped, out)
        };
        assert_eq!(steps(5), (0, vec![10, 20, 30, 40, 50]));
        // File a may hold frames up to 29: it is kept until 29 is done.
        assert_eq!(steps(20), (0, vec![10, 20, 30, 40, 50]));
        assert_eq!(steps(29), (1, vec![30, 40, 50]));
        assert_eq!(steps(45), (2, vec![40, 50]));
        // The last file is always read.
        assert_eq!(steps(1000), (2, vec![40, 50]));
    }

    #[test]
    fn sniffs_kinds() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        std::fs::write(&a, frame(0)).unwrap();
        let b = dir.path().join("b");
        std::fs::write(&b, "solid x\n").unwrap();
        assert_eq!(sniff_kind(&a).unwrap(), Some(DumpKind::Atoms));
        assert_eq!(sniff_kind(&b).unwrap(), None);
        assert!(DumpSeries::open(vec![b]).is_err());
    }
}
