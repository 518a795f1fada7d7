//! `hoap-evo model` (not wired yet).

use super::Context;
use crate::cli::ModelArgs;
use crate::error::Failure;

pub fn run(_args: &ModelArgs, _ctx: Context) -> Result<(), Failure> {
    Err(Failure::Internal(anyhow::anyhow!(
        "`hoap-evo model` is not implemented yet"
    )))
}
