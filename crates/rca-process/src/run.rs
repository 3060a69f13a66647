//! Streaming a run: frames read in order, processed in parallel batches, rows written in
//! order as each batch finishes.
//!
//! [`run`] reads up to [`RunOptions::batch`] timesteps (the atom frame and the local dump
//! frames of the same timestep, kept in step) sequentially, processes them with rayon in the
//! caller's pool while it reads the next batch, and writes their rows in timestep order, so
//! memory is bounded by two batches. Under [`RunOptions::partition`] every frame is read, to
//! keep the dumps in step, but only this rank's are parsed; [`RunOptions::after`] skips the
//! frames an earlier output already holds. The only frames skipped with a warning
//! ([`RunEvent::SkippedLast`]) are those of dumps still being written: a last frame truncated
//! or cut short (its file not ending in a newline) in any of its dumps, a local dump with no
//! frame yet for the last timestep, a dump file with no frame yet. A frame that fails becomes
//! `error` rows unless [`RunOptions::fail_fast`]; [`RunOptions::interrupt`] stops the run once
//! the frames in flight are written.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use rca_dump::{DumpSeries, RawFrame};
use rca_scene::Scene;

use crate::ProcessError;
use crate::frame::{ContactCache, FrameConfig, FrameInput, Mode, evaluate, parse_frame};
use crate::inputs::Inputs;
use crate::row::Table;
use crate::vtk::VtkSeries;
use crate::{Header, Layout};

/// One value of a sweep: the scene with one parameter changed.
#[derive(Clone, Debug)]
pub struct Variant {
    /// The parameter's key path in the scene file (`materials.reductant.conductivity`).
    pub parameter: String,
    /// Its value.
    pub value: f64,
    /// The scene with that value.
    pub scene: Scene,
}

/// The CSV lines of one frame, and its timestep.
type FrameLines = (Vec<Vec<String>>, u64);

/// Options of a run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Conduction modes, solved in this order on every frame.
    pub modes: Vec<Mode>,
    /// Row layout when there are several modes.
    pub layout: Layout,
    /// Add per-stage timing columns.
    pub timings: bool,
    /// Frames processed at once; the next batch is read while one is processed, so memory
    /// is bounded by two batches of this many frames.
    pub batch: usize,
    /// `Some((rank, ranks))`: process only frames whose index (0-based, in timestep order)
    /// is `rank` modulo `ranks` — the frames of one MPI rank. `None`: every frame.
    pub partition: Option<(usize, usize)>,
    /// Solver options (method, tolerance).
    pub solve: rca_solver::SolveOptions,
    /// Write ParaView files of every frame and mode into this directory.
    pub vtk: Option<PathBuf>,
    /// Write every solved system (grounded Laplacian and right-hand side, Matrix Market) into
    /// this directory.
    pub export_matrix: Option<PathBuf>,
    /// A sweep: evaluate every frame under each of these scenes instead of the run's scene.
    pub variants: Vec<Variant>,
    /// Stop at the first frame that fails, instead of writing an `error` row for it and going
    /// on.
    pub fail_fast: bool,
    /// Skip frames up to and including this timestep (resuming an earlier output).
    pub after: Option<u64>,
    /// Write the header line (not when appending to an earlier output).
    pub header: bool,
    /// Set from outside (Ctrl-C) to stop after the frames in flight are written.
    pub interrupt: Option<Arc<AtomicBool>>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            modes: Vec::new(),
            layout: Layout::Wide,
            timings: false,
            batch: 1,
            partition: None,
            solve: rca_solver::SolveOptions::default(),
            vtk: None,
            export_matrix: None,
            variants: Vec::new(),
            fail_fast: false,
            after: None,
            header: true,
            interrupt: None,
        }
    }
}

impl RunOptions {
    /// The shape of the table this run writes: its modes, layout, timing and sweep columns.
    pub fn table_header(&self) -> Header {
        Header {
            modes: self.modes.iter().map(Mode::name).collect(),
            layout: self.layout,
            timings: self.timings,
            sweep: !self.variants.is_empty(),
        }
    }

    /// The CSV writer of this run's table (MPI ranks and the one-process run use the same).
    pub fn table(&self) -> Table {
        Table {
            header: self.table_header(),
        }
    }

    /// The key fields of each line of one frame, in the order the run writes them
    /// ([`Header::frame_keys`]).
    pub fn frame_keys(&self) -> Vec<Vec<String>> {
        let sweep: Vec<(String, f64)> = self
            .variants
            .iter()
            .map(|v| (v.parameter.clone(), v.value))
            .collect();
        self.table_header().frame_keys(&sweep)
    }
}

/// Progress reported while running.
#[derive(Clone, Debug)]
pub enum RunEvent {
    /// A frame's rows were written (also its `error` rows).
    Row {
        /// Its timestep.
        timestep: u64,
    },
    /// Something the user should know; the run goes on.
    Warning(String),
    /// Why a frame's rows are `status=error` (the run goes on); front ends show it even when
    /// told to be quiet.
    FrameError(String),
    /// The last frame was skipped as still being written (truncated, or its dump ends
    /// without a newline), or a dump file has no frame yet; when following a run, it is read
    /// again on the next poll.
    SkippedLast(String),
}

/// What a finished run did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunSummary {
    /// Rows written.
    pub rows: usize,
    /// Frames skipped (truncated last frame).
    pub skipped: usize,
    /// Frames that failed (an `error` row each; see the warnings).
    pub failed: usize,
    /// The run stopped early on [`RunOptions::interrupt`].
    pub interrupted: bool,
    /// Timestep of the last frame written.
    pub last_timestep: Option<u64>,
    /// Surfaces that no conductive particle touched, for the caller to warn about once
    /// ([`Untouched::warnings`]) after all its runs (a `--follow` is many).
    pub untouched: Untouched,
}

/// Which surfaces no conductive particle touched, in how many of the evaluated frames.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Untouched {
    /// Frames evaluated (read and solved, open circuits included).
    pub frames: usize,
    /// Per surface: the first timestep and the number of frames in which it was untouched.
    pub surfaces: std::collections::BTreeMap<String, (u64, usize)>,
}

impl Untouched {
    /// Add another run's counts (the next poll of a `--follow`).
    pub fn merge(&mut self, other: Untouched) {
        self.frames += other.frames;
        for (name, (first, frames)) in other.surfaces {
            let e = self.surfaces.entry(name).or_insert((first, 0));
            e.0 = e.0.min(first);
            e.1 += frames;
        }
    }

    /// One warning per untouched surface. An open circuit from a surface nothing touches is
    /// most often a wrong mesh index or position, not physics: untouched in every frame, that
    /// is what the warning points to; in some frames only, an empty or settling bed.
    pub fn warnings(&self) -> Vec<String> {
        let total = self.frames;
        self.surfaces
            .iter()
            .map(|(name, &(first, frames))| {
                if frames >= total {
                    format!(
                        "surface {name} is touched by no conductive particle in {frames} frame(s) (first at timestep {first}): its rows are open circuits; check its mesh index or shape (`rca check`)"
                    )
                } else {
                    format!(
                        "surface {name} is touched by no conductive particle in {frames} of {total} frame(s) (first at timestep {first}): those rows are open circuits (an empty or settling bed?)"
                    )
                }
            })
            .collect()
    }
}

/// A local-dump series read in step with the atom frames.
struct LocalStream {
    what: &'static str,
    files: Vec<PathBuf>,
    series: DumpSeries,
    ahead: Option<RawFrame>,
    ended: bool,
}

impl LocalStream {
    fn open(
        what: &'static str,
        files: &[PathBuf],
        after: Option<u64>,
    ) -> Result<Self, ProcessError> {
        let mut series = DumpSeries::open(files.to_vec())?;
        if let Some(after) = after {
            series.skip_through(after);
        }
        Ok(LocalStream {
            what,
            files: files.to_vec(),
            series,
            ahead: None,
            ended: false,
        })
    }

    /// The frame at `timestep`, skipping earlier ones; `None` if there is none.
    fn take(&mut self, timestep: u64) -> Result<Option<RawFrame>, ProcessError> {
        loop {
            if self.ahead.is_none() && !self.ended {
                match self.series.next_frame()? {
                    Some((f, _)) => self.ahead = Some(f),
                    None => self.ended = true,
                }
            }
            match &self.ahead {
                None => return Ok(None),
                Some(f) if f.timestep < timestep => self.ahead = None,
                Some(f) if f.timestep == timestep => return Ok(self.ahead.take()),
                Some(_) => return Ok(None),
            }
        }
    }

    fn missing(&self, atoms: &RawFrame) -> ProcessError {
        let name = |f: &PathBuf| f.display().to_string();
        // A run of thousands of per-frame files is named by its first and last.
        let files = match self.files.as_slice() {
            [] => String::new(),
            [a] => name(a),
            [a, b] => format!("{}, {}", name(a), name(b)),
            [a, .., z] => format!("{} files, {} … {}", self.files.len(), name(a), name(z)),
        };
        ProcessError::Frame {
            path: atoms.path.to_path_buf(),
            timestep: atoms.timestep,
            msg: format!(
                "the {} dump has no frame for this timestep (read {files})",
                self.what
            ),
        }
    }
}

fn write_line(out: &mut impl Write, fields: &[String]) -> Result<(), ProcessError> {
    out.write_all(fields.join(",").as_bytes())
        .and_then(|_| out.write_all(b"\n"))
        .map_err(ProcessError::Output)
}

/// What a run refuses before reading anything.
fn check_options(scene: &Scene, opts: &RunOptions) -> Result<(), ProcessError> {
    if opts.modes.is_empty() {
        return Err(ProcessError::Input(
            "no conduction mode: name a cathode and an anode".to_string(),
        ));
    }
    scene.check_modes(&opts.modes)?;
    if opts.vtk.is_some() && !opts.variants.is_empty() {
        return Err(ProcessError::Input(
            "field output (--vtk) is for a run, not a sweep".to_string(),
        ));
    }
    if let (Some(dir), Some(stem)) = (&opts.export_matrix, Mode::stems_collide(&opts.modes)) {
        return Err(ProcessError::Input(format!(
            "--export-matrix: two modes would write the same files {}/TIMESTEP_{stem}.mtx; rename a surface (its name with '-' collides)",
            dir.display()
        )));
    }
    Ok(())
}

/// Surfaces touched by no conductive particle, counted over the frames as they are evaluated
/// (from several threads).
#[derive(Default)]
struct UntouchedCount {
    frames: std::sync::atomic::AtomicUsize,
    /// Per surface: (first timestep, frames).
    surfaces: std::sync::Mutex<std::collections::BTreeMap<String, (u64, usize)>>,
}

impl UntouchedCount {
    /// Counts one evaluated frame: each surface once, however many modes use it.
    fn note(&self, modes: &[Mode], res: &crate::FrameResult) {
        self.frames.fetch_add(1, Ordering::Relaxed);
        let mut names: Vec<&String> = Vec::new();
        for (m, r) in modes.iter().zip(&res.modes) {
            for (name, n) in [(&m.cathode, r.n_cathode), (&m.anode, r.n_anode)] {
                if n == 0 && !names.contains(&name) {
                    names.push(name);
                }
            }
        }
        if let Ok(mut u) = self.surfaces.lock() {
            for name in names {
                let e = u.entry(name.clone()).or_insert((res.timestep, 0));
                e.0 = e.0.min(res.timestep);
                e.1 += 1;
            }
        }
    }

    fn into_untouched(self) -> Untouched {
        Untouched {
            frames: self.frames.into_inner(),
            surfaces: self.surfaces.into_inner().unwrap_or_default(),
        }
    }
}

/// What every frame of a run is evaluated with, and what it counts.
struct FrameWork<'a> {
    cfg: FrameConfig<'a>,
    scene: &'a Scene,
    opts: &'a RunOptions,
    table: Table,
    vtk: Option<VtkSeries>,
    untouched: UntouchedCount,
}

impl FrameWork<'_> {
    /// One frame: parsed once, evaluated under the run's scene (or each sweep value's), its
    /// lines and its timestep.
    fn lines(&self, input: &FrameInput) -> Result<FrameLines, ProcessError> {
        let parsed = parse_frame(&self.cfg, input)?;
        check_not_cut_short(input)?;
        let modes = &self.opts.modes;
        let mut contacts = ContactCache::default();
        if self.opts.variants.is_empty() {
            let (res, fields) = evaluate(&self.cfg, self.scene, modes, &parsed, &mut contacts)?;
            self.untouched.note(modes, &res);
            if let Some(v) = &self.vtk {
                v.write_frame(&parsed.atoms, self.scene, &fields)?;
            }
            return Ok((self.table.lines(&res, None), res.timestep));
        }
        let mut lines = Vec::new();
        for v in &self.opts.variants {
            let (res, _) = evaluate(&self.cfg, &v.scene, modes, &parsed, &mut contacts)
                .map_err(|e| under_variant(e, v))?;
            self.untouched.note(modes, &res);
            lines.extend(self.table.lines(&res, Some((&v.parameter, v.value))));
        }
        Ok((lines, parsed.atoms.timestep))
    }
}

/// LIGGGHTS ends every line with a newline: a file that does not end with one was cut short,
/// and its last number may have lost digits. (Checked after parsing, which names a frame
/// short of rows more precisely.)
fn check_not_cut_short(input: &FrameInput) -> Result<(), ProcessError> {
    for f in [
        Some(&input.atoms),
        input.pairs.as_ref(),
        input.walls.as_ref(),
    ]
    .into_iter()
    .flatten()
    {
        if f.is_cut_short() {
            return Err(ProcessError::Frame {
                path: f.path.to_path_buf(),
                timestep: f.timestep,
                msg: "the file ends without a newline, so its last line may be cut short (a truncated file?)".to_string(),
            });
        }
    }
    Ok(())
}

/// A frame's error under a sweep value names the value.
fn under_variant(e: ProcessError, v: &Variant) -> ProcessError {
    match e {
        ProcessError::Frame {
            path,
            timestep,
            msg,
        } => ProcessError::Frame {
            path,
            timestep,
            msg: format!("with {} = {}: {msg}", v.parameter, v.value),
        },
        e => e,
    }
}

/// The dumps opened, in step, from `opts.after` on; notes about them told.
fn open_reading(
    inputs: &Inputs,
    opts: &RunOptions,
    on_event: &(dyn Fn(RunEvent) + Sync),
) -> Result<Reading, ProcessError> {
    let mut atoms = DumpSeries::open(inputs.atoms.clone())?;
    for f in atoms.empty_files() {
        on_event(RunEvent::SkippedLast(format!(
            "{}: no frame (empty, or its first header not written yet); left out",
            f.display()
        )));
    }
    if let Some(note) = atoms
        .files()
        .first()
        .and_then(|f| rca_dump::precision_note(f))
    {
        on_event(RunEvent::Warning(note));
    }
    if let Some(after) = opts.after {
        atoms.skip_through(after);
    }
    let pairs = inputs
        .pairs
        .as_ref()
        .map(|(f, _)| LocalStream::open("pair contact", f, opts.after))
        .transpose()?;
    let walls = inputs
        .walls
        .as_ref()
        .map(|(f, _)| LocalStream::open("wall contact", f, opts.after))
        .transpose()?;
    Ok(Reading {
        atoms,
        pairs,
        walls,
        frame_index: 0,
    })
}

/// Runs the pipeline, writing CSV to `out`. Rows are flushed batch by batch, so an
/// interrupted or failed run leaves a valid CSV of the rows before the failure.
///
/// Parallelism is that of the calling rayon pool.
pub fn run(
    scene: &Scene,
    inputs: &Inputs,
    opts: &RunOptions,
    mut out: impl Write,
    on_event: &(dyn Fn(RunEvent) + Sync),
) -> Result<RunSummary, ProcessError> {
    check_options(scene, opts)?;
    let cache = rca_solver::SymbolicCache::new();
    let type_radius = crate::frame::type_radii(scene);
    let work = FrameWork {
        cfg: FrameConfig {
            pair_layout: inputs.pairs.as_ref().map(|(_, l)| l),
            wall_layout: inputs.walls.as_ref().map(|(_, l)| l),
            solve: opts.solve,
            cache: Some(&cache),
            fields: opts.vtk.is_some(),
            type_radius: &type_radius,
            periodic: scene.dump.periodic,
            export_matrix: opts.export_matrix.as_deref(),
        },
        scene,
        opts,
        table: opts.table(),
        vtk: opts
            .vtk
            .as_ref()
            .map(|dir| VtkSeries::create(dir, scene, &opts.modes))
            .transpose()?,
        untouched: UntouchedCount::default(),
    };
    let mut reading = open_reading(inputs, opts, on_event)?;
    if opts.header {
        write_line(&mut out, &work.table.header())?;
    }
    out.flush().map_err(ProcessError::Output)?;

    let mut summary = RunSummary::default();
    let batch_size = opts.batch.max(1);
    let mut next = reading.batch(batch_size, opts);
    loop {
        let Batch {
            frames: batch,
            missing,
            pending,
            finished,
            skipped,
            left_out,
        } = next;
        // A batch's warnings are told when it is taken up (after the rows before it), so a
        // batch read ahead but never processed says nothing.
        summary.skipped += skipped.len();
        for m in skipped {
            on_event(RunEvent::SkippedLast(m));
        }
        for m in left_out {
            on_event(RunEvent::Warning(m));
        }
        // The next batch is read while this one is processed, so the pool is never idle
        // while a batch is read (with one thread, this is just the two in turn).
        let more = pending.is_none() && !finished && !batch.is_empty();
        let (mut results, following) = rayon::join(
            || {
                batch
                    .par_iter()
                    .enumerate()
                    .map(|(k, (input, _))| {
                        if missing.iter().any(|(m, _)| *m == k) {
                            // Its error is put in below; nothing to compute.
                            Err(ProcessError::Input(String::new()))
                        } else {
                            work.lines(input)
                        }
                    })
                    .collect::<Vec<Result<FrameLines, ProcessError>>>()
            },
            || more.then(|| reading.batch(batch_size, opts)),
        );
        for (k, e) in missing {
            results[k] = Err(e);
        }
        write_batch(&work, &mut out, results, &batch, &mut summary, on_event)?;
        if let Some(v) = &work.vtk {
            v.write_collections()?;
        }
        if let Some(e) = pending {
            return Err(e);
        }
        if finished || batch.is_empty() {
            break;
        }
        if opts
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
        {
            summary.interrupted = true;
            break;
        }
        // These frames are done with: their buffers take later files' frames.
        for (input, _) in batch {
            reading.recycle(input);
        }
        match following {
            Some(n) => next = n,
            None => break,
        }
    }
    summary.untouched = work.untouched.into_untouched();
    Ok(summary)
}

/// Writes a batch's results in order and flushes: a frame's lines, or for a frame that
/// failed its `error` lines (unless `fail_fast`), or the warning that a last frame still
/// being written is left out; counts them in `summary`.
fn write_batch(
    work: &FrameWork,
    out: &mut impl Write,
    results: Vec<Result<FrameLines, ProcessError>>,
    batch: &[(FrameInput, bool)],
    summary: &mut RunSummary,
    on_event: &(dyn Fn(RunEvent) + Sync),
) -> Result<(), ProcessError> {
    let keys: Vec<(&str, f64)> = work
        .opts
        .variants
        .iter()
        .map(|v| (v.parameter.as_str(), v.value))
        .collect();
    for (res, (input, is_last)) in results.into_iter().zip(batch) {
        match res {
            Ok((lines, timestep)) => {
                for l in &lines {
                    write_line(out, l)?;
                }
                summary.rows += lines.len();
                summary.last_timestep = Some(timestep);
                on_event(RunEvent::Row { timestep });
            }
            Err(ProcessError::Dump(e)) if *is_last && e.is_truncated() => {
                on_event(RunEvent::SkippedLast(format!(
                    "{e}; skipping this last frame (still being written?)"
                )));
                summary.skipped += 1;
            }
            Err(e @ (ProcessError::Dump(_) | ProcessError::Frame { .. }))
                if !work.opts.fail_fast =>
            {
                // One bad frame costs its own row only: say what is wrong and go on.
                let timestep = input.atoms.timestep;
                on_event(RunEvent::FrameError(format!(
                    "{e}; frame written as status=error"
                )));
                let time_s = work
                    .scene
                    .dump
                    .dt
                    .map(|dt| crate::frame::step_time(timestep, dt));
                let lines = work.table.error_lines(timestep, time_s, &keys);
                for l in &lines {
                    write_line(out, l)?;
                }
                summary.rows += lines.len();
                summary.failed += 1;
                summary.last_timestep = Some(timestep);
                on_event(RunEvent::Row { timestep });
            }
            Err(e) => {
                out.flush().map_err(ProcessError::Output)?;
                return Err(e);
            }
        }
    }
    out.flush().map_err(ProcessError::Output)
}

/// The dumps being read, in step.
struct Reading {
    atoms: DumpSeries,
    pairs: Option<LocalStream>,
    walls: Option<LocalStream>,
    /// Frames read so far (for the MPI partition).
    frame_index: usize,
}

impl Reading {
    /// Hands a processed frame's buffers back to the series they came from.
    fn recycle(&mut self, input: FrameInput) {
        self.atoms.recycle(input.atoms.bytes);
        for (stream, raw) in [
            (&mut self.pairs, input.pairs),
            (&mut self.walls, input.walls),
        ] {
            if let (Some(s), Some(r)) = (stream.as_mut(), raw) {
                s.series.recycle(r.bytes);
            }
        }
    }
}

/// Frames read for one round of processing.
struct Batch {
    /// Each frame's inputs, and whether it is the last of the series.
    frames: Vec<(FrameInput, bool)>,
    /// Frames (index into `frames`) a contact dump has no frame for: their error, written
    /// as their row instead of a result.
    missing: Vec<(usize, ProcessError)>,
    /// An error met after the frames (reported once they are written).
    pending: Option<ProcessError>,
    /// No frame is left.
    finished: bool,
    /// Last frames left out as still being written, with the reason.
    skipped: Vec<String>,
    /// Frames left out because a restarted run wrote their timesteps again (the dumps'
    /// notes, [`DumpSeries::take_notes`]).
    left_out: Vec<String>,
}

impl Reading {
    /// Reads up to `size` frames of this process's share.
    fn batch(&mut self, size: usize, opts: &RunOptions) -> Batch {
        let mut out = Batch {
            frames: Vec::with_capacity(size),
            missing: Vec::new(),
            pending: None,
            finished: false,
            skipped: Vec::new(),
            left_out: Vec::new(),
        };
        while out.frames.len() < size {
            let (raw, is_last) = match self.atoms.next_frame() {
                Ok(Some(f)) => f,
                Ok(None) => {
                    out.finished = true;
                    break;
                }
                Err(e) => {
                    out.pending = Some(e.into());
                    break;
                }
            };
            // Outer error: the dump could not be read (fatal). Inner error: it has no frame
            // for this timestep (a warning on the last frame, that frame's error row before
            // it: the frames after it are still read in step).
            type Took = Result<Option<RawFrame>, ProcessError>;
            let take = |s: &mut Option<LocalStream>| -> Result<Took, ProcessError> {
                match s {
                    None => Ok(Ok(None)),
                    Some(s) => Ok(match s.take(raw.timestep)? {
                        Some(f) => Ok(Some(f)),
                        None => Err(s.missing(&raw)),
                    }),
                }
            };
            let got = take(&mut self.pairs).and_then(|p| Ok((p, take(&mut self.walls)?)));
            let (p, w) = match got {
                Err(e) => {
                    out.pending = Some(e);
                    break;
                }
                Ok(pw) => pw,
            };
            // The contact frames found, and the error of the one missing, if any.
            let (p, w, missing) = match (p, w) {
                (Ok(p), Ok(w)) => (p, w, None),
                (Err(m), w) => (None, w.ok().flatten(), Some(m)),
                (Ok(p), Err(m)) => (p, None, Some(m)),
            };
            if is_last {
                // The last frame of a file still being written can lack a contact frame, or
                // have all its rows but its last line cut short (a number with digits
                // missing): a frame counts only when its file has the newline that ends it.
                if let Some(m) = missing {
                    out.skipped.push(format!(
                        "{m}; skipping this last frame (still being written?)"
                    ));
                    break;
                }
                if raw.is_cut_short()
                    || p.as_ref().is_some_and(RawFrame::is_cut_short)
                    || w.as_ref().is_some_and(RawFrame::is_cut_short)
                {
                    out.skipped.push(format!(
                        "{}: timestep {}: the dump ends without a newline; skipping this last frame (still being written?)",
                        raw.path.display(),
                        raw.timestep
                    ));
                    break;
                }
            }
            self.frame_index += 1;
            // With a partition, this process handles every `ranks`-th frame only (the
            // others were read to keep the dumps in step, never parsed).
            let mine = opts
                .partition
                .is_none_or(|(rank, ranks)| (self.frame_index - 1) % ranks == rank)
                && opts.after.is_none_or(|after| raw.timestep > after);
            let input = FrameInput {
                atoms: raw,
                pairs: p,
                walls: w,
            };
            if mine {
                if let Some(m) = missing {
                    out.missing.push((out.frames.len(), m));
                }
                out.frames.push((input, is_last));
            } else {
                // Another rank's frame (or one done before): its buffers serve the next
                // files.
                self.recycle(input);
            }
        }
        out.left_out = self.atoms.take_notes();
        for s in [&mut self.pairs, &mut self.walls].into_iter().flatten() {
            out.left_out.extend(s.series.take_notes());
        }
        out
    }
}
