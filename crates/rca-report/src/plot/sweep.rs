//! Sweep plot: per swept parameter a panel of the window mean ± sd of one column against the
//! parameter's value, one line per mode; log x when the values span more than 1.5 decades.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

use super::font::FAMILY;
use super::legend::best_corner;
use super::render::Figure;
use super::scale::{AxisUnit, axis_unit, tick, tick_exp};
use super::timeseries::{check_axis, min_max, padded};
use super::{PlotReport, SkipCounts, palette, tick_label_width};
use crate::ReportError;
use crate::stats::Stats;
use crate::table::Table;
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
    let window_text = if picked.iter().all(|r| r.time_s.is_some()) {
        let t: Vec<f64> = picked.iter().filter_map(|r| r.time_s).collect();
        let (lo, hi) = min_max(&t);
        format!("{}–{} s", tick(lo), tick(hi))
    } else {
        let lo = picked.iter().map(|r| r.timestep).min().unwrap_or_default();
        let hi = picked.iter().map(|r| r.timestep).max().unwrap_or_default();
        format!("timesteps {lo}–{hi}")
    };
    let mut modes: Vec<String> = Vec::new();
    let mut panels: Vec<Panel> = Vec::new();
    let mut skipped = Vec::new();
    let mut max_abs = 0.0f64;
    for (g, group) in table.groups.iter().enumerate() {
        let (Some(parameter), Some(value)) = (&group.key.parameter, group.value) else {
            continue;
        };
        let mode = group.mode_label().to_string();
        let mut counts = SkipCounts::default();
        let mut values = Vec::new();
        for r in picked.iter().filter(|r| r.group == g) {
            let Some(v) = r.values[column] else { continue };
            if !v.is_finite() {
                counts.count(r.status.as_deref());
            }
            values.push(v);
        }
        let value_text = group.key.value.as_deref().unwrap_or_default();
        skipped.push((format!("{parameter} = {value_text}, {mode}"), counts));
        let stats = Stats::of(&values);
        let Some(mean) = stats.mean else { continue };
        max_abs = max_abs.max(mean.abs() + stats.sd.unwrap_or(0.0));
        let colour = match modes.iter().position(|m| *m == mode) {
            Some(i) => i,
            None => {
                modes.push(mode.clone());
                modes.len() - 1
            }
        };
        let panel = match panels.iter().position(|p| p.parameter == *parameter) {
            Some(i) => &mut panels[i],
            None => {
                panels.push(Panel {
                    parameter: parameter.clone(),
                    unit: units
                        .iter()
                        .find(|(k, _)| k == parameter)
                        .map(|(_, u)| u.clone()),
                    lines: Vec::new(),
                    log_x: false,
                    x_range: (0.0, 1.0),
                    y_range: (0.0, 1.0),
                });
                let last = panels.len() - 1;
                &mut panels[last]
            }
        };
        let line = match panel.lines.iter().position(|l| l.mode == mode) {
            Some(i) => &mut panel.lines[i],
            None => {
                panel.lines.push(Line {
                    mode,
                    colour,
                    points: Vec::new(),
                });
                let last = panel.lines.len() - 1;
                &mut panel.lines[last]
            }
        };
        line.points.push(Point {
            value,
            mean,
            sd: stats.sd,
        });
    }
    let column_name = &table.columns[column];
    if panels.is_empty() {
        return Err(ReportError::NothingToPlot {
            path: table.path.clone(),
            column: column_name.clone(),
        });
    }
    let y = axis_unit(column_name, max_abs);
    for panel in &mut panels {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for line in &mut panel.lines {
            line.points.sort_by(|a, b| a.value.total_cmp(&b.value));
            for p in &mut line.points {
                p.mean *= y.factor;
                p.sd = p.sd.map(|s| s * y.factor);
                let sd = p.sd.unwrap_or(0.0);
                xs.push(p.value);
                ys.extend([p.mean - sd, p.mean + sd]);
            }
        }
        let (lo, hi) = min_max(&xs);
        panel.log_x = lo > 0.0 && (hi / lo).log10() > LOG_DECADES;
        panel.x_range = if panel.log_x {
            log_range(lo, hi)
        } else {
            padded((lo, hi), 0.05, 0.05)
        };
        let top = 0.08 + 0.08 * panel.lines.len() as f64;
        panel.y_range = padded(min_max(&ys), 0.08, top.min(0.5));
        let range_err = |message: String| ReportError::Range {
            path: table.path.clone(),
            column: column_name.clone(),
            message: format!("{}: {message}", panel.parameter),
        };
        check_axis(panel.y_range, "means").map_err(range_err)?;
        check_axis(panel.x_range, "values").map_err(range_err)?;
        if panel.log_x && !(panel.x_range.0 >= 1e-200 && panel.x_range.1 <= 1e200) {
            return Err(range_err(format!(
                "the values span {lo:e} to {hi:e}, too wide for a log axis"
            )));
        }
    }
    Ok(Sweep {
        panels,
        window_text,
        y,
        skipped,
    })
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
