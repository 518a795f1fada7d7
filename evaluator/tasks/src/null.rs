//! The null task: returns at once (or after a fixed busy-wait, or a sleep),
//! so that the cost of dispatch alone can be measured: a busy-wait stands for
//! an evaluation's CPU, a sleep for an evaluator that costs no CPU (to see
//! how many evaluators one coordinator can serve).

use serde::{Deserialize, Serialize};

use super::{Objective, Sense, TaskDescription};
use hoap_evaluation::Evaluation;

pub(crate) const OBJECTIVES: &[Objective] = &[Objective {
    name: "sum",
    sense: Sense::Minimise,
}];

/// A task that does no work but an optional busy-wait of `spin_us`
/// microseconds, then an optional sleep of `sleep_us`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NullTask {
    pub genes: usize,
    pub spin_us: u64,
    pub sleep_us: u64,
}

impl NullTask {
    pub fn gene_count(&self) -> usize {
        self.genes
    }

    /// One objective, no hypervolume, no fitness, nothing to report.
    pub fn describe(&self) -> TaskDescription {
        TaskDescription {
            name: "null".into(),
            gene_count: self.genes,
            gene_names: (1..=self.genes).map(|i| format!("g{i}")).collect(),
            objectives: TaskDescription::objectives(OBJECTIVES, &[0.0]),
            has_hypervolume: false,
            fitness: None,
            headlines: Vec::new(),
            metrics: Vec::new(),
            robot_values: Vec::new(),
            robot_count: 0,
        }
    }

    pub fn evaluate(&self, genes: &[f64]) -> Evaluation {
        if self.spin_us > 0 {
            let start = std::time::Instant::now();
            while start.elapsed().as_micros() < u128::from(self.spin_us) {
                std::hint::spin_loop();
            }
        }
        if self.sleep_us > 0 {
            std::thread::sleep(std::time::Duration::from_micros(self.sleep_us));
        }
        Evaluation::ok(vec![genes.iter().sum()])
    }
}
