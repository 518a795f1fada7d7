//! `hoap-evo design` through its JSON API (the one the page uses), without a
//! browser: a scripted user whose ratings are the closeness to a hidden
//! target pose (the interactive GA must learn from ratings), bad input (4xx,
//! a clear message, the design directory unchanged), and SIGKILL of the
//! server followed by `--resume` (the same state, and the same candidates
//! afterwards as a design that was never killed), and steps: a 5 cm forward
//! step and a 3 cm sideways one after a left-support pose, saved, evaluated
//! standing and played by the viewer. The scripted user's
//! figures are written to target/design-figures/scripted_user.csv.

use std::path::Path;

use hoap_tests::design::{DesignServer, candidate_genes, first_difference};
use hoap_tests::viewer::{Viewer, api};
use hoap_tests::{bin_dir, describe, hoap_evo, output, scratch_dir};
use serde_json::{Value, json};

const GENES: usize = 18;
const RATING_MAX: f64 = 10.0;

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A hidden target in [0, 1]^18 from `seed` (a small LCG: the test's own randomness).
fn target(seed: u64) -> Vec<f64> {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..GENES)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

/// Ratings (10 at the target, 0 at the farthest corner) and the best distance.
fn rate(state: &Value, target: &[f64]) -> (Vec<f64>, f64) {
    let d: Vec<f64> = candidate_genes(state)
        .iter()
        .map(|g| distance(g, target))
        .collect();
    let max = (GENES as f64).sqrt();
    let best = d.iter().copied().fold(f64::INFINITY, f64::min);
    (
        d.iter().map(|x| RATING_MAX * (1.0 - x / max)).collect(),
        best,
    )
}

fn design_file(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join("design.json")).expect("design.json")
}

#[test]
fn a_scripted_user_teaches_the_interactive_ga_in_at_least_9_of_10_seeds() {
    const SEEDS: u64 = 10;
    const GENERATIONS: usize = 10;
    let mut rows = vec!["seed,generation,best_distance".to_string()];
    let mut improved = 0;
    let mut table: Vec<Vec<f64>> = Vec::new();
    for seed in 0..SEEDS {
        let dir = scratch_dir(&format!("design-user-{seed}"));
        let server = DesignServer::new_design(&dir, seed, 9);
        let target = target(seed);
        server.ok("keyframe", &json!({"support": "left", "dt_s": 1.0}));
        let mut best = Vec::new();
        for g in 0..GENERATIONS {
            let s = server.state();
            assert_eq!(s["open"]["generation"], g);
            assert_eq!(candidate_genes(&s).len(), 9);
            let (ratings, b) = rate(&s, &target);
            best.push(b);
            server.ok("next", &json!({"generation": g, "ratings": ratings}));
        }
        best.push(rate(&server.state(), &target).1);
        for (g, b) in best.iter().enumerate() {
            rows.push(format!("{seed},{g},{b:.6}"));
        }
        assert!(
            best.windows(2).all(|w| w[1] <= w[0] + 1e-12),
            "seed {seed}: the best-rated candidate is carried over, so the best never gets worse: {best:?}"
        );
        if best[GENERATIONS] < best[0] - 1e-9 {
            improved += 1;
        }
        eprintln!(
            "seed {seed}: best distance {:.3} -> {:.3}",
            best[0], best[GENERATIONS]
        );
        table.push(best);
        server.stop();
    }
    let out = bin_dir().parent().unwrap().join("design-figures");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("scripted_user.csv"), rows.join("\n") + "\n").unwrap();
    let mean = |g: usize| table.iter().map(|b| b[g]).sum::<f64>() / table.len() as f64;
    eprintln!(
        "mean best distance by generation: {}",
        (0..=GENERATIONS)
            .map(|g| format!("{:.3}", mean(g)))
            .collect::<Vec<_>>()
            .join(" ")
    );
    assert!(
        improved >= 9,
        "the best candidate got closer in only {improved} of {SEEDS} seeds"
    );
}

#[test]
fn bad_input_is_refused_with_a_4xx_and_changes_nothing() {
    let dir = scratch_dir("design-bad");
    let server = DesignServer::new_design(&dir, 5, 4);
    // no keyframe open yet: no generation exists
    let a = server.post("next", &json!({"generation": 0, "ratings": [1, 2, 3, 4]}));
    assert_eq!(a.status, 404, "{}", a.text);
    server.ok("keyframe", &json!({"support": "left", "dt_s": 1.0}));
    let before = design_file(&dir);
    let state_before = server.state();
    let n = candidate_genes(&state_before).len();
    let cases: Vec<(&str, Value, u16, &str)> = vec![
        (
            "next",
            json!({"generation": 0, "ratings": vec![11.0; n]}),
            400,
            "outside [0, 10]",
        ),
        (
            "next",
            json!({"generation": 0, "ratings": vec![-0.5; n]}),
            400,
            "outside [0, 10]",
        ),
        (
            "next",
            json!({"generation": 0, "ratings": vec![1.0; n + 1]}),
            400,
            "ratings for",
        ),
        (
            "next",
            json!({"generation": 0, "ratings": "high"}),
            400,
            "invalid type",
        ),
        (
            "next",
            json!({"generation": 7, "ratings": vec![1.0; n]}),
            404,
            "does not exist",
        ),
        (
            "keep",
            json!({"generation": 3, "candidate": 0}),
            404,
            "does not exist",
        ),
        (
            "keep",
            json!({"generation": 0, "candidate": n}),
            404,
            "does not exist",
        ),
        (
            "keyframe",
            json!({"support": "left", "dt_s": 1.0}),
            409,
            "being designed",
        ),
        (
            "next",
            json!({"generation": 0, "ratings": vec![1.0; n], "extra": 1}),
            400,
            "unknown field",
        ),
        ("fly", json!({}), 404, "no design action"),
    ];
    for (action, body, status, words) in &cases {
        let a = server.post(action, body);
        assert_eq!(a.status, *status, "{action} {body}: {}", a.text);
        let msg = a.body["error"].as_str().unwrap_or_default();
        assert!(
            msg.contains(words),
            "{action} {body}: message {msg:?} lacks {words:?}"
        );
        assert_eq!(
            design_file(&dir),
            before,
            "{action} {body} changed design.json"
        );
    }
    // a malformed body, and a body that is not declared JSON
    for (ct, body, status) in [
        (
            "application/json",
            &b"{\"generation\": 0, \"ratings\": [1,"[..],
            400,
        ),
        ("application/json", &b""[..], 400),
        (
            "text/plain",
            &b"{\"generation\": 0, \"ratings\": [1, 1, 1, 1]}"[..],
            415,
        ),
    ] {
        let a = server.request("POST", "/api/design/next", Some((ct, body)));
        assert_eq!(
            a.status,
            status,
            "{ct} {:?}: {}",
            String::from_utf8_lossy(body),
            a.text
        );
        assert!(
            a.body["error"].as_str().is_some_and(|m| !m.is_empty()),
            "{}",
            a.text
        );
        assert_eq!(design_file(&dir), before);
    }
    assert_eq!(first_difference(&server.state(), &state_before), None);
    // a footstep outside the feasible area: keep a left-support pose, then land the right foot
    server.ok("keep", &json!({"generation": 0, "candidate": 0}));
    let s = server.state();
    let area = &s["area"];
    assert_eq!(area["foot"], "right", "{area}");
    let before = design_file(&dir);
    for landing in [
        json!({"r_m": 0.3, "theta_rad": 1.5, "phi_rad": 0.0}),
        json!({"r_m": 0.0, "theta_rad": 2.5, "phi_rad": 0.0}),
        json!({"r_m": 0.01, "theta_rad": 1.0, "phi_rad": 1.2}),
    ] {
        let a = server.post(
            "keyframe",
            &json!({"support": "both", "dt_s": 1.0, "landing": landing}),
        );
        assert_eq!(a.status, 400, "{landing}: {}", a.text);
        let msg = a.body["error"].as_str().unwrap();
        assert!(msg.contains("right foot"), "{msg}");
        assert_eq!(design_file(&dir), before, "{landing} changed design.json");
    }
    // a point out of HOAP-1's reach: 2 cm beyond the sideways ray's limit; the message names it
    let thetas = area["thetas"].as_array().unwrap();
    let outward = thetas
        .iter()
        .position(|t| t.as_f64().unwrap().abs() < 1e-12)
        .expect("a sideways ray");
    let limit = area["r_limit"][outward].as_f64().unwrap_or(0.0);
    let a = server.post(
        "keyframe",
        &json!({"support": "both", "dt_s": 1.0,
                "landing": {"r_m": limit + 0.02, "theta_rad": 0.0, "phi_rad": 0.0}}),
    );
    assert_eq!(a.status, 400, "{}", a.text);
    let msg = a.body["error"].as_str().unwrap();
    let names = format!("outside the feasible area (r ≤ {limit:.4} m there)");
    assert!(
        msg.contains("right foot") && msg.contains(&names),
        "{msg} lacks {names:?}"
    );
    assert_eq!(design_file(&dir), before);
    // a point inside is accepted
    let theta = std::f64::consts::FRAC_PI_2;
    let r = area["r_limit"][12]
        .as_f64()
        .expect("a feasible forward ray")
        / 2.0;
    server.ok(
        "keyframe",
        &json!({"support": "both", "dt_s": 1.0, "landing": {"r_m": r, "theta_rad": theta, "phi_rad": 0.1}}),
    );
    assert_ne!(design_file(&dir), before);
    server.stop();
    // bad command lines exit 2
    for args in [
        vec!["design", "--resume", "/nonexistent/design", "--no-open"],
        vec!["design", "--population", "1", "--no-open", "--out"],
        vec!["design", "--resume", "x", "--seed", "3"],
    ] {
        let o = output(hoap_evo().args(&args));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", describe(&o));
    }
    let o = output(
        hoap_evo()
            .args(["design", "--no-open", "--population", "1", "--out"])
            .arg(scratch_dir("design-pop")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("2 to 36"),
        "{}",
        describe(&o)
    );
}

#[test]
fn sigkill_then_resume_continues_exactly() {
    let (a, b) = (scratch_dir("design-kill"), scratch_dir("design-twin"));
    let killed = DesignServer::new_design(&a, 21, 6);
    let twin = DesignServer::new_design(&b, 21, 6);
    let target = target(99);
    for s in [&killed, &twin] {
        s.ok("keyframe", &json!({"support": "left", "dt_s": 1.2}));
    }
    for g in 0..2 {
        let (r, _) = rate(&killed.state(), &target);
        killed.ok("next", &json!({"generation": g, "ratings": r}));
        twin.ok("next", &json!({"generation": g, "ratings": r}));
    }
    let before = killed.state();
    let file = design_file(&a);
    killed.kill9();
    assert_eq!(
        design_file(&a),
        file,
        "SIGKILL leaves the last saved design"
    );
    let resumed = DesignServer::resume(&a);
    let after = resumed.state();
    assert_eq!(
        first_difference(&after, &before),
        None,
        "the resumed design shows the same state"
    );
    // and continues as the design that was never killed
    let (r, _) = rate(&twin.state(), &target);
    resumed.ok("next", &json!({"generation": 2, "ratings": r}));
    twin.ok("next", &json!({"generation": 2, "ratings": r}));
    assert_eq!(
        candidate_genes(&resumed.state()),
        candidate_genes(&twin.state())
    );
    let mut x = resumed.state();
    let mut y = twin.state();
    for v in [&mut x, &mut y] {
        v["dir"] = Value::Null;
    }
    assert_eq!(first_difference(&x, &y), None);
    resumed.stop();
    twin.stop();
}

#[test]
fn a_design_from_a_motion_file_keeps_its_keyframes() {
    let dir = scratch_dir("design-from");
    let kick = hoap_tests::repo_root().join("models/motions/kick.toml");
    let d = dir.display().to_string();
    let k = kick.display().to_string();
    let server = DesignServer::start(&dir, &["--from", &k, "--out", &d, "--seed", "4"]);
    let s = server.state();
    let times: Vec<f64> = s["keyframes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k["time_s"].as_f64().unwrap())
        .collect();
    assert_eq!(times, [0.0, 1.6, 2.6, 4.4], "kick.toml's keyframes");
    assert_eq!(s["population"], 9, "the default population");
    assert!(
        s["kept"]["duration_s"].as_f64().unwrap() > 4.3,
        "the motion so far plays"
    );
    assert!(
        s["area"].is_null(),
        "kick.toml ends on both feet: no foot lands next"
    );
    server.ok("keyframe", &json!({"support": "right", "dt_s": 1.0}));
    assert_eq!(candidate_genes(&server.state()).len(), 9);
    let saved = server.ok("undo", &json!({}));
    assert_eq!(saved["ok"], true);
    let a = server.ok("save", &json!({}));
    let text = std::fs::read_to_string(a["path"].as_str().unwrap()).unwrap();
    assert_eq!(text.matches("[[keyframe]]").count(), 4, "{text}");
    server.stop();
}

#[test]
fn best_worst_and_predictions_over_the_api_and_plain_on_request() {
    let dir = scratch_dir("design-choose");
    let server = DesignServer::new_design(&dir, 8, 4);
    let s = server.state();
    assert_eq!(s["breeding"], "model", "model-assisted is the default");
    server.ok("keyframe", &json!({"support": "left", "dt_s": 1.0}));
    let s = server.state();
    let n = candidate_genes(&s).len();
    assert!(
        s["open"]["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["predicted"].is_null()),
        "nothing to predict from before the first rating"
    );
    let before = design_file(&dir);
    for (action, body, status, words) in [
        (
            "best",
            json!({"generation": 0, "candidate": n}),
            404,
            "does not exist",
        ),
        (
            "worst",
            json!({"generation": 1, "candidate": 0}),
            404,
            "does not exist",
        ),
        ("best", json!({"generation": 0}), 400, "missing field"),
        (
            "worst",
            json!({"generation": 0, "candidate": 0, "ratings": [1.0]}),
            400,
            "ratings for",
        ),
    ] {
        let a = server.post(action, &body);
        assert_eq!(a.status, status, "{action} {body}: {}", a.text);
        let msg = a.body["error"].as_str().unwrap_or_default();
        assert!(
            msg.contains(words),
            "{action} {body}: {msg:?} lacks {words:?}"
        );
        assert_eq!(
            design_file(&dir),
            before,
            "{action} {body} changed design.json"
        );
    }
    let picked = candidate_genes(&s)[1].clone();
    server.ok("best", &json!({"generation": 0, "candidate": 1}));
    let s = server.state();
    assert_eq!(s["open"]["generation"], 1);
    assert_eq!(
        candidate_genes(&s)[0],
        picked,
        "the picked one is carried over"
    );
    for c in s["open"]["candidates"].as_array().unwrap() {
        let p = c["predicted"].as_f64().expect("a predicted rating");
        let sd = c["predicted_sd"].as_f64().expect("its uncertainty");
        assert!((0.0..=RATING_MAX).contains(&p) && sd >= 0.0, "{c}");
    }
    let m = candidate_genes(&s).len();
    server.ok("worst", &json!({"generation": 1, "candidate": m - 1}));
    let saved: Value = serde_json::from_slice(&design_file(&dir)).unwrap();
    let g = &saved["open"]["generations"];
    assert_eq!(saved["breeding"], "model");
    assert_eq!(g[0]["best"], 1, "the preference is in design.json");
    assert_eq!(g[1]["worst"], m - 1);
    assert!(
        g[1]["bred"].as_u64().unwrap() >= 100,
        "hundreds bred: {}",
        g[1]["bred"]
    );
    server.stop();
    // --plain: the paper's GA, stored in design.json, no predictions
    let dir = scratch_dir("design-plain");
    let d = dir.display().to_string();
    let server = DesignServer::start(
        &dir,
        &["--out", &d, "--seed", "8", "--population", "4", "--plain"],
    );
    assert_eq!(server.state()["breeding"], "plain");
    server.ok("keyframe", &json!({"support": "left", "dt_s": 1.0}));
    server.ok("best", &json!({"generation": 0, "candidate": 0}));
    let s = server.state();
    assert!(
        s["open"]["candidates"][0]["predicted"].is_null(),
        "{}",
        s["open"]["candidates"][0]
    );
    let saved: Value = serde_json::from_slice(&design_file(&dir)).unwrap();
    assert_eq!(saved["breeding"], "plain");
    server.stop();
    let o = output(hoap_evo().args(["design", "--resume", &d, "--plain", "--no-open"]));
    assert_eq!(
        o.status.code(),
        Some(2),
        "--plain with --resume: {}",
        describe(&o)
    );
}

/// The ray of `area` at `deg` degrees.
fn ray(area: &Value, deg: f64) -> usize {
    area["thetas"]
        .as_array()
        .unwrap()
        .iter()
        .position(|t| (t.as_f64().unwrap().to_degrees() - deg).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no ray at {deg}°: {area}"))
}

/// A left-support pose kept (seed 3's first candidate), then both feet with
/// the right foot landing at `landing`: keeps the first candidate, saves,
/// and checks that `evaluate` has the saved motion standing and that the
/// viewer plays it. The saved file's text.
fn step(tag: &str, landing: Value, refused: Option<(Value, &str)>) -> String {
    let dir = scratch_dir(tag);
    let server = DesignServer::new_design(&dir, 3, 9);
    server.ok("keyframe", &json!({"support": "left", "dt_s": 1.0}));
    server.ok("keep", &json!({"generation": 0, "candidate": 0}));
    let s = server.state();
    let area = &s["area"];
    assert_eq!(area["foot"], "right", "{area}");
    let theta = landing["theta_rad"].as_f64().unwrap();
    let r = landing["r_m"].as_f64().unwrap();
    let i = ray(area, theta.to_degrees());
    assert!(
        area["r_limit"][i].as_f64().unwrap() >= r - 1e-9,
        "r = {r} at θ = {theta} is inside the area: {}",
        area["r_limit"]
    );
    if let Some((other, words)) = refused {
        let before = design_file(&dir);
        let a = server.post(
            "keyframe",
            &json!({"support": "both", "dt_s": 1.0, "landing": other}),
        );
        assert_eq!(a.status, 400, "{other}: {}", a.text);
        let msg = a.body["error"].as_str().unwrap();
        assert!(msg.contains(words), "{other}: {msg:?} lacks {words:?}");
        assert_eq!(design_file(&dir), before);
    }
    server.ok(
        "keyframe",
        &json!({"support": "both", "dt_s": 1.0, "landing": landing}),
    );
    let s = server.state();
    assert!(!candidate_genes(&s).is_empty(), "{}", s["status"]);
    assert_eq!(s["open"]["landing"], landing);
    server.ok("keep", &json!({"generation": 0, "candidate": 0}));
    let a = server.ok("save", &json!({}));
    server.stop();
    let saved = std::path::PathBuf::from(a["path"].as_str().unwrap());
    let text = std::fs::read_to_string(&saved).unwrap();
    assert_eq!(text.matches("[[keyframe]]").count(), 3, "{text}");
    // evaluate: it stands (not infeasible, not fallen)
    let o = output(hoap_evo().args(["--json", "evaluate"]).arg(&saved));
    assert!(o.status.success(), "evaluate: {}", describe(&o));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["status"], "ok", "{e}");
    assert_eq!(e["fell"], false, "{e}");
    // the viewer plays it: planned, simulated without a fall, its keyframes
    let viewer = Viewer::start(&saved);
    let m = api(&viewer.url, "/api/motion");
    viewer.stop();
    assert!(m["infeasible"].is_null(), "{}", m["infeasible"]);
    assert_eq!(m["keyframes"], json!([0.0, 1.0, 2.0]));
    let source = m["source_toml"].as_str().expect("the motion's text");
    assert!(
        text.ends_with(source),
        "the viewer's motion is the saved one: {source}"
    );
    let planned = m["planned"]["time"].as_array().expect("planned frames");
    assert!(planned.last().unwrap().as_f64().unwrap() >= 2.0 - 1e-9);
    assert_eq!(
        m["simulated"]["status"], "ok",
        "{}",
        m["simulated"]["status"]
    );
    text
}

#[test]
fn a_designed_5_cm_forward_step_saves_evaluates_standing_and_plays_in_the_viewer() {
    let landing = json!({"r_m": 0.05, "theta_rad": std::f64::consts::FRAC_PI_2, "phi_rad": 0.0});
    let text = step("design-step-forward", landing, None);
    assert!(text.contains("r_m = 0.05"), "{text}");
}

#[test]
fn a_3_cm_sideways_step_is_accepted_with_the_toes_turned_in() {
    // θ = 0 is straight outward; at φ = 0 HOAP-1's ankle roll (±18°) does not
    // reach it, and the refusal names the φ that does
    let straight = json!({"r_m": 0.03, "theta_rad": 0.0, "phi_rad": 0.0});
    let landing = json!({"r_m": 0.03, "theta_rad": 0.0, "phi_rad": -0.5});
    let text = step(
        "design-step-sideways",
        landing,
        Some((straight, "feasible with φ = -0.500 rad")),
    );
    assert!(text.contains("phi_rad = -0.5"), "{text}");
}
