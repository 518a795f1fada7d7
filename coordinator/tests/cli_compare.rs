//! `hoap-evo benchmark` and `hoap-evo compare` as a user runs them: the
//! report's numbers recomputed here from the run directories (their
//! evaluations.csv, read with this test's own code), the U statistics and
//! exact p-values recomputed by enumeration, every figure written, a
//! benchmark started again reusing its finished runs, and runs that cannot
//! be compared refused with exit 2.

mod common;
use common::{hoap_evo, json, refused, temp_dir};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One evaluation as this test reads it.
struct Row {
    ok: bool,
    fitness: Option<f64>,
    objectives: Vec<f64>,
}

/// Reads `dir/evaluations.csv`: its rows in evaluation order, by column name.
fn rows(dir: &Path, objectives: &[String]) -> Vec<Row> {
    let mut reader = csv::Reader::from_path(dir.join("evaluations.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let find = |n: &str| header.iter().position(|h| h == n);
    let col = |n: &str| find(n).unwrap();
    let (evaluation, status, fitness) = (col("evaluation"), col("status"), find("fitness"));
    let objective_cols: Vec<usize> = objectives.iter().map(|o| col(o)).collect();
    let mut out: Vec<(u64, Row)> = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            let objectives = objective_cols
                .iter()
                .map(|&c| r[c].parse::<f64>().unwrap_or(f64::NAN))
                .collect();
            (
                r[evaluation].parse().unwrap(),
                Row {
                    ok: &r[status] == "ok",
                    fitness: fitness.and_then(|c| r[c].parse().ok()),
                    objectives,
                },
            )
        })
        .collect();
    out.sort_by_key(|(e, _)| *e);
    out.into_iter().map(|(_, r)| r).collect()
}

/// The area dominated by `points` (both minimised) up to `reference`.
fn area(points: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let mut inside: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0] < reference[0] && p[1] < reference[1])
        .collect();
    inside.sort_by(|a, b| a[0].partial_cmp(&b[0]).unwrap());
    let mut total = 0.0;
    let mut ceiling = reference[1];
    for (i, p) in inside.iter().enumerate() {
        if p[1] >= ceiling {
            continue;
        }
        // The strip from this point to the next point that is lower still.
        let right = inside[i + 1..]
            .iter()
            .find(|q| q[1] < p[1])
            .map_or(reference[0], |q| q[0]);
        total += (right - p[0]) * (reference[1] - p[1]);
        ceiling = p[1];
    }
    total
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) / 2.0
    }
}

/// U of `x` against `y` by counting pairs, and the two-sided exact p by
/// enumerating every split of the pooled values (no ties).
fn u_and_exact_p(x: &[f64], y: &[f64]) -> (f64, f64) {
    let count = |a: &[f64], b: &[f64]| {
        a.iter()
            .map(|&u| {
                b.iter()
                    .map(|&v| {
                        if u > v {
                            1.0
                        } else if u == v {
                            0.5
                        } else {
                            0.0
                        }
                    })
                    .sum::<f64>()
            })
            .sum::<f64>()
    };
    let u = count(x, y);
    let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
    let n = pooled.len();
    let u_max = (x.len() * y.len()) as f64;
    let observed = u.max(u_max - u);
    let (mut extreme, mut total) = (0.0f64, 0.0f64);
    for mask in 0u32..(1 << n) {
        if mask.count_ones() as usize != x.len() {
            continue;
        }
        let (a, b): (Vec<f64>, Vec<f64>) = {
            let a = (0..n)
                .filter(|i| mask & (1 << i) != 0)
                .map(|i| pooled[i])
                .collect();
            let b = (0..n)
                .filter(|i| mask & (1 << i) == 0)
                .map(|i| pooled[i])
                .collect();
            (a, b)
        };
        let ua = count(&a, &b);
        total += 1.0;
        if ua >= observed - 1e-9 {
            extreme += 1.0;
        }
    }
    (u, (2.0 * extreme / total).min(1.0))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn a_zdt_benchmark_reports_what_its_runs_hold() {
    let dir = temp_dir("compare", "zdt");
    let d = dir.to_str().unwrap();
    // Few genes, so that the fronts pass the reference point (1, 1) within 30 generations.
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("zdt.toml");
    std::fs::write(&config, "task = \"zdt1\"\n[zdt]\ngenes = 3\n").unwrap();
    let args = [
        "--json",
        "benchmark",
        "--config",
        config.to_str().unwrap(),
        "--algorithms",
        "moga,nsga2",
        "--seeds",
        "3",
        "--islands",
        "1",
        "--population",
        "12",
        "--generations",
        "30",
        "--backend",
        "threads",
        "--out",
        d,
    ];
    let written = json(&hoap_evo(&args));
    let report = &written["report"];
    let objectives: Vec<String> = report["objectives"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o.as_str().unwrap().to_string())
        .collect();
    assert_eq!(objectives, ["f1", "f2"]);
    let reference = [
        report["hypervolume_reference"][0].as_f64().unwrap(),
        report["hypervolume_reference"][1].as_f64().unwrap(),
    ];
    let upto = report["common_evaluations"].as_u64().unwrap() as usize;
    // Every run's values, recomputed from its evaluations.csv.
    let mut by_algorithm: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let runs = report["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 6);
    let mut least = usize::MAX;
    for run in runs {
        let run_dir = PathBuf::from(run["dir"].as_str().unwrap());
        let all = rows(&run_dir, &objectives);
        assert_eq!(run["evaluations"].as_u64().unwrap() as usize, all.len());
        least = least.min(all.len());
        let feasible: Vec<&Row> = all.iter().take(upto).filter(|r| r.ok).collect();
        let points: Vec<[f64; 2]> = feasible
            .iter()
            .map(|r| [r.objectives[0], r.objectives[1]])
            .collect();
        let hv = area(&points, reference);
        let best_f1 = points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let values = &run["values"];
        assert!(hv > 0.0, "{run}: the front passes the reference point");
        assert!(
            close(values["hypervolume"].as_f64().unwrap(), hv),
            "{run} vs {hv}"
        );
        assert!(close(values["best_f1"].as_f64().unwrap(), best_f1));
        assert!(
            feasible.iter().all(|r| r.fitness.is_none()),
            "ZDT has no fitness"
        );
        by_algorithm
            .entry(run["algorithm"].as_str().unwrap().to_string())
            .or_default()
            .push((hv, best_f1));
    }
    assert_eq!(upto, least, "measured at the least evaluation count");
    // The spreads' medians and the U tests of the hypervolume.
    let hv_measure = report["measures"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "hypervolume")
        .unwrap();
    let algorithms = ["moga", "nsga2"];
    assert_eq!(report["algorithms"], serde_json::json!(algorithms));
    for (i, a) in algorithms.iter().enumerate() {
        let mut hv: Vec<f64> = by_algorithm[*a].iter().map(|v| v.0).collect();
        assert!(close(
            hv_measure["spread"][i]["median"].as_f64().unwrap(),
            median(&mut hv)
        ));
    }
    let test = report["tests"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["measure"] == "hypervolume")
        .unwrap();
    assert_eq!(
        (test["first"].as_str(), test["second"].as_str()),
        (Some("moga"), Some("nsga2"))
    );
    let x: Vec<f64> = by_algorithm["moga"].iter().map(|v| v.0).collect();
    let y: Vec<f64> = by_algorithm["nsga2"].iter().map(|v| v.0).collect();
    let (u, p) = u_and_exact_p(&x, &y);
    assert_eq!(test["test"]["u"].as_f64().unwrap(), u);
    assert_eq!(test["test"]["method"], "exact");
    assert!(
        close(test["test"]["p"].as_f64().unwrap(), p),
        "{test} vs {p}"
    );
    assert!(close(test["test"]["a"].as_f64().unwrap(), u / 9.0));
    // The figures and the Markdown report that links them.
    let report_dir = dir.join("report");
    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    for figure in [
        "fig21_objectives.svg",
        "fig17_progress.svg",
        "hypervolume.svg",
    ] {
        let svg = std::fs::read_to_string(report_dir.join(figure)).unwrap();
        assert!(svg.starts_with("<svg") && svg.len() > 2000, "{figure}");
        assert!(md.contains(&format!("]({figure})")), "{figure} not linked");
    }
    assert!(md.contains("Mann–Whitney"));
    // Started again, the benchmark reuses its finished runs: the same report,
    // and the runs' records untouched.
    let before = std::fs::read(dir.join("moga-s2/evaluations.csv")).unwrap();
    let again = json(&hoap_evo(&args));
    assert_eq!(again["report"], written["report"]);
    assert_eq!(
        std::fs::read(dir.join("moga-s2/evaluations.csv")).unwrap(),
        before
    );
    // The same directory with another configuration is refused.
    let mut other = args.to_vec();
    other[11] = "5"; // --population 5: another run in the same directories
    assert_eq!(other[10], "--population");
    refused(&hoap_evo(&other), "holds a run of another configuration");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn runs_that_cannot_be_compared_are_refused() {
    let dir = temp_dir("compare", "refused");
    let run = |name: &str, task: &str, population: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "run",
            "--task",
            task,
            "--algorithm",
            "nsga2",
            "--islands",
            "1",
            "--population",
            population,
            "--generations",
            "2",
            "--backend",
            "threads",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = hoap_evo(&args);
        assert!(
            extra.is_empty() == o.status.success(),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        out.to_str().unwrap().to_string()
    };
    let a = run("a", "zdt1", "8", &[]);
    let b = run("b", "zdt2", "8", &[]);
    let c = run("c", "zdt1", "10", &[]);
    let stopped = run(
        "stopped",
        "zdt1",
        "8",
        &["--seed", "2", "--stop-after", "1"],
    );
    let out = dir.join("report");
    let o = out.to_str().unwrap();
    // Runs of two problems: a comparison over problems, each problem's
    // report in its own directory, the suite over both.
    let several = json(&hoap_evo(&["--json", "compare", &a, &b, "--out", o]));
    assert_eq!(
        several["suite"]["problems"],
        serde_json::json!(["zdt1", "zdt2"])
    );
    assert!(several.get("report").is_none());
    for file in [
        "zdt1/report.md",
        "zdt2/report.md",
        "suite.md",
        "suite.tex",
        "suite.json",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    refused(
        &hoap_evo(&["compare", &a, &b, "--out", o, "--control", "ga"]),
        "--control ga: not among the compared algorithms",
    );
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    refused(
        &hoap_evo(&["compare", &a, &c, "--out", o]),
        "different evaluation budgets",
    );
    refused(
        &hoap_evo(&["compare", &a, &stopped, "--out", o]),
        "not finished",
    );
    refused(
        &hoap_evo(&["compare", &a, &a, "--out", o]),
        "give each algorithm and seed once",
    );
    // A damaged record: the error names the file and the line.
    let damaged = dir.join("damaged");
    std::fs::create_dir_all(&damaged).unwrap();
    for file in ["config.toml", "evaluations.csv"] {
        std::fs::copy(PathBuf::from(&a).join(file), damaged.join(file)).unwrap();
    }
    let csv = damaged.join("evaluations.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[2] = lines[2].replacen(",0.", ",zero.", 1);
    std::fs::write(&csv, lines.join("\n") + "\n").unwrap();
    refused(
        &hoap_evo(&["compare", damaged.to_str().unwrap(), "--out", o]),
        "evaluations.csv: line 3: x1: not a number",
    );
    let missing = dir.join("missing");
    refused(
        &hoap_evo(&["compare", missing.to_str().unwrap(), "--out", o]),
        "no such run directory",
    );
    refused(&hoap_evo(&["compare", "--out", o]), "RUN_DIR");
    // A budget no run can reach is refused before the first run.
    let never = dir.join("never");
    refused(
        &hoap_evo(&[
            "benchmark",
            "--task",
            "zdt1",
            "--islands",
            "1",
            "--population",
            "4",
            "--generations",
            "1",
            "--seeds",
            "1",
            "--budget",
            "100",
            "--out",
            never.to_str().unwrap(),
        ]),
        "makes at most 8 evaluations",
    );
    assert!(!never.join("moga-s1").exists(), "no run was started");
    refused(
        &hoap_evo(&["benchmark", "--seeds", "0", "--out", o]),
        "--seeds 0",
    );
    refused(
        &hoap_evo(&["benchmark", "--algorithms", "ga,simplex", "--out", o]),
        "simplex",
    );
    // GA needs a scalar fitness, which ZDT has not: refused before any run starts.
    refused(
        &hoap_evo(&[
            "benchmark",
            "--task",
            "zdt1",
            "--algorithms",
            "ga",
            "--backend",
            "threads",
            "--out",
            o,
        ]),
        "ga",
    );
    assert!(!out.join("ga-s1").join("evaluations.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `benchmark --json` of `task` with `algorithms`: 2 seeds of one island of 4
/// for one generation, on threads, into `out`.
fn tiny_benchmark(task: &str, algorithms: &str, out: &Path) -> serde_json::Value {
    json(&hoap_evo(&[
        "--json",
        "benchmark",
        "--task",
        task,
        "--algorithms",
        algorithms,
        "--seeds",
        "2",
        "--islands",
        "1",
        "--population",
        "4",
        "--generations",
        "1",
        "--backend",
        "threads",
        "--out",
        out.to_str().unwrap(),
    ]))
}

#[test]
fn a_kick_benchmark_draws_fig21_and_a_sit_comparison_fig16() {
    let dir = temp_dir("compare", "robot");
    let kick = dir.join("kick");
    let written = tiny_benchmark("kick", "ga,moga", &kick);
    let report = &written["report"];
    assert_eq!(
        report["objectives"],
        serde_json::json!(["ball_distance_m", "chest_vmax_mps"])
    );
    assert_eq!(report["hypervolume_reference"][1], 0.35, "V_limit");
    let names: Vec<&str> = report["measures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    for n in [
        "hypervolume",
        "best_fitness",
        "best_ball_distance_m",
        "chest_vmax_mps_at_ball_distance_m_4",
    ] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    // The best r of each run is the largest r among its standing evaluations.
    for run in report["runs"].as_array().unwrap() {
        let all = rows(
            Path::new(run["dir"].as_str().unwrap()),
            &["ball_distance_m".into(), "chest_vmax_mps".into()],
        );
        let upto = report["common_evaluations"].as_u64().unwrap() as usize;
        let best = all
            .iter()
            .take(upto)
            .filter(|r| r.ok)
            .map(|r| r.objectives[0])
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            run["values"]["best_ball_distance_m"].as_f64().unwrap(),
            best
        );
        let fitness = all
            .iter()
            .take(upto)
            .filter(|r| r.ok)
            .filter_map(|r| r.fitness)
            .fold(0.0, f64::max);
        assert_eq!(run["values"]["best_fitness"].as_f64().unwrap(), fitness);
    }
    let svg = std::fs::read_to_string(kick.join("report/fig21_objectives.svg")).unwrap();
    assert!(svg.contains("V_limit"), "the chest-speed limit is drawn");
    kick_igd_budget_and_thresholds(report, &kick);

    let sit = dir.join("sit");
    let written = tiny_benchmark("sit", "ga", &sit);
    let bests = written["sit"].as_array().unwrap();
    assert_eq!(bests.len(), 2, "every run's best, simulated both ways");
    for b in bests {
        assert_eq!(b["spline"]["interpolation"], "spline");
        assert_eq!(b["linear"]["interpolation"], "linear");
    }
    let figure = sit.join("report/fig16_ga_waist_path.svg");
    assert!(
        std::fs::read_to_string(&figure)
            .unwrap()
            .starts_with("<svg")
    );
    let md = std::fs::read_to_string(sit.join("report/report.md")).unwrap();
    assert!(md.contains("fig16_ga_waist_path.svg") && md.contains("drop, linear"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The standing evaluations' (r, V_max) among the first `upto` of a run.
fn kick_points(dir: &Path, upto: usize) -> Vec<[f64; 2]> {
    rows(dir, &["ball_distance_m".into(), "chest_vmax_mps".into()])
        .iter()
        .take(upto)
        .filter(|r| r.ok && r.objectives.iter().all(|v| v.is_finite()))
        .map(|r| [r.objectives[0], r.objectives[1]])
        .collect()
}

/// Holm's adjustment, written out again: the i-th smallest of m p-values
/// times m − i, kept non-decreasing, capped at 1.
fn holm(p: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|&a, &b| p[a].partial_cmp(&p[b]).unwrap());
    let mut out = vec![0.0; p.len()];
    let mut running: f64 = 0.0;
    for (i, &k) in order.iter().enumerate() {
        running = running.max(((p.len() - i) as f64 * p[k]).min(1.0));
        out[k] = running;
    }
    out
}

/// A kick comparison's IGD+ is measured against the union of every run's
/// front, each objective scaled to that front's range (recomputed here);
/// `--budget` and `--thresholds` (fixed values of r, one of them out of
/// every run's reach) are honoured, and the thresholds' tests are
/// Holm-adjusted as one family.
fn kick_igd_budget_and_thresholds(report: &serde_json::Value, kick: &Path) {
    let upto = report["common_evaluations"].as_u64().unwrap() as usize;
    let dirs: Vec<String> = report["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["dir"].as_str().unwrap().to_string())
        .collect();
    // Costs, both minimised: −r and V_max.
    let costs = |dir: &str, upto: usize| -> Vec<[f64; 2]> {
        kick_points(Path::new(dir), upto)
            .iter()
            .map(|p| [-p[0], p[1]])
            .collect()
    };
    let all: Vec<[f64; 2]> = dirs.iter().flat_map(|d| costs(d, upto)).collect();
    let dominated = |c: &[f64; 2]| {
        all.iter()
            .any(|d| d[0] <= c[0] && d[1] <= c[1] && (d[0] < c[0] || d[1] < c[1]))
    };
    let mut front: Vec<[f64; 2]> = all.iter().copied().filter(|c| !dominated(c)).collect();
    front.sort_by(|a, b| a.partial_cmp(b).unwrap());
    front.dedup();
    assert!(!front.is_empty(), "some kick stood");
    let low = [0, 1].map(|i| front.iter().map(|c| c[i]).fold(f64::INFINITY, f64::min));
    let span = [0, 1].map(|i| {
        let s = front.iter().map(|c| c[i]).fold(f64::NEG_INFINITY, f64::max) - low[i];
        if s > 0.0 { s } else { 1.0 }
    });
    let scale = |c: &[f64; 2]| [0, 1].map(|i| (c[i] - low[i]) / span[i]);
    assert!(
        report["igd_reference"]
            .as_str()
            .unwrap()
            .contains(&format!("the {} non-dominated points", front.len())),
        "{}",
        report["igd_reference"]
    );
    for (run, dir) in report["runs"].as_array().unwrap().iter().zip(&dirs) {
        let mine: Vec<[f64; 2]> = costs(dir, upto).iter().map(scale).collect();
        let igd = front
            .iter()
            .map(|z| {
                let z = scale(z);
                mine.iter()
                    .map(|a| {
                        let d0 = (a[0] - z[0]).max(0.0);
                        let d1 = (a[1] - z[1]).max(0.0);
                        (d0 * d0 + d1 * d1).sqrt()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .sum::<f64>()
            / front.len() as f64;
        assert!(
            close(run["values"]["igd_plus"].as_f64().unwrap(), igd),
            "{dir}: {} against {igd}",
            run["values"]["igd_plus"]
        );
    }

    // A budget below every run's count, and thresholds fixed in advance.
    let budget = upto - 1;
    let out = kick.join("fixed");
    let mut args: Vec<&str> = vec!["--json", "compare"];
    args.extend(dirs.iter().map(String::as_str));
    let budget_text = budget.to_string();
    let out_text = out.to_str().unwrap().to_string();
    args.extend(["--out", &out_text, "--budget", &budget_text]);
    args.extend(["--thresholds", "0,1000", "--control", "moga"]);
    let fixed = json(&hoap_evo(&args));
    let fixed = &fixed["report"];
    assert_eq!(fixed["common_evaluations"].as_u64(), Some(budget as u64));
    assert_eq!(fixed["thresholds_fixed"], true);
    for (run, dir) in fixed["runs"].as_array().unwrap().iter().zip(&dirs) {
        let points = kick_points(Path::new(dir), budget);
        let least = points.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        let values = &run["values"];
        assert_eq!(
            values["chest_vmax_mps_at_ball_distance_m_1"].as_f64(),
            Some(least),
            "{dir}: the least V_max of a kick of r >= 0"
        );
        // No kick goes 1000 m: the worst value, infinity, which JSON writes as null.
        assert!(values["chest_vmax_mps_at_ball_distance_m_2"].is_null());
    }
    let family: Vec<&serde_json::Value> = fixed["tests"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["family"] == "thresholds")
        .collect();
    assert_eq!(family.len(), 2, "one pair at each of two thresholds");
    let p: Vec<f64> = family
        .iter()
        .map(|t| t["test"]["p"].as_f64().unwrap())
        .collect();
    assert_eq!(p[1], 1.0, "every run ties at the unreached threshold");
    for (t, q) in family.iter().zip(holm(&p)) {
        assert!(close(t["p_holm"].as_f64().unwrap(), q), "{t} vs {q}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("fixed before the runs") && md.contains("| none |"));
    assert!(md.contains("union of all runs' first"));

    // A budget above a run's count is refused, naming the run.
    let over = (upto + 1000).to_string();
    let mut args: Vec<&str> = vec!["compare"];
    args.extend(dirs.iter().map(String::as_str));
    args.extend(["--out", &out_text, "--budget", &over]);
    refused(&hoap_evo(&args), "made only");
    let mut args: Vec<&str> = vec!["compare"];
    args.extend(dirs.iter().map(String::as_str));
    args.extend(["--out", &out_text, "--thresholds", "1,x"]);
    refused(&hoap_evo(&args), "not a finite number");
}

/// A run of another program (external.toml, an evaluations.csv without
/// genes: what scripts/pymoo_nsga2.py writes) is compared beside this
/// project's: here the same evaluations as an NSGA-II run, so it scores the
/// same; bad external.toml files are refused with exit 2, naming the file
/// and the field.
#[test]
fn an_external_run_is_compared_beside_this_projects_runs() {
    let dir = temp_dir("compare", "external");
    let own = dir.join("nsga2");
    let o = hoap_evo(&[
        "run",
        "--task",
        "zdt1",
        "--algorithm",
        "nsga2",
        "--islands",
        "1",
        "--population",
        "8",
        "--generations",
        "2",
        "--backend",
        "threads",
        "--out",
        own.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ext = dir.join("ext");
    std::fs::create_dir_all(&ext).unwrap();
    let mut reader = csv::Reader::from_path(own.join("evaluations.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let keep: Vec<usize> = ["generation", "evaluation", "status", "f1", "f2"]
        .iter()
        .map(|n| header.iter().position(|h| h == *n).unwrap())
        .collect();
    let mut text = String::from("generation,evaluation,status,f1,f2\n");
    for r in reader.records() {
        let r = r.unwrap();
        let cells: Vec<&str> = keep.iter().map(|&i| &r[i]).collect();
        text.push_str(&(cells.join(",") + "\n"));
    }
    std::fs::write(ext.join("evaluations.csv"), &text).unwrap();
    let toml = |algorithm: &str, extra: &str| {
        format!(
            "algorithm = \"{algorithm}\"\ntask = \"zdt1\"\nseed = 1\npopulation = 8\n\
             generations = 2\ncpu_s = 0.25\n{extra}[zdt]\ngenes = 30\n"
        )
    };
    std::fs::write(ext.join("external.toml"), toml("pymoo-nsga2", "")).unwrap();
    let out = dir.join("report");
    let (a, b, o) = (
        own.to_str().unwrap(),
        ext.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let report = json(&hoap_evo(&["--json", "compare", a, b, "--out", o]));
    let r = &report["report"];
    assert_eq!(r["algorithms"], serde_json::json!(["nsga2", "pymoo-nsga2"]));
    let runs = r["runs"].as_array().unwrap();
    assert_eq!(runs[1]["algorithm"], "pymoo-nsga2");
    assert_eq!(runs[1]["cpu_s"], 0.25);
    for measure in ["hypervolume", "igd_plus"] {
        assert!(runs[0]["values"][measure].as_f64().unwrap().is_finite());
        assert_eq!(
            runs[0]["values"][measure], runs[1]["values"][measure],
            "{measure}"
        );
    }
    assert_eq!(
        report["suite"]["algorithms"],
        serde_json::json!(["nsga2", "pymoo-nsga2"])
    );
    // Refused: this project's name, an unknown field, a robot task, a missing evaluation.
    let refuse = |toml_text: String, csv_text: &str, why: &str| {
        std::fs::write(ext.join("external.toml"), toml_text).unwrap();
        std::fs::write(ext.join("evaluations.csv"), csv_text).unwrap();
        refused(&hoap_evo(&["compare", a, b, "--out", o]), why);
    };
    refuse(toml("moga", ""), &text, "external.toml: algorithm \"moga\"");
    refuse(toml("x", "colour = 3\n"), &text, "unknown field `colour`");
    refuse(
        toml("x", "").replace("zdt1", "kick"),
        &text,
        "external.toml: task kick: an external run must be of a benchmark problem",
    );
    let short = text
        .lines()
        .take(text.lines().count() - 1)
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    refuse(
        toml("x", ""),
        &short,
        "23 evaluations, but external.toml says 2 generations",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
