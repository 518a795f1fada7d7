//! The sit task (placeholder until the simulation lands: every genome is an error).

use serde::{Deserialize, Serialize};

use super::{Objective, Sense};
use crate::evaluation::{ErrorKind, Evaluation, Status};

pub const OBJECTIVES: &[Objective] = &[Objective {
    name: "placeholder",
    sense: Sense::Maximise,
}];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SitTask {}

impl SitTask {
    pub fn gene_count(&self) -> usize {
        0
    }

    pub fn seed_genome(&self) -> Option<Vec<f64>> {
        None
    }

    pub fn evaluate(&self, _genes: &[f64]) -> Evaluation {
        Evaluation::rejected(Status::Error(ErrorKind::Failed), OBJECTIVES.len())
    }
}
