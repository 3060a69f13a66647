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
/// Files are ordered by their first timestep. A restarted run leaves timesteps that were
/// written twice, and the series keeps one frame per timestep:
/// - **across files** (the restarted run dumps to a file of its own): the later file wins.
///   Frames of a file whose timestep is at or after the first timestep of the next file are
///   superseded and never parsed (a crashed run's last frame, cut short, among them);
/// - **within one file** (`dump_modify append yes`, or `reset_timestep` after a minimisation):
///   the later frames win too. A file found to hold a second frame is scanned once for its
///   `ITEM: TIMESTEP` lines (one more read of that file), and a frame is kept only if no later
///   frame of the file has its timestep or an earlier one. Frames appended after that scan (a
///   run followed while it writes) cannot be known in advance: there a restart keeps the
///   frames already read and goes on after them.
///
/// Either way a note says which frames were left out ([`DumpSeries::take_notes`]). Only one
/// frame is held ahead, to know whether the current one is the last of the series.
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
    /// Frames left out for a timestep read twice, not yet reported.
    left_out: Vec<LeftOut>,
    /// Frames read from the file being read.
    frames_in_file: usize,
    /// The file being read, once scanned: the frames a later restart in it supersedes.
    scanned: Option<Scanned>,
}

/// Frames of one multi-frame file superseded by a restart later in the same file.
struct Scanned {
    path: PathBuf,
    /// `(line of the frame, line and timestep of the restart that supersedes it)`, by line.
    superseded: Vec<(usize, (usize, u64))>,
}

impl Scanned {
    /// The restart that supersedes the frame starting at `line`, if one does.
    fn restart_for(&self, path: &Path, line: usize) -> Option<(usize, u64)> {
        if self.path != path {
            return None;
        }
        let i = self.superseded.binary_search_by_key(&line, |e| e.0).ok()?;
        Some(self.superseded[i].1)
    }
}

/// Whether the timesteps of a text dump's frames ever fail to increase: a fast look (a
/// substring search over 1 MiB blocks, no line counting) for `ITEM: TIMESTEP` at the start of
/// a line and the number after it. Only when it finds a restart is the file read again line
/// by line ([`frame_timesteps`]) to place the frames.
fn has_restart(path: &Path) -> Result<bool, DumpError> {
    has_restart_in_blocks(path, 1 << 20)
}

/// [`has_restart`], reading `block` bytes at a time (small blocks in tests put headers
/// across block ends).
fn has_restart_in_blocks(path: &Path, block: usize) -> Result<bool, DumpError> {
    const PAT: &[u8] = b"ITEM: TIMESTEP";
    let finder = memchr::memmem::Finder::new(PAT);
    let mut r = open_maybe_gz(path)?;
    let io = |source| DumpError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut buf: Vec<u8> = Vec::with_capacity(2 * block);
    // The byte before `buf[0]` (`None` at the start of the file).
    let mut before: Option<u8> = None;
    let mut last: Option<u64> = None;
    let mut eof = false;
    while !eof {
        let old = buf.len();
        buf.resize(old + block, 0);
        let mut got = 0;
        while old + got < buf.len() {
            match r.read(&mut buf[old + got..]) {
                Ok(0) => {
                    eof = true;
                    break;
                }
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(io(e)),
            }
        }
        buf.truncate(old + got);
        // A header cut by the end of what was read is kept for the next block.
        let mut cut: Option<usize> = None;
        let mut pos = 0;
        while let Some(i) = finder.find(&buf[pos..]) {
            let p = pos + i;
            pos = p + PAT.len();
            let at_line_start = match p {
                0 => before.is_none_or(|b| b == b'\n'),
                _ => buf[p - 1] == b'\n',
            };
            let line_end = |from: usize| memchr::memchr(b'\n', &buf[from..]).map(|k| from + k);
            let ends = line_end(p).map(|e1| (e1, line_end(e1 + 1)));
            let (e1, e2) = match ends {
                Some((e1, Some(e2))) => (e1, e2),
                Some((e1, None)) if eof => (e1, buf.len()),
                _ if eof => break,
                _ => {
                    cut = Some(p);
                    break;
                }
            };
            if !at_line_start || buf[p..e1].trim_ascii_end() != PAT {
                continue;
            }
            let step = std::str::from_utf8(&buf[e1 + 1..e2])
                .ok()
                .and_then(|l| l.trim().parse::<u64>().ok());
            if let Some(t) = step {
                if last.is_some_and(|l| t <= l) {
                    return Ok(true);
                }
                last = Some(t);
            }
            pos = e2;
        }
        // Done with everything before the cut header, or else all but a tail that could
        // hold the start of one.
        let done = cut.unwrap_or_else(|| {
            buf.len()
                .saturating_sub(PAT.len() - 1)
                .max(pos.min(buf.len()))
        });
        if done > 0 {
            before = Some(buf[done - 1]);
            buf.drain(..done);
        }
    }
    Ok(false)
}

/// `(line, timestep)` of every frame of a text dump, from its `ITEM: TIMESTEP` lines.
fn frame_timesteps(path: &Path) -> Result<Vec<(usize, u64)>, DumpError> {
    use std::io::BufRead;
    let mut r = std::io::BufReader::with_capacity(1 << 20, open_maybe_gz(path)?);
    let mut out = Vec::new();
    let mut line = Vec::with_capacity(256);
    let mut n = 0usize;
    let mut header_at: Option<usize> = None;
    loop {
        line.clear();
        let got = r
            .read_until(b'\n', &mut line)
            .map_err(|source| DumpError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        if got == 0 {
            break;
        }
        n += 1;
        if let Some(at) = header_at.take() {
            // A timestep that does not parse is the frame's own error, met when it is read.
            if let Some(t) = std::str::from_utf8(&line)
                .ok()
                .and_then(|l| l.trim().parse::<u64>().ok())
            {
                out.push((at, t));
            }
        } else if line.trim_ascii_end() == b"ITEM: TIMESTEP" {
            header_at = Some(n);
        }
    }
    Ok(out)
}

/// The frames of `frames` (in file order) that a later frame supersedes: those with a later
/// frame at the same or an earlier timestep. Each is paired with the first restart after it
/// (the line and timestep of the first frame after it whose timestep does not increase).
fn superseded_frames(frames: &[(usize, u64)]) -> Vec<(usize, (usize, u64))> {
    let mut out = Vec::new();
    let mut later_min = u64::MAX;
    let mut next_restart: Option<(usize, u64)> = None;
    for (k, &(line, t)) in frames.iter().enumerate().rev() {
        if t >= later_min
            && let Some(r) = next_restart
        {
            out.push((line, r));
        }
        later_min = later_min.min(t);
        if k > 0 && t <= frames[k - 1].1 {
            next_restart = Some((line, t));
        }
    }
    out.reverse();
    out
}

/// A run of frames of one file left out because their timesteps were read elsewhere.
#[derive(Clone, Debug, PartialEq, Eq)]
struct LeftOut {
    path: PathBuf,
    /// Line of the first frame left out.
    line: usize,
    /// Timesteps of the first and last frame left out.
    from: u64,
    through: u64,
    frames: usize,
    /// Why: the later file that has these timesteps, or `None` for a restart within the file
    /// (the timestep the file had reached before).
    cause: LeftOutCause,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum LeftOutCause {
    /// The next file starts at this timestep.
    LaterFile(PathBuf, u64),
    /// A restart later in the file, at this line and timestep, has these timesteps again.
    LaterRestart(usize, u64),
    /// Appended after the file was scanned: its timesteps restart here, after this one.
    Restart(u64),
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
            left_out: Vec::new(),
            frames_in_file: 0,
            scanned: None,
        })
    }

    /// What was left out since the last call, one line per run of frames: a timestep written
    /// twice by a restarted run (see the type's documentation).
    pub fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.left_out)
            .into_iter()
            .map(|l| {
                let what = if l.frames == 1 {
                    format!("the frame at timestep {} (line {})", l.from, l.line)
                } else {
                    format!(
                        "{} frames at timesteps {}..={} (from line {})",
                        l.frames, l.from, l.through, l.line
                    )
                };
                match l.cause {
                    LeftOutCause::LaterFile(next, first) => format!(
                        "{}: {what} left out: {} starts at timestep {first} and is read instead (a restarted run?)",
                        l.path.display(),
                        next.display()
                    ),
                    LeftOutCause::LaterRestart(line, t) => format!(
                        "{}: {what} left out: the timesteps restart at line {line} (timestep {t}), and the frames after the restart are read instead (a run restarted with dump_modify append, or reset_timestep?)",
                        l.path.display()
                    ),
                    LeftOutCause::Restart(before) => format!(
                        "{}: {what} left out: the timesteps restart there after {before}, in frames appended after the file was first read (a run restarted with dump_modify append while being followed?); the frames up to {before} were read from before the restart, those after it from after",
                        l.path.display()
                    ),
                }
            })
            .collect()
    }

    /// Records `f` as left out for `cause`, joining it to the run of frames before it.
    fn leave_out(&mut self, f: &RawFrame, cause: LeftOutCause) {
        if let Some(l) = self.left_out.last_mut()
            && l.path == f.path.as_path()
            && l.cause == cause
        {
            l.through = f.timestep;
            l.frames += 1;
            return;
        }
        self.left_out.push(LeftOut {
            path: f.path.to_path_buf(),
            line: f.first_line,
            from: f.timestep,
            through: f.timestep,
            frames: 1,
            cause,
        });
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
                    Some(Ok(f)) => {
                        // `next_file` is one past the file being read: the next file's first
                        // timestep supersedes this file's frames from there on.
                        if let (Some(&first), Some(next)) = (
                            self.first.get(self.next_file),
                            self.files.get(self.next_file),
                        ) && f.timestep >= first
                        {
                            let cause = LeftOutCause::LaterFile(next.clone(), first);
                            self.leave_out(&f, cause);
                            self.recycle(f.bytes);
                            continue;
                        }
                        self.frames_in_file += 1;
                        if self.frames_in_file == 2 && f.format == crate::FrameFormat::Text {
                            // A multi-frame file: find the restarts in it before its first
                            // frame is handed out (it is held ahead).
                            let superseded = if has_restart(&f.path)? {
                                superseded_frames(&frame_timesteps(&f.path)?)
                            } else {
                                Vec::new()
                            };
                            self.scanned = Some(Scanned {
                                path: f.path.to_path_buf(),
                                superseded,
                            });
                        }
                        return Ok(Some(f));
                    }
                    Some(Err(e)) => return Err(e),
                    None => self.reader = None,
                }
            }
            let Some(f) = self.files.get(self.next_file) else {
                return Ok(None);
            };
            self.next_file += 1;
            self.frames_in_file = 0;
            self.scanned = None;
            let buf = self.spare.pop().unwrap_or_default();
            self.reader = Some(FrameReader::open_with(f, buf)?);
        }
    }

    /// The next frame and whether it is the last of the whole series.
    pub fn next_frame(&mut self) -> Result<Option<(RawFrame, bool)>, DumpError> {
        if self.done {
            return Ok(None);
        }
        loop {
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
            // Look ahead first: reaching the second frame of a file scans it for restarts,
            // which may supersede `cur`. An error belongs to the next frame: it is reported
            // on the next call.
            let (next, pending) = match self.pull() {
                Ok(next) => (next, None),
                Err(e) => (None, Some(e)),
            };
            let superseded = self
                .scanned
                .as_ref()
                .and_then(|s| s.restart_for(&cur.path, cur.first_line))
                .map(|(line, t)| LeftOutCause::LaterRestart(line, t));
            // Frames appended after the scan: a restart keeps what was read, goes on after.
            let cause = superseded.or_else(|| match &self.last {
                Some((t, p)) if cur.timestep <= *t && p.as_path() == cur.path.as_path() => {
                    Some(LeftOutCause::Restart(*t))
                }
                _ => None,
            });
            self.ahead = next;
            let failed_next = pending.is_some();
            if let Some(e) = pending {
                self.pending_error(e);
            }
            if let Some(cause) = cause {
                self.leave_out(&cur, cause);
                self.recycle(cur.bytes);
                continue;
            }
            // Across files, the later file's frames supersede (`pull`): an overlap left is a
            // bug.
            if let Some((t, p)) = &self.last
                && cur.timestep <= *t
            {
                self.done = true;
                let msg = format!(
                    "frame (line {}) does not come after timestep {t} of {}; frames must have increasing timesteps across files",
                    cur.first_line,
                    p.display()
                );
                return Err(DumpError::Frame {
                    path: cur.path.to_path_buf(),
                    timestep: cur.timestep,
                    msg,
                });
            }
            self.last = Some((cur.timestep, cur.path.to_path_buf()));
            let is_last = self.ahead.is_none() && !failed_next;
            return Ok(Some((cur, is_last)));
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

        // more.liggghts (20, 3000) starts first; its frame at 3000 is after atoms_30's start,
        // so the later files supersede it (a restarted run dumping to new files).
        std::fs::write(&multi, frame(20) + &frame(3000)).unwrap();
        std::fs::write(&files[0], frame(1000) + &frame(2500)).unwrap();
        let mut s = DumpSeries::open(files).unwrap();
        let mut got = Vec::new();
        while let Some((f, _)) = s.next_frame().unwrap() {
            got.push(f.timestep);
        }
        assert_eq!(got, [20, 30, 200, 1000, 2500]);
        let notes = s.take_notes();
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(
            notes[0].contains("more.liggghts: the frame at timestep 3000 (line 10) left out")
                && notes[0].contains("atoms_30.liggghts starts at timestep 30"),
            "{notes:?}"
        );
        assert!(s.take_notes().is_empty(), "said once");
    }

    /// Timesteps read from one multi-frame file with these frames, and the notes.
    fn read_one_file(steps: &[u64]) -> (Vec<u64>, Vec<String>) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("all.liggghts");
        std::fs::write(&p, steps.iter().map(|&t| frame(t)).collect::<String>()).unwrap();
        let mut s = DumpSeries::open(vec![p]).unwrap();
        let mut got = Vec::new();
        while let Some((f, _)) = s.next_frame().unwrap() {
            got.push(f.timestep);
        }
        (got, s.take_notes())
    }

    #[test]
    fn a_restart_within_a_file_keeps_the_later_frames() {
        // Restarted from the restart file at 25 after dumping 30 and 40 (dump_modify append).
        let (got, notes) = read_one_file(&[10, 20, 30, 40, 25, 35, 45]);
        assert_eq!(got, [10, 20, 25, 35, 45]);
        assert_eq!(notes.len(), 1);
        assert!(
            notes[0].ends_with("all.liggghts: 2 frames at timesteps 30..=40 (from line 19) left out: the timesteps restart at line 37 (timestep 25), and the frames after the restart are read instead (a run restarted with dump_modify append, or reset_timestep?)"),
            "{notes:?}"
        );
        // reset_timestep after a minimisation: the run proper wins, minimisation frames go.
        let (got, notes) = read_one_file(&[0, 10, 20, 0, 10, 20, 30]);
        assert_eq!(got, [0, 10, 20, 30]);
        assert_eq!(notes.len(), 1);
        assert!(
            notes[0].contains("3 frames at timesteps 0..=20 (from line 1) left out"),
            "{notes:?}"
        );
        // Two restarts, the second reaching further back than the first.
        let (got, notes) = read_one_file(&[10, 20, 30, 25, 35, 15, 40]);
        assert_eq!(got, [10, 15, 40]);
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(
            notes[0].contains("timesteps 20..=30") && notes[0].contains("(timestep 25)"),
            "{notes:?}"
        );
        assert!(
            notes[1].contains("timesteps 25..=35") && notes[1].contains("(timestep 15)"),
            "{notes:?}"
        );
        // A timestep written twice in a row (the same step at the end of one run and the start
        // of the next): the second copy is read.
        let (got, notes) = read_one_file(&[10, 20, 20, 30]);
        assert_eq!(got, [10, 20, 30]);
        assert!(
            notes[0].contains("the frame at timestep 20 (line 10) left out"),
            "{notes:?}"
        );
        // Without a restart, no note.
        assert_eq!(read_one_file(&[1, 2, 3]), (vec![1, 2, 3], vec![]));
    }

    #[test]
    fn the_fast_restart_look_agrees_with_the_line_by_line_read_across_blocks() {
        // Frames of uneven sizes over several 1 MiB blocks, so that headers fall across block
        // ends at many offsets; a restart at each of several places, or none.
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("multi.liggghts");
        let row = "1 1 0.5 0.25 0.125 0.005\n";
        let mut seed = 12345u64;
        let mut sizes = Vec::new();
        for _ in 0..120 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            sizes.push(((seed >> 33) % 700) as usize);
        }
        for restart_at in [None, Some(2), Some(57), Some(119)] {
            let mut text = String::new();
            for (k, &n) in sizes.iter().enumerate() {
                let step = match restart_at {
                    Some(r) if k >= r => (k - r) as u64 * 10 + 5,
                    _ => k as u64 * 10,
                };
                text += &format!(
                    "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z radius\n"
                );
                text += &row.repeat(n);
            }
            assert!(text.len() > 1 << 20);
            std::fs::write(&p, &text).unwrap();
            let frames = frame_timesteps(&p).unwrap();
            assert_eq!(frames.len(), sizes.len());
            let restarts = frames.windows(2).any(|w| w[1].1 <= w[0].1);
            assert_eq!(restarts, restart_at.is_some());
            assert_eq!(has_restart(&p).unwrap(), restarts, "{restart_at:?}");
            for block in [1, 7, 13, 14, 15, 64, 1000, 4099] {
                assert_eq!(
                    has_restart_in_blocks(&p, block).unwrap(),
                    restarts,
                    "{restart_at:?}, blocks of {block}"
                );
            }
        }
    }

    #[test]
    fn superseded_frames_pair_each_with_its_restart() {
        let f = |steps: &[u64]| {
            let frames: Vec<(usize, u64)> =
                steps.iter().enumerate().map(|(k, &t)| (k, t)).collect();
            superseded_frames(&frames)
        };
        assert_eq!(f(&[10, 20, 30, 40, 25, 35]), [(2, (4, 25)), (3, (4, 25))]);
        assert_eq!(
            f(&[10, 20, 30, 25, 35, 15, 40]),
            [(1, (3, 25)), (2, (3, 25)), (3, (5, 15)), (4, (5, 15))]
        );
        assert!(f(&[1, 2, 3]).is_empty());
        assert!(f(&[]).is_empty());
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
