//! The hoap-evaluator binary refuses bad command lines and bad task files
//! with exit code 2 and a message naming the problem.

use std::process::Command;

fn evaluator(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hoap-evaluator"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_arguments_exit_with_code_2() {
    let (code, err) = evaluator(&[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--run-id"), "{err}");

    let (code, err) = evaluator(&[
        "--run-id",
        "r1",
        "--evaluator-id",
        "seven",
        "--task",
        "t",
        "--iceoryx2-root",
        "/tmp",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("seven"), "{err}");
}

#[test]
fn a_missing_or_bad_task_file_exits_with_code_2() {
    let dir = std::env::temp_dir().join(format!("hoap-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.bin");
    let (code, err) = evaluator(&[
        "--run-id",
        "r1",
        "--evaluator-id",
        "0",
        "--task",
        missing.to_str().unwrap(),
        "--iceoryx2-root",
        "/tmp",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing.bin"), "{err}");

    let garbage = dir.join("garbage.bin");
    std::fs::write(&garbage, b"not a task").unwrap();
    let (code, err) = evaluator(&[
        "--run-id",
        "r1",
        "--evaluator-id",
        "0",
        "--task",
        garbage.to_str().unwrap(),
        "--iceoryx2-root",
        "/tmp",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("garbage.bin") && err.contains("magic"),
        "{err}"
    );

    let task = dir.join("task.bin");
    let spec = hoap_tasks::TaskSpec::Null(hoap_tasks::NullTask {
        genes: 2,
        spin_us: 0,
        sleep_us: 0,
    });
    hoap_protocol::wire::write_task_file(&task, &spec.encode()).unwrap();
    let (code, err) = evaluator(&[
        "--run-id",
        "bad/id",
        "--evaluator-id",
        "0",
        "--task",
        task.to_str().unwrap(),
        "--iceoryx2-root",
        "/tmp",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad run id"), "{err}");

    // A well-formed command line for a run that does not exist: a clear error, exit 1.
    let root = dir.join("iox");
    std::fs::create_dir_all(&root).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hoap-evaluator"))
        .args(["--run-id", "nosuchrun", "--evaluator-id", "3", "--task"])
        .arg(&task)
        .arg("--iceoryx2-root")
        .arg(&root)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("run nosuchrun has no evaluator 3"), "{err}");
    for entry in std::fs::read_dir("/dev/shm").unwrap().flatten() {
        if entry
            .file_name()
            .to_string_lossy()
            .starts_with("hoap_nosuchrun_")
        {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
