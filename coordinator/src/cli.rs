//! The `hoap-evo` command line, defined in this one place.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use hoap_tasks::{BallProfile, JointLimitsProfile, ServoProfile, TaskKind};

/// Evolve whole-body motions of the Fujitsu HOAP-1 humanoid.
#[derive(Debug, Parser)]
#[command(name = "hoap-evo", version, propagate_version = true)]
pub struct Cli {
    /// More log output (-v info, -vv debug, -vvv trace); RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,

    /// Print the result as JSON on stdout.
    #[arg(long, global = true)]
    pub json: bool,

    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Summarise the robot model: joints, limits, masses, standing pose.
    Model(ModelArgs),
    /// Convert a motion file to joint, waist and ZMP trajectories (CSV).
    Export(ExportArgs),
    /// Simulate one motion and report its metrics.
    Evaluate(EvaluateArgs),
    /// Reproduce the paper's Table 3: how often random motions stand.
    Stability(StabilityArgs),
    /// Run an optimisation (defaults: kick, MOGA, process pool).
    Run(RunArgs),
    /// Continue a stopped run from its last checkpoint.
    Resume(ResumeArgs),
    /// Show a motion, a run or a trace in the browser (or write one HTML file).
    View(ViewArgs),
    /// Design a motion in the browser by rating candidate poses (interactive evolution).
    Design(DesignArgs),
    /// Draw the paper's figures of a kick run (Figs. 17-20) or a sit run
    /// (Figs. 15 and 16) from its directory.
    Figures(FiguresArgs),
    /// Write a front member (or the best individual) of a run as a motion file
    /// (a sit run's as a sit genome file, NAME.genes.toml).
    Extract(ExtractArgs),
    /// The paper's sitting figures for a sit genome: its waist path against
    /// linear interpolation (Fig. 16) and snapshots (Fig. 15).
    SitFigures(SitFiguresArgs),
    /// Compare finished runs over seeds: the paper's Figs. 21 and 17, the
    /// hypervolume against evaluations, U tests (report.md, report.json).
    Compare(CompareArgs),
    /// Make the runs of a comparison (every algorithm with every seed, one
    /// after another on the pool) and compare them.
    Benchmark(BenchmarkArgs),
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Run directories (finished runs of one task and one budget).
    #[arg(value_name = "RUN_DIR", required = true)]
    pub dirs: Vec<PathBuf>,
    /// Directory to write the report and its figures into.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub comparison: ComparisonArgs,
}

/// How runs are compared (`compare` and `benchmark`).
#[derive(Debug, Args)]
pub struct ComparisonArgs {
    /// The algorithm every other is tested against (rank-sum tests, +/−/≈,
    /// Holm's post-hoc tests) [default: nsga2 if compared, else the first].
    #[arg(long, value_enum)]
    pub control: Option<AlgorithmName>,
    /// Take every measure over each run's first N evaluations; a run with
    /// fewer is refused [default: the least any run made].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub budget: Option<u64>,
    /// First-objective values (comma-separated, raw units, e.g. ball
    /// distances in m) at which the best second objective is compared, fixed
    /// before the runs; a run that reaches none counts as the worst
    /// [default: 1/4, 1/2, 3/4 and all of the way to the weakest run's best].
    #[arg(long, value_name = "X,...", value_delimiter = ',', value_parser = finite_number)]
    pub thresholds: Option<Vec<f64>>,
}

/// The runs are `OUT/<algorithm>-s<seed>`; the report is `OUT/report`. A run
/// directory that already holds the same run is continued (or, finished,
/// reused), so an interrupted benchmark goes on where it stopped.
#[derive(Debug, Args)]
pub struct BenchmarkArgs {
    /// Base run configuration (TOML); the flags below override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Task: kick, sit, dance, zdt1-zdt4, zdt6 or dtlz2 [default: the config's, or kick].
    #[arg(long, value_parser = task_kind)]
    pub task: Option<TaskKind>,
    /// Algorithms to compare, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "ga,moga,nsga2"
    )]
    pub algorithms: Vec<AlgorithmName>,
    /// Seeds per algorithm: 1 to K.
    #[arg(long, value_name = "K", default_value_t = 3)]
    pub seeds: u64,
    /// Individuals per island [default: the config's, or 8].
    #[arg(long)]
    pub population: Option<usize>,
    /// Generations after the initial one [default: the config's, or 8].
    #[arg(long)]
    pub generations: Option<usize>,
    /// Number of islands [default: the config's, or 2].
    #[arg(long)]
    pub islands: Option<usize>,
    /// Evaluator processes (default: the available cores).
    #[arg(long)]
    pub evaluators: Option<usize>,
    /// Where evaluations run [default: processes].
    #[arg(long, value_enum)]
    pub backend: Option<BackendName>,
    /// Directory of the runs and the report.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub comparison: ComparisonArgs,
}

#[derive(Debug, Args)]
pub struct SitFiguresArgs {
    /// A sit genome file (`NAME.genes.toml`, as a sit run's `best.genes.toml`).
    #[arg(value_name = "GENES.toml")]
    pub genes: PathBuf,
    /// Directory to write sit_path.svg, sit_snapshots.svg, sit_paths.csv and
    /// sit_report.json into.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Snapshots in sit_snapshots.svg (1 to 12).
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u8).range(1..=12))]
    pub snapshots: u8,
}

#[derive(Debug, Args)]
pub struct ModelArgs {
    /// URDF file to load instead of the built-in HOAP-1 model.
    #[arg(long, value_name = "FILE")]
    pub urdf: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Motion file (TOML).
    #[arg(value_name = "MOTION.toml")]
    pub motion: PathBuf,
    /// Directory to write joints.csv, waist.csv, zmp.csv, trajectory.json and
    /// joint_trajectory.json into.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Write a trajectory that asks a joint for more speed or torque than a
    /// run's default limits allow (90 % of the URDF's 5 rad/s and 9 N·m;
    /// refused otherwise, exit 2); trajectory.json then says so in its
    /// `over_limits` field.
    #[arg(long)]
    pub over_limits: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MotionTask {
    Kick,
    Sit,
    Dance,
}

#[derive(Debug, Args)]
pub struct EvaluateArgs {
    /// Motion file (TOML), or with `--task sit` a sit genome file
    /// (`NAME.genes.toml`, as a sit run's `best.genes.toml`).
    #[arg(value_name = "MOTION.toml")]
    pub motion: PathBuf,
    /// Scene and scoring to use.
    #[arg(long, value_enum, default_value = "kick")]
    pub task: MotionTask,
    /// Write the simulated joints, ZMP and centre of mass as CSV into DIR.
    #[arg(long, value_name = "DIR")]
    pub trace: Option<PathBuf>,
    /// Joint servos: hoap1 (the real robot's limits) or paper (no torque or
    /// speed limit, as the paper's simulation) [default: hoap1; a genes
    /// file's own servos].
    #[arg(long, value_parser = servo_profile)]
    pub servo: Option<ServoProfile>,
    /// The kick's ball: toy or golf (a golf ball on a stimp-10 green)
    /// [default: toy].
    #[arg(long, value_parser = ball_profile)]
    pub ball: Option<BallProfile>,
    /// Joint limits the plan is held to, as a run's `[limits] joints`:
    /// hoap1 (90 % of HOAP-1's 5 rad/s and 9 N·m: a plan over them is
    /// lethal, JointSpeed or JointTorque) or none (the paper's unlimited
    /// planner) [default: hoap1].
    #[arg(long, value_parser = limits_profile)]
    pub limits: Option<JointLimitsProfile>,
    /// Play the motion on N robots that differ and report how many stand, the
    /// quantiles of each objective and the worst robot (kick and dance).
    #[command(flatten)]
    pub population: PopulationArgs,
}

/// A population of robots that differ (docs/robots.md), for `evaluate` and
/// `view`.
#[derive(Debug, Args)]
pub struct PopulationArgs {
    /// Play the motion on N robots drawn from the default distribution of
    /// robots that differ (docs/robots.md).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=MAX_POPULATION as i64))]
    pub robots: Option<u32>,
    /// The seed the robots are drawn with (with --robots) [default: 0].
    #[arg(long, value_name = "S", requires = "robots")]
    pub seed: Option<u64>,
    /// Every range of the distribution times X, 0 to 10 (with --robots)
    /// [default: 1].
    #[arg(long, value_name = "X", requires = "robots", value_parser = robots_scale)]
    pub scale: Option<f64>,
}

/// Most robots `evaluate --robots` plays a motion on.
pub const MAX_POPULATION: u32 = 100_000;

/// A distribution scale named on the command line.
fn finite_number(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(format!("{text:?} is not a finite number")),
    }
}

fn robots_scale(text: &str) -> Result<f64, String> {
    let x: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if x.is_finite() && (0.0..=hoap_tasks::MAX_ROBOTS_SCALE).contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "{x} is not in [0, {}]",
            hoap_tasks::MAX_ROBOTS_SCALE
        ))
    }
}

/// A servo profile named on the command line.
fn servo_profile(name: &str) -> Result<ServoProfile, String> {
    ServoProfile::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = ServoProfile::ALL.iter().map(|p| p.name()).collect();
        format!(
            "unknown servo profile '{name}' (one of: {})",
            names.join(", ")
        )
    })
}

/// Joint limits named on the command line.
fn limits_profile(name: &str) -> Result<JointLimitsProfile, String> {
    JointLimitsProfile::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = JointLimitsProfile::ALL.iter().map(|p| p.name()).collect();
        format!(
            "unknown joint limits '{name}' (one of: {})",
            names.join(", ")
        )
    })
}

/// A ball profile named on the command line.
fn ball_profile(name: &str) -> Result<BallProfile, String> {
    BallProfile::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = BallProfile::ALL.iter().map(|p| p.name()).collect();
        format!("unknown ball '{name}' (one of: {})", names.join(", "))
    })
}

#[derive(Debug, Args)]
pub struct StabilityArgs {
    /// Random motions per method.
    #[arg(long, default_value_t = 1000)]
    pub trials: usize,
    /// Seed of the random motions.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// A task named on the command line: one of `hoap_tasks::TaskKind::ALL`.
fn task_kind(name: &str) -> Result<TaskKind, String> {
    TaskKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = TaskKind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown task '{name}' (one of: {})", names.join(", "))
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AlgorithmName {
    Ga,
    Moga,
    Nsga2,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendName {
    Processes,
    Threads,
}

/// Every field overrides the config file, which overrides the defaults.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Run configuration (TOML); every field has a default. Besides the
    /// search's fields it holds the tasks' tables: [kick] (motion,
    /// v_limit_mps, servo, ball), [sit] (motion, servo), [dance] (motion,
    /// servo) and [zdt] (genes); see docs/runs.md.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Task to optimise: kick, sit, dance, zdt1-zdt4, zdt6 or dtlz2 [default: kick].
    #[arg(long, value_parser = task_kind)]
    pub task: Option<TaskKind>,
    /// Search algorithm [default: moga].
    #[arg(long, value_enum)]
    pub algorithm: Option<AlgorithmName>,
    /// Number of islands [default: 2].
    #[arg(long)]
    pub islands: Option<usize>,
    /// Individuals per island [default: 8].
    #[arg(long)]
    pub population: Option<usize>,
    /// Generations after the initial one [default: 8].
    #[arg(long)]
    pub generations: Option<usize>,
    /// Evaluator processes (default: the available cores).
    #[arg(long)]
    pub evaluators: Option<usize>,
    /// Where evaluations run [default: processes].
    #[arg(long, value_enum)]
    pub backend: Option<BackendName>,
    /// Seed of all the run's randomness [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run directory (default: runs/<task>-<algorithm>-<timestamp>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub remote: ListenArgs,
    /// Stop (as if interrupted, after the checkpoint) once generation G is done; for tests of resume.
    #[arg(long, value_name = "G", hide = true)]
    pub stop_after: Option<usize>,
}

/// Remote evaluators, for `run` and `resume`.
#[derive(Debug, Args)]
pub struct ListenArgs {
    /// Also accept remote evaluators (`hoap-evaluator --connect`) on this zenoh
    /// endpoint, tcp/ADDR:PORT; the local pool keeps running. The run's token is
    /// printed on stderr. A non-loopback ADDR needs `[remote] auth_dictionary`
    /// in the config file.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Option<String>,
    /// With --listen: wait until N remote evaluators have joined before the first evaluation.
    #[arg(long, value_name = "N", requires = "listen", value_parser = clap::value_parser!(u16).range(1..=256))]
    pub await_remote: Option<u16>,
    /// With --listen: also write the run's token into FILE (mode 0600; removed at the end of the run).
    #[arg(long, value_name = "FILE", requires = "listen")]
    pub token_file: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ResumeArgs {
    /// Run directory holding a checkpoint.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Run to this many generations instead of the configured number: extends
    /// a finished or stopped run (the result is that of a run configured so
    /// from the start); written to DIR/config.toml.
    #[arg(long)]
    pub generations: Option<usize>,
    #[command(flatten)]
    pub remote: ListenArgs,
}

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("which").required(true).args(["member", "best"])))]
pub struct ExtractArgs {
    /// Run directory.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Front member K of DIR/front.json (0-based, in its order).
    #[arg(long, value_name = "K")]
    pub member: Option<usize>,
    /// The best individual by fitness of DIR/evaluations.csv.
    #[arg(long)]
    pub best: bool,
    /// Motion file to write (TOML); for a sit run a sit genome file, whose
    /// name must end in `.genes.toml`.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Run directory (with config.toml and evaluations.csv).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Directory to write the figures into [default: DIR/figures].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A motion file (TOML), a run directory, or an `evaluate --trace` directory.
    #[arg(value_name = "TARGET")]
    pub target: PathBuf,
    /// Port to listen on (0: any free port; the URL is printed).
    #[arg(long, default_value_t = 0)]
    pub port: u16,
    /// Address to listen on; anything but loopback exposes the view to the network.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Also answer requests that name this host (repeatable): by default only
    /// 127.0.0.1, localhost, [::1] and the bound address are answered.
    #[arg(long, value_name = "NAME")]
    pub allow_host: Vec<String>,
    /// Do not open the default browser.
    #[arg(long)]
    pub no_open: bool,
    /// Write one self-contained HTML file of the view instead of serving it.
    #[arg(long, value_name = "OUT.html")]
    pub html: Option<PathBuf>,
    /// Scene a motion file is simulated in.
    #[arg(long, value_enum, default_value = "kick")]
    pub task: MotionTask,
    /// Also play a motion file on N robots that differ and show the worst of
    /// them beside the nominal robot (kick and dance).
    #[command(flatten)]
    pub population: PopulationArgs,
}

#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Start from this motion file's keyframes instead of the standing pose.
    #[arg(long, value_name = "MOTION.toml", conflicts_with = "resume")]
    pub from: Option<PathBuf>,
    /// Design directory (default: designs/design-<UTC timestamp>).
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Candidates per generation (2 to 36) [default: 9].
    #[arg(long, conflicts_with = "resume")]
    pub population: Option<usize>,
    /// Seed of the design's randomness [default: 1].
    #[arg(long, conflicts_with = "resume")]
    pub seed: Option<u64>,
    /// The paper's plain interactive GA (the ratings are the fitness) instead
    /// of model-assisted breeding (a model of the user ranks hundreds of bred
    /// candidates); stored in design.json.
    #[arg(long, conflicts_with = "resume")]
    pub plain: bool,
    /// The scene a kept motion is simulated in: kick (the ball), sit (the
    /// box) or dance (the plain floor) [default: kick]; stored in design.json.
    #[arg(long, value_enum, conflicts_with = "resume")]
    pub task: Option<MotionTask>,
    /// Continue the design in DIR exactly where it stopped.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Port to listen on (0: any free port; the URL is printed).
    #[arg(long, default_value_t = 0)]
    pub port: u16,
    /// Address to listen on; anything but loopback lets the network change the design.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Also answer requests that name this host (repeatable): by default only
    /// 127.0.0.1, localhost, [::1] and the bound address are answered.
    #[arg(long, value_name = "NAME")]
    pub allow_host: Vec<String>,
    /// Do not open the default browser.
    #[arg(long)]
    pub no_open: bool,
}
