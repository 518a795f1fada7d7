//! Group files through `hoap-evo evaluate` and `hoap-evo export`: the shipped
//! trio stands and is in sync, robots that would touch are refused naming
//! both, the export writes one trajectory per robot on one time base (the
//! mirrored robot's joints the mirror of the first's, the later robot held
//! still until its start), and bad group input exits 2 naming the field.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
}

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hoap-evo-group-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(cmd: &mut Command) -> Output {
    let out = cmd.output().expect("hoap-evo runs");
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    out
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&out.stdout)))
}

/// Two robots face to face, `apart` metres, raising their arms forward.
fn face_to_face(dir: &Path, apart: f64) -> PathBuf {
    let motion = repo("evaluator/tasks/tests/fixtures/arms_forward.toml");
    let file = dir.join(format!("face{apart}.toml"));
    std::fs::write(
        &file,
        format!(
            "[[robot]]\nmotion = {m:?}\nx_m = 0.0\ny_m = 0.0\n\n\
             [[robot]]\nmotion = {m:?}\nx_m = {apart}\ny_m = 0.0\nheading_rad = 3.141592653589793\n",
            m = motion.display().to_string()
        ),
    )
    .unwrap();
    file
}

#[test]
fn the_trio_stands_in_sync() {
    let out = run(bin()
        .args(["--json", "evaluate"])
        .arg(repo("models/motions/trio.toml")));
    assert!(out.status.success());
    let r = json(&out);
    assert_eq!(r["status"], "ok", "{r}");
    assert_eq!(r["standing"], 3);
    assert_eq!(r["robots"].as_array().unwrap().len(), 3);
    assert_eq!(r["robots"][2]["mirror"], true);
    assert_eq!(r["robots"][1]["offset_s"], 0.8);
    assert!(r["sync_error_s"].as_f64().unwrap() < 0.006, "{r}");
    for robot in r["robots"].as_array().unwrap() {
        assert!(robot["fell_at_s"].is_null(), "{robot}");
        assert!(robot["touched_robot"].is_null(), "{robot}");
        assert_eq!(robot["parameters"]["mass_factor"], 1.0);
    }
    let text = run(bin().arg("evaluate").arg(repo("models/motions/trio.toml")));
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("standing          3 of 3"), "{text}");
}

#[test]
fn robots_that_would_touch_are_refused_naming_both() {
    let dir = scratch("touch");
    let out = run(bin()
        .args(["--json", "evaluate"])
        .arg(face_to_face(&dir, 0.25)));
    assert!(out.status.success());
    let r = json(&out);
    assert_eq!(r["status"], "lethal", "{r}");
    assert_eq!(r["reason"], "RobotsCollide");
    assert_eq!(r["lethal_robots"], serde_json::json!([0, 1]));
    let at = r["at_s"].as_f64().unwrap();
    assert!(at > 0.2 && at < 1.0, "{at}");
    let out = run(bin()
        .args(["--json", "evaluate"])
        .arg(face_to_face(&dir, 0.5)));
    let r = json(&out);
    assert_eq!(r["status"], "ok", "{r}");
    assert_eq!(r["standing"], 2);
    // Export refuses the colliding group.
    let out = run(bin()
        .arg("export")
        .arg(face_to_face(&dir, 0.25))
        .arg("--out")
        .arg(dir.join("export")));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("RobotsCollide"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A CSV file's header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn the_export_writes_every_robot_on_one_time_base() {
    let dir = scratch("export");
    let out = run(bin()
        .args(["--json", "export"])
        .arg(repo("models/motions/trio.toml"))
        .arg("--out")
        .arg(&dir));
    assert!(out.status.success());
    let summary = json(&out);
    let on_disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("group.json")).unwrap()).unwrap();
    assert_eq!(summary, on_disk);
    let robots: Vec<_> = (0..3)
        .map(|k| read_csv(&dir.join(format!("robot{k}/joints.csv"))))
        .collect();
    let (header, first) = &robots[0];
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (h, rows) in &robots {
        assert_eq!(h, header);
        assert_eq!(rows.len(), first.len());
        for (a, b) in rows.iter().zip(first) {
            assert_eq!(a[0], b[0], "the same times");
        }
    }
    assert_eq!(summary["frames"].as_u64().unwrap() as usize, first.len());
    // Robot 2 mirrors robot 0: the left shoulder's roll is the right one's, turned.
    let (r_roll, l_roll) = (col("r_shoulder_roll_rad"), col("l_shoulder_roll_rad"));
    let (r_pitch, l_pitch) = (col("r_hip_pitch_rad"), col("l_hip_pitch_rad"));
    for (a, b) in first.iter().zip(&robots[2].1) {
        assert!((a[l_roll] + b[r_roll]).abs() < 1e-9);
        assert!((a[r_pitch] - b[l_pitch]).abs() < 1e-9);
    }
    // Robot 1 starts 0.8 s later: it stands still until then, then plays
    // robot 0's frames.
    let later = &robots[1].1;
    let start = later.iter().position(|r| r[0] >= 0.8 - 1e-9).unwrap();
    assert!(later[..start].iter().all(|r| r[1..21] == later[0][1..21]));
    for (a, b) in first.iter().zip(&later[start..]).take(2000) {
        assert_eq!(a[1..21], b[1..21]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_group_input_exits_2_naming_the_field() {
    let dir = scratch("bad");
    let dance = repo("models/motions/dance.toml").display().to_string();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        format!("[[robot]]\nmotion = {dance:?}\nx_m = 0.0\ny_m = 0.0\nheading_rad = 99\n"),
    )
    .unwrap();
    for args in [
        vec!["evaluate"],
        vec!["export", "--out", "/tmp/unused-group-export"],
    ] {
        let out = run(bin().args(&args[..1]).arg(&bad).args(&args[1..]));
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("bad.toml:5"), "{err}");
        assert!(err.contains("robot[0].heading_rad"), "{err}");
    }
    assert!(!Path::new("/tmp/unused-group-export").exists());
    // A run's [dance] group: alone, with the group's own robots.
    let trio = repo("models/motions/trio.toml").display().to_string();
    let mixed = dir.join("mixed.toml");
    std::fs::write(
        &mixed,
        format!(
            "[[robot]]\nmotion = {dance:?}\nx_m = 0.0\ny_m = 0.0\n\n\
             [[robot]]\nmotion = {:?}\nx_m = 0.0\ny_m = 0.6\n",
            repo("models/motions/stand.toml").display().to_string()
        ),
    )
    .unwrap();
    for (table, says) in [
        (
            format!("[dance]\ngroup = {trio:?}\nmotion = {dance:?}\n"),
            "dance.group",
        ),
        (
            format!("[dance]\ngroup = {trio:?}\n[robots]\ncount = 3\n"),
            "dance.group",
        ),
        (
            format!("[dance]\ngroup = {:?}\n", mixed.display().to_string()),
            "one motion file",
        ),
    ] {
        let config = dir.join("config.toml");
        std::fs::write(&config, &table).unwrap();
        let out = run(bin()
            .args(["run", "--task", "dance", "--config"])
            .arg(&config)
            .arg("--out")
            .arg(dir.join("never")));
        assert_eq!(out.status.code(), Some(2), "{table}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{table}: {err}");
        assert!(!dir.join("never").join("front.json").exists());
    }
    let good = repo("models/motions/trio.toml");
    let out = run(bin()
        .args(["view", "--robots", "3"])
        .arg(&good)
        .arg("--html")
        .arg(dir.join("view.html")));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("a group file"));
    assert!(!dir.join("view.html").exists());
    for flags in [vec!["--robots", "3"], vec!["--task", "sit"]] {
        let out = run(bin().arg("evaluate").arg(&good).args(&flags));
        assert_eq!(out.status.code(), Some(2), "{flags:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("a group file"),
            "{flags:?}"
        );
    }
    // A group's trace: every robot's files on one clock, the group and its
    // motion beside them, and a trace.toml that names the group.
    let trace = dir.join("trace");
    let out = run(bin().arg("evaluate").arg(&good).arg("--trace").arg(&trace));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta = std::fs::read_to_string(trace.join("trace.toml")).unwrap();
    assert!(meta.contains("group = \"group.toml\""), "{meta}");
    let copied = std::fs::read_to_string(trace.join("group.toml")).unwrap();
    assert_eq!(
        copied.matches("motion = \"motion0.toml\"").count(),
        3,
        "{copied}"
    );
    let rows = |k: usize, file: &str| {
        std::fs::read_to_string(trace.join(format!("robot{k}/{file}")))
            .unwrap()
            .lines()
            .count()
    };
    for file in ["joints.csv", "root.csv", "zmp.csv", "com.csv"] {
        assert!(rows(0, file) > 1000, "{file}");
        assert_eq!(rows(1, file), rows(0, file), "{file}");
        assert_eq!(rows(2, file), rows(0, file), "{file}");
    }
    // Robot 2 stands 0.55 m to the left: its recorded root is in the world.
    let root = std::fs::read_to_string(trace.join("robot2/root.csv")).unwrap();
    let y: f64 = root
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    assert!((y - 0.55).abs() < 0.05, "robot 2's root at y = {y}");
    let out = run(bin()
        .arg("view")
        .arg(&trace)
        .arg("--html")
        .arg(dir.join("trace.html")));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A trace.toml whose group is not a file name is refused.
    std::fs::write(trace.join("trace.toml"), "task = \"dance\"\ngroup = 3\n").unwrap();
    let out = run(bin()
        .arg("view")
        .arg(&trace)
        .arg("--html")
        .arg(dir.join("bad.html")));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("group must be a file name"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_group_dance_runs_and_its_member_is_a_group_file_that_evaluate_and_export_take() {
    let dir = scratch("run");
    let config = dir.join("group.toml");
    std::fs::write(
        &config,
        format!(
            "[dance]\ngroup = {:?}\n",
            repo("models/motions/trio.toml").display().to_string()
        ),
    )
    .unwrap();
    let out_dir = dir.join("run");
    let out = run(bin()
        .args([
            "run",
            "--task",
            "dance",
            "--algorithm",
            "nsga2",
            "--islands",
            "1",
        ])
        .args(["--population", "6", "--generations", "2", "--seed", "5"])
        .args(["--backend", "threads", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out_dir));
    assert!(out.status.success());
    let front: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("front.json")).unwrap())
            .unwrap();
    let members = front["front"].as_array().unwrap();
    assert!(!members.is_empty());
    for m in members {
        assert_eq!(m["status"], "Ok", "{m}");
        assert_eq!(m["metrics"]["standing"], 3.0, "{m}");
    }
    // Every robot's values are in evaluations.csv.
    let csv = std::fs::read_to_string(out_dir.join("evaluations.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for k in 0..3 {
        assert!(header.contains(&format!("robot{k}.fell")), "{header}");
    }
    let member = dir.join("member.toml");
    let out = run(bin()
        .arg("extract")
        .arg(&out_dir)
        .args(["--member", "0", "--out"])
        .arg(&member));
    assert!(out.status.success());
    assert!(dir.join("member.motion.toml").is_file());
    let r = json(&run(bin().args(["--json", "evaluate"]).arg(&member)));
    assert_eq!(r["status"], "ok", "{r}");
    assert_eq!(r["standing"], 3);
    // The member's chest speed, as the run measured it, is the group's
    // fastest robot's.
    let fastest = r["robots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["chest_vmax_mps"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert_eq!(fastest, members[0]["objectives"][1].as_f64().unwrap());
    let out = run(bin()
        .arg("export")
        .arg(&member)
        .arg("--out")
        .arg(dir.join("export")));
    assert!(out.status.success());
    assert!(dir.join("export/robot2/joints.csv").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}
