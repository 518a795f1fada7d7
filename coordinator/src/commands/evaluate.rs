//! `hoap-evo evaluate MOTION.toml [--task kick|sit|dance] [--servo P] [--ball B] [--limits L] [--trace DIR]`: convert one
//! motion with the pipeline (its plan held to the joint limits L, by default
//! a run's `hoap1`), simulate it in the task's scene and report its
//! metrics (with `--task sit` also whether it sits: `seated_s`, the first
//! waist-box contact; and a sit genome file `NAME.genes.toml` instead of a
//! motion is simulated as the sit task does); `--trace` writes the simulated joints, root pose, ball, the
//! measured and planned ZMP and the centre of mass as CSV, with the motion
//! (`motion.toml`) and the task (`trace.toml`), so `hoap-evo view DIR` can
//! show it.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;
use clap::ValueEnum as _;
use hoap_models::JOINT_NAMES;
use hoap_pipeline::{Motion, Trajectory};
use hoap_sim::TraceRow;
use hoap_tasks::{BallProfile, MotionReport, ServoProfile};
use hoap_tasks::{Evaluation, Status, TaskDescription};
use hoap_tasks::{SitTask, TaskSpec};
use serde::Serialize;

use super::Context;
use crate::cli::{EvaluateArgs, MotionTask};
use crate::error::{Failure, ResultExt};

/// What `evaluate` prints.
#[derive(Debug, Serialize)]
pub(crate) struct EvaluateReport {
    pub motion: String,
    pub task: &'static str,
    /// "ok", "lethal", "fell" or "error".
    pub status: &'static str,
    /// The lethal reason, fall time or error kind.
    pub detail: String,
    pub fell: bool,
    /// The servo profile simulated.
    pub servo: &'static str,
    /// The ball profile simulated (kick).
    pub ball: Option<&'static str>,
    /// The joint limits the plan was held to: `hoap1` or `none`.
    pub limits: &'static str,
    /// Every objective and metric of the task by name (`ball_distance_m`,
    /// `fitness`...), as keys of the report itself; absent where the
    /// evaluation measured none (a lethal motion).
    #[serde(flatten)]
    pub values: serde_json::Map<String, serde_json::Value>,
    /// The names of `values`, in the task's order (objectives, then metrics).
    #[serde(skip)]
    pub names: Vec<String>,
    pub objectives: Vec<f64>,
    pub sim_steps: u64,
    pub cpu_s: f64,
    /// Sit: how long it sat on the box at the end (upright, still) [s].
    pub seated_s: Option<f64>,
    /// Sit: seated for `hoap_sim::SEATED_HOLD_S` at the end.
    pub seated: Option<bool>,
    /// Sit: the first waist-box contact [s].
    pub box_first_contact_s: Option<f64>,
    /// The plan's worst joint speed and torque, with the joint (absent for
    /// an infeasible motion and a sit genome, which has no plan).
    #[serde(flatten)]
    pub planned: Option<super::PlannedLimits>,
}

/// Whether a sit run sat: `seated_s` of the trace and the first waist-box
/// contact, as `hoap_sim::run` measures them.
fn seated_of(trace: &[TraceRow], fell: bool) -> (f64, bool, Option<f64>) {
    let weight = hoap_sim::RobotInstance::hoap1().body.total_mass() * 9.81;
    let dt = hoap_sim::StepParams::default().dt;
    let stretch = trace
        .iter()
        .rev()
        .take_while(|r| hoap_sim::seated(&r.reading, weight))
        .count();
    let seated_s = stretch as f64 * dt;
    let first = trace
        .iter()
        .find(|r| r.reading.box_force_n > 0.0)
        .map(|r| r.reading.time_s);
    (
        seated_s,
        !fell && seated_s >= hoap_sim::SEATED_HOLD_S - 1e-9,
        first,
    )
}

pub(crate) fn run(args: &EvaluateArgs, ctx: Context) -> Result<(), Failure> {
    if crate::figures::sit::is_genes_file(&args.motion) {
        return run_genes(args, ctx);
    }
    if super::group::is_group_file(&args.motion) {
        return super::group::evaluate(args, ctx);
    }
    let servo = args.servo.unwrap_or_default();
    // The sit has no population: `population::play` refuses it.
    if args.population.robots.is_some() && args.trace.is_some() {
        return Err(Failure::Input(anyhow::anyhow!(
            "--trace records one robot: leave out --robots"
        )));
    }
    let motion = Motion::load(&args.motion).input()?;
    if let Some(dir) = &args.trace {
        super::writable_dir(dir, "--trace")?;
    }
    let record = args.trace.is_some() || args.task == MotionTask::Sit;
    let ball = match (args.task, args.ball) {
        (MotionTask::Kick, ball) => Some(ball.unwrap_or_default()),
        (MotionTask::Sit | MotionTask::Dance, None) => None,
        (task @ (MotionTask::Sit | MotionTask::Dance), Some(_)) => {
            return Err(Failure::Input(anyhow::anyhow!(
                "--ball: the {} task has no ball (it takes --servo only)",
                task.to_possible_value()
                    .map_or_else(String::new, |v| v.get_name().to_string())
            )));
        }
    };
    let limits = joint_limits(args);
    let spec = match super::view::motion_task(args.task) {
        TaskSpec::Kick(kick) => TaskSpec::Kick(
            kick.with_models(servo, ball.unwrap_or_default())
                .with_limits(limits),
        ),
        TaskSpec::Sit(sit) => TaskSpec::Sit(sit.with_servo(servo).with_limits(limits)),
        TaskSpec::Dance(dance) => TaskSpec::Dance(dance.with_servo(servo).with_limits(limits)),
        other => other,
    };
    if let Some(n) = args.population.robots {
        return super::population::run(args, &spec, &motion, n as usize, servo, ball, ctx);
    }
    let Some((report, _)) = spec.evaluate_motion(&motion, record) else {
        unreachable!("every motion task plays keyframe motions")
    };
    let (task, description) = (spec.name(), spec.describe());
    if let Some(dir) = &args.trace {
        write_trace(dir, &report).internal()?;
        write_trace_source(dir, task, servo, ball, &motion).internal()?;
    }
    let e = &report.evaluation;
    let sit =
        (task == "sit").then(|| seated_of(&report.trace, matches!(e.status, Status::Fell { .. })));
    let (status, detail) = status_of(e);
    // A plan refused for a joint limit has its peaks all the same.
    let planned = report.planned.or_else(|| {
        over_a_limit(e)
            .then(|| {
                hoap_pipeline::plan(
                    hoap_models::Robot::hoap1_ref(),
                    &motion,
                    &Default::default(),
                )
            })
            .and_then(Result::ok)
            .map(|p| {
                hoap_pipeline::dynamics::planned_peaks(
                    hoap_models::Robot::hoap1_ref(),
                    &p.trajectory,
                )
            })
    });
    let out = EvaluateReport {
        motion: args.motion.display().to_string(),
        task,
        status,
        detail,
        fell: matches!(e.status, Status::Fell { .. }),
        servo: servo.name(),
        ball: ball.map(BallProfile::name),
        values: named_values(&description, e),
        names: value_names(&description),
        objectives: e.objectives.clone(),
        sim_steps: e.sim_steps,
        cpu_s: e.cpu_s,
        seated_s: sit.map(|s| s.0),
        seated: sit.map(|s| s.1),
        box_first_contact_s: sit.and_then(|s| s.2),
        limits: limits_name(args),
        planned: planned.as_ref().map(super::PlannedLimits::of),
    };
    print_report(&out, ctx)
}

/// `evaluate --task sit NAME.genes.toml`: the genome simulated as the sit
/// task scores it.
fn run_genes(args: &EvaluateArgs, ctx: Context) -> Result<(), Failure> {
    let what = args.motion.display();
    if args.population.robots.is_some() {
        return Err(Failure::Input(anyhow::anyhow!(
            "--robots: {what} is a sit genome, scored on the nominal robot only"
        )));
    }
    if args.task != MotionTask::Sit {
        return Err(Failure::Input(anyhow::anyhow!(
            "{what}: a genes file is a sit genome: use --task sit"
        )));
    }
    if args.trace.is_some() {
        return Err(Failure::Input(anyhow::anyhow!(
            "--trace: not for a genes file (`hoap-evo sit-figures {what} --out DIR` writes its waist path)"
        )));
    }
    if args.ball.is_some() {
        return Err(Failure::Input(anyhow::anyhow!(
            "--ball: the sit task has no ball (it takes --servo only)"
        )));
    }
    let file = crate::figures::sit::load_genes(&args.motion).input()?;
    let servo = args.servo.unwrap_or(file.servo);
    let task = SitTask::builtin()
        .with_servo(servo)
        .with_limits(joint_limits(args));
    let e = task.evaluate(&file.genes);
    let run =
        crate::figures::sit::run_genome(&task, &file.genes, hoap_tasks::Interpolation::Spline)
            .internal()?;
    let (status, detail) = status_of(&e);
    let out = EvaluateReport {
        motion: what.to_string(),
        task: "sit",
        status,
        detail,
        fell: matches!(e.status, Status::Fell { .. }),
        servo: servo.name(),
        ball: None,
        values: named_values(&task.describe(), &e),
        names: value_names(&task.describe()),
        objectives: e.objectives.clone(),
        sim_steps: e.sim_steps,
        cpu_s: e.cpu_s,
        seated_s: Some(run.seated_s),
        seated: Some(run.seated),
        box_first_contact_s: run.first_contact_s,
        limits: limits_name(args),
        planned: None,
    };
    print_report(&out, ctx)
}

/// The joint limits `--limits` names (the default: a run's, `hoap1`).
pub(crate) fn joint_limits(args: &EvaluateArgs) -> Option<hoap_pipeline::JointLimits> {
    hoap_tasks::LimitsOptions {
        joints: args.limits.unwrap_or_default(),
        ..hoap_tasks::LimitsOptions::default()
    }
    .joint_limits()
}

pub(crate) fn limits_name(args: &EvaluateArgs) -> &'static str {
    args.limits.unwrap_or_default().name()
}

/// Whether `e` is lethal for a joint's speed or torque.
fn over_a_limit(e: &Evaluation) -> bool {
    matches!(
        e.status,
        Status::Lethal(
            hoap_tasks::LethalReason::JointSpeed | hoap_tasks::LethalReason::JointTorque
        )
    )
}

/// The report's status and detail: a lethal reason with its data (the
/// joint, the time, the value and the limit) when it has them.
fn status_of(e: &Evaluation) -> (&'static str, String) {
    match e.status {
        Status::Ok => ("ok", String::new()),
        Status::Lethal(r) => {
            let mut detail = format!("{r:?}");
            if let Some(d) = &e.lethal {
                if let Some(j) = d.joint {
                    let name = JOINT_NAMES.get(j as usize).copied().unwrap_or("?");
                    write!(detail, ": {name}").expect("a String takes writes");
                }
                if let Some(t) = d.at_s {
                    write!(detail, " at {t:.3} s").expect("a String takes writes");
                }
                write!(detail, ", {:.3} over the limit {:.3}", d.value, d.limit)
                    .expect("a String takes writes");
            }
            ("lethal", detail)
        }
        Status::Fell { at_s } => ("fell", format!("at {at_s:.3} s")),
        Status::Error(k) => ("error", format!("{k:?}")),
    }
}

/// The names of a task's objectives and metrics, in its order.
fn value_names(d: &TaskDescription) -> Vec<String> {
    d.objectives
        .iter()
        .map(|o| o.name.clone())
        .chain(d.metrics.iter().map(|m| m.name.clone()))
        .collect()
}

/// Every objective and metric `e` has, by name (none of a lethal motion's
/// objectives: they are placeholders).
fn named_values(d: &TaskDescription, e: &Evaluation) -> serde_json::Map<String, serde_json::Value> {
    let measured = matches!(e.status, Status::Ok | Status::Fell { .. });
    value_names(d)
        .into_iter()
        .filter_map(|name| {
            let v = d.value(e, &name).filter(|v| measured && v.is_finite())?;
            Some((name, serde_json::Value::from(v)))
        })
        .collect()
}

fn print_report(out: &EvaluateReport, ctx: Context) -> Result<(), Failure> {
    if ctx.json {
        super::print_json(out)
    } else {
        println!("motion            {}", out.motion);
        println!("task              {}", out.task);
        println!("servo             {}", out.servo);
        println!("limits            {}", out.limits);
        if let Some(ball) = out.ball {
            println!("ball              {ball}");
        }
        println!("status            {} {}", out.status, out.detail);
        println!("fell              {}", out.fell);
        for name in &out.names {
            if let Some(v) = out.values.get(name).and_then(serde_json::Value::as_f64) {
                println!("{name:<31} {v:.4}");
            }
        }
        if out.task == "sit" {
            if let (Some(s), Some(yes)) = (out.seated_s, out.seated) {
                println!(
                    "seated            {} ({s:.3} s at the end)",
                    if yes { "yes" } else { "no" }
                );
            }
            match out.box_first_contact_s {
                Some(t) => println!("box_contact_s     {t:.3} (first waist-box contact)"),
                None => println!("box_contact_s     none"),
            }
        }
        if let Some(p) = &out.planned {
            println!("{}", p.line());
        }
        println!("sim_steps         {}", out.sim_steps);
        println!("cpu_s             {:.3}", out.cpu_s);
        Ok(())
    }
}

/// What the trace is of: `trace.toml` (the task) and `motion.toml` (the motion).
fn write_trace_source(
    dir: &Path,
    task: &str,
    servo: ServoProfile,
    ball: Option<BallProfile>,
    motion: &Motion,
) -> anyhow::Result<()> {
    let mut meta = trace_meta(dir, task, ("motion", TRACE_MOTION_FILE), servo);
    if let Some(ball) = ball {
        writeln!(meta, "ball = \"{}\"", ball.name())?;
    }
    for (name, text) in [
        (TRACE_FILE, meta),
        (TRACE_MOTION_FILE, motion.to_toml_string()),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// The text of a trace directory's trace.toml: what `dir` holds (`task`,
/// the key and file of its motion or group, and the servos).
pub(crate) fn trace_meta(
    dir: &Path,
    task: &str,
    (key, file): (&str, &str),
    servo: ServoProfile,
) -> String {
    format!(
        "# What `hoap-evo evaluate --trace` simulated; `hoap-evo view {}` shows it.\ntask = \"{task}\"\n{key} = \"{file}\"\nservo = \"{}\"\n",
        dir.display(),
        servo.name()
    )
}

/// The file that marks a trace directory.
pub(crate) const TRACE_FILE: &str = "trace.toml";
/// The motion of a trace directory.
pub(crate) const TRACE_MOTION_FILE: &str = "motion.toml";

/// Writes joints.csv (time, the 20 measured joint angles), root.csv (time,
/// root link position and quaternion x y z w, 9 decimals), ball.csv (time,
/// ball centre; kick scene), zmp.csv (time, measured ZMP, planned ZMP,
/// margin) and com.csv (time, measured and planned centre of mass, chest
/// speed).
fn write_trace(dir: &Path, report: &MotionReport) -> anyhow::Result<()> {
    write_trace_rows(dir, &report.trace, report.trajectory.as_ref())
}

/// [`write_trace`]'s files of `rows`, the planned columns from `trajectory`
/// (in the rows' frame).
pub(crate) fn write_trace_rows(
    dir: &Path,
    rows: &[TraceRow],
    trajectory: Option<&Trajectory>,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let planned = |i: usize| trajectory.and_then(|t: &Trajectory| t.frames.get(i + 1));
    let mut joints = String::from("time");
    for n in JOINT_NAMES {
        write!(joints, ",{n}")?;
    }
    joints.push('\n');
    let mut zmp =
        String::from("time,zmp_x,zmp_y,planned_zmp_x,planned_zmp_y,margin_m,foot_force_n\n");
    let mut com = String::from(
        "time,com_x,com_y,com_z,planned_com_x,planned_com_y,planned_com_z,chest_speed_mps,tilt_rad\n",
    );
    let mut root = String::from("time,x,y,z,qx,qy,qz,qw\n");
    let mut ball = String::from("time,x,y,z\n");
    for (
        i,
        TraceRow {
            reading: r,
            q,
            root: pose,
        },
    ) in rows.iter().enumerate()
    {
        let p = pose.translation.vector;
        let o = pose.rotation.coords;
        writeln!(
            root,
            "{:.3},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9}",
            r.time_s, p.x, p.y, p.z, o.x, o.y, o.z, o.w
        )?;
        if let Some((c, _)) = r.ball {
            writeln!(ball, "{:.3},{:.9},{:.9},{:.9}", r.time_s, c.x, c.y, c.z)?;
        }
        write!(joints, "{:.3}", r.time_s)?;
        for a in q {
            write!(joints, ",{a:.6}")?;
        }
        joints.push('\n');
        let (zx, zy) = r.zmp.map_or((f64::NAN, f64::NAN), |p| (p.x, p.y));
        let (pzx, pzy) = planned(i).map_or((f64::NAN, f64::NAN), |f| {
            (f.zmp_desired[0], f.zmp_desired[1])
        });
        let m = r.zmp_margin_m.unwrap_or(f64::NAN);
        writeln!(
            zmp,
            "{:.3},{zx:.6},{zy:.6},{pzx:.6},{pzy:.6},{m:.6},{:.4}",
            r.time_s, r.foot_force_n
        )?;
        let pc = planned(i).map_or([f64::NAN; 3], |f| f.com);
        writeln!(
            com,
            "{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.5},{:.5}",
            r.time_s,
            r.com.x,
            r.com.y,
            r.com.z,
            pc[0],
            pc[1],
            pc[2],
            r.chest_velocity.norm(),
            r.tilt_rad
        )?;
    }
    let mut files = vec![
        ("joints.csv", joints),
        ("root.csv", root),
        ("zmp.csv", zmp),
        ("com.csv", com),
    ];
    if rows.iter().any(|r| r.reading.ball.is_some()) {
        files.push(("ball.csv", ball));
    }
    for (name, text) in files {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
