//! One session of a run, fresh or resumed: prepare the run directory, build
//! the problem and the search (or restore them from the checkpoint), drive
//! it with the given backend and the standard observers (checkpoint, run
//! directory, progress), and summarise. The commands `run` and `resume` are
//! thin wrappers around [`execute`].

use std::path::Path;

use hoap_tasks::TaskSpec;

use super::RunError;
use super::checkpoint::{self, CheckpointError};
use super::config::{ConfigError, ConfigSource, RunConfig};
use super::driver::{Control, Identity, Logs, drive};
use super::evaluations::EvaluationLog;
use super::history::HistoryLog;
use super::observer::{Observer, Outcome, RunContext};
use super::outputs::{self, RunDirectory, Summary};
use super::progress::{Plan, Progress};
use super::record::RunRecord;
use crate::backend::Backend;
use crate::search::ProblemError;
use crate::search::{self, Problem};

/// Fresh run or continuation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    Fresh,
    Resume,
}

#[derive(Clone, Copy, Debug, Default)]
pub struct SessionOptions {
    /// Stop once this generation is done (checkpoint written), as Ctrl-C would.
    pub stop_after: Option<usize>,
    /// No progress bar (log lines only).
    pub quiet: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The user's configuration is wrong.
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// The run directory can't be used as asked.
    #[error("{0}")]
    Directory(String),
    /// Another process runs in the directory (or its lock can't be made).
    #[error(transparent)]
    Claim(#[from] super::lock::LockError),
    /// The checkpoint to resume from is refused.
    #[error("{0}")]
    Checkpoint(CheckpointError),
    #[error(transparent)]
    Run(#[from] RunError),
}

impl SessionError {
    /// Whether the user's input is at fault (exit code 2) rather than the program.
    pub fn is_input(&self) -> bool {
        !matches!(self, SessionError::Run(_))
    }
}

/// Runs or resumes the run in `dir` with `backend`.
pub fn execute(
    dir: &Path,
    config: &RunConfig,
    source: &ConfigSource,
    task: &TaskSpec,
    backend: &mut dyn Backend,
    start: Start,
    options: SessionOptions,
) -> Result<(Outcome, Summary), SessionError> {
    let problem = Problem::new(task.describe())?;
    let search_config = config.search();
    search_config
        .validate(&problem)
        .map_err(|e| source.search_error(e))?;
    let identity = Identity {
        config_hash: config.result_hash(),
        task_hash: task.hash(),
    };
    // Held until this function returns: no other run or resume can use `dir` meanwhile.
    let _claim = match start {
        Start::Fresh => {
            create_dir(dir)?;
            super::lock::claim(dir)?
        }
        Start::Resume => {
            if !dir.is_dir() {
                return Err(SessionError::Directory(format!(
                    "{}: no such run directory",
                    dir.display()
                )));
            }
            super::lock::claim(dir)?
        }
    };
    let (mut search, mut record, resumed) = match start {
        Start::Fresh => {
            refuse_used_dir(dir)?;
            outputs::write_config(dir, &config.to_toml())?;
            let search = search::start(search_config, problem.clone(), task.seed_genome())
                .map_err(|e| source.search_error(e))?;
            (search, RunRecord::default(), false)
        }
        // Stopped (Ctrl-C) before its first generation was done: nothing to
        // continue from but the configuration, so start from the beginning.
        Start::Resume
            if !checkpoint::any_written(dir) && dir.join(outputs::CONFIG_FILE).exists() =>
        {
            tracing::info!(
                "{}: no generation was finished before the stop; starting from the beginning",
                dir.display()
            );
            let search = search::start(search_config, problem.clone(), task.seed_genome())
                .map_err(|e| source.search_error(e))?;
            (search, RunRecord::default(), false)
        }
        Start::Resume => {
            let cp = checkpoint::read(dir, identity.config_hash, identity.task_hash)
                .map_err(SessionError::Checkpoint)?;
            let search = search::resume(search_config, problem.clone(), &cp.search)
                .map_err(|e| source.search_error(e))?;
            let done = search.generation().unwrap_or(0);
            if config.generations < done {
                return Err(source
                    .invalid(
                        "generations",
                        format!("the run has {done} generations done; it can only be extended"),
                    )
                    .into());
            }
            // `resume --generations` changed the run's length: config.toml says so.
            if source.flags.contains(&"generations") {
                outputs::write_config(dir, &config.to_toml())?;
            }
            (search, cp.record, true)
        }
    };
    let (mut log, position) = EvaluationLog::open(
        dir,
        task.describe(),
        &problem,
        resumed.then_some(record.evaluations_log),
    )?;
    record.evaluations_log = position;
    let mut history = if resumed {
        let (history, generations) = HistoryLog::resume(dir, record.history_log)
            .map_err(|e| SessionError::Checkpoint(e.into()))?;
        record.restore_history(generations);
        history
    } else {
        let (history, position) =
            HistoryLog::create(dir).map_err(|e| SessionError::Checkpoint(e.into()))?;
        record.history_log = position;
        history
    };
    let ctx = RunContext {
        dir,
        config,
        task,
        problem: &problem,
    };
    let mut files = RunDirectory::default();
    let plan = Plan {
        generations: config.generations,
        done: search.generation(),
        evaluated: search.evaluations(),
        batch: config.islands * config.population,
    };
    let mut progress = Progress::new(plan, options.quiet);
    let mut observers: [&mut dyn Observer; 2] = [&mut files, &mut progress];
    let control = Control {
        identity,
        stop_after: options.stop_after,
    };
    let outcome = drive(
        &ctx,
        control,
        search.as_mut(),
        backend,
        &mut record,
        Logs {
            evaluations: &mut log,
            history: &mut history,
        },
        &mut observers,
    )?;
    Ok((
        outcome,
        outputs::summary(&ctx, search.as_ref(), &record, outcome),
    ))
}

/// Refuses a directory that already holds a run (checked under the claim).
fn refuse_used_dir(dir: &Path) -> Result<(), SessionError> {
    for name in [
        checkpoint::FILE_NAME,
        checkpoint::PREVIOUS_FILE_NAME,
        outputs::CONFIG_FILE,
    ] {
        if dir.join(name).exists() {
            return Err(SessionError::Directory(format!(
                "{} already holds a run ({name}); continue it with `hoap-evo resume {}` or choose another --out",
                dir.display(),
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Creates the run directory `dir` if needed.
fn create_dir(dir: &Path) -> Result<(), SessionError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        SessionError::Directory(format!(
            "{}: cannot create the run directory: {e}",
            dir.display()
        ))
    })
}

/// Reads the configuration a run directory was run with (its paths
/// resolved against the run directory, as any configuration file's, but see
/// [`RunConfig::resolve_run_paths`] for run directories of older versions;
/// a config.toml without `[limits]` was run unlimited, and is read so: see
/// `RunConfig::read_legacy_limits`).
pub fn read_run_config(dir: &Path) -> Result<(RunConfig, ConfigSource), ConfigError> {
    let path = dir.join(outputs::CONFIG_FILE);
    let text = super::config::read_bounded(&path)?;
    let mut config = RunConfig::parse(&text, &path)?;
    config.read_legacy_limits(&text, &path);
    let source = ConfigSource {
        file: Some(path),
        text,
        flags: Vec::new(),
    };
    config.resolve_run_paths(&source)?;
    config.validate(&source)?;
    Ok((config, source))
}
