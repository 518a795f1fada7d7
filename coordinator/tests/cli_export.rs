//! `hoap-evo export` end to end: the controller files of a shipped motion
//! (units in the columns, derivatives consistent with the angles, unit
//! quaternions, the side file, the ROS JointTrajectory JSON), `--json`, and a
//! bad motion file reported with file, line and field (exit code 2).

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

/// The revolute joints of models/hoap1/hoap1.urdf, in file order, read
/// from the URDF text (not through hoap-models).
fn urdf_joint_names() -> Vec<String> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/hoap1/hoap1.urdf");
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| l.trim_start().starts_with("<joint ") && l.contains("type=\"revolute\""))
        .map(|l| l.split('"').nth(1).unwrap().to_string())
        .collect()
}

/// A CSV file as its header and its rows of numbers.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn export_kick(tag: &str) -> (PathBuf, serde_json::Value) {
    let out = temp_dir(tag);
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
    (out, serde_json::from_slice(&output.stdout).unwrap())
}

const DT: f64 = 0.002;
const FRAMES: usize = 2201;

#[test]
fn export_writes_csv_files_and_json_summary() {
    let (out, json) = export_kick("kick");
    assert_eq!(json["feasible"], true);
    assert_eq!(json["frames"], FRAMES);
    assert!((json["duration_s"].as_f64().unwrap() - 4.4).abs() < 1e-9);
    assert!(json["max_zmp_error_m"].as_f64().unwrap() <= 1e-3);
    assert!(json["min_support_margin_m"].as_f64().unwrap() > 0.0);
    assert!(json["iterations"].as_u64().unwrap() >= 1);

    let (waist, rows) = read_csv(&out.join("waist.csv"));
    assert_eq!(waist, ["t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"]);
    assert_eq!(rows.len(), FRAMES);
    for row in &rows {
        let norm = row[4..].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            (norm - 1.0).abs() < 1e-9,
            "quaternion of norm {norm}: {row:?}"
        );
        assert!(row[4] >= 0.0, "{row:?}");
    }
    assert!(
        rows.iter().any(|r| r[5].abs() + r[6].abs() > 1e-3),
        "the waist never tilts"
    );
    let (zmp, rows) = read_csv(&out.join("zmp.csv"));
    assert_eq!(
        zmp,
        [
            "t_s",
            "zmp_desired_x_m",
            "zmp_desired_y_m",
            "zmp_computed_x_m",
            "zmp_computed_y_m",
            "com_x_m",
            "com_y_m",
            "com_z_m"
        ]
    );
    assert_eq!(rows.len(), FRAMES);

    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    assert_eq!(side["model"]["name"], "hoap1");
    assert_eq!(side["model"]["urdf"], "models/hoap1/hoap1.urdf");
    assert_eq!(side["motion"], motion("kick.toml").display().to_string());
    assert_eq!(side["dt_s"], DT);
    assert_eq!(side["frames"], FRAMES);
    let names: Vec<String> = serde_json::from_value(side["joint_names"].clone()).unwrap();
    assert_eq!(names, urdf_joint_names());
    std::fs::remove_dir_all(&out).unwrap();
}

/// `(q[i+1] - q[i-1]) / 2dt` inside, one-sided at the ends.
fn difference(q: &[f64], i: usize) -> f64 {
    let n = q.len();
    match i {
        0 => (q[1] - q[0]) / DT,
        i if i == n - 1 => (q[n - 1] - q[n - 2]) / DT,
        i => (q[i + 1] - q[i - 1]) / (2.0 * DT),
    }
}

fn assert_close(what: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
        "{what}: {got}, finite differences give {want}"
    );
}

#[test]
fn joints_have_units_velocities_and_accelerations_from_the_angles() {
    let (out, _) = export_kick("joints");
    let (header, rows) = read_csv(&out.join("joints.csv"));
    let names = urdf_joint_names();
    assert_eq!(names.len(), 20);
    let mut want = vec!["t_s".to_string()];
    for unit in ["rad", "rad_per_s", "rad_per_s2"] {
        want.extend(names.iter().map(|n| format!("{n}_{unit}")));
    }
    assert_eq!(header, want);
    assert_eq!(rows.len(), FRAMES);
    for (i, row) in rows.iter().enumerate() {
        assert!(
            (row[0] - i as f64 * DT).abs() < 1e-9,
            "t_s of row {i}: {}",
            row[0]
        );
    }
    let mut moving = 0;
    for j in 0..20 {
        let q: Vec<f64> = rows.iter().map(|r| r[1 + j]).collect();
        let v: Vec<f64> = rows.iter().map(|r| r[21 + j]).collect();
        let a: Vec<f64> = rows.iter().map(|r| r[41 + j]).collect();
        for (i, &vi) in v.iter().enumerate() {
            assert_close(
                &format!("{}_rad_per_s at row {i}", names[j]),
                vi,
                difference(&q, i),
            );
        }
        // The acceleration is the second difference of the angles, centred on
        // the row inside and on its neighbour at either end.
        for (i, &ai) in a.iter().enumerate() {
            let c = i.clamp(1, FRAMES - 2);
            let second = (q[c + 1] - 2.0 * q[c] + q[c - 1]) / (DT * DT);
            assert_close(&format!("{}_rad_per_s2 at row {i}", names[j]), ai, second);
        }
        if v.iter().any(|x| x.abs() > 0.1) {
            moving += 1;
        }
    }
    assert!(
        moving >= 6,
        "only {moving} joints move faster than 0.1 rad/s"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn joint_trajectory_json_is_shaped_as_ros_joint_trajectory() {
    let (out, _) = export_kick("ros");
    let (_, rows) = read_csv(&out.join("joints.csv"));
    let text = std::fs::read_to_string(out.join("joint_trajectory.json")).unwrap();
    let msg: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(msg["header"]["frame_id"], "waist");
    assert_eq!(msg["header"]["stamp"]["sec"], 0);
    assert_eq!(msg["header"]["stamp"]["nanosec"], 0);
    let names: Vec<String> = serde_json::from_value(msg["joint_names"].clone()).unwrap();
    assert_eq!(names, urdf_joint_names());
    let points = msg["points"].as_array().unwrap();
    assert_eq!(points.len(), FRAMES);
    let mut previous_ns: Option<i64> = None;
    for (i, p) in points.iter().enumerate() {
        let field = |k: &str| -> Vec<f64> { serde_json::from_value(p[k].clone()).unwrap() };
        let (q, v, a) = (
            field("positions"),
            field("velocities"),
            field("accelerations"),
        );
        assert_eq!(q, rows[i][1..21], "positions of point {i}");
        assert_eq!(v, rows[i][21..41], "velocities of point {i}");
        assert_eq!(a, rows[i][41..61], "accelerations of point {i}");
        assert_eq!(p["effort"], serde_json::json!([]));
        let t = &p["time_from_start"];
        let nanosec = t["nanosec"].as_i64().unwrap();
        assert!((0..1_000_000_000).contains(&nanosec), "{t}");
        let ns = t["sec"].as_i64().unwrap() * 1_000_000_000 + nanosec;
        match previous_ns {
            None => assert_eq!(ns, 0),
            Some(before) => assert_eq!(ns - before, 2_000_000, "point {i}: {t}"),
        }
        previous_ns = Some(ns);
    }
    assert_eq!(
        points[FRAMES - 1]["time_from_start"],
        serde_json::json!({"sec": 4, "nanosec": 400_000_000})
    );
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

/// The paper's unlimited best kick plans 20.6 rad/s on the right hip pitch:
/// `export` refuses it (exit 2), naming the joint, the time, the value and
/// the limit, and writes nothing; `--over-limits` writes it, and the side
/// file says why it is beyond the limits.
#[test]
fn a_plan_beyond_the_joint_limits_is_refused_unless_asked_for() {
    let out = temp_dir("over-limits");
    let refused = bin()
        .arg("--json")
        .arg("export")
        .arg(motion("unlimited/kick_paper_best.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("r_hip_pitch at 1.6")
            && stderr.contains("rad/s, over the 4.50 rad/s it may use (90 % of its 5 rad/s)"),
        "{stderr}"
    );
    assert!(!out.join("joints.csv").exists(), "nothing is written");
    let summary: serde_json::Value = serde_json::from_slice(&refused.stdout).unwrap();
    assert_eq!(summary["planned_max_joint_speed_joint"], "r_hip_pitch");
    assert!(summary["planned_max_joint_speed_rad_s"].as_f64().unwrap() > 20.0);
    assert_eq!(summary["joint_speed_limit_rad_s"], 5.0);
    assert!(summary["out"].is_null());

    let written = bin()
        .arg("export")
        .arg(motion("unlimited/kick_paper_best.toml"))
        .arg("--out")
        .arg(&out)
        .arg("--over-limits")
        .output()
        .unwrap();
    assert!(
        written.status.success(),
        "{}",
        String::from_utf8_lossy(&written.stderr)
    );
    assert!(String::from_utf8_lossy(&written.stderr).contains("warning"));
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    let why = side["over_limits"].as_str().expect("the side file says so");
    assert!(why.contains("r_hip_pitch"), "{why}");
    let _ = std::fs::remove_dir_all(&out);
}

/// A kick within the limits reports its worst planned speed and torque.
#[test]
fn export_reports_the_plans_worst_speed_and_torque() {
    let (out, summary) = export_kick("peaks");
    let speed = summary["planned_max_joint_speed_rad_s"].as_f64().unwrap();
    let torque = summary["planned_max_joint_torque_nm"].as_f64().unwrap();
    // Within the 90 % of 5 rad/s and 9 N·m that `export` allows.
    assert!(speed > 0.5 && speed < 4.5, "{speed}");
    assert!(torque > 0.5 && torque < 8.1, "{torque}");
    assert!(summary["over_limits"].is_null());
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    assert!(side.get("over_limits").is_none());
    let _ = std::fs::remove_dir_all(&out);
}
