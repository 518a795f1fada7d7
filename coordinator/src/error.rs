//! How a command fails: bad input (exit code 2), an internal error (1) or an
//! interruption (130). Libraries keep their own typed errors; commands sort
//! them into these kinds.

use std::fmt;

/// A failed command, sorted by whose fault it is.
#[derive(Debug)]
pub enum Failure {
    /// The user's input (file, flag, genome) is wrong; the message names it.
    Input(anyhow::Error),
    /// Something broke that is not the user's fault.
    Internal(anyhow::Error),
    /// Stopped by Ctrl-C or SIGTERM after saving what there was to save.
    Interrupted,
}

impl Failure {
    pub fn exit_code(&self) -> i32 {
        match self {
            Failure::Input(_) => 2,
            Failure::Internal(_) => 1,
            Failure::Interrupted => 130,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Input(e) | Failure::Internal(e) => write!(f, "{e:#}"),
            Failure::Interrupted => write!(f, "interrupted"),
        }
    }
}

/// Sorting `Result`s into failure kinds at the command boundary.
pub(crate) trait ResultExt<T> {
    /// The error is the user's input's fault.
    fn input(self) -> Result<T, Failure>;
    /// The error is an internal one.
    fn internal(self) -> Result<T, Failure>;
}

impl<T, E: Into<anyhow::Error>> ResultExt<T> for Result<T, E> {
    fn input(self) -> Result<T, Failure> {
        self.map_err(|e| Failure::Input(e.into()))
    }
    fn internal(self) -> Result<T, Failure> {
        self.map_err(|e| Failure::Internal(e.into()))
    }
}
