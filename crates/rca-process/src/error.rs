//! Errors of the pipeline, each naming the file and the frame or particle.

use std::path::PathBuf;

/// An error that stops a run. Rows already written stay written.
#[derive(Debug, thiserror::Error)]
pub enum ProcessError {
    /// Reading or parsing a dump.
    #[error(transparent)]
    Dump(#[from] rca_dump::DumpError),
    /// The scene file.
    #[error(transparent)]
    Scene(#[from] rca_scene::SceneError),
    /// Inputs that cannot be found or do not fit together.
    #[error("{0}")]
    Input(String),
    /// A frame whose content is inconsistent (unknown ids, unknown types, bad geometry…).
    #[error("{}: timestep {timestep}: {msg}", path.display())]
    Frame {
        /// The dump the problem was found in.
        path: PathBuf,
        /// The frame's timestep.
        timestep: u64,
        /// What is wrong, with particle ids.
        msg: String,
    },
    /// Writing an output file other than the CSV.
    #[error("{}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// Writing the CSV.
    #[error("writing output: {0}")]
    Output(#[source] std::io::Error),
}
