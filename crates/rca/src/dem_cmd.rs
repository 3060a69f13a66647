//! `rca dem GEN --out DIR [--time S] [--dump-every S] [--seed N] [--threads N] [--quiet]
//! [--checkpoint-every S] [--resume]`:
//! arguments → `rca_dem::DemConfig` → `rca_dem::run_with_progress`, with a progress bar and
//! the closing line on stderr.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use rca_dem::{DemConfig, run_with_progress};

/// Run the native DEM on a furnace geometry written by `rca furnace`.
#[derive(Args, Debug, Clone)]
pub(crate) struct DemArgs {
    /// Directory written by `rca furnace --out GEN` (case.toml, scene.toml, meshes, …).
    #[arg(value_name = "GEN")]
    pub gen_dir: PathBuf,
    /// Output directory for dumps, scene.toml and logs (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Simulated time, s.
    #[arg(long, default_value_t = 20.0)]
    pub time: f64,
    /// Interval between dumps (and log rows), s.
    #[arg(long, default_value_t = 1.0)]
    pub dump_every: f64,
    /// Seed of consumption and insertion.
    #[arg(long, default_value_t = 15_485_941)]
    pub seed: u64,
    /// Worker threads [default: all cores]; the output does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Prefill time, s (0 = fill through the feed ports only).
    #[arg(long, default_value_t = 2.0)]
    pub prefill: f64,
    /// Consumption start, s (never before the prefill ends).
    #[arg(long, default_value_t = 0.0)]
    pub consume_start: f64,
    /// Rolling friction coefficient (LIGGGHTS `rolling_friction cdt`) for every pair [default: off].
    #[arg(long)]
    pub rolling_friction: Option<f64>,
    /// Write no dumps (for timing).
    #[arg(long)]
    pub no_dumps: bool,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
    /// Write into an output directory that already holds another run's dumps (they are
    /// not removed: dumps of different runs would mix).
    #[arg(long)]
    pub overwrite: bool,
    /// Write a checkpoint (OUT/dem_checkpoint.bin, replaced each time) at the first dump at
    /// least S simulated seconds after the last one, and at the end, for --resume.
    #[arg(long, value_name = "S")]
    pub checkpoint_every: Option<f64>,
    /// Go on from the checkpoint in OUT (a run stopped, or one to continue to a longer
    /// --time): same GEN and options, --threads may differ; the files are those of a run
    /// that was never stopped.
    #[arg(long, conflicts_with = "overwrite")]
    pub resume: bool,
}

/// A dump or log of an earlier run in `out`, if any: `rca dem` would mix its dumps with them.
fn earlier_run(out: &std::path::Path) -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(out)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            name == "dem_log.csv"
                || name == "log.furnace"
                || name == rca_dem::CHECKPOINT_FILE
                || (name.starts_with("atoms_") && name.ends_with(".liggghts"))
                || (name.starts_with("pairs_") || name.starts_with("walls_"))
                    && name.ends_with(".local")
        })
        .collect();
    found.sort();
    found.into_iter().next()
}

/// Runs `rca dem`.
pub(crate) fn main(args: DemArgs) -> anyhow::Result<()> {
    if args.resume && !args.out.join(rca_dem::CHECKPOINT_FILE).is_file() {
        anyhow::bail!(
            "{}: no checkpoint ({}) to resume from; a run writes one with --checkpoint-every S",
            args.out.display(),
            rca_dem::CHECKPOINT_FILE
        );
    }
    if !args.overwrite
        && !args.resume
        && let Some(f) = earlier_run(&args.out)
    {
        anyhow::bail!(
            "{}: the output directory holds another run's files ({}); choose an empty --out, remove them, or pass --overwrite",
            args.out.display(),
            f.display()
        );
    }
    if !args.gen_dir.join("case.toml").is_file() {
        anyhow::bail!(
            "{}: no case.toml; GEN is a directory written by `rca furnace --case NAME --out GEN`",
            args.gen_dir.display()
        );
    }
    let mut cfg = DemConfig::new(&args.gen_dir, &args.out);
    cfg.time = args.time;
    cfg.dump_every = args.dump_every;
    cfg.seed = args.seed;
    cfg.threads = args.threads;
    cfg.prefill = args.prefill;
    cfg.consume_start = args.consume_start;
    cfg.rolling_friction = args.rolling_friction;
    cfg.no_dumps = args.no_dumps;
    cfg.checkpoint_every = args.checkpoint_every;
    cfg.resume = args.resume;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(1);
        b.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} steps {msg} (eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        b
    };
    let sum = run_with_progress(&cfg, &mut |step, total, n| {
        bar.set_length(total);
        bar.set_position(step);
        bar.set_message(format!("{n} particles"));
    })
    .with_context(|| {
        format!(
            "rca dem {} --out {}",
            args.gen_dir.display(),
            args.out.display()
        )
    })?;
    bar.finish_and_clear();
    // A closed stderr (`rca dem … 2>&1 | head`) is not an error of the run.
    use std::io::Write as _;
    let _ = writeln!(
        std::io::stderr(),
        "rca dem: {} steps, {} particles at the end; fed {:?} through the ports, {} prefilled; consumed {} reductant + {} ore ({:.4} + {:.4} kg); {} lost; {} frames; {:.1} s wall, {:.3e} particle-steps/s",
        sum.steps,
        sum.particles,
        sum.fed,
        sum.prefilled,
        sum.consumed[0],
        sum.consumed[1],
        sum.consumed_mass[0],
        sum.consumed_mass[1],
        sum.lost,
        sum.frames,
        sum.wall_s,
        sum.particle_steps_per_s
    );
    Ok(())
}
