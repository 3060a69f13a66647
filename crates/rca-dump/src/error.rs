//! Errors with the file, line and frame they come from.

use std::path::PathBuf;

/// An error reading or parsing a dump. Every variant names the file; parse errors name the
/// 1-based line, and frame-level errors the timestep.
#[derive(Debug, thiserror::Error)]
pub enum DumpError {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// File being read.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A line does not have the expected form.
    #[error("{}:{line}: {msg}", path.display())]
    Syntax {
        /// File being read.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was expected and what was found.
        msg: String,
    },
    /// A frame ends before the number of rows its header announces (a file still being
    /// written, or cut short).
    #[error(
        "{}:{line}: frame at timestep {timestep} is truncated: header announces {expected} rows, found {found}",
        path.display()
    )]
    Truncated {
        /// File being read.
        path: PathBuf,
        /// Line of the frame's `ITEM: TIMESTEP`.
        line: usize,
        /// Timestep of the frame.
        timestep: u64,
        /// Rows announced by the header.
        expected: usize,
        /// Complete rows present.
        found: usize,
    },
    /// The data ends inside a frame header.
    #[error("{}:{line}: the file ends inside a frame header (expected {expected})", path.display())]
    TruncatedHeader {
        /// File being read.
        path: PathBuf,
        /// Line where more was expected.
        line: usize,
        /// What was expected.
        expected: String,
    },
    /// Frame-level inconsistency (duplicate ids, frames out of order, …).
    #[error("{}: timestep {timestep}: {msg}", path.display())]
    Frame {
        /// File being read.
        path: PathBuf,
        /// Timestep of the frame.
        timestep: u64,
        /// What is wrong.
        msg: String,
    },
}

impl DumpError {
    pub(crate) fn syntax(path: &std::path::Path, line: usize, msg: impl Into<String>) -> Self {
        DumpError::Syntax {
            path: path.to_path_buf(),
            line,
            msg: msg.into(),
        }
    }

    /// True when the data simply stops early ([`DumpError::Truncated`] or
    /// [`DumpError::TruncatedHeader`]), as in a file still being written.
    pub fn is_truncated(&self) -> bool {
        matches!(
            self,
            DumpError::Truncated { .. } | DumpError::TruncatedHeader { .. }
        )
    }
}
