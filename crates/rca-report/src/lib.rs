//! Reports on the resistance CSVs that `rca process` and `rca sweep` write: window
//! statistics ([`summarize`], `rca summary`) and plots ([`plot()`], `rca plot`).
//!
//! Every layout rca writes is read into one [`Table`] (see [`Format`]): records of one
//! timestep of one group (mode; or swept parameter, value and mode), with the numeric
//! columns. A [`Window`] picks the records of `[from, to]` (inclusive) in seconds or
//! timesteps. Statistics leave out non-finite values (`inf` of an open circuit, the empty
//! resistance of an inaccurate frame) and count them. The plots embed their font
//! (DejaVu Sans, `fonts/`), so they need no system fonts. The user-facing description is
//! `docs/report.md`.

pub mod autocorr;
mod csv;
mod error;
mod plot;
mod stats;
mod summary;
mod table;
mod window;

pub use error::ReportError;
pub use plot::{ImageFormat, PlotOptions, PlotReport, SkipCounts, plot};
pub use stats::Stats;
pub use summary::{SUMMARY_COLUMNS, SummaryRow, pick_columns, summarize, write_summary_csv};
pub use table::{Format, Group, GroupKey, Record, Table};
pub use window::{Axis, Window};
