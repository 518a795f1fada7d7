//! End to end: the README's main job — `hoap-evo run` with no flags and no
//! config file — writes every file of a run directory and evolves a kick that
//! sends the ball farther than the base motion it starts from.

use hoap_tests::{describe, hoap_evo, output, repo_root, scratch_dir};

fn json(cmd: &mut std::process::Command) -> serde_json::Value {
    let out = output(cmd);
    assert!(out.status.success(), "{}", describe(&out));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("json: {e}\n{}", describe(&out)))
}

#[test]
fn default_kick_moga_beats_its_base_motion_and_writes_every_file() {
    let base_motion = repo_root().join("models/motions/kick.toml");
    let base = json(hoap_evo().arg("evaluate").arg(&base_motion).arg("--json"));
    let base_r = base["ball_distance_m"]
        .as_f64()
        .expect("base ball distance");
    assert_eq!(base["fell"], false, "the base kick stands");

    let dir = scratch_dir("main-job").join("run");
    let summary = json(hoap_evo().args(["run", "--json", "--out"]).arg(&dir));
    assert_eq!(summary["task"], "kick");
    assert_eq!(summary["algorithm"], "moga");
    assert_eq!(summary["finished"], true);
    assert_eq!(summary["lost_evaluations"], 0);
    // Held to the default joint limits, and config.toml says so.
    assert_eq!(summary["limits"], "hoap1");
    let config = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    assert!(
        config.contains("[limits]\njoints = \"hoap1\"\nshare = 0.9\n"),
        "{config}"
    );
    for file in [
        "config.toml",
        "generations.csv",
        "front.json",
        "front.csv",
        "best.motion.toml",
        "fitness.svg",
        "front.svg",
    ] {
        let path = dir.join(file);
        let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} missing or empty", path.display());
    }
    let best_r = summary["best"]["ball_distance_m"].as_f64().expect("best r");
    assert!(
        best_r > base_r,
        "the evolved kick ({best_r:.3} m) must beat the base motion ({base_r:.3} m)"
    );

    // The best kick is a motion file that `evaluate` takes and that reproduces it.
    let best = json(
        hoap_evo()
            .arg("evaluate")
            .arg(dir.join("best.motion.toml"))
            .arg("--json"),
    );
    assert_eq!(best["fell"], false);
    let replayed = best["ball_distance_m"].as_f64().unwrap();
    assert!(
        (replayed - best_r).abs() < 1e-3,
        "best.motion.toml replays to {replayed} m, the run scored {best_r} m"
    );
}
