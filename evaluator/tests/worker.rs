//! The hoap-evaluator worker against a minimal hand-written coordinator: it
//! announces itself with the wire version and task hash, answers a request
//! exactly as in-process evaluation would, refuses a request for another task
//! (with a clear log line) or with too many genes, and exits by itself on
//! SIGTERM and when the coordinator's node goes away.

use std::io::Read;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hoap_protocol::wire;
use hoap_protocol::*;
use hoap_tasks::TaskSpec;
use hoap_tasks::{Zdt, ZdtTask};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use hoap_protocol::services::{self, Ipc};

/// The coordinator's side of one evaluator, built by hand.
struct MiniCoordinator {
    run_id: String,
    dir: PathBuf,
    _node: Node<Ipc>,
    announce: Subscriber<Ipc, Hello, ()>,
    ready: Listener<Ipc>,
    requests: Publisher<Ipc, Request, ()>,
    replies: Subscriber<Ipc, Reply, ()>,
    wake: Notifier<Ipc>,
    child: Child,
}

impl MiniCoordinator {
    fn start(tag: &str, task: &TaskSpec) -> MiniCoordinator {
        let run_id = format!("w{tag}{:x}", std::process::id());
        let dir = std::env::temp_dir().join(format!("hwt{}{tag}", std::process::id()));
        std::fs::create_dir_all(dir.join("iox")).unwrap();
        let task_file = dir.join("task.bin");
        wire::write_task_file(&task_file, &task.encode()).unwrap();
        let config = run_config(&run_id, &dir.join("iox")).unwrap();
        let node = services::create_node(&config, COORDINATOR_NODE_NAME).unwrap();
        let limits = services::RunLimits {
            evaluators: 1,
            in_flight: 2,
        };
        let services::CoordinatorRun { announce, ready } =
            services::create_run(&node, &run_id, limits).unwrap();
        let services::CoordinatorChannel {
            requests,
            replies,
            wake,
        } = services::create_evaluator(&node, &run_id, 0, limits).unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_hoap-evaluator"))
            .args(["--run-id", &run_id, "--evaluator-id", "0", "--task"])
            .arg(&task_file)
            .arg("--iceoryx2-root")
            .arg(dir.join("iox"))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        MiniCoordinator {
            run_id,
            dir,
            _node: node,
            announce,
            ready,
            requests,
            replies,
            wake,
            child,
        }
    }

    fn hello(&self) -> Hello {
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            if let Some(h) = self.announce.receive().unwrap() {
                return *h;
            }
            assert!(Instant::now() < deadline, "no hello");
            self.ready
                .timed_wait(|_| {}, Duration::from_millis(50))
                .unwrap();
        }
    }

    fn ask(&self, request: Request) -> Reply {
        self.requests.send_copy(request).unwrap();
        self.wake.notify().unwrap();
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            if let Some(r) = self.replies.receive().unwrap() {
                return *r;
            }
            assert!(Instant::now() < deadline, "no reply");
            self.ready
                .timed_wait(|_| {}, Duration::from_millis(50))
                .unwrap();
        }
    }

    /// Waits for the evaluator to exit; returns its exit code and stderr.
    fn finish(self, within: Duration) -> (Option<i32>, String) {
        let MiniCoordinator {
            run_id,
            dir,
            _node,
            announce,
            ready,
            requests,
            replies,
            wake,
            mut child,
        } = self;
        let exited = wait_exit(&mut child, within);
        drop((announce, ready, requests, replies, wake, _node));
        finish_child(child, &run_id, dir, exited)
    }
}

/// Collects the evaluator's stderr, then removes the run's files (the coordinator's
/// node is gone by then: its one remaining /dev/shm file is the global_mgmt).
fn wait_exit(child: &mut Child, within: Duration) -> std::process::ExitStatus {
    let deadline = Instant::now() + within;
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("the evaluator did not exit within {within:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn finish_child(
    mut child: Child,
    run_id: &str,
    dir: PathBuf,
    status: std::process::ExitStatus,
) -> (Option<i32>, String) {
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let prefix = iceoryx2_prefix(run_id);
    for entry in std::fs::read_dir("/dev/shm").unwrap().flatten() {
        if entry.file_name().to_string_lossy().starts_with(&prefix) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    (status.code(), err)
}

fn zdt() -> TaskSpec {
    TaskSpec::Zdt(ZdtTask {
        problem: Zdt::Zdt3,
        genes: 10,
    })
}

#[test]
fn evaluator_answers_refuses_wrong_tasks_and_stops_on_sigterm() {
    let task = zdt();
    let coordinator = MiniCoordinator::start("a", &task);
    let hello = coordinator.hello();
    assert_eq!(hello.wire_version, WIRE_VERSION);
    assert_eq!(hello.task_hash, task.hash());
    assert_eq!(hello.evaluator_id, 0);

    let genes: Vec<f64> = (0..10).map(|i| i as f64 / 10.0).collect();
    let reply = coordinator.ask(Request::new(11, task.hash(), &genes).unwrap());
    assert_eq!(reply.job_id, 11);
    let got = wire::evaluation_from_reply(&reply, 2).unwrap();
    let want = task.evaluate(&genes);
    assert_eq!(
        (got.status, got.objectives, got.metrics),
        (want.status, want.objectives, want.metrics)
    );

    let wrong = coordinator.ask(Request::new(12, task.hash() ^ 0xff, &genes).unwrap());
    assert_eq!(
        (wrong.job_id, wrong.status),
        (12, StatusCode::Refused as u32)
    );
    assert_eq!(wrong.reason, RefusalCode::WrongTask as u32);
    assert!(wire::evaluation_from_reply(&wrong, 2).is_err());

    let mut too_long = Request::new(13, task.hash(), &genes).unwrap();
    too_long.gene_count = MAX_GENES as u32 + 1;
    let refused = coordinator.ask(too_long);
    assert_eq!(
        (refused.status, refused.reason),
        (StatusCode::Refused as u32, RefusalCode::BadGeneCount as u32)
    );

    // SAFETY: signalling our own child, not yet reaped.
    unsafe { libc::kill(coordinator.child.id() as i32, libc::SIGTERM) };
    let (code, err) = coordinator.finish(Duration::from_secs(5));
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("refused job 12: its task hash"),
        "no clear refusal line in: {err}"
    );
}

#[test]
fn evaluator_exits_when_the_coordinator_goes_away() {
    let task = zdt();
    let coordinator = MiniCoordinator::start("b", &task);
    coordinator.hello();
    let MiniCoordinator {
        run_id,
        dir,
        _node,
        announce,
        ready,
        requests,
        replies,
        wake,
        mut child,
    } = coordinator;
    // The coordinator's node and ports go away; the process lives on.
    drop((announce, ready, requests, replies, wake, _node));
    let exited = wait_exit(&mut child, Duration::from_secs(5));
    let rest = finish_child(child, &run_id, dir, exited);
    assert_eq!(rest.0, Some(0), "{}", rest.1);
    assert!(rest.1.contains("coordinator of run"), "{}", rest.1);
}
