//! How a task presents itself to a search: its objectives (names, senses and
//! the hypervolume's reference point), whether it has a scalar fitness, and
//! the few headline quantities that progress, records and plots report. The
//! coordinator reads a task only through a [`TaskDescription`] (and
//! `TaskSpec::motion_of` for motion files), so it names no task.

use serde::{Deserialize, Serialize};

use hoap_evaluation::{Evaluation, Metrics};

use crate::Objective;

/// Whether an objective is to be minimised or maximised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sense {
    Minimise,
    Maximise,
}

/// One objective of a task, in the order of `Evaluation::objectives`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectiveSpec {
    pub name: String,
    pub sense: Sense,
    /// Raw value of the hypervolume's reference point: the worst value still counted.
    pub reference: f64,
}

/// Which of two values is the better, for a headline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Better {
    Larger,
    Smaller,
}

impl Better {
    /// Whether `a` is strictly better than `b`.
    pub fn is_better(self, a: f64, b: f64) -> bool {
        match self {
            Better::Larger => a > b,
            Better::Smaller => a < b,
        }
    }

    /// The better of `a` and `b`.
    pub fn pick(self, a: f64, b: f64) -> f64 {
        match self {
            Better::Larger => a.max(b),
            Better::Smaller => a.min(b),
        }
    }
}

/// Where a headline's value is read from in an [`Evaluation`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Quantity {
    /// `Evaluation::objectives[i]`.
    Objective(usize),
    /// `Evaluation::metrics.values()[i]` (the order of [`Metrics::NAMES`]).
    Metric(usize),
}

impl Quantity {
    /// The metric called `name` (one of [`Metrics::NAMES`]).
    ///
    /// ```
    /// use hoap_tasks::Quantity;
    /// assert_eq!(Quantity::metric("ball_distance_m"), Quantity::Metric(1));
    /// ```
    pub fn metric(name: &str) -> Quantity {
        let i = Metrics::NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap_or_else(|| panic!("{name} is not a metric"));
        Quantity::Metric(i)
    }

    /// Its value in `evaluation` (NaN where the evaluation has none).
    pub fn of(self, evaluation: &Evaluation) -> f64 {
        match self {
            Quantity::Objective(i) => evaluation.objectives.get(i).copied().unwrap_or(f64::NAN),
            Quantity::Metric(i) => evaluation.metrics.values()[i],
        }
    }
}

/// A quantity reported per island and generation: the best value over the
/// feasible members of a population.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Headline {
    /// Its column in generations.csv and its key in summaries (`best_ball_distance_m`).
    pub column: String,
    /// The key of the best individual's value in the run summary (`ball_distance_m`).
    pub key: String,
    /// How plots and progress label it (`ball distance r [m]`).
    pub label: String,
    pub quantity: Quantity,
    pub better: Better,
}

/// Everything the search side knows of a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskDescription {
    /// The task's short name (for file names and titles).
    pub name: String,
    /// Genes of a genome; every gene lies in [0, 1].
    pub gene_count: usize,
    /// A name per gene, for every file that lists genes (`k2.ankle_x`).
    pub gene_names: Vec<String>,
    pub objectives: Vec<ObjectiveSpec>,
    /// Whether the objectives' reference point defines a meaningful hypervolume.
    pub has_hypervolume: bool,
    /// The formula of the scalar fitness in `Metrics::fitness`, if the task has one.
    pub fitness: Option<String>,
    /// What progress, generations.csv and the plots report, the first one foremost.
    pub headlines: Vec<Headline>,
    /// The metrics ([`Metrics::NAMES`]) the task measures, in that order;
    /// the others are always 0 for it and are left out of its records.
    pub metrics: Vec<String>,
}

impl TaskDescription {
    /// The metrics of [`Metrics::NAMES`] but those in `unmeasured`.
    pub(crate) fn metrics_but(unmeasured: &[&str]) -> Vec<String> {
        Metrics::NAMES
            .iter()
            .filter(|n| !unmeasured.contains(n))
            .map(|n| n.to_string())
            .collect()
    }

    /// The values of [`TaskDescription::metrics`] in `evaluation`, in that order.
    pub fn measured(&self, evaluation: &Evaluation) -> Vec<f64> {
        let values = evaluation.metrics.values();
        self.metrics
            .iter()
            .filter_map(|name| Metrics::NAMES.iter().position(|n| n == name))
            .map(|i| values[i])
            .collect()
    }

    /// A task's declared objectives with the hypervolume reference of each.
    pub(crate) fn objectives(declared: &[Objective], references: &[f64]) -> Vec<ObjectiveSpec> {
        assert_eq!(
            declared.len(),
            references.len(),
            "one reference per objective"
        );
        declared
            .iter()
            .zip(references)
            .map(|(o, &reference)| ObjectiveSpec {
                name: o.name.to_string(),
                sense: o.sense,
                reference,
            })
            .collect()
    }
}

impl Headline {
    /// A headline read from metric `metric`, reported as `<prefix>_<metric>`.
    pub(crate) fn metric(prefix: &str, metric: &str, label: &str, better: Better) -> Headline {
        Headline {
            column: format!("{prefix}_{metric}"),
            key: metric.to_string(),
            label: label.to_string(),
            quantity: Quantity::metric(metric),
            better,
        }
    }
}
