//! Robots that differ (issue 26), through the real binaries: a run scored on
//! a sample of robots gives the same evaluations on the process pool's
//! evaluators as on threads, and after a stop and resume; its evaluations.csv
//! holds every robot's values, which pandas reads by name (the interpreter is
//! `$HOAP_PYTHON`, else /usr/bin/python3, with pandas, as `.ci/run` installs); `evaluate --robots` tests a motion on a
//! population; bad `[robots]` tables and flags exit 2 naming the field.

use hoap_tests::{RunFlags, describe, front, hoap_evo, output, repo_root, scratch_dir};
use std::path::Path;

const ROBOTS_TOML: &str = "[robots]\ncount = 3\nseed = 4\naggregate = \"worst\"\n";

fn kick_on_robots<'a>(generations: usize, backend: &'a str) -> RunFlags<'a> {
    RunFlags {
        task: "kick",
        algorithm: "ga",
        islands: 1,
        population: 5,
        generations,
        seed: 3,
        backend,
        evaluators: 2,
    }
}

fn run(flags: RunFlags, config: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    output(
        hoap_evo()
            .args(flags.args(out))
            .arg("--config")
            .arg(config)
            .args(extra),
    )
}

fn evaluations(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("evaluations.csv")).unwrap()
}

#[test]
fn robots_are_the_same_on_every_evaluator_and_after_a_resume() {
    let root = scratch_dir("robots-run");
    std::fs::create_dir_all(&root).unwrap();
    let config = root.join("robots.toml");
    std::fs::write(&config, ROBOTS_TOML).unwrap();
    let (threads, pool, stopped) = (
        root.join("threads"),
        root.join("pool"),
        root.join("stopped"),
    );
    let o = run(kick_on_robots(2, "threads"), &config, &threads, &[]);
    assert!(o.status.success(), "{}", describe(&o));
    let o = run(kick_on_robots(2, "processes"), &config, &pool, &[]);
    assert!(o.status.success(), "{}", describe(&o));
    let o = run(
        kick_on_robots(2, "processes"),
        &config,
        &stopped,
        &["--stop-after", "1"],
    );
    assert_eq!(o.status.code(), Some(130), "{}", describe(&o));
    let o = output(hoap_evo().arg("resume").arg(&stopped));
    assert!(o.status.success(), "{}", describe(&o));

    // Every evaluation, robot by robot, is the same on two evaluator
    // processes as on threads, and after the resume.
    assert_eq!(evaluations(&threads), evaluations(&pool));
    assert_eq!(evaluations(&threads), evaluations(&stopped));
    assert_eq!(front(&threads), front(&pool));
    assert_eq!(front(&threads), front(&stopped));

    // The columns: the aggregate, then each robot's own values; the worst
    // case is the least r and the greatest V_max of the three.
    let mut csv = csv::Reader::from_path(threads.join("evaluations.csv")).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    for k in 0..3 {
        for v in ["ball_distance_m", "chest_vmax_mps", "fell"] {
            col(&format!("robot{k}.{v}"));
        }
    }
    assert!(!header.iter().any(|h| h.starts_with("robot3.")));
    let mut ok = 0;
    for row in csv.records() {
        let row = row.unwrap();
        if &row[col("status")] != "ok" {
            continue;
        }
        ok += 1;
        let num = |name: &str| row[col(name)].parse::<f64>().unwrap();
        let r: Vec<f64> = (0..3)
            .map(|k| num(&format!("robot{k}.ball_distance_m")))
            .collect();
        let v: Vec<f64> = (0..3)
            .map(|k| num(&format!("robot{k}.chest_vmax_mps")))
            .collect();
        assert_eq!(
            num("ball_distance_m"),
            r.iter().copied().fold(f64::INFINITY, f64::min)
        );
        assert_eq!(num("chest_vmax_mps"), v.iter().copied().fold(0.0, f64::max));
        for k in 0..3 {
            assert_eq!(num(&format!("robot{k}.fell")), 0.0);
        }
    }
    assert!(ok > 0, "no genome stood on all three robots");

    // `evaluate --robots 3 --seed 4` of the run's best motion plays it on
    // the run's own three robots: their values are the best row's.
    let mut csv = csv::Reader::from_path(threads.join("evaluations.csv")).unwrap();
    let best = csv
        .records()
        .map(Result::unwrap)
        .filter(|r| &r[col("status")] == "ok")
        .max_by(|a, b| {
            let f = |r: &csv::StringRecord| r[col("fitness")].parse::<f64>().unwrap();
            f(a).total_cmp(&f(b))
        })
        .unwrap();
    let o = output(
        hoap_evo()
            .args(["--json", "evaluate"])
            .arg(threads.join("best.motion.toml"))
            .args(["--robots", "3", "--seed", "4"]),
    );
    assert!(o.status.success(), "{}", describe(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in 0..3 {
        for (i, v) in ["ball_distance_m", "chest_vmax_mps", "fell"]
            .iter()
            .enumerate()
        {
            let want: f64 = best[col(&format!("robot{k}.{v}"))].parse().unwrap();
            let got = e["per_robot"][k][i].as_f64().unwrap();
            assert!(
                (got - want).abs() < 1e-6,
                "robot {k} {v}: evaluate {got}, the run {want}"
            );
        }
    }
    // pandas reads the per-robot columns by name, as numbers (a lethal
    // genome's cells empty: NaN), and finds the aggregate in them.
    let python = std::env::var("HOAP_PYTHON").unwrap_or_else(|_| "/usr/bin/python3".into());
    let script = r#"
import sys
import pandas as pd
d = pd.read_csv(sys.argv[1])
cols = [f"robot{k}.{v}" for k in range(3) for v in ("ball_distance_m", "chest_vmax_mps", "fell")]
assert all(pd.api.types.is_float_dtype(d[c]) for c in cols), d[cols].dtypes
ok = d[d.status == "ok"]
r = ok[[f"robot{k}.ball_distance_m" for k in range(3)]].min(axis=1)
assert len(ok) > 0 and (r == ok.ball_distance_m).all()
lethal = d[d.status == "lethal"]
assert lethal[cols].isna().all().all()
print(len(d), "rows,", len(ok), "ok")
"#;
    let o = output(
        std::process::Command::new(&python)
            .args(["-c", script])
            .arg(threads.join("evaluations.csv")),
    );
    assert!(o.status.success(), "pandas ({python}): {}", describe(&o));
    let config_toml = std::fs::read_to_string(threads.join("config.toml")).unwrap();
    assert!(config_toml.contains("[robots]") && config_toml.contains("count = 3"));
    let _ = std::fs::remove_dir_all(&root);
}

fn evaluate_on(n: &str, seed: &str) -> serde_json::Value {
    let kick = repo_root().join("models/motions/kick.toml");
    let o = output(
        hoap_evo()
            .args(["--json", "evaluate"])
            .arg(&kick)
            .args(["--robots", n, "--seed", seed]),
    );
    assert!(o.status.success(), "{}", describe(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn evaluate_on_a_population_reports_who_stands_the_quantiles_and_the_worst() {
    let six = evaluate_on("6", "3");
    assert_eq!(six["status"], "ok", "{six}");
    assert_eq!(six["robots"], 6);
    let per_robot = six["per_robot"].as_array().unwrap();
    assert_eq!(per_robot.len(), 6);
    let standing = per_robot.iter().filter(|r| r[2] == 0.0).count();
    assert_eq!(six["standing"], standing);
    let objectives = six["objectives"].as_array().unwrap();
    assert_eq!(objectives[0]["name"], "ball_distance_m");
    let all: Vec<f64> = serde_json::from_value(objectives[0]["all"].clone()).unwrap();
    assert_eq!(all.len(), six["quantiles"].as_array().unwrap().len());
    let r: Vec<f64> = per_robot.iter().map(|v| v[0].as_f64().unwrap()).collect();
    assert_eq!(all[0], r.iter().copied().fold(f64::INFINITY, f64::min));
    assert_eq!(*all.last().unwrap(), r.iter().copied().fold(0.0, f64::max));
    assert!(all.windows(2).all(|w| w[0] <= w[1]), "{all:?}");
    let worst = six["worst"].as_u64().unwrap() as usize;
    if standing == 6 {
        assert_eq!(r[worst], all[0]);
    } else {
        assert_eq!(per_robot[worst][2], 1.0);
    }
    for key in ["mass_factor", "sole_friction", "latency_steps", "pushes"] {
        assert!(six["worst_parameters"].get(key).is_some(), "{six}");
    }
    // Robot k is a function of (seed, k): the first six of twelve robots,
    // played in other parts with other plans, are these six robots.
    let twelve = evaluate_on("12", "3");
    assert_eq!(
        twelve["per_robot"].as_array().unwrap()[..6],
        per_robot[..],
        "robots 0-5 of a sample of 12"
    );
    assert_ne!(evaluate_on("6", "4")["per_robot"], six["per_robot"]);
}

#[test]
fn bad_robots_tables_and_flags_exit_2_naming_the_field() {
    let root = scratch_dir("robots-bad");
    std::fs::create_dir_all(&root).unwrap();
    let kick = repo_root().join("models/motions/kick.toml");
    let refused = |o: std::process::Output, needle: &str| {
        assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "expected {needle:?} in: {err}");
    };
    for (flags, needle) in [
        (vec!["--robots", "0"], "--robots"),
        (vec!["--robots", "3", "--scale", "11"], "--scale"),
        (vec!["--seed", "3"], "--robots"),
        (vec!["--robots", "3", "--task", "sit"], "nominal robot only"),
    ] {
        refused(
            output(hoap_evo().arg("evaluate").arg(&kick).args(&flags)),
            needle,
        );
    }
    // `view --robots` plays a motion file on robots, not a directory.
    refused(
        output(
            hoap_evo()
                .args(["view", "--no-open", "--robots", "3"])
                .arg(&root),
        ),
        "not a motion file",
    );
    for (i, (text, needle)) in [
        ("[robots]\ncount = 17\n", "robots.count"),
        ("[robots]\ncount = 2\nquantile = 0.0\n", "robots.quantile"),
        ("[robots]\nscale = -1.0\n", "robots.scale"),
        (
            "[robots]\ncount = 2\n[robots.ranges]\npush_n = -1.0\n",
            "robots.ranges.push_n",
        ),
        ("[robots]\ncount = 2\n[robots.ranges]\nmass = 0.1\n", "mass"),
        (
            "task = \"sit\"\n[robots]\ncount = 2\n",
            "nominal robot only",
        ),
        (
            "task = \"zdt1\"\n[robots]\ncount = 2\n",
            "nominal robot only",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let config = root.join(format!("bad{i}.toml"));
        std::fs::write(&config, text).unwrap();
        let o = output(
            hoap_evo()
                .args([
                    "run",
                    "--backend",
                    "threads",
                    "--generations",
                    "1",
                    "--config",
                ])
                .arg(&config)
                .arg("--out")
                .arg(root.join(format!("run{i}"))),
        );
        refused(o, needle);
        assert!(
            !root
                .join(format!("run{i}"))
                .join("evaluations.csv")
                .exists()
        );
    }
    let _ = std::fs::remove_dir_all(&root);
}
