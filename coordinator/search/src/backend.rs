//! What the search asks of an evaluation backend ([`Backend`]: submit
//! genomes, take results as they finish), its errors and counters. The
//! backends themselves (the process pool, threads) are the coordinator's.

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

/// One host's part in the evaluations of a span of time (a generation): how
/// many of its evaluators were in service at its end, how many answered at
/// least one job, and how many jobs they answered. A measurement, not a result.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct HostUsage {
    /// `local` for the coordinator's machine, else the name the evaluators
    /// gave when they joined.
    pub host: String,
    /// Evaluators of the host in service at the end.
    pub connected: usize,
    /// Evaluators of the host that answered at least one job.
    pub used: usize,
    /// Jobs its evaluators answered.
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

/// The results of `count` genomes submitted under the tickets `first..`, in
/// their order, pulled from `next` (a backend's `next_results`) until all
/// are in, telling `finished` each time one arrives; results of other
/// tickets are dropped. `missing(done)` is the error when `next` returns
/// nothing while some are still out. One loop for every backend (and the
/// pool's scheduler in its tests).
pub fn collect_batch<E>(
    first: u64,
    count: usize,
    mut next: impl FnMut() -> Result<Vec<(u64, Evaluation)>, E>,
    missing: impl FnOnce(usize) -> E,
    finished: Finished<'_>,
) -> Result<Vec<Evaluation>, E> {
    let mut results: Vec<Option<Evaluation>> = vec![None; count];
    let mut done = 0;
    while done < count {
        let arrived = next()?;
        if arrived.is_empty() {
            return Err(missing(done));
        }
        for (ticket, evaluation) in arrived {
            let slot = ticket
                .checked_sub(first)
                .and_then(|i| results.get_mut(usize::try_from(i).ok()?));
            if let Some(slot @ None) = slot {
                *slot = Some(evaluation);
                done += 1;
                finished(done);
            }
        }
    }
    Ok(results.into_iter().flatten().collect())
}

/// Scores genomes for one task: genomes are submitted as they are bred and
/// their results come back as they finish, so that a caller (the search's
/// islands) can keep the backend busy without waiting for a whole batch.
/// Results are placed by ticket; their order of arrival carries no meaning.
pub trait Backend {
    /// Queues `genomes` for evaluation; the ticket of the first, the others
    /// following it one by one.
    fn submit(&mut self, genomes: Vec<Vec<f64>>) -> Result<u64, BackendError>;

    /// Waits until at least one submitted genome is evaluated (returns at
    /// once, empty, when none is outstanding) and returns every result not
    /// yet returned, with its ticket.
    fn next_results(&mut self) -> Result<Vec<(u64, Evaluation)>, BackendError>;

    /// Evaluates every genome; the i-th result belongs to the i-th genome.
    fn evaluate_batch(&mut self, genomes: &[Vec<f64>]) -> Result<Vec<Evaluation>, BackendError> {
        self.evaluate_batch_counted(genomes, &mut |_| {})
    }

    /// [`Backend::evaluate_batch`], calling `finished` with the number of
    /// its evaluations done each time it grows. Results of genomes submitted
    /// before and not yet returned are dropped.
    fn evaluate_batch_counted(
        &mut self,
        genomes: &[Vec<f64>],
        finished: Finished<'_>,
    ) -> Result<Vec<Evaluation>, BackendError> {
        let first = self.submit(genomes.to_vec())?;
        collect_batch(
            first,
            genomes.len(),
            || self.next_results(),
            |done| {
                BackendError::Failed(format!(
                    "the backend returned {done} of {} results",
                    genomes.len()
                ))
            },
            finished,
        )
    }

    /// Whether the run has been asked to stop: the search's long
    /// computations between evaluations (ranking, sharing, sorting; see
    /// [`Stop`](crate::Stop)) ask it and give up with
    /// [`BackendError::Interrupted`]. A backend that cannot be stopped says no.
    fn stop_requested(&self) -> bool {
        false
    }

    /// Counters so far.
    fn stats(&self) -> BackendStats;

    /// Each host's part since the last call (see [`HostUsage`]), the
    /// coordinator's machine first, then by name; empty from a backend that
    /// does not know (the run's records then leave the evaluators blank).
    fn take_hosts(&mut self) -> Vec<HostUsage> {
        Vec::new()
    }
}
