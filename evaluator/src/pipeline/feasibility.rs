//! Feasibility of a motion, decided before any simulation: the typed reasons a
//! motion cannot be turned into a balanced trajectory, mapped onto the shared
//! [`LethalReason`] that an evaluation reports.

use crate::evaluation::LethalReason;

/// Why a motion is infeasible, when, and the details for a human.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("infeasible at {time_s:.3} s ({reason:?}): {detail}")]
pub struct Infeasible {
    pub reason: LethalReason,
    pub time_s: f64,
    pub detail: String,
}

impl Infeasible {
    pub fn new(reason: LethalReason, time_s: f64, detail: impl Into<String>) -> Self {
        Infeasible {
            reason,
            time_s,
            detail: detail.into(),
        }
    }
}
