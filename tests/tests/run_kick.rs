//! End to end: the kick optimisation through the real binaries (issue 6).
//! The same config and seed must give byte-identical front.json whatever the
//! backend, the number of evaluators, or a stop and resume; the run directory
//! holds every file, and best.motion.toml is a motion `hoap-evo evaluate` and
//! `hoap-evo export` take.

use hoap_tests::{RunFlags, describe, front, hoap_evo, output, scratch_dir};
use std::path::Path;

/// A tiny kick MOGA run: small enough for CI, big enough to breed.
fn kick(generations: usize, backend: &str, evaluators: usize) -> RunFlags<'_> {
    RunFlags {
        task: "kick",
        algorithm: "moga",
        islands: 2,
        population: 4,
        generations,
        seed: 7,
        backend,
        evaluators,
    }
}

fn run_kick(flags: RunFlags, out: &Path) -> serde_json::Value {
    let o = output(hoap_evo().args(flags.args(out)));
    assert!(o.status.success(), "{}", describe(&o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("json: {e}\n{}", describe(&o)))
}

fn f64_of(v: &serde_json::Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"))
}

#[test]
fn kick_front_is_identical_across_backends_and_evaluator_counts() {
    let root = scratch_dir("kick-backends");
    let one = root.join("one");
    let two = root.join("two");
    let threads = root.join("threads");
    let s1 = run_kick(kick(1, "processes", 1), &one);
    let s2 = run_kick(kick(1, "processes", 2), &two);
    let st = run_kick(kick(1, "threads", 2), &threads);
    for s in [&s1, &s2, &st] {
        assert_eq!(s["finished"], true, "{s}");
        assert_eq!(s["generations"], 1, "{s}");
        assert_eq!(s["evaluations"], 2 * 4 * 2, "{s}");
        assert_eq!(s["lost_evaluations"], 0, "{s}");
    }
    // A front of at least one feasible kick, the same everywhere.
    let parsed: serde_json::Value = serde_json::from_slice(&front(&one)).expect("front.json");
    let members = parsed["front"].as_array().expect("front.json has a front");
    assert!(!members.is_empty(), "empty front: {parsed}");
    assert_eq!(
        members[0]["genes"].as_array().map(Vec::len),
        Some(41),
        "kick genomes have 41 genes"
    );
    assert_eq!(front(&one), front(&two), "1 vs 2 evaluators");
    assert_eq!(front(&one), front(&threads), "process pool vs threads");
    assert_eq!(s1["front"], st["front"]);
    assert_eq!(s1["best"], s2["best"]);
    for f in [
        "config.toml",
        "generations.csv",
        "front.json",
        "front.csv",
        "best.motion.toml",
        "fitness.svg",
        "front.svg",
    ] {
        let len = std::fs::metadata(one.join(f))
            .unwrap_or_else(|e| panic!("{f} missing in the run directory: {e}"))
            .len();
        assert!(len > 0, "{f} is empty");
    }
    let csv = std::fs::read_to_string(one.join("generations.csv")).unwrap();
    // Header + (generation 0 and 1) x 2 islands.
    assert_eq!(csv.lines().count(), 1 + 2 * 2, "{csv}");
    for svg in ["fitness.svg", "front.svg"] {
        let text = std::fs::read_to_string(one.join(svg)).unwrap();
        assert!(text.contains("<svg"), "{svg} is not an SVG");
    }

    // best.motion.toml is a motion file: `evaluate` reproduces the best kick...
    let best = one.join("best.motion.toml");
    let o = output(
        hoap_evo()
            .args(["--json", "evaluate", "--task", "kick"])
            .arg(&best),
    );
    assert!(o.status.success(), "{}", describe(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).expect("evaluate --json");
    assert_eq!(e["status"], "ok", "{e}");
    for (key, got) in [
        ("ball_distance_m", &e["ball_distance_m"]),
        ("chest_vmax_mps", &e["chest_vmax_mps"]),
    ] {
        let want = f64_of(&s1["best"][key], key);
        let got = f64_of(got, key);
        assert!(
            (got - want).abs() < 1e-6,
            "{key}: evaluate of best.motion.toml {got}, the run's best {want}"
        );
    }
    // ... and `export` plans it into trajectories.
    let exported = root.join("export");
    let o = output(
        hoap_evo()
            .arg("export")
            .arg(&best)
            .arg("--out")
            .arg(&exported),
    );
    assert!(o.status.success(), "{}", describe(&o));
    for f in ["joints.csv", "waist.csv", "zmp.csv"] {
        let rows = std::fs::read_to_string(exported.join(f))
            .unwrap_or_else(|e| panic!("export wrote no {f}: {e}"))
            .lines()
            .count();
        assert!(rows > 100, "{f} has {rows} lines");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn kick_stopped_and_resumed_writes_the_front_of_a_straight_run() {
    let root = scratch_dir("kick-resume");
    let straight = root.join("straight");
    let stopped = root.join("stopped");
    run_kick(kick(2, "threads", 2), &straight);

    let o = output(
        hoap_evo()
            .args(kick(2, "processes", 2).args(&stopped))
            .args(["--stop-after", "1"]),
    );
    assert_eq!(o.status.code(), Some(130), "{}", describe(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(s["finished"], false, "{s}");
    assert_eq!(s["generations"], 1, "{s}");
    assert!(stopped.join("checkpoint.bin").exists());
    let o = output(hoap_evo().args(["--json", "resume"]).arg(&stopped));
    assert!(o.status.success(), "{}", describe(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(s["finished"], true, "{s}");
    assert_eq!(s["generations"], 2, "{s}");
    assert_eq!(s["evaluations"], 2 * 4 * 3, "{s}");
    assert_eq!(front(&straight), front(&stopped), "resumed vs straight");
    let _ = std::fs::remove_dir_all(&root);
}
