//! A fake transport for the scheduler's unit tests: workers that evaluate
//! in-process, synchronously, on a virtual clock, and misbehave on request.
//!
//! A worker answers its requests in order; each evaluation takes
//! [`FakeTransport::eval_time`] of virtual time, after which its reply is
//! delivered. [`Transport::wait`] advances the clock to the next delivery (or
//! by its timeout), so timeouts cost no real time and every run is
//! reproducible. Faults ([`JobFault`], [`StartFault`]) are injected by
//! trigger: the n-th request sent, every request whose first gene has a
//! value, or the n-th worker started. Workers may also join on their own
//! ([`FakeTransport::with_joiner`], as remote evaluators do) and leave.

use std::time::{Duration, Instant};

use hoap_protocol::wire;
use hoap_protocol::{Hello, RefusalCode, Request, WIRE_VERSION};
use hoap_tasks::TaskSpec;

use super::PoolError;
use super::transport::{Event, Exit, FIRST_JOINED_ID, Transport, WorkerId};

/// A misbehaviour on one job.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum JobFault {
    /// The reply is lost; the worker goes on with its next job.
    DropReply,
    /// The evaluation takes this much longer.
    Delay(Duration),
    /// The reply is delivered twice.
    Duplicate,
    /// The reply carries a job id that was never sent.
    WrongJobId,
    /// The reply carries another task's hash.
    WrongTaskHash,
    /// The reply carries an unknown status code.
    BadStatus,
    /// The reply claims to come from another worker.
    WrongEvaluatorId,
    /// The job crashes the worker (an abort) when it gets to it.
    Die,
    /// The worker is killed from outside (SIGKILL) when it gets to the job.
    Killed,
}

/// A misbehaviour of a worker starting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StartFault {
    /// Never says hello (and never exits).
    NeverStarts,
    /// Exits before saying hello.
    ExitsAtStart,
    /// Says hello with wire version 999.
    WrongWireVersion,
    /// Says hello holding another task.
    WrongTask,
}

/// Which requests a [`JobFault`] hits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Trigger {
    /// The n-th request sent (from 0), whichever worker it goes to.
    Request(usize),
    /// Every request whose first gene is this value.
    FirstGene(f64),
}

/// What happened, for the tests' assertions.
#[derive(Debug, Default, Clone, PartialEq)]
pub(crate) struct Log {
    /// Workers started, in order.
    pub started: Vec<WorkerId>,
    /// Workers that joined on their own, in order.
    pub joined: Vec<WorkerId>,
    /// Workers killed, in order.
    pub killed: Vec<WorkerId>,
    /// Every request sent: (worker, job id, first gene).
    pub sent: Vec<(WorkerId, u64, f64)>,
    /// Faults committed: (request number, fault).
    pub faults: Vec<(usize, JobFault)>,
}

#[derive(Debug)]
struct FakeWorker {
    id: WorkerId,
    /// When the worker is done with everything it was given.
    busy_until: Instant,
    /// When it dies (it processes nothing from then on).
    dies_at: Option<Instant>,
    /// Whether it is killed from outside (SIGKILL) rather than crashing.
    killed: bool,
}

/// In-process workers of one task on a virtual clock.
pub(crate) struct FakeTransport {
    task: TaskSpec,
    task_hash: u64,
    clock: Instant,
    /// Virtual time one evaluation takes.
    pub eval_time: Duration,
    /// Virtual time from start to hello.
    pub startup_time: Duration,
    /// The CPU time a worker reports for every evaluation [s].
    pub cpu_time_s: f64,
    pub job_faults: Vec<(Trigger, JobFault)>,
    /// Faults of the n-th worker started (from 0).
    pub start_faults: Vec<(usize, StartFault)>,
    pub log: Log,
    workers: Vec<FakeWorker>,
    /// Events on their way: (delivery time, event), in scheduling order.
    outbox: Vec<(Instant, Event)>,
    requests: usize,
}

/// A worker that joins on its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Joiner {
    /// It joins after this much virtual time.
    pub after: Duration,
    /// It leaves (its liveliness is lost) this long after joining.
    pub leaves_after: Option<Duration>,
    /// It joins with another wire version or task.
    pub fault: Option<StartFault>,
}

impl FakeTransport {
    pub(crate) fn new(task: &TaskSpec) -> FakeTransport {
        FakeTransport {
            task: task.clone(),
            task_hash: task.hash(),
            clock: Instant::now(),
            eval_time: Duration::from_millis(10),
            startup_time: Duration::from_millis(20),
            cpu_time_s: 0.004,
            job_faults: Vec::new(),
            start_faults: Vec::new(),
            log: Log::default(),
            workers: Vec::new(),
            outbox: Vec::new(),
            requests: 0,
        }
    }

    /// Adds a fault of the requests `trigger` selects.
    pub(crate) fn with(mut self, trigger: Trigger, fault: JobFault) -> Self {
        self.job_faults.push((trigger, fault));
        self
    }

    /// Adds a fault of the `n`-th worker started.
    pub(crate) fn with_start(mut self, n: usize, fault: StartFault) -> Self {
        self.start_faults.push((n, fault));
        self
    }

    /// Adds a worker that joins on its own (ids from [`FIRST_JOINED_ID`]).
    pub(crate) fn with_joiner(mut self, joiner: Joiner) -> Self {
        let id = FIRST_JOINED_ID + self.log.joined.len() as WorkerId;
        self.log.joined.push(id);
        let at = self.clock + joiner.after;
        let mut hello = Hello {
            wire_version: WIRE_VERSION,
            evaluator_id: id,
            pid: 5000 + self.log.joined.len() as u32,
            _reserved: 0,
            task_hash: self.task_hash,
        };
        match joiner.fault {
            Some(StartFault::WrongWireVersion) => hello.wire_version = 999,
            Some(StartFault::WrongTask) => hello.task_hash ^= 1,
            _ => {}
        }
        self.deliver(at, Event::Joined(hello));
        self.workers.push(FakeWorker {
            id,
            busy_until: at,
            dies_at: joiner.leaves_after.map(|d| at + d),
            killed: true,
        });
        self
    }

    fn fault_for(&self, n: usize, genes: &[f64]) -> Option<JobFault> {
        self.job_faults.iter().find_map(|(trigger, fault)| {
            let hit = match *trigger {
                Trigger::Request(k) => k == n,
                Trigger::FirstGene(g) => genes.first() == Some(&g),
            };
            hit.then_some(*fault)
        })
    }

    fn worker(&mut self, id: WorkerId) -> Option<&mut FakeWorker> {
        self.workers.iter_mut().find(|w| w.id == id)
    }

    fn deliver(&mut self, at: Instant, event: Event) {
        self.outbox.push((at, event));
    }
}

impl Transport for FakeTransport {
    fn start(&mut self, worker: WorkerId) -> Result<(), PoolError> {
        let n = self.log.started.len();
        self.log.started.push(worker);
        let fault = self
            .start_faults
            .iter()
            .find_map(|&(k, f)| (k == n).then_some(f));
        let hello_at = self.clock + self.startup_time;
        let mut hello = Hello {
            wire_version: WIRE_VERSION,
            evaluator_id: worker,
            pid: 1000 + worker,
            _reserved: 0,
            task_hash: self.task_hash,
        };
        let mut dies_at = None;
        match fault {
            None => {}
            Some(StartFault::NeverStarts) => {}
            Some(StartFault::ExitsAtStart) => dies_at = Some(hello_at),
            Some(StartFault::WrongWireVersion) => hello.wire_version = 999,
            Some(StartFault::WrongTask) => hello.task_hash ^= 1,
        }
        if !matches!(
            fault,
            Some(StartFault::NeverStarts | StartFault::ExitsAtStart)
        ) {
            self.deliver(hello_at, Event::Hello(hello));
        }
        self.workers.push(FakeWorker {
            id: worker,
            busy_until: hello_at,
            dies_at,
            killed: false,
        });
        Ok(())
    }

    fn send(&mut self, worker: WorkerId, request: &Request) -> Result<(), PoolError> {
        let n = self.requests;
        self.requests += 1;
        let genes = request.genes().expect("the scheduler sends valid requests");
        self.log.sent.push((
            worker,
            request.job_id,
            genes.first().copied().unwrap_or(0.0),
        ));
        let fault = self.fault_for(n, genes);
        let (clock, eval_time) = (self.clock, self.eval_time);
        let Some(w) = self.worker(worker) else {
            return Err(PoolError::Ipc(format!("no worker {worker}")));
        };
        let begin = w.busy_until.max(clock);
        let delay = match fault {
            Some(JobFault::Delay(d)) => d,
            _ => Duration::ZERO,
        };
        let done = begin + eval_time + delay;
        if w.dies_at.is_some_and(|t| t < done) {
            // Sent to a worker dead or dying before it could answer:
            // "succeeds", and is never processed.
            return Ok(());
        }
        if let Some(f @ (JobFault::Die | JobFault::Killed)) = fault {
            w.dies_at = Some(begin);
            w.killed = f == JobFault::Killed;
            self.log.faults.push((n, f));
            return Ok(());
        }
        w.busy_until = done;
        let mut reply = if request.task_hash != self.task_hash {
            wire::refusal(
                request.job_id,
                request.task_hash,
                worker,
                RefusalCode::WrongTask,
            )
        } else {
            let mut evaluation = self.task.evaluate(genes);
            evaluation.cpu_s = self.cpu_time_s;
            wire::reply_for(
                request.job_id,
                self.task_hash,
                worker,
                &evaluation,
                (eval_time + delay).as_secs_f64(),
            )
            .expect("few objectives")
        };
        match fault {
            Some(JobFault::WrongJobId) => reply.job_id ^= 0x5555_0000_0000_0000,
            Some(JobFault::WrongTaskHash) => reply.task_hash ^= 1,
            Some(JobFault::BadStatus) => reply.status = 77,
            Some(JobFault::WrongEvaluatorId) => reply.evaluator_id += 100,
            _ => {}
        }
        if let Some(f) = fault {
            self.log.faults.push((n, f));
        }
        let event = Event::Reply { worker, reply };
        match fault {
            Some(JobFault::DropReply) => {}
            Some(JobFault::Duplicate) => {
                self.deliver(done, event);
                self.deliver(done, event);
            }
            _ => self.deliver(done, event),
        }
        Ok(())
    }

    fn wake(&mut self, worker: WorkerId) -> Result<(), PoolError> {
        match self.worker(worker) {
            Some(_) => Ok(()),
            None => Err(PoolError::Ipc(format!("no worker {worker}"))),
        }
    }

    fn receive(&mut self, events: &mut Vec<Event>) -> Result<(), PoolError> {
        let now = self.clock;
        let mut due: Vec<(Instant, Event)> = Vec::new();
        self.outbox.retain(|&(at, event)| {
            if at <= now {
                due.push((at, event));
                false
            } else {
                true
            }
        });
        // In delivery order; a stable sort keeps the order of simultaneous ones.
        due.sort_by_key(|&(at, _)| at);
        events.extend(due.into_iter().map(|(_, e)| e));
        Ok(())
    }

    fn wait(&mut self, timeout: Duration) -> Result<(), PoolError> {
        let limit = self.clock + timeout;
        let next = self.outbox.iter().map(|&(at, _)| at).min();
        match next {
            Some(at) if at <= self.clock => {}
            Some(at) => self.clock = at.min(limit),
            None => self.clock = limit,
        }
        Ok(())
    }

    fn stop_requested(&self) -> bool {
        false
    }

    fn exited(&mut self, worker: WorkerId) -> Option<Exit> {
        let clock = self.clock;
        let w = self.worker(worker)?;
        let killed = w.killed;
        w.dies_at.filter(|&t| t <= clock).map(|_| Exit {
            status: if killed {
                "signal: 9 (SIGKILL)".into()
            } else {
                "signal: 6 (SIGABRT)".into()
            },
            killed,
        })
    }

    fn kill(&mut self, worker: WorkerId) {
        self.log.killed.push(worker);
        self.workers.retain(|w| w.id != worker);
        self.outbox.retain(|(_, e)| match e {
            Event::Reply { worker: w, .. } => *w != worker,
            Event::Hello(h) | Event::Joined(h) => h.evaluator_id != worker,
        });
    }

    fn shutdown(&mut self) {
        self.workers.clear();
        self.outbox.clear();
    }

    fn describe(&self, worker: WorkerId) -> String {
        format!("pid {}", 1000 + worker)
    }

    /// Joined workers are on host `remote`, started ones on the local host.
    fn host(&self, worker: WorkerId) -> String {
        if worker >= FIRST_JOINED_ID {
            "remote".into()
        } else {
            super::transport::LOCAL_HOST.into()
        }
    }

    fn now(&self) -> Instant {
        self.clock
    }
}
