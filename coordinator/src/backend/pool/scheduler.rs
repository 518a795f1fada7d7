//! The pool's scheduler: which job goes to which worker, and what happens
//! when a worker fails. It knows workers only through a [`Transport`] and
//! nothing of iceoryx2, so every transport shares one fault policy:
//!
//! - **Credit.** A ready worker holds up to `in_flight` jobs, so none idles
//!   while its answer travels. A *suspect* job (one that was running on a
//!   worker that failed) goes alone to an otherwise idle worker, so that a job
//!   that kills workers is identified.
//! - **Results by job id.** Every request gets a fresh job id; a reply is
//!   placed by the batch index its job id was sent for, never by arrival order.
//! - **Faults.** A worker that exits, holds work past the job timeout
//!   ([`JobTimeout`]), never announces itself within the start-up timeout,
//!   or answers garbage (a job it does not hold, a wrong task hash or
//!   evaluator id, a malformed or refused reply) is killed and replaced. Only
//!   the job it was running (the oldest it holds, or the one it garbled) is
//!   charged; the jobs queued behind it go back to the queue uncharged, as
//!   do all of a worker's jobs if it dies idle or while starting. A worker
//!   that crashed (an abort, a segfault, an exit code), hung or answered
//!   garbage charges its job a *try*: a job charged
//!   [`SchedulerConfig::max_tries`] tries (the same genes crashed that many
//!   evaluators) is marked `Error(Failed)`, counted lost, and its genome
//!   logged. A worker *killed from outside* (SIGKILL, SIGTERM: an operator,
//!   a preemption, the OOM killer) charges its job a *kill* instead, which
//!   costs only time: only a job running at [`MAX_KILLS`] such deaths in a
//!   row (one that makes the OOM killer strike every time) is lost. A duplicate of a reply already taken is
//!   dropped. Replies that arrived before a worker's death are taken before
//!   its jobs are re-queued.
//! - **Respawn.** Every retired worker is replaced by a fresh one;
//!   [`MAX_FAILED_STARTS`] workers in a row that fail before announcing
//!   themselves stop the pool.
//! - **Joining.** A started worker's hello must carry the coordinator's
//!   [`WIRE_VERSION`] and the run's task hash, or the pool stops with an error.
//! - **Joined workers** ([`Event::Joined`]: remote evaluators) take work as
//!   soon as they join and under the same credit, timeouts and charges; one
//!   with another wire version or task is refused (killed, given nothing)
//!   and the run goes on. A joined worker that leaves or is retired is not
//!   replaced: its jobs go back to the queue for the others.
//!
//! Evaluation is a pure function of (task, genes), so none of this changes a
//! result: only costs and counters.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use hoap_protocol::wire;
use hoap_protocol::{Hello, MAX_GENES, Reply, Request, WIRE_VERSION};
use hoap_tasks::{ErrorKind, Evaluation, Status, TaskSpec};

use super::timeout::{JobTimeout, TimeoutPolicy};
use super::transport::{Event, Exit, LOCAL_HOST, Transport, WorkerId};
use super::{PoolConfig, PoolError};
use crate::backend::{BackendStats, HostUsage};

/// How often the scheduler checks its workers and timeouts while waiting.
pub(crate) const LIVENESS_TICK: Duration = Duration::from_millis(100);

/// Consecutive failed worker starts after which the pool gives up.
pub(crate) const MAX_FAILED_STARTS: u32 = 5;

/// External kills (SIGKILL, SIGTERM) of the workers running one job after
/// which the job itself is taken to be the cause (it makes the OOM killer
/// strike) and is marked failed. Random kills hit the same job this many
/// times in a row with negligible probability even when a kill comes more
/// often than an evaluation ends (a run killed every 2 s on a loaded machine
/// where a kick takes 3 s: about 0.65^50 = 4e-10 per job); a job that does
/// bring the OOM killer costs 50 evaluator restarts, then is reported.
pub(crate) const MAX_KILLS: u32 = 50;

/// Answered job ids a worker remembers, to tell a duplicate from garbage.
const REMEMBERED_ANSWERS: usize = 64;

/// The scheduler's part of a pool's configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SchedulerConfig {
    /// Workers kept running.
    pub workers: usize,
    /// Jobs in flight per worker.
    pub in_flight: usize,
    /// Tries of one job before it is marked failed.
    pub max_tries: u32,
    /// How long a worker may take to announce itself.
    pub startup_timeout: Duration,
    /// The per-job timeout.
    pub job_timeout: TimeoutPolicy,
}

impl From<&PoolConfig> for SchedulerConfig {
    fn from(c: &PoolConfig) -> Self {
        SchedulerConfig {
            workers: c.evaluators,
            in_flight: c.in_flight,
            max_tries: c.max_tries,
            startup_timeout: c.startup_timeout,
            job_timeout: c.job_timeout,
        }
    }
}

/// Where a worker is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WorkerState {
    /// Started, its hello not yet seen.
    Starting,
    /// Announced and accepted: takes jobs.
    Ready,
}

/// A job on its way through one worker.
#[derive(Debug, Clone, Copy)]
struct InFlight {
    job_id: u64,
    /// Index of the job in the current batch.
    job: usize,
}

/// The scheduler's view of one worker.
#[derive(Debug)]
struct Worker {
    id: WorkerId,
    state: WorkerState,
    started_at: Instant,
    /// Oldest first: a worker answers in order, so the first is the one running.
    in_flight: Vec<InFlight>,
    /// Holds a suspect job: takes no other until it is answered.
    solo: bool,
    /// Last time the worker answered, or was given work while idle.
    last_progress: Instant,
    /// The job ids it answered last (bounded).
    answered: VecDeque<u64>,
    /// Joined on its own ([`Event::Joined`]): never replaced.
    joined: bool,
    /// The host it runs on ([`Transport::host`]).
    host: String,
    /// Jobs of the current batch it answered.
    answered_in_batch: usize,
}

/// One job submitted to the scheduler; its index in [`Work::jobs`] is its ticket.
#[derive(Debug, Clone)]
struct Job {
    /// Its genes; emptied once it has its final result.
    genome: Vec<f64>,
    /// Tries charged so far (crashes, hangs, garbage while running it).
    tries: u32,
    /// External kills of the workers running it so far.
    kills: u32,
    /// Given up: its result is `Error(Failed)`.
    lost: bool,
    /// Has its final result (answered or lost).
    done: bool,
}

/// Every job submitted so far: those queued, those out with workers, and
/// the final results not yet handed out.
#[derive(Default)]
struct Work {
    jobs: Vec<Job>,
    queue: VecDeque<usize>,
    /// Jobs without a final result.
    remaining: usize,
    /// Final results not yet handed out, by ticket.
    ready: Vec<(usize, Evaluation)>,
}

impl Work {
    /// Queues `genomes`; the ticket of the first (the others follow).
    fn submit(&mut self, genomes: Vec<Vec<f64>>) -> usize {
        let first = self.jobs.len();
        for genome in genomes {
            self.queue.push_back(self.jobs.len());
            self.jobs.push(Job {
                genome,
                tries: 0,
                kills: 0,
                lost: false,
                done: false,
            });
            self.remaining += 1;
        }
        first
    }

    /// Gives job `job` its final result.
    fn finish(&mut self, job: usize, evaluation: Evaluation) {
        let j = &mut self.jobs[job];
        j.done = true;
        j.genome = Vec::new();
        self.remaining -= 1;
        self.ready.push((job, evaluation));
    }
}

/// Why a worker is taken out of service.
#[derive(Debug, Clone)]
enum Fault {
    Exited(Exit),
    Hung(Duration),
    /// A bad reply, and the job id it answered if the worker held that job.
    Garbage {
        what: String,
        job_id: Option<u64>,
    },
    StartTimeout,
}

/// Schedules batches of jobs over the workers of a transport `T`.
pub(crate) struct Scheduler<T: Transport> {
    transport: T,
    config: SchedulerConfig,
    task_hash: u64,
    objective_count: usize,
    workers: Vec<Worker>,
    next_worker_id: WorkerId,
    next_job_id: u64,
    failed_starts: u32,
    timeout: JobTimeout,
    stats: BackendStats,
    /// Reused buffer of [`Transport::receive`].
    events: Vec<Event>,
    /// The jobs submitted (taken out while a call works on them).
    work: Work,
    /// When liveness was last checked.
    last_liveness: Instant,
    /// Jobs answered since the hosts were last taken by workers retired since, by host.
    retired_answers: Vec<(String, usize)>,
    closed: bool,
}

impl<T: Transport> Scheduler<T> {
    /// Starts `config.workers` workers on `transport` and waits until every
    /// one has announced itself. On failure the transport is dropped with
    /// the scheduler, which cleans up whatever was started.
    pub(crate) fn start(
        transport: T,
        task: &TaskSpec,
        config: SchedulerConfig,
    ) -> Result<Scheduler<T>, PoolError> {
        let now = transport.now();
        let mut scheduler = Scheduler {
            transport,
            config,
            task_hash: task.hash(),
            objective_count: task.objectives().len(),
            workers: Vec::new(),
            next_worker_id: 0,
            next_job_id: 0,
            failed_starts: 0,
            timeout: JobTimeout::new(config.job_timeout),
            stats: BackendStats::default(),
            events: Vec::new(),
            work: Work::default(),
            last_liveness: now,
            retired_answers: Vec::new(),
            closed: false,
        };
        for _ in 0..config.workers {
            scheduler.spawn()?;
        }
        let deadline = scheduler.transport.now() + config.startup_timeout;
        let mut nothing = Work::default();
        while scheduler
            .workers
            .iter()
            .any(|w| w.state == WorkerState::Starting)
        {
            scheduler.check_stop()?;
            scheduler.take_events(&mut nothing)?;
            for i in 0..scheduler.workers.len() {
                let id = scheduler.workers[i].id;
                if let Some(exit) = scheduler.transport.exited(id) {
                    return Err(PoolError::StartFailed(format!(
                        "evaluator {id} exited during start-up ({})",
                        exit.status
                    )));
                }
            }
            if scheduler.transport.now() > deadline {
                return Err(PoolError::StartFailed(format!(
                    "not every evaluator announced itself within {:?}",
                    config.startup_timeout
                )));
            }
            scheduler.wait(LIVENESS_TICK)?;
        }
        Ok(scheduler)
    }

    /// Waits until at least `n` workers that joined on their own are in
    /// service (or a stop is requested).
    pub(crate) fn await_joined(&mut self, n: usize) -> Result<(), PoolError> {
        let mut work = std::mem::take(&mut self.work);
        let result = (|| {
            while self.workers.iter().filter(|w| w.joined).count() < n {
                self.check_stop()?;
                self.take_events(&mut work)?;
                self.check_liveness(&mut work)?;
                self.wait(LIVENESS_TICK)?;
            }
            Ok(())
        })();
        self.work = work;
        result
    }

    /// The transport underneath.
    pub(crate) fn transport(&self) -> &T {
        &self.transport
    }

    /// Counters so far.
    pub(crate) fn stats(&self) -> BackendStats {
        self.stats
    }

    /// Each host's part since the last call (its workers in service now,
    /// those that answered, the jobs they answered): the local host first,
    /// then by name. Clears the counts.
    pub(crate) fn take_hosts(&mut self) -> Vec<HostUsage> {
        let mut hosts: Vec<HostUsage> = Vec::new();
        let entry = |hosts: &mut Vec<HostUsage>, host: &str| -> usize {
            match hosts.iter().position(|h| h.host == host) {
                Some(i) => i,
                None => {
                    hosts.push(HostUsage {
                        host: host.to_string(),
                        ..HostUsage::default()
                    });
                    hosts.len() - 1
                }
            }
        };
        for w in &mut self.workers {
            let i = entry(&mut hosts, &w.host);
            if w.state == WorkerState::Ready {
                hosts[i].connected += 1;
            }
            if w.answered_in_batch > 0 {
                hosts[i].used += 1;
                hosts[i].evaluations += w.answered_in_batch;
            }
            w.answered_in_batch = 0;
        }
        for (host, answered) in std::mem::take(&mut self.retired_answers) {
            let i = entry(&mut hosts, &host);
            hosts[i].used += 1;
            hosts[i].evaluations += answered;
        }
        hosts.retain(|h| h.connected > 0 || h.used > 0);
        hosts.sort_by(|a, b| (a.host != LOCAL_HOST, &a.host).cmp(&(b.host != LOCAL_HOST, &b.host)));
        hosts
    }

    /// The per-job timeout in force now.
    pub(crate) fn job_timeout(&self) -> Duration {
        self.timeout.current()
    }

    /// Stops every worker and the transport. Idempotent.
    pub(crate) fn shutdown(&mut self) {
        if self.closed {
            return;
        }
        self.closed = true;
        self.workers.clear();
        self.transport.shutdown();
    }

    /// Evaluates one batch: the i-th result belongs to the i-th genome.
    #[cfg(test)]
    pub(crate) fn run_batch(&mut self, genomes: &[Vec<f64>]) -> Result<Vec<Evaluation>, PoolError> {
        self.run_batch_counted(genomes, &mut |_| {})
    }

    /// [`Scheduler::run_batch`], telling `finished` how many jobs have a
    /// final result (answered or lost) each time that number grows. Results
    /// of jobs submitted before are dropped.
    #[cfg(test)]
    pub(crate) fn run_batch_counted(
        &mut self,
        genomes: &[Vec<f64>],
        finished: crate::backend::Finished<'_>,
    ) -> Result<Vec<Evaluation>, PoolError> {
        let first = self.submit(genomes.to_vec())?;
        crate::backend::collect_batch(
            first as u64,
            genomes.len(),
            || {
                let done = self.next_results()?;
                Ok(done.into_iter().map(|(t, e)| (t as u64, e)).collect())
            },
            |_| PoolError::Config("jobs of the batch went missing".into()),
            finished,
        )
    }

    /// Queues `genomes` for evaluation; the ticket of the first, the others
    /// following it. They go out to workers on the next [`Scheduler::next_results`].
    pub(crate) fn submit(&mut self, genomes: Vec<Vec<f64>>) -> Result<usize, PoolError> {
        if self.closed {
            return Err(PoolError::Config("the pool is shut down".into()));
        }
        if let Some(g) = genomes.iter().find(|g| g.len() > MAX_GENES) {
            return Err(PoolError::TooManyGenes(g.len()));
        }
        Ok(self.work.submit(genomes))
    }

    /// Waits until at least one submitted job has its final result (at once
    /// when none is outstanding) and hands out every final result not yet
    /// handed out, with its ticket. Jobs still queued go out to the workers
    /// before it returns.
    pub(crate) fn next_results(&mut self) -> Result<Vec<(usize, Evaluation)>, PoolError> {
        if self.closed {
            return Err(PoolError::Config("the pool is shut down".into()));
        }
        let mut work = std::mem::take(&mut self.work);
        let result = self.serve(&mut work);
        self.work = work;
        result
    }

    /// [`Scheduler::next_results`] on `work`, taken out of the scheduler.
    fn serve(&mut self, work: &mut Work) -> Result<Vec<(usize, Evaluation)>, PoolError> {
        self.check_stop()?;
        loop {
            if crate::interrupt::requested() {
                return Err(PoolError::Interrupted);
            }
            self.take_events(work)?;
            if self.transport.now().duration_since(self.last_liveness) >= LIVENESS_TICK {
                self.last_liveness = self.transport.now();
                // iceoryx2's handler swallows SIGINT/SIGTERM outside a wait; its flag is read here.
                self.check_stop()?;
                self.check_liveness(work)?;
            }
            self.fill(work)?;
            if !work.ready.is_empty() || work.remaining == 0 {
                let ready = std::mem::take(&mut work.ready);
                self.stats.evaluations += ready
                    .iter()
                    .filter(|(job, _)| !work.jobs[*job].lost)
                    .count() as u64;
                return Ok(ready);
            }
            self.wait(LIVENESS_TICK)?;
        }
    }

    /// Fails if a stop was requested (Ctrl-C, SIGTERM, or the transport's report of one).
    fn check_stop(&self) -> Result<(), PoolError> {
        if crate::interrupt::requested() || self.transport.stop_requested() {
            crate::interrupt::request();
            return Err(PoolError::Interrupted);
        }
        Ok(())
    }

    /// Sleeps on the transport; a stop it reports is made the process's.
    fn wait(&mut self, timeout: Duration) -> Result<(), PoolError> {
        self.transport.wait(timeout).inspect_err(|e| {
            if matches!(e, PoolError::Interrupted) {
                crate::interrupt::request();
            }
        })
    }

    fn spawn(&mut self) -> Result<(), PoolError> {
        let id = self.next_worker_id;
        self.next_worker_id += 1;
        self.transport.start(id)?;
        let now = self.transport.now();
        let host = self.transport.host(id);
        self.workers.push(Worker {
            id,
            state: WorkerState::Starting,
            started_at: now,
            in_flight: Vec::new(),
            solo: false,
            last_progress: now,
            answered: VecDeque::new(),
            joined: false,
            host,
            answered_in_batch: 0,
        });
        Ok(())
    }

    /// Takes a worker that joined on its own into service, if it speaks our
    /// wire version and holds our task; refuses (kills) it otherwise.
    fn joined(&mut self, hello: &Hello) {
        let id = hello.evaluator_id;
        if self.workers.iter().any(|w| w.id == id) {
            tracing::warn!("pool: evaluator {id} joined twice; the second join is ignored");
            return;
        }
        let describe = self.transport.describe(id);
        if hello.wire_version != WIRE_VERSION || hello.task_hash != self.task_hash {
            tracing::warn!(
                "pool: evaluator {id} ({describe}) joined with wire version {} and task {:016x}, \
                 the run's are {WIRE_VERSION} and {:016x}: refused, it gets no work",
                hello.wire_version,
                hello.task_hash,
                self.task_hash
            );
            self.transport.kill(id);
            return;
        }
        let host = self.transport.host(id);
        let now = self.transport.now();
        self.workers.push(Worker {
            id,
            state: WorkerState::Ready,
            started_at: now,
            in_flight: Vec::new(),
            solo: false,
            last_progress: now,
            answered: VecDeque::new(),
            joined: true,
            host: host.clone(),
            answered_in_batch: 0,
        });
        let on_host = self.workers.iter().filter(|w| w.host == host).count();
        tracing::info!(
            "pool: evaluator {id} ({describe}) joined; {on_host} evaluator(s) on {host} now"
        );
    }

    /// Takes every event that arrived; retires workers that answered garbage.
    fn take_events(&mut self, batch: &mut Work) -> Result<(), PoolError> {
        let mut events = std::mem::take(&mut self.events);
        events.clear();
        self.transport.receive(&mut events)?;
        let mut faulty: Vec<(WorkerId, Fault)> = Vec::new();
        for event in events.drain(..) {
            match event {
                Event::Hello(hello) => self.hello(&hello)?,
                Event::Joined(hello) => self.joined(&hello),
                Event::Reply { worker, reply } => {
                    // Nothing more is taken from a worker once it answered garbage.
                    if faulty.iter().any(|(w, _)| *w == worker) {
                        continue;
                    }
                    if let Some(fault) = self.reply(worker, &reply, batch) {
                        faulty.push((worker, fault));
                    }
                }
            }
        }
        self.events = events;
        for (worker, fault) in faulty {
            self.retire(worker, fault, batch)?;
        }
        Ok(())
    }

    /// Accepts a worker that speaks our wire version and holds our task.
    fn hello(&mut self, hello: &Hello) -> Result<(), PoolError> {
        let now = self.transport.now();
        let Some(worker) = self.workers.iter_mut().find(|w| w.id == hello.evaluator_id) else {
            tracing::warn!(
                "pool: hello from unknown evaluator {} ignored",
                hello.evaluator_id
            );
            return Ok(());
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
        if worker.state == WorkerState::Starting {
            worker.state = WorkerState::Ready;
            worker.last_progress = now;
            self.failed_starts = 0;
        }
        Ok(())
    }

    /// Places one reply; the fault, if it is garbage.
    fn reply(&mut self, id: WorkerId, reply: &Reply, batch: &mut Work) -> Option<Fault> {
        let now = self.transport.now();
        let Some(worker) = self.workers.iter_mut().find(|w| w.id == id) else {
            tracing::debug!("pool: a reply of retired evaluator {id} ignored");
            return None;
        };
        let Some(pos) = worker
            .in_flight
            .iter()
            .position(|f| f.job_id == reply.job_id)
        else {
            if worker.answered.contains(&reply.job_id) {
                tracing::debug!(
                    "pool: evaluator {id} answered job {} twice; the duplicate is dropped",
                    reply.job_id
                );
                return None;
            }
            return Some(Fault::Garbage {
                what: format!("a reply to job {} it does not hold", reply.job_id),
                job_id: None,
            });
        };
        if reply.task_hash != self.task_hash || reply.evaluator_id != id {
            return Some(Fault::Garbage {
                what: format!(
                    "a reply to job {} with task hash {:016x} and evaluator id {}",
                    reply.job_id, reply.task_hash, reply.evaluator_id
                ),
                job_id: Some(reply.job_id),
            });
        }
        let evaluation = match wire::evaluation_from_reply(reply, self.objective_count) {
            Ok(e) => e,
            Err(e) => {
                return Some(Fault::Garbage {
                    what: format!("a malformed reply to job {}: {e}", reply.job_id),
                    job_id: Some(reply.job_id),
                });
            }
        };
        let flight = worker.in_flight.remove(pos);
        worker.last_progress = now;
        if worker.in_flight.is_empty() {
            worker.solo = false;
        }
        if worker.answered.len() == REMEMBERED_ANSWERS {
            worker.answered.pop_front();
        }
        worker.answered.push_back(reply.job_id);
        self.timeout.record(reply.eval_time_s);
        if !batch.jobs[flight.job].done {
            batch.finish(flight.job, evaluation);
            worker.answered_in_batch += 1;
        }
        None
    }

    /// Finds workers that exited, hung or never started, and retires them.
    fn check_liveness(&mut self, batch: &mut Work) -> Result<(), PoolError> {
        let mut exited: Vec<(WorkerId, Exit)> = Vec::new();
        for i in 0..self.workers.len() {
            let id = self.workers[i].id;
            if let Some(exit) = self.transport.exited(id) {
                exited.push((id, exit));
            }
        }
        if !exited.is_empty() {
            // A dead worker's last replies count: take them before its jobs are re-queued.
            self.take_events(batch)?;
        }
        let now = self.transport.now();
        let timeout = self.timeout.current();
        let mut faulty = Vec::new();
        for worker in &self.workers {
            if let Some((_, exit)) = exited.iter().find(|(id, _)| *id == worker.id) {
                faulty.push((worker.id, Fault::Exited(exit.clone())));
            } else if worker.state == WorkerState::Starting {
                if now.duration_since(worker.started_at) > self.config.startup_timeout {
                    faulty.push((worker.id, Fault::StartTimeout));
                }
            } else if !worker.in_flight.is_empty()
                && now.duration_since(worker.last_progress) > timeout
            {
                faulty.push((worker.id, Fault::Hung(timeout)));
            }
        }
        for (id, fault) in faulty {
            self.retire(id, fault, batch)?;
        }
        Ok(())
    }

    /// Kills worker `id`, charges a try to the job it was running (failing it
    /// when out of tries), re-queues the others, and starts a replacement.
    fn retire(&mut self, id: WorkerId, fault: Fault, batch: &mut Work) -> Result<(), PoolError> {
        let Some(i) = self.workers.iter().position(|w| w.id == id) else {
            return Ok(());
        };
        let worker = self.workers.remove(i);
        if worker.answered_in_batch > 0 {
            self.retired_answers
                .push((worker.host.clone(), worker.answered_in_batch));
        }
        let what = match &fault {
            Fault::Exited(Exit {
                status,
                killed: true,
            }) => format!("died ({status}, killed from outside)"),
            Fault::Exited(Exit { status, .. }) => format!("died ({status})"),
            Fault::Hung(t) => format!("hung (no answer for {t:?})"),
            Fault::Garbage { what, .. } => format!("answered garbage: {what}"),
            Fault::StartTimeout => format!(
                "did not announce itself within {:?}",
                self.config.startup_timeout
            ),
        };
        let killed = matches!(&fault, Fault::Exited(Exit { killed: true, .. }));
        // The culprit: the job it garbled, else the one it was running.
        let culprit = match fault {
            Fault::Garbage {
                job_id: Some(job_id),
                ..
            } => Some(job_id),
            _ => worker.in_flight.first().map(|f| f.job_id),
        };
        tracing::warn!(
            "pool: evaluator {} ({}) {what}; re-sending its {} job(s){}",
            worker.id,
            self.transport.describe(worker.id),
            worker.in_flight.len(),
            if worker.joined {
                ""
            } else {
                " and starting a replacement"
            }
        );
        self.transport.kill(worker.id);
        for flight in worker.in_flight.iter().rev() {
            let job = &mut batch.jobs[flight.job];
            if job.done {
                continue;
            }
            if Some(flight.job_id) == culprit {
                let out_of_tries = if killed {
                    job.kills += 1;
                    job.kills >= MAX_KILLS
                } else {
                    job.tries += 1;
                    job.tries >= self.config.max_tries
                };
                if out_of_tries {
                    tracing::error!(
                        "pool: job {} ended {} evaluators ({} crashed, {} killed); marked failed (Error(Failed)), its result is lost; genome {:?}",
                        flight.job,
                        job.tries + job.kills,
                        job.tries,
                        job.kills,
                        job.genome
                    );
                    job.lost = true;
                    let rejected = Evaluation::rejected(
                        Status::Error(ErrorKind::Failed),
                        self.objective_count,
                    );
                    batch.finish(flight.job, rejected);
                    self.stats.lost_evaluations += 1;
                    continue;
                }
            }
            batch.queue.push_front(flight.job);
            self.stats.retried_evaluations += 1;
        }
        if worker.joined {
            // It joined on its own, and may join again; nothing to replace.
            return Ok(());
        }
        if worker.state == WorkerState::Starting {
            self.failed_starts += 1;
        }
        if self.failed_starts >= MAX_FAILED_STARTS {
            return Err(PoolError::StartFailed(format!(
                "{MAX_FAILED_STARTS} evaluators in a row failed: last {what}"
            )));
        }
        self.spawn()?;
        self.stats.evaluator_restarts += 1;
        Ok(())
    }

    /// Sends queued jobs to ready workers with room; a suspect job goes alone.
    fn fill(&mut self, batch: &mut Work) -> Result<(), PoolError> {
        let limit = self.config.in_flight;
        for i in 0..self.workers.len() {
            if batch.queue.is_empty() {
                break;
            }
            let id = self.workers[i].id;
            let mut sent = false;
            loop {
                let worker = &self.workers[i];
                if worker.state != WorkerState::Ready
                    || worker.solo
                    || worker.in_flight.len() >= limit
                {
                    break;
                }
                let Some(&job) = batch.queue.front() else {
                    break;
                };
                let suspect = batch.jobs[job].tries + batch.jobs[job].kills > 0;
                if suspect && !worker.in_flight.is_empty() {
                    break;
                }
                batch.queue.pop_front();
                let job_id = self.next_job_id;
                self.next_job_id += 1;
                let request = Request::new(job_id, self.task_hash, &batch.jobs[job].genome)
                    .expect("gene count checked");
                self.transport.send(id, &request)?;
                let now = self.transport.now();
                let worker = &mut self.workers[i];
                if worker.in_flight.is_empty() {
                    worker.last_progress = now;
                }
                worker.in_flight.push(InFlight { job_id, job });
                sent = true;
                if suspect {
                    worker.solo = true;
                }
            }
            if sent {
                self.transport.wake(id)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    //! The scheduler over the fake transport: results, faults of replies
    //! (dropped, delayed, duplicated, garbled), dying and never-starting
    //! workers, without starting a process and in virtual time.

    use super::*;
    use crate::backend::pool::fake::{FakeTransport, JobFault, Joiner, StartFault, Trigger};
    use crate::backend::pool::transport::FIRST_JOINED_ID;
    use hoap_tasks::NullTask;
    use hoap_tasks::{Zdt, ZdtTask};

    fn zdt() -> TaskSpec {
        TaskSpec::Zdt(ZdtTask {
            problem: Zdt::Zdt1,
            genes: 30,
        })
    }

    fn null() -> TaskSpec {
        TaskSpec::Null(NullTask {
            genes: 4,
            spin_us: 0,
            sleep_us: 0,
        })
    }

    /// Deterministic genomes in [0, 1].
    fn genomes(count: usize, genes: usize, seed: u64) -> Vec<Vec<f64>> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..count)
            .map(|_| (0..genes).map(|_| rng.random::<f64>()).collect())
            .collect()
    }

    fn config(workers: usize, in_flight: usize) -> SchedulerConfig {
        SchedulerConfig {
            workers,
            in_flight,
            max_tries: 3,
            startup_timeout: Duration::from_secs(5),
            job_timeout: TimeoutPolicy {
                fixed: Some(Duration::from_secs(1)),
                ..TimeoutPolicy::default()
            },
        }
    }

    fn start(
        transport: FakeTransport,
        task: &TaskSpec,
        config: SchedulerConfig,
    ) -> Scheduler<FakeTransport> {
        Scheduler::start(transport, task, config).expect("the fake workers start")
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

    /// (lost, retried, restarts).
    fn faults(s: &Scheduler<FakeTransport>) -> (u64, u64, u64) {
        let s = s.stats();
        (
            s.lost_evaluations,
            s.retried_evaluations,
            s.evaluator_restarts,
        )
    }

    /// Runs one batch of `task` on a scheduler over `transport`; checks it
    /// against in-process evaluation and returns the scheduler.
    fn run_one(
        transport: FakeTransport,
        task: &TaskSpec,
        config: SchedulerConfig,
        batch: &[Vec<f64>],
    ) -> Scheduler<FakeTransport> {
        let mut s = start(transport, task, config);
        let results = s.run_batch(batch).unwrap();
        assert_same(&results, &in_process(task, batch));
        s
    }

    #[test]
    fn finished_counts_grow_to_the_batch_as_answers_come_in() {
        let task = zdt();
        let batch = genomes(30, 30, 4);
        let mut s = start(FakeTransport::new(&task), &task, config(2, 2));
        let mut told = Vec::new();
        let results = s.run_batch_counted(&batch, &mut |n| told.push(n)).unwrap();
        assert_same(&results, &in_process(&task, &batch));
        assert_eq!(told.last(), Some(&30));
        assert!(told.windows(2).all(|w| w[0] < w[1]), "{told:?}");
        // With 2 workers of 2 jobs in flight, answers come in several rounds.
        assert!(told.len() >= 5, "{told:?}");
    }

    #[test]
    fn fault_free_batches_equal_in_process_results() {
        let task = zdt();
        let batch = genomes(50, 30, 1);
        for (workers, in_flight) in [(1, 1), (2, 3), (3, 8)] {
            let mut s = run_one(
                FakeTransport::new(&task),
                &task,
                config(workers, in_flight),
                &batch,
            );
            assert_same(&s.run_batch(&batch).unwrap(), &in_process(&task, &batch));
            assert!(s.run_batch(&[]).unwrap().is_empty());
            assert_eq!(s.stats().evaluations, 100);
            assert_eq!(faults(&s), (0, 0, 0));
            let log = &s.transport().log;
            assert_eq!(log.started.len(), workers);
            assert!(log.killed.is_empty());
            // Every request got a fresh job id.
            let mut ids: Vec<u64> = log.sent.iter().map(|&(_, id, _)| id).collect();
            ids.dedup();
            assert_eq!(ids.len(), 100);
        }
    }

    #[test]
    fn cpu_s_is_the_workers_cpu_time_not_the_time_waited() {
        let task = zdt();
        let mut s = start(FakeTransport::new(&task), &task, config(2, 3));
        let results = s.run_batch(&genomes(20, 30, 14)).unwrap();
        // Each evaluation takes 10 ms of (virtual) wall time, 4 ms of CPU.
        assert!(results.iter().all(|e| e.cpu_s == 0.004));
        assert!(s.transport().eval_time > Duration::from_millis(4));
    }

    #[test]
    fn a_dropped_reply_times_out_and_its_job_is_retried() {
        let task = zdt();
        let batch = genomes(40, 30, 2);
        let fake = FakeTransport::new(&task).with(Trigger::Request(4), JobFault::DropReply);
        let begin = fake.now();
        let s = run_one(fake, &task, config(2, 3), &batch);
        let (lost, retried, restarts) = faults(&s);
        assert_eq!((lost, restarts), (0, 1));
        assert!(retried >= 1);
        let log = &s.transport().log;
        let victim = log.sent[4].0;
        assert_eq!(log.killed, vec![victim]);
        assert!(
            s.transport().now().duration_since(begin) >= Duration::from_secs(1),
            "the drop must have cost a timeout"
        );
    }

    #[test]
    fn a_reply_delayed_past_the_timeout_is_retried_and_one_within_it_is_not() {
        let task = zdt();
        let batch = genomes(40, 30, 3);
        let late = FakeTransport::new(&task).with(
            Trigger::Request(2),
            JobFault::Delay(Duration::from_secs(30)),
        );
        let s = run_one(late, &task, config(2, 3), &batch);
        let (lost, retried, restarts) = faults(&s);
        assert_eq!((lost, restarts), (0, 1));
        assert!(retried >= 1);

        let slow = FakeTransport::new(&task).with(
            Trigger::Request(2),
            JobFault::Delay(Duration::from_millis(800)),
        );
        let s = run_one(slow, &task, config(2, 3), &batch);
        assert_eq!(faults(&s), (0, 0, 0));
    }

    #[test]
    fn a_duplicated_reply_is_dropped_and_costs_nothing() {
        let task = zdt();
        let batch = genomes(40, 30, 4);
        let fake = FakeTransport::new(&task)
            .with(Trigger::Request(0), JobFault::Duplicate)
            .with(Trigger::Request(7), JobFault::Duplicate)
            .with(Trigger::Request(39), JobFault::Duplicate);
        let mut s = run_one(fake, &task, config(2, 3), &batch);
        assert_eq!(faults(&s), (0, 0, 0));
        assert_eq!(s.transport().log.faults.len(), 3);
        assert!(s.transport().log.killed.is_empty());
        // The last duplicate may arrive in the next batch: still dropped.
        let next = genomes(10, 30, 5);
        assert_same(&s.run_batch(&next).unwrap(), &in_process(&task, &next));
        assert_eq!(faults(&s), (0, 0, 0));
    }

    #[test]
    fn garbled_replies_retire_the_worker_and_their_jobs_are_retried() {
        let task = zdt();
        let batch = genomes(40, 30, 6);
        for fault in [
            JobFault::WrongJobId,
            JobFault::WrongTaskHash,
            JobFault::BadStatus,
            JobFault::WrongEvaluatorId,
        ] {
            let fake = FakeTransport::new(&task).with(Trigger::Request(5), fault);
            let s = run_one(fake, &task, config(2, 3), &batch);
            let (lost, retried, restarts) = faults(&s);
            assert_eq!((lost, restarts), (0, 1), "{fault:?}");
            assert!(retried >= 1, "{fault:?}");
            let log = &s.transport().log;
            assert_eq!(log.killed, vec![log.sent[5].0], "{fault:?}");
        }
    }

    #[test]
    fn a_worker_dying_mid_job_loses_nothing() {
        let task = zdt();
        let batch = genomes(60, 30, 7);
        let fake = FakeTransport::new(&task)
            .with(Trigger::Request(5), JobFault::Die)
            .with(Trigger::Request(30), JobFault::Die);
        let s = run_one(fake, &task, config(2, 3), &batch);
        let (lost, retried, restarts) = faults(&s);
        assert_eq!((lost, restarts), (0, 2));
        assert!(retried >= 2);
        assert_eq!(s.transport().log.killed.len(), 2);
    }

    #[test]
    fn a_dead_worker_charges_only_the_job_it_was_running() {
        // One try only: a charged job is lost at once. Worker 0 holds jobs
        // 0-3; it answers job 0 and dies on job 1, with jobs 2 and 3 queued
        // behind it: those go back uncharged and are answered elsewhere.
        let task = zdt();
        let batch = genomes(20, 30, 8);
        let fake = FakeTransport::new(&task).with(Trigger::Request(1), JobFault::Die);
        let mut cfg = config(2, 4);
        cfg.max_tries = 1;
        let mut s = start(fake, &task, cfg);
        let results = s.run_batch(&batch).unwrap();
        assert_eq!(s.transport().log.sent[1].0, 0, "job 1 went to worker 0");
        let (lost, retried, restarts) = faults(&s);
        assert_eq!((lost, restarts), (1, 1), "only job 1 is lost");
        // Jobs 2 and 3, and the one sent after job 0's answer, if it was.
        assert!((2..=3).contains(&retried), "{retried}");
        assert_eq!(s.stats().evaluations, 19);
        assert_eq!(results[1].status, Status::Error(ErrorKind::Failed));
        let expected = in_process(&task, &batch);
        for i in (0..20).filter(|&i| i != 1) {
            assert!(results[i].same_result(&expected[i]), "job {i}");
        }
    }

    #[test]
    fn a_worker_killed_from_outside_costs_its_job_no_try() {
        // One try only, as above: had the external kill charged job 1 a try,
        // it would be lost. A kill costs time only.
        let task = zdt();
        let batch = genomes(20, 30, 8);
        let fake = FakeTransport::new(&task)
            .with(Trigger::Request(1), JobFault::Killed)
            .with(Trigger::Request(7), JobFault::Killed);
        let mut cfg = config(2, 4);
        cfg.max_tries = 1;
        let s = run_one(fake, &task, cfg, &batch);
        let (lost, retried, restarts) = faults(&s);
        assert_eq!((lost, restarts), (0, 2), "retried {retried}");
        assert!(retried >= 2, "{retried}");
        assert_eq!(s.stats().evaluations, 20);
    }

    #[test]
    fn a_storm_of_external_kills_loses_nothing() {
        // Kill the worker running every third request, 60 kills over three
        // batches: some jobs are killed several times in a row, none is lost.
        let task = zdt();
        let mut fake = FakeTransport::new(&task);
        fake.job_faults = (0..60)
            .map(|k| (Trigger::Request(3 * k + 1), JobFault::Killed))
            .collect();
        let mut s = start(fake, &task, config(3, 3));
        for seed in 0..3 {
            let batch = genomes(40, 30, 100 + seed);
            let results = s.run_batch(&batch).unwrap();
            assert_same(&results, &in_process(&task, &batch));
        }
        let (lost, _, restarts) = faults(&s);
        assert_eq!(lost, 0);
        assert!(restarts >= 20, "{restarts} kills");
        assert_eq!(s.stats().evaluations, 120);
    }

    #[test]
    fn a_job_whose_worker_is_killed_every_time_is_marked_failed_after_max_kills() {
        let task = null();
        let mut batch = genomes(12, 4, 9);
        batch[3][0] = 0.5;
        let fake = FakeTransport::new(&task).with(Trigger::FirstGene(0.5), JobFault::Killed);
        let mut s = start(fake, &task, config(2, 3));
        let results = s.run_batch(&batch).unwrap();
        let stats = s.stats();
        assert_eq!(stats.lost_evaluations, 1, "{stats:?}");
        assert_eq!(stats.evaluator_restarts, u64::from(MAX_KILLS), "{stats:?}");
        assert_eq!(results[3].status, Status::Error(ErrorKind::Failed));
        let expected = in_process(&task, &batch);
        for i in (0..12).filter(|&i| i != 3) {
            assert!(results[i].same_result(&expected[i]), "job {i}");
        }
    }

    #[test]
    fn a_job_that_kills_every_worker_is_marked_failed() {
        let task = null();
        let mut batch = genomes(30, 4, 9);
        batch[5][0] = 0.75;
        let fake = FakeTransport::new(&task).with(Trigger::FirstGene(0.75), JobFault::Die);
        let mut s = start(fake, &task, config(2, 3));
        let results = s.run_batch(&batch).unwrap();
        let stats = s.stats();
        assert_eq!(stats.lost_evaluations, 1, "{stats:?}");
        assert_eq!(stats.evaluations, 29, "{stats:?}");
        assert_eq!(stats.evaluator_restarts, 3, "{stats:?}");
        assert_eq!(results[5].status, Status::Error(ErrorKind::Failed));
        let expected = in_process(&task, &batch);
        for i in (0..30).filter(|&i| i != 5) {
            assert!(results[i].same_result(&expected[i]), "job {i}");
        }
        // After its first death the poison job ran alone on each worker it killed.
        let log = &s.transport().log;
        let poison_sends: Vec<usize> = (0..log.sent.len())
            .filter(|&n| log.sent[n].2 == 0.75)
            .collect();
        assert_eq!(poison_sends.len(), 3);
        // The pool goes on working afterwards.
        assert_same(&s.run_batch(&batch[6..]).unwrap(), &expected[6..]);
    }

    #[test]
    fn a_replacement_that_never_starts_is_replaced_in_turn() {
        let task = zdt();
        let batch = genomes(60, 30, 10);
        let fake = FakeTransport::new(&task)
            .with(Trigger::Request(3), JobFault::Die)
            .with_start(2, StartFault::NeverStarts);
        let mut cfg = config(2, 3);
        cfg.startup_timeout = Duration::from_millis(300);
        let s = run_one(fake, &task, cfg, &batch);
        let (lost, _, restarts) = faults(&s);
        assert_eq!((lost, restarts), (0, 2));
        let log = &s.transport().log;
        assert_eq!(log.started, vec![0, 1, 2, 3]);
        assert!(log.killed.contains(&2), "{log:?}");
    }

    #[test]
    fn replacements_that_keep_failing_to_start_stop_the_pool() {
        let task = null();
        let mut fake = FakeTransport::new(&task).with(Trigger::Request(0), JobFault::Die);
        for n in 2..10 {
            fake = fake.with_start(n, StartFault::ExitsAtStart);
        }
        let mut s = start(fake, &task, config(2, 2));
        // Long enough for the surviving worker that the failures come first.
        match s.run_batch(&genomes(500, 4, 11)) {
            Err(PoolError::StartFailed(message)) => {
                assert!(message.contains("in a row"), "{message}")
            }
            other => panic!("expected a start failure, got {:?}", other.map(|r| r.len())),
        }
        assert_eq!(
            s.transport().log.started.len(),
            2 + MAX_FAILED_STARTS as usize
        );
    }

    #[test]
    fn a_pool_whose_workers_do_not_start_is_an_error() {
        let task = null();
        let never = FakeTransport::new(&task).with_start(1, StartFault::NeverStarts);
        match Scheduler::start(never, &task, config(2, 1)) {
            Err(PoolError::StartFailed(m)) => assert!(m.contains("within"), "{m}"),
            other => panic!("expected a start failure, got {:?}", other.err()),
        }
        let exits = FakeTransport::new(&task).with_start(0, StartFault::ExitsAtStart);
        match Scheduler::start(exits, &task, config(2, 1)) {
            Err(PoolError::StartFailed(m)) => assert!(m.contains("exited"), "{m}"),
            other => panic!("expected a start failure, got {:?}", other.err()),
        }
    }

    #[test]
    fn a_wrong_wire_version_or_task_is_refused() {
        let task = null();
        let wire = FakeTransport::new(&task).with_start(1, StartFault::WrongWireVersion);
        match Scheduler::start(wire, &task, config(2, 1)) {
            Err(PoolError::WireVersion {
                evaluator_id: 1,
                found: 999,
            }) => {}
            other => panic!("expected a wire version error, got {:?}", other.err()),
        }
        let wrong = FakeTransport::new(&task).with_start(0, StartFault::WrongTask);
        match Scheduler::start(wrong, &task, config(2, 1)) {
            Err(PoolError::TaskMismatch {
                evaluator_id: 0, ..
            }) => {}
            other => panic!("expected a task mismatch, got {:?}", other.err()),
        }
    }

    #[test]
    fn joined_workers_share_the_work_and_are_never_started() {
        let task = zdt();
        let batch = genomes(60, 30, 20);
        let fake = FakeTransport::new(&task)
            .with_joiner(Joiner::default())
            .with_joiner(Joiner {
                after: Duration::from_millis(100),
                ..Joiner::default()
            });
        let s = run_one(fake, &task, config(1, 2), &batch);
        assert_eq!(faults(&s), (0, 0, 0));
        let log = &s.transport().log;
        assert_eq!(log.started, vec![0], "only the local worker is started");
        for id in [0, FIRST_JOINED_ID, FIRST_JOINED_ID + 1] {
            assert!(log.sent.iter().any(|&(w, _, _)| w == id), "{id} got work");
        }
    }

    #[test]
    fn each_host_is_told_apart_with_its_evaluators_and_answers() {
        let task = zdt();
        let batch = genomes(60, 30, 23);
        let fake = FakeTransport::new(&task)
            .with_joiner(Joiner::default())
            .with_joiner(Joiner::default());
        let mut s = start(fake, &task, config(2, 2));
        s.await_joined(2).unwrap();
        let idle = s.take_hosts();
        assert_eq!(idle.len(), 2, "{idle:?}");
        assert!(
            idle.iter()
                .all(|h| h.connected == 2 && h.used == 0 && h.evaluations == 0),
            "before any job: {idle:?}"
        );
        s.run_batch(&batch).unwrap();
        let hosts = s.take_hosts();
        let names: Vec<&str> = hosts.iter().map(|h| h.host.as_str()).collect();
        assert_eq!(names, [LOCAL_HOST, "remote"], "the local host first");
        for h in &hosts {
            assert_eq!((h.connected, h.used), (2, 2), "{h:?}");
        }
        assert_eq!(hosts.iter().map(|h| h.evaluations).sum::<usize>(), 60);
        // Each host's answers are the jobs its workers were sent (no faults: one each).
        let log = &s.transport().log;
        let sent_remote = log
            .sent
            .iter()
            .filter(|&&(w, _, _)| w >= FIRST_JOINED_ID)
            .count();
        assert_eq!(hosts[1].evaluations, sent_remote);
        // A second batch counts afresh.
        s.run_batch(&batch[..10]).unwrap();
        let again = s.take_hosts();
        assert_eq!(again.iter().map(|h| h.evaluations).sum::<usize>(), 10);
    }

    #[test]
    fn a_host_whose_evaluator_left_mid_batch_keeps_its_answers_and_loses_the_evaluator() {
        let task = zdt();
        let batch = genomes(100, 30, 24);
        let fake = FakeTransport::new(&task).with_joiner(Joiner {
            after: Duration::ZERO,
            leaves_after: Some(Duration::from_millis(400)),
            fault: None,
        });
        let mut s = start(fake, &task, config(1, 2));
        s.await_joined(1).unwrap();
        s.run_batch(&batch).unwrap();
        let hosts = s.take_hosts();
        let remote = hosts
            .iter()
            .find(|h| h.host == "remote")
            .unwrap_or_else(|| panic!("no remote host in {hosts:?}"));
        assert_eq!((remote.connected, remote.used), (0, 1), "{hosts:?}");
        assert!(remote.evaluations > 0, "{hosts:?}");
        assert_eq!(hosts.iter().map(|h| h.evaluations).sum::<usize>(), 100);
    }

    #[test]
    fn await_joined_waits_for_the_joiners() {
        let task = zdt();
        let fake = FakeTransport::new(&task).with_joiner(Joiner {
            after: Duration::from_millis(300),
            ..Joiner::default()
        });
        let begin = fake.now();
        let mut s = start(fake, &task, config(1, 2));
        s.await_joined(0).unwrap();
        assert!(s.transport().now().duration_since(begin) < Duration::from_millis(300));
        s.await_joined(1).unwrap();
        assert!(s.transport().now().duration_since(begin) >= Duration::from_millis(300));
    }

    #[test]
    fn a_joined_worker_that_leaves_loses_nothing_and_is_not_replaced() {
        // One try only: had its leaving charged a try, its jobs would be lost.
        // It leaves mid-batch: the batch starts about 120 ms in (virtual time).
        let task = zdt();
        let batch = genomes(40, 30, 21);
        let fake = FakeTransport::new(&task).with_joiner(Joiner {
            after: Duration::ZERO,
            leaves_after: Some(Duration::from_millis(160)),
            fault: None,
        });
        let mut cfg = config(1, 3);
        cfg.max_tries = 1;
        let mut s = run_one(fake, &task, cfg, &batch);
        let (lost, retried, restarts) = faults(&s);
        assert_eq!((lost, restarts), (0, 0));
        assert!(retried >= 1, "its jobs went back to the queue");
        let log = &s.transport().log;
        assert_eq!(log.started, vec![0]);
        assert_eq!(log.killed, vec![FIRST_JOINED_ID]);
        // The pool goes on with its own worker.
        assert_same(&s.run_batch(&batch).unwrap(), &in_process(&task, &batch));
    }

    #[test]
    fn a_joiner_of_another_wire_version_or_task_gets_no_work_and_the_run_goes_on() {
        let task = zdt();
        let batch = genomes(30, 30, 22);
        let fake = FakeTransport::new(&task)
            .with_joiner(Joiner {
                fault: Some(StartFault::WrongWireVersion),
                ..Joiner::default()
            })
            .with_joiner(Joiner {
                fault: Some(StartFault::WrongTask),
                ..Joiner::default()
            })
            .with_joiner(Joiner::default());
        let s = run_one(fake, &task, config(1, 2), &batch);
        assert_eq!(faults(&s), (0, 0, 0));
        let log = &s.transport().log;
        assert_eq!(log.killed, vec![FIRST_JOINED_ID, FIRST_JOINED_ID + 1]);
        let refused = |w: WorkerId| w == FIRST_JOINED_ID || w == FIRST_JOINED_ID + 1;
        assert!(!log.sent.iter().any(|&(w, _, _)| refused(w)));
        assert!(log.sent.iter().any(|&(w, _, _)| w == FIRST_JOINED_ID + 2));
    }

    #[test]
    fn results_are_identical_whatever_the_faults() {
        let task = zdt();
        let batches = [genomes(150, 30, 12), genomes(150, 30, 13)];
        let faulty = || {
            let mut fake = FakeTransport::new(&task);
            for (n, fault) in [
                (3, JobFault::DropReply),
                (10, JobFault::Delay(Duration::from_secs(20))),
                (15, JobFault::Duplicate),
                (20, JobFault::WrongJobId),
                (30, JobFault::WrongTaskHash),
                (40, JobFault::BadStatus),
                (50, JobFault::WrongEvaluatorId),
                (60, JobFault::Die),
                (61, JobFault::Die),
                (170, JobFault::Die),
                (200, JobFault::DropReply),
            ] {
                fake = fake.with(Trigger::Request(n), fault);
            }
            fake.with_start(4, StartFault::NeverStarts)
        };
        for (workers, in_flight) in [(3, 4), (2, 1)] {
            let mut calm = start(FakeTransport::new(&task), &task, config(workers, in_flight));
            let mut stormy = start(faulty(), &task, config(workers, in_flight));
            for batch in &batches {
                let a = calm.run_batch(batch).unwrap();
                let b = stormy.run_batch(batch).unwrap();
                assert_same(&a, &b);
                assert_same(&a, &in_process(&task, batch));
            }
            let (lost, retried, restarts) = faults(&stormy);
            assert_eq!(lost, 0);
            assert!(retried >= 5 && restarts >= 5, "{:?}", stormy.stats());
            assert_eq!(faults(&calm), (0, 0, 0));
        }
    }

    /// The scheduler over the fake transport as a [`Backend`].
    struct FakePool(Scheduler<FakeTransport>);

    impl crate::backend::Backend for FakePool {
        fn evaluate_batch(
            &mut self,
            genomes: &[Vec<f64>],
        ) -> Result<Vec<Evaluation>, crate::backend::BackendError> {
            self.0.run_batch(genomes).map_err(Into::into)
        }

        fn stats(&self) -> BackendStats {
            self.0.stats()
        }

        fn submit(&mut self, genomes: Vec<Vec<f64>>) -> Result<u64, crate::backend::BackendError> {
            Ok(self.0.submit(genomes)? as u64)
        }

        fn next_results(&mut self) -> Result<Vec<(u64, Evaluation)>, crate::backend::BackendError> {
            Ok(self
                .0
                .next_results()?
                .into_iter()
                .map(|(t, e)| (t as u64, e))
                .collect())
        }

        fn take_hosts(&mut self) -> Vec<HostUsage> {
            self.0.take_hosts()
        }
    }

    #[test]
    fn a_stormy_pool_writes_the_front_json_of_a_calm_run() {
        use crate::backend::threads::ThreadsBackend;
        use crate::run::config::{BackendKind, ConfigSource, RunConfig};
        use crate::run::session::{self, SessionOptions, Start};
        use crate::search::AlgorithmKind;
        use hoap_tasks::TaskKind;

        let task = zdt();
        let mut run = RunConfig {
            task: TaskKind::Zdt1,
            algorithm: AlgorithmKind::Nsga2,
            backend: BackendKind::Processes,
            ..RunConfig::default()
        };
        run.islands = 2;
        run.population = 12;
        run.generations = 8;
        run.seed = 3;
        let root = std::env::temp_dir().join(format!("hoap-sched-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let execute = |dir: &std::path::Path, backend: &mut dyn crate::backend::Backend| {
            let options = SessionOptions {
                stop_after: None,
                quiet: true,
            };
            session::execute(
                dir,
                &run,
                &ConfigSource::default(),
                &task,
                backend,
                Start::Fresh,
                options,
            )
            .unwrap()
            .1
        };
        let mut calm = ThreadsBackend::new(task.clone(), 2).unwrap();
        execute(&root.join("calm"), &mut calm);
        let mut fake = FakeTransport::new(&task).with_start(3, StartFault::NeverStarts);
        let storm = [
            (2, JobFault::Die),
            (20, JobFault::DropReply),
            (40, JobFault::Duplicate),
            (60, JobFault::Delay(Duration::from_secs(30))),
            (80, JobFault::WrongJobId),
            (100, JobFault::BadStatus),
            (120, JobFault::WrongTaskHash),
            (140, JobFault::Die),
        ];
        for (n, fault) in storm {
            fake = fake.with(Trigger::Request(n), fault);
        }
        let mut stormy = FakePool(start(fake, &task, config(3, 2)));
        let summary = execute(&root.join("stormy"), &mut stormy);
        let (lost, retried, restarts) = faults(&stormy.0);
        assert_eq!(lost, 0);
        // Every fault struck. Seven of them end their worker, but two can
        // strike one worker before it is retired (a worker whose reply was
        // dropped goes on answering its other jobs until the timeout).
        assert_eq!(stormy.0.transport().log.faults, storm.to_vec());
        assert!(retried >= 6 && restarts >= 6, "{:?}", stormy.0.stats());
        assert_eq!(summary.evaluations, 2 * 12 * 9);
        let front = |run: &str| std::fs::read(root.join(run).join("front.json")).unwrap();
        assert_eq!(front("stormy"), front("calm"));
        let _ = std::fs::remove_dir_all(&root);
    }
}
