//! Helpers for the end-to-end tests in `tests/tests/`: locating the real
//! `hoap-evo` and `hoap-evaluator` binaries that cargo built beside this test
//! executable, running them (in the foreground or in the background), fresh
//! scratch directories, and reading /proc and /dev/shm to find a run's
//! evaluator processes and iceoryx2 files.

pub mod browser;
pub mod design;
pub mod viewer;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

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

/// Starts `cmd`, a `hoap-evo` command that serves on a free loopback port
/// and prints its URL on its first line (`view`, `design`), in the
/// background; the child, the URL (asserted loopback) and the child's stdout,
/// to be kept open: the server must not write into a closed pipe.
pub fn start_server(
    cmd: &mut Command,
    what: &str,
) -> (Child, String, std::io::BufReader<std::process::ChildStdout>) {
    use std::io::BufRead;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap_or_else(|e| panic!("hoap-evo {what} starts: {e}"));
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout
        .read_line(&mut line)
        .unwrap_or_else(|e| panic!("{what} prints its URL: {e}"));
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no URL in {line:?}"))
        .to_string();
    assert!(
        url.starts_with("http://127.0.0.1:"),
        "loopback by default: {url}"
    );
    (child, url, stdout)
}

/// The flags of one `hoap-evo --json run`, field by field: each test states
/// the run it makes, and [`RunFlags::args`] spells it out.
#[derive(Clone, Copy, Debug)]
pub struct RunFlags<'a> {
    pub task: &'a str,
    pub algorithm: &'a str,
    pub islands: usize,
    pub population: usize,
    pub generations: usize,
    pub seed: u64,
    pub backend: &'a str,
    pub evaluators: usize,
}

impl RunFlags<'_> {
    /// The command line of this run into the run directory `out`.
    pub fn args(&self, out: &Path) -> Vec<String> {
        let mut args: Vec<String> = [
            "--json",
            "run",
            "--task",
            self.task,
            "--algorithm",
            self.algorithm,
        ]
        .map(String::from)
        .to_vec();
        for (flag, value) in [
            ("--islands", self.islands.to_string()),
            ("--population", self.population.to_string()),
            ("--generations", self.generations.to_string()),
            ("--seed", self.seed.to_string()),
            ("--backend", self.backend.to_string()),
            ("--evaluators", self.evaluators.to_string()),
        ] {
            args.push(flag.to_string());
            args.push(value);
        }
        args.push("--out".to_string());
        args.push(out.display().to_string());
        args
    }
}

/// The bytes of a run directory's front.json.
pub fn front(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join("front.json"))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.join("front.json").display()))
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

/// What `/proc/<pid>/stat` says of a process: its name, state and parent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProcStat {
    pub comm: String,
    pub state: char,
    pub ppid: u32,
    /// CPU time used so far (user + system), in clock ticks (`getconf CLK_TCK`, 100 on Linux).
    pub cpu_ticks: u64,
}

/// Reads `/proc/<pid>/stat`; `None` if the process is gone.
pub fn proc_stat(pid: u32) -> Option<ProcStat> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // "pid (comm) state ppid ...": comm may hold spaces and parentheses.
    let open = text.find('(')?;
    let close = text.rfind(')')?;
    let comm = text[open + 1..close].to_string();
    let mut rest = text[close + 1..].split_whitespace();
    let state = rest.next()?.chars().next()?;
    let ppid = rest.next()?.parse().ok()?;
    // Fields 14 and 15 of proc(5): utime and stime; `rest` starts at field 5 now.
    let mut times = rest.skip(9);
    let utime: u64 = times.next()?.parse().ok()?;
    let stime: u64 = times.next()?.parse().ok()?;
    Some(ProcStat {
        comm,
        state,
        ppid,
        cpu_ticks: utime + stime,
    })
}

/// Whether a process exists and is not a zombie.
pub fn alive(pid: u32) -> bool {
    proc_stat(pid).is_some_and(|s| s.state != 'Z' && s.state != 'X')
}

/// The live `hoap-evaluator` processes whose parent is `parent`.
pub fn evaluator_children(parent: u32) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let mut pids: Vec<u32> = entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|&pid| {
            proc_stat(pid)
                .is_some_and(|s| s.ppid == parent && s.comm == "hoap-evaluator" && s.state != 'Z')
        })
        .collect();
    pids.sort_unstable();
    pids
}

/// The value following `flag` on a process's command line.
pub fn cmdline_arg(pid: u32, flag: &str) -> Option<String> {
    let raw = std::fs::read(format!("/proc/{pid}/cmdline")).ok()?;
    let args: Vec<String> = raw
        .split(|&b| b == 0)
        .map(|a| String::from_utf8_lossy(a).into_owned())
        .collect();
    let at = args.iter().position(|a| a == flag)?;
    args.get(at + 1).cloned()
}

/// What an evaluator's command line says about the pool run it belongs to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PoolRun {
    /// The run id (`--run-id`); the run's iceoryx2 files start with `hoap_<id>_`.
    pub run_id: String,
    /// The run's private directory (parent of `--iceoryx2-root`).
    pub dir: PathBuf,
    /// The run's iceoryx2 root directory.
    pub iceoryx2_root: PathBuf,
}

/// The pool run of evaluator `pid`, from its command line.
pub fn pool_run_of(pid: u32) -> Option<PoolRun> {
    let run_id = cmdline_arg(pid, "--run-id")?;
    let root = PathBuf::from(cmdline_arg(pid, "--iceoryx2-root")?);
    Some(PoolRun {
        run_id,
        dir: root.parent()?.to_path_buf(),
        iceoryx2_root: root,
    })
}

/// The files in /dev/shm carrying the iceoryx2 prefix of `run_id`.
pub fn shm_files(run_id: &str) -> Vec<PathBuf> {
    let prefix = format!("hoap_{run_id}_");
    let Ok(entries) = std::fs::read_dir("/dev/shm") else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .collect();
    files.sort();
    files
}

/// Every file below `dir`, recursively (empty if it does not exist).
pub fn files_below(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let path = e.path();
        if path.is_dir() {
            out.extend(files_below(&path));
        } else {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// Sends `signal` (e.g. "-9", "-INT") to `pid` with kill(1).
pub fn signal(pid: u32, signal: &str) {
    let status = Command::new("kill")
        .arg(signal)
        .arg(pid.to_string())
        .status()
        .expect("kill(1) runs");
    assert!(status.success(), "kill {signal} {pid} failed");
}

/// Sends `signal` to every process of process group `pgid`, as a terminal's
/// Ctrl-C does to its foreground job.
pub fn signal_group(pgid: u32, signal: &str) {
    let status = Command::new("kill")
        .arg(signal)
        .arg("--")
        .arg(format!("-{pgid}"))
        .status()
        .expect("kill(1) runs");
    assert!(status.success(), "kill {signal} -- -{pgid} failed");
}

/// Polls `check` every 20 ms until it returns `Some` or `timeout` passes.
pub fn wait_for<T>(timeout: Duration, mut check: impl FnMut() -> Option<T>) -> Option<T> {
    let deadline = Instant::now() + timeout;
    loop {
        if let Some(v) = check() {
            return Some(v);
        }
        if Instant::now() >= deadline {
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A `hoap-evo` started in the background, its stdout and stderr going to
/// files in `log_dir` (so a long run never blocks on a full pipe).
pub struct Background {
    pub child: Child,
    pub stdout: PathBuf,
    pub stderr: PathBuf,
}

impl Background {
    /// Starts `hoap-evo args...`; logs go to `<log_dir>/<tag>.stdout|stderr`.
    pub fn start<S: AsRef<std::ffi::OsStr>>(args: &[S], log_dir: &Path, tag: &str) -> Background {
        Background::spawn(hoap_evo(), args, log_dir, tag)
    }

    /// As [`Background::start`], in a process group of its own (led by it),
    /// as a shell starts a foreground job: see [`signal_group`].
    pub fn start_in_group<S: AsRef<std::ffi::OsStr>>(
        args: &[S],
        log_dir: &Path,
        tag: &str,
    ) -> Background {
        use std::os::unix::process::CommandExt;
        let mut cmd = hoap_evo();
        cmd.process_group(0);
        Background::spawn(cmd, args, log_dir, tag)
    }

    fn spawn<S: AsRef<std::ffi::OsStr>>(
        mut cmd: Command,
        args: &[S],
        log_dir: &Path,
        tag: &str,
    ) -> Background {
        let stdout = log_dir.join(format!("{tag}.stdout"));
        let stderr = log_dir.join(format!("{tag}.stderr"));
        let child = cmd
            .args(args)
            .stdin(Stdio::null())
            .stdout(std::fs::File::create(&stdout).expect("stdout file"))
            .stderr(std::fs::File::create(&stderr).expect("stderr file"))
            .spawn()
            .expect("hoap-evo starts");
        Background {
            child,
            stdout,
            stderr,
        }
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Waits for the exit; returns the exit code, stdout and stderr.
    pub fn finish(mut self) -> Finished {
        let status = self.child.wait().expect("wait for hoap-evo");
        Finished {
            code: status.code(),
            stdout: std::fs::read_to_string(&self.stdout).unwrap_or_default(),
            stderr: std::fs::read_to_string(&self.stderr).unwrap_or_default(),
        }
    }
}

/// A finished background `hoap-evo`.
#[derive(Debug)]
pub struct Finished {
    /// Exit code (`None` if killed by a signal).
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

impl Finished {
    /// The `--json` summary; panics with the output if it is not JSON.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::from_str(&self.stdout).unwrap_or_else(|e| panic!("--json summary: {e}\n{self}"))
    }
}

impl std::fmt::Display for Finished {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
            self.code, self.stdout, self.stderr
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proc_stat_reads_this_process() {
        // Burn a little CPU so that utime + stime is not zero.
        let t = Instant::now();
        let mut x = 0u64;
        while t.elapsed() < Duration::from_millis(50) {
            x = x.wrapping_mul(31).wrapping_add(1);
        }
        std::hint::black_box(x);
        let me = proc_stat(std::process::id()).expect("/proc/self exists");
        let exe = std::env::current_exe().unwrap();
        let name = exe.file_name().unwrap().to_string_lossy();
        assert!(name.starts_with(&me.comm), "{me:?} vs {name}");
        assert!(alive(std::process::id()));
        assert!(me.ppid > 0);
        assert!(me.cpu_ticks >= 1, "{me:?}");
        assert!(proc_stat(u32::MAX).is_none());
    }
}
