//! Errors of a DEM run, each with the file or value it is about.

use std::path::PathBuf;

/// Why a run could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum DemError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The input directory is incomplete or inconsistent.
    #[error("{0}")]
    Input(String),
    /// The material description is out of range.
    #[error("materials: {0}")]
    Material(#[from] crate::contact::MaterialError),
    /// A checkpoint cannot be read or does not belong to this run.
    #[error("{}: {why}", path.display())]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// An option is out of range.
    #[error("option {0}")]
    Option(String),
    /// Another run holds the output directory's lock.
    #[error(
        "{}: another rca dem run is writing into this directory now (it holds this file's lock); wait for it to end or stop it, or choose another --out",
        path.display()
    )]
    Busy {
        /// The lock file.
        path: PathBuf,
    },
}

impl DemError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> DemError {
        let path = path.into();
        move |source| DemError::Io { path, source }
    }
}
