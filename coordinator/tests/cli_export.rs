//! `hoap-evo export` end to end: CSV files from a shipped motion, `--json`,
//! and a bad motion file reported with file, line and field (exit code 2).

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
}

fn motion(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models/motions")
        .join(name)
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hoap-evo-export-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn export_writes_csv_files_and_json_summary() {
    let out = temp_dir("kick");
    let output = bin()
        .arg("--json")
        .arg("export")
        .arg(motion("kick.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["feasible"], true);
    assert_eq!(json["frames"], 2201);
    assert!((json["duration_s"].as_f64().unwrap() - 4.4).abs() < 1e-9);
    assert!(json["max_zmp_error_m"].as_f64().unwrap() <= 1e-3);
    assert!(json["min_support_margin_m"].as_f64().unwrap() > 0.0);
    assert!(json["iterations"].as_u64().unwrap() >= 1);

    let joints = std::fs::read_to_string(out.join("joints.csv")).unwrap();
    let mut lines = joints.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 21);
    assert_eq!(header[0], "time");
    assert_eq!(header[1], "r_hip_yaw");
    assert_eq!(header[20], "l_elbow");
    assert_eq!(lines.count(), 2201);
    let waist = std::fs::read_to_string(out.join("waist.csv")).unwrap();
    assert_eq!(waist.lines().next().unwrap(), "time,x,y,z,roll,pitch,yaw");
    let zmp = std::fs::read_to_string(out.join("zmp.csv")).unwrap();
    assert!(
        zmp.lines()
            .next()
            .unwrap()
            .starts_with("time,zmp_desired_x,zmp_desired_y,zmp_computed_x")
    );
    assert_eq!(zmp.lines().count(), 2202);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_motion_file_names_file_line_and_field() {
    let dir = temp_dir("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(motion("stand.toml")).unwrap();
    let bad_line = text.lines().position(|l| l.starts_with("waist")).unwrap() + 1;
    let bad = text.replacen("height_m = 0.215", "height_m = 0.9", 1);
    let path = dir.join("bad.toml");
    std::fs::write(&path, bad).unwrap();
    let output = bin()
        .arg("export")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains(&format!("bad.toml:{bad_line}:")),
        "{stderr}"
    );
    assert!(stderr.contains("keyframe[0].waist.height_m"), "{stderr}");
    assert!(!dir.join("out").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_motion_file_is_bad_input() {
    let output = bin()
        .arg("export")
        .arg("/nonexistent/motion.toml")
        .arg("--out")
        .arg(temp_dir("none"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("/nonexistent/motion.toml"));
}

#[test]
fn infeasible_motion_is_bad_input_with_a_json_verdict() {
    let dir = temp_dir("infeasible");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(motion("kick.toml")).unwrap();
    // A swing foot at floor level: it would scrape the floor.
    let bad = text.replacen("h_m = 0.02", "h_m = 0.0", 1);
    assert_ne!(bad, text);
    let path = dir.join("scrape.toml");
    std::fs::write(&path, bad).unwrap();
    let output = bin()
        .arg("--json")
        .arg("export")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["feasible"], false);
    assert_eq!(json["reason"], "FeetInterpenetrate");
    assert!(String::from_utf8_lossy(&output.stderr).contains("infeasible"));
    std::fs::remove_dir_all(&dir).unwrap();
}
