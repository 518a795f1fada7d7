//! `hoap-evo resume` (not wired yet).

use super::Context;
use crate::cli::ResumeArgs;
use crate::error::Failure;

pub fn run(_args: &ResumeArgs, _ctx: Context) -> Result<(), Failure> {
    Err(Failure::Internal(anyhow::anyhow!(
        "`hoap-evo resume` is not implemented yet"
    )))
}
