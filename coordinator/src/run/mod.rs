//! Runs: configuration, checkpoints, the run directory, plots and progress;
//! observers of the search core, and the driver loop that feeds them.

pub mod checkpoint;
pub(crate) mod config;
pub(crate) mod driver;
pub(crate) mod evaluations;
pub(crate) mod history;
pub(crate) mod lock;
pub(crate) mod observer;
pub(crate) mod outputs;
pub(crate) mod plots;
pub(crate) mod progress;
pub(crate) mod record;
pub mod session;

pub use config::{BackendKind, ConfigSource, RunConfig, limits};
pub use lock::{LOCK_FILE, LockError};
pub use observer::Outcome;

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
