//! The in-process backend: a dedicated rayon thread pool evaluates each batch
//! with `TaskSpec::evaluate`, results in input order. No evaluator processes;
//! the same results as the process pool because evaluation is pure.
//!
//! A stop (Ctrl-C, SIGTERM) is seen between evaluations: no new one starts,
//! the running ones finish (one evaluation, about a second for a kick), and
//! the batch is dropped; resume re-runs it from the last checkpoint.

use hoap_tasks::{Evaluation, TaskSpec};
use rayon::prelude::*;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

use super::{Backend, BackendError, BackendStats, Finished, HostUsage, LOCAL_HOST};

pub struct ThreadsBackend {
    task: TaskSpec,
    pool: rayon::ThreadPool,
    stats: BackendStats,
    /// The last batch's evaluations per thread of the pool.
    last_per_thread: Vec<usize>,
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
            last_per_thread: Vec::new(),
        })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

impl Backend for ThreadsBackend {
    fn evaluate_batch(&mut self, genomes: &[Vec<f64>]) -> Result<Vec<Evaluation>, BackendError> {
        self.evaluate_batch_counted(genomes, &mut |_| {})
    }

    /// The pool's threads evaluate while this thread counts their finished
    /// evaluations off a channel.
    fn evaluate_batch_counted(
        &mut self,
        genomes: &[Vec<f64>],
        finished: Finished<'_>,
    ) -> Result<Vec<Evaluation>, BackendError> {
        let (task, pool) = (&self.task, &self.pool);
        let per_thread: Vec<AtomicUsize> = (0..pool.current_num_threads())
            .map(|_| AtomicUsize::new(0))
            .collect();
        let per_thread_ref = &per_thread;
        let (done_tx, done_rx) = mpsc::channel::<()>();
        let results: Option<Vec<Evaluation>> = std::thread::scope(|scope| {
            let evaluating = scope.spawn(move || {
                pool.install(|| {
                    genomes
                        .par_iter()
                        .map(|g| {
                            let result = (!crate::interrupt::requested()).then(|| task.evaluate(g));
                            if let Some(i) = rayon::current_thread_index() {
                                per_thread_ref[i].fetch_add(1, Ordering::Relaxed);
                            }
                            // The receiver outlives the senders; a send cannot fail.
                            let _ = done_tx.send(());
                            result
                        })
                        .collect()
                })
            });
            for (done, ()) in done_rx.iter().enumerate() {
                finished(done + 1);
            }
            evaluating
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        });
        let Some(results) = results.filter(|_| !crate::interrupt::requested()) else {
            tracing::info!("threads: stop requested; the batch is dropped, resume re-runs it");
            return Err(BackendError::Interrupted);
        };
        self.stats.evaluations += results.len() as u64;
        self.last_per_thread = per_thread.into_iter().map(|n| n.into_inner()).collect();
        Ok(results)
    }

    fn stats(&self) -> BackendStats {
        self.stats
    }

    /// One host, this one: its threads are its evaluators.
    fn last_batch_hosts(&self) -> Vec<HostUsage> {
        if self.last_per_thread.is_empty() {
            return Vec::new();
        }
        vec![HostUsage {
            host: LOCAL_HOST.to_string(),
            connected: self.last_per_thread.len(),
            used: self.last_per_thread.iter().filter(|&&n| n > 0).count(),
            evaluations: self.last_per_thread.iter().sum(),
        }]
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
        let hosts = b.last_batch_hosts();
        assert_eq!(hosts.len(), 1);
        assert_eq!(hosts[0].host, LOCAL_HOST);
        assert_eq!(hosts[0].connected, 2);
        assert!((1..=2).contains(&hosts[0].used), "{hosts:?}");
        assert_eq!(hosts[0].evaluations, 100);
    }

    #[test]
    fn finished_counts_every_evaluation_once_in_order() {
        let task = TaskSpec::Zdt(ZdtTask {
            problem: Zdt::Zdt2,
            genes: 3,
        });
        let mut b = ThreadsBackend::new(task.clone(), 2).unwrap();
        let genomes: Vec<Vec<f64>> = (0..40).map(|i| vec![i as f64 / 40.0, 0.5, 0.5]).collect();
        let mut told = Vec::new();
        let out = b
            .evaluate_batch_counted(&genomes, &mut |n| told.push(n))
            .unwrap();
        assert_eq!(told, (1..=40).collect::<Vec<_>>());
        for (g, e) in genomes.iter().zip(&out) {
            assert_eq!(e, &task.evaluate(g));
        }
    }
}
