//! `hoap-evo run`: load the configuration (file + flags), build the task and
//! the evaluation backend, run the search into the run directory, report.

use std::path::PathBuf;

use anyhow::anyhow;
use hoap_tasks::TaskSpec;

use super::Context;
use crate::backend::Backend;
use crate::backend::pool::{PoolConfig, ProcessPool, RemoteConfig};
use crate::backend::threads::ThreadsBackend;
use crate::cli::{ListenArgs, RunArgs};
use crate::error::{Failure, ResultExt};
use crate::run::config::{BackendKind, RunConfig};
use crate::run::observer::Outcome;
use crate::run::outputs::Summary;
use crate::run::session::{self, SessionError, SessionOptions, Start};

pub(crate) fn run(args: &RunArgs, ctx: Context) -> Result<(), Failure> {
    crate::interrupt::install_handler();
    let (config, source) = RunConfig::load(args).input()?;
    let task = build_task(&config)?;
    let remote = remote_config(&args.remote, &config)?;
    let dir = args.out.clone().unwrap_or_else(|| default_run_dir(&config));
    let mut backend = make_backend_listening(&config, &task, remote.as_ref())?;
    let options = SessionOptions {
        stop_after: args.stop_after,
        quiet: false,
    };
    let result = session::execute(
        &dir,
        &config,
        &source,
        &task,
        backend.as_mut(),
        Start::Fresh,
        options,
    );
    report(result, ctx)
}

/// The task a configuration names (see `TaskSpec::build`); a base motion
/// that cannot be read or used is the user's input error.
pub(crate) fn build_task(config: &RunConfig) -> Result<TaskSpec, Failure> {
    config.build_task().input()
}

/// The evaluation backend a configuration asks for, holding `task`: the
/// iceoryx2 pool of `evaluators` processes, or as many rayon threads.
pub(crate) fn make_backend(
    config: &RunConfig,
    task: &TaskSpec,
) -> Result<Box<dyn Backend>, Failure> {
    make_backend_listening(config, task, None)
}

/// What `--listen` (and `--token-file`) ask for, checked: a zenoh TCP
/// endpoint of an IP address and port, on loopback unless the config file
/// sets `[remote] auth_dictionary`, with the process pool.
pub(crate) fn remote_config(
    args: &ListenArgs,
    config: &RunConfig,
) -> Result<Option<RemoteConfig>, Failure> {
    let Some(listen) = &args.listen else {
        return Ok(None);
    };
    let bad = |why: String| Failure::Input(anyhow!("--listen {listen}: {why}"));
    let addr: std::net::SocketAddr = listen
        .strip_prefix("tcp/")
        .and_then(|a| a.parse().ok())
        .ok_or_else(|| {
            bad(
                "expected a zenoh TCP endpoint tcp/ADDR:PORT with ADDR an IP address \
                 (tcp/127.0.0.1:7447, tcp/[::1]:7447)"
                    .into(),
            )
        })?;
    if config.backend != BackendKind::Processes {
        return Err(bad(
            "remote evaluators serve the process pool; --backend threads cannot listen".into(),
        ));
    }
    if !addr.ip().is_loopback() && config.remote.auth_dictionary.is_none() {
        return Err(bad(format!(
            "{} is not a loopback address, and listening on the network needs authentication, \
             else anyone who reaches the port can join: set [remote] auth_dictionary = \
             \"FILE\" (zenoh's user:password lines) in the run's config file \
             (TLS is not built into this hoap-evo)",
            addr.ip()
        )));
    }
    if let Some(file) = &args.token_file {
        let dir = file.parent().filter(|p| !p.as_os_str().is_empty());
        if dir.is_some_and(|d| !d.is_dir()) {
            return Err(Failure::Input(anyhow!(
                "--token-file {}: its directory does not exist",
                file.display()
            )));
        }
    }
    Ok(Some(RemoteConfig {
        listen: listen.clone(),
        auth_dictionary: config.remote.auth_dictionary.clone(),
        token_file: args.token_file.clone(),
        await_remote: args.await_remote.map_or(0, usize::from),
    }))
}

/// [`make_backend`], the pool also accepting remote evaluators as `remote` says.
pub(crate) fn make_backend_listening(
    config: &RunConfig,
    task: &TaskSpec,
    remote: Option<&RemoteConfig>,
) -> Result<Box<dyn Backend>, Failure> {
    let workers = config.evaluators.unwrap_or_else(available_cores);
    match config.backend {
        BackendKind::Threads => Ok(Box::new(
            ThreadsBackend::new(task.clone(), workers).internal()?,
        )),
        BackendKind::Processes => {
            if task.gene_count() > hoap_protocol::MAX_GENES {
                return Err(Failure::Input(anyhow!(
                    "task {} has {} genes, more than the {} the process pool's wire carries; \
                     use fewer genes (zdt.genes) or --backend threads",
                    task.name(),
                    task.gene_count(),
                    hoap_protocol::MAX_GENES
                )));
            }
            let pool_config = PoolConfig {
                evaluators: workers,
                ..PoolConfig::default()
            };
            let mut pool = match remote {
                None => ProcessPool::start(task.clone(), pool_config),
                Some(r) => ProcessPool::start_listening(task.clone(), pool_config, r),
            }
            .map_err(|e| Failure::Internal(anyhow!("cannot start the evaluator pool: {e}")))?;
            if let (Some(r), Some(token)) = (remote, pool.remote_token()) {
                // For the operator, like the viewer's URL: how remote evaluators join.
                eprintln!(
                    "hoap-evo: remote evaluators join with: hoap-evaluator --connect {} --token {token}",
                    r.listen
                );
                if r.await_remote > 0 {
                    eprintln!(
                        "hoap-evo: waiting for {} remote evaluator(s) to join",
                        r.await_remote
                    );
                    pool.await_remote(r.await_remote).map_err(|e| match e {
                        crate::backend::PoolError::Interrupted => Failure::Interrupted,
                        e => Failure::Internal(anyhow!("waiting for remote evaluators: {e}")),
                    })?;
                }
            }
            Ok(Box::new(pool))
        }
    }
}

fn available_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// runs/<task>-<algorithm>-<UTC timestamp>.
fn default_run_dir(config: &RunConfig) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    PathBuf::from("runs").join(format!(
        "{}-{}-{}",
        config.task.name(),
        config.algorithm.name(),
        utc_stamp(secs)
    ))
}

/// `YYYYMMDD-HHMMSS` of a Unix time (UTC; Hinnant's civil-from-days).
pub(crate) fn utc_stamp(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// A session's failure as the command line reports it: the user's input
/// (exit 2) or the program's.
pub(crate) fn session_failure(e: SessionError) -> Failure {
    if e.is_input() {
        Failure::Input(e.into())
    } else {
        Failure::Internal(e.into())
    }
}

/// Prints the outcome of a session and sorts its failure.
pub(crate) fn report(
    result: Result<(Outcome, Summary), SessionError>,
    ctx: Context,
) -> Result<(), Failure> {
    let (outcome, summary) = result.map_err(session_failure)?;
    if ctx.json {
        super::print_json(&summary)?;
    } else {
        print_human(&summary);
    }
    match outcome {
        Outcome::Finished => Ok(()),
        Outcome::Stopped => Err(Failure::Interrupted),
    }
}

fn print_human(s: &Summary) {
    let state = if s.finished {
        "finished"
    } else {
        "stopped (resume with `hoap-evo resume`)"
    };
    println!(
        "{} {} {state}: {} generations, {} evaluations in {:.1} s",
        s.task, s.algorithm, s.generations, s.evaluations, s.wall_s
    );
    let best: Vec<String> = s
        .best
        .iter()
        .filter_map(|(k, v)| v.as_f64().map(|v| format!("{k} {v:.4}")))
        .collect();
    if !best.is_empty() {
        println!("best individual: {}", best.join(", "));
    }
    if let Some(h) = s.hypervolume {
        println!("front: {} members, hypervolume {h:.4}", s.front.len());
    }
    if s.lost_evaluations + s.retried_evaluations > 0 {
        println!(
            "lost evaluations {}, retried {}",
            s.lost_evaluations, s.retried_evaluations
        );
    }
    match s.limits {
        Some("none") => println!(
            "joint limits: none (the paper's unlimited planner: plans may ask more speed or \
             torque than HOAP-1's servos give)"
        ),
        Some(name) => {
            println!("joint limits: {name} (plans held to HOAP-1's joint speed and torque)")
        }
        None => {}
    }
    println!("run directory: {}", s.run_dir);
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_stamp_by_hand() {
        assert_eq!(super::utc_stamp(0), "19700101-000000");
        assert_eq!(super::utc_stamp(1_709_210_096), "20240229-123456");
    }
}
