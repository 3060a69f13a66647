//! Sweep plot: per swept parameter a panel of the window mean ± sd of one column against the
//! parameter's value, one line per mode; log x when the values span more than 1.5 decades.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

use super::font::FAMILY;
use super::legend::best_corner;
use super::render::Figure;
use super::scale::{AxisUnit, table_axis_unit, tick, tick_exp};
use super::timeseries::{check_axis, min_max, padded};
use super::{PlotReport, SkipCounts, palette, tick_label_width};
use crate::ReportError;
use crate::stats::Stats;
use crate::table::{Record, Table};
use crate::window::Window;

/// Decades of swept values beyond which the x-axis is logarithmic.
const LOG_DECADES: f64 = 1.5;

/// One mean over the window, in axis units.
#[derive(Clone, Debug, PartialEq)]
struct Point {
    value: f64,
    mean: f64,
    sd: Option<f64>,
}

/// One mode across a parameter's values.
#[derive(Clone, Debug, PartialEq)]
struct Line {
    mode: String,
    colour: usize,
    points: Vec<Point>,
}

/// One parameter.
#[derive(Clone, Debug, PartialEq)]
struct Panel {
    parameter: String,
    /// The parameter's unit for the axis label (`S/m`), if the caller knows it.
    unit: Option<String>,
    lines: Vec<Line>,
    log_x: bool,
    x_range: (f64, f64),
    y_range: (f64, f64),
}

/// A prepared sweep plot.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Sweep {
    panels: Vec<Panel>,
    /// What the means cover, e.g. `1–5.5 s` or `timesteps 0–55000`.
    window_text: String,
    y: AxisUnit,
    skipped: Vec<(String, SkipCounts)>,
}

/// Means of `column` over `window` for every (parameter, value, mode).
/// `units` are the parameters' units, `(key, unit)`, for the x labels.
pub(crate) fn prepare(
    table: &Table,
    column: usize,
    window: &Window,
    units: &[(String, String)],
) -> Result<Sweep, ReportError> {
    let picked = table.select(window)?;
    let window_text = window_text(&picked);
    let Means {
        mut panels,
        skipped,
        max_abs,
    } = collect_means(table, column, &picked, units);
    let column_name = &table.columns[column];
    if panels.is_empty() {
        return Err(ReportError::NothingToPlot {
            path: table.path.clone(),
            column: column_name.clone(),
        });
    }
    let y = table_axis_unit(table, column, max_abs);
    for panel in &mut panels {
        panel.fit(y.factor).map_err(|message| ReportError::Range {
            path: table.path.clone(),
            column: column_name.clone(),
            message: format!("{}: {message}", panel.parameter),
        })?;
    }
    Ok(Sweep {
        panels,
        window_text,
        y,
        skipped,
    })
}

/// What the means cover: `1–5.5 s` when every picked record has a time, else
/// `timesteps 0–55000`.
fn window_text(picked: &[&Record]) -> String {
    if picked.iter().all(|r| r.time_s.is_some()) {
        let t: Vec<f64> = picked.iter().filter_map(|r| r.time_s).collect();
        let (lo, hi) = min_max(&t);
        format!("{}–{} s", tick(lo), tick(hi))
    } else {
        let lo = picked.iter().map(|r| r.timestep).min().unwrap_or_default();
        let hi = picked.iter().map(|r| r.timestep).max().unwrap_or_default();
        format!("timesteps {lo}–{hi}")
    }
}

/// The window means of every group, gathered into panels but not yet in axis units.
struct Means {
    panels: Vec<Panel>,
    /// Per group (`parameter = value, mode`), the non-finite values in the window.
    skipped: Vec<(String, SkipCounts)>,
    /// Largest |mean| + sd (SI units), which picks the axis unit.
    max_abs: f64,
}

/// The means of `column` over the `picked` records for each sweep group of `table`, one
/// point per group on its parameter's panel and its mode's line (a mode keeps one colour
/// across panels, in order of first appearance).
fn collect_means(
    table: &Table,
    column: usize,
    picked: &[&Record],
    units: &[(String, String)],
) -> Means {
    let mut modes: Vec<String> = Vec::new();
    let mut means = Means {
        panels: Vec::new(),
        skipped: Vec::new(),
        max_abs: 0.0,
    };
    for (g, group) in table.groups.iter().enumerate() {
        let (Some(parameter), Some(value)) = (&group.key.parameter, group.value) else {
            continue;
        };
        let mode = group.mode_label().to_string();
        let (values, counts) = group_values(picked, g, column);
        let value_text = group.key.value.as_deref().unwrap_or_default();
        means
            .skipped
            .push((format!("{parameter} = {value_text}, {mode}"), counts));
        let stats = Stats::of(&values);
        let Some(mean) = stats.mean else { continue };
        means.max_abs = means.max_abs.max(mean.abs() + stats.sd.unwrap_or(0.0));
        let colour = position_or_push(&mut modes, &mode);
        panel_for(&mut means.panels, parameter, units)
            .line_for(mode, colour)
            .points
            .push(Point {
                value,
                mean,
                sd: stats.sd,
            });
    }
    means
}

/// The values of `column` of group `g` among `picked`, and the non-finite ones among them
/// counted by status.
fn group_values(picked: &[&Record], g: usize, column: usize) -> (Vec<f64>, SkipCounts) {
    let mut counts = SkipCounts::default();
    let mut values = Vec::new();
    for r in picked.iter().filter(|r| r.group == g) {
        let Some(v) = r.values[column] else { continue };
        if !v.is_finite() {
            counts.count(r.status.as_deref());
        }
        values.push(v);
    }
    (values, counts)
}

/// Index of `name` in `names`, appended first if it is not there.
fn position_or_push(names: &mut Vec<String>, name: &str) -> usize {
    match names.iter().position(|m| m == name) {
        Some(i) => i,
        None => {
            names.push(name.to_string());
            names.len() - 1
        }
    }
}

/// The panel of `parameter`, appended (with its unit from `units`) if there is none yet.
fn panel_for<'a>(
    panels: &'a mut Vec<Panel>,
    parameter: &str,
    units: &[(String, String)],
) -> &'a mut Panel {
    let i = match panels.iter().position(|p| p.parameter == parameter) {
        Some(i) => i,
        None => {
            panels.push(Panel {
                parameter: parameter.to_string(),
                unit: units
                    .iter()
                    .find(|(k, _)| k == parameter)
                    .map(|(_, u)| u.clone()),
                lines: Vec::new(),
                log_x: false,
                x_range: (0.0, 1.0),
                y_range: (0.0, 1.0),
            });
            panels.len() - 1
        }
    };
    &mut panels[i]
}

impl Panel {
    /// The line of `mode`, appended in colour `colour` if the panel has none yet.
    fn line_for(&mut self, mode: String, colour: usize) -> &mut Line {
        let i = match self.lines.iter().position(|l| l.mode == mode) {
            Some(i) => i,
            None => {
                self.lines.push(Line {
                    mode,
                    colour,
                    points: Vec::new(),
                });
                self.lines.len() - 1
            }
        };
        &mut self.lines[i]
    }

    /// Sort each line by value, bring means and sds to axis units (× `factor`) and set the
    /// axes: log x over more than [`LOG_DECADES`], room above the data for the legend.
    /// `Err` says which axis cannot be drawn.
    fn fit(&mut self, factor: f64) -> Result<(), String> {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for line in &mut self.lines {
            line.points.sort_by(|a, b| a.value.total_cmp(&b.value));
            for p in &mut line.points {
                p.mean *= factor;
                p.sd = p.sd.map(|s| s * factor);
                let sd = p.sd.unwrap_or(0.0);
                xs.push(p.value);
                ys.extend([p.mean - sd, p.mean + sd]);
            }
        }
        let (lo, hi) = min_max(&xs);
        self.log_x = lo > 0.0 && (hi / lo).log10() > LOG_DECADES;
        self.x_range = if self.log_x {
            log_range(lo, hi)
        } else {
            padded((lo, hi), 0.05, 0.05)
        };
        let top = 0.08 + 0.08 * self.lines.len() as f64;
        self.y_range = padded(min_max(&ys), 0.08, top.min(0.5));
        check_axis(self.y_range, "means")?;
        check_axis(self.x_range, "values")?;
        if self.log_x && !(self.x_range.0 >= 1e-200 && self.x_range.1 <= 1e200) {
            return Err(format!(
                "the values span {lo:e} to {hi:e}, too wide for a log axis"
            ));
        }
        Ok(())
    }
}

/// A log axis's range for values `lo..=hi` (> 0). plotters puts the first key point, hence
/// the first label, at the first power of ten inside the range, so a range that started
/// between powers of ten would leave the smallest value left of every label: it starts at the
/// power of ten at or below `lo` instead, or, when `lo` is one, 5 % of the span below it so
/// that its marker is not cut by the axis. The top end is padded by the same 5 %.
fn log_range(lo: f64, hi: f64) -> (f64, f64) {
    let pad = (hi / lo).powf(0.05);
    let decade = 10f64.powf(lo.log10().floor());
    // Within a part in 1e9 of a power of ten counts as on it (log10 and powf round).
    let start = if lo <= decade * (1.0 + 1e-9) {
        lo / pad
    } else {
        decade
    };
    (start, hi * pad)
}

impl Sweep {
    /// Rows × columns of panels: one column up to two panels, else two columns.
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len();
        let cols = if n <= 2 { 1 } else { 2 };
        (n.div_ceil(cols), cols)
    }

    /// Rows of panels (for the default image height).
    pub(crate) fn panel_rows(&self) -> u32 {
        self.grid().0 as u32
    }

    /// The report after drawing into `path`.
    pub(crate) fn report(&self, path: &Path) -> PlotReport {
        PlotReport {
            path: path.to_path_buf(),
            points: self
                .panels
                .iter()
                .flat_map(|p| &p.lines)
                .map(|l| l.points.len())
                .sum(),
            skipped: self.skipped.clone(),
            unit: self.y.unit.clone(),
        }
    }
}

impl Figure for Sweep {
    fn draw<DB: DrawingBackend>(
        &self,
        title: &str,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(title, (FAMILY, 26)).map_err(e)?;
        let areas = body.split_evenly(self.grid());
        for (panel, area) in self.panels.iter().zip(&areas) {
            let (x0, x1) = panel.x_range;
            if panel.log_x {
                draw_panel(area, panel, self, (x0..x1).log_scale())?;
            } else {
                draw_panel(area, panel, self, x0..x1)?;
            }
        }
        Ok(())
    }
}

/// One parameter's panel on x coordinates `x_spec` (linear or log).
fn draw_panel<DB, X>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    sweep: &Sweep,
    x_spec: X,
) -> Result<(), String>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let y = &sweep.y;
    let (y0, y1) = panel.y_range;
    // A log axis over large or small values labels every decade alike (1e2, 1e3, 1e4).
    let exp_ticks = panel.log_x && (panel.x_range.1 >= 1e4 || panel.x_range.0 < 1e-3);
    // A log axis has a tick at every 1…9 × 10^k; label only 1, 2 and 5 of each decade so the
    // labels do not run into each other.
    let log_x = panel.log_x;
    let x_tick = move |v: &f64| {
        if log_x && *v > 0.0 {
            let m = *v / 10f64.powf(v.log10().floor());
            let r = m.round();
            if (m - r).abs() > 1e-6 * r || ![1.0, 2.0, 5.0, 10.0].contains(&r) {
                return String::new();
            }
        }
        if exp_ticks { tick_exp(*v) } else { tick(*v) }
    };
    let mut chart = ChartBuilder::on(area)
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(45 + tick_label_width(y0, y1, 16.0))
        .build_cartesian_2d(x_spec, y0..y1)
        .map_err(e)?;
    let x_desc = match (&panel.unit, panel.log_x) {
        (Some(unit), true) => format!("{} ({unit}, log scale)", panel.parameter),
        (Some(unit), false) => format!("{} ({unit})", panel.parameter),
        (None, true) => format!("{} (log scale)", panel.parameter),
        (None, false) => panel.parameter.clone(),
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(format!("window mean of {}", y.label))
        .axis_desc_style((FAMILY, 20))
        .label_style((FAMILY, 16))
        .x_label_formatter(&x_tick)
        .y_label_formatter(&|v| tick(*v))
        .bold_line_style(RGBColor(200, 200, 200))
        .light_line_style(RGBColor(238, 238, 238))
        .max_light_lines(2)
        .draw()
        .map_err(e)?;
    for line in &panel.lines {
        let colour = palette(line.colour);
        let style = colour.stroke_width(2);
        chart
            .draw_series(LineSeries::new(
                line.points.iter().map(|p| (p.value, p.mean)),
                style,
            ))
            .map_err(e)?
            .label(format!(
                "{}: mean ± sd over {}",
                line.mode, sweep.window_text
            ))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        chart
            .draw_series(line.points.iter().filter_map(|p| {
                p.sd.map(|sd| {
                    ErrorBar::new_vertical(p.value, p.mean - sd, p.mean, p.mean + sd, style, 12)
                })
            }))
            .map_err(e)?;
        chart
            .draw_series(
                line.points
                    .iter()
                    .map(|p| Circle::new((p.value, p.mean), 5, colour.filled())),
            )
            .map_err(e)?;
    }
    let to_frac_x = |v: f64| if panel.log_x { v.log10() } else { v };
    let points = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(move |p| (to_frac_x(p.value), p.mean)));
    let xr = (to_frac_x(panel.x_range.0), to_frac_x(panel.x_range.1));
    let frac_h = (0.08 * panel.lines.len() as f64).min(0.6);
    chart
        .configure_series_labels()
        .position(best_corner(points, xr, panel.y_range, frac_h))
        .label_font((FAMILY, 16))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(160, 160, 160))
        .draw()
        .map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::log_range;

    #[test]
    fn log_range_starts_at_or_below_a_power_of_ten() {
        // 300 … 1e5: from 100, so the first label (1e2) is left of the first point.
        let (a, b) = log_range(300.0, 1e5);
        assert_eq!(a, 100.0);
        assert!((b / (1e5 * (1e5f64 / 300.0).powf(0.05)) - 1.0).abs() < 1e-15);
        // 100 … 1e5: the first point is on the first label; 5 % of the span of padding.
        let (a, _) = log_range(100.0, 1e5);
        assert!((a - 100.0 / 1000f64.powf(0.05)).abs() < 1e-12);
        // Rounding of the power itself does not push the start down a decade.
        assert_eq!(log_range(2.5e-7, 1e-4).0, 1e-7);
        let (a, _) = log_range(1e-3 * (1.0 + 1e-12), 5.0);
        assert!(a < 1e-3 && a > 5e-4, "{a}");
    }
}
