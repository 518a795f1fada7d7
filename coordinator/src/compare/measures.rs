//! What a comparison measures in one run, from its evaluations alone: the
//! best individual so far per generation, the whole-run archive's
//! hypervolume after any number of evaluations, IGD+ against the task's
//! true front, the best value of each objective and the best second
//! objective at a given first one.
//! Every measure takes the run's first `upto` evaluations, so that runs are
//! compared at equal evaluation counts.

use crate::figures::best_per_generation;
use hoap_indicators::hypervolume_of_costs;
use hoap_tasks::Sense;

use super::runs::ComparedRun;

/// The best individual so far at the end of a generation.
#[derive(Clone, Debug, PartialEq)]
pub struct GenerationBest {
    pub generation: usize,
    /// Its scalar fitness (NaN for tasks without one).
    pub fitness: f64,
    /// For tasks with a fitness, the best individual's objectives; without
    /// one, the best value of each objective so far.
    pub objectives: Vec<f64>,
}

/// Whether an evaluation counts: it stood and has every objective.
fn feasible(row: &crate::figures::EvaluationRow) -> bool {
    row.ok && row.objectives.iter().all(|v| v.is_finite())
}

/// The better of two raw values of an objective of sense `sense`.
fn better(sense: Sense, a: f64, b: f64) -> f64 {
    match sense {
        Sense::Maximise => a.max(b),
        Sense::Minimise => a.min(b),
    }
}

/// Whether `a` is at least as good as `b` for an objective of sense `sense`.
fn at_least_as_good(sense: Sense, a: f64, b: f64) -> bool {
    match sense {
        Sense::Maximise => a >= b,
        Sense::Minimise => a <= b,
    }
}

/// The best individual so far at the end of every generation.
pub fn best_per_generation_of(run: &ComparedRun) -> Vec<GenerationBest> {
    if run.description.fitness.is_some() {
        return best_per_generation(&run.rows)
            .into_iter()
            .map(|(generation, i)| GenerationBest {
                generation,
                fitness: run.rows[i].fitness,
                objectives: run.rows[i].objectives.clone(),
            })
            .collect();
    }
    let mut out = Vec::new();
    let mut best: Option<Vec<f64>> = None;
    let last = run.rows.iter().map(|r| r.generation).max().unwrap_or(0);
    let mut rows = run.rows.iter().peekable();
    for generation in 0..=last {
        while let Some(row) = rows.next_if(|r| r.generation <= generation) {
            if !feasible(row) {
                continue;
            }
            best = Some(match best {
                None => row.objectives.clone(),
                Some(b) => b
                    .iter()
                    .zip(&row.objectives)
                    .zip(&run.description.objectives)
                    .map(|((&b, &v), o)| better(o.sense, b, v))
                    .collect(),
            });
        }
        if let Some(b) = &best {
            out.push(GenerationBest {
                generation,
                fitness: f64::NAN,
                objectives: b.clone(),
            });
        }
    }
    out
}

/// Hypervolume (the task's reference point) of all feasible evaluations
/// among the first `upto`.
pub fn hypervolume(run: &ComparedRun, upto: usize) -> f64 {
    let costs: Vec<Vec<f64>> = run
        .rows
        .iter()
        .take(upto)
        .filter(|r| feasible(r))
        .map(|r| run.description.costs(&r.objectives))
        .collect();
    hypervolume_of_costs(costs.iter().map(|c| c.as_slice()))
}

/// IGD+ of all feasible evaluations among the first `upto` against
/// `front` (the true front in the cost frame); NaN if none stood.
pub(super) fn igd_plus(run: &ComparedRun, front: &[Vec<f64>], upto: usize) -> f64 {
    let costs: Vec<Vec<f64>> = run
        .rows
        .iter()
        .take(upto)
        .filter(|r| feasible(r))
        .map(|r| run.description.costs(&r.objectives))
        .collect();
    super::igd::igd_plus(&costs, front)
}

/// The best scalar fitness among the first `upto` evaluations (0 if none stood; NaN without a fitness).
pub(super) fn best_fitness(run: &ComparedRun, upto: usize) -> f64 {
    if run.description.fitness.is_none() {
        return f64::NAN;
    }
    run.rows
        .iter()
        .take(upto)
        .filter(|r| feasible(r))
        .map(|r| r.fitness)
        .fold(0.0, f64::max)
}

/// The best value of objective `k` among the feasible first `upto` evaluations (NaN if none).
pub(super) fn best_objective(run: &ComparedRun, k: usize, upto: usize) -> f64 {
    let sense = run.description.objectives[k].sense;
    run.rows
        .iter()
        .take(upto)
        .filter(|r| feasible(r))
        .map(|r| r.objectives[k])
        .reduce(|a, b| better(sense, a, b))
        .unwrap_or(f64::NAN)
}

/// The best second objective among the feasible first `upto` evaluations
/// whose first objective is at least as good as `threshold` (NaN if none):
/// "the chest speed at equal ball distance".
pub(super) fn second_at_first(run: &ComparedRun, threshold: f64, upto: usize) -> f64 {
    let [first, second] = [
        &run.description.objectives[0],
        &run.description.objectives[1],
    ];
    run.rows
        .iter()
        .take(upto)
        .filter(|r| feasible(r) && at_least_as_good(first.sense, r.objectives[0], threshold))
        .map(|r| r.objectives[1])
        .reduce(|a, b| better(second.sense, a, b))
        .unwrap_or(f64::NAN)
}

/// The reference of IGD+ for a task without a true front: the
/// non-dominated costs of the union of every run's feasible first `upto`
/// evaluations, with each objective scaled to [0, 1] over that front's range
/// (a constant objective by 1), so that objectives in different units weigh
/// alike.
pub(super) struct UnionFront {
    low: Vec<f64>,
    span: Vec<f64>,
    points: Vec<Vec<f64>>,
}

impl UnionFront {
    pub(super) fn of(runs: &[ComparedRun], upto: usize) -> UnionFront {
        let Some(first) = runs.first() else {
            return UnionFront {
                low: Vec::new(),
                span: Vec::new(),
                points: Vec::new(),
            };
        };
        let costs: Vec<Vec<f64>> = runs
            .iter()
            .flat_map(|r| nondominated(r, upto))
            .map(|raw| first.description.costs(&raw))
            .collect();
        let front = once(nondominated_indices(&costs).map(|i| costs[i].clone()));
        let k = first.description.objectives.len();
        let low: Vec<f64> = (0..k)
            .map(|i| front.iter().map(|c| c[i]).fold(f64::INFINITY, f64::min))
            .collect();
        let span: Vec<f64> = (0..k)
            .map(|i| {
                let high = front.iter().map(|c| c[i]).fold(f64::NEG_INFINITY, f64::max);
                let span = high - low[i];
                if span > 0.0 { span } else { 1.0 }
            })
            .collect();
        let mut union = UnionFront {
            low,
            span,
            points: Vec::new(),
        };
        union.points = front.iter().map(|c| union.scaled(c)).collect();
        union
    }

    /// How many points the front has.
    pub(super) fn len(&self) -> usize {
        self.points.len()
    }

    fn scaled(&self, cost: &[f64]) -> Vec<f64> {
        cost.iter()
            .zip(self.low.iter().zip(&self.span))
            .map(|(c, (low, span))| (c - low) / span)
            .collect()
    }

    /// IGD+ of `run`'s feasible first `upto` evaluations against the front,
    /// both scaled; NaN if none stood.
    pub(super) fn igd_plus(&self, run: &ComparedRun, upto: usize) -> f64 {
        let costs: Vec<Vec<f64>> = run
            .rows
            .iter()
            .take(upto)
            .filter(|r| feasible(r))
            .map(|r| self.scaled(&run.description.costs(&r.objectives)))
            .collect();
        super::igd::igd_plus(&costs, &self.points)
    }
}

/// Which of `costs` (all minimised) no other dominates, in their order.
fn nondominated_indices(costs: &[Vec<f64>]) -> impl Iterator<Item = usize> + '_ {
    let dominates = |a: &[f64], b: &[f64]| {
        a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
    };
    (0..costs.len()).filter(move |&i| !costs.iter().any(|d| dominates(d, &costs[i])))
}

/// `points` with each value once, in their order.
fn once(points: impl Iterator<Item = Vec<f64>>) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    for p in points {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// The non-dominated objective vectors among the feasible first `upto`
/// evaluations (duplicates once), sorted by the first objective.
pub fn nondominated(run: &ComparedRun, upto: usize) -> Vec<Vec<f64>> {
    let rows: Vec<&crate::figures::EvaluationRow> =
        run.rows.iter().take(upto).filter(|r| feasible(r)).collect();
    let costs: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| run.description.costs(&r.objectives))
        .collect();
    let mut front = once(nondominated_indices(&costs).map(|i| rows[i].objectives.clone()));
    front.sort_by(|a, b| a[0].total_cmp(&b[0]));
    front
}
