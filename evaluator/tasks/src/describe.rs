//! How a task presents itself to a search: its objectives (names, senses and
//! the hypervolume's reference point), whether it has a scalar fitness, and
//! the few headline quantities that progress, records and plots report. The
//! coordinator reads a task only through a [`TaskDescription`] (and
//! `TaskSpec::motion_of` for motion files), so it names no task.

use serde::{Deserialize, Serialize};

use hoap_evaluation::Evaluation;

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

impl ObjectiveSpec {
    /// The raw value `raw` as a cost to minimise, 0 at the reference and
    /// negative where better: what the search ranks by and the hypervolume
    /// measures (its reference point is the origin).
    pub fn cost(&self, raw: f64) -> f64 {
        match self.sense {
            Sense::Minimise => raw - self.reference,
            Sense::Maximise => self.reference - raw,
        }
    }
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

/// One number a task measures besides its objectives (or per robot), named
/// as the objectives are: the task's description lists them in the order of
/// `Evaluation::metrics` (or of each robot's values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricSpec {
    /// Its column in the run's files (`max_tilt_rad`): a name with its unit.
    pub name: String,
    /// Its unit (`rad`, `m/s`; empty for a pure number).
    pub unit: String,
    /// Which way is better, where one is.
    pub better: Option<Better>,
    /// One line on what it is.
    pub about: String,
}

impl MetricSpec {
    pub(crate) fn new(name: &str, unit: &str, better: Option<Better>, about: &str) -> MetricSpec {
        MetricSpec {
            name: name.into(),
            unit: unit.into(),
            better,
            about: about.into(),
        }
    }
}

/// A task's scalar fitness: its formula, and the metric that holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fitness {
    pub formula: String,
    /// Index into `Evaluation::metrics`.
    pub metric: usize,
}

impl Fitness {
    /// The fitness of `evaluation`: 0 where it measured none (a lethal
    /// genome, a failed evaluation).
    pub fn of(&self, evaluation: &Evaluation) -> f64 {
        evaluation.metrics.get(self.metric).copied().unwrap_or(0.0)
    }
}

/// Where a headline's value is read from in an [`Evaluation`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Quantity {
    /// `Evaluation::objectives[i]`.
    Objective(usize),
    /// `Evaluation::metrics[i]` (the order of [`TaskDescription::metrics`]).
    Metric(usize),
}

impl Quantity {
    /// Its value in `evaluation` (NaN where the evaluation has none).
    pub fn of(self, evaluation: &Evaluation) -> f64 {
        let (values, i) = match self {
            Quantity::Objective(i) => (&evaluation.objectives, i),
            Quantity::Metric(i) => (&evaluation.metrics, i),
        };
        values.get(i).copied().unwrap_or(f64::NAN)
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
    /// The scalar fitness, if the task has one.
    pub fitness: Option<Fitness>,
    /// What progress, generations.csv and the plots report, the first one foremost.
    pub headlines: Vec<Headline>,
    /// What the task measures besides its objectives, in the order of
    /// `Evaluation::metrics`; no name repeats an objective's.
    pub metrics: Vec<MetricSpec>,
    /// What the task reports per robot of its scene, in the order of each
    /// robot's values in `Evaluation::robots`.
    pub robot_values: Vec<MetricSpec>,
    /// How many robots a genome is scored on, each with `robot_values` (0:
    /// the nominal robot alone, which reports none).
    #[serde(default)]
    pub robot_count: usize,
}

impl TaskDescription {
    /// The value called `name` in `evaluation`: an objective or a metric
    /// (NaN where the evaluation has none; `None` for no such name).
    ///
    /// ```
    /// use hoap_tasks::{Zdt, ZdtTask};
    /// let zdt = ZdtTask { problem: Zdt::Zdt1, genes: 30 };
    /// let d = zdt.describe();
    /// let e = zdt.evaluate(&vec![0.0; 30]);
    /// assert_eq!(d.value(&e, "f1"), Some(0.0));
    /// assert_eq!(d.value(&e, "no such thing"), None);
    /// ```
    pub fn value(&self, evaluation: &Evaluation, name: &str) -> Option<f64> {
        self.quantity(name).map(|q| q.of(evaluation))
    }

    /// Where the value called `name` lies: an objective or a metric.
    pub fn quantity(&self, name: &str) -> Option<Quantity> {
        if let Some(i) = self.objectives.iter().position(|o| o.name == name) {
            return Some(Quantity::Objective(i));
        }
        self.metrics
            .iter()
            .position(|m| m.name == name)
            .map(Quantity::Metric)
    }

    /// Raw objectives (in the order of `Evaluation::objectives`; a missing
    /// one is NaN) as costs ([`ObjectiveSpec::cost`]).
    pub fn costs(&self, raw: &[f64]) -> Vec<f64> {
        self.objectives
            .iter()
            .enumerate()
            .map(|(i, o)| o.cost(raw.get(i).copied().unwrap_or(f64::NAN)))
            .collect()
    }

    /// The scalar fitness of `evaluation` (0 where it has none: a lethal
    /// genome or a failed evaluation); `None` for a task without one.
    pub fn fitness_of(&self, evaluation: &Evaluation) -> Option<f64> {
        self.fitness.as_ref().map(|f| f.of(evaluation))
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
    /// A headline read from `quantity` called `name`, reported as `<prefix>_<name>`.
    pub(crate) fn of(
        prefix: &str,
        name: &str,
        quantity: Quantity,
        label: &str,
        better: Better,
    ) -> Headline {
        Headline {
            column: format!("{prefix}_{name}"),
            key: name.to_string(),
            label: label.to_string(),
            quantity,
            better,
        }
    }
}
