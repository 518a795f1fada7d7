//! The comparison over several problems, per indicator (the hypervolume and
//! IGD+): for every problem and algorithm the median [IQR] over seeds, the
//! best median marked; every algorithm against a control by the two-sided
//! Wilcoxon rank-sum test with Holm's adjustment over the algorithms on each
//! problem, and its +/−/≈ verdict; across problems the Friedman test on the
//! medians with average ranks, Holm's post-hoc p against the control and
//! Nemenyi's critical difference. Built from the per-problem reports alone;
//! what suite.json holds and suite.md / suite.tex show.

use serde::Serialize;

use super::friedman::{Friedman, friedman, holm_against_control, nemenyi_cd};
use super::holm::holm;
use super::ranksum::{RankSum, rank_sum};
use super::report::Report;
use super::runs::algorithm_order;
use super::stats::Spread;
use super::verdict::{Verdict, tally};

/// The significance level of the verdicts, the post-hoc tests and the CD.
pub const ALPHA: f64 = 0.05;

/// The measures compared across problems (their names in `Report::measures`).
const INDICATORS: [&str; 2] = ["hypervolume", "igd_plus"];

/// What the report says of the Friedman test's power.
pub const FRIEDMAN_POWER_NOTE: &str = "The Friedman test ranks the algorithms on each problem; \
    with about six problems it has little power: only large, consistent differences in rank \
    reach significance, and a non-significant result is no evidence that the algorithms are \
    equivalent.";

/// One algorithm on one problem.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub spread: Spread,
    /// Whether its median is the best on the problem (ties all best).
    pub best: bool,
    /// Its rank-sum test against the control (none for the control itself).
    pub test: Option<RankSum>,
    /// The test's p, Holm-adjusted over the algorithms on this problem.
    pub p_holm: Option<f64>,
    pub verdict: Option<Verdict>,
}

/// An algorithm against the control after the Friedman test.
#[derive(Clone, Debug, Serialize)]
pub struct SuitePostHoc {
    pub algorithm: String,
    pub z: f64,
    pub p: f64,
    pub p_holm: f64,
}

/// One indicator over every problem.
#[derive(Clone, Debug, Serialize)]
pub struct IndicatorTable {
    /// Its measure name (`hypervolume`, `igd_plus`).
    pub name: String,
    pub label: String,
    pub larger_is_better: bool,
    /// `cells[problem][algorithm]`, in the orders of `Suite::problems` and `Suite::algorithms`.
    pub cells: Vec<Vec<Cell>>,
    /// Per algorithm: how many problems gave +, − and ≈ against the control.
    pub tally: Vec<[usize; 3]>,
    /// The Friedman test on the medians (problems by algorithms); `None`
    /// with fewer than two problems or algorithms, or a problem an algorithm misses.
    pub friedman: Option<Friedman>,
    /// Holm's post-hoc tests against the control, from the Friedman ranks.
    pub post_hoc: Vec<SuitePostHoc>,
    /// Nemenyi's critical difference at `ALPHA` (what the CD plot shows).
    pub nemenyi_cd: Option<f64>,
}

/// The whole comparison over problems.
#[derive(Clone, Debug, Serialize)]
pub struct Suite {
    /// The problems (task names), in the order of the tables' rows.
    pub problems: Vec<String>,
    /// Every algorithm of any problem, in the canonical order.
    pub algorithms: Vec<String>,
    pub control: String,
    pub alpha: f64,
    /// Each problem's hypervolume reference point (raw objective values).
    pub hypervolume_references: Vec<Vec<f64>>,
    /// Runs per problem and algorithm.
    pub seeds: Vec<Vec<usize>>,
    pub indicators: Vec<IndicatorTable>,
    pub friedman_note: String,
}

/// The values of `measure` over the runs of `algorithm` in `report`.
fn sample(report: &Report, algorithm: &str, measure: &str) -> Vec<f64> {
    report
        .runs
        .iter()
        .filter(|r| r.algorithm == algorithm)
        .filter_map(|r| r.values.get(measure).copied())
        .filter(|v| !v.is_nan())
        .collect()
}

/// The algorithms of all reports in the canonical order (ga, moga, nsga2).
fn all_algorithms(reports: &[Report]) -> Vec<String> {
    let mut names: Vec<String> = reports
        .iter()
        .flat_map(|r| r.algorithms.iter().cloned())
        .collect();
    names.sort_by_key(|n| algorithm_order(n));
    names.dedup();
    names
}

/// The comparison of `reports` (one per problem) against `control`, which
/// must be one of their algorithms.
pub fn suite(reports: &[Report], control: &str) -> Result<Suite, String> {
    let algorithms = all_algorithms(reports);
    let Some(control_at) = algorithms.iter().position(|a| a == control) else {
        return Err(format!(
            "--control {control}: not among the compared algorithms ({})",
            algorithms.join(", ")
        ));
    };
    let mut indicators = Vec::new();
    for name in INDICATORS {
        let Some(measure) = reports
            .iter()
            .flat_map(|r| &r.measures)
            .find(|m| m.name == name)
        else {
            continue;
        };
        indicators.push(indicator(
            reports,
            &algorithms,
            control_at,
            name,
            measure.label.split(" (").next().unwrap_or(&measure.label),
            measure.larger_is_better,
        ));
    }
    Ok(Suite {
        problems: reports.iter().map(|r| r.task.clone()).collect(),
        control: control.to_string(),
        alpha: ALPHA,
        hypervolume_references: reports
            .iter()
            .map(|r| r.hypervolume_reference.clone())
            .collect(),
        seeds: reports
            .iter()
            .map(|r| {
                algorithms
                    .iter()
                    .map(|a| r.runs.iter().filter(|e| e.algorithm == *a).count())
                    .collect()
            })
            .collect(),
        algorithms,
        indicators,
        friedman_note: FRIEDMAN_POWER_NOTE.to_string(),
    })
}

/// One indicator's table.
fn indicator(
    reports: &[Report],
    algorithms: &[String],
    control: usize,
    name: &str,
    label: &str,
    larger_is_better: bool,
) -> IndicatorTable {
    let better = |a: f64, b: f64| if larger_is_better { a > b } else { a < b };
    let mut cells: Vec<Vec<Cell>> = Vec::new();
    for report in reports {
        let samples: Vec<Vec<f64>> = algorithms.iter().map(|a| sample(report, a, name)).collect();
        let spreads: Vec<Spread> = samples.iter().map(|s| Spread::of(s)).collect();
        let best = spreads
            .iter()
            .map(|s| s.median)
            .filter(|m| !m.is_nan())
            .reduce(|a, b| if better(b, a) { b } else { a });
        let tests: Vec<Option<RankSum>> = samples
            .iter()
            .enumerate()
            .map(|(i, s)| {
                (i != control)
                    .then(|| rank_sum(s, &samples[control]))
                    .flatten()
            })
            .collect();
        let p: Vec<f64> = tests.iter().map(|t| t.map_or(f64::NAN, |t| t.p)).collect();
        let adjusted = holm(&p);
        let row = spreads
            .into_iter()
            .zip(tests)
            .zip(adjusted)
            .map(|((spread, test), p_holm)| {
                let verdict = test.map(|t| Verdict::of(t.a, p_holm, ALPHA, larger_is_better));
                Cell {
                    best: best == Some(spread.median),
                    spread,
                    test,
                    p_holm: test.map(|_| p_holm),
                    verdict,
                }
            })
            .collect();
        cells.push(row);
    }
    let tally: Vec<[usize; 3]> = (0..algorithms.len())
        .map(|j| {
            let verdicts: Vec<Verdict> = cells.iter().filter_map(|row| row[j].verdict).collect();
            tally(&verdicts)
        })
        .collect();
    let medians: Vec<Vec<f64>> = cells
        .iter()
        .map(|row| row.iter().map(|c| c.spread.median).collect())
        .collect();
    let friedman = friedman(&medians, larger_is_better);
    let post_hoc = friedman
        .as_ref()
        .map(|f| {
            holm_against_control(&f.average_ranks, f.n, control)
                .into_iter()
                .map(|t| SuitePostHoc {
                    algorithm: algorithms[t.algorithm].clone(),
                    z: t.z,
                    p: t.p,
                    p_holm: t.p_holm,
                })
                .collect()
        })
        .unwrap_or_default();
    let nemenyi_cd = friedman.as_ref().and_then(|f| nemenyi_cd(f.k, f.n, ALPHA));
    IndicatorTable {
        name: name.to_string(),
        label: label.to_string(),
        larger_is_better,
        cells,
        tally,
        friedman,
        post_hoc,
        nemenyi_cd,
    }
}
