//! `hoap-evo run` (not wired yet).

use super::Context;
use crate::cli::RunArgs;
use crate::error::Failure;

pub fn run(_args: &RunArgs, _ctx: Context) -> Result<(), Failure> {
    Err(Failure::Internal(anyhow::anyhow!(
        "`hoap-evo run` is not implemented yet"
    )))
}
