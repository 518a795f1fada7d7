//! Why a motion task could not be built: its base motion file, or its settings.

use hoap_pipeline::{Infeasible, MotionError};

/// A task that cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The base motion file is unreadable or malformed.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// The group file is unreadable or malformed.
    #[error(transparent)]
    Group(#[from] crate::group::GroupError),
    /// The base motion is well-formed but the pipeline rejects it.
    #[error(
        "{source_name}: the base motion is infeasible at t = {time_s:.3} s: {reason:?}: {detail}"
    )]
    Infeasible {
        source_name: String,
        reason: crate::LethalReason,
        time_s: f64,
        detail: String,
    },
    /// The base motion does not have the shape the task needs.
    #[error("{source_name}: {message}")]
    BadBase {
        source_name: String,
        message: String,
    },
    /// A scene, servo or fall setting is impossible.
    #[error("impossible task settings: {0}")]
    Settings(String),
}

impl TaskError {
    /// A base motion that the pipeline rejects.
    pub fn infeasible(source_name: &str, e: Infeasible) -> Self {
        TaskError::Infeasible {
            source_name: source_name.to_string(),
            reason: e.reason,
            time_s: e.time_s,
            detail: e.detail,
        }
    }
}
