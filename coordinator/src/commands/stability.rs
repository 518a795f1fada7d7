//! `hoap-evo stability` (not wired yet).

use super::Context;
use crate::cli::StabilityArgs;
use crate::error::Failure;

pub fn run(_args: &StabilityArgs, _ctx: Context) -> Result<(), Failure> {
    Err(Failure::Internal(anyhow::anyhow!(
        "`hoap-evo stability` is not implemented yet"
    )))
}
