//! The per-job timeout: how long an evaluator may hold work without
//! answering before it is declared hung. Several times the median evaluation
//! time seen so far, never under a floor; a fixed value if configured.
//!
//! The floor is generous (30 s) because the times are wall-clock: on a loaded
//! machine (more runnable processes than cores) a kick evaluation of ~1 s of
//! CPU takes several seconds, and cheap lethal evaluations pull the median
//! down, so a tight floor declares busy evaluators hung and, after
//! `max_tries`, loses their jobs.

use std::time::Duration;

/// How the per-job timeout is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeoutPolicy {
    /// A fixed timeout, overriding the rest.
    pub fixed: Option<Duration>,
    /// Timeout = `factor` x the median evaluation time...
    pub factor: f64,
    /// ...but never less than this.
    pub floor: Duration,
    /// Before any evaluation has finished.
    pub initial: Duration,
}

impl Default for TimeoutPolicy {
    fn default() -> Self {
        TimeoutPolicy {
            fixed: None,
            factor: 10.0,
            floor: Duration::from_secs(30),
            initial: Duration::from_secs(60),
        }
    }
}

/// The evaluation times seen (a bounded window) and the timeout they imply.
#[derive(Debug, Clone)]
pub(crate) struct JobTimeout {
    policy: TimeoutPolicy,
    window: Vec<f64>,
    next: usize,
    current: Duration,
}

/// Evaluation times kept for the median.
const WINDOW: usize = 255;

impl JobTimeout {
    pub(crate) fn new(policy: TimeoutPolicy) -> Self {
        JobTimeout {
            policy,
            window: Vec::with_capacity(WINDOW),
            next: 0,
            current: policy.fixed.unwrap_or(policy.initial),
        }
    }

    /// Records one evaluation time [s].
    pub(crate) fn record(&mut self, seconds: f64) {
        if !seconds.is_finite() || seconds < 0.0 {
            return;
        }
        if self.window.len() < WINDOW {
            self.window.push(seconds);
        } else {
            self.window[self.next] = seconds;
        }
        self.next = (self.next + 1) % WINDOW;
        // Recomputed on the first samples and then every 16th: cheap and current enough.
        if self.window.len() <= 16 || self.next.is_multiple_of(16) {
            self.update();
        }
    }

    fn update(&mut self) {
        if let Some(fixed) = self.policy.fixed {
            self.current = fixed;
            return;
        }
        let mut sorted = self.window.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        let scaled = Duration::from_secs_f64((median * self.policy.factor).min(1e6));
        self.current = scaled.max(self.policy.floor);
    }

    /// The timeout now.
    pub(crate) fn current(&self) -> Duration {
        self.current
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timeout_follows_the_median_above_its_floor() {
        let policy = TimeoutPolicy {
            fixed: None,
            factor: 10.0,
            floor: Duration::from_secs(1),
            initial: Duration::from_secs(60),
        };
        let mut t = JobTimeout::new(policy);
        assert_eq!(t.current(), Duration::from_secs(60));
        for _ in 0..5 {
            t.record(0.001);
        }
        assert_eq!(t.current(), Duration::from_secs(1));
        for _ in 0..10 {
            t.record(0.5);
        }
        assert_eq!(t.current(), Duration::from_secs(5));
        let mut fixed = JobTimeout::new(TimeoutPolicy {
            fixed: Some(Duration::from_millis(7)),
            ..policy
        });
        fixed.record(100.0);
        assert_eq!(fixed.current(), Duration::from_millis(7));
    }

    #[test]
    fn default_timeout_spares_a_slow_kick_among_fast_lethal_ones() {
        // Mostly cheap lethal evaluations, a few real kicks: on a loaded
        // 2-core machine the next kick can take several seconds of wall time.
        let mut t = JobTimeout::new(TimeoutPolicy::default());
        for s in [0.02, 0.01, 0.03, 1.2, 0.02, 0.9, 0.01] {
            t.record(s);
        }
        assert!(t.current() >= Duration::from_secs(20), "{:?}", t.current());
    }
}
