//! The in-process backend: a dedicated rayon thread pool evaluates each batch
//! with `TaskSpec::evaluate`, results in input order. No evaluator processes;
//! the same results as the process pool because evaluation is pure.
//!
//! A stop (Ctrl-C, SIGTERM) is seen between evaluations: no new one starts,
//! the running ones finish (one evaluation, about a second for a kick), and
//! the batch is dropped; resume re-runs it from the last checkpoint.

use hoap_tasks::{Evaluation, TaskSpec};
use rayon::prelude::*;

use super::{Backend, BackendError, BackendStats};

pub struct ThreadsBackend {
    task: TaskSpec,
    pool: rayon::ThreadPool,
    stats: BackendStats,
}

impl ThreadsBackend {
    /// A backend of `threads` worker threads (0: one per available core).
    pub fn new(task: TaskSpec, threads: usize) -> Result<Self, BackendError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("hoap-eval-{i}"))
            .build()
            .map_err(|e| {
                BackendError::Failed(format!("could not start the evaluation threads: {e}"))
            })?;
        Ok(ThreadsBackend {
            task,
            pool,
            stats: BackendStats::default(),
        })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

impl Backend for ThreadsBackend {
    fn evaluate_batch(&mut self, genomes: &[Vec<f64>]) -> Result<Vec<Evaluation>, BackendError> {
        let task = &self.task;
        let results: Option<Vec<Evaluation>> = self.pool.install(|| {
            genomes
                .par_iter()
                .map(|g| (!crate::interrupt::requested()).then(|| task.evaluate(g)))
                .collect()
        });
        let Some(results) = results.filter(|_| !crate::interrupt::requested()) else {
            tracing::info!("threads: stop requested; the batch is dropped, resume re-runs it");
            return Err(BackendError::Interrupted);
        };
        self.stats.evaluations += results.len() as u64;
        Ok(results)
    }

    fn stats(&self) -> BackendStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hoap_tasks::{Zdt, ZdtTask};

    #[test]
    fn results_come_in_input_order() {
        let task = TaskSpec::Zdt(ZdtTask {
            problem: Zdt::Zdt1,
            genes: 4,
        });
        let mut b = ThreadsBackend::new(task.clone(), 2).unwrap();
        let genomes: Vec<Vec<f64>> = (0..100)
            .map(|i| vec![i as f64 / 100.0, 0.1, 0.2, 0.3])
            .collect();
        let out = b.evaluate_batch(&genomes).unwrap();
        for (g, e) in genomes.iter().zip(&out) {
            assert_eq!(e, &task.evaluate(g));
        }
        assert_eq!(b.stats().evaluations, 100);
    }
}
