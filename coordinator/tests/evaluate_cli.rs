//! `hoap-evo evaluate` and `hoap-evo stability` as a user runs them.

use std::process::Command;

fn motions() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/motions")
}

fn evaluate_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_same_motion_gives_bit_identical_metrics_in_two_processes() {
    let kick = motions().join("kick.toml");
    let args = ["--json", "evaluate", kick.to_str().unwrap()];
    let mut a = evaluate_json(&args);
    let mut b = evaluate_json(&args);
    assert_eq!(a["status"], "ok");
    assert!(a["ball_distance_m"].as_f64().unwrap() > 0.1);
    // CPU time is a measured cost, not a result.
    a.as_object_mut().unwrap().remove("cpu_s");
    b.as_object_mut().unwrap().remove("cpu_s");
    // serde_json prints the shortest round-trip form of every f64: equal text is equal bits.
    assert_eq!(a.to_string(), b.to_string());
}

#[test]
fn trace_writes_joints_zmp_and_com() {
    let dir = std::env::temp_dir().join(format!("hoap-evo-trace-{}", std::process::id()));
    let stand = motions().join("stand.toml");
    let v = evaluate_json(&[
        "--json",
        "evaluate",
        stand.to_str().unwrap(),
        "--trace",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(v["fell"], false);
    for f in ["joints.csv", "zmp.csv", "com.csv"] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines.len() as u64 > v["sim_steps"].as_u64().unwrap() / 2,
            "{f}"
        );
    }
    let joints = std::fs::read_to_string(dir.join("joints.csv")).unwrap();
    assert!(joints.starts_with("time,r_hip_yaw,"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_malformed_motion_file_is_an_input_error() {
    let dir = std::env::temp_dir().join(format!("hoap-evo-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[[keyframe]]\ntime_s = 0.0\nsupport = \"both\"\nwaist = { height_m = \"tall\" }\n",
    )
    .unwrap();
    for path in [bad.clone(), dir.join("missing.toml")] {
        let out = Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
            .args(["evaluate", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(path.file_name().unwrap().to_str().unwrap()),
            "{err}"
        );
    }
    let out = Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args(["stability", "--trials", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stability_favours_the_zmp_method() {
    let v = evaluate_json(&["--json", "stability", "--trials", "12", "--seed", "3"]);
    let rows = v["rows"].as_array().unwrap();
    let rate = |name: &str| {
        rows.iter().find(|r| r["method"] == name).unwrap()["rate_percent"]
            .as_f64()
            .unwrap()
    };
    assert!(rate("zmp: total") >= 75.0, "{v}");
    assert!(rate("3dcg") <= 25.0, "{v}");
    let split: u64 = ["zmp: both feet", "zmp: right foot", "zmp: left foot"]
        .iter()
        .map(|n| {
            rows.iter().find(|r| r["method"] == *n).unwrap()["trials"]
                .as_u64()
                .unwrap()
        })
        .sum();
    assert_eq!(split, 12);
}

/// `--servo` and `--ball` choose the models, the report names them, and the
/// tracking metrics show the executed motion against the planned one.
#[test]
fn servo_and_ball_profiles_are_chosen_on_the_command_line() {
    let kick = motions().join("kick.toml");
    let kick = kick.to_str().unwrap();
    let toy = evaluate_json(&["--json", "evaluate", kick]);
    assert_eq!(toy["servo"], "hoap1");
    assert_eq!(toy["ball"], "toy");
    let golf = evaluate_json(&[
        "--json", "evaluate", kick, "--servo", "paper", "--ball", "golf",
    ]);
    assert_eq!(golf["servo"], "paper");
    assert_eq!(golf["ball"], "golf");
    for e in [&toy, &golf] {
        assert_eq!(e["status"], "ok", "{e}");
        // kick.toml is slow: the servos follow it closely and the toe meets
        // the ball at the planned speed.
        let tracking = e["max_tracking_error_rad"].as_f64().unwrap();
        assert!(tracking > 0.0 && tracking < 0.05, "{tracking}");
        let planned = e["toe_speed_planned_mps"].as_f64().unwrap();
        let simulated = e["toe_speed_simulated_mps"].as_f64().unwrap();
        assert!(planned > 0.1, "{planned}");
        assert!(
            (simulated / planned - 1.0).abs() < 0.1,
            "{simulated} against {planned}"
        );
    }
    // Another ball, another distance: the golf ball on a green rolls v^2/2a.
    let (r_toy, r_golf) = (
        toy["ball_distance_m"].as_f64().unwrap(),
        golf["ball_distance_m"].as_f64().unwrap(),
    );
    assert!((r_toy - r_golf).abs() > 0.05, "{r_toy} {r_golf}");

    let sit = motions().join("sit.toml");
    for (args, says) in [
        (
            vec![
                "evaluate",
                sit.to_str().unwrap(),
                "--task",
                "sit",
                "--ball",
                "golf",
            ],
            "--ball: the sit task has no ball",
        ),
        (
            vec!["evaluate", kick, "--servo", "warp"],
            "unknown servo profile 'warp' (one of: hoap1, paper)",
        ),
        (
            vec!["evaluate", kick, "--ball", "beach"],
            "unknown ball 'beach' (one of: toy, golf)",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

#[test]
fn evaluating_the_dance_file_is_the_dance_task_on_its_seed_genome_bit_for_bit() {
    let task = hoap_tasks::DanceTask::builtin();
    let d = task.describe();
    let e = task.evaluate(&task.seed_genome().unwrap());
    let out = Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args([
            "--json",
            "evaluate",
            "models/motions/dance.toml",
            "--task",
            "dance",
        ])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["task"], "dance");
    assert_eq!(j["status"], "ok");
    assert_eq!(j["sim_steps"].as_u64(), Some(e.sim_steps));
    let bits = |v: &serde_json::Value| v.as_f64().map(f64::to_bits);
    let objectives: Vec<Option<u64>> = j["objectives"]
        .as_array()
        .unwrap()
        .iter()
        .map(bits)
        .collect();
    let want: Vec<Option<u64>> = e.objectives.iter().map(|v| Some(v.to_bits())).collect();
    assert_eq!(objectives, want, "{j}");
    for (o, v) in d.objectives.iter().zip(&e.objectives) {
        assert_eq!(bits(&j[&o.name]), Some(v.to_bits()), "{}", o.name);
    }
    assert_eq!(d.metrics.len(), e.metrics.len());
    for (m, v) in d.metrics.iter().zip(&e.metrics) {
        assert_eq!(bits(&j[&m.name]), Some(v.to_bits()), "{}: {j}", m.name);
    }
}

/// `evaluate` holds the plan to a run's default limits (`hoap1`): the
/// paper-servo GA's best kick (20.6 rad/s at the right hip pitch) is lethal,
/// with the joint, the time, the value and the limit, and its planned peaks
/// are reported all the same; `--limits none` (the paper's planner) plays it.
/// A bad value is exit 2, naming the flag's choices.
#[test]
fn evaluate_holds_the_plan_to_the_limits_unless_told_none() {
    let best = motions().join("unlimited/kick_paper_best.toml");
    let best = best.to_str().unwrap();
    let limited = evaluate_json(&["--json", "evaluate", best]);
    assert_eq!(limited["limits"], "hoap1");
    assert_eq!(limited["status"], "lethal", "{limited}");
    let detail = limited["detail"].as_str().unwrap();
    assert!(
        detail.starts_with("JointSpeed: r_hip_pitch at 1.6")
            && detail.contains("over the limit 4.500"),
        "{detail}"
    );
    assert_eq!(limited["planned_max_joint_speed_joint"], "r_hip_pitch");
    assert!(limited["planned_max_joint_speed_rad_s"].as_f64().unwrap() > 20.0);
    assert!(limited.get("ball_distance_m").is_none(), "never simulated");
    let free = evaluate_json(&[
        "--json", "evaluate", best, "--limits", "none", "--servo", "paper",
    ]);
    assert_eq!(free["limits"], "none");
    assert_eq!(free["status"], "ok", "{free}");
    assert!(free["ball_distance_m"].as_f64().unwrap() > 1.0, "{free}");
    // The shipped kick is within them either way, with the same result.
    let kick = motions().join("kick.toml");
    let kick = kick.to_str().unwrap();
    let mut a = evaluate_json(&["--json", "evaluate", kick]);
    let mut b = evaluate_json(&["--json", "evaluate", kick, "--limits", "none"]);
    assert_eq!(a["status"], "ok");
    for v in [&mut a, &mut b] {
        let o = v.as_object_mut().unwrap();
        o.remove("cpu_s");
        o.remove("limits");
    }
    assert_eq!(a, b);
    let out = Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args(["evaluate", kick, "--limits", "hoap2"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--limits")
            && err.contains("unknown joint limits 'hoap2' (one of: hoap1, none)"),
        "{err}"
    );
}
