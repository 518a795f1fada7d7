//! Group files (`hoap_tasks::group`) on the command line:
//! `hoap-evo evaluate GROUP.toml [--servo P] [--limits L] [--trace DIR]`
//! plays the robots together on the plain floor and reports each robot and
//! the group (with `--trace`, every robot's recorded simulation);
//! `hoap-evo export GROUP.toml --out DIR` writes one controller trajectory
//! per robot (DIR/robotK/, the files of a motion's export) on the group's
//! time base, with DIR/group.json naming them.

use std::path::Path;

use anyhow::anyhow;
use hoap_pipeline::export::{self, Provenance};
use hoap_pipeline::{Frame, Trajectory};
use hoap_sim::{RobotInstance, RobotParameters};
use hoap_tasks::group::{self, Group, GroupInfeasible, MemberResult};
use hoap_tasks::thread_cpu_seconds;
use serde::Serialize;

use super::{Context, print_json};
use crate::cli::{EvaluateArgs, ExportArgs, MotionTask};
use crate::error::{Failure, ResultExt};

/// Whether `path` holds a group file (`[[robot]]` tables) rather than a
/// motion; a file that cannot be read is not one (the motion reader then
/// says why it cannot be read).
pub(crate) fn is_group_file(path: &Path) -> bool {
    hoap_pipeline::read_at_most(path, group::MAX_GROUP_BYTES)
        .ok()
        .flatten()
        .is_some_and(|text| group::is_group_text(&text))
}

/// What `evaluate GROUP.toml` prints.
#[derive(Debug, Serialize)]
struct GroupReport {
    group: String,
    servo: &'static str,
    limits: &'static str,
    /// How the robots were drawn (`[differ]`), `null` for nominal robots.
    differ: Option<group::Differ>,
    /// "ok" (every robot stands), "fell" (one or more fell), "lethal" (the
    /// plan was refused: no robot played) or "error".
    status: &'static str,
    detail: String,
    /// The lethal reason, for a refused plan.
    reason: Option<String>,
    /// The robot whose motion is infeasible, or the two that would collide.
    lethal_robots: Vec<usize>,
    at_s: Option<f64>,
    robot_count: usize,
    standing: usize,
    /// The largest spread of the standing robots' lags at one keyframe [s].
    sync_error_s: Option<f64>,
    /// The choreography's largest spread of due times at one keyframe [s].
    due_spread_s: Option<f64>,
    robots: Vec<RobotReport>,
    sim_steps: u64,
    cpu_s: f64,
}

/// A robot of a group as its group file places it.
#[derive(Debug, Serialize)]
struct Placed {
    index: usize,
    motion: String,
    x_m: f64,
    y_m: f64,
    heading_rad: f64,
    mirror: bool,
    offset_s: f64,
}

impl Placed {
    fn of(index: usize, m: &group::Member) -> Placed {
        Placed {
            index,
            motion: m.motion_file.clone(),
            x_m: m.placement.x_m,
            y_m: m.placement.y_m,
            heading_rad: m.placement.heading_rad,
            mirror: m.mirror,
            offset_s: m.offset_s,
        }
    }
}

/// One robot's row of a [`GroupReport`].
#[derive(Debug, Serialize)]
struct RobotReport {
    #[serde(flatten)]
    placed: Placed,
    parameters: RobotParameters,
    /// Absent for a refused plan.
    #[serde(flatten)]
    result: Option<MemberResult>,
}

pub(crate) fn evaluate(args: &EvaluateArgs, ctx: Context) -> Result<(), Failure> {
    let what = args.motion.display().to_string();
    let refuse = |why: String| Err(Failure::Input(anyhow!("{what}: a group file: {why}")));
    if args.population.robots.is_some() {
        return refuse(
            "--robots plays one motion on a population; a group's robots are its own ([differ] draws them)".into(),
        );
    }
    if let Some(dir) = &args.trace {
        super::writable_dir(dir, "--trace")?;
    }
    if args.ball.is_some() || args.task == MotionTask::Sit {
        return refuse("a group is played on the plain floor (no ball, no box)".into());
    }
    let cpu0 = thread_cpu_seconds();
    let g = Group::load(&args.motion).input()?;
    let servo = args.servo.unwrap_or_default();
    let limits = super::evaluate::joint_limits(args);
    let nominal = RobotInstance::hoap1().with_servo(servo.params());
    let samples = g.robots(&nominal, g.duration());
    let mut report = GroupReport {
        group: what.clone(),
        servo: servo.name(),
        limits: super::evaluate::limits_name(args),
        differ: g.differ,
        status: "ok",
        detail: String::new(),
        reason: None,
        lethal_robots: Vec::new(),
        at_s: None,
        robot_count: g.members.len(),
        standing: 0,
        sync_error_s: None,
        due_spread_s: None,
        robots: g
            .members
            .iter()
            .zip(&samples)
            .enumerate()
            .map(|(index, (m, s))| RobotReport {
                placed: Placed::of(index, m),
                parameters: s.parameters(&nominal),
                result: None,
            })
            .collect(),
        sim_steps: 0,
        cpu_s: 0.0,
    };
    match g.plan(limits) {
        Err(e) => refused(&mut report, e),
        Ok(plan) => {
            let robots: Vec<RobotInstance> = samples.into_iter().map(|s| s.robot).collect();
            let run = group::play(&g.settings(&robots), &plan)
                .map_err(|e| anyhow!("{what}: cannot build the scene: {e}"))
                .internal()?;
            if let Some(dir) = &args.trace {
                write_group_trace(dir, &g, &plan, &run, servo).internal()?;
            }
            report.standing = run.standing;
            report.sync_error_s = run.sync_error_s;
            report.due_spread_s = Some(run.due_spread_s);
            report.sim_steps = run.steps;
            let fallen: Vec<String> = run
                .robots
                .iter()
                .enumerate()
                .filter_map(|(k, r)| {
                    Some(format!(
                        "robot {k} fell at {:.3} s ({})",
                        r.fell_at_s?,
                        r.fall_cause.as_deref().unwrap_or("?")
                    ))
                })
                .collect();
            if let Some(e) = run.error {
                report.status = "error";
                report.detail = format!("{e:?}");
            } else if !fallen.is_empty() {
                report.status = "fell";
                report.detail = fallen.join("; ");
            }
            for (row, r) in report.robots.iter_mut().zip(run.robots) {
                row.result = Some(r);
            }
        }
    }
    report.cpu_s = thread_cpu_seconds() - cpu0;
    if ctx.json {
        print_json(&report)
    } else {
        print_text(&report);
        Ok(())
    }
}

/// A group's trace (`evaluate GROUP.toml --trace DIR`): DIR/robotK/ holds
/// robot K's files of a motion's trace (in the world frame, its plan
/// carried there by its place), DIR/group.toml the group with its motions
/// beside it (DIR/motionJ.toml, one per distinct motion file), and
/// DIR/trace.toml says so (`group = "group.toml"`), so that `view DIR`
/// plays every robot's recorded simulation.
fn write_group_trace(
    dir: &Path,
    g: &Group,
    plan: &group::GroupPlan,
    run: &group::GroupRun,
    servo: hoap_sim::ServoProfile,
) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    let mut copy = g.clone();
    let mut files: Vec<String> = Vec::new();
    for m in &mut copy.members {
        let j = match files.iter().position(|f| *f == m.motion_file) {
            Some(j) => j,
            None => {
                files.push(m.motion_file.clone());
                write(
                    &format!("motion{}.toml", files.len() - 1),
                    m.motion.to_toml_string(),
                )?;
                files.len() - 1
            }
        };
        m.motion_file = format!("motion{j}.toml");
    }
    write(GROUP_TRACE_FILE, copy.to_toml_string())?;
    for (k, ((m, traj), rows)) in g
        .members
        .iter()
        .zip(&plan.trajectories)
        .zip(&run.traces)
        .enumerate()
    {
        let placed = super::view::placed(traj, &m.placement);
        super::evaluate::write_trace_rows(&dir.join(format!("robot{k}")), rows, Some(&placed))?;
    }
    write(
        super::evaluate::TRACE_FILE,
        super::evaluate::trace_meta(dir, "dance", ("group", GROUP_TRACE_FILE), servo),
    )
}

/// The group file of a group's trace directory.
pub(crate) const GROUP_TRACE_FILE: &str = "group.toml";

fn refused(report: &mut GroupReport, e: GroupInfeasible) {
    report.status = "lethal";
    report.reason = Some(format!("{:?}", e.reason));
    report.detail = format!("{:?} at {:.3} s: {}", e.reason, e.time_s, e.detail);
    report.at_s = Some(e.time_s);
    report.lethal_robots = match (e.robot, e.data.and_then(|d| d.robots)) {
        (Some(k), _) => vec![k],
        (None, Some([a, b])) => vec![a as usize, b as usize],
        (None, None) => Vec::new(),
    };
}

fn print_text(r: &GroupReport) {
    println!("group             {}", r.group);
    println!("servo             {}", r.servo);
    println!("limits            {}", r.limits);
    match r.differ {
        Some(d) => println!(
            "robots            differ: seed {}, scale {}",
            d.seed, d.scale
        ),
        None => println!("robots            nominal"),
    }
    println!("status            {} {}", r.status, r.detail);
    if r.status == "lethal" {
        return;
    }
    println!("standing          {} of {}", r.standing, r.robot_count);
    match r.sync_error_s {
        Some(s) => println!("sync_error_s      {s:.3}"),
        None => println!("sync_error_s      - (fewer than two robots standing)"),
    }
    if let Some(d) = r.due_spread_s {
        println!("due_spread_s      {d:.3} (the choreography's own)");
    }
    for row in &r.robots {
        let Some(m) = &row.result else { continue };
        let fell = m
            .fell_at_s
            .map_or("stands".to_string(), |t| format!("fell at {t:.3} s"));
        let touched = match (m.touched_robot, m.touched_at_s) {
            (Some(o), Some(t)) => format!(", touched robot {o} at {t:.3} s"),
            _ => String::new(),
        };
        let lag = m
            .mean_lag_s
            .map_or("-".to_string(), |l| format!("{:.0} ms", l * 1e3));
        println!(
            "robot {}           {fell}{touched}; chest V_max {:.3} m/s, tilt {:.3} rad, lag {lag}, \
             latency {} steps, mass x{:.3}",
            row.placed.index,
            m.chest_vmax_mps,
            m.max_tilt_rad,
            row.parameters.latency_steps,
            row.parameters.mass_factor
        );
    }
}

/// What `export GROUP.toml --json` prints, and DIR/group.json holds.
#[derive(Debug, Serialize)]
struct GroupExport {
    group: String,
    /// Every robot's trajectory starts at the group's start and has the same
    /// frames at the same times.
    frames: usize,
    dt_s: f64,
    duration_s: f64,
    robots: Vec<ExportedRobot>,
}

#[derive(Debug, Serialize)]
struct ExportedRobot {
    #[serde(flatten)]
    placed: Placed,
    dir: String,
    over_limits: Option<String>,
}

pub(crate) fn export(args: &ExportArgs, ctx: Context) -> Result<(), Failure> {
    let what = args.motion.display().to_string();
    let g = Group::load(&args.motion).input()?;
    super::writable_dir(&args.out, "--out")?;
    let plan = g.plan(None).map_err(|e| {
        Failure::Input(anyhow!(
            "{what}: the group is infeasible: {:?} at {:.3} s: {}",
            e.reason,
            e.time_s,
            e.detail
        ))
    })?;
    let robot = hoap_models::Robot::hoap1();
    let trajectories = same_length(&plan.trajectories);
    let mut rows = Vec::with_capacity(trajectories.len());
    for (k, (m, traj)) in g.members.iter().zip(&trajectories).enumerate() {
        let peaks = hoap_pipeline::dynamics::planned_peaks(&robot, traj);
        let over = super::export::over_limits(&super::PlannedLimits::of(&peaks));
        if let (Some(why), false) = (&over, args.over_limits) {
            return Err(Failure::Input(anyhow!(
                "{what}: robot {k} ({}): the plan is beyond HOAP-1's limits: {why}; nothing written \
                 (--over-limits writes it anyway)",
                m.motion_file
            )));
        }
        rows.push(ExportedRobot {
            placed: Placed::of(k, m),
            dir: format!("robot{k}"),
            over_limits: over,
        });
    }
    for (row, traj) in rows.iter().zip(&trajectories) {
        let dir = args.out.join(&row.dir);
        let source = Provenance {
            motion: format!("{what} robot {}", row.placed.index),
            urdf: export::HOAP1_URDF_PATH.to_string(),
            over_limits: row.over_limits.clone(),
        };
        export::write_all(&dir, &robot, traj, &source)
            .map_err(|e| anyhow!("{}: cannot write the export: {e}", dir.display()))
            .internal()?;
    }
    let summary = GroupExport {
        group: what.clone(),
        frames: trajectories[0].frames.len(),
        dt_s: trajectories[0].dt,
        duration_s: trajectories[0].duration(),
        robots: rows,
    };
    let text = serde_json::to_string_pretty(&summary).internal()?;
    std::fs::write(args.out.join("group.json"), text + "\n")
        .map_err(|e| anyhow!("{}: cannot write group.json: {e}", args.out.display()))
        .internal()?;
    if ctx.json {
        print_json(&summary)?;
    } else {
        println!(
            "{what}: feasible; {} robots, {} frames each ({:.3} s at {} ms); wrote robot0..robot{} and group.json to {}",
            summary.robots.len(),
            summary.frames,
            summary.duration_s,
            summary.dt_s * 1e3,
            summary.robots.len() - 1,
            args.out.display()
        );
    }
    Ok(())
}

/// The trajectories, each held at its last frame until the longest ends.
fn same_length(trajectories: &[Trajectory]) -> Vec<Trajectory> {
    let longest = trajectories
        .iter()
        .map(|t| t.frames.len())
        .max()
        .unwrap_or(0);
    trajectories
        .iter()
        .map(|t| {
            let mut t = t.clone();
            let last: Frame = *t.frames.last().expect("a plan has frames");
            for i in t.frames.len()..longest {
                let mut f = last;
                f.time_s = i as f64 * t.dt;
                t.frames.push(f);
            }
            t
        })
        .collect()
}
