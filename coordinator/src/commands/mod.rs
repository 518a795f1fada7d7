//! One module per subcommand of `hoap-evo`; `main` parses and calls [`dispatch`].

pub(crate) mod benchmark;
pub(crate) mod compare;
pub(crate) mod design;
pub(crate) mod evaluate;
pub(crate) mod export;
pub(crate) mod extract;
pub(crate) mod figures;
pub(crate) mod group;
pub(crate) mod model;
pub(crate) mod population;
pub(crate) mod resume;
pub(crate) mod run;
pub(crate) mod sit_figures;
pub(crate) mod stability;
pub(crate) mod view;

use crate::cli::{Cli, Command};
use crate::error::Failure;

/// What every command gets besides its own arguments.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Context {
    /// Print the result as JSON on stdout (human-readable text otherwise).
    pub json: bool,
}

/// Runs the parsed command line.
pub fn dispatch(cli: &Cli) -> Result<(), Failure> {
    let ctx = Context { json: cli.json };
    match &cli.command {
        Command::Model(args) => model::run(args, ctx),
        Command::Export(args) => export::run(args, ctx),
        Command::Evaluate(args) => evaluate::run(args, ctx),
        Command::Stability(args) => stability::run(args, ctx),
        Command::Run(args) => run::run(args, ctx),
        Command::Resume(args) => resume::run(args, ctx),
        Command::View(args) => view::run(args, ctx),
        Command::Design(args) => design::run(args, ctx),
        Command::Figures(args) => figures::run(args, ctx),
        Command::Extract(args) => extract::run(args, ctx),
        Command::SitFigures(args) => sit_figures::run(args, ctx),
        Command::Compare(args) => compare::run(args, ctx),
        Command::Benchmark(args) => benchmark::run(args, ctx),
    }
}

/// Prints a serialisable value as pretty JSON on stdout.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> Result<(), Failure> {
    use crate::error::ResultExt;
    let text = serde_json::to_string_pretty(value).internal()?;
    println!("{text}");
    Ok(())
}

/// Creates the output directory `dir` (given by `flag`) and checks that it
/// can be written to, before any work is done for it: an unusable path is
/// the user's input error (exit 2), naming the directory.
pub(crate) fn writable_dir(dir: &std::path::Path, flag: &str) -> Result<(), Failure> {
    let refuse = |e: std::io::Error| {
        Failure::Input(anyhow::anyhow!(
            "{flag} {}: cannot write there: {e}",
            dir.display()
        ))
    };
    std::fs::create_dir_all(dir).map_err(refuse)?;
    let probe = dir.join(format!(".hoap-evo-probe-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(refuse)?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The plan's worst joint speed and torque against their limits, as
/// `evaluate --json` and `export --json` report them (flattened into the
/// report: `planned_max_joint_speed_rad_s`, `planned_max_joint_speed_joint`...).
#[derive(Debug, serde::Serialize)]
pub(crate) struct PlannedLimits {
    pub planned_max_joint_speed_rad_s: f64,
    pub planned_max_joint_speed_joint: &'static str,
    pub planned_max_joint_speed_at_s: f64,
    pub joint_speed_limit_rad_s: f64,
    pub planned_max_joint_torque_nm: f64,
    pub planned_max_joint_torque_joint: &'static str,
    pub planned_max_joint_torque_at_s: f64,
    pub joint_torque_limit_nm: f64,
}

impl PlannedLimits {
    pub(crate) fn of(p: &hoap_pipeline::dynamics::PlannedPeaks) -> PlannedLimits {
        let name = |j: usize| hoap_models::JOINT_NAMES.get(j).copied().unwrap_or("?");
        PlannedLimits {
            planned_max_joint_speed_rad_s: p.speed.value.abs(),
            planned_max_joint_speed_joint: name(p.speed.joint),
            planned_max_joint_speed_at_s: p.speed.at_s,
            joint_speed_limit_rad_s: p.speed_limit,
            planned_max_joint_torque_nm: p.torque.value.abs(),
            planned_max_joint_torque_joint: name(p.torque.joint),
            planned_max_joint_torque_at_s: p.torque.at_s,
            joint_torque_limit_nm: p.torque_limit,
        }
    }

    /// One line for people: "planned 2.53 rad/s (r_ankle_pitch at 2.866 s) of 5 rad/s; ...".
    pub(crate) fn line(&self) -> String {
        format!(
            "planned joint speed {:.2} rad/s ({} at {:.3} s) of {} rad/s; torque {:.2} N·m ({} at {:.3} s) of {} N·m",
            self.planned_max_joint_speed_rad_s,
            self.planned_max_joint_speed_joint,
            self.planned_max_joint_speed_at_s,
            self.joint_speed_limit_rad_s,
            self.planned_max_joint_torque_nm,
            self.planned_max_joint_torque_joint,
            self.planned_max_joint_torque_at_s,
            self.joint_torque_limit_nm,
        )
    }
}
