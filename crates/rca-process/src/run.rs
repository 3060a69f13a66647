//! Streaming a run: frames read in order, processed in parallel batches, rows written in
//! order as each batch finishes.

use std::io::Write;
use std::path::PathBuf;

use rayon::prelude::*;
use rca_dump::{DumpSeries, RawFrame};
use rca_scene::Scene;

use crate::ProcessError;
use crate::frame::{FrameConfig, FrameInput, process_frame};
use crate::inputs::Inputs;
use crate::row::{CSV_COLUMNS, TIMING_COLUMNS};

/// Options of a run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Surface at 1 V.
    pub cathode: String,
    /// Surface at 0 V.
    pub anode: String,
    /// Add per-stage timing columns.
    pub timings: bool,
    /// Frames in flight at once (memory is bounded by this many frames).
    pub batch: usize,
    /// `Some((rank, ranks))`: process only frames whose index (0-based, in timestep order)
    /// is `rank` modulo `ranks` — the frames of one MPI rank. `None`: every frame.
    pub partition: Option<(usize, usize)>,
    /// Solver options (method, tolerance).
    pub solve: rca_solver::SolveOptions,
}

/// Progress reported while running.
#[derive(Clone, Debug)]
pub enum RunEvent {
    /// A row was written.
    Row {
        /// Its timestep.
        timestep: u64,
    },
    /// Something the user should know; the run goes on.
    Warning(String),
}

/// What a finished run did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunSummary {
    /// Rows written.
    pub rows: usize,
    /// Frames skipped (truncated last frame).
    pub skipped: usize,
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
    fn open(what: &'static str, files: &[PathBuf]) -> Result<Self, ProcessError> {
        Ok(LocalStream {
            what,
            files: files.to_vec(),
            series: DumpSeries::open(files.to_vec())?,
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
        let files: Vec<String> = self.files.iter().map(|f| f.display().to_string()).collect();
        ProcessError::Frame {
            path: atoms.path.to_path_buf(),
            timestep: atoms.timestep,
            msg: format!(
                "the {} dump has no frame for this timestep (read {})",
                self.what,
                files.join(", ")
            ),
        }
    }
}

fn write_line(out: &mut impl Write, fields: &[String]) -> Result<(), ProcessError> {
    out.write_all(fields.join(",").as_bytes())
        .and_then(|_| out.write_all(b"\n"))
        .map_err(ProcessError::Output)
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
    let cathode = scene.surface(&opts.cathode).map_err(ProcessError::Input)?;
    let anode = scene.surface(&opts.anode).map_err(ProcessError::Input)?;
    if opts.cathode == opts.anode {
        return Err(ProcessError::Input(format!(
            "cathode and anode are both {:?}; name two different surfaces",
            opts.cathode
        )));
    }
    let cache = rca_solver::SymbolicCache::new();
    let cfg = FrameConfig {
        scene,
        cathode,
        anode,
        pair_layout: inputs.pairs.as_ref().map(|(_, l)| l),
        wall_layout: inputs.walls.as_ref().map(|(_, l)| l),
        report: scene.report_for(&opts.cathode, &opts.anode),
        solve: opts.solve,
        cache: Some(&cache),
    };
    let mut atoms = DumpSeries::open(inputs.atoms.clone())?;
    let mut pairs = inputs
        .pairs
        .as_ref()
        .map(|(f, _)| LocalStream::open("pair contact", f))
        .transpose()?;
    let mut walls = inputs
        .walls
        .as_ref()
        .map(|(f, _)| LocalStream::open("wall contact", f))
        .transpose()?;

    let mut header: Vec<String> = CSV_COLUMNS.iter().map(|s| s.to_string()).collect();
    if opts.timings {
        header.extend(TIMING_COLUMNS.iter().map(|s| s.to_string()));
    }
    write_line(&mut out, &header)?;
    out.flush().map_err(ProcessError::Output)?;

    let mut summary = RunSummary::default();
    let mut frame_index = 0usize;
    let batch_size = opts.batch.max(1);
    loop {
        let mut batch: Vec<(FrameInput, bool)> = Vec::with_capacity(batch_size);
        let mut pending: Option<ProcessError> = None;
        let mut finished = false;
        while batch.len() < batch_size {
            let (raw, is_last) = match atoms.next_frame() {
                Ok(Some(f)) => f,
                Ok(None) => {
                    finished = true;
                    break;
                }
                Err(e) => {
                    pending = Some(e.into());
                    break;
                }
            };
            // Outer error: the dump could not be read (fatal). Inner error: it has no frame
            // for this timestep (a warning on the last frame, fatal before it).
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
            let got = take(&mut pairs).and_then(|p| Ok((p, take(&mut walls)?)));
            match got {
                Err(e) => {
                    pending = Some(e);
                    break;
                }
                Ok((Ok(p), Ok(w))) => {
                    frame_index += 1;
                    // With a partition, this process handles every `ranks`-th frame only
                    // (the others were read to keep the dumps in step, never parsed).
                    let mine = opts
                        .partition
                        .is_none_or(|(rank, ranks)| (frame_index - 1) % ranks == rank);
                    if mine {
                        batch.push((
                            FrameInput {
                                atoms: raw,
                                pairs: p,
                                walls: w,
                            },
                            is_last,
                        ));
                    }
                }
                Ok((Err(missing), _)) | Ok((_, Err(missing))) => {
                    if is_last {
                        on_event(RunEvent::Warning(format!(
                            "{missing}; skipping this last frame (still being written?)"
                        )));
                        summary.skipped += 1;
                    } else {
                        pending = Some(missing);
                    }
                    break;
                }
            }
        }
        let results: Vec<Result<crate::Row, ProcessError>> = batch
            .par_iter()
            .map(|(input, _)| process_frame(&cfg, input))
            .collect();
        for (res, (_, is_last)) in results.into_iter().zip(&batch) {
            match res {
                Ok(row) => {
                    write_line(&mut out, &row.fields(opts.timings))?;
                    summary.rows += 1;
                    on_event(RunEvent::Row {
                        timestep: row.timestep,
                    });
                }
                Err(ProcessError::Dump(e)) if *is_last && e.is_truncated() => {
                    on_event(RunEvent::Warning(format!(
                        "{e}; skipping this last frame (still being written?)"
                    )));
                    summary.skipped += 1;
                }
                Err(e) => {
                    out.flush().map_err(ProcessError::Output)?;
                    return Err(e);
                }
            }
        }
        out.flush().map_err(ProcessError::Output)?;
        if let Some(e) = pending {
            return Err(e);
        }
        if finished || batch.is_empty() {
            break;
        }
    }
    Ok(summary)
}
