//! What the command-line tests share: a fresh temporary directory, the
//! `hoap-evo` binary run with arguments, its JSON answer, and its refusal;
//! where the `hoap-evaluator` binary is.
#![allow(dead_code)] // each test file uses its own part

use std::path::PathBuf;
use std::process::{Command, Output};

/// `$TMP/hoap-evo-<suite>-<pid>-<name>`, removed if it exists.
pub(crate) fn temp_dir(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hoap-evo-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs the built `hoap-evo` with `args`.
pub(crate) fn hoap_evo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
        .args(args)
        .output()
        .expect("hoap-evo runs")
}

/// The JSON on stdout of a command that must have succeeded.
pub(crate) fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Asserts exit code 2 with `needle` in the message.
pub(crate) fn refused(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "expected {needle:?} in: {err}");
}

/// target/<profile>/hoap-evaluator: a test binary lives in target/<profile>/deps/.
pub(crate) fn evaluator_bin() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let bin = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("hoap-evaluator");
    assert!(
        bin.is_file(),
        "{} missing: build the workspace (cargo test --workspace)",
        bin.display()
    );
    bin
}
