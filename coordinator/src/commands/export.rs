//! `hoap-evo export` (not wired yet).

use super::Context;
use crate::cli::ExportArgs;
use crate::error::Failure;

pub fn run(_args: &ExportArgs, _ctx: Context) -> Result<(), Failure> {
    Err(Failure::Internal(anyhow::anyhow!(
        "`hoap-evo export` is not implemented yet"
    )))
}
