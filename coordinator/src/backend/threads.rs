//! The in-process backend: a dedicated rayon thread pool evaluates each
//! submitted genome with `TaskSpec::evaluate` as a task of its own, and the
//! results come back over a channel as they finish. No evaluator processes;
//! the same results as the process pool because evaluation is pure.
//!
//! A stop (Ctrl-C, SIGTERM) is seen between evaluations: no new one starts,
//! the running ones finish (one evaluation, about a second for a kick), and
//! [`Backend::next_results`] says `Interrupted`; resume re-runs the
//! generation from the last checkpoint.

use std::sync::Arc;
use std::sync::mpsc;
use std::time::Duration;

use hoap_tasks::{Evaluation, TaskSpec};

use super::{Backend, BackendError, BackendStats, HostUsage, LOCAL_HOST};

/// How often a wait for results looks at the stop flag.
const STOP_POLL: Duration = Duration::from_millis(100);

/// What a pool thread sends back: the ticket, the result (none if a stop
/// came first) and the thread's index.
type Done = (u64, Option<Evaluation>, Option<usize>);

pub struct ThreadsBackend {
    task: Arc<TaskSpec>,
    pool: rayon::ThreadPool,
    stats: BackendStats,
    sender: mpsc::Sender<Done>,
    receiver: mpsc::Receiver<Done>,
    next_ticket: u64,
    outstanding: usize,
    /// Evaluations per thread of the pool since the hosts were last taken.
    per_thread: Vec<usize>,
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
        let (sender, receiver) = mpsc::channel();
        let per_thread = vec![0; pool.current_num_threads()];
        Ok(ThreadsBackend {
            task: Arc::new(task),
            pool,
            stats: BackendStats::default(),
            sender,
            receiver,
            next_ticket: 0,
            outstanding: 0,
            per_thread,
        })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Takes in one result; `None` if it was skipped for a stop.
    fn take(&mut self, (ticket, result, thread): Done) -> Option<(u64, Evaluation)> {
        self.outstanding -= 1;
        if let Some(i) = thread {
            self.per_thread[i] += usize::from(result.is_some());
        }
        let evaluation = result?;
        self.stats.evaluations += 1;
        Some((ticket, evaluation))
    }
}

impl Backend for ThreadsBackend {
    fn submit(&mut self, genomes: Vec<Vec<f64>>) -> Result<u64, BackendError> {
        let first = self.next_ticket;
        for genes in genomes {
            let (task, sender, ticket) = (self.task.clone(), self.sender.clone(), self.next_ticket);
            self.pool.spawn(move || {
                let result = (!crate::interrupt::requested()).then(|| task.evaluate(&genes));
                // The receiver lives as long as the backend; after that nobody listens.
                let _ = sender.send((ticket, result, rayon::current_thread_index()));
            });
            self.next_ticket += 1;
            self.outstanding += 1;
        }
        Ok(first)
    }

    fn next_results(&mut self) -> Result<Vec<(u64, Evaluation)>, BackendError> {
        if self.outstanding == 0 {
            return Ok(Vec::new());
        }
        let first = loop {
            if crate::interrupt::requested() {
                tracing::info!("threads: stop requested; the batch is dropped, resume re-runs it");
                return Err(BackendError::Interrupted);
            }
            match self.receiver.recv_timeout(STOP_POLL) {
                Ok(done) => break done,
                Err(mpsc::RecvTimeoutError::Timeout) => continue,
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(BackendError::Failed(
                        "the evaluation threads are gone".into(),
                    ));
                }
            }
        };
        let mut arrived = Vec::new();
        let mut stopped = false;
        for done in std::iter::once(first).chain(self.receiver.try_iter().collect::<Vec<_>>()) {
            match self.take(done) {
                Some(r) => arrived.push(r),
                None => stopped = true,
            }
        }
        if stopped || crate::interrupt::requested() {
            tracing::info!("threads: stop requested; the batch is dropped, resume re-runs it");
            return Err(BackendError::Interrupted);
        }
        Ok(arrived)
    }

    fn stop_requested(&self) -> bool {
        crate::interrupt::requested()
    }

    fn stats(&self) -> BackendStats {
        self.stats
    }

    /// One host, this one: its threads are its evaluators.
    fn take_hosts(&mut self) -> Vec<HostUsage> {
        let counts = std::mem::replace(
            &mut self.per_thread,
            vec![0; self.pool.current_num_threads()],
        );
        vec![HostUsage {
            host: LOCAL_HOST.to_string(),
            connected: counts.len(),
            used: counts.iter().filter(|&&n| n > 0).count(),
            evaluations: counts.iter().sum(),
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
        let hosts = b.take_hosts();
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
