//! One evaluator process of the pool and the coordinator's ends of its
//! channels: the request publisher, the reply subscriber and the wake-up
//! notifier, plus the jobs it holds.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hoap_protocol::{Reply, Request, replies_service, requests_service, wake_event};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use super::PoolError;
use super::spawner::Spawner;

pub type Ipc = ipc_threadsafe::Service;

/// A job on its way through one evaluator.
#[derive(Debug, Clone, Copy)]
pub struct InFlight {
    pub job_id: u64,
    /// Index of the job in the current batch.
    pub job: usize,
}

/// Where an evaluator is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotState {
    /// Spawned, its hello not yet seen.
    Starting,
    /// Announced and accepted: takes jobs.
    Ready,
}

/// One evaluator process and its channels.
pub struct Slot {
    pub evaluator_id: u32,
    pub child: Child,
    pub state: SlotState,
    pub started_at: Instant,
    pub in_flight: Vec<InFlight>,
    /// A suspect job (one that was on an evaluator that failed) runs alone.
    pub solo: bool,
    /// Last time the evaluator answered, or was given work while idle.
    pub last_progress: Instant,
    pub publisher: Publisher<Ipc, Request, ()>,
    pub subscriber: Subscriber<Ipc, Reply, ()>,
    pub wake: Notifier<Ipc>,
}

/// What a slot needs to know to start its process.
pub struct SpawnSpec<'a> {
    pub spawner: &'a Spawner,
    pub bin: &'a Path,
    pub run_id: &'a str,
    pub task_file: &'a Path,
    pub iceoryx2_root: &'a Path,
    pub extra_args: &'a [String],
    pub parent_death_signal: bool,
    pub in_flight: usize,
}

fn name(text: &str) -> Result<ServiceName, PoolError> {
    ServiceName::new(text).map_err(|e| PoolError::Ipc(format!("service name {text}: {e:?}")))
}

fn ipc_err<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> PoolError {
    move |e| PoolError::Ipc(format!("{what}: {e:?}"))
}

impl Slot {
    /// Creates the evaluator's services, then starts its process.
    pub fn start(node: &Node<Ipc>, evaluator_id: u32, spec: &SpawnSpec) -> Result<Slot, PoolError> {
        let buffer = spec.in_flight + 2;
        let requests = node
            .service_builder(&name(&requests_service(spec.run_id, evaluator_id))?)
            .publish_subscribe::<Request>()
            .max_publishers(1)
            .max_subscribers(1)
            .max_nodes(4)
            .history_size(0)
            .subscriber_max_buffer_size(buffer)
            .create()
            .map_err(ipc_err("create requests service"))?;
        let replies = node
            .service_builder(&name(&replies_service(spec.run_id, evaluator_id))?)
            .publish_subscribe::<Reply>()
            .max_publishers(1)
            .max_subscribers(1)
            .max_nodes(4)
            .history_size(0)
            .subscriber_max_buffer_size(buffer)
            .create()
            .map_err(ipc_err("create replies service"))?;
        let wake = node
            .service_builder(&name(&wake_event(spec.run_id, evaluator_id))?)
            .event()
            .max_notifiers(1)
            .max_listeners(1)
            .max_nodes(4)
            .create()
            .map_err(ipc_err("create wake event"))?;
        let publisher = requests
            .publisher_builder()
            .create()
            .map_err(ipc_err("create publisher"))?;
        let subscriber = replies
            .subscriber_builder()
            .create()
            .map_err(ipc_err("create subscriber"))?;
        let wake = wake
            .notifier_builder()
            .create()
            .map_err(ipc_err("create notifier"))?;
        let child = spawn(evaluator_id, spec)?;
        let now = Instant::now();
        Ok(Slot {
            evaluator_id,
            child,
            state: SlotState::Starting,
            started_at: now,
            in_flight: Vec::new(),
            solo: false,
            last_progress: now,
            publisher,
            subscriber,
            wake,
        })
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Sends one request (does not wake the evaluator).
    pub fn send(&mut self, request: Request, job: usize) -> Result<(), PoolError> {
        let sample = self.publisher.loan_uninit().map_err(ipc_err("loan"))?;
        sample
            .write_payload(request)
            .send()
            .map_err(ipc_err("send"))?;
        if self.in_flight.is_empty() {
            self.last_progress = Instant::now();
        }
        self.in_flight.push(InFlight {
            job_id: request.job_id,
            job,
        });
        Ok(())
    }

    /// Whether the process has exited (reaps it if so).
    pub fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.child.try_wait().ok().flatten()
    }

    /// Kills the process at once and reaps it.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Asks the process to exit (SIGTERM); see [`Slot::reap_by`].
    pub fn terminate(&mut self) {
        if self.exited().is_none() {
            // SAFETY: signalling our own child by pid; it is not reaped yet, so the pid is still ours.
            unsafe {
                libc::kill(self.child.id() as i32, libc::SIGTERM);
            }
        }
    }

    /// Waits for the process to exit until `deadline`, then kills it.
    pub fn reap_by(&mut self, deadline: Instant) {
        while Instant::now() < deadline {
            if self.exited().is_some() {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        tracing::warn!(
            "pool: evaluator {} ignored SIGTERM, killing it",
            self.evaluator_id
        );
        self.kill();
    }
}

fn spawn(evaluator_id: u32, spec: &SpawnSpec) -> Result<Child, PoolError> {
    let mut command = Command::new(spec.bin);
    command
        .arg("--run-id")
        .arg(spec.run_id)
        .arg("--evaluator-id")
        .arg(evaluator_id.to_string())
        .arg("--task")
        .arg(spec.task_file)
        .arg("--iceoryx2-root")
        .arg(spec.iceoryx2_root)
        .args(spec.extra_args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::inherit());
    use std::os::unix::process::CommandExt;
    let parent = std::process::id() as libc::pid_t;
    let death_signal = spec.parent_death_signal;
    // SAFETY: the closure runs between fork and exec and only calls
    // async-signal-safe functions (setpgid, prctl, getppid).
    unsafe {
        command.pre_exec(move || {
            // Its own process group: a terminal's Ctrl-C reaches the coordinator
            // only, which then stops its evaluators in order.
            if libc::setpgid(0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if death_signal {
                // Die with the coordinator (strictly: with the spawning thread, see `spawner`).
                if libc::prctl(
                    libc::PR_SET_PDEATHSIG,
                    libc::SIGKILL as libc::c_ulong,
                    0,
                    0,
                    0,
                ) != 0
                {
                    return Err(std::io::Error::last_os_error());
                }
                if libc::getppid() != parent {
                    return Err(std::io::Error::other("the coordinator died during spawn"));
                }
            }
            Ok(())
        });
    }
    spec.spawner.spawn(command).map_err(|e| PoolError::Spawn {
        bin: spec.bin.display().to_string(),
        message: e.to_string(),
    })
}
