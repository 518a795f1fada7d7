//! The viewer in a real browser: `hoap-evo view` of a motion, of a finished
//! run and of a run in progress, and the `--html` file from `file://`, in
//! headless Chromium (Debian's `chromium`; `.ci/run` installs it). The page's
//! numbers are read through `window.hoapViewer.state()`, which reads them
//! back from the drawn robots, and compared with what `export` and
//! `evaluate --trace` write. Screenshots go to target/viewer-screenshots/.
//!
//! Crate: headless_chrome speaks the DevTools protocol to the installed
//! browser with a synchronous API (no async runtime in the test, no
//! chromedriver process to manage as fantoccini would need), is maintained,
//! and builds without its download feature.

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use headless_chrome::protocol::cdp::Page::CaptureScreenshotFormatOption;
use headless_chrome::{Browser, Tab};
use hoap_tests::browser::{js, launch, poll_state};
use hoap_tests::viewer::{Viewer, api, interrupt};
use hoap_tests::{bin_dir, describe, hoap_evo, output, repo_root, scratch_dir};
use serde_json::Value;

const TOL: f64 = 1e-6;

fn browser(tag: &str, offline: bool) -> Browser {
    launch(
        "the viewer's browser test",
        tag,
        (1400, 860),
        Duration::from_secs(600),
        offline,
    )
}

fn screenshot_dir() -> PathBuf {
    let dir = bin_dir()
        .parent()
        .expect("target dir")
        .join("viewer-screenshots");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn screenshot(tab: &Tab, name: &str) {
    let png = tab
        .capture_screenshot(CaptureScreenshotFormatOption::Png, None, None, true)
        .expect("screenshot");
    assert!(
        png.len() > 10_000,
        "{name}: a {}-byte screenshot",
        png.len()
    );
    let path = screenshot_dir().join(name);
    std::fs::write(&path, png).unwrap();
    eprintln!("wrote {}", path.display());
}

/// The page's state, as its test hook reports it.
const STATE: &str =
    "window.hoapViewer ? window.hoapViewer.state() : {error: null, loading_page: true}";

fn state(tab: &Tab) -> Value {
    js(tab, STATE)
}

/// Polls the page's state until `ok` holds, failing after `secs` with the last state.
fn wait_for(tab: &Tab, secs: u64, what: &str, ok: impl Fn(&Value) -> bool) -> Value {
    poll_state(tab, STATE, secs, what, ok, brief)
}

fn brief(s: &Value) -> String {
    let mut s = s.clone();
    for k in ["planned", "simulated", "beside"] {
        if let Some(o) = s.get_mut(k).and_then(Value::as_object_mut) {
            o.remove("q");
        }
    }
    if let Some(g) = s.get_mut("group").and_then(Value::as_array_mut) {
        for o in g.iter_mut().filter_map(Value::as_object_mut) {
            o.remove("q");
        }
    }
    s.to_string()
}

/// A numeric CSV: rows keyed by their time column (in µs), header names.
struct Csv {
    header: Vec<String>,
    rows: HashMap<i64, Vec<f64>>,
}

fn read_csv(path: &Path) -> Csv {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            ((v[0] * 1e6).round() as i64, v)
        })
        .collect();
    Csv { header, rows }
}

impl Csv {
    fn at(&self, t: f64) -> &[f64] {
        self.rows
            .get(&((t * 1e6).round() as i64))
            .unwrap_or_else(|| panic!("no row at t = {t}"))
    }
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= TOL,
            "{what}[{i}]: page shows {g}, file says {w} (|diff| {:e})",
            (g - w).abs()
        );
    }
}

/// The quaternion may be written with either sign.
fn assert_pose_close(what: &str, got: &[f64], want: &[f64]) {
    assert_close(&format!("{what} position"), &got[..3], &want[..3]);
    let dot: f64 = got[3..].iter().zip(&want[3..]).map(|(a, b)| a * b).sum();
    let q: Vec<f64> = got[3..].iter().map(|x| x * dot.signum()).collect();
    assert_close(&format!("{what} orientation"), &q, &want[3..]);
}

fn export(motion: &Path, out: &Path) -> Csv {
    let o = output(hoap_evo().arg("export").arg(motion).arg("--out").arg(out));
    assert!(o.status.success(), "export: {}", describe(&o));
    read_csv(&out.join("joints.csv"))
}

/// Seeks the page to each time and checks the planned joints against
/// export's joints.csv (t_s, the 20 angles, then their velocities and
/// accelerations).
fn check_planned(tab: &Tab, joints: &Csv, times: &[f64]) {
    assert_eq!(joints.header.len(), 61);
    assert_eq!(joints.header[1], "r_hip_yaw_rad");
    for &t in times {
        let s = js(tab, &format!("window.hoapViewer.seek({t})"));
        let p = &s["planned"];
        assert!(p.is_object(), "no planned robot at {t}: {}", brief(&s));
        assert!(
            (p["frame_time"].as_f64().unwrap() - t).abs() < 1e-9,
            "{}",
            brief(&s)
        );
        assert_close(
            &format!("planned q at {t} s"),
            &floats(&p["q"]),
            &joints.at(t)[1..21],
        );
    }
}

/// Seeks to each time and checks the simulated root pose and joints against
/// `evaluate --trace`'s root.csv and joints.csv.
fn check_simulated(tab: &Tab, trace: &Path, times: &[f64]) {
    let root = read_csv(&trace.join("root.csv"));
    let joints = read_csv(&trace.join("joints.csv"));
    assert_eq!(root.header, ["time", "x", "y", "z", "qx", "qy", "qz", "qw"]);
    for &t in times {
        let s = js(tab, &format!("window.hoapViewer.seek({t})"));
        let m = &s["simulated"];
        assert!(m.is_object(), "no simulated robot at {t}: {}", brief(&s));
        assert!(
            (m["frame_time"].as_f64().unwrap() - t).abs() < 1e-9,
            "{}",
            brief(&s)
        );
        assert_pose_close(
            &format!("simulated root at {t} s"),
            &floats(&m["root"]),
            &root.at(t)[1..],
        );
        assert_close(
            &format!("simulated q at {t} s"),
            &floats(&m["q"]),
            &joints.at(t)[1..],
        );
    }
}

fn open(browser: &Browser, url: &str) -> Arc<Tab> {
    let tab = browser.new_tab().expect("a tab");
    tab.set_default_timeout(Duration::from_secs(120));
    tab.navigate_to(url).expect("navigates");
    tab.wait_until_navigated().expect("the page loads");
    tab
}

fn kick_motion() -> PathBuf {
    repo_root().join("models/motions/kick.toml")
}

const PLANNED_TIMES: [f64; 6] = [0.0, 0.002, 0.5, 1.234, 2.6, 4.4];
const SIM_TIMES: [f64; 5] = [0.002, 0.5, 1.5, 3.0, 4.8];

#[test]
fn motion_view_shows_exports_joints_and_the_traces_simulation() {
    let dir = scratch_dir("view-motion");
    let joints = export(&kick_motion(), &dir.join("export"));
    let trace = dir.join("trace");
    let o = output(
        hoap_evo()
            .arg("evaluate")
            .arg(kick_motion())
            .arg("--trace")
            .arg(&trace),
    );
    assert!(o.status.success(), "evaluate: {}", describe(&o));

    let viewer = Viewer::start(&kick_motion());
    let b = browser("motion", false);
    let tab = open(&b, &viewer.url);
    let s = wait_for(&tab, 120, "the robot drawn", |s| {
        s["robot_drawn"] == true && s["planned"].is_object() && s["simulated"].is_object()
    });
    assert_eq!(s["view"], "motion");
    assert_eq!(s["webgl"], true, "WebGL draws the scene");
    assert!(
        (s["duration"].as_f64().unwrap() - 4.9).abs() < 0.01,
        "{}",
        brief(&s)
    );
    check_planned(&tab, &joints, &PLANNED_TIMES);
    check_simulated(&tab, &trace, &SIM_TIMES);

    // Modes: the simulated robot alone hides the plan, and back.
    js(&tab, "window.hoapViewer.setMode('simulated')");
    let s = js(&tab, "window.hoapViewer.seek(1.0)");
    assert_eq!(s["planned"]["visible"], false);
    assert_eq!(s["simulated"]["visible"], true);
    js(&tab, "window.hoapViewer.setMode('both')");
    // Playback advances on the real timeline.
    js(&tab, "window.hoapViewer.seek(0.2)");
    js(&tab, "window.hoapViewer.play()");
    let s = wait_for(&tab, 20, "playback to advance", |s| {
        s["time"].as_f64().unwrap() > 0.4
    });
    assert_eq!(s["playing"], true);
    js(&tab, "window.hoapViewer.pause()");
    js(&tab, "window.hoapViewer.seek(1.9)");
    std::thread::sleep(Duration::from_millis(300));
    // The numbers name the planned joint nearest its speed and torque
    // limits, with its share of the limit (the timeline draws both).
    let numbers = js(&tab, "document.getElementById('numbers').innerText");
    let numbers = numbers.as_str().unwrap_or_default();
    for want in ["Joint speed", "rad/s (", "% of 5", "Joint torque", "% of 9"] {
        assert!(numbers.contains(want), "{want:?} not in {numbers:?}");
    }
    screenshot(&tab, "motion.png");

    // The trace directory shows the same simulated frames.
    let trace_viewer = Viewer::start(&trace);
    let tab2 = open(&b, &trace_viewer.url);
    wait_for(&tab2, 120, "the trace drawn", |s| {
        s["robot_drawn"] == true && s["simulated"].is_object()
    });
    check_simulated(&tab2, &trace, &SIM_TIMES);
    check_planned(&tab2, &joints, &PLANNED_TIMES[..3]);
    trace_viewer.stop();
    viewer.stop();
}

/// `view MOTION --robots N`: the worst of N robots that differ plays in
/// red beside the nominal robot, the one `evaluate --robots` names.
#[test]
fn motion_view_plays_the_worst_robot_beside_the_nominal_one() {
    let o = output(
        hoap_evo()
            .args(["--json", "evaluate"])
            .arg(kick_motion())
            .args(["--robots", "6", "--seed", "3"]),
    );
    assert!(o.status.success(), "evaluate: {}", describe(&o));
    let population: Value = serde_json::from_slice(&o.stdout).unwrap();
    let worst = population["worst"].as_u64().unwrap();

    let viewer = Viewer::start_with(&kick_motion(), &["--robots", "6", "--seed", "3"]);
    let b = browser("beside", false);
    let tab = open(&b, &viewer.url);
    wait_for(&tab, 180, "both robots drawn", |s| {
        s["robot_drawn"] == true && s["simulated"].is_object() && s["beside"].is_object()
    });
    let s = js(&tab, "window.hoapViewer.seek(1.6)");
    let beside = &s["beside"];
    assert_eq!(beside["visible"], true, "{}", brief(&s));
    let label = beside["label"].as_str().unwrap();
    assert!(
        label.contains("worst of 6 robots") && label.contains(&format!("#{worst} ")),
        "{label} (evaluate --robots names #{worst})"
    );
    // Drawn 0.35 m to the nominal robot's left, in its own pose.
    let (a, r) = (floats(&s["simulated"]["root"]), floats(&beside["root"]));
    assert!((r[1] - a[1] - 0.35).abs() < 0.05, "{a:?} {r:?}");
    let (qa, qr) = (floats(&s["simulated"]["q"]), floats(&beside["q"]));
    let apart = qa
        .iter()
        .zip(&qr)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(apart > 1e-4, "the robots differ: {apart}");
    // The planned mode hides both simulated robots.
    js(&tab, "window.hoapViewer.setMode('planned')");
    let s = js(&tab, "window.hoapViewer.seek(1.6)");
    assert_eq!(s["beside"]["visible"], false, "{}", brief(&s));
    js(&tab, "window.hoapViewer.setMode('both')");
    js(&tab, "window.hoapViewer.seek(1.6)");
    std::thread::sleep(Duration::from_millis(300));
    let numbers = js(&tab, "document.getElementById('numbers').innerText");
    let numbers = numbers.as_str().unwrap_or_default();
    // (group headings are upper-cased by the style sheet)
    let shown = numbers.to_lowercase();
    for want in [
        "beside, in red",
        "worst of 6 robots",
        "sole friction",
        "chest speed",
    ] {
        assert!(shown.contains(want), "{want:?} not in {numbers:?}");
    }
    screenshot(&tab, "motion_robots.png");
    viewer.stop();
}

#[test]
fn group_view_draws_every_robot_at_its_place_with_its_exported_joints() {
    let trio = repo_root().join("models/motions/trio.toml");
    let out = scratch_dir("group-export");
    let o = output(hoap_evo().arg("export").arg(&trio).arg("--out").arg(&out));
    assert!(o.status.success(), "export: {}", describe(&o));
    let joints: Vec<Csv> = (0..3)
        .map(|k| read_csv(&out.join(format!("robot{k}/joints.csv"))))
        .collect();
    let viewer = Viewer::start_with(&trio, &[]);
    let b = browser("group", false);
    let tab = open(&b, &viewer.url);
    let s = wait_for(&tab, 180, "the group drawn", |s| {
        s["robot_drawn"] == true && s["group"].as_array().is_some_and(|g| g.len() == 3)
    });
    assert_eq!(s["group"][0]["selected"], true, "{}", brief(&s));
    // Three robot roots at the formation's places (trio.toml: y = -0.55, 0,
    // 0.55), in planned mode at the start.
    js(&tab, "window.hoapViewer.setMode('planned')");
    let s = js(&tab, "window.hoapViewer.seek(0)");
    for (k, y) in [-0.55, 0.0, 0.55].into_iter().enumerate() {
        let root = floats(&s["group"][k]["root"]);
        assert!(
            root[0].abs() < 0.05 && (root[1] - y).abs() < 0.02,
            "robot {k}'s root at {root:?}, its place is y = {y}"
        );
    }
    // Each robot's drawn joints against its exported joints.csv, at 3 times
    // (robot 1 is still until 0.8 s, robot 2 mirrors robot 0).
    for t in [0.5, 1.6, 4.0] {
        let s = js(&tab, &format!("window.hoapViewer.seek({t})"));
        for (k, csv) in joints.iter().enumerate() {
            assert_close(
                &format!("robot {k}'s planned q at {t} s"),
                &floats(&s["group"][k]["q"]),
                &csv.at(t)[1..21],
            );
        }
    }
    // Selecting robot 2 makes it the motion: its plan feeds the numbers.
    let s = js(&tab, "window.hoapViewer.selectRobot(2)");
    assert_eq!(s["group"][2]["selected"], true, "{}", brief(&s));
    let s = js(&tab, "window.hoapViewer.seek(1.6)");
    assert_close(
        "the selected robot's planned q",
        &floats(&s["planned"]["q"]),
        &joints[2].at(1.6)[1..21],
    );
    js(&tab, "window.hoapViewer.setMode('both')");
    js(&tab, "window.hoapViewer.seek(1.6)");
    std::thread::sleep(Duration::from_millis(300));
    let metrics = js(&tab, "document.getElementById('metrics').innerText");
    assert!(
        metrics.as_str().unwrap_or_default().contains("standing"),
        "{metrics}"
    );
    screenshot(&tab, "group_trio.png");
    viewer.stop();
    std::fs::remove_dir_all(&out).unwrap();
}

/// A group's trace as users see it: `evaluate trio_unstable.toml --trace
/// DIR` then `view DIR` draws every robot from its recorded simulation:
/// each robot's root and joints at 3 times equal its DIR/robotK/ files, and
/// robot 2 has fallen by 4 s.
#[test]
fn group_trace_view_plays_every_robots_recorded_simulation() {
    let group = repo_root().join("models/motions/trio_unstable.toml");
    let trace = scratch_dir("group-trace");
    let o = output(
        hoap_evo()
            .arg("evaluate")
            .arg(&group)
            .arg("--trace")
            .arg(&trace),
    );
    assert!(o.status.success(), "evaluate --trace: {}", describe(&o));
    let viewer = Viewer::start(&trace);
    let b = browser("group-trace", false);
    let tab = open(&b, &viewer.url);
    wait_for(&tab, 180, "the group trace drawn", |s| {
        s["robot_drawn"] == true && s["group"].as_array().is_some_and(|g| g.len() == 3)
    });
    js(&tab, "window.hoapViewer.setMode('simulated')");
    for k in 0..3 {
        let dir = trace.join(format!("robot{k}"));
        let (root, joints) = (
            read_csv(&dir.join("root.csv")),
            read_csv(&dir.join("joints.csv")),
        );
        js(&tab, &format!("window.hoapViewer.selectRobot({k})"));
        for t in [0.5, 2.0, 4.0] {
            let s = js(&tab, &format!("window.hoapViewer.seek({t})"));
            for (what, drawn) in [
                ("the selected robot", &s["simulated"]),
                ("its group entry", &s["group"][k]),
            ] {
                assert_pose_close(
                    &format!("robot {k} ({what}) root at {t} s"),
                    &floats(&drawn["root"]),
                    &root.at(t)[1..],
                );
                assert_close(
                    &format!("robot {k} ({what}) q at {t} s"),
                    &floats(&drawn["q"]),
                    &joints.at(t)[1..],
                );
            }
        }
    }
    let s = js(&tab, "window.hoapViewer.seek(4.0)");
    assert!(
        tilt(&floats(&s["group"][2]["root"])) > 0.8,
        "robot 2 has fallen: {}",
        brief(&s)
    );
    viewer.stop();
    std::fs::remove_dir_all(&trace).unwrap();
}

/// The tilt of a root pose (x, y, z, qx, qy, qz, qw) from upright [rad].
fn tilt(root: &[f64]) -> f64 {
    let (x, y) = (root[3], root[4]);
    // The body z axis's world z component is 1 − 2(qx² + qy²).
    (1.0 - 2.0 * (x * x + y * y)).clamp(-1.0, 1.0).acos()
}

/// The paper's unstable robot as users see it (docs/groups.md): in the view
/// of trio_unstable.toml robot 2 lies fallen at 4 s and the others stand;
/// with the feet lifted less (trio_unstable_lift2.toml) all three stand.
/// The stills are the docs'.
#[test]
fn the_unstable_robot_falls_in_the_view_and_stands_when_it_lifts_its_feet_less() {
    for (file, still, falls) in [
        ("trio_unstable.toml", "trio_unstable.png", true),
        ("trio_unstable_lift2.toml", "trio_unstable_lift2.png", false),
    ] {
        let group = repo_root().join("models/motions").join(file);
        let viewer = Viewer::start_with(&group, &[]);
        let b = browser(still, false);
        let tab = open(&b, &viewer.url);
        wait_for(&tab, 180, "the group simulated", |s| {
            s["robot_drawn"] == true
                && s["group"].as_array().is_some_and(|g| g.len() == 3)
                && !s["simulated"].is_null()
        });
        js(&tab, "window.hoapViewer.setMode('simulated')");
        js(&tab, "window.hoapViewer.selectRobot(2)");
        let s = js(&tab, "window.hoapViewer.seek(4.0)");
        let tilts: Vec<f64> = (0..3)
            .map(|k| tilt(&floats(&s["group"][k]["root"])))
            .collect();
        eprintln!("{file}: tilts at 4 s {tilts:?}");
        for (k, &t) in tilts.iter().enumerate() {
            if falls && k == 2 {
                assert!(t > 0.8, "{file}: robot 2 has fallen, tilt {t}");
            } else {
                assert!(t < 0.3, "{file}: robot {k} stands, tilt {t}");
            }
        }
        std::thread::sleep(Duration::from_millis(300));
        screenshot(&tab, still);
        viewer.stop();
    }
}

#[test]
fn a_group_dance_runs_front_member_plays_as_the_whole_group() {
    let dir = scratch_dir("view-group-run");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("group.toml");
    let trio = repo_root().join("models/motions/trio.toml");
    std::fs::write(
        &config,
        format!("[dance]\ngroup = {:?}\n", trio.display().to_string()),
    )
    .unwrap();
    let run = dir.join("run");
    let o = output(
        hoap_evo()
            .args(["run", "--task", "dance", "--algorithm", "nsga2"])
            .args(["--islands", "1", "--population", "4", "--generations", "1"])
            .args(["--backend", "threads", "--seed", "4", "--config"])
            .arg(&config)
            .arg("--out")
            .arg(&run),
    );
    assert!(o.status.success(), "group run: {}", describe(&o));
    let viewer = Viewer::start(&run);
    let b = browser("group-run", false);
    let tab = open(&b, &viewer.url);
    wait_for(&tab, 120, "the run loaded", |s| {
        s["run"]["front"].as_u64().unwrap_or(0) > 0
    });
    tab.find_element("#front-table tr[data-member='0']")
        .expect("the first member's row")
        .click()
        .expect("clicks");
    let s = wait_for(&tab, 180, "the member's group playing", |s| {
        s["member"] == 0
            && s["loading"] == false
            && s["group"].as_array().is_some_and(|g| g.len() == 3)
    });
    // Every robot of the group at its place, planned and simulated alike
    // (the dance sways the waist by a few centimetres; the robots stand
    // 0.55 m apart).
    js(&tab, "window.hoapViewer.setMode('simulated')");
    let s2 = js(&tab, "window.hoapViewer.seek(0.5)");
    for (k, y) in [-0.55, 0.0, 0.55].into_iter().enumerate() {
        let root = floats(&s2["group"][k]["root"]);
        assert!(
            (root[1] - y).abs() < 0.06,
            "robot {k} at {root:?}: {}",
            brief(&s)
        );
    }
    let sim = floats(&s2["simulated"]["root"]);
    assert!((sim[1] + 0.55).abs() < 0.06, "robot 0 simulated at {sim:?}");
    js(&tab, "window.hoapViewer.setMode('planned')");
    let s3 = js(&tab, "window.hoapViewer.seek(0.5)");
    let planned = floats(&s3["planned"]["root"]);
    assert!(
        (planned[1] + 0.55).abs() < 0.06,
        "robot 0 planned at {planned:?}"
    );
    // Planned and simulated robot 0 stand together (the plan is in the world too).
    assert!(
        (planned[1] - sim[1]).abs() < 0.01,
        "{planned:?} against {sim:?}"
    );
    viewer.stop();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn html_file_opens_from_disk_without_network_and_shows_the_same_frames() {
    let dir = scratch_dir("view-html");
    let joints = export(&kick_motion(), &dir.join("export"));
    let trace = dir.join("trace");
    let o = output(
        hoap_evo()
            .arg("evaluate")
            .arg(kick_motion())
            .arg("--trace")
            .arg(&trace),
    );
    assert!(o.status.success(), "evaluate: {}", describe(&o));
    let html = dir.join("kick.html");
    let o = output(
        hoap_evo()
            .arg("view")
            .arg(kick_motion())
            .arg("--html")
            .arg(&html),
    );
    assert!(o.status.success(), "view --html: {}", describe(&o));

    let b = browser("html", true);
    let tab = open(&b, &format!("file://{}", html.display()));
    let s = wait_for(&tab, 120, "the robot drawn from file://", |s| {
        s["robot_drawn"] == true && s["planned"].is_object()
    });
    assert_eq!(s["webgl"], true);
    check_planned(&tab, &joints, &PLANNED_TIMES);
    check_simulated(&tab, &trace, &SIM_TIMES);
    // Nothing was fetched but the file itself and its blob: modules.
    let fetched = js(
        &tab,
        "performance.getEntriesByType('resource').map(e => e.name).filter(n => !n.startsWith('blob:') && !n.startsWith('data:'))",
    );
    assert_eq!(fetched, serde_json::json!([]), "the file fetched {fetched}");
    js(&tab, "window.hoapViewer.seek(2.6)");
    std::thread::sleep(Duration::from_millis(300));
    screenshot(&tab, "html.png");
}

fn kick_run(out: &Path, generations: usize) -> Command {
    let mut cmd = hoap_evo();
    cmd.args(["--json", "run", "--task", "kick", "--algorithm", "moga"])
        .args([
            "--islands",
            "2",
            "--population",
            "4",
            "--backend",
            "threads",
        ])
        .args(["--evaluators", "2", "--seed", "5"])
        .args(["--generations", &generations.to_string()])
        .arg("--out")
        .arg(out);
    cmd
}

#[test]
fn run_view_plays_a_clicked_front_member() {
    let dir = scratch_dir("view-run");
    let run = dir.join("run");
    let o = output(&mut kick_run(&run, 2));
    assert!(o.status.success(), "run: {}", describe(&o));

    let viewer = Viewer::start(&run);
    let b = browser("run", false);
    let tab = open(&b, &viewer.url);
    let s = wait_for(&tab, 120, "the run loaded", |s| {
        s["robot_drawn"] == true && s["run"]["front"].as_u64().unwrap_or(0) > 0
    });
    assert_eq!(s["view"], "run");
    assert_eq!(s["run"]["finished"], true);
    assert_eq!(s["run"]["last_generation"], 2);
    assert_eq!(s["run"]["rows"], 6, "3 generations x 2 islands");
    let front = s["run"]["front"].as_u64().unwrap() as usize;
    let k = front - 1;
    // A real click on the member's row of the front table.
    tab.find_element(&format!("#front-table tr[data-member='{k}']"))
        .expect("the member's row")
        .click()
        .expect("clicks");
    let s = wait_for(&tab, 120, "the member's motion playing", |s| {
        s["member"] == k as u64
            && s["loading"] == false
            && s["motion_title"]
                .as_str()
                .is_some_and(|t| t.starts_with(&format!("front member {k} ")))
            && s["time"].as_f64().unwrap_or(0.0) > 0.05
    });
    assert!(
        s["planned"].is_object() && s["simulated"].is_object(),
        "{}",
        brief(&s)
    );
    std::thread::sleep(Duration::from_millis(500));
    let later = state(&tab);
    assert!(
        later["time"].as_f64().unwrap() > s["time"].as_f64().unwrap() || later["playing"] == false,
        "the motion plays: {} then {}",
        s["time"],
        later["time"]
    );
    // The motion that plays is the member's: its decoded keyframes, exported.
    let member = api(&viewer.url, &format!("/api/run/member/{k}"));
    let toml = member["source_toml"]
        .as_str()
        .expect("the member's motion file");
    let motion = dir.join("member.toml");
    std::fs::write(&motion, toml).unwrap();
    let joints = export(&motion, &dir.join("member-export"));
    js(&tab, "window.hoapViewer.pause()");
    let end = member["planned"]["time"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_f64()
        .unwrap();
    let times = [0.0, 0.5, (end * 250.0).round() / 500.0, end];
    check_planned(&tab, &joints, &times);
    js(&tab, "window.hoapViewer.seek(1.8)");
    std::thread::sleep(Duration::from_millis(300));
    screenshot(&tab, "run.png");
    viewer.stop();
}

#[test]
fn run_view_updates_by_itself_while_the_run_runs() {
    let dir = scratch_dir("view-live");
    let run = dir.join("run");
    let mut child = kick_run(&run, 60)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the run starts");
    let csv = run.join("generations.csv");
    let start = Instant::now();
    while !std::fs::read_to_string(&csv).is_ok_and(|t| t.lines().count() >= 3) {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no generation after 300 s"
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(200));
    }
    let viewer = Viewer::start(&run);
    let b = browser("live", false);
    let tab = open(&b, &viewer.url);
    let s = wait_for(&tab, 120, "the run loaded", |s| {
        s["robot_drawn"] == true && s["run"]["rows"].as_u64().unwrap_or(0) > 0
    });
    assert_eq!(s["run"]["finished"], false, "{}", brief(&s));
    let first = s["run"]["last_generation"].as_u64().unwrap();
    // A mark that a reload would erase.
    js(&tab, "(window.__hoapTestMark = 42)");
    let s = wait_for(&tab, 300, "a new generation to appear", |s| {
        s["run"]["last_generation"].as_u64().unwrap_or(0) > first
    });
    assert_eq!(
        js(&tab, "window.__hoapTestMark"),
        42,
        "the page was not reloaded"
    );
    assert!(s["run"]["polls"].as_u64().unwrap() >= 2, "{}", brief(&s));
    assert!(
        s["run"]["front"].as_u64().unwrap() > 0,
        "the live front (checkpoint)"
    );
    std::thread::sleep(Duration::from_millis(300));
    screenshot(&tab, "run_live.png");
    let _ = child.kill();
    let _ = child.wait();
    viewer.stop();
}

#[test]
fn bad_targets_are_exit_2_with_the_path_and_the_reason() {
    let dir = scratch_dir("view-bad");
    let bad_motion = dir.join("bad.toml");
    std::fs::write(&bad_motion, "keyframe = 3\n").unwrap();
    let missing = dir.join("missing.toml");
    for (target, reason) in [
        (missing.clone(), "No such file"),
        (bad_motion.clone(), "bad.toml"),
        (dir.clone(), "neither a motion file"),
    ] {
        let o = output(hoap_evo().args(["view", "--no-open"]).arg(&target));
        assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&target.display().to_string()), "{err}");
        assert!(err.contains(reason), "{err}");
        assert!(o.stdout.is_empty(), "nothing served: {}", describe(&o));
    }
}

#[test]
fn a_non_loopback_host_is_announced_loudly() {
    let mut child = hoap_evo()
        .args(["view", "--no-open", "--port", "0", "--host", "0.0.0.0"])
        .arg(kick_motion())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("hoap-evo view starts");
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).expect("view prints its URL");
    assert!(line.contains("http://0.0.0.0:"), "{line}");
    interrupt(&mut child);
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(
        err.contains("WARNING: the viewer listens on 0.0.0.0:") && err.contains("not on loopback"),
        "{err}"
    );
}

/// A one-generation run of `task` with `algorithm` (threads backend).
fn small_run(task: &str, algorithm: &str, out: &Path) {
    let o = output(
        hoap_evo()
            .args(["run", "--task", task, "--algorithm", algorithm])
            .args(["--islands", "1", "--population", "4", "--generations", "1"])
            .args(["--backend", "threads", "--seed", "4", "--out"])
            .arg(out),
    );
    assert!(o.status.success(), "{task} run: {}", describe(&o));
}

#[test]
fn sit_and_dance_run_views_draw_their_own_headlines_and_objectives() {
    let dir = scratch_dir("view-tasks");
    let b = browser("tasks", false);
    // (task, algorithm, the headline plots' titles, the front's axes, members play)
    let cases = [
        (
            "sit",
            "ga",
            vec!["Best-so-far waist to box r [m]", "Best-so-far fitness"],
            ["max_tilt_rad", "chest_vmax_mps"],
            false,
        ),
        (
            "dance",
            "nsga2",
            vec![
                "Best-so-far arm travel [rad]",
                "Best-so-far chest V_max [m/s]",
            ],
            ["arm travel [rad]", "chest V_max [m/s]"],
            true,
        ),
    ];
    for (task, algorithm, titles, axes, plays) in cases {
        let run = dir.join(task);
        small_run(task, algorithm, &run);
        let viewer = Viewer::start(&run);
        let tab = open(&b, &viewer.url);
        let s = wait_for(&tab, 120, "the run loaded", |s| {
            s["run"]["front"].as_u64().unwrap_or(0) > 0
                && s["run"]["headline_plots"]
                    .as_array()
                    .is_some_and(|p| !p.is_empty())
        });
        let plots = s["run"]["headline_plots"].as_array().unwrap();
        let got: Vec<&str> = plots.iter().map(|p| p["title"].as_str().unwrap()).collect();
        assert_eq!(got, titles, "{task}: {}", brief(&s));
        for p in plots {
            assert!(p["values"].as_u64().unwrap() > 0, "{task}: {p} has no data");
        }
        assert_eq!(s["run"]["front_axes"], serde_json::json!(axes), "{task}");
        assert_eq!(s["run"]["members_have_motions"], plays, "{task}");
        // The sit's three minimised objectives define no hypervolume; the dance's do.
        assert_eq!(s["run"]["hypervolume_shown"], plays, "{task}");
        let page_text = js(&tab, "document.body.innerText");
        assert!(
            !page_text.as_str().unwrap().contains("ball distance"),
            "{task}: the page speaks of a ball"
        );
        if plays {
            tab.find_element("#front-table tr[data-member='0']")
                .expect("the first member's row")
                .click()
                .expect("clicks");
            wait_for(&tab, 120, "the member playing", |s| {
                s["member"] == 0
                    && s["loading"] == false
                    && s["motion_title"]
                        .as_str()
                        .is_some_and(|t| t.starts_with("front member 0 "))
            });
        }
        screenshot(&tab, &format!("run_{task}.png"));
        viewer.stop();
    }
}
