//! The comparison of a set of runs as numbers: for every run its measures
//! at the common evaluation count, for every algorithm their spread over
//! seeds, and for every pair of algorithms a Mann–Whitney U test with its
//! effect size and Holm's adjustment over its family (a measure's pairs; the
//! second objective at every threshold and pair together). What
//! `report.json` holds and `report.md` shows.

use std::collections::BTreeMap;

use serde::Serialize;

use super::CompareOptions;
use super::holm::holm;
use super::measures;
use super::runs::{ComparedRun, algorithm_order};
use super::stats::{Spread, UTest, mann_whitney};

/// Fractions of the way from the first objective's reference to the
/// weakest run's best first objective at which the second objective is
/// compared ("the chest speed at equal ball distance").
pub const ATTAINMENT_FRACTIONS: [f64; 4] = [0.25, 0.5, 0.75, 1.0];

/// One quantity measured in every run.
#[derive(Clone, Debug, Serialize)]
pub struct Measure {
    /// Its key in `RunEntry::values` (`hypervolume`, `best_ball_distance_m`).
    pub name: String,
    pub label: String,
    /// Whether larger values are better.
    pub larger_is_better: bool,
    /// For the second objective at a given first one: that first objective's value.
    pub threshold: Option<f64>,
    /// Its spread over the seeds of each algorithm, in the order of `Report::algorithms`.
    pub spread: Vec<Spread>,
}

/// One run of the comparison.
#[derive(Clone, Debug, Serialize)]
pub struct RunEntry {
    pub dir: String,
    pub algorithm: String,
    pub seed: u64,
    /// All its evaluations (the measures use the first `Report::common_evaluations`).
    pub evaluations: usize,
    /// Its value of every measure, by name.
    pub values: BTreeMap<String, f64>,
    /// An external run's CPU and wall seconds and its program, as it reports them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cpu_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub software: Option<String>,
}

/// A two-sided Mann–Whitney U test of one measure between two algorithms.
#[derive(Clone, Debug, Serialize)]
pub struct PairTest {
    pub measure: String,
    pub first: String,
    pub second: String,
    /// `None` where a sample is empty or undefined.
    pub test: Option<UTest>,
    /// The tests its p is Holm-adjusted with: the measure's name, or
    /// `thresholds` for the second objective at every threshold.
    pub family: String,
    /// Its p, Holm-adjusted over the defined tests of its family.
    pub p_holm: Option<f64>,
}

/// The whole comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub task: String,
    pub objectives: Vec<String>,
    /// The hypervolume's reference point (raw objective values).
    pub hypervolume_reference: Vec<f64>,
    pub fitness_formula: Option<String>,
    pub individuals_per_generation: usize,
    pub generations: usize,
    /// Every measure is taken over each run's first this many evaluations:
    /// the budget asked for, or else the least evaluation count of the runs.
    pub common_evaluations: usize,
    /// Whether the thresholds of the second objective were given (fixed
    /// before the runs) rather than taken from the runs.
    pub thresholds_fixed: bool,
    /// What IGD+ is measured against, for a task without a true front.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub igd_reference: Option<String>,
    /// Algorithms in the order of the spreads.
    pub algorithms: Vec<String>,
    pub runs: Vec<RunEntry>,
    pub measures: Vec<Measure>,
    pub tests: Vec<PairTest>,
}

/// The algorithms of `runs` in their canonical order (ga, moga, nsga2).
pub(super) fn algorithms(runs: &[ComparedRun]) -> Vec<String> {
    let mut names: Vec<String> = runs.iter().map(|r| r.algorithm().to_string()).collect();
    names.sort_by_key(|n| algorithm_order(n));
    names.dedup();
    names
}

/// A measure (without its spreads) and how to take it from a run.
type Definition = (Measure, Box<dyn Fn(&ComparedRun) -> f64>);

/// The measures' definitions (without spreads) for runs of this task, and
/// for a task without a true front what IGD+ is measured against.
fn definitions(
    runs: &[ComparedRun],
    upto: usize,
    thresholds: Option<&[f64]>,
) -> (Vec<Definition>, Option<String>) {
    let problem = &runs[0].description;
    let mut out: Vec<Definition> = Vec::new();
    let measure = |name: String, label: String, larger_is_better, threshold| Measure {
        name,
        label,
        larger_is_better,
        threshold,
        spread: Vec::new(),
    };
    if problem.has_hypervolume {
        out.push((
            measure("hypervolume".into(), "final hypervolume".into(), true, None),
            Box::new(move |r| measures::hypervolume(r, upto)),
        ));
    }
    let mut igd_reference = None;
    if let Some(front) = runs[0].task.true_front() {
        let front: Vec<Vec<f64>> = front.iter().map(|p| problem.costs(p)).collect();
        out.push((
            measure(
                "igd_plus".into(),
                format!(
                    "final IGD+ (against {} points of the true front)",
                    front.len()
                ),
                false,
                None,
            ),
            Box::new(move |r| measures::igd_plus(r, &front, upto)),
        ));
    } else if problem.has_hypervolume && problem.objectives.len() >= 2 {
        let union = measures::UnionFront::of(runs, upto);
        let text = format!(
            "the {} non-dominated points of the union of all runs' first {upto} evaluations, \
             every objective scaled to [0, 1] over that front's range",
            union.len()
        );
        out.push((
            measure(
                "igd_plus".into(),
                format!(
                    "final IGD+ (against the {} points of the union front)",
                    union.len()
                ),
                false,
                None,
            ),
            Box::new(move |r| union.igd_plus(r, upto)),
        ));
        igd_reference = Some(text);
    }
    if problem.fitness.is_some() {
        out.push((
            measure("best_fitness".into(), "best fitness".into(), true, None),
            Box::new(move |r| measures::best_fitness(r, upto)),
        ));
    }
    for (k, o) in problem.objectives.iter().enumerate() {
        let maximise = o.sense == hoap_tasks::Sense::Maximise;
        out.push((
            measure(
                format!("best_{}", o.name),
                format!("{} {}", if maximise { "largest" } else { "least" }, o.name),
                maximise,
                None,
            ),
            Box::new(move |r| measures::best_objective(r, k, upto)),
        ));
    }
    if problem.objectives.len() == 2 {
        let (first, second) = (&problem.objectives[0], &problem.objectives[1]);
        // The weakest run's best first objective: every run reaches each threshold.
        let weakest = runs
            .iter()
            .map(|r| measures::best_objective(r, 0, upto))
            .reduce(|a, b| match first.sense {
                hoap_tasks::Sense::Maximise => a.min(b),
                hoap_tasks::Sense::Minimise => a.max(b),
            })
            .unwrap_or(f64::NAN);
        let taken: Vec<f64>;
        let values = match thresholds {
            Some(given) => given,
            None => {
                taken = ATTAINMENT_FRACTIONS
                    .iter()
                    .map(|f| first.reference + f * (weakest - first.reference))
                    .collect();
                &taken
            }
        };
        // A run without a kick that far counts as the worst: given
        // thresholds need not be reached by every run.
        let unreached = match second.sense {
            hoap_tasks::Sense::Maximise => f64::NEG_INFINITY,
            hoap_tasks::Sense::Minimise => f64::INFINITY,
        };
        for (i, &t) in values.iter().enumerate() {
            let cmp = if first.sense == hoap_tasks::Sense::Maximise {
                ">="
            } else {
                "<="
            };
            out.push((
                measure(
                    format!("{}_at_{}_{}", second.name, first.name, i + 1),
                    format!("best {} at {} {cmp} {t:.4}", second.name, first.name),
                    second.sense == hoap_tasks::Sense::Maximise,
                    Some(t),
                ),
                Box::new(move |r| {
                    let v = measures::second_at_first(r, t, upto);
                    if v.is_nan() { unreached } else { v }
                }),
            ));
        }
    }
    (out, igd_reference)
}

/// Compares `runs` (checked by `load_runs`) as `options` say (the control
/// is the suite's); refused if a run has fewer evaluations than the budget.
pub fn compare(runs: &[ComparedRun], options: &CompareOptions) -> Result<Report, String> {
    let least = runs.iter().map(|r| r.rows.len()).min().unwrap_or(0);
    let upto = match options.budget {
        None => least,
        Some(budget) => {
            if let Some(short) = runs.iter().find(|r| r.rows.len() < budget) {
                return Err(format!(
                    "--budget {budget}: {} made only {} evaluations",
                    short.dir.display(),
                    short.rows.len()
                ));
            }
            budget
        }
    };
    if let Some(t) = options.thresholds.as_deref() {
        if runs[0].description.objectives.len() != 2 {
            return Err(format!(
                "--thresholds: {} has {} objectives; thresholds compare the second of two \
                 at values of the first",
                runs[0].description.name,
                runs[0].description.objectives.len()
            ));
        }
        if t.is_empty() {
            return Err("--thresholds: give at least one value".into());
        }
    }
    let algorithms = algorithms(runs);
    let problem = &runs[0].description;
    let mut entries: Vec<RunEntry> = runs
        .iter()
        .map(|r| RunEntry {
            dir: r.dir.display().to_string(),
            algorithm: r.algorithm().to_string(),
            seed: r.seed(),
            evaluations: r.rows.len(),
            values: BTreeMap::new(),
            cpu_s: r.cpu_s,
            wall_s: r.wall_s,
            software: r.software.clone(),
        })
        .collect();
    let mut measures_out = Vec::new();
    let mut tests = Vec::new();
    let (definitions, igd_reference) = definitions(runs, upto, options.thresholds.as_deref());
    for (mut measure, of) in definitions {
        for (entry, run) in entries.iter_mut().zip(runs) {
            entry.values.insert(measure.name.clone(), of(run));
        }
        let sample = |a: &str| -> Vec<f64> {
            entries
                .iter()
                .filter(|e| e.algorithm == a)
                .map(|e| e.values[&measure.name])
                .filter(|v| !v.is_nan())
                .collect()
        };
        measure.spread = algorithms.iter().map(|a| Spread::of(&sample(a))).collect();
        for (i, a) in algorithms.iter().enumerate() {
            for b in &algorithms[i + 1..] {
                tests.push(PairTest {
                    measure: measure.name.clone(),
                    first: a.clone(),
                    second: b.clone(),
                    test: mann_whitney(&sample(a), &sample(b)),
                    family: if measure.threshold.is_some() {
                        "thresholds".into()
                    } else {
                        measure.name.clone()
                    },
                    p_holm: None,
                });
            }
        }
        measures_out.push(measure);
    }
    adjust_by_family(&mut tests);
    entries.sort_by_key(|e| (algorithms.iter().position(|a| *a == e.algorithm), e.seed));
    let (individuals_per_generation, generations) = runs[0].budget();
    Ok(Report {
        task: problem.name.clone(),
        objectives: problem.objectives.iter().map(|o| o.name.clone()).collect(),
        hypervolume_reference: problem.objectives.iter().map(|o| o.reference).collect(),
        fitness_formula: problem.fitness.as_ref().map(|f| f.formula.clone()),
        individuals_per_generation,
        generations,
        common_evaluations: upto,
        thresholds_fixed: options.thresholds.is_some(),
        igd_reference,
        algorithms,
        runs: entries,
        measures: measures_out,
        tests,
    })
}

/// Sets every test's Holm-adjusted p over the defined tests of its family.
fn adjust_by_family(tests: &mut [PairTest]) {
    let mut families: Vec<String> = tests.iter().map(|t| t.family.clone()).collect();
    families.sort();
    families.dedup();
    for family in families {
        let members: Vec<usize> = (0..tests.len())
            .filter(|&i| tests[i].family == family && tests[i].test.is_some())
            .collect();
        let p: Vec<f64> = members
            .iter()
            .filter_map(|&i| tests[i].test.as_ref().map(|t| t.p))
            .collect();
        for (&i, q) in members.iter().zip(holm(&p)) {
            tests[i].p_holm = Some(q);
        }
    }
}
