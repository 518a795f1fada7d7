//! Runs: configuration, checkpoints, the run directory, plots and progress;
//! observers of the search core, and the driver loop that feeds them.

pub mod checkpoint;
pub mod config;
pub mod driver;
pub mod observer;
pub mod outputs;
pub mod plots;
pub mod progress;
pub mod record;
pub mod session;

use std::path::PathBuf;

/// Why a run could not go on.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Backend(#[from] crate::backend::BackendError),
    #[error(transparent)]
    Checkpoint(#[from] checkpoint::CheckpointError),
    #[error("{path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Output(String),
}
