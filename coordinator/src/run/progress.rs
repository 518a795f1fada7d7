//! Progress of a run, advanced by every finished evaluation: an indicatif bar
//! on stderr when it is a terminal (evaluations done of those expected, the
//! generation and how far its batch is, evaluations per second, the best so
//! far of the whole run — the task's first headline, else the best fitness,
//! else the archive's hypervolume — and the time left), tracing lines
//! otherwise (at most one every [`LOG_INTERVAL`], and the last generation).
//!
//! The evaluations expected are those done plus the remaining generations at
//! the size of the last batch (before the first: islands × population each),
//! so the bar's length is exact for algorithms that breed a fixed number of
//! offspring and corrects itself after the first generation otherwise.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use super::RunError;
use super::observer::{Observer, Outcome, RunContext};
use super::record::RunRecord;
use crate::backend::LOCAL_HOST;
use crate::search::{GenerationReport, Search};

/// Least time between two progress log lines without a terminal.
pub(crate) const LOG_INTERVAL: Duration = Duration::from_secs(5);

/// Least time between two redraws of the bar within a batch (fast tasks
/// finish thousands of evaluations a second).
const DRAW_INTERVAL: Duration = Duration::from_millis(100);

/// Where a session starts and how big its batches are expected to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Plan {
    /// Generations configured.
    pub generations: usize,
    /// Generations done before this session (None: not even the initial one).
    pub done: Option<usize>,
    /// Evaluations done before this session.
    pub evaluated: u64,
    /// The expected size of a batch (islands × population).
    pub batch: usize,
}

impl Plan {
    /// Generations still to evaluate, the initial population counted as one.
    fn batches_left(&self) -> u64 {
        match self.done {
            None => self.generations as u64 + 1,
            Some(g) => self.generations.saturating_sub(g) as u64,
        }
    }

    /// Evaluations expected in the whole run.
    fn expected(&self) -> u64 {
        self.evaluated + self.batches_left() * self.batch as u64
    }

    /// The generation being evaluated now (0 is the initial population).
    fn current(&self) -> usize {
        self.done.map_or(0, |g| g + 1)
    }
}

pub(crate) struct Progress {
    bar: Option<ProgressBar>,
    last_log: Option<Instant>,
    last_draw: Option<Instant>,
    plan: Plan,
}

impl Progress {
    /// A bar if stderr is a terminal and `quiet` is false, log lines otherwise.
    pub(crate) fn new(plan: Plan, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(plan.expected());
            bar.set_style(
                ProgressStyle::with_template(
                    "{prefix} [{bar:30}] {pos}/{len} evaluations, {msg} eta {eta}",
                )
                .expect("a valid template")
                .progress_chars("=> "),
            );
            bar.set_position(plan.evaluated);
            bar
        });
        Progress {
            bar,
            last_log: None,
            last_draw: None,
            plan,
        }
    }

    /// Whether a log line may be written now.
    fn log_due(&self) -> bool {
        self.last_log.is_none_or(|t| t.elapsed() >= LOG_INTERVAL)
    }
}

/// The best so far of the whole run, as `record` holds it: the task's first
/// headline, else the best scalar fitness, else the archive's hypervolume.
fn best_so_far(ctx: &RunContext, record: &RunRecord) -> String {
    if let Some(h) = ctx.problem.headlines.first() {
        let v = record
            .rows
            .iter()
            .filter_map(|r| r.headlines.first().copied().flatten())
            .reduce(|a, b| h.better.pick(a, b));
        v.map_or(format!("best {} -", h.label), |v| {
            format!("best {} {v:.3}", h.label)
        })
    } else if ctx.problem.has_scalar_fitness() {
        let f = record
            .rows
            .iter()
            .filter_map(|r| r.best_fitness)
            .reduce(f64::max);
        f.map_or("best fitness -".to_string(), |f| {
            format!("best fitness {f:.4}")
        })
    } else {
        record
            .archive_hypervolume
            .iter()
            .flatten()
            .last()
            .map_or("hv -".to_string(), |h| format!("hv {h:.4}"))
    }
}

/// Each host's evaluators in service and evaluations per second in the last
/// batch (`local 2 evaluators 1.6/s, node7 4 evaluators 3.1/s`; only the
/// count, `2 evaluators`, when all are local), or nothing before the first
/// batch and for a backend that does not say.
fn hosts(record: &RunRecord) -> String {
    let Some(hosts) = record.hosts.last() else {
        return String::new();
    };
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    if let [only] = &hosts[..]
        && only.host == LOCAL_HOST
    {
        return format!("{} evaluator{}", only.connected, plural(only.connected));
    }
    hosts
        .iter()
        .map(|h| {
            format!(
                "{} {} evaluator{} {:.1}/s",
                h.host,
                h.connected,
                plural(h.connected),
                h.evaluations_per_s
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The generation, how far its batch is, the rate, each host's part and the best so far.
fn message(ctx: &RunContext, record: &RunRecord, generation: usize, batch: String) -> String {
    let rate = record.rows.last().map_or(0.0, |r| r.evaluations_per_s);
    let hosts = hosts(record);
    let hosts = if hosts.is_empty() {
        hosts
    } else {
        format!(" ({hosts})")
    };
    format!(
        "gen {generation}/{} {batch}, {rate:.1} evals/s{hosts}, {}",
        ctx.config.generations,
        best_so_far(ctx, record)
    )
}

impl Observer for Progress {
    fn on_evaluations(
        &mut self,
        ctx: &RunContext,
        record: &RunRecord,
        finished: usize,
        batch: usize,
    ) {
        let draw_due = self.last_draw.is_none_or(|t| t.elapsed() >= DRAW_INTERVAL);
        let due = if self.bar.is_some() {
            draw_due || finished == batch
        } else {
            self.log_due()
        };
        if !due {
            return;
        }
        self.last_draw = Some(Instant::now());
        let line = message(
            ctx,
            record,
            self.plan.current(),
            format!("{finished}/{batch}"),
        );
        let position = self.plan.evaluated + finished as u64;
        if let Some(bar) = &self.bar {
            bar.set_prefix(format!(
                "{} {}",
                ctx.problem.task,
                ctx.config.algorithm.name()
            ));
            bar.set_position(position);
            bar.set_message(line);
        } else {
            tracing::info!("{position} evaluations: {line}");
            self.last_log = Some(Instant::now());
        }
    }

    fn on_generation(
        &mut self,
        ctx: &RunContext,
        _search: &dyn Search,
        report: &GenerationReport,
        record: &RunRecord,
    ) -> Result<(), RunError> {
        self.plan.done = Some(report.generation);
        self.plan.evaluated = report.evaluations;
        self.plan.batch = report.batch;
        let line = message(ctx, record, report.generation, "done".to_string());
        if let Some(bar) = &self.bar {
            bar.set_length(self.plan.expected());
            bar.set_position(report.evaluations);
            bar.set_message(line);
        } else {
            let last = report.generation >= ctx.config.generations;
            if last || self.log_due() {
                tracing::info!("{} evaluations: {line}", report.evaluations);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::record::HostRow;

    #[test]
    fn the_hosts_part_names_each_host_its_evaluators_and_rate() {
        let mut record = RunRecord::default();
        assert_eq!(hosts(&record), "");
        let row = |host: &str, connected, evaluations_per_s| HostRow {
            host: host.into(),
            connected,
            used: connected,
            evaluations: 10,
            evaluations_per_s,
        };
        record.hosts.push(vec![row("local", 2, 1.55)]);
        assert_eq!(hosts(&record), "2 evaluators");
        record
            .hosts
            .push(vec![row("local", 2, 1.55), row("node7", 1, 0.8)]);
        assert_eq!(
            hosts(&record),
            "local 2 evaluators 1.6/s, node7 1 evaluator 0.8/s"
        );
    }

    #[test]
    fn the_plan_expects_every_remaining_batch() {
        let fresh = Plan {
            generations: 8,
            done: None,
            evaluated: 0,
            batch: 16,
        };
        assert_eq!(fresh.expected(), 144);
        assert_eq!(fresh.current(), 0);
        let resumed = Plan {
            done: Some(3),
            evaluated: 16 + 3 * 15,
            batch: 15,
            ..fresh
        };
        assert_eq!(resumed.expected(), 16 + 8 * 15);
        assert_eq!(resumed.current(), 4);
        let finished = Plan {
            done: Some(8),
            ..resumed
        };
        assert_eq!(finished.expected(), finished.evaluated);
    }
}
