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
