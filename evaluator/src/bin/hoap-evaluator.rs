//! hoap-evaluator: an evaluator of hoap-evo runs, in one of two modes.
//!
//! - Local (started by `hoap-evo`, not meant to be run by hand): `--run-id
//!   --evaluator-id --task --iceoryx2-root`, one evaluator over iceoryx2.
//! - Remote (run by hand on any host): `--connect tcp/HOST:PORT --token T`
//!   (or `--token-file F`) `[--workers N]` joins the run listening there over
//!   zenoh with N slots (default: this host's cores).
//!
//! Exit codes: 0 after the coordinator went away (the run ended) or
//! SIGINT/SIGTERM, 2 for bad arguments, a bad task file or a run that
//! refused this evaluator (wrong token, wire version or task), 1 when the
//! run could not be joined or used.
//!
//! The `--fault-*` flags are hidden fault-injection knobs for the pool's tests.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Parser;
use hoap_evaluator::{FaultKind, Faults, RemoteArgs, WorkerArgs};
use hoap_protocol::net::Token;

/// Longest token file read [bytes].
const MAX_TOKEN_FILE: u64 = 4096;

#[derive(Parser, Debug)]
#[command(
    name = "hoap-evaluator",
    about = "Evaluator of a hoap-evo run: started by hoap-evo (local), or joining a run over the network (--connect)"
)]
struct Cli {
    /// Id of the run to join (letters and digits).
    #[arg(long, required_unless_present = "connect")]
    run_id: Option<String>,
    /// This evaluator's id within the run.
    #[arg(long, required_unless_present = "connect")]
    evaluator_id: Option<u32>,
    /// The run's task file.
    #[arg(long, required_unless_present = "connect")]
    task: Option<PathBuf>,
    /// iceoryx2's root directory for the run.
    #[arg(long, required_unless_present = "connect")]
    iceoryx2_root: Option<PathBuf>,
    /// Join the run listening at this zenoh endpoint (tcp/HOST:PORT).
    #[arg(
        long,
        value_name = "ENDPOINT",
        conflicts_with_all = ["run_id", "evaluator_id", "task", "iceoryx2_root"]
    )]
    connect: Option<String>,
    /// The run's token (as `hoap-evo run --listen` prints it).
    #[arg(long, requires = "connect", conflicts_with = "token_file")]
    token: Option<String>,
    /// A file holding the run's token.
    #[arg(long, value_name = "FILE", requires = "connect")]
    token_file: Option<PathBuf>,
    /// Evaluations at once [default: this host's cores].
    #[arg(long, value_name = "N", requires = "connect", value_parser = clap::value_parser!(u16).range(1..=256))]
    workers: Option<u16>,
    /// zenoh user name, if the run requires authentication.
    #[arg(long, requires_all = ["connect", "password_file"])]
    user: Option<String>,
    /// A file holding the zenoh password of --user.
    #[arg(long, value_name = "FILE", requires = "user")]
    password_file: Option<PathBuf>,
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
    /// Fault injection: announce this task hash (hexadecimal) when joining a run.
    #[arg(long, hide = true, value_parser = parse_hex_u64)]
    fault_task_hash: Option<u64>,
    /// Fault injection: sleep this many milliseconds before every evaluation (a slow host).
    #[arg(long, hide = true)]
    fault_slow_ms: Option<u64>,
}

fn parse_hex_u64(s: &str) -> Result<u64, String> {
    u64::from_str_radix(s, 16).map_err(|e| format!("not a hexadecimal u64: {e}"))
}

fn main() {
    let cli = Cli::parse();
    init_logging();
    let faults = Faults {
        once: cli.fault_once.zip(cli.fault_marker.clone()),
        poison_gene: cli.fault_poison_gene,
        wire_version: cli.fault_wire_version,
        task_hash: cli.fault_task_hash,
        slow: cli.fault_slow_ms.map(std::time::Duration::from_millis),
    };
    match cli.connect.clone() {
        Some(connect) => remote(&cli, connect, faults),
        None => local(cli, faults),
    }
}

fn local(cli: Cli, faults: Faults) {
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let args = WorkerArgs {
        run_id: cli.run_id.expect("required by clap"),
        evaluator_id: cli.evaluator_id.expect("required by clap"),
        task_file: cli.task.expect("required by clap"),
        iceoryx2_root: cli.iceoryx2_root.expect("required by clap"),
        faults,
    };
    if let Err(e) = hoap_evaluator::run(&args) {
        eprintln!("hoap-evaluator {}: error: {e}", args.evaluator_id);
        std::process::exit(if e.is_input() { 2 } else { 1 });
    }
}

/// Reads a small secret file (a token or a password), without its trailing newline.
fn read_secret(path: &std::path::Path, what: &str) -> Result<String, String> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_TOKEN_FILE).read_to_string(&mut text))
        .map_err(|e| format!("cannot read the {what} file {}: {e}", path.display()))?;
    Ok(text.trim_end_matches(['\n', '\r']).to_string())
}

fn input_error(message: String) -> ! {
    eprintln!("hoap-evaluator: error: {message}");
    std::process::exit(2);
}

fn remote(cli: &Cli, connect: String, faults: Faults) {
    let token_text = match (&cli.token, &cli.token_file) {
        (Some(t), _) => t.clone(),
        (None, Some(f)) => read_secret(f, "token").unwrap_or_else(|e| input_error(e)),
        (None, None) => input_error("--connect needs --token or --token-file".into()),
    };
    let token = Token::parse(&token_text).unwrap_or_else(|e| input_error(e.to_string()));
    if !connect.starts_with("tcp/") {
        input_error(format!(
            "--connect {connect:?}: expected a zenoh TCP endpoint, tcp/HOST:PORT"
        ));
    }
    let auth = match (&cli.user, &cli.password_file) {
        (Some(user), Some(file)) => Some((
            user.clone(),
            read_secret(file, "password").unwrap_or_else(|e| input_error(e)),
        )),
        _ => None,
    };
    let workers = cli.workers.map(usize::from).unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)) {
        eprintln!("hoap-evaluator: error: cannot install the signal handler: {e}");
        std::process::exit(1);
    }
    let args = RemoteArgs {
        connect,
        token,
        workers,
        auth,
        faults,
    };
    if let Err(e) = hoap_evaluator::serve(&args, stop) {
        eprintln!("hoap-evaluator: error: {e}");
        std::process::exit(if e.is_input() { 2 } else { 1 });
    }
}

fn init_logging() {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| EnvFilter::new("warn,hoap_evaluator=info,iceoryx2=error,zenoh=warn"));
    use std::io::IsTerminal;
    // Colours only on a terminal (a remote evaluator's log is often a file), as hoap-evo does.
    let ansi = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .with_ansi(ansi)
        .try_init();
}
