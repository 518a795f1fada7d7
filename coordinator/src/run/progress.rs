//! Progress of a run: an indicatif bar on stderr when it is a terminal
//! (generation, evaluations per second, the task's first headline, the best
//! fitness or the front's hypervolume,
//! time left), tracing lines otherwise (at most one every few seconds, and
//! the last generation).

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use super::RunError;
use super::observer::{Observer, Outcome, RunContext};
use super::record::RunRecord;
use crate::search::{GenerationReport, Search};

/// Least time between two progress log lines without a terminal.
pub(crate) const LOG_INTERVAL: Duration = Duration::from_secs(5);

pub(crate) struct Progress {
    bar: Option<ProgressBar>,
    last_log: Option<Instant>,
}

impl Progress {
    /// A bar if stderr is a terminal and `quiet` is false, log lines otherwise.
    pub(crate) fn new(generations: usize, done: Option<usize>, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(generations as u64);
            bar.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] gen {pos}/{len} {msg} eta {eta}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            bar.set_position(done.unwrap_or(0) as u64);
            bar
        });
        Progress {
            bar,
            last_log: None,
        }
    }
}

fn headline(ctx: &RunContext, report: &GenerationReport, record: &RunRecord) -> String {
    let rate = record.rows.last().map_or(0.0, |r| r.evaluations_per_s);
    let islands = &report.islands;
    let best = if let Some(h) = ctx.problem.headlines.first() {
        let v = islands
            .iter()
            .filter_map(|s| s.headlines.first().copied().flatten())
            .reduce(|a, b| h.better.pick(a, b));
        v.map_or(format!("{} -", h.column), |v| {
            format!("{} {v:.3}", h.column)
        })
    } else if ctx.problem.has_scalar_fitness() {
        let f = islands
            .iter()
            .filter_map(|s| s.best_fitness)
            .reduce(f64::max);
        f.map_or("best fitness -".to_string(), |f| {
            format!("best fitness {f:.4}")
        })
    } else {
        report
            .archive_hypervolume
            .map_or(String::new(), |h| format!("hv {h:.4}"))
    };
    format!("{rate:.1} evals/s, {best}")
}

impl Observer for Progress {
    fn on_generation(
        &mut self,
        ctx: &RunContext,
        _search: &dyn Search,
        report: &GenerationReport,
        record: &RunRecord,
    ) -> Result<(), RunError> {
        let line = headline(ctx, report, record);
        if let Some(bar) = &self.bar {
            bar.set_prefix(format!(
                "{} {}",
                ctx.problem.task,
                ctx.config.algorithm.name()
            ));
            bar.set_position(report.generation as u64);
            bar.set_message(line);
        } else {
            let last = report.generation >= ctx.config.generations;
            if last || self.last_log.is_none_or(|t| t.elapsed() >= LOG_INTERVAL) {
                tracing::info!(
                    "generation {}/{}: {} evaluations, {line}",
                    report.generation,
                    ctx.config.generations,
                    report.evaluations
                );
                self.last_log = Some(Instant::now());
            }
        }
        Ok(())
    }

    fn on_finish(
        &mut self,
        _: &RunContext,
        search: &dyn Search,
        _: &RunRecord,
        outcome: Outcome,
    ) -> Result<(), RunError> {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        if outcome == Outcome::Stopped {
            match search.generation() {
                Some(g) => tracing::info!("stopped after generation {g}; checkpoint written"),
                None => tracing::info!("stopped before the first generation"),
            }
        }
        Ok(())
    }
}
