//! Time-series plot: one column against time per mode, with the window mean ± sd band.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::font::FAMILY;
use super::legend::best_corner;
use super::render::Figure;
use super::scale::{AxisUnit, table_axis_unit, tick};
use super::{PlotReport, SkipCounts, fmt_mean_sd, palette, tick_label_width};
use crate::ReportError;
use crate::stats::Stats;
use crate::table::{Format, Record, Table};
use crate::window::Window;

/// Markers are drawn on every point up to this many points per trace.
const MAX_MARKED: usize = 300;

/// Window mean ± sd of one trace, in axis units.
#[derive(Clone, Debug, PartialEq)]
struct Band {
    /// x extent of the window's records.
    x0: f64,
    x1: f64,
    mean: f64,
    /// `None` with fewer than two values.
    sd: Option<f64>,
    /// Values averaged.
    n: usize,
}

/// One mode's values.
#[derive(Clone, Debug, PartialEq)]
struct Trace {
    label: String,
    colour: usize,
    /// Runs of consecutive finite values (axis units); a left-out frame ends a run.
    segments: Vec<Vec<(f64, f64)>>,
    skipped: SkipCounts,
    band: Option<Band>,
}

/// A prepared time-series plot.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TimeSeries {
    traces: Vec<Trace>,
    x_label: String,
    /// `s` or empty (timesteps).
    x_unit: &'static str,
    y: AxisUnit,
    x_range: (f64, f64),
    y_range: (f64, f64),
}

/// Collect the traces of `column` and the bands over `window`.
pub(crate) fn prepare(
    table: &Table,
    column: usize,
    window: &Window,
) -> Result<TimeSeries, ReportError> {
    table.select(window)?;
    let use_time = table.records.iter().all(|r| r.time_s.is_some());
    let mut traces = Vec::new();
    let mut x_all = Vec::new();
    for g in 0..table.groups.len() {
        if let Some((trace, xs)) = collect_trace(table, g, column, window, use_time) {
            x_all.extend(xs);
            traces.push(trace);
        }
    }
    let column_name = &table.columns[column];
    if traces.iter().all(|t| t.segments.is_empty()) {
        return Err(ReportError::NothingToPlot {
            path: table.path.clone(),
            column: column_name.clone(),
        });
    }
    let y = table_axis_unit(table, column, max_abs(&traces));
    scale_traces(&mut traces, y.factor);
    let x_range = padded(min_max(&x_all), 0.02, 0.02);
    let y_range = y_range(&traces);
    let range_err = |message: String| ReportError::Range {
        path: table.path.clone(),
        column: column_name.clone(),
        message,
    };
    check_axis(x_range, "time").map_err(range_err)?;
    check_axis(y_range, "values").map_err(range_err)?;
    Ok(TimeSeries {
        traces,
        x_label: if use_time { "time (s)" } else { "timestep" }.to_string(),
        x_unit: if use_time { "s" } else { "" },
        y,
        x_range,
        y_range,
    })
}

/// A record's x: its time in s when `use_time`, else its timestep.
fn record_x(r: &Record, use_time: bool) -> f64 {
    if use_time {
        r.time_s.unwrap_or_default()
    } else {
        r.timestep as f64
    }
}

/// The trace of group `g` in SI units, with the x of each of its records that has `column`
/// in x order (for the x range, which covers left-out frames too); `None` when no record of
/// the group has the column.
fn collect_trace(
    table: &Table,
    g: usize,
    column: usize,
    window: &Window,
    use_time: bool,
) -> Option<(Trace, Vec<f64>)> {
    let mut recs: Vec<_> = table
        .records
        .iter()
        .filter(|r| r.group == g && r.values[column].is_some())
        .collect();
    if recs.is_empty() {
        return None;
    }
    recs.sort_by(|a, b| record_x(a, use_time).total_cmp(&record_x(b, use_time)));
    let mut xs = Vec::with_capacity(recs.len());
    let mut segments = vec![Vec::new()];
    let mut skipped = SkipCounts::default();
    let mut in_window = Vec::new();
    let (mut wx0, mut wx1) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in &recs {
        let (x, v) = (record_x(r, use_time), r.values[column].unwrap_or(f64::NAN));
        xs.push(x);
        if v.is_finite() {
            if let Some(s) = segments.last_mut() {
                s.push((x, v));
            }
        } else {
            skipped.count(r.status.as_deref());
            if segments.last().is_some_and(|s| !s.is_empty()) {
                segments.push(Vec::new());
            }
        }
        if window.contains(r) {
            in_window.push(v);
            wx0 = wx0.min(x);
            wx1 = wx1.max(x);
        }
    }
    segments.retain(|s| !s.is_empty());
    let stats = Stats::of(&in_window);
    let band = stats.mean.map(|mean| Band {
        x0: wx0,
        x1: wx1,
        mean,
        sd: stats.sd,
        n: stats.n,
    });
    let label = match table.format {
        Format::Single => "every frame".to_string(),
        _ => table.groups[g].mode_label().to_string(),
    };
    let trace = Trace {
        label,
        colour: g,
        segments,
        skipped,
        band,
    };
    Some((trace, xs))
}

/// Largest magnitude the y axis must show (SI units): of the drawn values and of each band's
/// |mean| + sd; it picks the axis unit.
fn max_abs(traces: &[Trace]) -> f64 {
    let mut max_abs = 0.0f64;
    for t in traces {
        for p in t.segments.iter().flatten() {
            max_abs = max_abs.max(p.1.abs());
        }
        if let Some(b) = &t.band {
            max_abs = max_abs.max(b.mean.abs() + b.sd.unwrap_or(0.0));
        }
    }
    max_abs
}

/// Bring the values and bands of `traces` from SI to axis units (× `factor`).
fn scale_traces(traces: &mut [Trace], factor: f64) {
    for t in traces {
        for p in t.segments.iter_mut().flatten() {
            p.1 *= factor;
        }
        if let Some(b) = &mut t.band {
            b.mean *= factor;
            b.sd = b.sd.map(|s| s * factor);
        }
    }
}

/// The y range over the values and the bands' mean ± sd, with room above the data for the
/// legend (two lines per mode).
fn y_range(traces: &[Trace]) -> (f64, f64) {
    let mut ys: Vec<f64> = traces
        .iter()
        .flat_map(|t| t.segments.iter().flatten().map(|p| p.1))
        .collect();
    for b in traces.iter().filter_map(|t| t.band.as_ref()) {
        let sd = b.sd.unwrap_or(0.0);
        ys.extend([b.mean - sd, b.mean + sd]);
    }
    let top = 0.06 + 0.07 * traces.len() as f64;
    padded(min_max(&ys), 0.06, top.min(0.5))
}

/// Smallest and largest of `v` (finite, non-empty by construction).
pub(crate) fn min_max(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo, hi)
}

/// An axis range plotters can draw: finite ends and a finite, positive span (values near
/// ±f64::MAX would otherwise make it loop forever).
pub(crate) fn check_axis((lo, hi): (f64, f64), what: &str) -> Result<(), String> {
    if lo.is_finite() && hi.is_finite() && (hi - lo).is_finite() && hi > lo {
        Ok(())
    } else {
        Err(format!(
            "the {what} span {lo:e} to {hi:e}, too wide for an axis"
        ))
    }
}

/// `(lo, hi)` widened by `below`/`above` of its span; a zero span becomes ±5 % of the value
/// (±1 at zero), so an axis is never degenerate.
pub(crate) fn padded((lo, hi): (f64, f64), below: f64, above: f64) -> (f64, f64) {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    (lo - below * span, hi + above * span)
}

impl TimeSeries {
    /// The report after drawing into `path`.
    pub(crate) fn report(&self, path: &Path) -> PlotReport {
        PlotReport {
            path: path.to_path_buf(),
            points: self
                .traces
                .iter()
                .flat_map(|t| &t.segments)
                .map(Vec::len)
                .sum(),
            skipped: self
                .traces
                .iter()
                .map(|t| (t.label.clone(), t.skipped))
                .collect(),
            unit: self.y.unit.clone(),
        }
    }

    /// Legend text of a band: `mean ± sd, 500–1000 s (n = 51): 12.34 ± 0.5678 mΩ`.
    fn band_label(&self, b: &Band) -> String {
        let unit = if self.y.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.y.unit)
        };
        let xu = if self.x_unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.x_unit)
        };
        let value = format!("{}{unit}", fmt_mean_sd(b.mean, b.sd));
        format!(
            "mean ± sd, {}–{}{xu} (n = {}): {value}",
            self.x_tick(b.x0),
            self.x_tick(b.x1),
            b.n
        )
    }

    /// An x tick label: seconds as [`tick`], timesteps as whole numbers (`120000`).
    fn x_tick(&self, v: f64) -> String {
        if self.x_unit.is_empty() && v == v.round() && v.abs() < 1e15 {
            format!("{}", v as i64)
        } else {
            tick(v)
        }
    }
}

/// The chart a time series is drawn on: linear x and y.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl Figure for TimeSeries {
    fn draw<DB: DrawingBackend>(
        &self,
        title: &str,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let mut chart = self.chart(title, root)?;
        // Bands first, so the traces and means are drawn over them.
        self.draw_bands(&mut chart)?;
        self.draw_traces(&mut chart)?;
        self.draw_means(&mut chart)?;
        self.draw_legend(&mut chart)
    }
}

impl TimeSeries {
    /// The chart on `root` under `title`, with its axes, labels and grid drawn.
    fn chart<'a, DB: DrawingBackend>(
        &self,
        title: &str,
        root: &'a DrawingArea<DB, Shift>,
    ) -> Result<Chart<'a, DB>, String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FAMILY, 26))
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(45 + tick_label_width(y0, y1, 17.0))
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y.label.as_str())
            .axis_desc_style((FAMILY, 22))
            .label_style((FAMILY, 17))
            .x_label_formatter(&|v| self.x_tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .bold_line_style(RGBColor(200, 200, 200))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e)?;
        Ok(chart)
    }

    /// The shaded window mean ± sd of every trace that has an sd.
    fn draw_bands<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        for t in &self.traces {
            if let Some(Band {
                x0,
                x1,
                mean,
                sd: Some(sd),
                ..
            }) = t.band
            {
                let fill = palette(t.colour).mix(0.18).filled();
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, mean - sd), (x1, mean + sd)],
                        fill,
                    )))
                    .map_err(e)?;
            }
        }
        Ok(())
    }

    /// Every trace's runs as lines (the first run carries the legend entry), with markers on
    /// every point up to [`MAX_MARKED`] points per trace and on lone points.
    fn draw_traces<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        for t in &self.traces {
            let colour = palette(t.colour);
            let line = colour.stroke_width(2);
            let n: usize = t.segments.iter().map(Vec::len).sum();
            for (k, seg) in t.segments.iter().enumerate() {
                let s = chart
                    .draw_series(LineSeries::new(seg.iter().copied(), line))
                    .map_err(e)?;
                if k == 0 {
                    s.label(t.label.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], line));
                }
                if n <= MAX_MARKED || seg.len() == 1 {
                    let size = if n <= 60 { 4 } else { 2 };
                    chart
                        .draw_series(seg.iter().map(|&p| Circle::new(p, size, colour.filled())))
                        .map_err(e)?;
                }
            }
        }
        Ok(())
    }

    /// The window mean of every trace as a dashed darker line over its band, with a legend
    /// entry of band and line giving the mean ± sd.
    fn draw_means<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        for t in &self.traces {
            let Some(b) = &t.band else { continue };
            let dark = darker(palette(t.colour));
            let style = dark.stroke_width(2);
            let band_fill = palette(t.colour).mix(0.18).filled();
            chart
                .draw_series(DashedLineSeries::new(
                    [(b.x0, b.mean), (b.x1, b.mean)],
                    10,
                    6,
                    style,
                ))
                .map_err(e)?
                .label(self.band_label(b))
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + Rectangle::new([(0, -6), (24, 6)], band_fill)
                        + PathElement::new(vec![(0, 0), (24, 0)], style)
                });
        }
        Ok(())
    }

    /// The legend, in the corner that covers the fewest points.
    fn draw_legend<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let points = self
            .traces
            .iter()
            .flat_map(|t| t.segments.iter().flatten().copied());
        let frac_h = (0.07 * 2.0 * self.traces.len() as f64).min(0.6);
        chart
            .configure_series_labels()
            .position(best_corner(points, self.x_range, self.y_range, frac_h))
            .label_font((FAMILY, 17))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(e)?;
        Ok(())
    }
}

/// The colour at 65 % brightness, for the mean line over its band.
fn darker(c: RGBColor) -> RGBColor {
    let f = |v: u8| (f64::from(v) * 0.65) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}
