//! The process pool against real hoap-evaluator processes: results identical
//! to in-process evaluation, faults (SIGKILL, hang, garbage, poison job),
//! isolation of concurrent pools, and cleanup of processes and files.

mod common;

use std::path::PathBuf;

use common::evaluator_bin;

use hoap_coordinator::backend::Backend;
use std::time::{Duration, Instant};

use hoap_coordinator::backend::shm_files;
use hoap_coordinator::backend::{PoolConfig, PoolError, ProcessPool, TimeoutPolicy};
use hoap_tasks::NullTask;
use hoap_tasks::{ErrorKind, Status};
use hoap_tasks::{Evaluation, TaskSpec};
use hoap_tasks::{Zdt, ZdtTask};

/// A private runtime base per test, so tests running in parallel stay apart.
fn runtime_dir(test: &str) -> PathBuf {
    // Short: iceoryx2's socket paths live below it.
    std::env::temp_dir().join(format!("hpt{}{test}", std::process::id()))
}

fn config(test: &str, evaluators: usize) -> PoolConfig {
    config_in(runtime_dir(test), evaluators)
}

/// The pool's log lines in the test output (shown for failing tests).
fn init_logs() {
    let _ = tracing_subscriber::fmt()
        .with_test_writer()
        .with_env_filter("warn,hoap_coordinator=debug")
        .try_init();
}

fn config_in(base: PathBuf, evaluators: usize) -> PoolConfig {
    init_logs();
    PoolConfig {
        evaluators,
        evaluator_bin: Some(evaluator_bin()),
        runtime_dir: Some(base),
        ..PoolConfig::default()
    }
}

/// Deterministic genomes in [0, 1].
fn genomes(count: usize, genes: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..count)
        .map(|_| {
            (0..genes)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                })
                .collect()
        })
        .collect()
}

fn assert_same(a: &[Evaluation], b: &[Evaluation]) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(x.same_result(y), "job {i} differs: {x:?} against {y:?}");
    }
}

fn in_process(task: &TaskSpec, genomes: &[Vec<f64>]) -> Vec<Evaluation> {
    genomes.iter().map(|g| task.evaluate(g)).collect()
}

fn process_exists(pid: u32) -> bool {
    std::path::Path::new(&format!("/proc/{pid}")).exists()
        && !std::fs::read_to_string(format!("/proc/{pid}/stat"))
            .unwrap_or_default()
            .contains(") Z ")
}

/// No process, no shared memory, no run directory of the pool is left.
fn assert_clean(pids: &[u32], run_id: &str, run_dir: &std::path::Path) {
    for &pid in pids {
        assert!(!process_exists(pid), "evaluator pid {pid} still running");
    }
    let shm = shm_files(run_id);
    assert!(shm.is_empty(), "shared memory left: {shm:?}");
    assert!(
        !run_dir.exists(),
        "run directory {} left",
        run_dir.display()
    );
}

fn zdt() -> TaskSpec {
    TaskSpec::Zdt(ZdtTask {
        problem: Zdt::Zdt1,
        genes: 30,
    })
}

/// The run's runtime directory is closed to other users, and no file of the
/// run (below it, or its shared memory) is writable by them.
fn assert_private(run_id: &str, dir: &std::path::Path) {
    use std::os::unix::fs::MetadataExt;
    let mode = std::fs::metadata(dir).unwrap().mode();
    assert_eq!(
        mode & 0o077,
        0,
        "{} has mode {:o}",
        dir.display(),
        mode & 0o777
    );
    let mut files = shm_files(run_id);
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        files.push(d.clone());
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.file_type().unwrap().is_dir() {
                stack.push(e.path());
            } else {
                files.push(e.path());
            }
        }
    }
    assert!(files.len() > 3, "{files:?}");
    for f in files {
        let mode = std::fs::symlink_metadata(&f).unwrap().mode();
        assert_eq!(
            mode & 0o022,
            0,
            "{} is writable by others ({:o})",
            f.display(),
            mode & 0o777
        );
    }
}

#[test]
fn a_runtime_base_open_to_others_is_refused_naming_it() {
    use std::os::unix::fs::PermissionsExt;
    let base = runtime_dir("open");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::set_permissions(&base, std::fs::Permissions::from_mode(0o777)).unwrap();
    let e = ProcessPool::start(zdt(), config("open", 1))
        .err()
        .expect("an open base is refused")
        .to_string();
    assert!(e.contains(&base.display().to_string()), "{e}");
    assert!(e.contains("0700"), "{e}");
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn pool_results_equal_in_process_results_and_nothing_is_left() {
    let task = zdt();
    let batch = genomes(300, 30, 1);
    let mut bad = batch.clone();
    bad[7][3] = 2.0; // out of [0, 1]: lethal, and must stay so through the pool
    let mut pool = ProcessPool::start(task.clone(), config("equal", 2)).unwrap();
    let pids = pool.evaluator_pids();
    let run_id = pool.run_id().to_string();
    let dir = pool.runtime_dir().to_path_buf();
    assert_eq!(pids.len(), 2);
    assert!(
        !shm_files(&run_id).is_empty(),
        "the run's shared memory carries its prefix"
    );
    let first = pool.evaluate_batch(&batch).unwrap();
    assert_private(&run_id, &dir);
    assert_same(&first, &in_process(&task, &batch));
    let second = pool.evaluate_batch(&bad).unwrap();
    assert_same(&second, &in_process(&task, &bad));
    assert!(!second[7].status.is_feasible());
    assert!(pool.evaluate_batch(&[]).unwrap().is_empty());
    let stats = pool.stats();
    assert_eq!(stats.evaluations, 600);
    assert_eq!(
        (
            stats.lost_evaluations,
            stats.retried_evaluations,
            stats.evaluator_restarts
        ),
        (0, 0, 0)
    );
    drop(pool);
    assert_clean(&pids, &run_id, &dir);
    let _ = std::fs::remove_dir_all(runtime_dir("equal"));
}

fn null(spin_us: u64) -> TaskSpec {
    TaskSpec::Null(NullTask {
        genes: 4,
        spin_us,
        sleep_us: 0,
    })
}

fn kill9(pid: u32) {
    // SAFETY: signalling a child of a pool in this process.
    unsafe {
        libc::kill(pid as i32, libc::SIGKILL);
    }
}

#[test]
fn two_sigkills_mid_batch_lose_nothing_and_change_no_result() {
    // 60 jobs of 20 ms on 2 evaluators: at least 0.6 s of work, the kills land inside it.
    let task = null(20_000);
    let batch = genomes(60, 4, 2);
    let mut pool = ProcessPool::start(task.clone(), config("kill", 2)).unwrap();
    let pids = pool.evaluator_pids();
    let killer = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(100));
        kill9(pids[0]);
        std::thread::sleep(Duration::from_millis(150));
        kill9(pids[1]);
        pids
    });
    let faulty = pool.evaluate_batch(&batch).unwrap();
    let killed = killer.join().unwrap();
    let stats = pool.stats();
    assert_eq!(stats.lost_evaluations, 0);
    assert_eq!(stats.evaluator_restarts, 2, "{stats:?}");
    assert!(stats.retried_evaluations >= 2, "{stats:?}");
    assert_same(&faulty, &in_process(&task, &batch));
    // And the same as a fault-free run of the pool.
    let clean = pool.evaluate_batch(&batch).unwrap();
    assert_same(&faulty, &clean);
    let survivors = pool.evaluator_pids();
    assert!(survivors.iter().all(|p| !killed.contains(p)));
    let (run_id, dir) = (pool.run_id().to_string(), pool.runtime_dir().to_path_buf());
    drop(pool);
    assert_clean(&[killed, survivors].concat(), &run_id, &dir);
    let _ = std::fs::remove_dir_all(runtime_dir("kill"));
}

#[test]
fn a_hung_evaluator_is_timed_out_and_its_job_retried() {
    let base = runtime_dir("hang");
    std::fs::create_dir_all(&base).unwrap();
    let marker = base.join("hang.marker");
    let mut cfg = config("hang", 2);
    cfg.job_timeout = TimeoutPolicy {
        fixed: Some(Duration::from_millis(1500)),
        ..TimeoutPolicy::default()
    };
    cfg.evaluator_args = vec![
        "--fault-once".into(),
        "hang".into(),
        "--fault-marker".into(),
        marker.display().to_string(),
    ];
    let task = null(0);
    let batch = genomes(40, 4, 3);
    let mut pool = ProcessPool::start(task.clone(), cfg).unwrap();
    let started = Instant::now();
    let results = pool.evaluate_batch(&batch).unwrap();
    assert!(
        started.elapsed() >= Duration::from_millis(1500),
        "the hang must have cost a timeout"
    );
    assert!(marker.exists(), "no evaluator hung");
    let stats = pool.stats();
    assert_eq!(
        (stats.lost_evaluations, stats.evaluator_restarts),
        (0, 1),
        "{stats:?}"
    );
    assert!(stats.retried_evaluations >= 1);
    assert_same(&results, &in_process(&task, &batch));
    drop(pool);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn garbage_answers_are_refused_and_their_jobs_retried() {
    for kind in ["bad-job-id", "bad-status", "bad-hash"] {
        let tag = format!("g{}", &kind[4..6]);
        let base = runtime_dir(&tag);
        std::fs::create_dir_all(&base).unwrap();
        let marker = base.join("marker");
        let mut cfg = config(&tag, 2);
        cfg.evaluator_args = vec![
            "--fault-once".into(),
            kind.into(),
            "--fault-marker".into(),
            marker.display().to_string(),
        ];
        let task = zdt();
        let batch = genomes(50, 30, 4);
        let mut pool = ProcessPool::start(task.clone(), cfg).unwrap();
        let results = pool.evaluate_batch(&batch).unwrap();
        assert!(marker.exists(), "{kind}: no evaluator misbehaved");
        let stats = pool.stats();
        assert_eq!(
            (stats.lost_evaluations, stats.evaluator_restarts),
            (0, 1),
            "{kind}: {stats:?}"
        );
        assert!(stats.retried_evaluations >= 1, "{kind}");
        assert_same(&results, &in_process(&task, &batch));
        drop(pool);
        let _ = std::fs::remove_dir_all(&base);
    }
}

#[test]
fn a_job_that_kills_every_evaluator_is_marked_failed() {
    let mut cfg = config("poison", 2);
    cfg.max_tries = 3;
    cfg.evaluator_args = vec!["--fault-poison-gene".into(), "0.75".into()];
    let task = null(0);
    let mut batch = genomes(30, 4, 5);
    batch[5][0] = 0.75;
    let mut pool = ProcessPool::start(task.clone(), cfg).unwrap();
    let results = pool.evaluate_batch(&batch).unwrap();
    let stats = pool.stats();
    assert_eq!(stats.lost_evaluations, 1, "{stats:?}");
    assert_eq!(stats.evaluations, 29, "{stats:?}");
    assert_eq!(stats.evaluator_restarts, 3, "{stats:?}");
    assert_eq!(results[5].status, Status::Error(ErrorKind::Failed));
    let expected = in_process(&task, &batch);
    for i in (0..30).filter(|&i| i != 5) {
        assert!(results[i].same_result(&expected[i]), "job {i}");
    }
    // The pool goes on working afterwards.
    let again = pool.evaluate_batch(&batch[6..]).unwrap();
    assert_same(&again, &expected[6..]);
    drop(pool);
    let _ = std::fs::remove_dir_all(runtime_dir("poison"));
}

#[test]
fn a_wire_version_mismatch_is_refused_and_cleaned_up() {
    let mut cfg = config("wire", 1);
    cfg.evaluator_args = vec!["--fault-wire-version".into(), "999".into()];
    match ProcessPool::start(null(0), cfg) {
        Err(PoolError::WireVersion { found: 999, .. }) => {}
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("a mismatched evaluator was accepted"),
    }
    let left: Vec<_> = std::fs::read_dir(runtime_dir("wire"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    assert!(left.is_empty(), "run files left: {left:?}");
    let _ = std::fs::remove_dir_all(runtime_dir("wire"));
}

/// Nodes visible under a run's iceoryx2 configuration, by name.
fn node_names(run_id: &str, dir: &std::path::Path) -> Vec<String> {
    use iceoryx2::node::NodeView;
    use iceoryx2::prelude::*;
    let config = hoap_protocol::run_config(run_id, &dir.join("iox")).unwrap();
    let mut names = Vec::new();
    Node::<ipc_threadsafe::Service>::list(&config, |state| {
        if let NodeState::Alive(view) = &state
            && let Some(d) = view.details()
        {
            names.push(d.name().as_str().to_string());
        }
        CallbackProgression::Continue
    })
    .unwrap();
    names.sort();
    names
}

#[test]
fn two_pools_at_once_never_meet() {
    // Same base directory on purpose: starting the second must not clean the live first.
    let task_a = zdt();
    let task_b = TaskSpec::Zdt(ZdtTask {
        problem: Zdt::Zdt2,
        genes: 12,
    });
    let mut a = ProcessPool::start(task_a.clone(), config("two", 2)).unwrap();
    let mut b = ProcessPool::start(task_b.clone(), config("two", 2)).unwrap();
    assert_ne!(a.run_id(), b.run_id());
    let expected = vec!["hoap-coordinator", "hoap-evaluator-0", "hoap-evaluator-1"];
    assert_eq!(node_names(a.run_id(), a.runtime_dir()), expected);
    assert_eq!(node_names(b.run_id(), b.runtime_dir()), expected);
    let batch_a = genomes(200, 30, 6);
    let batch_b = genomes(200, 12, 7);
    // Interleave the two runs' batches.
    for round in 0..3 {
        let ra = a
            .evaluate_batch(&batch_a[round * 50..round * 50 + 100])
            .unwrap();
        let rb = b
            .evaluate_batch(&batch_b[round * 50..round * 50 + 100])
            .unwrap();
        assert_same(
            &ra,
            &in_process(&task_a, &batch_a[round * 50..round * 50 + 100]),
        );
        assert_same(
            &rb,
            &in_process(&task_b, &batch_b[round * 50..round * 50 + 100]),
        );
    }
    // Concurrently from two threads, too.
    let (ta, tb) = (task_a.clone(), task_b.clone());
    let (ba, bb) = (batch_a.clone(), batch_b.clone());
    let ha = std::thread::spawn(move || {
        let r = a.evaluate_batch(&ba).unwrap();
        assert_same(&r, &in_process(&ta, &ba));
        a
    });
    let hb = std::thread::spawn(move || {
        let r = b.evaluate_batch(&bb).unwrap();
        assert_same(&r, &in_process(&tb, &bb));
        b
    });
    let (a, b) = (ha.join().unwrap(), hb.join().unwrap());
    for pool in [&a, &b] {
        assert_eq!(pool.stats().retried_evaluations, 0);
    }
    drop((a, b));
    let _ = std::fs::remove_dir_all(runtime_dir("two"));
}

/// The body of the child process of `sigkill_coordinator` (ignored: not a
/// test on its own): `sigkill_coordinator` runs this test binary with
/// `--ignored --exact victim_pool_process` and HOAP_POOL_VICTIM set, reads
/// the run id and evaluator pids it prints, and SIGKILLs it.
#[test]
#[ignore = "the child process of a_sigkilled_coordinator_leaves_no_evaluator_behind, run by it"]
fn victim_pool_process() {
    let base = std::env::var("HOAP_POOL_VICTIM").expect(
        "HOAP_POOL_VICTIM unset: this is the child process of \
         a_sigkilled_coordinator_leaves_no_evaluator_behind, not a test on its own",
    );
    let mut cfg = config_in(PathBuf::from(base), 2);
    cfg.parent_death_signal = std::env::var("HOAP_POOL_VICTIM_PDEATHSIG").as_deref() == Ok("1");
    let mut pool = ProcessPool::start(null(0), cfg).unwrap();
    pool.evaluate_batch(&genomes(10, 4, 8)).unwrap();
    let pids: Vec<String> = pool.evaluator_pids().iter().map(u32::to_string).collect();
    println!("VICTIM {} {}", pool.run_id(), pids.join(" "));
    use std::io::Write;
    std::io::stdout().flush().unwrap();
    std::thread::sleep(Duration::from_secs(60));
}

fn sigkill_coordinator(tag: &str, parent_death_signal: bool) {
    use std::io::BufRead;
    let base = runtime_dir(tag);
    let mut victim = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "victim_pool_process",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env("HOAP_POOL_VICTIM", &base)
        .env(
            "HOAP_POOL_VICTIM_PDEATHSIG",
            if parent_death_signal { "1" } else { "0" },
        )
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = victim.stdout.take().unwrap();
    let line = std::io::BufReader::new(stdout)
        .lines()
        .map(Result::unwrap)
        .find_map(|l| l.find("VICTIM ").map(|at| l[at..].to_string()))
        .expect("the victim did not start its pool");
    let mut words = line.split_whitespace().skip(1);
    let run_id = words.next().unwrap().to_string();
    let pids: Vec<u32> = words.map(|w| w.parse().unwrap()).collect();
    assert_eq!(pids.len(), 2);
    victim.kill().unwrap(); // SIGKILL
    victim.wait().unwrap();
    let killed_at = Instant::now();
    while pids.iter().any(|&p| process_exists(p)) {
        assert!(
            killed_at.elapsed() < Duration::from_secs(5),
            "evaluators outlived their coordinator by 5 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!(
        "{tag}: evaluators gone {:?} after the coordinator's SIGKILL",
        killed_at.elapsed()
    );
    // The crashed run's files are still there; the next pool on the same base removes them.
    let crashed_dir = base.join(&run_id);
    assert!(crashed_dir.exists());
    let mut next = ProcessPool::start(null(0), config(tag, 1)).unwrap();
    assert!(
        !crashed_dir.exists(),
        "the crashed run's directory was not cleaned"
    );
    assert!(
        shm_files(&run_id).is_empty(),
        "the crashed run's shared memory was not cleaned"
    );
    let batch = genomes(10, 4, 9);
    assert_same(
        &next.evaluate_batch(&batch).unwrap(),
        &in_process(&null(0), &batch),
    );
    drop(next);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_sigkilled_coordinator_leaves_no_evaluator_behind() {
    sigkill_coordinator("vsig", true);
}

#[test]
fn evaluators_notice_a_dead_coordinator_without_the_parent_death_signal() {
    sigkill_coordinator("vnod", false);
}

/// The body of the child process of `ctrl_c_interrupts_a_batch_and_cleans_up`
/// (ignored: not a test on its own), which runs this test binary with
/// `--ignored --exact interrupted_pool_process` and HOAP_POOL_INTERRUPT set,
/// SIGINTs it and checks that it exits successfully and prints
/// "INTERRUPTED CLEAN".
#[test]
#[ignore = "the child process of ctrl_c_interrupts_a_batch_and_cleans_up, run by it"]
fn interrupted_pool_process() {
    let base = std::env::var("HOAP_POOL_INTERRUPT").expect(
        "HOAP_POOL_INTERRUPT unset: this is the child process of \
         ctrl_c_interrupts_a_batch_and_cleans_up, not a test on its own",
    );
    let mut pool = ProcessPool::start(null(20_000), config_in(PathBuf::from(base), 2)).unwrap();
    let pids = pool.evaluator_pids();
    let (run_id, dir) = (pool.run_id().to_string(), pool.runtime_dir().to_path_buf());
    println!("READY");
    use std::io::Write;
    std::io::stdout().flush().unwrap();
    // 20 s of work: the parent's SIGINT arrives long before the end.
    match pool.evaluate_batch(&genomes(1000, 4, 10)) {
        Err(hoap_coordinator::backend::BackendError::Interrupted) => {}
        other => panic!("expected an interruption, got {:?}", other.map(|r| r.len())),
    }
    assert!(hoap_coordinator::interrupt::requested());
    drop(pool);
    assert_clean(&pids, &run_id, &dir);
    println!("INTERRUPTED CLEAN");
}

#[test]
fn ctrl_c_interrupts_a_batch_and_cleans_up() {
    use std::io::BufRead;
    let base = runtime_dir("intr");
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "interrupted_pool_process",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env("HOAP_POOL_INTERRUPT", &base)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap())
        .lines()
        .map(Result::unwrap);
    assert!(
        lines.by_ref().any(|l| l.contains("READY")),
        "the child did not start its pool"
    );
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: signalling our own child, not yet reaped.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let rest: Vec<String> = lines.collect();
    let status = child.wait().unwrap();
    assert!(status.success(), "child failed: {rest:?}");
    assert!(
        rest.iter().any(|l| l.contains("INTERRUPTED CLEAN")),
        "{rest:?}"
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn any_number_of_jobs_in_flight_gives_the_same_results() {
    let task = zdt();
    let batch = genomes(120, 30, 11);
    let expected = in_process(&task, &batch);
    for (evaluators, in_flight) in [(1, 1), (3, 1), (2, 8)] {
        let mut cfg = config("flight", evaluators);
        cfg.in_flight = in_flight;
        let mut pool = ProcessPool::start(task.clone(), cfg).unwrap();
        assert_same(&pool.evaluate_batch(&batch).unwrap(), &expected);
    }
    let _ = std::fs::remove_dir_all(runtime_dir("flight"));
}

#[test]
fn a_runtime_dir_too_long_for_iceoryx2_is_a_clear_error() {
    let base = runtime_dir("long").join("a-directory-name-long-enough-to-break-unix-socket-paths");
    match ProcessPool::start(null(0), config_in(base.clone(), 1)) {
        Err(PoolError::Config(message)) => assert!(message.contains("too long"), "{message}"),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("accepted a root directory iceoryx2 cannot use"),
    }
    let left: Vec<_> = std::fs::read_dir(&base)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    assert!(left.is_empty(), "run files left: {left:?}");
    let _ = std::fs::remove_dir_all(runtime_dir("long"));
}
