//! `rca`: the command-line front end. A thin layer: arguments → validated options → library
//! calls; errors print their chain and exit 2, a closed stdout pipe exits 0.

#[cfg(feature = "mpi")]
mod mpi_run;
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
    about = "Burden resistance of submerged-arc furnaces from DEM dumps"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Resistance between two surfaces for every dumped timestep, as CSV.
    Process(process_cmd::ProcessArgs),
    /// Resistance of every frame for each value of one or more scene parameters (long CSV).
    Sweep(process_cmd::SweepArgs),
    /// Window statistics (n, mean, sd, min, max) of every numeric column of an `rca process`
    /// or `rca sweep` CSV, per mode (and swept value), as CSV.
    Summary(report_cmd::SummaryArgs),
    /// Plot an `rca process` or `rca sweep` CSV as PNG or SVG: resistance against time with
    /// the window mean ± sd, or a sweep's window means against the swept value.
    Plot(report_cmd::PlotArgs),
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

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            || c.downcast_ref::<ProcessError>().is_some_and(|p| matches!(p, ProcessError::Output(io) if io.kind() == std::io::ErrorKind::BrokenPipe))
    })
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
        Command::Process(a) => process_cmd::process(a),
        Command::Sweep(a) => process_cmd::sweep(a),
        Command::Summary(a) => report_cmd::summary(a).map(|()| ExitCode::SUCCESS),
        Command::Plot(a) => report_cmd::plot(a).map(|()| ExitCode::SUCCESS),
        Command::Furnace(a) => furnace(a).map(|()| ExitCode::SUCCESS),
        Command::Dem(a) => rca_dem::cli::main(a).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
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
