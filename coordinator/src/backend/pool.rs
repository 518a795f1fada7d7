//! The process pool: E `hoap-evaluator` processes fed over iceoryx2 shared
//! memory, implementing [`Backend`].
//!
//! Two halves: the [`scheduler`] (credit, retries, timeouts, respawn, results
//! by job id: the whole fault policy) and a [`transport`] under it that moves
//! requests and replies and reports liveness, deciding nothing. The
//! transport of this pool is [`iceoryx2`] (one request service, one reply
//! service and one wake-up event per evaluator, one shared ready event, a
//! private runtime directory per run: [`runtime_dir`]); unit tests run the
//! scheduler over an in-process `fake` transport with injected faults. A run
//! that listens ([`ProcessPool::start_listening`]) also takes remote
//! evaluators that join over the network ([`zenoh`]), under the same
//! scheduler: the pool's transport is [`mixed`], local and remote by id.
//!
//! Each evaluator holds up to [`PoolConfig::in_flight`] jobs so none idles
//! while its answer travels; a dead, hung or garbage-answering evaluator is
//! killed and replaced, the job it was running is charged a try (after
//! [`PoolConfig::max_tries`] it is marked `Error(Failed)` and counted lost)
//! and the jobs queued behind it are re-sent uncharged. An evaluator killed
//! from outside (SIGKILL, SIGTERM) costs its job no try, only time (see
//! `scheduler::MAX_KILLS`). Evaluation is a pure
//! function of (task, genes), so faults never change a result.
//!
//! The task reaches evaluators as a task file in the runtime directory (path
//! on their command line); every request carries the task's hash.

#[cfg(test)]
mod fake;
mod iceoryx2;
mod mixed;
pub(crate) mod runtime_dir;
mod scheduler;
mod slot;
mod spawner;
pub(crate) mod timeout;
mod transport;
mod zenoh;

use std::path::PathBuf;
use std::time::Duration;

use hoap_protocol::{MAX_GENES, WIRE_VERSION};
use hoap_tasks::{Evaluation, TaskSpec};

use self::iceoryx2::Iceoryx2Transport;
use self::mixed::MixedTransport;
pub use self::zenoh::RemoteConfig;
use self::zenoh::ZenohTransport;
use super::{Backend, BackendError, BackendStats, HostUsage};
pub use runtime_dir::shm_files;
use scheduler::{Scheduler, SchedulerConfig};
pub use timeout::TimeoutPolicy;
pub(crate) use transport::LOCAL_HOST;

/// The evaluator binary's file name.
pub(crate) const EVALUATOR_BIN: &str = "hoap-evaluator";

/// Environment variable naming the evaluator binary.
pub(crate) const EVALUATOR_BIN_ENV: &str = "HOAP_EVALUATOR_BIN";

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
    /// Base directory of the pools' runtime directories, private to the user
    /// (default: `$XDG_RUNTIME_DIR/hoap-evo-pool`, else `$TMPDIR/hoap-evo-pool-<uid>`).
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
    #[error("pool runtime directory: {0}")]
    Io(#[from] std::io::Error),
    #[error("pool runtime directory {path}: {message}")]
    RuntimeDir { path: PathBuf, message: String },
    #[error("iceoryx2: {0}")]
    Ipc(String),
    #[error("zenoh: {0}")]
    Net(String),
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

/// A pool of evaluator processes for one task.
pub struct ProcessPool {
    scheduler: Scheduler<MixedTransport>,
}

/// Finds the evaluator binary: `configured`, `$HOAP_EVALUATOR_BIN`, next to
/// the current executable, or in its parent directory (test and example
/// binaries live one level below the binaries of a target directory).
pub(crate) fn find_evaluator_bin(
    configured: Option<&std::path::Path>,
) -> Result<PathBuf, PoolError> {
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
        Self::open(task, config, None)
    }

    /// [`ProcessPool::start`], and listens for remote evaluators as
    /// `remote` says; they join the run's work whenever they come.
    pub fn start_listening(
        task: TaskSpec,
        config: PoolConfig,
        remote: &RemoteConfig,
    ) -> Result<ProcessPool, PoolError> {
        Self::open(task, config, Some(remote))
    }

    fn open(
        task: TaskSpec,
        config: PoolConfig,
        remote: Option<&RemoteConfig>,
    ) -> Result<ProcessPool, PoolError> {
        // A listening pool may leave all the work to remote evaluators.
        let no_local = config.evaluators == 0 && remote.is_none();
        if no_local || config.in_flight == 0 || config.max_tries == 0 {
            return Err(PoolError::Config(format!(
                "evaluators ({}, 0 only for a pool that listens), in_flight ({}) and max_tries ({}) must be at least 1",
                config.evaluators, config.in_flight, config.max_tries
            )));
        }
        if task.gene_count() > MAX_GENES {
            return Err(PoolError::TooManyGenes(task.gene_count()));
        }
        let bin = find_evaluator_bin(config.evaluator_bin.as_deref())?;
        let local = Iceoryx2Transport::open(&task, &config, bin)?;
        let remote = match remote {
            Some(r) => {
                let waker = local.waker()?;
                Some(ZenohTransport::open(
                    &task,
                    r,
                    Box::new(move || waker.wake()),
                )?)
            }
            None => None,
        };
        let transport = MixedTransport { local, remote };
        let scheduler = Scheduler::start(transport, &task, SchedulerConfig::from(&config))?;
        tracing::debug!(
            "pool: run {} started with {} evaluators",
            scheduler.transport().local.run_id(),
            config.evaluators
        );
        Ok(ProcessPool { scheduler })
    }

    /// The evaluators' process ids (for tests and diagnostics).
    pub fn evaluator_pids(&self) -> Vec<u32> {
        self.scheduler.transport().local.pids()
    }

    /// The run id of this pool (its iceoryx2 prefix is derived from it).
    pub fn run_id(&self) -> &str {
        self.scheduler.transport().local.run_id()
    }

    /// Waits until `n` remote evaluators have joined (or a stop is requested).
    pub fn await_remote(&mut self, n: usize) -> Result<(), PoolError> {
        self.scheduler.await_joined(n)
    }

    /// The token remote evaluators present, if the pool listens.
    pub fn remote_token(&self) -> Option<String> {
        let remote = self.scheduler.transport().remote.as_ref()?;
        Some(remote.token().reveal())
    }

    /// The pool's private runtime directory (task file and iceoryx2 root).
    pub fn runtime_dir(&self) -> &std::path::Path {
        self.scheduler.transport().local.runtime_dir()
    }

    /// The per-job timeout in force now.
    pub fn job_timeout(&self) -> Duration {
        self.scheduler.job_timeout()
    }

    /// Stops every evaluator (SIGTERM, then SIGKILL after a grace period) and
    /// removes the run's services, shared memory and runtime directory. Idempotent.
    pub fn shutdown(&mut self) {
        self.scheduler.shutdown();
    }
}

impl Backend for ProcessPool {
    fn submit(&mut self, genomes: Vec<Vec<f64>>) -> Result<u64, BackendError> {
        Ok(self.scheduler.submit(genomes)? as u64)
    }

    fn next_results(&mut self) -> Result<Vec<(u64, Evaluation)>, BackendError> {
        Ok(self
            .scheduler
            .next_results()?
            .into_iter()
            .map(|(ticket, e)| (ticket as u64, e))
            .collect())
    }

    /// Ctrl-C or SIGTERM, which iceoryx2's signal handler takes while the
    /// pool is up: asked of the transport too, as the scheduler does
    /// between jobs, and made the process's.
    fn stop_requested(&self) -> bool {
        use self::transport::Transport;
        if crate::interrupt::requested() || self.scheduler.transport().stop_requested() {
            crate::interrupt::request();
            return true;
        }
        false
    }

    fn stats(&self) -> BackendStats {
        self.scheduler.stats()
    }

    fn take_hosts(&mut self) -> Vec<HostUsage> {
        self.scheduler.take_hosts()
    }
}

impl Drop for ProcessPool {
    fn drop(&mut self) {
        self.shutdown();
    }
}
