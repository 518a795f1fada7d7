//! The process pool: E `hoap-evaluator` processes fed over iceoryx2 shared
//! memory, implementing [`Backend`].
//!
//! Layout (REFERENCE §5): iceoryx2 has no work queue, so every evaluator has
//! its own request and reply publish-subscribe services and its own wake-up
//! event; all evaluators notify one shared `ready` event on which the
//! coordinator sleeps (`Listener::timed_wait`, never a WaitSet, never a busy
//! poll). Each evaluator holds up to [`PoolConfig::in_flight`] jobs so none
//! idles while its answer travels. Results are placed by job id.
//!
//! Isolation: a run has a fresh run id, an iceoryx2 prefix derived from it and
//! a private root directory ([`run_dir`]); everything is removed by
//! [`ProcessPool::shutdown`] (also called by `Drop`), and runs whose
//! coordinator died are removed when the next pool starts.
//!
//! Faults: an evaluator whose process exits, that holds work past the job
//! timeout ([`timeout`]) or that answers garbage (unknown job id, wrong task
//! hash, malformed status, refusal) is killed and replaced; its jobs are
//! re-sent, each alone on an evaluator, so that a job that kills evaluators
//! is identified: after [`PoolConfig::max_tries`] failed attempts it is
//! marked `Error(Failed)` and counted lost. Evaluation is a pure function of
//! (task, genes), so faults never change a result.
//!
//! The task reaches evaluators as a task file in the run directory (path on
//! their command line); every request carries the task's hash.
//!
//! Children are started (from the pool's own [`spawner`] thread) with
//! `PR_SET_PDEATHSIG` (SIGKILL) in their own process group, and they also
//! watch the coordinator's node, so they do not outlive it.

pub mod run_dir;
pub mod slot;
pub mod spawner;
pub mod timeout;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use hoap_protocol::wire;
use hoap_protocol::{
    COORDINATOR_NODE_NAME, Hello, MAX_GENES, Request, WIRE_VERSION, announce_service, ready_event,
    run_config,
};
use hoap_tasks::{ErrorKind, Evaluation, Status, TaskSpec};
use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use super::{Backend, BackendError, BackendStats};
use run_dir::RunDir;
use slot::{Ipc, Slot, SlotState, SpawnSpec};
pub use timeout::TimeoutPolicy;

/// The evaluator binary's file name.
pub const EVALUATOR_BIN: &str = "hoap-evaluator";

/// Environment variable naming the evaluator binary.
pub const EVALUATOR_BIN_ENV: &str = "HOAP_EVALUATOR_BIN";

/// How often the pool checks its processes and timeouts while waiting.
const LIVENESS_TICK: Duration = Duration::from_millis(100);

/// How long an evaluator gets to exit after SIGTERM at shutdown.
const STOP_GRACE: Duration = Duration::from_secs(2);

/// Consecutive failed evaluator starts after which the pool gives up.
const MAX_FAILED_STARTS: u32 = 5;

/// How a pool is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct PoolConfig {
    /// Evaluator processes (default: the available cores).
    pub evaluators: usize,
    /// Jobs in flight per evaluator (default 3).
    pub in_flight: usize,
    /// The evaluator binary; default: `$HOAP_EVALUATOR_BIN`, else
    /// `hoap-evaluator` next to the current executable or in its parent directory.
    pub evaluator_bin: Option<PathBuf>,
    /// Base directory of run directories (default: `$TMPDIR/hoap-evo-pool`).
    pub runtime_dir: Option<PathBuf>,
    /// The per-job timeout.
    pub job_timeout: TimeoutPolicy,
    /// How long an evaluator may take to start and announce itself.
    pub startup_timeout: Duration,
    /// Attempts of one job (each on an evaluator that then failed) before it is marked failed.
    pub max_tries: u32,
    /// Start evaluators with `PR_SET_PDEATHSIG`; off only to test the node watch.
    pub parent_death_signal: bool,
    /// Extra arguments for every evaluator (debugging and fault injection in tests).
    pub evaluator_args: Vec<String>,
}

impl Default for PoolConfig {
    fn default() -> Self {
        PoolConfig {
            evaluators: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            in_flight: 3,
            evaluator_bin: None,
            runtime_dir: None,
            job_timeout: TimeoutPolicy::default(),
            startup_timeout: Duration::from_secs(30),
            max_tries: 3,
            parent_death_signal: true,
            evaluator_args: Vec::new(),
        }
    }
}

/// Why a pool could not start.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    #[error("no hoap-evaluator binary found (searched: {searched}); set {EVALUATOR_BIN_ENV}")]
    NoEvaluatorBinary { searched: String },
    #[error("bad pool configuration: {0}")]
    Config(String),
    #[error("the task has {0} genes, more than the wire maximum {MAX_GENES}")]
    TooManyGenes(usize),
    #[error("pool run directory: {0}")]
    Io(#[from] std::io::Error),
    #[error("iceoryx2: {0}")]
    Ipc(String),
    #[error("cannot start evaluator {bin}: {message}")]
    Spawn { bin: String, message: String },
    #[error(
        "evaluator {evaluator_id} speaks wire version {found}, the coordinator {WIRE_VERSION}: refused"
    )]
    WireVersion { evaluator_id: u32, found: u32 },
    #[error(
        "evaluator {evaluator_id} holds task {found:016x}, the run's task is {expected:016x}: refused"
    )]
    TaskMismatch {
        evaluator_id: u32,
        found: u64,
        expected: u64,
    },
    #[error("evaluators keep failing to start: {0}")]
    StartFailed(String),
    #[error("interrupted")]
    Interrupted,
}

impl From<PoolError> for BackendError {
    fn from(e: PoolError) -> Self {
        match e {
            PoolError::Interrupted => BackendError::Interrupted,
            e => BackendError::Failed(e.to_string()),
        }
    }
}

/// The coordinator's run-wide iceoryx2 ends.
struct Shared {
    node: Node<Ipc>,
    announce: Subscriber<Ipc, Hello, ()>,
    ready: Listener<Ipc>,
}

/// One job of the current batch.
#[derive(Debug, Clone)]
struct Job {
    /// Failed attempts so far.
    tries: u32,
    /// Given up: its result is `Error(Failed)`.
    lost: bool,
    result: Option<Evaluation>,
}

/// Why an evaluator is taken out of service.
#[derive(Debug, Clone)]
enum Fault {
    Exited(String),
    Hung(Duration),
    Garbage(String),
    StartTimeout,
}

/// A pool of evaluator processes for one task.
pub struct ProcessPool {
    task: TaskSpec,
    task_hash: u64,
    objective_count: usize,
    config: PoolConfig,
    bin: PathBuf,
    spawner: spawner::Spawner,
    run: RunDir,
    shared: Option<Shared>,
    slots: Vec<Slot>,
    next_evaluator_id: u32,
    next_job_id: u64,
    failed_starts: u32,
    timeout: timeout::JobTimeout,
    stats: BackendStats,
    closed: bool,
}

fn ipc_err<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> PoolError {
    move |e| PoolError::Ipc(format!("{what}: {e:?}"))
}

/// Finds the evaluator binary: `configured`, `$HOAP_EVALUATOR_BIN`, next to
/// the current executable, or in its parent directory (test and example
/// binaries live one level below the binaries of a target directory).
pub fn find_evaluator_bin(configured: Option<&std::path::Path>) -> Result<PathBuf, PoolError> {
    if let Some(p) = configured {
        return if p.is_file() {
            Ok(p.to_path_buf())
        } else {
            Err(PoolError::NoEvaluatorBinary {
                searched: p.display().to_string(),
            })
        };
    }
    if let Some(p) = std::env::var_os(EVALUATOR_BIN_ENV) {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(PoolError::NoEvaluatorBinary {
                searched: format!("{EVALUATOR_BIN_ENV}={}", p.display()),
            })
        };
    }
    let exe = std::env::current_exe()?;
    let mut searched = Vec::new();
    for dir in exe.ancestors().skip(1).take(2) {
        let candidate = dir.join(EVALUATOR_BIN);
        if candidate.is_file() {
            return Ok(candidate);
        }
        searched.push(candidate.display().to_string());
    }
    Err(PoolError::NoEvaluatorBinary {
        searched: searched.join(", "),
    })
}

impl ProcessPool {
    /// Starts the evaluators and waits until every one has announced itself.
    pub fn start(task: TaskSpec, config: PoolConfig) -> Result<ProcessPool, PoolError> {
        if config.evaluators == 0 || config.in_flight == 0 || config.max_tries == 0 {
            return Err(PoolError::Config(format!(
                "evaluators ({}), in_flight ({}) and max_tries ({}) must be at least 1",
                config.evaluators, config.in_flight, config.max_tries
            )));
        }
        if task.gene_count() > MAX_GENES {
            return Err(PoolError::TooManyGenes(task.gene_count()));
        }
        let bin = find_evaluator_bin(config.evaluator_bin.as_deref())?;
        let base = config
            .runtime_dir
            .clone()
            .unwrap_or_else(run_dir::default_base);
        for stale in run_dir::clean_stale_runs(&base) {
            tracing::info!("pool: removed the files of crashed run {stale}");
        }
        let spawner = spawner::Spawner::new()?;
        let run = RunDir::create(&base)?;
        let mut pool = ProcessPool {
            task_hash: task.hash(),
            objective_count: task.objectives().len(),
            task,
            timeout: timeout::JobTimeout::new(config.job_timeout),
            config,
            bin,
            spawner,
            run,
            shared: None,
            slots: Vec::new(),
            next_evaluator_id: 0,
            next_job_id: 0,
            failed_starts: 0,
            stats: BackendStats::default(),
            closed: false,
        };
        // From here on, Drop cleans up whatever was created.
        pool.open()?;
        Ok(pool)
    }

    fn open(&mut self) -> Result<(), PoolError> {
        wire::write_task_file(&self.run.task_file(), &self.task.encode())?;
        let iox_config = run_config(&self.run.run_id, &self.run.iceoryx2_root())
            .map_err(|e| PoolError::Config(e.to_string()))?;
        let node = NodeBuilder::new()
            .name(&NodeName::new(COORDINATOR_NODE_NAME).map_err(ipc_err("node name"))?)
            .config(&iox_config)
            .create::<Ipc>()
            .map_err(ipc_err("create node"))?;
        // Install iceoryx2's signal handler now, so Ctrl-C is reported rather than fatal.
        if node.wait(Duration::ZERO).is_err() {
            crate::interrupt::request();
            return Err(PoolError::Interrupted);
        }
        let room = 2 * self.config.evaluators + 4;
        let announce = node
            .service_builder(&service_name(&announce_service(&self.run.run_id))?)
            .publish_subscribe::<Hello>()
            .max_publishers(room)
            .max_subscribers(1)
            .max_nodes(room + 1)
            .history_size(0)
            .subscriber_max_buffer_size(room)
            .create()
            .map_err(ipc_err("create announce service"))?
            .subscriber_builder()
            .create()
            .map_err(ipc_err("create announce subscriber"))?;
        let ready = node
            .service_builder(&service_name(&ready_event(&self.run.run_id))?)
            .event()
            .max_notifiers(room)
            .max_listeners(1)
            .max_nodes(room + 1)
            .create()
            .map_err(ipc_err("create ready event"))?
            .listener_builder()
            .create()
            .map_err(ipc_err("create ready listener"))?;
        self.shared = Some(Shared {
            node,
            announce,
            ready,
        });
        for _ in 0..self.config.evaluators {
            self.spawn_slot()?;
        }
        let deadline = Instant::now() + self.config.startup_timeout;
        while self.slots.iter().any(|s| s.state == SlotState::Starting) {
            self.check_interrupt()?;
            self.drain_announcements()?;
            for i in 0..self.slots.len() {
                if let Some(status) = self.slots[i].exited() {
                    return Err(PoolError::StartFailed(format!(
                        "evaluator {} exited during start-up ({status})",
                        self.slots[i].evaluator_id
                    )));
                }
            }
            if Instant::now() > deadline {
                return Err(PoolError::StartFailed(format!(
                    "not every evaluator announced itself within {:?}",
                    self.config.startup_timeout
                )));
            }
            self.wait(LIVENESS_TICK)?;
        }
        tracing::debug!(
            "pool: run {} started with {} evaluators",
            self.run.run_id,
            self.slots.len()
        );
        Ok(())
    }

    fn shared(&self) -> &Shared {
        self.shared.as_ref().expect("pool is open")
    }

    fn spawn_slot(&mut self) -> Result<(), PoolError> {
        let id = self.next_evaluator_id;
        self.next_evaluator_id += 1;
        let task_file = self.run.task_file();
        let root = self.run.iceoryx2_root();
        let spec = SpawnSpec {
            spawner: &self.spawner,
            bin: &self.bin,
            run_id: &self.run.run_id,
            task_file: &task_file,
            iceoryx2_root: &root,
            extra_args: &self.config.evaluator_args,
            parent_death_signal: self.config.parent_death_signal,
            in_flight: self.config.in_flight,
        };
        let slot = Slot::start(&self.shared().node, id, &spec)?;
        self.slots.push(slot);
        Ok(())
    }

    /// Fails if a stop was requested (Ctrl-C, SIGTERM, or iceoryx2's report of one).
    fn check_interrupt(&self) -> Result<(), PoolError> {
        if crate::interrupt::requested() || self.shared().node.wait(Duration::ZERO).is_err() {
            crate::interrupt::request();
            return Err(PoolError::Interrupted);
        }
        Ok(())
    }

    /// Sleeps until an evaluator notifies or `timeout` passes.
    fn wait(&self, timeout: Duration) -> Result<(), PoolError> {
        match self.shared().ready.timed_wait(|_| {}, timeout) {
            Ok(_) => Ok(()),
            Err(ListenerWaitError::InterruptSignal) => {
                crate::interrupt::request();
                Err(PoolError::Interrupted)
            }
            Err(e) => Err(PoolError::Ipc(format!("wait: {e:?}"))),
        }
    }

    /// Reads the hellos: accepts evaluators that speak our wire version and hold our task.
    fn drain_announcements(&mut self) -> Result<(), PoolError> {
        loop {
            let hello = match self
                .shared()
                .announce
                .receive()
                .map_err(ipc_err("receive hello"))?
            {
                Some(sample) => *sample,
                None => return Ok(()),
            };
            let Some(slot) = self
                .slots
                .iter_mut()
                .find(|s| s.evaluator_id == hello.evaluator_id)
            else {
                tracing::warn!(
                    "pool: hello from unknown evaluator {} ignored",
                    hello.evaluator_id
                );
                continue;
            };
            if hello.wire_version != WIRE_VERSION {
                tracing::error!(
                    "pool: evaluator {} (pid {}) speaks wire version {}, the coordinator {WIRE_VERSION}: refused",
                    hello.evaluator_id,
                    hello.pid,
                    hello.wire_version
                );
                return Err(PoolError::WireVersion {
                    evaluator_id: hello.evaluator_id,
                    found: hello.wire_version,
                });
            }
            if hello.task_hash != self.task_hash {
                tracing::error!(
                    "pool: evaluator {} holds task {:016x}, the run's task is {:016x}: refused",
                    hello.evaluator_id,
                    hello.task_hash,
                    self.task_hash
                );
                return Err(PoolError::TaskMismatch {
                    evaluator_id: hello.evaluator_id,
                    found: hello.task_hash,
                    expected: self.task_hash,
                });
            }
            if slot.state == SlotState::Starting {
                slot.state = SlotState::Ready;
                slot.last_progress = Instant::now();
                self.failed_starts = 0;
            }
        }
    }

    /// The evaluators' process ids (for tests and diagnostics).
    pub fn evaluator_pids(&self) -> Vec<u32> {
        self.slots.iter().map(Slot::pid).collect()
    }

    /// The run id of this pool (its iceoryx2 prefix is derived from it).
    pub fn run_id(&self) -> &str {
        &self.run.run_id
    }

    /// The run's private directory (task file and iceoryx2 root).
    pub fn run_dir(&self) -> &std::path::Path {
        &self.run.dir
    }

    /// The per-job timeout in force now.
    pub fn job_timeout(&self) -> Duration {
        self.timeout.current()
    }

    /// Stops every evaluator (SIGTERM, then SIGKILL after a grace period) and
    /// removes the run's services, shared memory and directory. Idempotent.
    pub fn shutdown(&mut self) {
        if self.closed {
            return;
        }
        self.closed = true;
        for slot in &mut self.slots {
            slot.terminate();
        }
        let deadline = Instant::now() + STOP_GRACE;
        for slot in &mut self.slots {
            slot.reap_by(deadline);
        }
        self.slots.clear();
        if let Some(shared) = self.shared.take() {
            shared.node.try_cleanup_dead_nodes();
            drop(shared);
        }
        self.run.remove();
    }

    /// Evaluates one batch; see [`Backend::evaluate_batch`].
    fn run_batch(&mut self, genomes: &[Vec<f64>]) -> Result<Vec<Evaluation>, PoolError> {
        if self.closed {
            return Err(PoolError::Config("the pool is shut down".into()));
        }
        if let Some(g) = genomes.iter().find(|g| g.len() > MAX_GENES) {
            return Err(PoolError::TooManyGenes(g.len()));
        }
        let mut jobs: Vec<Job> = vec![
            Job {
                tries: 0,
                lost: false,
                result: None
            };
            genomes.len()
        ];
        let mut queue: VecDeque<usize> = (0..genomes.len()).collect();
        let mut remaining = genomes.len();
        let mut last_liveness = Instant::now();
        self.check_interrupt()?;
        while remaining > 0 {
            if crate::interrupt::requested() {
                return Err(PoolError::Interrupted);
            }
            self.drain_announcements()?;
            remaining -= self.drain_replies(&mut jobs, &mut queue)?;
            if last_liveness.elapsed() >= LIVENESS_TICK {
                last_liveness = Instant::now();
                // iceoryx2's handler swallows SIGINT/SIGTERM outside a wait; its flag is read here.
                self.check_interrupt()?;
                remaining -= self.check_liveness(&mut jobs, &mut queue)?;
            }
            self.fill(genomes, &jobs, &mut queue)?;
            if remaining == 0 {
                break;
            }
            self.wait(LIVENESS_TICK)?;
        }
        self.stats.evaluations += jobs.iter().filter(|j| !j.lost).count() as u64;
        Ok(jobs
            .into_iter()
            .map(|j| j.result.expect("every job is answered"))
            .collect())
    }

    /// Sends queued jobs to ready evaluators with room; a suspect job goes alone.
    fn fill(
        &mut self,
        genomes: &[Vec<f64>],
        jobs: &[Job],
        queue: &mut VecDeque<usize>,
    ) -> Result<(), PoolError> {
        let limit = self.config.in_flight;
        for i in 0..self.slots.len() {
            if queue.is_empty() {
                break;
            }
            let mut sent = false;
            loop {
                let slot = &self.slots[i];
                if slot.state != SlotState::Ready || slot.solo || slot.in_flight.len() >= limit {
                    break;
                }
                let Some(&job) = queue.front() else { break };
                let suspect = jobs[job].tries > 0;
                if suspect && !slot.in_flight.is_empty() {
                    break;
                }
                queue.pop_front();
                let job_id = self.next_job_id;
                self.next_job_id += 1;
                let request =
                    Request::new(job_id, self.task_hash, &genomes[job]).expect("checked length");
                let slot = &mut self.slots[i];
                slot.send(request, job)?;
                sent = true;
                if suspect {
                    slot.solo = true;
                }
            }
            if sent {
                self.slots[i].wake.notify().map_err(ipc_err("wake"))?;
            }
        }
        Ok(())
    }

    /// Takes the replies of every evaluator; returns how many jobs got their final result.
    fn drain_replies(
        &mut self,
        jobs: &mut [Job],
        queue: &mut VecDeque<usize>,
    ) -> Result<usize, PoolError> {
        let mut done = 0;
        let mut faulty: Vec<(usize, Fault)> = Vec::new();
        for (i, slot) in self.slots.iter_mut().enumerate() {
            loop {
                let reply = match slot.subscriber.receive() {
                    Ok(Some(sample)) => *sample,
                    Ok(None) => break,
                    Err(e) => return Err(PoolError::Ipc(format!("receive: {e:?}"))),
                };
                let Some(pos) = slot.in_flight.iter().position(|f| f.job_id == reply.job_id) else {
                    faulty.push((
                        i,
                        Fault::Garbage(format!("a reply to job {} it does not hold", reply.job_id)),
                    ));
                    break;
                };
                if reply.task_hash != self.task_hash || reply.evaluator_id != slot.evaluator_id {
                    faulty.push((
                        i,
                        Fault::Garbage(format!(
                            "a reply to job {} with task hash {:016x} and evaluator id {}",
                            reply.job_id, reply.task_hash, reply.evaluator_id
                        )),
                    ));
                    break;
                }
                let evaluation = match wire::evaluation_from_reply(&reply, self.objective_count) {
                    Ok(e) => e,
                    Err(e) => {
                        faulty.push((
                            i,
                            Fault::Garbage(format!(
                                "a malformed reply to job {}: {e}",
                                reply.job_id
                            )),
                        ));
                        break;
                    }
                };
                let flight = slot.in_flight.remove(pos);
                slot.last_progress = Instant::now();
                if slot.in_flight.is_empty() {
                    slot.solo = false;
                }
                self.timeout.record(reply.eval_time_s);
                let job = &mut jobs[flight.job];
                if job.result.is_none() {
                    job.result = Some(evaluation);
                    done += 1;
                }
            }
        }
        for (i, fault) in faulty.into_iter().rev() {
            done += self.retire(i, fault, jobs, queue)?;
        }
        Ok(done)
    }

    /// Finds evaluators that exited, hung or never started; returns jobs given up.
    fn check_liveness(
        &mut self,
        jobs: &mut [Job],
        queue: &mut VecDeque<usize>,
    ) -> Result<usize, PoolError> {
        let timeout = self.timeout.current();
        let mut faulty = Vec::new();
        for (i, slot) in self.slots.iter_mut().enumerate() {
            if let Some(status) = slot.exited() {
                faulty.push((i, Fault::Exited(status.to_string())));
            } else if slot.state == SlotState::Starting {
                if slot.started_at.elapsed() > self.config.startup_timeout {
                    faulty.push((i, Fault::StartTimeout));
                }
            } else if !slot.in_flight.is_empty() && slot.last_progress.elapsed() > timeout {
                faulty.push((i, Fault::Hung(timeout)));
            }
        }
        let mut given_up = 0;
        for (i, fault) in faulty.into_iter().rev() {
            given_up += self.retire(i, fault, jobs, queue)?;
        }
        Ok(given_up)
    }

    /// Kills evaluator `i`, re-queues its jobs (or fails those out of tries)
    /// and starts a replacement; returns the number of jobs marked failed.
    fn retire(
        &mut self,
        i: usize,
        fault: Fault,
        jobs: &mut [Job],
        queue: &mut VecDeque<usize>,
    ) -> Result<usize, PoolError> {
        let mut slot = self.slots.remove(i);
        let what = match &fault {
            Fault::Exited(status) => format!("died ({status})"),
            Fault::Hung(t) => format!("hung (no answer for {t:?})"),
            Fault::Garbage(g) => format!("answered garbage: {g}"),
            Fault::StartTimeout => format!(
                "did not announce itself within {:?}",
                self.config.startup_timeout
            ),
        };
        tracing::warn!(
            "pool: evaluator {} (pid {}) {what}; re-sending its {} job(s) and starting a replacement",
            slot.evaluator_id,
            slot.pid(),
            slot.in_flight.len()
        );
        let never_started = slot.state == SlotState::Starting;
        slot.kill();
        let mut failed = 0;
        for flight in slot.in_flight.drain(..).rev() {
            let job = &mut jobs[flight.job];
            if job.result.is_some() {
                continue;
            }
            job.tries += 1;
            if job.tries >= self.config.max_tries {
                tracing::warn!(
                    "pool: job {} failed on {} evaluators in a row; marked failed (Error(Failed)), its result is lost",
                    flight.job,
                    job.tries
                );
                job.result = Some(Evaluation::rejected(
                    Status::Error(ErrorKind::Failed),
                    self.objective_count,
                ));
                job.lost = true;
                self.stats.lost_evaluations += 1;
                failed += 1;
            } else {
                queue.push_front(flight.job);
                self.stats.retried_evaluations += 1;
            }
        }
        drop(slot);
        self.shared().node.try_cleanup_dead_nodes();
        if never_started {
            self.failed_starts += 1;
        }
        if self.failed_starts >= MAX_FAILED_STARTS {
            return Err(PoolError::StartFailed(format!(
                "{MAX_FAILED_STARTS} evaluators in a row failed: last {what}"
            )));
        }
        self.spawn_slot()?;
        self.stats.evaluator_restarts += 1;
        Ok(failed)
    }
}

fn service_name(text: &str) -> Result<ServiceName, PoolError> {
    ServiceName::new(text).map_err(|e| PoolError::Ipc(format!("service name {text}: {e:?}")))
}

impl Backend for ProcessPool {
    fn evaluate_batch(&mut self, genomes: &[Vec<f64>]) -> Result<Vec<Evaluation>, BackendError> {
        self.run_batch(genomes).map_err(BackendError::from)
    }

    fn stats(&self) -> BackendStats {
        self.stats
    }
}

impl Drop for ProcessPool {
    fn drop(&mut self) {
        self.shutdown();
    }
}
