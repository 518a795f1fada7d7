//! `hoap-evo compare RUN_DIR... --out DIR`: the comparison of finished runs
//! (see `crate::compare`); runs that cannot be compared are the user's
//! input error (exit 2).

use std::path::PathBuf;

use super::{Context, print_json, writable_dir};
use crate::cli::{AlgorithmName, CompareArgs, ComparisonArgs};
use crate::compare::{CompareOptions, Written, write_report};
use crate::error::Failure;

pub(crate) fn run(args: &CompareArgs, ctx: Context) -> Result<(), Failure> {
    for dir in &args.dirs {
        if !dir.is_dir() {
            return Err(Failure::Input(anyhow::anyhow!(
                "{}: no such run directory",
                dir.display()
            )));
        }
    }
    writable_dir(&args.out, "--out")?;
    let written = compare(&args.dirs, &args.out, &args.comparison)?;
    if ctx.json {
        return print_json(&written);
    }
    print_human(&written);
    Ok(())
}

/// The name of an algorithm in the reports.
pub(crate) fn algorithm_name(a: AlgorithmName) -> &'static str {
    match a {
        AlgorithmName::Ga => "ga",
        AlgorithmName::Moga => "moga",
        AlgorithmName::Nsga2 => "nsga2",
    }
}

/// Writes the report of `dirs` into `out` as `args` say, with progress in the log.
pub(crate) fn compare(
    dirs: &[PathBuf],
    out: &std::path::Path,
    args: &ComparisonArgs,
) -> Result<Written, Failure> {
    tracing::info!("comparing {} runs into {}", dirs.len(), out.display());
    let options = CompareOptions {
        control: args.control.map(|a| algorithm_name(a).to_string()),
        budget: args.budget.map(|n| n as usize),
        thresholds: args.thresholds.clone(),
    };
    write_report(dirs, out, &options).map_err(|e| Failure::Input(anyhow::anyhow!(e)))
}

/// A measure's value to 4 decimals; "none" for the infinity of a threshold
/// that no evaluation of a run reached.
fn value(v: f64) -> String {
    if v.is_infinite() {
        "none".into()
    } else {
        format!("{v:.4}")
    }
}

/// The measures' medians per algorithm and the files written.
pub(crate) fn print_human(written: &Written) {
    for r in written.reports() {
        println!(
            "{}: {} runs ({}), compared at {} evaluations each",
            r.task,
            r.runs.len(),
            r.algorithms.join(", "),
            r.common_evaluations
        );
        for m in &r.measures {
            let medians: Vec<String> = r
                .algorithms
                .iter()
                .zip(&m.spread)
                .map(|(a, s)| {
                    let [m, q1, q3] = [s.median, s.q1, s.q3].map(value);
                    format!("{a} {m} [{q1}, {q3}]")
                })
                .collect();
            println!("{:50} {}", m.label, medians.join("   "));
        }
    }
    for t in &written.suite.indicators {
        if let Some(f) = &t.friedman {
            let ranks: Vec<String> = written
                .suite
                .algorithms
                .iter()
                .zip(&f.average_ranks)
                .map(|(a, r)| format!("{a} {r:.2}"))
                .collect();
            println!(
                "{}: Friedman average ranks over {} problems {} (Iman-Davenport p = {:.4})",
                t.label,
                f.n,
                ranks.join(", "),
                f.p_iman_davenport
            );
        }
    }
    for f in &written.files {
        println!("wrote {}", f.display());
    }
}
