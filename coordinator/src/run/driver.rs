//! The driver loop of a run: step the search one generation (one batch to the
//! backend, the observers told as its evaluations finish), record it
//! (evaluations.csv and history.bin first), checkpoint it, tell the observers; stop at the end,
//! on Ctrl-C (`crate::interrupt`) or after a requested generation.

use std::time::Instant;

use hoap_tasks::Evaluation;

use super::RunError;
use super::checkpoint::{self, CheckpointError, CheckpointRef};
use super::evaluations::EvaluationLog;
use super::history::HistoryLog;
use super::observer::{Observer, Outcome, RunContext};
use super::record::RunRecord;
use crate::backend::{Backend, BackendError, BackendStats, HostUsage};
use crate::search::Search;

/// Hashes a checkpoint must carry to be resumed under this run.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Identity {
    pub config_hash: u64,
    pub task_hash: u64,
}

/// What decides when the driver stops and what its checkpoints carry.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Control {
    pub identity: Identity,
    /// Stop once this generation is done, as Ctrl-C would.
    pub stop_after: Option<usize>,
}

/// The append-only files a generation is written to before its checkpoint.
pub(crate) struct Logs<'a> {
    pub evaluations: &'a mut EvaluationLog,
    pub history: &'a mut HistoryLog,
}

/// Runs `search` to its configured end (or a stop), checkpointing every generation into `ctx.dir`.
pub(crate) fn drive(
    ctx: &RunContext,
    control: Control,
    search: &mut dyn Search,
    backend: &mut dyn Backend,
    record: &mut RunRecord,
    logs: Logs<'_>,
    observers: &mut [&mut dyn Observer],
) -> Result<Outcome, RunError> {
    let Control {
        identity,
        stop_after,
    } = control;
    let started = Instant::now();
    let wall_before = record.wall_s;
    let backend_before = record.backend;
    let mut expected_batch = ctx.config.islands * ctx.config.population;
    let outcome = loop {
        if search.is_finished() {
            break Outcome::Finished;
        }
        let stop_requested =
            stop_after.is_some_and(|g| search.generation().is_some_and(|done| done >= g));
        if crate::interrupt::requested() || stop_requested {
            break Outcome::Stopped;
        }
        let t = Instant::now();
        let stepped = {
            let seen: &RunRecord = record;
            let mut tell = |finished: usize, batch: usize| {
                for o in observers.iter_mut() {
                    o.on_evaluations(ctx, seen, finished, batch);
                }
            };
            search.step(&mut Counted {
                inner: backend,
                tell: &mut tell,
                finished: 0,
                batch: expected_batch,
            })
        };
        let report = match stepped {
            Ok(r) => r,
            Err(BackendError::Interrupted) => break Outcome::Stopped,
            Err(e) => return Err(RunError::Backend(e)),
        };
        let batch_s = t.elapsed().as_secs_f64();
        expected_batch = report.batch;
        for o in observers.iter_mut() {
            o.on_evaluations(ctx, record, report.batch, report.batch);
        }
        let added = record.add(ctx.problem, &report, batch_s, backend.take_hosts());
        record.evaluations_log = logs.evaluations.append(&report, record.evaluations_log)?;
        record.history_log = logs
            .history
            .append(&added, record.history_log)
            .map_err(CheckpointError::from)?;
        record.wall_s = wall_before + started.elapsed().as_secs_f64();
        record.backend = add_stats(backend_before, backend.stats());
        let saved = search.save();
        let cp = CheckpointRef {
            config_hash: identity.config_hash,
            task_hash: identity.task_hash,
            search: &saved,
            record: &*record,
        };
        checkpoint::write(ctx.dir, cp)?;
        for o in observers.iter_mut() {
            o.on_generation(ctx, search, &report, record)?;
        }
    };
    record.wall_s = wall_before + started.elapsed().as_secs_f64();
    for o in observers.iter_mut() {
        o.on_finish(ctx, search, record, outcome)?;
    }
    Ok(outcome)
}

/// A backend that tells `tell(finished, batch)` as the evaluations of the
/// generation under way finish (`batch` is the size expected of it: the last
/// generation's, and `finished` stops one short of it until the generation
/// is done, since results of islands ahead count too); results and counters
/// are `inner`'s.
struct Counted<'a> {
    inner: &'a mut dyn Backend,
    tell: &'a mut dyn FnMut(usize, usize),
    finished: usize,
    batch: usize,
}

impl Backend for Counted<'_> {
    fn submit(&mut self, genomes: Vec<Vec<f64>>) -> Result<u64, BackendError> {
        self.inner.submit(genomes)
    }

    fn next_results(&mut self) -> Result<Vec<(u64, Evaluation)>, BackendError> {
        let arrived = self.inner.next_results()?;
        // One report per evaluation, as the pool's own progress does: a
        // burst of results still shows the first one (the progress line is
        // rate-limited, so this costs nothing).
        if self.batch > 0 {
            for _ in &arrived {
                self.finished = (self.finished + 1).min(self.batch - 1);
                (self.tell)(self.finished, self.batch);
            }
        }
        Ok(arrived)
    }

    fn stop_requested(&self) -> bool {
        self.inner.stop_requested()
    }

    fn stats(&self) -> BackendStats {
        self.inner.stats()
    }

    fn take_hosts(&mut self) -> Vec<HostUsage> {
        self.inner.take_hosts()
    }
}

fn add_stats(a: BackendStats, b: BackendStats) -> BackendStats {
    BackendStats {
        evaluations: a.evaluations + b.evaluations,
        lost_evaluations: a.lost_evaluations + b.lost_evaluations,
        retried_evaluations: a.retried_evaluations + b.retried_evaluations,
        evaluator_restarts: a.evaluator_restarts + b.evaluator_restarts,
    }
}
