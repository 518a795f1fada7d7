//! `report.md`: the comparison for people, linking the figures: the set-up,
//! the measures per algorithm (median, interquartile range, min, max), the
//! U tests with their effect sizes, and every run's values.

use std::fmt::Write as _;

use super::report::Report;

/// Formats a value for a table (4 decimals, "-" for NaN, "none" for the
/// infinity of a threshold no kick reached).
fn num(v: f64) -> String {
    if v.is_nan() {
        "-".into()
    } else if v.is_infinite() {
        "none".into()
    } else {
        format!("{v:.4}")
    }
}

/// The report as Markdown; `figures` are (caption, file name) pairs beside it.
pub(super) fn render(report: &Report, figures: &[(String, String)], sit: Option<&str>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Comparison: {} ({})\n",
        report.task,
        report.algorithms.join(", ")
    );
    let _ = writeln!(
        s,
        "{} runs of {} individuals per generation for {} generations; every measure is taken over \
         each run's first {} evaluations, so that the algorithms are compared at equal \
         evaluation counts.\n",
        report.runs.len(),
        report.individuals_per_generation,
        report.generations,
        report.common_evaluations
    );
    if let Some(reference) = &report.igd_reference {
        let _ = writeln!(s, "IGD+ is measured against {reference}.\n");
    }
    if report.tests.iter().any(|t| t.family == "thresholds") {
        let _ = writeln!(
            s,
            "The thresholds of the first objective were {}. A run with no feasible evaluation \
             reaching a threshold counts as the worst there (\"none\" in the tables), and the \
             tests at all thresholds form one family for Holm's adjustment.\n",
            if report.thresholds_fixed {
                "fixed before the runs (`--thresholds`)"
            } else {
                "taken from the runs: fractions of the way to the weakest run's best"
            }
        );
    }
    let _ = writeln!(
        s,
        "Objectives: {}; hypervolume reference point ({}).",
        report.objectives.join(", "),
        report
            .hypervolume_reference
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    if let Some(f) = &report.fitness_formula {
        let _ = writeln!(s, "Fitness: {f}.");
    }
    s.push('\n');
    for (caption, file) in figures {
        let _ = writeln!(s, "![{caption}]({file})\n");
    }
    if let Some(sit) = sit {
        s.push_str(sit);
        s.push('\n');
    }
    let _ = writeln!(s, "## Measures per algorithm\n");
    let _ = writeln!(
        s,
        "| measure | algorithm | seeds | median | IQR | min | max |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for m in &report.measures {
        for (a, sp) in report.algorithms.iter().zip(&m.spread) {
            let _ = writeln!(
                s,
                "| {} | {a} | {} | {} | {} | {} | {} |",
                m.label,
                sp.n,
                num(sp.median),
                num(sp.iqr()),
                num(sp.min),
                num(sp.max)
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## Two-sided Mann–Whitney U tests\n\nU is the first algorithm's statistic; A is the \
         Vargha–Delaney effect size, the probability that a run of the first algorithm has the \
         larger value (0.5: no effect). Holm's p is adjusted over the pairs of a measure, and \
         over every pair at every threshold for the second objective at a threshold.\n"
    );
    let _ = writeln!(
        s,
        "| measure | first | second | U | p | Holm's p | A | method |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for t in &report.tests {
        match &t.test {
            Some(u) => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {:?} |",
                    t.measure,
                    t.first,
                    t.second,
                    u.u,
                    num(u.p),
                    num(t.p_holm.unwrap_or(f64::NAN)),
                    num(u.a),
                    u.method
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | - | - | - | - | undefined |",
                    t.measure, t.first, t.second
                );
            }
        }
    }
    let _ = writeln!(s, "\n## Runs\n");
    let names: Vec<&str> = report.measures.iter().map(|m| m.name.as_str()).collect();
    let _ = writeln!(
        s,
        "| run | algorithm | seed | evaluations | {} |",
        names.join(" | ")
    );
    let _ = writeln!(s, "|---|---|---|---|{}", "---|".repeat(names.len()));
    for r in &report.runs {
        let values: Vec<String> = names.iter().map(|n| num(r.values[*n])).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.dir,
            r.algorithm,
            r.seed,
            r.evaluations,
            values.join(" | ")
        );
    }
    s
}
