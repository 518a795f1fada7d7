//! Helpers for the end-to-end tests in `tests/tests/`: locating the real
//! `hoap-evo` and `hoap-evaluator` binaries that cargo built beside this test
//! executable, running them, and fresh scratch directories.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU32, Ordering};

/// The directory holding the workspace's binaries (target/<profile>/).
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable has a path");
    // target/<profile>/deps/<test-exe> -> target/<profile>
    exe.parent()
        .and_then(Path::parent)
        .expect("test executables live in target/<profile>/deps")
        .to_path_buf()
}

/// Path of a workspace binary; panics with a clear hint if it was not built.
pub fn bin(name: &str) -> PathBuf {
    let path = bin_dir().join(name);
    assert!(
        path.exists(),
        "{} not found: run `cargo test --workspace --release` (or build the workspace) first",
        path.display()
    );
    path
}

/// A `hoap-evo` command with logs quietened and no colour.
pub fn hoap_evo() -> Command {
    let mut cmd = Command::new(bin("hoap-evo"));
    cmd.env("HOAP_EVALUATOR_BIN", bin("hoap-evaluator"));
    cmd.env("NO_COLOR", "1");
    cmd
}

/// The repository root (for models/motions/*.toml).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// A fresh, empty scratch directory unique to this process and call.
pub fn scratch_dir(tag: &str) -> PathBuf {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let n = COUNTER.fetch_add(1, Ordering::SeqCst);
    let dir = std::env::temp_dir().join(format!("hoap-e2e-{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs a command, returning its output; panics if it could not be started.
pub fn output(cmd: &mut Command) -> Output {
    cmd.output().expect("the binary starts")
}

/// stdout and stderr of an output, for assertion messages.
pub fn describe(out: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}\n--- stderr\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}
