//! `rca process` and `rca sweep`: arguments → run options → the pipeline, with the output
//! written so that nothing finished is lost (temporary file and rename, `--resume`, Ctrl-C).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rca_process::{
    Inputs, Layout, Mode, RunEvent, RunOptions, RunSummary, Table, Variant, default_scene_path,
    resolve_inputs, resolve_inputs_list, run,
};
use rca_scene::Scene;

use crate::output::{Output, partial_path, take_up_partial};

/// Exit code of a run that finished but wrote `error` rows for some frames.
pub const EXIT_FRAMES_FAILED: u8 = 1;
/// Exit code of a run stopped by Ctrl-C (after writing the frames in flight).
pub const EXIT_INTERRUPTED: u8 = 130;

/// What `process` and `sweep` share.
#[derive(Args)]
pub struct RunArgs {
    /// A directory of dumps, one dump file, or a glob (quoted, or expanded by the shell into
    /// several files).
    #[arg(required = true, num_args = 1..)]
    dumps: Vec<String>,
    /// Surface at the higher potential (a [surfaces.NAME] of the scene).
    #[arg(long, requires = "anode")]
    cathode: Option<String>,
    /// Surface at the lower potential.
    #[arg(long, requires = "cathode")]
    anode: Option<String>,
    /// A conduction mode CATHODE:ANODE; repeat for several (each frame is read once and
    /// solved per mode). Comes after --cathode/--anode when both are given.
    #[arg(long = "pair", value_name = "CATHODE:ANODE")]
    pairs: Vec<String>,
    /// Scene file [default: DUMPS/scene.toml, or next to the file or glob].
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Write the CSV here instead of stdout (through FILE.partial, renamed when the run
    /// ends — also on an error or Ctrl-C, so the finished rows are kept).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Continue the output file of an interrupted run: keep its complete frames, process only
    /// later timesteps, append.
    #[arg(long, requires = "output")]
    resume: bool,
    /// Stop at the first frame that fails (default: write it as status=error, warn, go on,
    /// and exit with code 1 at the end).
    #[arg(long)]
    fail_fast: bool,
    /// Keep reading new frames as the simulation writes them (new files, frames appended to
    /// a file), until Ctrl-C, --idle-exit or --until-file. A frame is read only once complete.
    /// With -o, rows go straight into FILE as frames finish.
    #[arg(long)]
    follow: bool,
    /// With --follow: seconds between looks for new frames.
    #[arg(long, default_value_t = 2.0, value_name = "SECONDS")]
    poll: f64,
    /// With --follow: stop after this many seconds without a new frame.
    #[arg(long, value_name = "SECONDS", requires = "follow")]
    idle_exit: Option<f64>,
    /// With --follow: once this file exists, read the dumps one last time and stop (a job
    /// script creates it when the simulation has ended: `liggghts … ; touch done`). It must
    /// not exist at the start.
    #[arg(long, value_name = "FILE", requires = "follow")]
    until_file: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Add per-stage seconds (parse, contacts, graph, solve) to each row.
    #[arg(long)]
    timings: bool,
    /// No progress bar and no warnings on stderr (errors are still said: why a frame's row
    /// is `status=error`, and what stops the run).
    #[arg(long, short)]
    quiet: bool,
    /// Linear solver: sparse Cholesky, conjugate gradients, or Cholesky unless the factor
    /// would exceed --max-factor-gib.
    #[arg(long, value_enum, default_value = "auto")]
    solver: SolverArg,
    /// Largest acceptable estimated relative error of a resistance; a frame that cannot be
    /// solved to it gets status `inaccurate` and no resistance.
    #[arg(long, default_value_t = 1e-9)]
    tolerance: f64,
    /// With --solver auto, use CG when the Cholesky factor of a frame would exceed this, GiB.
    #[arg(long, default_value_t = 4.0)]
    max_factor_gib: f64,
}

/// `rca process`.
#[derive(Args)]
pub struct ProcessArgs {
    #[command(flatten)]
    run: RunArgs,
    /// One line per timestep and mode (with a `mode` column) instead of one column group per
    /// mode. (`rca sweep` always writes this layout, with `parameter,value` before `mode`.)
    #[arg(long)]
    long: bool,
    /// Also write ParaView files (particles with potential and current, contacts as lines
    /// carrying their current, a .pvd time collection per mode) into this directory.
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
    /// Also write every solved system into this directory as Matrix Market files,
    /// `STEP_CATHODE-ANODE.mtx` (the grounded Laplacian, S, symmetric lower triangle) and
    /// `STEP_CATHODE-ANODE_rhs.mtx` (each node's conductance to the 1 V electrode), to time or
    /// check another solver on the same systems.
    #[arg(long, value_name = "DIR")]
    export_matrix: Option<PathBuf>,
}

/// Files `rca process` writes besides its CSV.
#[derive(Default)]
struct Outputs {
    vtk: Option<PathBuf>,
    export_matrix: Option<PathBuf>,
}

/// `rca sweep`.
#[derive(Args)]
pub struct SweepArgs {
    #[command(flatten)]
    run: RunArgs,
    /// KEY=VALUES: a scene parameter and its values, e.g.
    /// reductant.conductivity=2500..10000:7 or reductant.youngs_modulus=250e6,400e6,1e9.
    /// Repeat for several parameters (each swept on its own, the others at the scene's
    /// values). VALUES: a list A,B,C; A..B:N (N values, ends included); A..B:N:log.
    #[arg(long = "set", value_name = "KEY=VALUES", required = true)]
    sets: Vec<String>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SolverArg {
    Auto,
    Cholesky,
    Cg,
}

/// A loaded scene and its text (sweeps re-parse the text with one key changed).
struct Loaded {
    path: PathBuf,
    text: String,
    scene: Scene,
}

/// The scene file: `--scene`, or the default next to the dumps; an error if it is missing.
fn scene_path(dumps: &str, scene: &Option<PathBuf>) -> Result<PathBuf> {
    // A misspelt dump path is the dumps' fault, not the scene's.
    let is_glob = dumps.contains(['*', '?', '[']);
    if !is_glob && !std::path::Path::new(dumps).exists() {
        anyhow::bail!(
            "{dumps}: no such file or directory (DUMPS is a directory of dumps, one dump file, or a quoted glob)"
        );
    }
    let path = scene.clone().unwrap_or_else(|| default_scene_path(dumps));
    if !path.exists() {
        anyhow::bail!(
            "{}: scene file not found; pass --scene FILE or put scene.toml beside the dumps (a scene names the materials, the surfaces and the contact dumps: docs/scene.md; one to start from: fixtures/liggghts_small/scene.toml)",
            path.display()
        );
    }
    Ok(path)
}

fn load_scene(a: &RunArgs) -> Result<Loaded> {
    let path = scene_path(&a.dumps[0], &a.scene)?;
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let scene = Scene::parse(&text, &path)?;
    Ok(Loaded { path, text, scene })
}

fn modes(a: &RunArgs, scene: &Scene) -> Result<Vec<Mode>> {
    let mut modes = Vec::new();
    if let (Some(c), Some(an)) = (&a.cathode, &a.anode) {
        modes.push(Mode {
            cathode: c.clone(),
            anode: an.clone(),
        });
    }
    if modes.is_empty() && a.pairs.is_empty() {
        anyhow::bail!(
            "name a conduction mode: --cathode NAME --anode NAME, or --pair CATHODE:ANODE"
        );
    }
    parse_modes(modes, &a.pairs, scene)
}

/// `modes` followed by the `--pair` modes, each checked against the scene (known surfaces, no
/// repeats, two different surfaces).
fn parse_modes(mut modes: Vec<Mode>, pairs: &[String], scene: &Scene) -> Result<Vec<Mode>> {
    for p in pairs {
        modes.push(Mode::parse(p)?);
    }
    scene.check_modes(&modes)?;
    Ok(modes)
}

fn options(a: &RunArgs, modes: Vec<Mode>, threads: usize, long: bool) -> Result<RunOptions> {
    if !(a.tolerance.is_finite() && a.tolerance > 0.0) {
        anyhow::bail!("--tolerance must be positive, got {}", a.tolerance);
    }
    if !(a.max_factor_gib.is_finite() && a.max_factor_gib > 0.0) {
        anyhow::bail!(
            "--max-factor-gib must be positive, got {}",
            a.max_factor_gib
        );
    }
    Ok(RunOptions {
        modes,
        layout: if long { Layout::Long } else { Layout::Wide },
        timings: a.timings,
        batch: threads,
        solve: rca_solver::SolveOptions {
            method: match a.solver {
                SolverArg::Auto => rca_solver::Method::Auto,
                SolverArg::Cholesky => rca_solver::Method::Cholesky,
                SolverArg::Cg => rca_solver::Method::Cg,
            },
            tolerance: a.tolerance,
            max_factor_bytes: (a.max_factor_gib * (1u64 << 30) as f64) as usize,
            ..Default::default()
        },
        fail_fast: a.fail_fast,
        ..RunOptions::default()
    })
}

/// `rca process`.
pub fn process(args: ProcessArgs) -> Result<ExitCode> {
    let loaded = load_scene(&args.run)?;
    let modes = modes(&args.run, &loaded.scene)?;
    if let Some(dir) = &args.export_matrix {
        std::fs::create_dir_all(dir).with_context(|| format!("{}", dir.display()))?;
    }
    let outputs = Outputs {
        vtk: args.vtk,
        export_matrix: args.export_matrix,
    };
    execute(&args.run, &loaded, modes, Vec::new(), args.long, outputs)
}

/// `rca sweep`.
pub fn sweep(args: SweepArgs) -> Result<ExitCode> {
    let loaded = load_scene(&args.run)?;
    let modes = modes(&args.run, &loaded.scene)?;
    let mut variants = Vec::new();
    for spec in &args.sets {
        let s = rca_scene::parse_sweep(&loaded.scene, spec)?;
        for &value in &s.values {
            let scene = Scene::parse_with(&loaded.text, &loaded.path, &s.key, value)?;
            variants.push(Variant {
                parameter: s.key.clone(),
                value,
                scene,
            });
        }
    }
    execute(
        &args.run,
        &loaded,
        modes,
        variants,
        true,
        Outputs::default(),
    )
}

/// How far an earlier output got ([`rca_schema::resume_point`]), with the file named in the
/// errors.
fn resume_point(
    path: &Path,
    header: &[String],
    keys: &[Vec<String>],
) -> Result<Option<rca_schema::ResumePoint>> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("--resume: opening {}", path.display()))?;
    use rca_schema::ResumeError as E;
    let p = path.display();
    rca_schema::resume_point(std::io::BufReader::new(file), header, keys).map_err(|e| match e {
        E::Io(e) => anyhow::Error::new(e).context(format!("--resume: reading {p}")),
        E::Header { .. } => anyhow::anyhow!("--resume: {p} {e}"),
        E::NoTimestep { text, .. } => {
            anyhow::anyhow!("--resume: {p}: a line does not start with a timestep: {text:?}")
        }
        E::OtherFrames { found, expected } => anyhow::anyhow!(
            "--resume: the frames of {p} are not those of this run (other modes or sweep values?): its last complete frame has the keys {found:?}, this run writes {expected:?}"
        ),
    })
}

fn execute(
    a: &RunArgs,
    loaded: &Loaded,
    modes: Vec<Mode>,
    variants: Vec<Variant>,
    long: bool,
    outputs: Outputs,
) -> Result<ExitCode> {
    let vtk = outputs.vtk;
    let scene = &loaded.scene;
    // Following a run that has not written its first dump yet: `follow` waits for it.
    let inputs: Option<Inputs> = match resolve_inputs_list(&a.dumps, scene) {
        Ok(i) => Some(i),
        Err(rca_process::ProcessError::Input(_)) if a.follow => None,
        Err(e) => return Err(e.into()),
    };
    let resolved = || -> Result<&Inputs> {
        inputs
            .as_ref()
            .ok_or_else(|| anyhow::anyhow!("no dumps found for {}", a.dumps.join(" ")))
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .context("starting worker threads")?;
    let sweep = !variants.is_empty();
    let mut opts = options(a, modes, pool.current_num_threads(), long || sweep)?;
    opts.variants = variants;
    let table = opts.table();
    let frame_keys = opts.frame_keys();
    opts.vtk = vtk;
    opts.export_matrix = outputs.export_matrix;
    opts.interrupt = Some(ctrl_c_flag());

    #[cfg(feature = "mpi")]
    let mpi_world = crate::mpi_run::World::init();
    #[cfg(feature = "mpi")]
    if let Some(w) = &mpi_world {
        if a.resume || a.follow || opts.vtk.is_some() || opts.export_matrix.is_some() {
            anyhow::bail!(
                "--resume, --follow, --vtk and --export-matrix are not supported under MPI yet; run them in one process"
            );
        }
        opts.partition = Some((w.rank, w.size));
    }

    let quiet = a.quiet;
    let events = Events::new(a);
    let on_event = |ev: RunEvent| events.handle(ev);
    let repeats = || events.repeats();

    #[cfg(feature = "mpi")]
    if let Some(world) = &mpi_world {
        let r = mpi_execute(
            world,
            a,
            scene,
            resolved()?,
            &mut opts,
            &table,
            &pool,
            &on_event,
            quiet,
        );
        repeats();
        return r;
    }

    let mut output = open_output(a, &table, &frame_keys, &mut opts)?;
    let mut out = std::io::BufWriter::new(&mut output.writer);
    let result: Result<RunSummary> = if a.follow {
        follow(a, scene, &mut opts, &pool, &on_event, &mut out)
    } else {
        let inputs = resolved()?;
        pool.install(|| run(scene, inputs, &opts, &mut out, &on_event))
            .map_err(Into::into)
    };
    drop(out);
    output.finish(result.is_ok())?;
    events.finish();
    repeats();
    let summary = result?;
    if !quiet {
        for w in summary.untouched.warnings() {
            say!("warning: {w}");
        }
    }
    outcome(summary, quiet)
}

/// Where the rows go (`output.rs`): stdout, `FILE` through `FILE.partial`, or with
/// `--resume` the earlier `FILE` kept up to its last complete frame (`opts` then skips the
/// frames it has and writes no header).
fn open_output(
    a: &RunArgs,
    table: &Table,
    frame_keys: &[Vec<String>],
    opts: &mut RunOptions,
) -> Result<Output> {
    let quiet = a.quiet;
    Ok(match &a.output {
        Some(path) if a.resume => {
            if take_up_partial(path)? && !quiet {
                say!("taking up the rows of {}", partial_path(path).display());
            }
            if path.exists() {
                let point = resume_point(path, &table.header(), frame_keys)?;
                if let Some(p) = point {
                    opts.after = Some(p.timestep);
                    opts.header = false;
                    if !quiet {
                        say!("resuming {} after timestep {}", path.display(), p.timestep);
                    }
                }
                Output::append(path, point.map(|p| p.len_bytes))?
            } else {
                Output::create(Some(path), a.follow)?
            }
        }
        path => Output::create(path.as_deref(), a.follow)?,
    })
}

/// A flag that the first Ctrl-C sets (the run finishes the frames in flight, writes them and
/// stops); a second Ctrl-C exits at once.
fn ctrl_c_flag() -> Arc<AtomicBool> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = interrupt.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(i32::from(EXIT_INTERRUPTED));
        }
    });
    interrupt
}

/// What the user sees of a run's events on stderr: a spinner (only when stderr is a
/// terminal and the rows do not go to the same one), warnings said once, frame errors said
/// once per kind with the repeats counted at the end.
struct Events {
    bar: Option<ProgressBar>,
    quiet: bool,
    following: bool,
    /// Frame errors already said, by their text without file names and numbers (a layout
    /// mistake gives the same error on every frame): how many more frames had each.
    said: std::sync::Mutex<Vec<(String, usize)>>,
    /// Warnings already said (following a run reads a file again on every poll).
    warned: std::sync::Mutex<std::collections::HashSet<String>>,
}

impl Events {
    fn new(a: &RunArgs) -> Events {
        // No spinner when the rows go to the same terminal: they would land on its line.
        let rows_on_terminal = a.output.is_none() && std::io::stdout().is_terminal();
        let bar = if !a.quiet && std::io::stderr().is_terminal() && !rows_on_terminal {
            let b = ProgressBar::new_spinner();
            b.set_style(
                ProgressStyle::with_template("{spinner} {pos} frames, {per_sec}, {elapsed} {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            Some(b)
        } else {
            None
        };
        Events {
            bar,
            quiet: a.quiet,
            following: a.follow,
            said: Default::default(),
            warned: Default::default(),
        }
    }

    fn say(&self, line: String) {
        match &self.bar {
            Some(b) => b.println(line),
            None => say!("{line}"),
        }
    }

    fn handle(&self, ev: RunEvent) {
        match ev {
            RunEvent::Row { timestep } => {
                if let Some(b) = &self.bar {
                    b.inc(1);
                    b.set_message(format!("timestep {timestep}"));
                }
            }
            // Following a run, the frame being written is skipped on every poll: not news.
            RunEvent::SkippedLast(_) if self.following => {}
            RunEvent::Warning(w) | RunEvent::SkippedLast(w) => {
                // Following a run reads a file again on every poll: its notes (frames a
                // restart left out) are said once.
                let new = self
                    .warned
                    .lock()
                    .map_or(true, |mut seen| seen.insert(w.clone()));
                if !self.quiet && new {
                    self.say(format!("warning: {w}"));
                }
            }
            // Never hidden: an error row without its reason is a silent failure. Said once
            // per kind, the repeats counted at the end.
            RunEvent::FrameError(w) => {
                let key = error_kind(&w);
                if let Ok(mut said) = self.said.lock() {
                    if let Some(e) = said.iter_mut().find(|e| e.0 == key) {
                        e.1 += 1;
                        return;
                    }
                    said.push((key, 0));
                }
                self.say(format!("error: {w}"));
            }
        }
    }

    /// How many more frames had each error already said.
    fn repeats(&self) {
        if let Ok(said) = self.said.lock() {
            for (_, more) in said.iter().filter(|e| e.1 > 0) {
                say!("error: … the same error in {more} more frame(s)");
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// An error message without its file name and with every number as `#`: the same mistake in
/// every frame (a dropped column, a wrong keyword) gives the same text.
fn error_kind(msg: &str) -> String {
    let rest = msg.split_once(": ").map_or(msg, |(_, r)| r);
    let mut out = String::with_capacity(rest.len());
    let mut in_num = false;
    for c in rest.chars() {
        if c.is_ascii_digit() {
            if !in_num {
                out.push('#');
            }
            in_num = true;
        } else {
            in_num = false;
            out.push(c);
        }
    }
    out
}

/// `--follow`: run over whatever complete frames exist, then poll for more.
fn follow(
    a: &RunArgs,
    scene: &Scene,
    opts: &mut RunOptions,
    pool: &rayon::ThreadPool,
    on_event: &(dyn Fn(RunEvent) + Sync),
    out: &mut (dyn Write + Send),
) -> Result<RunSummary> {
    if !(a.poll.is_finite() && a.poll > 0.0) {
        anyhow::bail!("--poll must be positive, got {}", a.poll);
    }
    if let Some(f) = &a.until_file
        && f.exists()
    {
        // Most likely left by an earlier run: following would stop at once.
        anyhow::bail!(
            "--until-file {} exists already (left by an earlier run?); remove it before starting",
            f.display()
        );
    }
    let stop = opts.interrupt.clone();
    let stopped = || stop.as_ref().is_some_and(|f| f.load(Ordering::SeqCst));
    let until = || a.until_file.as_ref().is_some_and(|f| f.exists());
    let mut total = RunSummary::default();
    let mut last_new = std::time::Instant::now();
    let mut waiting: Option<String> = None;
    loop {
        // Seen before this read, so every frame written before the file appeared is read.
        let last_read = until();
        // Files appear as the simulation writes them: look again every time.
        match resolve_inputs_list(&a.dumps, scene) {
            Ok(inputs) => {
                let s = pool.install(|| run(scene, &inputs, opts, &mut *out, on_event))?;
                opts.header = false;
                total.rows += s.rows;
                total.failed += s.failed;
                total.untouched.merge(s.untouched);
                if last_read {
                    // The simulation has ended: a last frame still incomplete now is lost,
                    // not being written (each poll before skipped it quietly).
                    total.skipped += s.skipped;
                }
                if let Some(t) = s.last_timestep {
                    opts.after = Some(t);
                    total.last_timestep = Some(t);
                    last_new = std::time::Instant::now();
                }
                if s.interrupted {
                    total.interrupted = true;
                    return Ok(total);
                }
            }
            // No dump yet (an empty directory, a glob matching nothing): wait for one.
            Err(rca_process::ProcessError::Input(m)) => waiting = Some(m),
            Err(e) => return Err(e.into()),
        }
        out.flush()?;
        if last_read {
            if total.rows == 0
                && let Some(m) = waiting
            {
                anyhow::bail!("no dump appeared before --until-file existed: {m}");
            }
            return Ok(total);
        }
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs_f64(a.poll);
        while std::time::Instant::now() < deadline {
            if stopped() {
                total.interrupted = true;
                return Ok(total);
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        // The file appeared while waiting: read once more before any idle exit.
        if until() {
            continue;
        }
        if a.idle_exit
            .is_some_and(|t| last_new.elapsed().as_secs_f64() >= t)
        {
            if total.rows == 0
                && let Some(m) = waiting
            {
                anyhow::bail!("no dump appeared within --idle-exit: {m}");
            }
            return Ok(total);
        }
    }
}

fn outcome(summary: RunSummary, quiet: bool) -> Result<ExitCode> {
    if summary.failed > 0 || (!quiet && (summary.skipped > 0 || summary.interrupted)) {
        say!(
            "{} rows written, {} frame(s) skipped, {} failed{}",
            summary.rows,
            summary.skipped,
            summary.failed,
            if summary.interrupted {
                format!(
                    "; interrupted after timestep {} (rerun with -o FILE --resume to continue)",
                    summary
                        .last_timestep
                        .map_or("-".to_string(), |t| t.to_string())
                )
            } else {
                String::new()
            }
        );
    }
    Ok(if summary.interrupted {
        ExitCode::from(EXIT_INTERRUPTED)
    } else if summary.failed > 0 {
        ExitCode::from(EXIT_FRAMES_FAILED)
    } else {
        ExitCode::SUCCESS
    })
}

/// `rca check`.
#[derive(Args)]
pub struct CheckArgs {
    /// A directory of dumps, one dump file, or a glob (quote it).
    dumps: String,
    /// Scene file [default: DUMPS/scene.toml, or next to the file or glob].
    #[arg(long)]
    scene: Option<PathBuf>,
    /// A conduction mode CATHODE:ANODE to try [default: the scene's [report.modes]].
    #[arg(long = "pair", value_name = "CATHODE:ANODE")]
    pairs: Vec<String>,
}

/// `rca check`: what the scene resolves to on the first frame.
pub fn check(a: CheckArgs) -> Result<ExitCode> {
    let scene = Scene::load(&scene_path(&a.dumps, &a.scene)?)?;
    let mut modes = parse_modes(Vec::new(), &a.pairs, &scene)?;
    if modes.is_empty() {
        modes = scene
            .report_modes
            .keys()
            .map(|(c, an)| Mode {
                cathode: c.clone(),
                anode: an.clone(),
            })
            .collect();
    }
    let inputs = resolve_inputs(&a.dumps, &scene)?;
    let report = rca_process::check_first_frame(&scene, &inputs, &modes)?;
    print!("{}", report.text);
    Ok(if report.errors > 0 {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}

/// `rca inspect`.
#[derive(Args)]
pub struct InspectArgs {
    /// Dump files (plain or gzip).
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

/// `rca inspect`: frames, timesteps, rows and columns of dump files.
pub fn inspect(a: InspectArgs) -> Result<ExitCode> {
    for f in &a.files {
        print!("{}", rca_process::inspect_file(f)?);
    }
    Ok(ExitCode::SUCCESS)
}

/// A `Write` into a shared buffer: the worker thread writes a frame's lines, the progress
/// callback takes them as one chunk.
#[cfg(feature = "mpi")]
struct SharedSink(Arc<std::sync::Mutex<Vec<u8>>>);

#[cfg(feature = "mpi")]
impl Write for SharedSink {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The run under MPI: this rank's frames on a worker thread, streamed to rank 0, which writes
/// them in timestep order as they come.
#[cfg(feature = "mpi")]
fn mpi_execute(
    world: &crate::mpi_run::World,
    a: &RunArgs,
    scene: &Scene,
    inputs: &Inputs,
    opts: &mut RunOptions,
    table: &Table,
    pool: &rayon::ThreadPool,
    on_event: &(dyn Fn(RunEvent) + Sync),
    quiet: bool,
) -> Result<ExitCode> {
    opts.partition = Some((world.rank, world.size));
    opts.header = false;
    let header = format!("{}\n", table.header().join(","));
    let buf = Arc::new(std::sync::Mutex::new(Vec::<u8>::new()));
    let (tx, rx) = std::sync::mpsc::channel::<crate::mpi_run::Chunk>();
    let mut output = if world.rank == 0 {
        Output::create(a.output.as_deref(), false)?
    } else {
        Output::sink()
    };
    let opts = &*opts;
    let mut result: Option<Result<RunSummary>> = None;
    let others = std::thread::scope(|s| {
        let sink_buf = buf.clone();
        let handle = s.spawn(move || {
            let on_frame = |ev: RunEvent| {
                if let RunEvent::Row { timestep } = &ev {
                    let bytes = std::mem::take(&mut *buf.lock().unwrap_or_else(|p| p.into_inner()));
                    let _ = tx.send((*timestep, bytes));
                }
                on_event(ev);
            };
            pool.install(|| run(scene, inputs, opts, SharedSink(sink_buf), &on_frame))
        });
        let finish = || {
            let r: Result<RunSummary> = match handle.join() {
                Ok(r) => r.map_err(Into::into),
                Err(_) => Err(anyhow::anyhow!(
                    "the worker thread of rank {} panicked",
                    world.rank
                )),
            };
            use crate::mpi_run::Ending;
            let status = match &r {
                Err(_) => (Ending::Failed, 0, 0),
                Ok(s) if s.interrupted => (Ending::Interrupted, s.failed, s.rows),
                Ok(s) => (Ending::Complete, s.failed, s.rows),
            };
            result = Some(r);
            status
        };
        world.stream(rx, finish, header.as_bytes(), &mut output.writer)
    });
    output.finish(others.is_ok())?;
    let others = others?;
    let mut summary = result.unwrap_or_else(|| Err(anyhow::anyhow!("the run did not finish")))?;
    if world.rank == 0 && !others.ok {
        anyhow::bail!("another MPI rank failed (its error is printed above)");
    }
    if world.rank == 0 && others.truncated && !summary.interrupted {
        // Another rank was interrupted: the CSV stops at its first missing frame.
        summary.interrupted = true;
    }
    summary.failed += others.failed;
    summary.rows += others.rows;
    // Each rank counts its own frames (a rank's untouched surfaces are its frames' news).
    if !quiet {
        for w in summary.untouched.warnings() {
            say!("warning: {w}");
        }
    }
    outcome(summary, quiet || world.rank != 0)
}
