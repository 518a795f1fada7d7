//! This project's hypervolume and IGD+ against pymoo's `HV` and `IGDPlus`:
//! on fixed point sets of every benchmark problem (near its true front, with
//! ties and copies, beyond the reference point, the front itself; 2 and 3
//! objectives) and on short runs of pymoo's NSGA-II (scripts/pymoo_nsga2.py,
//! read back as external runs by `compare`: all their evaluations, as the
//! suite table scores them, and their final populations). The test writes
//! the cases and its values as JSON and runs scripts/check_indicators.sh,
//! which recomputes them with pymoo in a venv (scripts/pymoo_venv.sh) and
//! fails on any difference above 1e-9. Needs python3 with venv and pip's
//! access to PyPI; it fails (never skips) without them.

use std::path::Path;
use std::process::Command;

mod common;

use common::Stream;
use hoap_coordinator::compare::{compare, igd_plus, load_runs};
use hoap_indicators::hypervolume_of_costs;
use hoap_tasks::{TaskDescription, TaskKind, TaskSpec, TaskTables};
use serde_json::{Value, json};

const TASKS: [TaskKind; 6] = [
    TaskKind::Zdt1,
    TaskKind::Zdt2,
    TaskKind::Zdt3,
    TaskKind::Zdt4,
    TaskKind::Zdt6,
    TaskKind::Dtlz2,
];

fn task(kind: TaskKind) -> (TaskSpec, TaskDescription) {
    let spec = TaskSpec::build(kind, &TaskTables::default()).expect("a benchmark task");
    let description = spec.describe();
    (spec, description)
}

fn reference(d: &TaskDescription) -> Vec<f64> {
    d.objectives.iter().map(|o| o.reference).collect()
}

/// This project's hypervolume and IGD+ of raw objective vectors, as
/// `compare` computes them (in the cost frame).
fn ours(d: &TaskDescription, points: &[Vec<f64>], front: &[Vec<f64>]) -> (f64, f64) {
    let costs: Vec<Vec<f64>> = points.iter().map(|p| d.costs(p)).collect();
    let front: Vec<Vec<f64>> = front.iter().map(|p| d.costs(p)).collect();
    (
        hypervolume_of_costs(costs.iter().map(|c| c.as_slice())),
        igd_plus(&costs, &front),
    )
}

/// The point sets of one problem: near the front (some beyond the
/// reference), rounded to two decimals (ties and copies), spread over
/// [0, 1.5 x reference] (mostly dominated or outside), and a subsample of
/// the true front itself.
fn point_sets(
    s: &mut Stream,
    front: &[Vec<f64>],
    reference: &[f64],
) -> Vec<(String, Vec<Vec<f64>>)> {
    let m = reference.len();
    let n = if m == 3 { 100 } else { 150 };
    let near = |s: &mut Stream, scale: f64| -> Vec<Vec<f64>> {
        (0..n)
            .map(|_| {
                let z = &front[s.index(front.len())];
                z.iter().map(|v| v + scale * s.next() * s.next()).collect()
            })
            .collect()
    };
    let near_set = near(s, 0.3);
    let rounded: Vec<Vec<f64>> = near(s, 0.1)
        .into_iter()
        .map(|p| p.iter().map(|v| (v * 100.0).round() / 100.0).collect())
        .collect();
    let spread: Vec<Vec<f64>> = (0..n)
        .map(|_| reference.iter().map(|r| 1.5 * r * s.next()).collect())
        .collect();
    let on_front: Vec<Vec<f64>> = front.iter().step_by(7).cloned().collect();
    vec![
        ("near the front".into(), near_set),
        ("rounded (ties, copies)".into(), rounded),
        ("spread, beyond the reference".into(), spread),
        ("the true front, every 7th point".into(), on_front),
    ]
}

/// The objectives of a CSV file with a header (population.csv).
fn read_points(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn hypervolume_and_igd_plus_match_pymoo() {
    let root = common::repo_root();
    let dir = std::env::temp_dir().join(format!("hoap-evo-indicators-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();

    // The venv with pymoo (made once, reused while its pins stay the same).
    let venv = Command::new("bash")
        .arg(root.join("scripts/pymoo_venv.sh"))
        .output()
        .expect("bash runs");
    assert!(
        venv.status.success(),
        "scripts/pymoo_venv.sh failed: this test needs python3 with venv (Debian: apt-get \
         install python3-venv) and access to PyPI (HOAP_PYTHON picks another interpreter):\n{}",
        String::from_utf8_lossy(&venv.stderr)
    );
    let python = String::from_utf8_lossy(&venv.stdout).trim().to_string();

    let mut s = Stream(0x9E37_79B9_7F4A_7C15);
    let (mut set_cases, mut set_results) = (Vec::new(), Vec::new());
    for kind in TASKS {
        let (spec, d) = task(kind);
        let front = spec.true_front().expect("a true front");
        let reference = reference(&d);
        for (what, points) in point_sets(&mut s, &front, &reference) {
            let (hv, igd) = ours(&d, &points, &front);
            assert!(hv.is_finite() && igd.is_finite(), "{} {what}", kind.name());
            set_cases.push(json!({
                "name": format!("{} {what}", kind.name()),
                "points": points,
                "reference": reference,
                "true_front": front,
            }));
            set_results.push(json!({"hypervolume": hv, "igd_plus": igd}));
        }
    }

    // Short runs of pymoo's NSGA-II, read back as `compare` reads them.
    let (mut run_cases, mut run_results) = (Vec::new(), Vec::new());
    for (kind, genes) in [
        (TaskKind::Zdt1, 30),
        (TaskKind::Zdt3, 30),
        (TaskKind::Dtlz2, 12),
    ] {
        let out = dir.join(kind.name());
        let run = Command::new(&python)
            .arg(root.join("scripts/pymoo_nsga2.py"))
            .arg(&out)
            .args([kind.name(), &genes.to_string(), "1", "100", "80"])
            .output()
            .expect("python runs");
        assert!(
            run.status.success(),
            "scripts/pymoo_nsga2.py {}: {}",
            kind.name(),
            String::from_utf8_lossy(&run.stderr)
        );
        let run_dir = out.join("pymoo-nsga2-s1");
        let runs = load_runs(std::slice::from_ref(&run_dir)).expect("compare reads a pymoo run");
        assert_eq!(runs[0].algorithm(), "pymoo-nsga2");
        assert_eq!(runs[0].rows.len(), 81 * 100);
        let report = compare(&runs, &Default::default()).expect("compare");
        let values = &report.runs[0].values;
        let (spec, d) = task(kind);
        let front = spec.true_front().unwrap();
        let population = read_points(&run_dir.join("population.csv"));
        assert_eq!(population.len(), 100);
        let (hv, igd) = ours(&d, &population, &front);
        // Not the trivial case: the final population dominates part of the
        // reference box.
        assert!(
            hv > 0.0,
            "{}: pymoo's run reached no hypervolume",
            kind.name()
        );
        run_cases.push(json!({
            "dir": run_dir,
            "task": kind.name(),
            "objectives": d.objectives.iter().map(|o| o.name.clone()).collect::<Vec<_>>(),
            "reference": reference(&d),
            "true_front": front,
        }));
        run_results.push(json!({
            "hypervolume": values["hypervolume"],
            "igd_plus": values["igd_plus"],
            "population_hypervolume": hv,
            "population_igd_plus": igd,
        }));
    }

    let cases: Value = json!({"sets": set_cases, "runs": run_cases});
    let results: Value = json!({"sets": set_results, "runs": run_results});
    let stdout = common::check_with_script("check_indicators.sh", &dir, &cases, &results, &[]);
    // The script names every group it checked: both indicators in 2 and 3
    // dimensions, and every pymoo run.
    for group in [
        "hv 2-D",
        "igd_plus 2-D",
        "hv 3-D",
        "igd_plus 3-D",
        "hv zdt1 run",
        "igd_plus zdt3 run",
        "hv dtlz2 run",
        "igd_plus dtlz2 run",
    ] {
        assert!(
            stdout.contains(&format!("ok {group}:")),
            "{group} not checked:\n{stdout}"
        );
    }
    println!("{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
