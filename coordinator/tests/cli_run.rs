//! `hoap-evo run` and `hoap-evo resume` as a user types them (ZDT, threads
//! backend): exit codes, the --json summary, and a stopped-then-resumed run
//! writing the same front.json as a straight one.

use std::path::PathBuf;
use std::process::{Command, Output};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hoap-evo-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn hoap_evo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args(args)
        .output()
        .expect("hoap-evo runs")
}

fn run_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    run_args_for(out, "7", extra)
}

fn run_args_for<'a>(out: &'a str, generations: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "run",
        "--task",
        "zdt3",
        "--algorithm",
        "nsga2",
        "--backend",
        "threads",
        "--islands",
        "2",
        "--population",
        "10",
        "--generations",
        generations,
        "--seed",
        "9",
        "--out",
        out,
    ];
    v.extend_from_slice(extra);
    v
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn stop_and_resume_on_the_command_line_matches_a_straight_run() {
    let base = temp_dir("resume");
    let straight = base.join("straight");
    let stopped = base.join("stopped");
    let (s, t) = (straight.to_str().unwrap(), stopped.to_str().unwrap());

    let o = hoap_evo(&[&["--json"][..], &run_args(s, &[])].concat());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        summary["limits"].is_null(),
        "no joint limits for a ZDT run: {summary}"
    );
    for key in [
        "run_dir",
        "task",
        "algorithm",
        "generations",
        "evaluations",
        "wall_s",
        "best",
        "hypervolume",
        "hypervolume_reference",
        "fitness_formula",
        "front",
        "lost_evaluations",
        "retried_evaluations",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}: {summary}");
    }
    assert_eq!(summary["generations"], 7);
    assert_eq!(summary["evaluations"], 2 * 10 * 8);

    let o = hoap_evo(&run_args(t, &["--stop-after", "3"]));
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    // A stopped run still writes its partial outputs and its checkpoint.
    assert!(stopped.join("front.json").exists() && stopped.join("checkpoint.bin").exists());
    let o = hoap_evo(&["resume", t]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(straight.join("front.json")).unwrap(),
        std::fs::read(stopped.join("front.json")).unwrap()
    );

    // A second fresh run into the same directory is refused as bad input.
    let o = hoap_evo(&run_args(s, &[]));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("resume"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

/// A finished run of 4 generations extended by `resume --generations 7` is the
/// straight run of 7: the same front.json and evaluations.csv.
#[test]
fn resume_generations_extends_a_finished_run() {
    let base = temp_dir("extend");
    let straight = base.join("straight");
    let extended = base.join("extended");
    let (s, t) = (straight.to_str().unwrap(), extended.to_str().unwrap());
    let o = hoap_evo(&run_args(s, &[]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = hoap_evo(&run_args_for(t, "4", &[]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = hoap_evo(&["--json", "resume", t, "--generations", "7"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["generations"], 7);
    for file in ["front.json", "evaluations.csv"] {
        assert_eq!(
            std::fs::read(straight.join(file)).unwrap(),
            std::fs::read(extended.join(file)).unwrap(),
            "{file}"
        );
    }
    let config = std::fs::read_to_string(extended.join("config.toml")).unwrap();
    assert!(config.contains("generations = 7"), "{config}");
    // Shortening is refused, naming the flag, and changes nothing.
    let o = hoap_evo(&["resume", t, "--generations", "5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--generations") && stderr(&o).contains("7 generations done"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(extended.join("config.toml")).unwrap(),
        config
    );
    let _ = std::fs::remove_dir_all(&base);
}

/// `run --help` states the defaults a run without a configuration uses.
#[test]
fn run_help_shows_the_defaults() {
    let o = hoap_evo(&["run", "--help"]);
    let help = String::from_utf8_lossy(&o.stdout).into_owned();
    let d = hoap_coordinator::run::RunConfig::default();
    for (flag, value) in [
        ("--task", d.task.name().to_string()),
        ("--algorithm", d.algorithm.name().to_string()),
        ("--islands", d.islands.to_string()),
        ("--population", d.population.to_string()),
        ("--generations", d.generations.to_string()),
        ("--seed", d.seed.to_string()),
    ] {
        let line = help
            .lines()
            .find(|l| l.trim_start().starts_with(flag))
            .unwrap_or_else(|| panic!("no {flag} in {help}"));
        assert!(line.contains(&format!("[default: {value}]")), "{line}");
    }
}

#[test]
fn bad_input_exits_2_naming_the_place() {
    let base = temp_dir("bad");
    std::fs::create_dir_all(&base).unwrap();
    let config = base.join("run.toml");
    std::fs::write(&config, "task = \"zdt1\"\n\n[migration]\nintervall = 3\n").unwrap();
    let out = base.join("out");
    let o = hoap_evo(&[
        "run",
        "--config",
        config.to_str().unwrap(),
        "--backend",
        "threads",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains(&format!("{}:4:", config.display())) && e.contains("intervall"),
        "{e}"
    );

    let o = hoap_evo(&[
        "run",
        "--task",
        "zdt1",
        "--backend",
        "threads",
        "--population",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--population"), "{}", stderr(&o));

    let o = hoap_evo(&["run", "--task", "walk", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("unknown task 'walk'") && e.contains("kick, sit, dance, zdt1, zdt2, zdt3"),
        "{e}"
    );
    assert!(!out.exists(), "a refused run made {}", out.display());

    let o = hoap_evo(&["resume", base.join("nothing").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("config.toml"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

/// `hoap-evo` run in `cwd`.
fn hoap_evo_in(cwd: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("hoap-evo runs")
}

#[test]
fn config_paths_resolve_against_the_config_file_and_run_dirs_store_them_absolute() {
    let base = temp_dir("paths");
    for d in ["configs", "motions", "elsewhere", "other"] {
        std::fs::create_dir_all(base.join(d)).unwrap();
    }
    let repo_motion = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/motions/kick.toml");
    std::fs::copy(&repo_motion, base.join("motions/base.toml")).unwrap();
    std::fs::write(
        base.join("configs/run.toml"),
        "task = \"kick\"\nalgorithm = \"ga\"\nislands = 1\npopulation = 2\ngenerations = 0\n\
         backend = \"threads\"\nevaluators = 2\n[kick]\nmotion = \"../motions/base.toml\"\n",
    )
    .unwrap();
    // From a working directory where "../motions/base.toml" names nothing.
    let elsewhere = base.join("elsewhere");
    let o = hoap_evo_in(
        &elsewhere,
        &["run", "--config", "../configs/run.toml", "--out", "r1"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let stored = std::fs::read_to_string(elsewhere.join("r1/config.toml")).unwrap();
    let want = std::fs::canonicalize(base.join("motions/base.toml")).unwrap();
    assert!(want.is_absolute());
    assert!(
        stored.contains(&format!("motion = {:?}", want.display().to_string())),
        "config.toml does not hold the absolute path {}:\n{stored}",
        want.display()
    );
    // The run directory's config.toml works from any other directory.
    let run_config = elsewhere.join("r1/config.toml");
    let out = base.join("other/r2");
    let o = hoap_evo_in(
        std::path::Path::new("/"),
        &[
            "--json",
            "run",
            "--config",
            run_config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("config.toml")).unwrap(),
        stored
    );
    assert_eq!(
        std::fs::read(out.join("front.json")).unwrap(),
        std::fs::read(elsewhere.join("r1/front.json")).unwrap()
    );
    // A missing file is bad input at the config file's line and field.
    std::fs::write(
        base.join("configs/missing.toml"),
        "task = \"kick\"\n[kick]\nmotion = \"../motions/none.toml\"\n",
    )
    .unwrap();
    let o = hoap_evo_in(
        &elsewhere,
        &["run", "--config", "../configs/missing.toml", "--out", "r3"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("configs/missing.toml:3:10: kick.motion: "),
        "{e}"
    );
    assert!(e.contains("none.toml"), "{e}");
    assert!(!elsewhere.join("r3").exists());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn progress_lines_follow_evaluations_and_stay_rate_limited() {
    let dir = temp_dir("progress");
    let d = dir.to_str().unwrap();
    // 2 islands of 10 (run_args): batches of 20 evaluations; stderr is no
    // terminal here, so progress is log lines. The whole run takes well under
    // LOG_INTERVAL (5 s): the first evaluation's line and the last
    // generation's, nothing between.
    let o = hoap_evo(&run_args_for(d, "3", &[]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("evaluations: gen "))
        .collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(lines[0].contains("1 evaluations: gen 0/3 1/20,"), "{err}");
    assert!(lines[1].contains("80 evaluations: gen 3/3 done,"), "{err}");
    // ZDT has neither headline nor fitness: the whole run's archive hypervolume.
    assert!(lines[1].contains(", hv 0."), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The header of a CSV file (its first line, split on commas).
fn header(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let first = text.lines().next().unwrap_or_default();
    first.split(',').map(str::to_string).collect()
}

#[test]
fn no_task_repeats_a_column_in_its_run_files() {
    let base = temp_dir("columns");
    for kind in hoap_tasks::TaskKind::ALL {
        let task = kind.name();
        let algorithm = match task {
            "kick" => "moga",
            "sit" => "ga",
            _ => "nsga2",
        };
        let robot_task = matches!(task, "kick" | "sit" | "dance");
        let dir = base.join(task);
        let d = dir.to_str().unwrap();
        let o = hoap_evo(&[
            "run",
            "--task",
            task,
            "--algorithm",
            algorithm,
            "--backend",
            "threads",
            "--islands",
            "1",
            "--population",
            "2",
            "--generations",
            "1",
            "--seed",
            "3",
            "--out",
            d,
        ]);
        assert_eq!(o.status.code(), Some(0), "{task}: {}", stderr(&o));
        for file in ["front.csv", "evaluations.csv", "generations.csv"] {
            let names = header(&dir.join(file));
            let mut unique = names.clone();
            unique.sort();
            unique.dedup();
            assert_eq!(
                unique.len(),
                names.len(),
                "{task} {file} repeats a column: {names:?}"
            );
        }
        let front = header(&dir.join("front.csv"));
        let robot_metric = front.iter().any(|c| c == "max_tracking_error_rad");
        assert_eq!(robot_metric, robot_task, "{task}: {front:?}");
        if !robot_task {
            assert!(
                !front
                    .iter()
                    .any(|c| c == "ball_distance_m" || c == "fitness"),
                "{front:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// A kick run under `[limits]` tight enough that some genomes ask too much
/// of a joint: those are lethal for the joint's speed or torque, with the
/// joint, the time, the value and the limit in evaluations.csv.
#[test]
fn a_run_under_limits_records_what_each_over_limit_genome_asked() {
    let dir = temp_dir("limits");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("limits.toml");
    std::fs::write(
        &config,
        "task = \"kick\"\nalgorithm = \"ga\"\n[limits]\njoints = \"hoap1\"\nshare = 0.35\n",
    )
    .unwrap();
    let out = dir.join("run");
    let o = hoap_evo(&[
        "run",
        "--config",
        config.to_str().unwrap(),
        "--backend",
        "threads",
        "--islands",
        "1",
        "--population",
        "8",
        "--generations",
        "1",
        "--seed",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut csv = csv::Reader::from_path(out.join("evaluations.csv")).unwrap();
    let reason = csv
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "reason")
        .unwrap();
    let reasons: Vec<String> = csv
        .records()
        .map(|r| r.unwrap()[reason].to_string())
        .filter(|r| r.starts_with("JointSpeed") || r.starts_with("JointTorque"))
        .collect();
    assert!(
        !reasons.is_empty(),
        "no genome went over 35 % of the limits"
    );
    for r in &reasons {
        assert!(
            r.contains(": joint ") && r.contains(" s, ") && r.contains(" over "),
            "{r}"
        );
    }
    let config_toml = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(config_toml.contains("[limits]"), "{config_toml}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run directory written before `hoap1` became the default has no
/// `[limits]` table in its config.toml (it was left out at its default,
/// `none`): `resume` reads it as the unlimited run it was, its checkpoint's
/// hash matches, and it continues to the front a straight run writes. A
/// config.toml whose table was changed to `hoap1` is another configuration:
/// its checkpoint refuses it.
#[test]
fn a_run_directory_without_a_limits_table_resumes_unlimited() {
    let base = temp_dir("legacy-limits");
    let config = base.join("none.toml");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::write(&config, "[limits]\njoints = \"none\"\n").unwrap();
    let c = config.to_str().unwrap();
    let table = "\n[limits]\njoints = \"none\"\nshare = 0.9\n";
    let stopped = |name: &str| {
        let dir = base.join(name);
        let o = hoap_evo(&run_args(
            dir.to_str().unwrap(),
            &["--config", c, "--stop-after", "2"],
        ));
        assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
        let written = std::fs::read_to_string(dir.join("config.toml")).unwrap();
        assert!(written.contains(table), "{written}");
        (dir, written)
    };
    let straight = base.join("straight");
    let o = hoap_evo(&run_args(straight.to_str().unwrap(), &["--config", c]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    // As an older hoap-evo wrote it: no [limits] table.
    let (old, written) = stopped("old");
    std::fs::write(old.join("config.toml"), written.replace(table, "")).unwrap();
    let o = hoap_evo(&["resume", old.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("no [limits] table"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(straight.join("front.json")).unwrap(),
        std::fs::read(old.join("front.json")).unwrap()
    );

    // The table turned to hoap1: not the run the checkpoint holds.
    let (limited, written) = stopped("limited");
    let hoap1 = written.replace("joints = \"none\"", "joints = \"hoap1\"");
    std::fs::write(limited.join("config.toml"), hoap1).unwrap();
    let o = hoap_evo(&["resume", limited.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}
