//! Evaluation backends: where a batch of genomes gets scored. The search sees
//! only [`Backend`]; the iceoryx2 process pool and the in-process rayon
//! threads backend implement it, and must give identical results for the same
//! batch (evaluation is a pure function of (task, genes)).

pub(crate) mod pool;
pub(crate) mod threads;

pub(crate) use pool::LOCAL_HOST;
pub use pool::{PoolConfig, PoolError, ProcessPool, RemoteConfig, TimeoutPolicy, shm_files};
pub use threads::ThreadsBackend;

use hoap_tasks::Evaluation;

/// Counters a backend keeps over its lifetime.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BackendStats {
    /// Jobs answered.
    pub evaluations: u64,
    /// Jobs that could not be answered even after retries (marked failed).
    pub lost_evaluations: u64,
    /// Jobs re-sent after an evaluator died, hung or answered garbage.
    pub retried_evaluations: u64,
    /// Evaluator processes started to replace dead or hung ones.
    pub evaluator_restarts: u64,
}

/// One host's part in a batch: how many of its evaluators were in service
/// when the batch ended, how many answered at least one of its jobs, and how
/// many jobs they answered. A measurement, not a result.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct HostUsage {
    /// `local` for the coordinator's machine, else the name the evaluators
    /// gave when they joined.
    pub host: String,
    /// Evaluators of the host in service at the end of the batch.
    pub connected: usize,
    /// Evaluators of the host that answered at least one job of the batch.
    pub used: usize,
    /// Jobs of the batch its evaluators answered.
    pub evaluations: usize,
}

/// Why a batch could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    #[error("interrupted")]
    Interrupted,
    #[error("evaluation backend failed: {0}")]
    Failed(String),
}

/// Told the number of a batch's evaluations finished so far, each time it
/// grows (for progress only: it never changes a result).
pub type Finished<'a> = &'a mut dyn FnMut(usize);

/// Scores batches of genomes for one task.
pub trait Backend {
    /// Evaluates every genome; the i-th result belongs to the i-th genome.
    fn evaluate_batch(&mut self, genomes: &[Vec<f64>]) -> Result<Vec<Evaluation>, BackendError>;

    /// [`Backend::evaluate_batch`], calling `finished` as evaluations finish.
    /// The default tells it once, when the whole batch is done.
    fn evaluate_batch_counted(
        &mut self,
        genomes: &[Vec<f64>],
        finished: Finished<'_>,
    ) -> Result<Vec<Evaluation>, BackendError> {
        let results = self.evaluate_batch(genomes)?;
        finished(results.len());
        Ok(results)
    }

    /// Counters so far.
    fn stats(&self) -> BackendStats;

    /// Each host's part in the last batch, the coordinator's machine first,
    /// then by name; empty before the first batch, and from a backend that
    /// does not know (the run's records then leave the evaluators blank).
    fn last_batch_hosts(&self) -> Vec<HostUsage> {
        Vec::new()
    }
}
