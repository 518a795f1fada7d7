//! The problem as the search sees it: a genome length (every gene in [0, 1]),
//! objectives with senses and reference values, feasibility and the scalar
//! fitness, built from a task's `TaskDescription`. Evaluated genomes become
//! [`Individual`]s carrying their objectives in the *cost frame*.
//!
//! The cost frame: every objective is turned into a cost to minimise,
//! `cost = raw - reference` for a minimised objective and
//! `cost = reference - raw` for a maximised one. Pareto dominance is unchanged
//! by this shift, the normalised objective space of MOGA's sharing too, and the
//! hypervolume reference point is the origin. The references are the task's
//! (its `TaskDescription`): for the kick the chest speed's is `V_limit`, so
//! its cost is `-(V_limit - V_max)`, the paper's "maximise V_limit - V_max".
//!
//! Infeasible individuals (lethal, fallen, failed) get a [`Violation`]; see
//! `dominance.rs` for how it orders them.

use hoap_evaluation::{Evaluation, LethalReason, Status};
use hoap_tasks::{Fitness, Headline, ObjectiveSpec, TaskDescription};
use serde::{Deserialize, Serialize};

/// Why a [`Problem`] cannot be built from a task's description.
#[derive(Debug, thiserror::Error)]
pub enum ProblemError {
    #[error("task {task}: {message}")]
    Unsupported { task: String, message: String },
}

/// A search problem: bounds, objectives and how to read an evaluation; the
/// task's description as the search uses it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Problem {
    pub task: String,
    pub gene_count: usize,
    pub objectives: Vec<ObjectiveSpec>,
    /// The scalar fitness (its formula, and the metric that holds it), if
    /// the task has one: only then can `ga` run.
    pub fitness: Option<Fitness>,
    /// What progress, records and plots report per island.
    pub headlines: Vec<Headline>,
    /// Whether the reference values define a meaningful hypervolume.
    pub has_hypervolume: bool,
}

impl Problem {
    /// The problem a task describes.
    pub fn new(task: TaskDescription) -> Result<Self, ProblemError> {
        let unsupported = |message: &str| ProblemError::Unsupported {
            task: task.name.clone(),
            message: message.to_string(),
        };
        if task.gene_names.len() != task.gene_count {
            return Err(unsupported(&format!(
                "it names {} genes of {}",
                task.gene_names.len(),
                task.gene_count
            )));
        }
        if task.objectives.is_empty() {
            return Err(unsupported("it declares no objectives"));
        }
        if let Some(o) = task.objectives.iter().find(|o| !o.reference.is_finite()) {
            return Err(unsupported(&format!(
                "the reference of objective {} is not finite",
                o.name
            )));
        }
        Ok(Problem {
            task: task.name,
            gene_count: task.gene_count,
            objectives: task.objectives,
            fitness: task.fitness,
            headlines: task.headlines,
            has_hypervolume: task.has_hypervolume,
        })
    }

    /// Whether the task has a scalar fitness.
    pub fn has_scalar_fitness(&self) -> bool {
        self.fitness.is_some()
    }

    /// Number of objectives.
    pub fn objective_count(&self) -> usize {
        self.objectives.len()
    }

    /// Raw objectives to costs (see the module doc).
    pub fn costs(&self, raw: &[f64]) -> Vec<f64> {
        self.objectives
            .iter()
            .enumerate()
            .map(|(i, o)| o.cost(raw.get(i).copied().unwrap_or(f64::NAN)))
            .collect()
    }

    /// Turns an evaluation into an individual.
    pub fn individual(&self, genes: Vec<f64>, evaluation: Evaluation) -> Individual {
        let mut violation = Violation::of_evaluation(&evaluation);
        let mut costs = self.costs(&evaluation.objectives);
        // A "feasible" evaluation without a finite value for every objective
        // is an evaluation error.
        if !violation.is_violated() && costs.iter().any(|c| !c.is_finite()) {
            violation = Violation {
                class: ViolationClass::Error,
                amount: 0.0,
            };
        }
        // Costs of infeasible individuals carry no information: zeroed, and
        // never compared across the feasibility boundary (constraint domination).
        if violation.is_violated() {
            costs.fill(0.0);
        }
        let fitness = self.fitness.as_ref().map_or(0.0, |f| f.of(&evaluation));
        Individual {
            genes,
            evaluation,
            costs,
            violation,
            fitness,
        }
    }
}

/// The depth at which two robots' meeting boxes count as one limit over
/// (see [`Violation`]) [m].
pub(crate) const COLLISION_DEPTH_SCALE_M: f64 = 0.01;

/// How bad an infeasible individual is, as a class and an amount within it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ViolationClass {
    /// Feasible: no violation.
    None,
    /// Fell during the simulation.
    Fell,
    /// Rejected before simulation (lethal gene).
    Lethal,
    /// The evaluation failed.
    Error,
}

/// Constraint violation: ordered by class (none < fell < lethal < error),
/// then by amount (smaller is less violation). For a fall the amount is
/// `-at_s`: the later the fall, the smaller the violation. A lethal reason
/// that carries a value over a limit (a joint's planned speed or torque) is
/// graded by how far over it goes: `-1 / (1 + excess)`, with `excess` the
/// value over the limit as a share of the limit, in (-1, 0): just over
/// is least violation, and any such motion, which passed every other check
/// of the pipeline, less than one lethal for another reason (amount 0).
/// Robots of a group that would touch (`RobotsCollide`, whose limit is 0)
/// are graded the same way by how deep their boxes meet, the excess being
/// the depth over 1 cm (`COLLISION_DEPTH_SCALE_M`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    pub class: ViolationClass,
    pub amount: f64,
}

impl Violation {
    pub fn of(status: &Status) -> Self {
        match *status {
            Status::Ok => Violation {
                class: ViolationClass::None,
                amount: 0.0,
            },
            Status::Fell { at_s } => Violation {
                class: ViolationClass::Fell,
                amount: if at_s.is_finite() { -at_s } else { 0.0 },
            },
            Status::Lethal(_) => Violation {
                class: ViolationClass::Lethal,
                amount: 0.0,
            },
            Status::Error(_) => Violation {
                class: ViolationClass::Error,
                amount: 0.0,
            },
        }
    }

    /// [`Violation::of`] the evaluation's status, graded by its lethal
    /// detail where that has a value over a limit.
    pub fn of_evaluation(e: &Evaluation) -> Self {
        let mut v = Violation::of(&e.status);
        if let (Status::Lethal(LethalReason::RobotsCollide), Some(d)) = (e.status, e.lethal) {
            let excess = d.value / COLLISION_DEPTH_SCALE_M;
            if excess.is_finite() && excess > 0.0 {
                v.amount = -1.0 / (1.0 + excess);
            }
        } else if let (Status::Lethal(_), Some(d)) = (e.status, e.lethal) {
            let excess = d.value / d.limit - 1.0;
            if d.limit > 0.0 && excess.is_finite() && excess > 0.0 {
                v.amount = -1.0 / (1.0 + excess);
            }
        }
        v
    }

    pub fn is_violated(&self) -> bool {
        self.class != ViolationClass::None
    }

    /// Total order: class first, then amount.
    pub fn compare(&self, other: &Violation) -> std::cmp::Ordering {
        self.class
            .cmp(&other.class)
            .then(self.amount.total_cmp(&other.amount))
    }
}

/// An evaluated genome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    pub genes: Vec<f64>,
    pub evaluation: Evaluation,
    /// Objectives in the cost frame (minimise; 0 for infeasible individuals).
    pub costs: Vec<f64>,
    pub violation: Violation,
    /// The task's scalar fitness (0 for a task without one, and where the
    /// evaluation measured none).
    pub fitness: f64,
}

impl Individual {
    pub fn is_feasible(&self) -> bool {
        !self.violation.is_violated()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hoap_tasks::{Zdt, ZdtTask};

    #[test]
    fn zdt_costs_are_shifted_by_the_reference() {
        let task = ZdtTask {
            problem: Zdt::Zdt1,
            genes: 30,
        };
        let p = Problem::new(task.describe()).unwrap();
        assert_eq!(p.gene_count, 30);
        assert_eq!(p.costs(&[0.25, 0.5]), vec![-0.75, -0.5]);
        assert!(!p.has_scalar_fitness());
        let short = Evaluation {
            objectives: vec![0.5],
            ..Evaluation::rejected(Status::Ok, 1)
        };
        let ind = p.individual(vec![0.5; 30], short);
        assert_eq!(ind.violation.class, ViolationClass::Error);
        assert_eq!(ind.costs, vec![0.0, 0.0]);
    }

    #[test]
    fn later_fall_is_less_violation_and_lethal_is_worse() {
        let early = Violation::of(&Status::Fell { at_s: 1.0 });
        let late = Violation::of(&Status::Fell { at_s: 3.0 });
        let lethal = Violation::of(&Status::Lethal(hoap_evaluation::LethalReason::JointLimit));
        let ok = Violation::of(&Status::Ok);
        use std::cmp::Ordering::Less;
        assert_eq!(ok.compare(&late), Less);
        assert_eq!(late.compare(&early), Less);
        assert_eq!(early.compare(&lethal), Less);
    }

    /// Over a joint limit, just over is less violation than far over, and
    /// both less than a lethal without a graded value.
    #[test]
    fn a_lethal_over_a_limit_is_graded_by_how_far_over() {
        use hoap_evaluation::{LethalDetail, LethalReason};
        let over = |value: f64| {
            let e = Evaluation {
                lethal: Some(LethalDetail {
                    joint: Some(2),
                    at_s: Some(1.6),
                    value,
                    limit: 4.5,
                    robots: None,
                }),
                ..Evaluation::rejected(Status::Lethal(LethalReason::JointSpeed), 2)
            };
            Violation::of_evaluation(&e)
        };
        let other = Violation::of_evaluation(&Evaluation::rejected(
            Status::Lethal(LethalReason::IkUnreachable),
            2,
        ));
        use std::cmp::Ordering::Less;
        assert_eq!(over(4.6).compare(&over(20.6)), Less);
        assert_eq!(over(20.6).compare(&other), Less);
        assert_eq!(over(20.6).class, ViolationClass::Lethal);
        assert!(over(4.6).amount > -1.0 && over(20.6).amount < 0.0);
        let fell = Violation::of(&Status::Fell { at_s: 0.5 });
        assert_eq!(fell.compare(&over(4.6)), Less);
    }

    #[test]
    fn robots_that_would_touch_are_graded_by_how_deep_they_meet() {
        use hoap_evaluation::{LethalDetail, LethalReason};
        let meet = |depth_m: f64| {
            let e = Evaluation {
                lethal: Some(LethalDetail {
                    joint: None,
                    at_s: Some(0.6),
                    value: depth_m,
                    limit: 0.0,
                    robots: Some([0, 1]),
                }),
                ..Evaluation::rejected(Status::Lethal(LethalReason::RobotsCollide), 2)
            };
            Violation::of_evaluation(&e)
        };
        let other = Violation::of_evaluation(&Evaluation::rejected(
            Status::Lethal(LethalReason::IkUnreachable),
            2,
        ));
        use std::cmp::Ordering::Less;
        assert_eq!(meet(0.001).compare(&meet(0.03)), Less, "shallower is less");
        assert_eq!(meet(0.03).compare(&other), Less);
        assert_eq!(meet(0.03).class, ViolationClass::Lethal);
        // One scale deep is half-way: -1 / (1 + 1).
        assert_eq!(meet(COLLISION_DEPTH_SCALE_M).amount, -0.5);
    }
}
