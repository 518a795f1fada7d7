//! `hoap-evo model`: the JSON summary, and exit code 2 with the file named for
//! a missing or malformed URDF.

use std::process::{Command, Output};

fn hoap_evo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args(args)
        .output()
        .expect("run hoap-evo")
}

#[test]
fn model_json_summarises_hoap1() {
    let out = hoap_evo(&["model", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 20);
    assert_eq!(joints[0]["name"], "r_hip_yaw");
    assert_eq!(joints[0]["index"], 0);
    assert_eq!(joints[19]["name"], "l_elbow");
    for j in joints {
        assert!(j["lower"].as_f64().unwrap() < j["upper"].as_f64().unwrap());
        assert_eq!(j["effort"].as_f64(), Some(9.0));
        assert_eq!(j["velocity"].as_f64(), Some(5.0));
    }
    assert_eq!(v["links"].as_array().unwrap().len(), 21);
    assert_eq!(v["links"][0]["name"], "waist");
    let mass = v["total_mass_kg"].as_f64().unwrap();
    assert!((mass - 5.885).abs() < 0.05, "{mass}");
    let height = v["standing"]["waist_height_m"].as_f64().unwrap();
    assert!((height - 0.237).abs() < 1e-9, "{height}");
    let com = v["standing"]["com_m"].as_array().unwrap();
    assert_eq!(com.len(), 3);
    assert!(com[2].as_f64().unwrap() > 0.2);
}

#[test]
fn model_text_lists_joints() {
    let out = hoap_evo(&["model"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("l_ankle_roll"));
    assert!(text.contains("waist height 0.2370 m"), "{text}");
}

#[test]
fn missing_urdf_exits_2_naming_the_file() {
    let out = hoap_evo(&["model", "--urdf", "/nonexistent.urdf"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent.urdf"), "{err}");
}

#[test]
fn malformed_urdf_exits_2_naming_the_file() {
    let dir = std::env::temp_dir().join(format!("hoap-evo-cli-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "broken.urdf",
            "<robot name=\"x\">\n  <link name=\"waist\">\n</robot",
        ),
        (
            "empty.urdf",
            "<robot name=\"x\"><link name=\"waist\"/></robot>",
        ),
    ];
    for (name, text) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = hoap_evo(&["model", "--urdf", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(path.to_str().unwrap()), "{name}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
