//! `hoap-evo resume DIR`: continue a stopped run from its checkpoint with the
//! configuration it was started with (DIR/config.toml), to its configured end;
//! with `--listen`, remote evaluators join it as they would a `run`.

use super::Context;
use super::run::{build_task, make_backend_listening, remote_config, report};
use crate::cli::ResumeArgs;
use crate::error::{Failure, ResultExt};
use crate::run::session::{self, SessionOptions, Start};

pub(crate) fn run(args: &ResumeArgs, ctx: Context) -> Result<(), Failure> {
    crate::interrupt::install_handler();
    let (mut config, mut source) = session::read_run_config(&args.dir).input()?;
    if let Some(g) = args.generations {
        config.generations = g;
        source.flags.push("generations");
        config.validate(&source).input()?;
    }
    let task = build_task(&config)?;
    let remote = remote_config(&args.remote, &config)?;
    let mut backend = make_backend_listening(&config, &task, remote.as_ref())?;
    let options = SessionOptions {
        stop_after: None,
        quiet: false,
    };
    let result = session::execute(
        &args.dir,
        &config,
        &source,
        &task,
        backend.as_mut(),
        Start::Resume,
        options,
    );
    report(result, ctx)
}
