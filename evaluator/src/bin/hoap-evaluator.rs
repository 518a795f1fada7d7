//! hoap-evaluator: the worker process of an evaluation pool. Started by
//! `hoap-evo`; not meant to be run by hand. Parses its arguments and runs
//! `hoap_evaluator::run`. Exit codes: 0 after the coordinator went
//! away or SIGINT/SIGTERM, 2 for bad arguments or a bad task file, 1 when the
//! run's services could not be joined.
//!
//! The `--fault-*` flags are hidden fault-injection knobs for the pool's tests.

use std::path::PathBuf;

use clap::Parser;
use hoap_evaluator::{FaultKind, Faults, WorkerArgs};

#[derive(Parser, Debug)]
#[command(
    name = "hoap-evaluator",
    about = "Evaluator process of a hoap-evo run (started by hoap-evo)"
)]
struct Cli {
    /// Id of the run to join (letters and digits).
    #[arg(long)]
    run_id: String,
    /// This evaluator's id within the run.
    #[arg(long)]
    evaluator_id: u32,
    /// The run's task file.
    #[arg(long)]
    task: PathBuf,
    /// iceoryx2's root directory for the run.
    #[arg(long)]
    iceoryx2_root: PathBuf,
    /// Fault injection: misbehave once per run (hang, bad-job-id, bad-status, bad-hash).
    #[arg(long, hide = true, requires = "fault_marker")]
    fault_once: Option<FaultKind>,
    /// Fault injection: the marker file that makes `--fault-once` happen once.
    #[arg(long, hide = true)]
    fault_marker: Option<PathBuf>,
    /// Fault injection: abort on every job whose first gene equals this value.
    #[arg(long, hide = true)]
    fault_poison_gene: Option<f64>,
    /// Fault injection: announce this wire version.
    #[arg(long, hide = true)]
    fault_wire_version: Option<u32>,
}

fn main() {
    let cli = Cli::parse();
    init_logging();
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let args = WorkerArgs {
        run_id: cli.run_id,
        evaluator_id: cli.evaluator_id,
        task_file: cli.task,
        iceoryx2_root: cli.iceoryx2_root,
        faults: Faults {
            once: cli.fault_once.zip(cli.fault_marker),
            poison_gene: cli.fault_poison_gene,
            wire_version: cli.fault_wire_version,
        },
    };
    match hoap_evaluator::run(&args) {
        Ok(_) => {}
        Err(e) => {
            eprintln!("hoap-evaluator {}: error: {e}", args.evaluator_id);
            std::process::exit(if e.is_input() { 2 } else { 1 });
        }
    }
}

fn init_logging() {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| EnvFilter::new("warn,hoap_evaluator=info,iceoryx2=error"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}
