//! A stop request as the search's long computations see it: ranking,
//! fitness sharing and non-dominated sorting are O(N log N) to O(N^2) in the
//! population and take seconds at N = 100,000, so they ask [`Stop`] between
//! units of work (an individual, or a block of them) and give up with
//! [`Interrupted`]. Asking never changes what is computed or in what order
//! (the sums and fronts are bitwise those of a run that is not asked).
//! Where the request comes from is the caller's: the run's backend
//! ([`Backend::stop_requested`](crate::Backend::stop_requested)), which the
//! coordinator answers from its Ctrl-C / SIGTERM flag.

use crate::backend::BackendError;

/// How a long computation learns that it should stop.
#[derive(Clone, Copy)]
pub struct Stop<'a>(&'a dyn Fn() -> bool);

/// A long computation gave up because a stop was requested.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Interrupted;

impl From<Interrupted> for BackendError {
    fn from(_: Interrupted) -> Self {
        BackendError::Interrupted
    }
}

fn never() -> bool {
    false
}

impl<'a> Stop<'a> {
    /// Stops when `requested()` says so.
    pub fn new(requested: &'a dyn Fn() -> bool) -> Self {
        Stop(requested)
    }

    /// Never stops.
    pub fn never() -> Stop<'static> {
        Stop(&never)
    }

    /// `Err(Interrupted)` once a stop is requested.
    pub fn check(self) -> Result<(), Interrupted> {
        if (self.0)() { Err(Interrupted) } else { Ok(()) }
    }

    /// [`Stop::check`] on every `every`-th of the counts `i` (for loops
    /// whose units of work are too small to ask each time).
    pub(crate) fn every(self, i: usize, every: usize) -> Result<(), Interrupted> {
        if i.is_multiple_of(every) {
            self.check()
        } else {
            Ok(())
        }
    }
}

impl std::fmt::Debug for Stop<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Stop")
    }
}
