//! `rca`: the command-line front end. A thin layer: arguments → validated options → library
//! calls; errors print their chain and exit 2, a closed stdout pipe exits 0. `rca process`
//! and `rca sweep` also exit 1 when some frames were written as `error` rows and 130 after
//! Ctrl-C (`process_cmd.rs`).

/// `eprintln!` that ignores a closed stderr: `rca … 2>&1 | head -1` must end with one of the
/// documented exit codes, not a panic.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

mod dem_cmd;
#[cfg(feature = "mpi")]
mod mpi_run;
mod output;
mod process_cmd;
mod report_cmd;

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use rca_process::ProcessError;

#[derive(Parser)]
#[command(
    name = "rca",
    version,
    about = "Burden resistance of submerged-arc furnaces from DEM dumps",
    after_help = "Exit codes: 0 success; 1 finished, but some frames failed (their rows say status=error); 2 error (bad input or usage; rows already written are kept); 130 interrupted by Ctrl-C (finished rows kept; continue with -o FILE --resume).\n\nTutorial: docs/tutorial.md in the rca source tree (from the shipped fixtures to the figures, every command with its output)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Resistance between two surfaces for every dumped timestep, as CSV.
    #[command(
        after_help = "Examples:\n  rca process fixtures/liggghts_small --cathode electrode --anode base\n  rca process dumps/ --pair electrode:base --pair electrode:symmetry -o r.csv\n  rca process dumps/ --pair electrode:base --vtk vtk/            # ParaView: vtk/electrode-base_particles.pvd\n  rca process dumps/ --pair electrode:base -o r.csv --resume     # continue an interrupted run\n  rca process dumps/ --pair electrode:base -o r.csv --follow     # while LIGGGHTS is running"
    )]
    Process(process_cmd::ProcessArgs),
    /// Resistance of every frame for each value of one or more scene parameters (long CSV).
    #[command(
        after_help = "Examples:\n  rca sweep dumps/ --pair electrode:base --set reductant.conductivity=2500..10000:7\n  rca sweep dumps/ --pair electrode:base --set reductant.youngs_modulus=250e6..15e9:6:log -o sweep.csv\n  rca plot sweep.csv -o sweep.png --from 15"
    )]
    Sweep(process_cmd::SweepArgs),
    /// Window statistics (n, mean, sd, min, max, and `sem`: the error of the mean with the
    /// frames' correlation counted, docs/report.md) of every numeric column of an `rca process`
    /// or `rca sweep` CSV, per mode (and swept value), as CSV.
    #[command(
        after_help = "Examples:\n  rca summary r.csv --from 15 --to 40            # seconds (time_s)\n  rca summary r.csv --from 87500 --steps          # timesteps"
    )]
    Summary(report_cmd::SummaryArgs),
    /// Plot an `rca process` or `rca sweep` CSV as PNG or SVG: resistance against time with
    /// the window mean ± sd, or a sweep's window means against the swept value.
    #[command(
        after_help = "Examples:\n  rca plot r.csv -o resistance.png --from 15\n  rca plot sweep.csv -o sweep.svg"
    )]
    Plot(report_cmd::PlotArgs),
    /// What the scene resolves to on the first frame: particles per material, particles
    /// touching each surface, whether each conduction mode connects.
    #[command(
        after_help = "Example:\n  rca check fixtures/liggghts_furnace_tiny\n  rca check dumps/ --pair electrode:base"
    )]
    Check(process_cmd::CheckArgs),
    /// Frames, timesteps, row counts and columns of dump files.
    #[command(
        after_help = "Example:\n  rca inspect fixtures/liggghts_small/atoms_50000.liggghts fixtures/liggghts_small/pairs.local"
    )]
    Inspect(process_cmd::InspectArgs),
    /// Shell completions for bash, zsh, fish, elvish or powershell, on stdout.
    #[command(after_help = "Example:\n  rca completions bash > /etc/bash_completion.d/rca")]
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Write the furnace sector geometry: STL meshes, LIGGGHTS deck variables and scene.toml.
    #[command(
        after_help = "Examples:\n  rca furnace --case base --scale 12 --diameter-factor 1.5 --out gen   # about 1 000 particles\n  rca furnace --case base --scale 4 --diameter-factor 1.5 --out gen4   # about 32 000 (docs/convergence.md)"
    )]
    Furnace(FurnaceArgs),
    /// Run the native DEM reference on a scene written by `rca furnace`, writing
    /// LIGGGHTS-format dumps that `rca process` reads.
    #[command(
        after_help = "Examples:\n  rca dem gen --out run --time 16 && rca process run --cathode electrode --anode base\n  rca dem gen4 --out run4 --time 120 --checkpoint-every 5            # a long run, checkpointed\n  rca dem gen4 --out run4 --time 120 --checkpoint-every 5 --resume   # after it was stopped"
    )]
    Dem(dem_cmd::DemArgs),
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

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            || c.downcast_ref::<ProcessError>().is_some_and(|p| matches!(p, ProcessError::Output(io) if io.kind() == std::io::ErrorKind::BrokenPipe))
    })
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
    let dt = args.dt.unwrap_or_else(|| case.default_dt());
    let files = rca_furnace::write_all(&case, args.segments, dt, &args.out)?;
    say!(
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
    // Only the commands that read files the user names get the directory hint (not `rca
    // dem`'s or `rca furnace`'s outputs).
    let reads_named_files = !matches!(cli.command, Command::Dem(_) | Command::Furnace(_));
    let result = match cli.command {
        Command::Process(a) => process_cmd::process(a),
        Command::Sweep(a) => process_cmd::sweep(a),
        Command::Check(a) => process_cmd::check(a),
        Command::Inspect(a) => process_cmd::inspect(a),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            clap_complete::generate(shell, &mut Cli::command(), "rca", &mut std::io::stdout());
            Ok(ExitCode::SUCCESS)
        }
        Command::Summary(a) => report_cmd::summary(a).map(|()| ExitCode::SUCCESS),
        Command::Plot(a) => report_cmd::plot(a).map(|()| ExitCode::SUCCESS),
        Command::Furnace(a) => furnace(a).map(|()| ExitCode::SUCCESS),
        Command::Dem(a) => dem_cmd::main(a).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = std::io::stdout().flush();
            say!("error: {e}");
            // A cause already quoted by the message above it (`PATH: the I/O error`) is not
            // said twice.
            let mut shown = vec![e.to_string()];
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !shown.iter().any(|s| s.contains(&c)) {
                    say!("  caused by: {c}");
                    shown.push(c);
                }
            }
            let is_dir = e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::IsADirectory)
            });
            if is_dir && reads_named_files {
                say!(
                    "  (a directory where a file is wanted: `rca process`, `rca sweep` and `rca check` take a directory of dumps; `rca inspect` takes dump files, `rca summary` and `rca plot` a CSV, --scene a scene.toml)"
                );
            }
            ExitCode::from(2)
        }
    }
}
