//! The error type of the crate: every variant names the file it is about.

use std::path::PathBuf;

/// What went wrong reading a CSV or writing a summary or a plot.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The header is not one of the layouts `rca process` and `rca sweep` write.
    #[error("{}: line 1: {message}", path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// What is wrong with the header.
        message: String,
    },
    /// A data row has the wrong number of fields.
    #[error("{}: line {line}: {found} fields, the header has {expected}", path.display())]
    FieldCount {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Fields on the line.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A field that must be a number is not one.
    #[error("{}: line {line}, column {column} ({name}): {value:?} is not a {expected}", path.display())]
    Number {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// 1-based column number.
        column: usize,
        /// The column's header name.
        name: String,
        /// The offending field.
        value: String,
        /// What was expected: `number` or `non-negative integer`.
        expected: &'static str,
    },
    /// A time window was asked for but no row has a `time_s` value.
    #[error(
        "{}: no row has a time_s value (the scene has no dt); pass --steps to give the window in timesteps",
        path.display()
    )]
    NoTime {
        /// The file.
        path: PathBuf,
    },
    /// The window bounds are reversed or not finite.
    #[error("bad window: {0}")]
    BadWindow(String),
    /// No row falls in the window.
    #[error("{}: no row in the window {window} (the file covers {covered}){hint}", path.display())]
    EmptyWindow {
        /// The file.
        path: PathBuf,
        /// The window asked for, e.g. `[500 s, end]`.
        window: String,
        /// What the file has, e.g. `timesteps 0..=100000, 0..=10 s`.
        covered: String,
        /// A suggestion (`; … pass --steps`), or empty.
        hint: String,
    },
    /// The column to plot is not in the file.
    #[error("{}: no column {column:?}; numeric columns are {available}", path.display())]
    NoColumn {
        /// The file.
        path: PathBuf,
        /// The column asked for.
        column: String,
        /// The numeric columns the file has, comma-separated.
        available: String,
    },
    /// Nothing finite to plot.
    #[error("{}: no finite {column} value to plot", path.display())]
    NothingToPlot {
        /// The file.
        path: PathBuf,
        /// The column.
        column: String,
    },
    /// The values cannot be put on an axis (too large, or too many decades for a log axis).
    #[error("{}: cannot plot {column}: {message}", path.display())]
    Range {
        /// The file.
        path: PathBuf,
        /// The column.
        column: String,
        /// What is out of range.
        message: String,
    },
    /// The image file name has no extension the plot knows.
    #[error("{}: unknown image type; use a .png or .svg file name", path.display())]
    ImageType {
        /// The output file.
        path: PathBuf,
    },
    /// The plotting library failed.
    #[error("{}: drawing the plot: {message}", path.display())]
    Draw {
        /// The output file.
        path: PathBuf,
        /// The library's message.
        message: String,
    },
}
