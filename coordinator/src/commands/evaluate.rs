//! `hoap-evo evaluate` (not wired yet).

use super::Context;
use crate::cli::EvaluateArgs;
use crate::error::Failure;

pub fn run(_args: &EvaluateArgs, _ctx: Context) -> Result<(), Failure> {
    Err(Failure::Internal(anyhow::anyhow!(
        "`hoap-evo evaluate` is not implemented yet"
    )))
}
