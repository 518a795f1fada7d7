//! End to end, issue 14: evaluators SIGKILLed at random moments through a
//! whole kick run change nothing; two runs started at once on one `--out`
//! never both run; the process pool runs for two users on one machine.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hoap_tests::{Background, RunFlags, bin, evaluator_children, front, hoap_evo, scratch_dir};

/// A small deterministic generator (xorshift64*) for the kill schedule.
struct Xorshift(u64);

impl Xorshift {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// SIGKILLs `pid`; whether it was there to be killed.
fn sigkill(pid: u32) -> bool {
    Command::new("kill")
        .args(["-9", &pid.to_string()])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn kick(backend: &str, generations: usize) -> RunFlags<'_> {
    RunFlags {
        task: "kick",
        algorithm: "moga",
        islands: 2,
        population: 4,
        generations,
        seed: 5,
        backend,
        evaluators: 2,
    }
}

/// Generations of the stormy run: enough for it to last about 60 s at this
/// machine's speed (measured by a 1-generation run), so that kills every
/// 1-3 s (2 s on average) number at least 20 on a fast machine and a slow
/// one alike, with a margin: the 1-generation probe's fixed start-up cost
/// makes it overstate an evaluation's cost, and islands without a barrier
/// lose less time to a kill. Kills only slow the run down further.
fn storm_generations(root: &Path) -> usize {
    let t = Instant::now();
    let probe =
        Background::start(&kick("threads", 1).args(&root.join("probe")), root, "probe").finish();
    assert_eq!(probe.code, Some(0), "{probe}");
    let per_evaluation = t.elapsed().as_secs_f64() / 16.0;
    let evaluations = 60.0 / per_evaluation;
    ((evaluations / 8.0).ceil() as usize).clamp(3, 80)
}

#[test]
fn evaluators_killed_every_one_to_three_seconds_lose_nothing_and_change_nothing() {
    let root = scratch_dir("storm");
    let calm_dir = root.join("calm");
    let storm_dir = root.join("storm");
    let generations = storm_generations(&root);
    let storm = Background::start(
        &kick("processes", generations).args(&storm_dir),
        &root,
        "storm",
    );
    let coordinator = storm.pid();
    let mut rng = Xorshift(0x9e37_79b9_7f4a_7c15);
    let mut kills = 0usize;
    let started = Instant::now();
    let mut child = storm;
    let finished = loop {
        // Every 1-3 s (uniform), a random evaluator of the run.
        let pause = Duration::from_secs_f64(1.0 + 2.0 * rng.next_f64());
        let until = Instant::now() + pause;
        let mut exited = None;
        while Instant::now() < until {
            if let Some(status) = child.child.try_wait().expect("wait") {
                exited = Some(status);
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        if exited.is_some() {
            break child.finish();
        }
        let evaluators = evaluator_children(coordinator);
        if evaluators.is_empty() {
            continue;
        }
        let victim = evaluators[(rng.next_f64() * evaluators.len() as f64) as usize];
        if sigkill(victim) {
            kills += 1;
        }
        assert!(
            started.elapsed() < Duration::from_secs(900),
            "the run under kills does not end"
        );
    };
    assert_eq!(finished.code, Some(0), "{finished}");
    let s = finished.summary();
    assert!(
        kills >= 20,
        "only {kills} evaluators were killed before the run ended: the run is too short for the test"
    );
    assert_eq!(s["finished"], true, "{s}");
    assert_eq!(s["lost_evaluations"], 0, "{kills} kills: {s}");
    assert!(
        s["retried_evaluations"].as_u64().is_some_and(|n| n > 0),
        "{s}"
    );
    assert_eq!(s["evaluations"], 2 * 4 * (generations + 1), "{s}");
    let calm =
        Background::start(&kick("threads", generations).args(&calm_dir), &root, "calm").finish();
    assert_eq!(calm.code, Some(0), "{calm}");
    assert!(
        front(&storm_dir) == front(&calm_dir),
        "front.json after {kills} kills differs from the straight run"
    );
    eprintln!(
        "storm: {generations} generations, {kills} evaluators killed, {} jobs retried, 0 lost, front.json identical",
        s["retried_evaluations"]
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// A fast run: zdt1 on threads, a few generations.
fn quick_run(out: &Path) -> Command {
    let mut cmd = hoap_evo();
    cmd.args([
        "--json",
        "run",
        "--task",
        "zdt1",
        "--algorithm",
        "nsga2",
        "--islands",
        "1",
        "--population",
        "8",
        "--generations",
        "3",
        "--backend",
        "threads",
        "--evaluators",
        "1",
        "--out",
    ])
    .arg(out)
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    cmd
}

#[test]
fn two_runs_started_at_once_on_one_out_never_both_run() {
    const TRIALS: usize = 100;
    let root = scratch_dir("claim");
    let mut refused_busy = 0;
    for trial in 0..TRIALS {
        let out = root.join(format!("t{trial}"));
        let a = quick_run(&out).spawn().expect("hoap-evo starts");
        let b = quick_run(&out).spawn().expect("hoap-evo starts");
        let outs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
        let codes: Vec<Option<i32>> = outs.iter().map(|o| o.status.code()).collect();
        let describe = || {
            outs.iter()
                .map(|o| {
                    format!(
                        "exit {:?}\n{}",
                        o.status.code(),
                        String::from_utf8_lossy(&o.stderr)
                    )
                })
                .collect::<Vec<_>>()
                .join("\n---\n")
        };
        let winners = codes.iter().filter(|c| **c == Some(0)).count();
        assert_eq!(winners, 1, "trial {trial}: {}", describe());
        let loser = outs.iter().find(|o| o.status.code() != Some(0)).unwrap();
        assert_eq!(
            loser.status.code(),
            Some(2),
            "trial {trial}: {}",
            describe()
        );
        let message = String::from_utf8_lossy(&loser.stderr);
        assert!(
            message.contains(&out.display().to_string()),
            "trial {trial}: the refusal does not name the directory: {message}"
        );
        if message.contains("in use by another run") {
            refused_busy += 1;
        }
        // The winner's directory is whole: its config, its front, its checkpoint.
        for file in ["config.toml", "front.json", "checkpoint.bin"] {
            assert!(out.join(file).exists(), "trial {trial}: no {file}");
        }
    }
    eprintln!(
        "claim: {TRIALS} trials, one run each; the other refused {refused_busy} times while the first ran, otherwise as a finished run"
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// A user made for the test, removed again however the test ends.
struct TestUser {
    name: String,
    uid: u32,
    gid: u32,
}

impl TestUser {
    fn create() -> TestUser {
        let name = format!("hoape2e{}", std::process::id());
        let status = Command::new("useradd")
            .args([
                "--no-create-home",
                "--shell",
                "/bin/sh",
                "--user-group",
                &name,
            ])
            .status()
            .expect("useradd runs (Debian's passwd package)");
        assert!(status.success(), "useradd {name} failed");
        let id = |flag: &str| -> u32 {
            let o = Command::new("id").args([flag, &name]).output().unwrap();
            String::from_utf8_lossy(&o.stdout).trim().parse().unwrap()
        };
        let (uid, gid) = (id("-u"), id("-g"));
        TestUser { name, uid, gid }
    }
}

impl Drop for TestUser {
    fn drop(&mut self) {
        let _ = Command::new("userdel").arg(&self.name).status();
    }
}

fn is_root() -> bool {
    let o = Command::new("id").arg("-u").output().expect("id runs");
    String::from_utf8_lossy(&o.stdout).trim() == "0"
}

/// A pool run (zdt1, 2 evaluator processes) into `out`.
fn pool_run(evo: &Path, evaluator: &Path, out: &Path) -> Command {
    let mut cmd = Command::new(evo);
    cmd.env("HOAP_EVALUATOR_BIN", evaluator)
        .env("NO_COLOR", "1")
        .args([
            "--json",
            "run",
            "--task",
            "zdt1",
            "--algorithm",
            "nsga2",
            "--islands",
            "2",
            "--population",
            "8",
            "--generations",
            "4",
            "--backend",
            "processes",
            "--evaluators",
            "2",
            "--out",
        ])
        .arg(out)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd
}

#[test]
fn the_pool_runs_for_two_users_on_one_machine() {
    use std::os::unix::fs::PermissionsExt;
    assert!(
        is_root(),
        "THIS TEST NEEDS ROOT: it creates a second user (useradd) to run the pool as two \
         users at once. CI runs as root; run it as root (or in CI) rather than skip it."
    );
    let user = TestUser::create();
    let root = scratch_dir("two-users");
    std::fs::set_permissions(&root, std::fs::Permissions::from_mode(0o755)).unwrap();
    // The binaries where the other user can reach them.
    let bins = root.join("bin");
    std::fs::create_dir(&bins).unwrap();
    let copy = |name: &str| -> PathBuf {
        let to = bins.join(name);
        std::fs::copy(bin(name), &to).unwrap();
        std::fs::set_permissions(&to, std::fs::Permissions::from_mode(0o755)).unwrap();
        to
    };
    let (evo, evaluator) = (copy("hoap-evo"), copy("hoap-evaluator"));
    std::fs::set_permissions(&bins, std::fs::Permissions::from_mode(0o755)).unwrap();
    let theirs = root.join("theirs");
    std::fs::create_dir(&theirs).unwrap();
    std::os::unix::fs::chown(&theirs, Some(user.uid), Some(user.gid)).unwrap();
    let mine = root.join("mine");

    // Ours first, so that our pool directory exists when theirs starts.
    let ours = pool_run(&evo, &evaluator, &mine).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // As the other user, with none of root's groups (setpriv, util-linux).
    let inner = pool_run(&evo, &evaluator, &theirs.join("run"));
    let mut cmd = Command::new("setpriv");
    cmd.args([
        format!("--reuid={}", user.uid),
        format!("--regid={}", user.gid),
        "--clear-groups".to_string(),
        "--".to_string(),
    ])
    .arg(inner.get_program())
    .args(inner.get_args())
    .env("HOAP_EVALUATOR_BIN", &evaluator)
    .env("NO_COLOR", "1")
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    cmd.env_remove("XDG_RUNTIME_DIR")
        .env("HOME", &theirs)
        .current_dir(&theirs);
    let other = cmd.spawn().unwrap();
    let results = [
        ("root", ours.wait_with_output().unwrap()),
        (user.name.as_str(), other.wait_with_output().unwrap()),
    ];
    for (who, o) in &results {
        assert_eq!(
            o.status.code(),
            Some(0),
            "the run of {who} failed:\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert_eq!(
        front(&mine),
        front(&theirs.join("run")),
        "the same run gives the same front for both users"
    );
    let pool_base = std::env::temp_dir().join(format!("hoap-evo-pool-{}", user.uid));
    if pool_base.exists() {
        use std::os::unix::fs::MetadataExt;
        let m = std::fs::metadata(&pool_base).unwrap();
        assert_eq!(m.uid(), user.uid, "{}", pool_base.display());
        assert_eq!(
            m.mode() & 0o077,
            0,
            "{} is open to others",
            pool_base.display()
        );
        let _ = std::fs::remove_dir_all(&pool_base);
    }
    let _ = std::fs::remove_dir_all(&root);
}
