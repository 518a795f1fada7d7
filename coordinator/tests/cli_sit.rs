//! `hoap-evo evaluate --task sit GENES` and `hoap-evo sit-figures` as a user
//! runs them: the committed best sit individual sits, its figures are
//! written, and bad input is an input error (exit 2) that names the place.

use std::path::PathBuf;
use std::process::{Command, Output};

fn best() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/genomes/sit-best.genes.toml")
}

fn hoap_evo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args(args)
        .output()
        .unwrap()
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("hoap-evo-cli-sit-{}-{name}", std::process::id()))
}

#[test]
fn the_committed_best_sits_and_its_figures_are_drawn() {
    let best = best();
    let out = hoap_evo(&[
        "--json",
        "evaluate",
        "--task",
        "sit",
        best.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let e: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(e["status"], "ok");
    assert_eq!(e["servo"], "paper", "a genes file brings its servos");
    assert_eq!(e["seated"], true, "{e}");
    assert!(e["waist_box_distance_m"].as_f64().unwrap() < 1e-3);
    assert!(e["box_first_contact_s"].as_f64().unwrap() > 0.5);

    let dir = temp("figures");
    let out = hoap_evo(&[
        "--json",
        "sit-figures",
        best.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["best"]["seated"], true);
    assert_eq!(
        r["best"]["fitness"], e["fitness"],
        "the same eq. 2 as the task"
    );
    // Both touch the box; the evolved motion lowers the waist onto it with
    // less of a drop than the same keyframes joined by straight lines.
    let best_drop = r["best"]["drop_m"].as_f64().unwrap();
    let linear_drop = r["linear"]["drop_m"].as_f64().unwrap();
    assert!(best_drop < 0.005, "best drops {best_drop} m");
    assert!(linear_drop > best_drop, "{linear_drop} against {best_drop}");
    for f in [
        "sit_path.svg",
        "sit_snapshots.svg",
        "sit_paths.csv",
        "sit_report.json",
    ] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(text.len() > 1000, "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_sit_input_is_an_input_error_that_names_it() {
    let dir = temp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.genes.toml");
    std::fs::write(
        &bad,
        "task = \"sit\"\nservo = \"paper\"\ngenes = [0.5, 2]\n",
    )
    .unwrap();
    let bad = bad.to_str().unwrap().to_string();
    let best = best();
    let best = best.to_str().unwrap();
    let missing = dir.join("missing.genes.toml");
    let missing = missing.to_str().unwrap().to_string();
    let out_dir = dir.join("out");
    let out_dir = out_dir.to_str().unwrap().to_string();
    for (args, says) in [
        (
            vec!["evaluate", "--task", "sit", bad.as_str()],
            "bad.genes.toml:3: genes",
        ),
        (
            vec!["sit-figures", bad.as_str(), "--out", out_dir.as_str()],
            "bad.genes.toml:3: genes",
        ),
        (
            vec!["sit-figures", missing.as_str(), "--out", out_dir.as_str()],
            "missing.genes.toml: cannot read",
        ),
        (
            vec!["evaluate", best],
            "a genes file is a sit genome: use --task sit",
        ),
        (
            vec![
                "evaluate",
                "--task",
                "sit",
                best,
                "--trace",
                out_dir.as_str(),
            ],
            "--trace: not for a genes file",
        ),
        (
            vec![
                "sit-figures",
                best,
                "--out",
                out_dir.as_str(),
                "--snapshots",
                "0",
            ],
            "--snapshots",
        ),
    ] {
        let out = hoap_evo(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sit_run_writes_its_best_genes_and_figures_draws_them() {
    let dir = temp("run");
    let out = hoap_evo(&[
        "run",
        "--task",
        "sit",
        "--algorithm",
        "ga",
        "--islands",
        "1",
        "--population",
        "2",
        "--generations",
        "1",
        "--backend",
        "threads",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let genes = std::fs::read_to_string(dir.join("best.genes.toml")).unwrap();
    assert!(
        genes.contains("task = \"sit\"") && genes.contains("servo = \"hoap1\""),
        "{genes}"
    );
    let out = hoap_evo(&["--json", "figures", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["servo"], "hoap1");
    for f in ["sit_path.svg", "sit_snapshots.svg"] {
        assert!(dir.join("figures").join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
