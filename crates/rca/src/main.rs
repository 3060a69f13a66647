//! `rca`: the command-line front end. A thin layer: arguments → validated options → library
//! calls; errors print their chain and exit 2, a closed stdout pipe exits 0.

#[cfg(feature = "mpi")]
mod mpi_run;

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rca_process::{ProcessError, RunEvent, RunOptions, default_scene_path, resolve_inputs, run};
use rca_scene::Scene;

#[derive(Parser)]
#[command(
    name = "rca",
    version,
    about = "Burden resistance of submerged-arc furnaces from DEM dumps"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Resistance between two surfaces for every dumped timestep, as CSV.
    Process(ProcessArgs),
    /// Write the furnace sector geometry: STL meshes, LIGGGHTS deck variables and scene.toml.
    Furnace(FurnaceArgs),
    /// Run the native DEM reference on a scene written by `rca furnace`, writing
    /// LIGGGHTS-format dumps that `rca process` reads.
    Dem(rca_dem::cli::DemArgs),
}

#[derive(Args)]
struct FurnaceArgs {
    /// Base case: `base` (Reynolds et al. 2021, two materials) or `three_material`
    /// (Baumgartner et al., pellets, anthracite, flux).
    #[arg(long, default_value = "base")]
    case: String,
    /// Linear scale reduction: model length = full-scale length / SCALE [default: the case's].
    #[arg(long)]
    scale: Option<f64>,
    /// Electrode tip height above the bath at full scale, m [default: the case's].
    #[arg(long)]
    tip_height: Option<f64>,
    /// DEM time step in s [default: 15 % of the Rayleigh time of the smallest particle].
    #[arg(long)]
    dt: Option<f64>,
    /// Factor on every particle diameter of the case (the deck's `dfac` then scales these).
    #[arg(long, default_value_t = 1.0)]
    diameter_factor: f64,
    /// Radius of the feed ports at full scale, m [default: the case's].
    #[arg(long)]
    feed_port_radius: Option<f64>,
    /// Facets around half the electrode circumference.
    #[arg(long, default_value_t = 32)]
    segments: usize,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args)]
struct ProcessArgs {
    /// A directory of dumps, one dump file, or a glob (quote it).
    dumps: String,
    /// Surface at the higher potential (a [surfaces.NAME] of the scene).
    #[arg(long)]
    cathode: String,
    /// Surface at the lower potential.
    #[arg(long)]
    anode: String,
    /// Scene file [default: DUMPS/scene.toml, or next to the file or glob].
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Write the CSV here instead of stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Add per-stage seconds (parse, contacts, graph, solve) to each row.
    #[arg(long)]
    timings: bool,
    /// No progress bar and no warnings on stderr.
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

#[derive(Clone, Copy, clap::ValueEnum)]
enum SolverArg {
    Auto,
    Cholesky,
    Cg,
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            || c.downcast_ref::<ProcessError>().is_some_and(|p| matches!(p, ProcessError::Output(io) if io.kind() == std::io::ErrorKind::BrokenPipe))
    })
}

fn process(args: ProcessArgs) -> Result<()> {
    let scene_path = args
        .scene
        .clone()
        .unwrap_or_else(|| default_scene_path(&args.dumps));
    if !scene_path.exists() {
        anyhow::bail!(
            "{}: scene file not found; pass --scene FILE or put scene.toml beside the dumps",
            scene_path.display()
        );
    }
    let scene = Scene::load(&scene_path)?;
    scene.surface(&args.cathode).map_err(anyhow::Error::msg)?;
    scene.surface(&args.anode).map_err(anyhow::Error::msg)?;
    let inputs = resolve_inputs(&args.dumps, &scene)?;
    let threads = args.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting worker threads")?;
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        anyhow::bail!("--tolerance must be positive, got {}", args.tolerance);
    }
    if !(args.max_factor_gib.is_finite() && args.max_factor_gib > 0.0) {
        anyhow::bail!(
            "--max-factor-gib must be positive, got {}",
            args.max_factor_gib
        );
    }
    let solve = rca_solver::SolveOptions {
        method: match args.solver {
            SolverArg::Auto => rca_solver::Method::Auto,
            SolverArg::Cholesky => rca_solver::Method::Cholesky,
            SolverArg::Cg => rca_solver::Method::Cg,
        },
        tolerance: args.tolerance,
        max_factor_bytes: (args.max_factor_gib * (1u64 << 30) as f64) as usize,
        ..Default::default()
    };
    #[cfg(feature = "mpi")]
    let mpi_world = mpi_run::World::init();
    #[cfg(feature = "mpi")]
    let partition = mpi_world.as_ref().map(|w| (w.rank, w.size));
    #[cfg(not(feature = "mpi"))]
    let partition = None;
    let opts = RunOptions {
        partition,
        solve,
        cathode: args.cathode.clone(),
        anode: args.anode.clone(),
        timings: args.timings,
        batch: 2 * pool.current_num_threads(),
    };
    let bar = if !args.quiet && std::io::stderr().is_terminal() {
        let b = ProgressBar::new_spinner();
        b.set_style(
            ProgressStyle::with_template("{spinner} {pos} frames, {per_sec}, {elapsed} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        Some(b)
    } else {
        None
    };
    let quiet = args.quiet;
    let on_event = |ev: RunEvent| match ev {
        RunEvent::Row { timestep } => {
            if let Some(b) = &bar {
                b.inc(1);
                b.set_message(format!("timestep {timestep}"));
            }
        }
        RunEvent::Warning(w) => {
            if !quiet {
                match &bar {
                    Some(b) => b.println(format!("warning: {w}")),
                    None => eprintln!("warning: {w}"),
                }
            }
        }
    };
    #[cfg(feature = "mpi")]
    if let Some(world) = &mpi_world {
        // Each rank keeps its rows in memory; rank 0 merges and writes them.
        let mut mine = Vec::new();
        let result = pool.install(|| run(&scene, &inputs, &opts, &mut mine, &on_event));
        if let Some(b) = &bar {
            b.finish_and_clear();
        }
        if let Some((csv, all_ok)) = world.gather_rows(mine, result.is_ok())? {
            match &args.output {
                Some(path) => std::fs::write(path, &csv)
                    .with_context(|| format!("writing {}", path.display()))?,
                None => std::io::stdout()
                    .write_all(&csv)
                    .context("writing the CSV")?,
            }
            if !all_ok && result.is_ok() {
                anyhow::bail!("another MPI rank failed (its error is printed above)");
            }
        }
        result?;
        return Ok(());
    }
    let summary = match &args.output {
        Some(path) => {
            let file = std::fs::File::create(path)
                .with_context(|| format!("creating {}", path.display()))?;
            pool.install(|| {
                run(
                    &scene,
                    &inputs,
                    &opts,
                    std::io::BufWriter::new(file),
                    &on_event,
                )
            })
        }
        None => pool.install(|| {
            run(
                &scene,
                &inputs,
                &opts,
                std::io::BufWriter::new(std::io::stdout()),
                &on_event,
            )
        }),
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let summary = summary?;
    if !args.quiet && summary.skipped > 0 {
        eprintln!(
            "{} rows written, {} frame(s) skipped",
            summary.rows, summary.skipped
        );
    }
    Ok(())
}

/// Rayleigh time in s of a sphere of radius `r` (m), density `rho` (kg/m³), Young's modulus
/// `y` (Pa) and Poisson ratio `nu`: `π r √(ρ/G) / (0.1631 ν + 0.8766)`, `G = Y / (2(1 + ν))`.
fn rayleigh_time(r: f64, rho: f64, y: f64, nu: f64) -> f64 {
    let g = y / (2.0 * (1.0 + nu));
    std::f64::consts::PI * r * (rho / g).sqrt() / (0.1631 * nu + 0.8766)
}

fn furnace(args: FurnaceArgs) -> Result<()> {
    let mut case = rca_furnace::FurnaceCase::by_name(&args.case).with_context(|| {
        format!(
            "unknown case {:?}; choose base or three_material",
            args.case
        )
    })?;
    if let Some(s) = args.scale {
        case.scale = s;
    }
    if let Some(h) = args.tip_height {
        case.tip_height = h;
    }
    if let Some(r) = args.feed_port_radius {
        case.feed_port_radius = r;
    }
    if !(args.diameter_factor.is_finite() && args.diameter_factor > 0.0) {
        anyhow::bail!(
            "--diameter-factor must be positive, got {}",
            args.diameter_factor
        );
    }
    for m in &mut case.materials {
        m.diameter = (
            m.diameter.0 * args.diameter_factor,
            m.diameter.1 * args.diameter_factor,
        );
    }
    let dt = match args.dt {
        Some(dt) => dt,
        None => {
            let t = case
                .materials
                .iter()
                .map(|m| {
                    rayleigh_time(
                        0.5 * m.diameter.0,
                        m.density,
                        case.dem_youngs_modulus,
                        case.dem_poisson_ratio,
                    )
                })
                .fold(f64::INFINITY, f64::min);
            // Two significant digits, so the value reads well in decks and scenes.
            let raw = 0.15 * t;
            let mag = 10f64.powf(raw.log10().floor() - 1.0);
            (raw / mag).floor() * mag
        }
    };
    let files = rca_furnace::write_all(&case, args.segments, dt, &args.out)?;
    eprintln!(
        "case {} at scale 1/{}, tip {} m (full scale), dt {dt:e} s: wrote {} files in {}",
        case.name,
        case.scale,
        case.tip_height,
        files.len(),
        args.out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Process(a) => process(a),
        Command::Furnace(a) => furnace(a),
        Command::Dem(a) => rca_dem::cli::main(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = std::io::stdout().flush();
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(2)
        }
    }
}
