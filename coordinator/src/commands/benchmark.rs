//! `hoap-evo benchmark`: every algorithm with every seed, one run after
//! another on the evaluation backend, into `OUT/<algorithm>-s<seed>`, then
//! `compare` into `OUT/report`. A run directory that already holds the same
//! run (the same configuration) is continued from its checkpoint, or, if
//! finished, reused as it is: an interrupted benchmark is started again with
//! the same command. A directory holding another run is refused.

use std::path::{Path, PathBuf};

use anyhow::anyhow;

use super::run::{build_task, make_backend, session_failure};
use super::{Context, print_json, writable_dir};
use crate::cli::{BenchmarkArgs, RunArgs};
use crate::error::{Failure, ResultExt};
use crate::run::config::{ConfigSource, RunConfig};
use crate::run::observer::Outcome;
use crate::run::session::{self, SessionOptions, Start};

pub(crate) fn run(args: &BenchmarkArgs, ctx: Context) -> Result<(), Failure> {
    crate::interrupt::install_handler();
    if args.seeds == 0 {
        return Err(Failure::Input(anyhow!("--seeds 0: give at least one seed")));
    }
    let mut algorithms = args.algorithms.clone();
    algorithms.dedup();
    writable_dir(&args.out, "--out")?;
    // Every configuration is checked before the first run starts.
    let mut plan: Vec<(RunConfig, ConfigSource, PathBuf)> = Vec::new();
    for &algorithm in &algorithms {
        for seed in 1..=args.seeds {
            let run_args = RunArgs {
                config: args.config.clone(),
                task: args.task,
                algorithm: Some(algorithm),
                islands: args.islands,
                population: args.population,
                generations: args.generations,
                evaluators: args.evaluators,
                backend: args.backend,
                seed: Some(seed),
                out: None,
                remote: crate::cli::ListenArgs {
                    listen: None,
                    await_remote: None,
                    token_file: None,
                },
                stop_after: None,
            };
            let (config, source) = RunConfig::load(&run_args).input()?;
            let dir = args
                .out
                .join(format!("{}-s{seed}", config.algorithm.name()));
            plan.push((config, source, dir));
        }
    }
    if let (Some(budget), Some((config, _, _))) = (args.comparison.budget, plan.first()) {
        // Checked before the runs: a run makes at most this many evaluations.
        let most = config.islands * config.population * (config.generations + 1);
        if budget as usize > most {
            return Err(Failure::Input(anyhow!(
                "--budget {budget}: a run of {} islands of {} for {} generations makes at \
                 most {most} evaluations",
                config.islands,
                config.population,
                config.generations
            )));
        }
    }
    let total = plan.len();
    let mut dirs = Vec::new();
    for (i, (config, source, dir)) in plan.iter().enumerate() {
        let start = start_of(dir, config)?;
        if start == Start::Resume && is_finished(dir, config) {
            tracing::info!(
                "run {}/{total}: {} seed {} -> {} (finished before: reused)",
                i + 1,
                config.algorithm.name(),
                config.seed,
                dir.display()
            );
            dirs.push(dir.clone());
            continue;
        }
        tracing::info!(
            "run {}/{total}: {} seed {} -> {} ({})",
            i + 1,
            config.algorithm.name(),
            config.seed,
            dir.display(),
            match start {
                Start::Fresh => "new",
                Start::Resume => "continued",
            }
        );
        let task = build_task(config)?;
        let mut backend = make_backend(config, &task)?;
        let (outcome, summary) = session::execute(
            dir,
            config,
            source,
            &task,
            backend.as_mut(),
            start,
            SessionOptions::default(),
        )
        .map_err(session_failure)?;
        if outcome == Outcome::Stopped {
            tracing::info!(
                "benchmark stopped in {}; the same command continues it",
                dir.display()
            );
            return Err(Failure::Interrupted);
        }
        tracing::info!(
            "run {}/{total} finished: {} evaluations in {:.0} s",
            i + 1,
            summary.evaluations,
            summary.wall_s
        );
        dirs.push(dir.clone());
    }
    let report_dir = args.out.join("report");
    writable_dir(&report_dir, "--out")?;
    let written = super::compare::compare(&dirs, &report_dir, &args.comparison)?;
    if ctx.json {
        return print_json(&written);
    }
    super::compare::print_human(&written);
    Ok(())
}

/// Whether the run in `dir` (of `config`) is finished: its front.json
/// records the configured generations. The comparison reads only its
/// config.toml and evaluations.csv, so a finished run is reused as it is.
fn is_finished(dir: &Path, config: &RunConfig) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("front.json")) else {
        return false;
    };
    serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|front| front["generations"].as_u64())
        == Some(config.generations as u64)
}

/// Fresh for a new directory; a continuation for one that holds this run;
/// refused for one that holds another.
fn start_of(dir: &Path, config: &RunConfig) -> Result<Start, Failure> {
    if !dir.join("config.toml").exists() {
        return Ok(Start::Fresh);
    }
    let (held, _) = session::read_run_config(dir).input()?;
    if held.result_hash() != config.result_hash() {
        return Err(Failure::Input(anyhow!(
            "{} holds a run of another configuration (see its config.toml); \
             choose another --out or remove it",
            dir.display()
        )));
    }
    Ok(Start::Resume)
}
