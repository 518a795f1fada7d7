//! What the command-line tests share: a fresh temporary directory, the
//! `hoap-evo` binary run with arguments, its JSON answer, and its refusal;
//! where the `hoap-evaluator` binary is; the repository's root, and a
//! reference script run on this project's values, and a fixed stream of
//! test data.
#![allow(dead_code)] // each test file uses its own part

use std::path::{Path, PathBuf};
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

/// The repository's root.
pub(crate) fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Writes `cases` (the fixed data) and `results` (this project's values) as
/// DIR/cases.json and DIR/rust.json, runs `bash scripts/SCRIPT CASES
/// RESULTS` with `env` added, and asserts that it exits 0 (it compares them
/// with a reference library); its stdout.
pub(crate) fn check_with_script(
    script: &str,
    dir: &Path,
    cases: &impl serde::Serialize,
    results: &impl serde::Serialize,
    env: &[(&str, &str)],
) -> String {
    let cases_path = dir.join("cases.json");
    let results_path = dir.join("rust.json");
    std::fs::write(&cases_path, serde_json::to_string(cases).unwrap()).unwrap();
    std::fs::write(
        &results_path,
        serde_json::to_string_pretty(results).unwrap(),
    )
    .unwrap();
    let out = Command::new("bash")
        .arg(repo_root().join("scripts").join(script))
        .arg(&cases_path)
        .arg(&results_path)
        .envs(env.iter().copied())
        .output()
        .expect("bash runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "scripts/{script} failed (exit {:?}); the data and Rust results are in {}:\n{stdout}\n{stderr}",
        out.status.code(),
        dir.display()
    );
    stdout
}

/// A fixed stream of numbers in [0, 1) (xorshift64*), so the data never changes.
pub(crate) struct Stream(pub(crate) u64);

impl Stream {
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `n` values `shift + scale * u`, rounded to `decimals` (ties when few).
    pub(crate) fn sample(
        &mut self,
        n: usize,
        shift: f64,
        scale: f64,
        decimals: Option<i32>,
    ) -> Vec<f64> {
        (0..n)
            .map(|_| {
                let v = shift + scale * self.next();
                match decimals {
                    Some(d) => (v * 10f64.powi(d)).round() / 10f64.powi(d),
                    None => v,
                }
            })
            .collect()
    }

    pub(crate) fn index(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}
