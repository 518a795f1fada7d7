//! The design page in headless Chromium (the viewer's harness): a short
//! motion designed through the real page — a left-support keyframe rated
//! with the sliders for three generations and kept, the server killed with
//! SIGKILL and the design resumed to the same state, a second left-support
//! keyframe, a footstep placed by clicking in the top view and dragging the
//! footprint, a both-feet keyframe, save, and one simulation. The saved
//! motion passes `export` and `evaluate` without a fall and is the base of a
//! short kick `run` that completes. Screenshots go to target/design-screenshots/.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use headless_chrome::protocol::cdp::Input;
use headless_chrome::protocol::cdp::Page::CaptureScreenshotFormatOption;
use headless_chrome::{Browser, Tab};
use hoap_tests::browser::{js, launch, poll_state};
use hoap_tests::design::{DesignServer, candidate_genes, first_difference};
use hoap_tests::{bin_dir, describe, hoap_evo, output, scratch_dir};
use serde_json::Value;

fn browser() -> Browser {
    launch(
        "the design page's browser test",
        "design",
        (1400, 900),
        Duration::from_secs(900),
        true,
    )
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
    let dir = bin_dir().parent().unwrap().join("design-screenshots");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(name), png).unwrap();
    eprintln!("wrote {}", dir.join(name).display());
}

/// The page's state, as its test hook reports it.
const STATE: &str =
    "window.hoapDesign ? window.hoapDesign.state() : {loading_page: true, error: null}";

fn state(tab: &Tab) -> Value {
    js(tab, STATE)
}

fn wait_for(tab: &Tab, secs: u64, what: &str, ok: impl Fn(&Value) -> bool) -> Value {
    poll_state(tab, STATE, secs, what, ok, |s: &Value| s.to_string())
}

fn open(browser: &Browser, url: &str) -> Arc<Tab> {
    let tab = browser.new_tab().expect("a tab");
    tab.set_default_timeout(Duration::from_secs(120));
    navigate(&tab, url);
    tab
}

fn navigate(tab: &Tab, url: &str) {
    tab.navigate_to(url).expect("navigates");
    let start = Instant::now();
    loop {
        let r = tab
            .evaluate("String(location.href) + ' ' + document.readyState + ' ' + typeof window.hoapDesign", false)
            .ok()
            .and_then(|r| r.value)
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        if r.starts_with(url) && r.ends_with("complete object") {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the page at {url} did not load: {r}"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    js(tab, "window.hoapDesign.ready.then(() => true)");
    wait_for(tab, 60, "the page to draw", |s| {
        s["frames_drawn"].as_u64() > Some(1)
    });
}

/// Clicks a button of the page (a real mouse click) and waits for the action to finish.
fn click(tab: &Tab, id: &str) -> Value {
    let before = state(tab)["actions"].as_u64().unwrap();
    tab.find_element(&format!("#{id}"))
        .unwrap_or_else(|e| panic!("#{id}: {e}"))
        .click()
        .unwrap_or_else(|e| panic!("click #{id}: {e}"));
    let s = wait_for(tab, 240, &format!("#{id} to be done"), |s| {
        s["busy"] == false && s["actions"].as_u64().unwrap() > before
    });
    assert!(
        !s["message"].as_str().unwrap_or("").contains("HTTP"),
        "#{id}: {}",
        s["message"]
    );
    s
}

fn set_control(tab: &Tab, id: &str, value: &str, event: &str) {
    js(
        tab,
        &format!(
            "(() => {{ const e = document.getElementById('{id}'); e.value = '{value}'; e.dispatchEvent(new Event('{event}')); return e.value; }})()"
        ),
    );
}

/// Sets every rating slider of the page (input events, as a drag would send).
fn set_sliders(tab: &Tab, ratings: &[f64]) {
    let list = serde_json::to_string(ratings).unwrap();
    js(
        tab,
        &format!(
            "(() => {{ const r = {list}; document.querySelectorAll('input.rating').forEach((s, i) => {{ s.value = String(r[i]); s.dispatchEvent(new Event('input')); }}); return true; }})()"
        ),
    );
}

/// The page's ratings: closeness to a calm pose (small swing, arms, waist mid-range, upright waist).
fn ratings_towards_calm(server: &DesignServer) -> Vec<f64> {
    let mut calm = vec![0.5; 18];
    calm[0] = 0.2; // swing r
    calm[16] = 0.25; // waist pitch ~ 0
    candidate_genes(&server.state())
        .iter()
        .map(|g| {
            let d = g
                .iter()
                .zip(&calm)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            ((10.0 * (1.0 - d / 2.0)).clamp(0.0, 10.0) * 2.0).round() / 2.0
        })
        .collect()
}

fn mouse(tab: &Tab, kind: Input::DispatchMouseEventTypeOption, x: f64, y: f64) {
    // the left button is held from the press until the release
    let held = !matches!(kind, Input::DispatchMouseEventTypeOption::MouseReleased);
    tab.call_method(Input::DispatchMouseEvent {
        Type: kind,
        x,
        y,
        modifiers: None,
        timestamp: None,
        button: Some(Input::MouseButton::Left),
        buttons: Some(if held { 1 } else { 0 }),
        click_count: Some(1),
        force: None,
        tangential_pressure: None,
        tilt_x: None,
        tilt_y: None,
        twist: None,
        delta_x: None,
        delta_y: None,
        pointer_Type: None,
    })
    .expect("a mouse event");
}

fn xy(v: &Value) -> (f64, f64) {
    (v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

#[test]
fn design_a_motion_through_the_page_and_run_it() {
    let dir = scratch_dir("design-browser").join("design");
    let server = DesignServer::new_design(&dir, 3, 9);
    let browser = browser();
    let tab = open(&browser, &server.url);
    let s = state(&tab);
    assert_eq!(s["keyframes"], 1);
    assert_eq!(s["views"], 1, "the standing robot is shown");

    // keyframe 1: left support, 1.2 s later; three generations rated with the sliders
    set_control(&tab, "support", "left", "change");
    set_control(&tab, "dt", "1.2", "input");
    let s = click(&tab, "add");
    assert_eq!(s["open"]["generation"], 0, "{s}");
    assert_eq!(s["views"], 9, "nine candidates play side by side");
    assert!(
        s["status_line"].as_str().unwrap().contains("generation 0"),
        "{s}"
    );
    let drawn = s["frames_drawn"].as_u64().unwrap();
    wait_for(&tab, 30, "the grid to animate", |s| {
        s["frames_drawn"].as_u64().unwrap() > drawn + 5
    });
    for g in 0..3 {
        let r = ratings_towards_calm(&server);
        set_sliders(&tab, &r);
        let shown: Vec<f64> = state(&tab)["sliders"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(shown, r, "the sliders show the ratings");
        if g == 1 {
            screenshot(&tab, "design.png");
        }
        let s = click(&tab, "next");
        assert_eq!(s["open"]["generation"], g + 1, "{s}");
        let rated = &server.state()["open"];
        assert_eq!(rated["generation"], g + 1);
    }
    let design = server.state();
    let gens = std::fs::read_to_string(dir.join("design.json")).unwrap();
    let saved: Value = serde_json::from_str(&gens).unwrap();
    let recorded = saved["open"]["generations"][2]["ratings"].clone();
    assert!(recorded.is_array(), "the ratings given are in design.json");
    assert_eq!(design["open"]["generation"], 3);
    set_sliders(&tab, &ratings_towards_calm(&server));
    let s = click(&tab, "keep");
    assert_eq!(s["keyframes"], 2, "{s}");
    assert!(s["open"].is_null());

    // SIGKILL halfway; --resume reaches the same state, and the page goes on with it
    let before = server.state();
    let server_file = std::fs::read(dir.join("design.json")).unwrap();
    server.kill9();
    assert_eq!(std::fs::read(dir.join("design.json")).unwrap(), server_file);
    let server = DesignServer::resume(&dir);
    assert_eq!(
        first_difference(&server.state(), &before),
        None,
        "resumed to the same state"
    );
    let _ = tab.close(true);
    let tab = open(&browser, &server.url);
    assert_eq!(state(&tab)["keyframes"], 2);

    // keyframe 2: left support again (the swing continues), one generation, kept
    set_control(&tab, "support", "left", "change");
    set_control(&tab, "dt", "1.0", "input");
    click(&tab, "add");
    set_sliders(&tab, &ratings_towards_calm(&server));
    let s = click(&tab, "keep");
    assert_eq!(s["keyframes"], 3, "{s}");

    // keyframe 3: both feet; the right foot lands where the footstep tool says
    set_control(&tab, "support", "both", "change");
    let s = state(&tab);
    assert_eq!(s["footstep_shown"], true, "{s}");
    js(
        &tab,
        "(() => { document.getElementById('footstep').scrollIntoView({block: 'center'}); return true; })()",
    );
    let area = js(&tab, "window.hoapDesign.area()");
    assert_eq!(area["foot"], "right");
    let theta = area["thetas"][10].as_f64().unwrap();
    let limit = area["r_limit"][10].as_f64().expect("a feasible ray at 60°");
    let r = (0.5 * limit).min(0.02);
    let (cx, cy) = xy(&js(
        &tab,
        &format!("window.hoapDesign.footstepClientPoint({r}, {theta})"),
    ));
    tab.click_point(headless_chrome::browser::tab::point::Point { x: cx, y: cy })
        .expect("click in the top view");
    let l = state(&tab)["landing"].clone();
    assert!(
        (l["r_m"].as_f64().unwrap() - r).abs() < 0.002,
        "{l} (clicked r {r})"
    );
    assert!(
        (l["theta_rad"].as_f64().unwrap() - theta).abs() < 0.1,
        "{l} (clicked θ {theta})"
    );
    // the click turns the foot to the φ the area found feasible at the grid point at or beyond r
    let j = area["radii"]
        .as_array()
        .unwrap()
        .iter()
        .position(|x| x.as_f64().unwrap() >= l["r_m"].as_f64().unwrap() - 1e-9)
        .expect("a grid radius");
    let found = area["phi"][10][j].as_f64().expect("that point is feasible");
    assert!(
        (l["phi_rad"].as_f64().unwrap() - found).abs() < 1e-12,
        "{l}: the area found φ = {found} there"
    );
    // drag the footprint's toe 0.15 rad outward (the right foot: clockwise seen from above)
    let ankle = js(
        &tab,
        &format!(
            "window.hoapDesign.floorPoint({}, {})",
            l["r_m"], l["theta_rad"]
        ),
    );
    let yaw = area["support_sole"][2].as_f64().unwrap() - 0.15;
    let toe = (
        ankle[0].as_f64().unwrap() + 0.04 * yaw.cos(),
        ankle[1].as_f64().unwrap() + 0.04 * yaw.sin(),
    );
    let (tx, ty) = xy(&js(
        &tab,
        &format!("window.hoapDesign.floorClientPoint({}, {})", toe.0, toe.1),
    ));
    use Input::DispatchMouseEventTypeOption as M;
    mouse(&tab, M::MousePressed, cx, cy);
    for k in 1..=8 {
        let f = k as f64 / 8.0;
        mouse(&tab, M::MouseMoved, cx + (tx - cx) * f, cy + (ty - cy) * f);
    }
    mouse(&tab, M::MouseReleased, tx, ty);
    let l = state(&tab)["landing"].clone();
    assert!(
        (l["phi_rad"].as_f64().unwrap() - 0.15).abs() < 0.03,
        "dragged φ: {l}"
    );
    assert!(
        (l["r_m"].as_f64().unwrap() - r).abs() < 0.002,
        "the drag keeps the point: {l}"
    );
    screenshot(&tab, "footstep.png");
    set_control(&tab, "dt", "1.2", "input");
    let s = click(&tab, "add");
    let landed = &s["open"]["landing"];
    assert!(
        (landed["phi_rad"].as_f64().unwrap() - l["phi_rad"].as_f64().unwrap()).abs() < 1e-9,
        "{s}"
    );
    set_sliders(&tab, &ratings_towards_calm(&server));
    let s = click(&tab, "keep");
    assert_eq!(s["keyframes"], 4, "{s}");

    // save, and see it in the simulation
    let s = click(&tab, "save");
    let saved = PathBuf::from(s["saved"].as_str().expect("a saved path"));
    assert_eq!(saved, dir.join("motion.toml"));
    let s = click(&tab, "simulate");
    std::thread::sleep(Duration::from_millis(800));
    screenshot(&tab, "simulation.png");
    assert_eq!(
        s["simulated"], "ok",
        "the designed motion stands in the simulation: {s}"
    );

    // the saved file: export and evaluate take it, and it does not fall
    let o = output(
        hoap_evo()
            .arg("export")
            .arg(&saved)
            .arg("--out")
            .arg(dir.join("export")),
    );
    assert!(o.status.success(), "export: {}", describe(&o));
    let o = output(hoap_evo().args(["--json", "evaluate"]).arg(&saved));
    assert!(o.status.success(), "evaluate: {}", describe(&o));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["fell"], false, "{e}");
    assert_eq!(e["status"], "ok", "{e}");

    // phase 2 on it: a short kick run whose base motion is the designed one
    let config = dir.join("run.toml");
    std::fs::write(
        &config,
        format!(
            "task = \"kick\"\n\n[kick]\nmotion = {:?}\n",
            saved.display().to_string()
        ),
    )
    .unwrap();
    let run = dir.join("run");
    let o = output(
        hoap_evo()
            .args(["--json", "run", "--config"])
            .arg(&config)
            .args([
                "--algorithm",
                "moga",
                "--islands",
                "1",
                "--population",
                "4",
                "--generations",
                "1",
            ])
            .args([
                "--backend",
                "threads",
                "--evaluators",
                "1",
                "--seed",
                "2",
                "--out",
            ])
            .arg(&run),
    );
    assert!(
        o.status.success(),
        "kick run on the designed motion: {}",
        describe(&o)
    );
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["finished"], true, "{summary}");
    assert!(run.join("front.json").is_file());
    server.stop();
}

fn press(tab: &Tab, key: &str) {
    tab.press_key(key)
        .unwrap_or_else(|e| panic!("key {key}: {e}"));
}

/// Clicks a candidate's "best" or "worst" button (a real mouse click) and
/// waits for the next generation.
fn choose(tab: &Tab, class: &str, index: usize) -> Value {
    let before = state(tab)["actions"].as_u64().unwrap();
    let sel = format!(".cell[data-index='{index}'] .{class}");
    js(
        tab,
        &format!(
            "(() => {{ document.querySelector(\"{sel}\").scrollIntoView({{block: 'center'}}); return true; }})()"
        ),
    );
    tab.find_element(&sel)
        .unwrap_or_else(|e| panic!("{sel}: {e}"))
        .click()
        .unwrap_or_else(|e| panic!("click {sel}: {e}"));
    wait_for(tab, 240, &format!("{sel} to be done"), |s| {
        s["busy"] == false && s["actions"].as_u64().unwrap() > before
    })
}

fn wait_generation(tab: &Tab, g: u64) -> Value {
    wait_for(tab, 240, &format!("generation {g}"), |s| {
        s["busy"] == false && s["open"]["generation"].as_u64() == Some(g)
    })
}

#[test]
fn pick_the_best_mark_the_worst_and_the_keyboard_with_the_model() {
    let dir = scratch_dir("design-browser-choose").join("design");
    // more than nine candidates: the buttons reach every one, the keys the first nine
    let server = DesignServer::new_design(&dir, 4, 12);
    let browser = browser();
    let tab = open(&browser, &server.url);
    assert_eq!(state(&tab)["breeding"], "model");
    set_control(&tab, "support", "left", "change");
    let s = click(&tab, "add");
    let n = s["open"]["candidates"].as_u64().unwrap() as usize;
    assert!(n >= 10, "{n} feasible candidates of 12");
    assert!(
        s["predicted"]
            .as_array()
            .unwrap()
            .iter()
            .all(Value::is_null),
        "no prediction before the first rating: {s}"
    );
    // "best" under candidate 2: one click gives the next generation
    let s = choose(&tab, "pick-best", 2);
    assert_eq!(s["open"]["generation"], 1, "{s}");
    let shown = s["predicted_shown"].as_array().unwrap();
    assert_eq!(
        shown.len(),
        s["open"]["candidates"].as_u64().unwrap() as usize
    );
    assert!(
        shown
            .iter()
            .all(|t| t.as_str().unwrap().starts_with("model ")
                && t.as_str().unwrap().contains(" ± ")),
        "each candidate shows its predicted rating ± sd: {shown:?}"
    );
    let api = server.state();
    for (c, text) in api["open"]["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .zip(shown)
    {
        let want = format!(
            "model {:.1} ± {:.1}",
            c["predicted"].as_f64().unwrap(),
            c["predicted_sd"].as_f64().unwrap()
        );
        assert_eq!(text.as_str().unwrap(), want);
    }
    std::thread::sleep(Duration::from_millis(500));
    screenshot(&tab, "design-model.png");
    // "worst" under the last candidate (beyond the keys' nine)
    let last = s["open"]["candidates"].as_u64().unwrap() as usize - 1;
    assert!(last >= 9, "{last}");
    let s = choose(&tab, "mark-worst", last);
    assert_eq!(s["open"]["generation"], 2, "{s}");
    let saved: Value =
        serde_json::from_slice(&std::fs::read(dir.join("design.json")).unwrap()).unwrap();
    assert_eq!(saved["open"]["generations"][0]["best"], 2);
    assert_eq!(saved["open"]["generations"][1]["worst"], last);
    // keyboard: 3 chooses candidate 2, 3 again unchooses it, 5 chooses 4, Enter breeds
    js(
        &tab,
        "(() => { document.activeElement && document.activeElement.blur(); return true; })()",
    );
    press(&tab, "3");
    assert_eq!(state(&tab)["chosen"], 2);
    press(&tab, "3");
    assert!(state(&tab)["chosen"].is_null());
    press(&tab, "5");
    assert_eq!(state(&tab)["chosen"], 4);
    screenshot(&tab, "design-keyboard.png");
    press(&tab, "Enter");
    let s = wait_generation(&tab, 3);
    assert!(
        s["chosen"].is_null(),
        "a new generation has no choice yet: {s}"
    );
    let saved: Value =
        serde_json::from_slice(&std::fs::read(dir.join("design.json")).unwrap()).unwrap();
    assert_eq!(
        saved["open"]["generations"][2]["best"], 4,
        "Enter sent the chosen one"
    );
    // Enter with nothing chosen: the sliders' ratings, as "next generation"
    let m = s["open"]["candidates"].as_u64().unwrap() as usize;
    let r: Vec<f64> = (0..m).map(|i| (i % 5) as f64 * 2.0).collect();
    set_sliders(&tab, &r);
    press(&tab, "Enter");
    wait_generation(&tab, 4);
    let saved: Value =
        serde_json::from_slice(&std::fs::read(dir.join("design.json")).unwrap()).unwrap();
    assert_eq!(
        saved["open"]["generations"][3]["ratings"],
        serde_json::json!(r)
    );
    assert!(saved["open"]["generations"][3]["best"].is_null());
    server.stop();
}
