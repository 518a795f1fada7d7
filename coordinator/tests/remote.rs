//! Remote evaluators over zenoh on loopback, as a user runs them: `hoap-evo
//! run --listen` with its local pool, `hoap-evaluator --connect` processes
//! joining it; the front is that of the local pool alone; strangers (a wrong
//! token, a wrong wire version) get no work and change nothing; listening on
//! the network without authentication is refused.

mod common;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{hoap_evo, refused, temp_dir};

/// target/<profile>/hoap-evaluator: this test binary lives in target/<profile>/deps/.
fn evaluator_bin() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let bin = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("hoap-evaluator");
    assert!(
        bin.is_file(),
        "{} missing: build the workspace",
        bin.display()
    );
    bin
}

/// A loopback port that was free a moment ago.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A small ZDT run on one local evaluator into `out`.
fn run_args(out: &Path) -> Vec<String> {
    [
        "--json",
        "run",
        "--task",
        "zdt1",
        "--algorithm",
        "nsga2",
        "--islands",
        "2",
        "--population",
        "12",
        "--generations",
        "6",
        "--seed",
        "5",
        "--evaluators",
        "1",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

/// A child that is killed if the test fails before it is waited for.
struct Guard(Option<Child>);

impl Guard {
    fn spawn(cmd: &mut Command) -> Guard {
        Guard(Some(
            cmd.stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("the binary starts"),
        ))
    }

    /// Waits up to `limit` for the child's exit; kills it and fails the test after.
    fn wait(&mut self, limit: Duration, what: &str) -> Output {
        let mut child = self.0.take().expect("waited once");
        let deadline = Instant::now() + limit;
        loop {
            if child.try_wait().unwrap().is_some() {
                return child.wait_with_output().unwrap();
            }
            if Instant::now() > deadline {
                let _ = child.kill();
                let out = child.wait_with_output().unwrap();
                panic!(
                    "{what} did not exit within {limit:?}; stderr:\n{}",
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn wait_for_file(path: &Path, limit: Duration) -> String {
    let deadline = Instant::now() + limit;
    loop {
        if let Ok(mut f) = std::fs::File::open(path) {
            let mut text = String::new();
            f.read_to_string(&mut text).unwrap();
            if text.ends_with('\n') {
                return text.trim().to_string();
            }
        }
        assert!(
            Instant::now() < deadline,
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn evaluator(connect: &str, extra: &[&str]) -> Command {
    let mut cmd = Command::new(evaluator_bin());
    cmd.args(["--connect", connect, "--workers", "1"])
        .args(extra);
    cmd
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The number in the remote evaluator's closing line "answered N jobs".
fn answered(o: &Output) -> u64 {
    let err = stderr(o);
    let at = err
        .find("answered ")
        .unwrap_or_else(|| panic!("no closing line in: {err}"));
    err[at + "answered ".len()..]
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("bad closing line in: {err}"))
}

#[test]
fn remote_evaluators_over_zenoh_write_the_front_of_the_local_pool_alone() {
    let base = temp_dir("remote", "front");
    std::fs::create_dir_all(&base).unwrap();
    let alone = base.join("alone");
    let out = hoap_evo(
        &run_args(&alone)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));

    let mixed = base.join("mixed");
    let token_file = base.join("token");
    let connect = format!("tcp/127.0.0.1:{}", free_port());
    let mut coordinator = Guard::spawn(
        Command::new(env!("CARGO_BIN_EXE_hoap-evo"))
            .args(run_args(&mixed))
            .args(["--listen", &connect, "--await-remote", "2", "--token-file"])
            .arg(&token_file),
    );
    let token = wait_for_file(&token_file, Duration::from_secs(60));
    let meta = std::fs::metadata(&token_file).unwrap();
    use std::os::unix::fs::PermissionsExt;
    assert_eq!(
        meta.permissions().mode() & 0o777,
        0o600,
        "the token file is private"
    );

    // A stranger with the run's key but not its secret: refused, no work.
    let (run_key, _) = token.split_once('.').unwrap();
    let wrong = format!("{run_key}.{}", "0".repeat(32));
    let mut stranger = Guard::spawn(&mut evaluator(&connect, &["--token", &wrong]));
    // One that speaks another wire version: refused, no work.
    let mut old = Guard::spawn(&mut evaluator(
        &connect,
        &["--token", &token, "--fault-wire-version", "999"],
    ));
    let stranger = stranger.wait(Duration::from_secs(60), "the stranger");
    refused(&stranger, "wrong token");
    let old = old.wait(Duration::from_secs(60), "the old evaluator");
    refused(&old, "wire version 999");

    let token_arg = token_file.display().to_string();
    let mut remotes: Vec<Guard> = (0..2)
        .map(|_| Guard::spawn(&mut evaluator(&connect, &["--token-file", &token_arg])))
        .collect();
    let run = coordinator.wait(Duration::from_secs(180), "the coordinator");
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(summary["lost_evaluations"], 0, "{summary}");
    assert_eq!(summary["evaluations"], 2 * 12 * 7, "{summary}");
    // The evaluators leave when the run ends, having done some of its work.
    let mut remote_jobs = 0;
    for (n, remote) in remotes.iter_mut().enumerate() {
        let o = remote.wait(Duration::from_secs(30), "a remote evaluator");
        assert_eq!(o.status.code(), Some(0), "remote {n}: {}", stderr(&o));
        let jobs = answered(&o);
        assert!(jobs > 0, "remote {n} answered no job: {}", stderr(&o));
        remote_jobs += jobs;
    }
    assert!(remote_jobs < 2 * 12 * 7, "the local evaluator worked too");
    assert_eq!(
        std::fs::read(alone.join("front.json")).unwrap(),
        std::fs::read(mixed.join("front.json")).unwrap(),
        "the mixed run's front is the local pool's"
    );
    assert!(!token_file.exists(), "the token file is removed at the end");
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn listening_on_the_network_without_authentication_is_refused() {
    let base = temp_dir("remote", "refused");
    let out = base.join("r");
    let args = run_args(&out);
    let with = |extra: &[&str]| {
        let mut v: Vec<&str> = args.iter().map(String::as_str).collect();
        v.extend_from_slice(extra);
        hoap_evo(&v)
    };
    refused(
        &with(&["--listen", "tcp/0.0.0.0:7447"]),
        "not a loopback address",
    );
    refused(
        &with(&["--listen", "tcp/192.0.2.1:7447"]),
        "auth_dictionary",
    );
    refused(&with(&["--listen", "udp/127.0.0.1:7447"]), "tcp/ADDR:PORT");
    refused(&with(&["--listen", "tcp/localhost"]), "tcp/ADDR:PORT");
    refused(
        &with(&["--listen", "tcp/127.0.0.1:7447", "--backend", "threads"]),
        "threads",
    );
    assert!(!out.exists(), "a refused run creates no run directory");
    // The evaluator's own bad input.
    let bin = evaluator_bin();
    let ev = |args: &[&str]| Command::new(&bin).args(args).output().unwrap();
    refused(
        &ev(&["--connect", "tcp/127.0.0.1:1", "--token", "nonsense"]),
        "bad run token",
    );
    refused(&ev(&["--connect", "tcp/127.0.0.1:1"]), "--token");
    refused(
        &ev(&[
            "--connect",
            "127.0.0.1:1",
            "--token",
            &format!("{}.{}", "a".repeat(16), "b".repeat(32)),
        ]),
        "tcp/HOST:PORT",
    );
    refused(
        &ev(&[
            "--connect",
            "tcp/127.0.0.1:1",
            "--token-file",
            "/nonexistent/token",
        ]),
        "token file",
    );
    let _ = std::fs::remove_dir_all(&base);
}
