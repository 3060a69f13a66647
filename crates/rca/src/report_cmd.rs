//! `rca summary` and `rca plot`: argument parsing for `rca_report`, which does the work.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use rca_report::{
    Axis, PlotOptions, Table, Window, pick_columns, plot as draw_plot, summarize, write_summary_csv,
};

/// The window options shared by both commands.
#[derive(Args)]
pub(crate) struct WindowArgs {
    /// Start of the window, inclusive: s of `time_s` (timesteps with --steps) [default: first row].
    #[arg(long, allow_negative_numbers = true)]
    from: Option<f64>,
    /// End of the window, inclusive: s of `time_s` (timesteps with --steps) [default: last row].
    #[arg(long, allow_negative_numbers = true)]
    to: Option<f64>,
    /// --from and --to are timesteps, not seconds.
    #[arg(long)]
    steps: bool,
}

impl WindowArgs {
    fn window(&self) -> Window {
        Window {
            from: self.from,
            to: self.to,
            axis: if self.steps { Axis::Steps } else { Axis::Time },
        }
    }
}

/// `rca summary`.
#[derive(Args)]
pub(crate) struct SummaryArgs {
    /// A CSV written by `rca process` (any layout) or `rca sweep`.
    csv: PathBuf,
    #[command(flatten)]
    window: WindowArgs,
    /// Write the summary CSV here instead of stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Only this column (repeat for more, in this order): a numeric column of the CSV, or a
    /// derived `conductance…_S` / `resistance…_from_mean_conductance_ohm` row; a resistance
    /// column brings its two derived rows [default: every numeric column].
    #[arg(long = "column", value_name = "NAME")]
    columns: Vec<String>,
}

/// `rca plot`.
#[derive(Args)]
pub(crate) struct PlotArgs {
    /// A CSV written by `rca process` (any layout) or `rca sweep`.
    csv: PathBuf,
    /// Image to write; `.png` or `.svg`.
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    window: WindowArgs,
    /// Numeric column to plot.
    #[arg(long, default_value = "resistance_full_ohm")]
    column: String,
    /// Title above the plot [default: the CSV's file name].
    #[arg(long)]
    title: Option<String>,
    /// Image size in pixels, WIDTHxHEIGHT [default: 1200x700; sweeps 1200 wide, 480 per row of panels].
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s:?} is not WIDTHxHEIGHT"))?;
    let px = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("{s:?} is not WIDTHxHEIGHT"))
    };
    Ok((px(w)?, px(h)?))
}

/// Window statistics of every numeric column, as CSV on stdout or `-o`.
pub(crate) fn summary(args: SummaryArgs) -> Result<()> {
    let table = Table::read(&args.csv)?;
    let rows = pick_columns(
        &table,
        summarize(&table, &args.window.window())?,
        &args.columns,
    )?;
    match &args.output {
        Some(path) => {
            let file = std::fs::File::create(path)
                .with_context(|| format!("creating {}", path.display()))?;
            write_summary_csv(&table, &rows, std::io::BufWriter::new(file))
                .with_context(|| format!("writing {}", path.display()))?;
        }
        None => {
            let stdout = std::io::stdout();
            write_summary_csv(&table, &rows, std::io::BufWriter::new(stdout.lock()))
                .context("writing the summary")?;
        }
    }
    Ok(())
}

/// The unit of each swept parameter of a sweep's CSV that rca-scene knows.
fn parameter_units(table: &Table) -> Vec<(String, String)> {
    let mut units: Vec<(String, String)> = Vec::new();
    for key in table.groups.iter().filter_map(|g| g.key.parameter.as_ref()) {
        if let Some(unit) = rca_scene::key_unit(key)
            && !units.iter().any(|(k, _)| k == key)
        {
            units.push((key.clone(), unit.to_string()));
        }
    }
    units
}

/// Draw the CSV as PNG or SVG; left-out frames are reported on stderr.
pub(crate) fn plot(args: PlotArgs) -> Result<()> {
    let table = Table::read(&args.csv)?;
    let opts = PlotOptions {
        column: args.column.clone(),
        window: args.window.window(),
        title: args.title.clone(),
        size: args.size,
        parameter_units: parameter_units(&table),
    };
    let report = draw_plot(&table, &args.output, &opts)?;
    let mut err = std::io::stderr().lock();
    for line in report.skipped_lines(&args.column) {
        let _ = writeln!(err, "{line}");
    }
    let _ = writeln!(
        err,
        "wrote {} ({} values)",
        report.path.display(),
        report.points
    );
    Ok(())
}
