//! `rca plot`: a PNG or SVG of a resistance CSV.
//!
//! * Time series (single, wide, long): one column against time in s (timestep when the file
//!   has no `time_s`), one colour per mode, with the window mean ± sd as a shaded band and
//!   the mean as a dashed line over the window. Frames without a finite value (open,
//!   inaccurate) are left out and counted in the [`PlotReport`]; the line breaks there.
//! * Sweep: one panel per parameter, the window mean ± sd (error bars) against the swept
//!   value, one line per mode; a log x-axis when the values span more than 1.5 decades.
//!
//! Text is drawn with the embedded DejaVu Sans (`font.rs`), so no system font is needed.

mod font;
mod legend;
mod render;
mod scale;
mod sweep;
mod text;
mod timeseries;

use std::path::{Path, PathBuf};

use crate::ReportError;
use crate::table::{Format, Table};
use crate::window::Window;

/// Image file type, from the output file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// `.png`: 8-bit RGB.
    Png,
    /// `.svg`: text as `<text>` elements.
    Svg,
}

impl ImageFormat {
    /// The format of `path` by its extension (case-insensitive), or an error naming it.
    pub fn from_path(path: &Path) -> Result<ImageFormat, ReportError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(ImageFormat::Png),
            Some("svg") => Ok(ImageFormat::Svg),
            _ => Err(ReportError::ImageType {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// What to plot.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotOptions {
    /// Numeric column to plot, e.g. `resistance_full_ohm`.
    pub column: String,
    /// Window of the mean ± sd band (time series) or of the means (sweep).
    pub window: Window,
    /// Title above the plot [default: the CSV's file name].
    pub title: Option<String>,
    /// Image size in pixels [default: 1200 × 700; sweeps 1200 × 480 per row of panels].
    pub size: Option<(u32, u32)>,
    /// Units of swept parameters, `(key, unit)`, shown on a sweep's x axes (this crate reads
    /// only the CSV, which does not carry them; `rca plot` takes them from rca-scene).
    pub parameter_units: Vec<(String, String)>,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            column: "resistance_full_ohm".to_string(),
            window: Window::default(),
            title: None,
            size: None,
            parameter_units: Vec::new(),
        }
    }
}

/// Values left out of a plot, by the row's status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SkipCounts {
    /// Status `open` (resistance `inf`).
    pub open: usize,
    /// Status `inaccurate` (no resistance).
    pub inaccurate: usize,
    /// Status `error` (the frame failed; every value empty).
    pub error: usize,
    /// Any other non-finite or empty value.
    pub other: usize,
}

impl SkipCounts {
    /// All left out.
    pub fn total(&self) -> usize {
        self.open + self.inaccurate + self.error + self.other
    }

    fn count(&mut self, status: Option<&str>) {
        use rca_schema::Status;
        match status.and_then(Status::from_word) {
            Some(Status::Open) => self.open += 1,
            Some(Status::Inaccurate) => self.inaccurate += 1,
            Some(Status::Error) => self.error += 1,
            _ => self.other += 1,
        }
    }
}

/// What a plot showed and left out.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotReport {
    /// The file written.
    pub path: PathBuf,
    /// Values drawn.
    pub points: usize,
    /// Per group label (mode, or `parameter = value, mode` for sweeps): values left out.
    pub skipped: Vec<(String, SkipCounts)>,
    /// Unit of the y-axis, e.g. `mΩ` (empty for counts).
    pub unit: String,
}

impl PlotReport {
    /// One line per group with left-out values, for stderr, e.g. `electrode:base: 3 frames
    /// without a finite resistance_full_ohm left out (2 open, 1 inaccurate)`.
    pub fn skipped_lines(&self, column: &str) -> Vec<String> {
        self.skipped
            .iter()
            .filter(|(_, s)| s.total() > 0)
            .map(|(label, s)| {
                let mut why = Vec::new();
                for (n, what) in [
                    (s.open, "open"),
                    (s.inaccurate, "inaccurate"),
                    (s.error, "error"),
                    (s.other, "other"),
                ] {
                    if n > 0 {
                        why.push(format!("{n} {what}"));
                    }
                }
                format!(
                    "{label}: {} frame(s) without a finite {column} left out ({})",
                    s.total(),
                    why.join(", ")
                )
            })
            .collect()
    }
}

/// Draw `table` into `path` (PNG or SVG by extension).
pub fn plot(table: &Table, path: &Path, opts: &PlotOptions) -> Result<PlotReport, ReportError> {
    let format = ImageFormat::from_path(path)?;
    let column = table.column(&opts.column)?;
    let title = opts.title.clone().unwrap_or_else(|| {
        table
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let draw_err = |message: String| ReportError::Draw {
        path: path.to_path_buf(),
        message,
    };
    font::ensure_registered().map_err(draw_err)?;
    if table.format == Format::Sweep {
        let data = sweep::prepare(table, column, &opts.window, &opts.parameter_units)?;
        let size = opts.size.unwrap_or((1200, 480 * data.panel_rows() + 60));
        render::render(path, format, size, &title, &data)?;
        Ok(data.report(path))
    } else {
        let data = timeseries::prepare(table, column, &opts.window)?;
        let size = opts.size.unwrap_or((1200, 700));
        render::render(path, format, size, &title, &data)?;
        Ok(data.report(path))
    }
}

/// A colour per group: the "tab10" palette, colour-blind-friendlier than pure RGB.
pub(crate) fn palette(i: usize) -> plotters::style::RGBColor {
    const C: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = C[i % C.len()];
    plotters::style::RGBColor(r, g, b)
}

/// Number for a legend, 4 significant digits (`92.01`, `0.001235`, `1.235e6`).
pub(crate) fn fmt_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

/// `mean ± sd` with sd to 2 significant digits and the mean to the same decimal place
/// (`92.013945 ± 0.000036`, `12.31 ± 0.67`); 4 significant digits when there is no sd.
pub(crate) fn fmt_mean_sd(mean: f64, sd: Option<f64>) -> String {
    match sd {
        Some(sd) if sd > 0.0 && sd.is_finite() => {
            let decimals = (1 - sd.log10().floor() as i32).clamp(0, 12) as usize;
            if mean.abs() >= 1e6 || (mean.abs() < 1e-4 && sd < 1e-4) {
                return format!("{} ± {}", fmt_sig(mean), fmt_sig(sd));
            }
            format!("{mean:.decimals$} ± {sd:.decimals$}")
        }
        Some(sd) => format!("{} ± {}", fmt_sig(mean), fmt_sig(sd)),
        None => fmt_sig(mean),
    }
}

/// Width in pixels of the y tick labels plotters will draw for `(lo, hi)` (about ten
/// ticks at a 1-2-5 step) in a font of `font_px`, so the label area can be sized to fit.
pub(crate) fn tick_label_width(lo: f64, hi: f64, font_px: f64) -> u32 {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (8.0 * 0.56 * font_px) as u32;
    }
    let raw = span / 10.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut chars = 1;
    let mut v = (lo / step).ceil() * step;
    for _ in 0..40 {
        if v > hi {
            break;
        }
        chars = chars.max(scale::tick(v).chars().count());
        v += step;
    }
    // DejaVu Sans digits are 0.55 of the pixel size wide.
    (chars as f64 * 0.56 * font_px).ceil() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_format_by_extension() {
        assert_eq!(
            ImageFormat::from_path(Path::new("a/r.PNG")).ok(),
            Some(ImageFormat::Png)
        );
        assert_eq!(
            ImageFormat::from_path(Path::new("r.svg")).ok(),
            Some(ImageFormat::Svg)
        );
        let e = ImageFormat::from_path(Path::new("r.pdf")).expect_err("pdf");
        assert!(e.to_string().contains("use a .png or .svg"), "{e}");
    }

    #[test]
    fn tick_width_grows_with_digits() {
        let narrow = tick_label_width(0.0, 30.0, 10.0);
        let wide = tick_label_width(92.01390, 92.01399, 10.0);
        assert!(narrow <= 12 && wide >= 40, "{narrow} {wide}");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(fmt_sig(92.013948), "92.01");
        assert_eq!(fmt_sig(0.00123456), "0.001235");
        assert_eq!(fmt_sig(1234.5678), "1235");
        assert_eq!(fmt_sig(1.5e7), "1.500e7");
        assert_eq!(
            fmt_mean_sd(92.0139448, Some(3.603e-5)),
            "92.013945 ± 0.000036"
        );
        assert_eq!(fmt_mean_sd(12.3111, Some(0.6718)), "12.31 ± 0.67");
        assert_eq!(fmt_mean_sd(1234.5, Some(56.0)), "1234 ± 56");
        assert_eq!(fmt_mean_sd(7.0, None), "7.000");
    }
}
