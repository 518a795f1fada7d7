//! End to end: what a process-pool run leaves behind (issue 5). After a
//! normal exit and after Ctrl-C: no evaluator process and no shared-memory
//! or iceoryx2 file of the run (Ctrl-C also leaves a checkpoint that
//! `hoap-evo resume` completes). After a SIGKILL of the coordinator its
//! evaluators exit by themselves within seconds, and the next run starts
//! cleanly, removing the dead run's files.
//!
//! A run is identified by the run id on its evaluators' command lines; only
//! files carrying that run's prefix are counted, since other runs may share
//! the machine. ZDT1 keeps the runs short.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use hoap_tests::{
    Background, PoolRun, RunFlags, alive, describe, evaluator_children, files_below, front,
    hoap_evo, output, pool_run_of, proc_stat, scratch_dir, shm_files, signal, signal_group,
    wait_for,
};

/// A ZDT1 NSGA-II run: many round trips in little time.
fn zdt(generations: usize, backend: &str) -> RunFlags<'_> {
    RunFlags {
        task: "zdt1",
        algorithm: "nsga2",
        islands: 2,
        population: 20,
        generations,
        seed: 4,
        backend,
        evaluators: 2,
    }
}

/// A one-island kick MOGA run of a single generation.
fn kick(backend: &str) -> RunFlags<'_> {
    RunFlags {
        task: "kick",
        algorithm: "moga",
        islands: 1,
        population: 4,
        generations: 1,
        seed: 5,
        backend,
        evaluators: 2,
    }
}

/// A live pool run as seen from outside: its evaluators and its files.
#[derive(Debug)]
struct Observed {
    run: PoolRun,
    evaluators: BTreeSet<u32>,
    shm_files: usize,
    iceoryx2_files: usize,
}

/// Watches `coordinator` until its pool is up (both evaluators, shared
/// memory and iceoryx2 files present) and `ready` holds.
fn observe(coordinator: u32, ready: impl Fn() -> bool) -> Observed {
    wait_for(Duration::from_secs(60), || {
        let children = evaluator_children(coordinator);
        if children.len() < 2 || !ready() {
            return None;
        }
        let run = pool_run_of(children[0])?;
        let shm = shm_files(&run.run_id).len();
        let iox = files_below(&run.iceoryx2_root).len();
        (shm > 0 && iox > 0).then(|| Observed {
            evaluators: children.into_iter().collect(),
            shm_files: shm,
            iceoryx2_files: iox,
            run,
        })
    })
    .unwrap_or_else(|| panic!("the pool of coordinator {coordinator} never came up"))
}

/// Nothing of the run remains: processes, shared memory, run directory.
fn assert_nothing_left(seen: &Observed) {
    for &pid in &seen.evaluators {
        assert!(
            !alive(pid),
            "evaluator {pid} of run {} remains",
            seen.run.run_id
        );
    }
    let shm = shm_files(&seen.run.run_id);
    assert!(shm.is_empty(), "shared memory of the run remains: {shm:?}");
    let files = files_below(&seen.run.dir);
    assert!(
        !seen.run.dir.exists(),
        "the run directory {} remains: {files:?}",
        seen.run.dir.display()
    );
}

#[test]
fn a_normal_exit_leaves_no_process_and_no_file() {
    let root = scratch_dir("clean-exit");
    let out = root.join("run");
    let run = Background::start(&zdt(300, "processes").args(&out), &root, "run");
    let seen = observe(run.pid(), || true);
    let done = run.finish();
    assert_eq!(done.code, Some(0), "{done}");
    assert!(seen.shm_files > 0 && seen.iceoryx2_files > 0, "{seen:?}");
    assert_nothing_left(&seen);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn ctrl_c_checkpoints_cleans_up_and_resumes() {
    let root = scratch_dir("clean-int");
    let out = root.join("run");
    let run = Background::start(&zdt(400, "processes").args(&out), &root, "run");
    let checkpoint = out.join("checkpoint.bin");
    let seen = observe(run.pid(), || checkpoint.exists());
    signal(run.pid(), "-INT");
    let done = run.finish();
    assert_eq!(done.code, Some(130), "{done}");
    let s = done.summary();
    assert_eq!(s["finished"], false, "{s}");
    assert!(checkpoint.exists(), "no checkpoint after Ctrl-C");
    assert_nothing_left(&seen);

    let o = output(hoap_evo().args(["--json", "resume"]).arg(&out));
    assert!(o.status.success(), "{}", describe(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(s["finished"], true, "{s}");
    assert_eq!(s["generations"], 400, "{s}");
    // Interrupted and resumed, the run still ends where a straight one does.
    let straight = root.join("straight");
    let o = output(hoap_evo().args(zdt(400, "threads").args(&straight)));
    assert!(o.status.success(), "{}", describe(&o));
    assert_eq!(front(&out), front(&straight));
    let _ = std::fs::remove_dir_all(&root);
}

/// Ctrl-C on a terminal signals the whole foreground job: the coordinator
/// and its evaluators at once. Pressed during the first (slow, kick)
/// generation, there is no checkpoint yet; `resume` starts from the beginning.
#[test]
fn a_terminal_ctrl_c_in_the_first_kick_generation_cleans_up_and_resumes() {
    let root = scratch_dir("clean-tty");
    let out = root.join("run");
    let run = Background::start_in_group(&kick("processes").args(&out), &root, "run");
    let coordinator = run.pid();
    // Busy: an evaluator has spent 0.3 s of CPU on its first kick.
    let seen = observe(coordinator, || {
        evaluator_children(coordinator)
            .iter()
            .any(|&p| proc_stat(p).is_some_and(|s| s.cpu_ticks >= 30))
    });
    signal_group(coordinator, "-INT");
    let done = run.finish();
    assert_eq!(done.code, Some(130), "{done}");
    let s = done.summary();
    assert_eq!(s["generations"], 0, "interrupted in generation 0: {s}");
    assert_nothing_left(&seen);

    let o = output(hoap_evo().args(["--json", "resume"]).arg(&out));
    assert!(o.status.success(), "{}", describe(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(s["finished"], true, "{s}");
    let straight = root.join("straight");
    let o = output(hoap_evo().args(kick("threads").args(&straight)));
    assert!(o.status.success(), "{}", describe(&o));
    assert_eq!(front(&out), front(&straight));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_sigkilled_coordinators_evaluators_exit_and_the_next_run_is_clean() {
    let root = scratch_dir("clean-kill");
    let out = root.join("killed");
    let run = Background::start(&zdt(100000, "processes").args(&out), &root, "run");
    let seen = observe(run.pid(), || out.join("checkpoint.bin").exists());
    signal(run.pid(), "-9");
    let done = run.finish();
    assert_eq!(done.code, None, "killed by a signal: {done}");
    let gone = wait_for(Duration::from_secs(5), || {
        seen.evaluators.iter().all(|&p| !alive(p)).then_some(())
    });
    let left: Vec<u32> = seen
        .evaluators
        .iter()
        .copied()
        .filter(|&p| alive(p))
        .collect();
    assert!(
        gone.is_some(),
        "evaluators {left:?} outlived their coordinator by 5 s"
    );

    // The next run starts cleanly, completes, and the dead run's files are gone.
    let next = root.join("next");
    let o = output(hoap_evo().args(zdt(5, "processes").args(&next)));
    assert!(o.status.success(), "{}", describe(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(s["finished"], true, "{s}");
    assert_eq!(s["lost_evaluations"], 0, "{s}");
    assert_nothing_left(&seen);
    let _ = std::fs::remove_dir_all(&root);
}

/// How long a run may take to stop after SIGTERM (issue 30: "within 5 s";
/// the ranking asks for a stop every 4,096 individuals or more often, the
/// pool between jobs, milliseconds apart, so this holds on a loaded machine).
const STOP_WITHIN: Duration = Duration::from_secs(5);

/// Issue 30's large population: ZDT1 with the default MOGA and one island
/// of 100,000. SIGTERM as soon as generation 0 is recorded (its row in
/// generations.csv; MOGA has ranked it and bred generation 1, whose
/// 100,000 evaluations are under way): the run stops within 5 s with exit
/// 130, generation 1 not done, and leaves no evaluator, shared memory or
/// pool file.
#[test]
fn sigterm_to_a_moga_run_of_100000_stops_it_within_5_s_and_cleans_up() {
    let root = scratch_dir("clean-rank");
    let out = root.join("run");
    let flags = RunFlags {
        task: "zdt1",
        algorithm: "moga",
        islands: 1,
        population: 100_000,
        generations: 3,
        seed: 6,
        backend: "processes",
        evaluators: 2,
    };
    let mut run = Background::start(&flags.args(&out), &root, "run");
    let generations = out.join("generations.csv");
    let seen = observe(run.pid(), || {
        std::fs::read_to_string(&generations).is_ok_and(|t| t.lines().any(|l| l.starts_with("0,")))
    });
    signal(run.pid(), "-TERM");
    let sent = Instant::now();
    let exited = wait_for(STOP_WITHIN, || run.child.try_wait().ok().flatten());
    let took = sent.elapsed();
    if exited.is_none() {
        // Today's failure: make sure nothing of it outlives the test.
        signal(run.pid(), "-9");
    }
    let done = run.finish();
    assert!(
        exited.is_some(),
        "the run had not stopped {took:?} after SIGTERM (population 100,000); killed:\n{done}"
    );
    assert_eq!(done.code, Some(130), "{done}");
    let s = done.summary();
    assert_eq!(s["finished"], false, "{s}");
    assert_eq!(
        s["generations"], 0,
        "stopped before generation 1 completed: {s}"
    );
    println!("stopped {took:?} after SIGTERM");
    assert_nothing_left(&seen);
    let _ = std::fs::remove_dir_all(&root);
}

/// DTLZ2, the default MOGA, one island of 30,000: SIGTERM once generation
/// 0 is evaluated and MOGA ranks it (the evaluators' CPU time stands still
/// for half a second while the coordinator's grows): the run stops within
/// 5 s, exit 130, no generation done, nothing left.
#[test]
fn sigterm_while_moga_ranks_dtlz2_stops_within_5_s_and_cleans_up() {
    let root = scratch_dir("clean-rank3");
    let out = root.join("run");
    let flags = RunFlags {
        task: "dtlz2",
        algorithm: "moga",
        islands: 1,
        population: 30_000,
        generations: 2,
        seed: 6,
        backend: "processes",
        evaluators: 2,
    };
    let mut run = Background::start(&flags.args(&out), &root, "run");
    let coordinator = run.pid();
    let seen = observe(coordinator, || true);
    let ticks = |pids: &[u32]| -> u64 {
        pids.iter()
            .filter_map(|&p| proc_stat(p))
            .map(|s| s.cpu_ticks)
            .sum()
    };
    let evaluators: Vec<u32> = seen.evaluators.iter().copied().collect();
    let ranking = wait_for(Duration::from_secs(120), || {
        let (e0, c0) = (ticks(&evaluators), ticks(&[coordinator]));
        std::thread::sleep(Duration::from_millis(500));
        let (e1, c1) = (ticks(&evaluators), ticks(&[coordinator]));
        // Clock ticks of 10 ms: the evaluators idle, the coordinator busy.
        (e0 > 0 && e1 - e0 <= 2 && c1 - c0 >= 15).then_some(())
    });
    assert!(ranking.is_some(), "never saw the coordinator rank alone");
    signal(coordinator, "-TERM");
    let sent = Instant::now();
    let exited = wait_for(STOP_WITHIN, || run.child.try_wait().ok().flatten());
    let took = sent.elapsed();
    if exited.is_none() {
        signal(coordinator, "-9");
    }
    let done = run.finish();
    assert!(
        exited.is_some(),
        "the run had not stopped {took:?} after SIGTERM while MOGA ranked 30,000; killed:\n{done}"
    );
    assert_eq!(done.code, Some(130), "{done}");
    let s = done.summary();
    assert_eq!(s["finished"], false, "{s}");
    assert_eq!(s["generations"], 0, "{s}");
    println!("stopped {took:?} after SIGTERM");
    assert_nothing_left(&seen);
    let _ = std::fs::remove_dir_all(&root);
}
