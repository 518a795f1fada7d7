//! `hoap-evo view TARGET [--port P] [--host H] [--no-open] [--html OUT.html]`:
//! shows a motion file, a run directory or an `evaluate --trace` directory in
//! the browser (the `hoap-web` crate serves it). This file is the one place
//! that converts the project's types (the pipeline's trajectory, the
//! simulation's trace, a run's files) into hoap-web's plain data; every
//! import of the evaluator stays here.
//!
//! TARGET is checked before anything is served: a missing path, a motion
//! file that does not parse, a directory that is neither a run (config.toml)
//! nor a trace (trace.toml) is bad input (exit 2).

use std::collections::HashMap;
use std::fs;
use std::io::Write as _;
use std::net::IpAddr;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::anyhow;
use std::collections::BTreeMap;

use hoap_evaluation::{Evaluation, Status};
use hoap_models::{HOAP1_URDF, JOINT_NAMES, Robot};
use hoap_pipeline::support_polygon;
use hoap_pipeline::{Motion, PipelineSettings, Trajectory};
use hoap_sim::{Props, SceneParams, TraceRow};
use hoap_tasks::TaskSpec;
use hoap_tasks::{Better, Quantity, TaskDescription};
use hoap_tasks::{DanceTask, SitTask};
use hoap_tasks::{KickTask, MotionReport, Robustness};
use hoap_web::{
    ApiError, Ball, Beside, BoxProp, FrontMember, GenerationRow, GroupRobot, HeadlineInfo, Metric,
    Model, MotionData, Planned, RunData, Scene, ServeOptions, Simulated, Source, SupportSpan,
    ViewInfo, ViewKind,
};
use nalgebra::Isometry3;

use super::Context;
use super::evaluate::{TRACE_FILE, TRACE_MOTION_FILE};
use crate::cli::{MotionTask, ViewArgs};
use crate::error::{Failure, ResultExt};
use crate::interrupt;
use crate::run::{checkpoint, outputs, session};

pub(crate) fn run(args: &ViewArgs, _ctx: Context) -> Result<(), Failure> {
    let source = open(args)?;
    if let Some(out) = &args.html {
        return write_html(source.as_ref(), out);
    }
    let host: IpAddr = args.host.parse().map_err(|e| {
        Failure::Input(anyhow!(
            "--host {}: not an IP address: {e} (use 127.0.0.1, ::1 or 0.0.0.0)",
            args.host
        ))
    })?;
    hoap_web::HostPolicy::new(host, args.port, &args.allow_host)
        .map_err(|e| Failure::Input(anyhow!(e)))?;
    interrupt::install_handler();
    let open_browser = !args.no_open;
    let target = args.target.display().to_string();
    let options = ServeOptions {
        host,
        port: args.port,
        allow_hosts: args.allow_host.clone(),
        on_ready: Box::new(move |url: &str| {
            println!("hoap-evo view: serving {target} at {url} (Ctrl-C to stop)");
            let _ = std::io::stdout().flush();
            if open_browser {
                open_in_browser(url);
            }
        }),
        stop: Arc::new(interrupt::requested),
    };
    hoap_web::serve(source, options).map_err(|e| {
        Failure::Input(anyhow!("cannot listen on {}:{}: {e}", args.host, args.port))
    })?;
    tracing::info!("viewer stopped");
    Ok(())
}

pub(crate) fn open_in_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    };
    match std::process::Command::new(opener)
        .arg(url)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
    {
        Ok(_) => tracing::info!("opened {url} with {opener}"),
        Err(e) => eprintln!("could not open a browser ({opener}: {e}); open {url} yourself"),
    }
}

fn write_html(source: &dyn Source, out: &Path) -> Result<(), Failure> {
    let members: Vec<usize> = match source.view().kind {
        ViewKind::Motion => Vec::new(),
        ViewKind::Run => {
            let run = source.run().map_err(api_failure)?;
            if run.members_have_motions {
                run.front.iter().map(|m| m.index).collect()
            } else {
                Vec::new()
            }
        }
    };
    if !members.is_empty() {
        tracing::info!(
            "simulating the {} front members for the file",
            members.len()
        );
    }
    let bundle = hoap_web::bundle(source, &members).map_err(api_failure)?;
    let html = hoap_web::page::standalone(&bundle);
    fs::write(out, html)
        .map_err(|e| anyhow!("{}: cannot write: {e}", out.display()))
        .input()?;
    println!("hoap-evo view: wrote {}", out.display());
    Ok(())
}

fn api_failure(e: ApiError) -> Failure {
    match e {
        ApiError::Internal(m) => Failure::Internal(anyhow!(m)),
        ApiError::BadRequest(m)
        | ApiError::NotFound(m)
        | ApiError::Conflict(m)
        | ApiError::Unprocessable(m) => Failure::Input(anyhow!(m)),
    }
}

/// Opens TARGET as a motion file, a run directory or a trace directory.
fn open(args: &ViewArgs) -> Result<Arc<dyn Source>, Failure> {
    let (target, task) = (&args.target, args.task);
    let name = target.display().to_string();
    let meta = fs::metadata(target)
        .map_err(|e| anyhow!("{name}: {e}"))
        .input()?;
    if args.population.robots.is_some() && !meta.is_file() {
        return Err(Failure::Input(anyhow!(
            "--robots: {name} is not a motion file (only a motion file is played on robots that differ)"
        )));
    }
    if meta.is_file() && super::group::is_group_file(target) {
        if args.population.robots.is_some() {
            return Err(Failure::Input(anyhow!(
                "--robots: {name} is a group file; its robots are its own ([differ] draws them)"
            )));
        }
        let group = hoap_tasks::group::Group::load(target).input()?;
        let robots = group.instances(&hoap_sim::RobotInstance::hoap1());
        let data = group_data(&group, &robots, None, &name)
            .map_err(|e| anyhow!(e))
            .internal()?;
        return Ok(Arc::new(MotionSource::new(name.clone(), data)));
    }
    if meta.is_file() {
        let motion = Motion::load(target).input()?;
        let mut data = simulate_motion(&motion, task, &name);
        if let Some(n) = args.population.robots {
            let seed = args.population.seed.unwrap_or(0);
            data.beside = worst_beside(
                &motion,
                task,
                n as usize,
                seed,
                args.population.scale.unwrap_or(1.0),
            )?;
        }
        return Ok(Arc::new(MotionSource::new(name, data)));
    }
    if target.join(outputs::CONFIG_FILE).is_file() {
        return Ok(Arc::new(RunSource::open(target)?));
    }
    if target.join(TRACE_FILE).is_file() {
        let data = read_trace(target).input()?;
        return Ok(Arc::new(MotionSource::new(name, data)));
    }
    Err(Failure::Input(anyhow!(
        "{name}: neither a motion file, nor a run directory (no {}), nor an `evaluate --trace` directory (no {TRACE_FILE})",
        outputs::CONFIG_FILE
    )))
}

/// How far to the left of the nominal robot the worst one is drawn [m].
const BESIDE_OFFSET_M: f64 = 0.35;

/// `motion` played on `n` robots that differ, and the worst of them
/// simulated again with its trace recorded, to be drawn beside the nominal
/// robot; `None` if the motion is infeasible (no robot plays it).
fn worst_beside(
    motion: &Motion,
    task: MotionTask,
    n: usize,
    seed: u64,
    scale: f64,
) -> Result<Option<Beside>, Failure> {
    let spec = motion_task(task);
    let played = super::population::play(&spec, motion, n, seed, scale)?;
    let Some(summary) = &played.summary else {
        return Ok(None);
    };
    let worst = played.population.robots[summary.worst].clone();
    let one = Robustness {
        robots: vec![worst],
        aggregate: played.population.aggregate,
    };
    let robot_task = spec.on_robots(one).expect("a robot task");
    let (report, scene) = robot_task
        .evaluate_motion(motion, true)
        .expect("a motion task");
    let e = &report.evaluation;
    Ok(Some(Beside {
        label: format!(
            "worst of {n} robots (seed {seed}, ranges x {scale}): #{} · {} of {n} stand",
            summary.worst, summary.standing
        ),
        offset_m: [0.0, BESIDE_OFFSET_M],
        parameters: super::population::parameters_line(&summary.worst_parameters),
        simulated: simulated(&report.trace, &scene, e),
    }))
}

pub(crate) fn model() -> Model {
    Model {
        name: "hoap1".into(),
        urdf: HOAP1_URDF.to_string(),
        joint_names: JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        root_link: "waist".into(),
    }
}

/// A motion view (a motion file or a trace): the data is made once, before serving.
struct MotionSource {
    target: String,
    data: MotionData,
}

impl MotionSource {
    fn new(target: String, data: MotionData) -> Self {
        MotionSource { target, data }
    }
}

impl Source for MotionSource {
    fn view(&self) -> ViewInfo {
        ViewInfo {
            kind: ViewKind::Motion,
            title: self.data.title.clone(),
            target: self.target.clone(),
        }
    }
    fn model(&self) -> Model {
        model()
    }
    fn motion(&self) -> Result<MotionData, ApiError> {
        Ok(self.data.clone())
    }
    fn run(&self) -> Result<RunData, ApiError> {
        Err(ApiError::NotFound(
            "this view shows a motion, not a run".into(),
        ))
    }
    fn member(&self, _: usize) -> Result<MotionData, ApiError> {
        Err(ApiError::NotFound(
            "this view shows a motion, not a run".into(),
        ))
    }
}

// ---- a motion: plan and simulate ----

fn pose7(iso: &Isometry3<f64>) -> [f64; 7] {
    let p = iso.translation.vector;
    let q = iso.rotation.coords;
    [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Plans and simulates `motion` in `task`'s scene (about a second), logged.
pub(crate) fn simulate_motion(motion: &Motion, task: MotionTask, title: &str) -> MotionData {
    tracing::info!("{title}: planning and simulating the motion");
    let t0 = std::time::Instant::now();
    let spec = motion_task(task);
    let Some((report, scene)) = spec.evaluate_motion(motion, true) else {
        unreachable!("every motion task plays keyframe motions")
    };
    tracing::info!(
        "{title}: simulated {} steps in {:.2} s",
        report.trace.len(),
        t0.elapsed().as_secs_f64()
    );
    motion_data(
        motion,
        spec.name(),
        &spec.describe(),
        &scene,
        &report,
        title,
    )
}

/// The built-in task `--task` names, in which a motion file is played.
pub(crate) fn motion_task(task: MotionTask) -> TaskSpec {
    match task {
        MotionTask::Kick => TaskSpec::Kick(KickTask::builtin()),
        MotionTask::Sit => TaskSpec::Sit(SitTask::builtin()),
        MotionTask::Dance => TaskSpec::Dance(DanceTask::builtin()),
    }
}

fn motion_data(
    motion: &Motion,
    task: &str,
    description: &TaskDescription,
    scene: &SceneParams,
    report: &MotionReport,
    title: &str,
) -> MotionData {
    let e = &report.evaluation;
    let planned = report.trajectory.as_ref().map(planned);
    let simulated = (!report.trace.is_empty()).then(|| simulated(&report.trace, scene, e));
    MotionData {
        title: title.to_string(),
        task: task.to_string(),
        source_toml: Some(motion.to_toml_string()),
        keyframes: motion.keyframes.iter().map(|k| k.time_s).collect(),
        scene: scene_props(scene, report.trajectory.as_ref(), &report.trace),
        infeasible: match e.status {
            Status::Lethal(r) => Some(format!("{r:?}")),
            _ => None,
        },
        planned,
        simulated,
        metrics: metrics(description, e),
        beside: None,
        group: Vec::new(),
    }
}

/// The summary table: the task's objectives and metrics by name, each in
/// its unit, then the simulation's steps.
fn metrics(d: &TaskDescription, e: &Evaluation) -> Vec<Metric> {
    let measured = !e.metrics.is_empty();
    let objectives = d.objectives.iter().map(|o| (o.name.clone(), String::new()));
    let named = d.metrics.iter().map(|m| (m.name.clone(), m.unit.clone()));
    let mut v: Vec<Metric> = objectives
        .chain(named)
        .map(|(name, unit)| Metric {
            value: d.value(e, &name).filter(|_| measured).and_then(finite),
            name,
            unit,
        })
        .collect();
    v.push(Metric {
        name: "sim steps".into(),
        value: Some(e.sim_steps as f64),
        unit: String::new(),
    });
    v
}

fn planned(t: &Trajectory) -> Planned {
    let robot = Robot::hoap1();
    let mut support: Vec<SupportSpan> = Vec::new();
    for (i, f) in t.frames.iter().enumerate() {
        let polygon: Vec<[f64; 2]> = support_polygon(&f.support, &robot.sole).vertices;
        match support.last_mut() {
            Some(last) if last.polygon == polygon => last.to = i + 1,
            _ => support.push(SupportSpan {
                from: i,
                to: i + 1,
                polygon,
            }),
        }
    }
    let loads = hoap_pipeline::dynamics::joint_loads(&robot, t);
    let worst = |values: &[hoap_pipeline::JointVector], limit: &dyn Fn(usize) -> f64| {
        values
            .iter()
            .map(|v| {
                v.iter()
                    .enumerate()
                    .map(|(j, x)| (j, x.abs() / limit(j)))
                    .fold((0, 0.0), |best, c| if c.1 > best.1 { c } else { best })
            })
            .unzip::<usize, f64, Vec<usize>, Vec<f64>>()
    };
    let (speed_joint, speed_share) = worst(&loads.speed, &|j| robot.joints[j].velocity);
    let (torque_joint, torque_share) = worst(&loads.torque, &|j| robot.joints[j].effort);
    Planned {
        speed_joint,
        speed_share,
        torque_joint,
        torque_share,
        speed_limit: robot.joints.iter().map(|j| j.velocity).collect(),
        torque_limit: robot.joints.iter().map(|j| j.effort).collect(),
        dt: t.dt,
        time: t.frames.iter().map(|f| f.time_s).collect(),
        q: t.frames.iter().map(|f| f.q.as_slice().to_vec()).collect(),
        root: t.frames.iter().map(|f| pose7(&f.waist)).collect(),
        zmp_desired: t.frames.iter().map(|f| f.zmp_desired).collect(),
        zmp_computed: t.frames.iter().map(|f| f.zmp_computed).collect(),
        com: t.frames.iter().map(|f| f.com).collect(),
        support,
    }
}

fn status_text(e: &Evaluation) -> String {
    match e.status {
        Status::Ok => "ok".into(),
        Status::Lethal(r) => format!("lethal: {r:?}"),
        Status::Fell { at_s } => format!("fell at {at_s:.3} s"),
        Status::Error(k) => format!("error: {k:?}"),
    }
}

fn simulated(trace: &[TraceRow], scene: &SceneParams, e: &Evaluation) -> Simulated {
    let r = |f: fn(&TraceRow) -> f64| trace.iter().map(f).collect::<Vec<f64>>();
    Simulated {
        dt: scene.step.dt,
        time: r(|t| t.reading.time_s),
        q: trace.iter().map(|t| t.q.clone()).collect(),
        root: trace.iter().map(|t| pose7(&t.root)).collect(),
        cop: trace
            .iter()
            .map(|t| t.reading.zmp.map(|p| [p.x, p.y]))
            .collect(),
        zmp_margin_m: trace.iter().map(|t| t.reading.zmp_margin_m).collect(),
        chest_speed_mps: r(|t| t.reading.chest_velocity.norm()),
        tilt_rad: r(|t| t.reading.tilt_rad),
        com: trace
            .iter()
            .map(|t| [t.reading.com.x, t.reading.com.y, t.reading.com.z])
            .collect(),
        ball: trace
            .iter()
            .map(|t| t.reading.ball.map(|(c, _)| [c.x, c.y, c.z]))
            .collect(),
        status: status_text(e),
    }
}

/// The ball where the simulation put it; the box where `scene::insert_box`
/// puts it (behind the ankles of the first frame).
fn scene_props(scene: &SceneParams, t: Option<&Trajectory>, trace: &[TraceRow]) -> Scene {
    match scene.props {
        Props::None => Scene::default(),
        Props::Ball(b) => Scene {
            ball: trace
                .first()
                .and_then(|r| r.reading.ball)
                .map(|(c, _)| Ball {
                    centre: [c.x, c.y, c.z],
                    radius_m: b.radius_m,
                }),
            box_prop: None,
        },
        Props::Box(b) => {
            let ankle_x = t
                .and_then(|t| t.frames.first())
                .map(|f| {
                    [f.support.left, f.support.right]
                        .iter()
                        .flatten()
                        .map(|s| s.translation.vector.x)
                        .fold(f64::INFINITY, f64::min)
                })
                .filter(|x| x.is_finite())
                .unwrap_or(0.0);
            let [hx, hy] = b.half_extents_m;
            let hz = b.top_height_m / 2.0;
            Scene {
                ball: None,
                box_prop: Some(BoxProp {
                    centre: [ankle_x - b.behind_ankles_m - hx, 0.0, hz],
                    half_extents_m: [hx, hy, hz],
                }),
            }
        }
    }
}

// ---- a trace directory ----

/// A CSV file of numbers with a header: column name -> values (NaN -> None).
struct Csv {
    columns: HashMap<String, Vec<Option<f64>>>,
    rows: usize,
}

impl Csv {
    /// Reads a trace CSV (a header, then numbers) with the csv crate; an
    /// error names the file, the line and the column.
    fn read(path: &Path) -> anyhow::Result<Csv> {
        let mut reader =
            csv::Reader::from_path(path).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| anyhow!("{}: {e}", path.display()))?
            .iter()
            .map(str::to_string)
            .collect();
        if header.is_empty() {
            return Err(anyhow!("{}: empty", path.display()));
        }
        let mut cols: Vec<Vec<Option<f64>>> = vec![Vec::new(); header.len()];
        let mut rows = 0;
        for record in reader.records() {
            // The csv crate refuses a row whose length differs from the header's.
            let record = record.map_err(|e| anyhow!("{}: {e}", path.display()))?;
            let line = record.position().map_or(0, |p| p.line());
            for (c, cell) in record.iter().enumerate() {
                let v: f64 = cell.trim().parse().map_err(|_| {
                    anyhow!(
                        "{}:{line}: {cell:?} is not a number ({})",
                        path.display(),
                        header[c]
                    )
                })?;
                cols[c].push(finite(v));
            }
            rows += 1;
        }
        Ok(Csv {
            columns: header.into_iter().zip(cols).collect(),
            rows,
        })
    }

    fn col(&self, name: &str) -> anyhow::Result<&[Option<f64>]> {
        self.columns
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| anyhow!("no column {name}"))
    }

    fn num(&self, name: &str, i: usize) -> anyhow::Result<f64> {
        Ok(self.col(name)?[i].unwrap_or(f64::NAN))
    }
}

/// A trace directory: the simulation as written by `evaluate --trace`, and
/// the plan of its motion.toml.
fn read_trace(dir: &Path) -> anyhow::Result<MotionData> {
    let meta_path = dir.join(TRACE_FILE);
    let meta: toml::Table = fs::read_to_string(&meta_path)
        .map_err(|e| anyhow!("{}: {e}", meta_path.display()))?
        .parse()
        .map_err(|e| anyhow!("{}: {e}", meta_path.display()))?;
    let (task, scene) = match meta.get("task").and_then(|v| v.as_str()) {
        Some("kick") => ("kick", SceneParams::kick()),
        Some("sit") => ("sit", SceneParams::sit()),
        Some("dance") => ("dance", SceneParams::plain()),
        other => {
            return Err(anyhow!(
                "{}: task must be \"kick\", \"sit\" or \"dance\", got {other:?}",
                meta_path.display()
            ));
        }
    };
    if let Some(file) = meta.get("group") {
        let Some(file) = file.as_str() else {
            return Err(anyhow!(
                "{}: group must be a file name",
                meta_path.display()
            ));
        };
        return read_group_trace(dir, file);
    }
    let motion = Motion::load(dir.join(TRACE_MOTION_FILE))?;
    let plan = hoap_pipeline::plan(&Robot::hoap1(), &motion, &PipelineSettings::default()).ok();
    let sim = read_simulated(dir, &scene)?;
    let title = format!("{} (trace)", dir.display());
    let mut scene_data = scene_props(&scene, plan.as_ref().map(|p| &p.trajectory), &[]);
    if let (Some(b), Some(Some(first))) = (scene_data.ball.as_mut(), sim.ball.first()) {
        b.centre = *first;
    } else if let Props::Ball(b) = scene.props
        && let Some(Some(first)) = sim.ball.first()
    {
        scene_data.ball = Some(Ball {
            centre: *first,
            radius_m: b.radius_m,
        });
    }
    Ok(MotionData {
        title,
        task: task.into(),
        source_toml: Some(motion.to_toml_string()),
        keyframes: motion.keyframes.iter().map(|k| k.time_s).collect(),
        scene: scene_data,
        infeasible: None,
        planned: plan.as_ref().map(|p| planned(&p.trajectory)),
        simulated: Some(sim),
        metrics: Vec::new(),
        beside: None,
        group: Vec::new(),
    })
}

/// The recorded simulation of one robot's trace files in `dir` (joints.csv,
/// root.csv, zmp.csv, com.csv and ball.csv if any), stepped as `scene`.
fn read_simulated(dir: &Path, scene: &SceneParams) -> anyhow::Result<Simulated> {
    let joints = Csv::read(&dir.join("joints.csv"))?;
    let root = Csv::read(&dir.join("root.csv"))?;
    let zmp = Csv::read(&dir.join("zmp.csv"))?;
    let com = Csv::read(&dir.join("com.csv"))?;
    let ball = dir
        .join("ball.csv")
        .is_file()
        .then(|| Csv::read(&dir.join("ball.csv")))
        .transpose()?;
    let n = joints.rows;
    for (name, c) in [("root.csv", &root), ("zmp.csv", &zmp), ("com.csv", &com)] {
        if c.rows != n {
            return Err(anyhow!(
                "{}: {} rows, joints.csv has {n}",
                dir.join(name).display(),
                c.rows
            ));
        }
    }
    let mut sim = Simulated {
        dt: scene.step.dt,
        status: "from the trace".into(),
        ..Simulated::default()
    };
    for i in 0..n {
        sim.time.push(joints.num("time", i)?);
        sim.q.push(
            JOINT_NAMES
                .iter()
                .map(|j| joints.num(j, i))
                .collect::<anyhow::Result<_>>()?,
        );
        let mut p = [0.0; 7];
        for (k, c) in ["x", "y", "z", "qx", "qy", "qz", "qw"].iter().enumerate() {
            p[k] = root.num(c, i)?;
        }
        sim.root.push(p);
        let (zx, zy) = (zmp.col("zmp_x")?[i], zmp.col("zmp_y")?[i]);
        sim.cop.push(zx.zip(zy).map(|(x, y)| [x, y]));
        sim.zmp_margin_m.push(zmp.col("margin_m")?[i]);
        sim.chest_speed_mps.push(com.num("chest_speed_mps", i)?);
        sim.tilt_rad.push(com.num("tilt_rad", i)?);
        sim.com.push([
            com.num("com_x", i)?,
            com.num("com_y", i)?,
            com.num("com_z", i)?,
        ]);
        sim.ball.push(match &ball {
            Some(b) if i < b.rows => Some([b.num("x", i)?, b.num("y", i)?, b.num("z", i)?]),
            _ => None,
        });
    }
    Ok(sim)
}

/// A group's trace (`evaluate GROUP.toml --trace DIR`): the group file
/// `file` in `dir`, planned again, with robot K's recorded simulation from
/// `dir/robotK/`.
fn read_group_trace(dir: &Path, file: &str) -> anyhow::Result<MotionData> {
    let group = hoap_tasks::group::Group::load(dir.join(file))?;
    let scene = SceneParams::plain();
    let title = format!("{} (trace)", dir.display());
    let plan = group
        .plan(None)
        .map_err(|e| anyhow!("{}: {:?}: {}", dir.join(file).display(), e.reason, e.detail))?;
    let simulated = (0..group.members.len())
        .map(|k| read_simulated(&dir.join(format!("robot{k}")), &scene))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut data = group_view(&group, &plan, simulated, &title);
    data.scene = scene_props(&scene, plan.trajectories.first(), &[]);
    Ok(data)
}

// ---- a group ----

/// A group's robots (`robots[k]` at member k's place) played together, the
/// plans held to `limits`: robot 0 is the one shown first, every robot is in
/// `group`, its plan carried into the world by its place.
fn group_data(
    group: &hoap_tasks::group::Group,
    robots: &[hoap_sim::RobotInstance],
    limits: Option<hoap_pipeline::JointLimits>,
    title: &str,
) -> Result<MotionData, String> {
    let scene = SceneParams::plain();
    let plan = match group.plan(limits) {
        Ok(p) => p,
        Err(e) => {
            return Ok(MotionData {
                infeasible: Some(format!("{:?} at {:.3} s: {}", e.reason, e.time_s, e.detail)),
                ..group_header(group, title)
            });
        }
    };
    let run = hoap_tasks::group::play(&group.settings(robots), &plan)
        .map_err(|e| format!("{title}: cannot build the scene: {e}"))?;
    let sims = run
        .robots
        .iter()
        .zip(&run.traces)
        .map(|(r, trace)| {
            let status = match r.fell_at_s {
                Some(at_s) => Status::Fell { at_s },
                None => Status::Ok,
            };
            let e = Evaluation {
                status,
                ..Evaluation::ok(Vec::new())
            };
            simulated(trace, &scene, &e)
        })
        .collect();
    let mut data = group_view(group, &plan, sims, title);
    data.scene = scene_props(&scene, plan.trajectories.first(), &run.traces[0]);
    let metric = |name: &str, value: Option<f64>, unit: &str| Metric {
        name: name.into(),
        value,
        unit: unit.into(),
    };
    data.metrics = vec![
        metric("robots", Some(group.members.len() as f64), ""),
        metric("standing", Some(run.standing as f64), ""),
        metric("sync_error_s", run.sync_error_s, "s"),
        metric("due_spread_s", Some(run.due_spread_s), "s"),
    ];
    Ok(data)
}

/// A group's view before any robot is in it: its title, and robot 0's keyframes.
fn group_header(group: &hoap_tasks::group::Group, title: &str) -> MotionData {
    MotionData {
        title: title.to_string(),
        task: "dance".into(),
        source_toml: None,
        keyframes: group.members[0]
            .motion
            .keyframes
            .iter()
            .map(|k| k.time_s)
            .collect(),
        scene: Scene::default(),
        ..MotionData::default()
    }
}

/// The view of a planned group whose robots' simulations are `simulated`
/// (in member order): every robot labelled, its plan carried into the world
/// by its place; robot 0 is the motion shown first.
fn group_view(
    group: &hoap_tasks::group::Group,
    plan: &hoap_tasks::group::GroupPlan,
    simulated: Vec<Simulated>,
    title: &str,
) -> MotionData {
    let mut data = group_header(group, title);
    for (k, ((m, traj), sim)) in group
        .members
        .iter()
        .zip(&plan.trajectories)
        .zip(simulated)
        .enumerate()
    {
        let mut label = format!("robot {k}: {}", m.motion_file);
        if m.mirror {
            label.push_str(", mirrored");
        }
        if m.offset_s > 0.0 {
            label.push_str(&format!(", from {:.2} s", m.offset_s));
        }
        data.group.push(GroupRobot {
            label,
            planned: planned(&placed(traj, &m.placement)),
            simulated: sim,
        });
    }
    data.planned = data.group.first().map(|g| g.planned.clone());
    data.simulated = data.group.first().map(|g| g.simulated.clone());
    data
}

/// A trajectory in the robot's own frame carried into the world by its place.
pub(crate) fn placed(t: &Trajectory, place: &hoap_sim::Placement) -> Trajectory {
    let to = place.isometry();
    let point2 = |p: [f64; 2]| {
        let w = to * nalgebra::Point3::new(p[0], p[1], 0.0);
        [w.x, w.y]
    };
    let mut out = t.clone();
    for f in &mut out.frames {
        f.waist = to * f.waist;
        f.zmp_desired = point2(f.zmp_desired);
        f.zmp_computed = point2(f.zmp_computed);
        let c = to * nalgebra::Point3::from(f.com);
        f.com = [c.x, c.y, c.z];
        f.support.left = f.support.left.map(|p| to * p);
        f.support.right = f.support.right.map(|p| to * p);
    }
    out
}

// ---- a run directory ----

struct RunSource {
    dir: PathBuf,
    task: TaskSpec,
    task_name: String,
    algorithm: String,
    objectives: Vec<String>,
    generations: usize,
    /// Motions of front members, by the bits of their genes.
    cache: Mutex<HashMap<Vec<u64>, MotionData>>,
}

/// A front member as read from front.json or the checkpoint.
struct Member {
    genes: Vec<f64>,
    objectives: Vec<f64>,
    status: String,
    /// The task's metrics by name (front.json's, or the checkpoint's).
    metrics: BTreeMap<String, f64>,
}

impl RunSource {
    fn open(dir: &Path) -> Result<RunSource, Failure> {
        let (config, _) = session::read_run_config(dir).input()?;
        let task = super::run::build_task(&config)?;
        let d = task.describe();
        // An objective is labelled as the headline that reads it, else by its name.
        let objectives = d
            .objectives
            .iter()
            .enumerate()
            .map(|(i, o)| {
                d.headlines
                    .iter()
                    .find(|h| h.quantity == Quantity::Objective(i))
                    .map_or_else(|| o.name.clone(), |h| h.label.clone())
            })
            .collect();
        Ok(RunSource {
            dir: dir.to_path_buf(),
            task_name: config.task.name().to_string(),
            algorithm: config.algorithm.name().to_string(),
            task,
            objectives,
            generations: config.generations,
            cache: Mutex::new(HashMap::new()),
        })
    }

    fn checkpoint(&self) -> Option<checkpoint::Checkpoint> {
        let path = self.dir.join(checkpoint::FILE_NAME);
        let bytes = fs::read(&path).ok()?;
        match checkpoint::decode(&bytes, &path) {
            Ok(c) => Some(c),
            Err(e) => {
                // Being replaced right now, or damaged: the next poll retries.
                tracing::debug!("{e}");
                None
            }
        }
    }

    /// The final front (front.json) if the run is over, else the checkpoint's archive.
    fn front(&self) -> Result<(bool, Vec<Member>), ApiError> {
        let path = self.dir.join("front.json");
        if path.is_file() {
            let text = fs::read_to_string(&path)
                .map_err(|e| ApiError::Internal(format!("{}: {e}", path.display())))?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| ApiError::Internal(format!("{}: {e}", path.display())))?;
            let members = v["front"]
                .as_array()
                .map(|a| a.as_slice())
                .unwrap_or(&[])
                .iter()
                .map(|m| Member {
                    genes: floats(&m["genes"]),
                    objectives: floats(&m["objectives"]),
                    status: match &m["status"] {
                        serde_json::Value::String(s) => s.to_lowercase(),
                        serde_json::Value::Object(o) => {
                            o.keys().next().cloned().unwrap_or_default().to_lowercase()
                        }
                        _ => String::new(),
                    },
                    metrics: serde_json::from_value(m["metrics"].clone()).unwrap_or_default(),
                })
                .collect();
            return Ok((true, members));
        }
        let description = self.task.describe();
        let members = self
            .checkpoint()
            .map(|c| {
                c.search
                    .archive
                    .sorted()
                    .into_iter()
                    .map(|i| Member {
                        status: status_text(&i.evaluation)
                            .split(':')
                            .next()
                            .unwrap_or("")
                            .to_string(),
                        objectives: i.evaluation.objectives.clone(),
                        metrics: description
                            .metrics
                            .iter()
                            .map(|m| m.name.clone())
                            .zip(i.evaluation.metrics.iter().copied())
                            .collect(),
                        genes: i.genes,
                    })
                    .collect()
            })
            .unwrap_or_default();
        Ok((false, members))
    }

    /// generations.csv's rows, and the archive hypervolume of each generation.
    fn generations(&self) -> Result<(Vec<GenerationRow>, Vec<Option<f64>>), ApiError> {
        let path = self.dir.join("generations.csv");
        if !path.exists() {
            return Ok((Vec::new(), Vec::new()));
        }
        let text = fs::read_to_string(&path)
            .map_err(|e| ApiError::Internal(format!("{}: {e}", path.display())))?;
        // Columns by name (generations.csv's columns depend on the task);
        // a line being written may be cut short: skipped until the next poll.
        let mut reader = csv::ReaderBuilder::new()
            .flexible(true)
            .from_reader(text.as_bytes());
        let header = reader
            .headers()
            .map_err(|e| ApiError::Internal(format!("{}: {e}", path.display())))?
            .clone();
        let column = |name: &str| header.iter().position(|h| h == name);
        let headlines: Vec<String> = self
            .task
            .describe()
            .headlines
            .into_iter()
            .map(|h| h.column)
            .collect();
        let mut rows = Vec::new();
        let mut archive_hypervolume = Vec::new();
        for record in reader.records() {
            let Ok(c) = record else { continue };
            if c.len() < header.len() {
                continue;
            }
            let cell = |name: &str| column(name).and_then(|i| c.get(i));
            let int = |name: &str| cell(name).and_then(|v| v.parse::<usize>().ok());
            let opt = |name: &str| {
                cell(name)
                    .and_then(|v| v.parse::<f64>().ok())
                    .and_then(finite)
            };
            let (Some(generation), Some(island), Some(evaluations)) =
                (int("generation"), int("island"), int("evaluations"))
            else {
                continue;
            };
            // One value per generation, repeated on every island's row.
            if archive_hypervolume.len() == generation {
                archive_hypervolume.push(opt("archive_hypervolume"));
            }
            rows.push(GenerationRow {
                generation,
                island,
                evaluations,
                best_fitness: opt("best_fitness"),
                headlines: headlines.iter().map(|c| opt(c)).collect(),
                hypervolume: opt("hypervolume"),
                feasible: int("feasible").unwrap_or(0),
                lethal: int("lethal").unwrap_or(0),
                fallen: int("fallen").unwrap_or(0),
                errors: int("errors").unwrap_or(0),
            });
        }
        Ok((rows, archive_hypervolume))
    }
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default()
}

impl Source for RunSource {
    fn view(&self) -> ViewInfo {
        ViewInfo {
            kind: ViewKind::Run,
            title: format!(
                "{} ({} {})",
                self.dir.display(),
                self.task_name,
                self.algorithm
            ),
            target: self.dir.display().to_string(),
        }
    }

    fn model(&self) -> Model {
        model()
    }

    fn motion(&self) -> Result<MotionData, ApiError> {
        Err(ApiError::NotFound(
            "this view shows a run; ask for /api/run/member/{index}".into(),
        ))
    }

    fn run(&self) -> Result<RunData, ApiError> {
        let (generations, archive_hypervolume) = self.generations()?;
        let (finished, members) = self.front()?;
        let d = self.task.describe();
        let front = members
            .iter()
            .enumerate()
            .map(|(index, m)| FrontMember {
                index,
                objectives: m.objectives.clone(),
                status: m.status.clone(),
                fitness: m.metrics.get("fitness").copied(),
            })
            .collect();
        let axis = |i: usize| self.objectives.get(i).cloned().unwrap_or_default();
        Ok(RunData {
            title: self.view().title,
            task: self.task_name.clone(),
            algorithm: self.algorithm.clone(),
            objectives: self.objectives.clone(),
            headlines: d
                .headlines
                .iter()
                .map(|h| HeadlineInfo {
                    column: h.column.clone(),
                    label: h.label.clone(),
                    larger_is_better: h.better == Better::Larger,
                })
                .collect(),
            has_fitness: d.fitness.is_some(),
            has_hypervolume: d.has_hypervolume,
            finished,
            planned_generations: self.generations,
            generations,
            archive_hypervolume,
            front,
            members_have_motions: self.task.genomes_are_motions(),
            front_axes: [axis(0), axis(1)],
        })
    }

    fn member(&self, index: usize) -> Result<MotionData, ApiError> {
        if !self.task.genomes_are_motions() {
            return Err(ApiError::NotFound(format!(
                "the {} task's genomes are not keyframe motions",
                self.task_name
            )));
        }
        let (_, members) = self.front()?;
        let m = members.get(index).ok_or_else(|| {
            ApiError::NotFound(format!(
                "no front member {index}: the front has {}",
                members.len()
            ))
        })?;
        let key: Vec<u64> = m.genes.iter().map(|g| g.to_bits()).collect();
        if let Some(d) = self.cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
            return Ok(d);
        }
        let motion = match self.task.motion_of(&m.genes) {
            Some(Ok(motion)) => motion,
            Some(Err(r)) => {
                return Err(ApiError::Internal(format!(
                    "front member {index} does not decode: {r:?}"
                )));
            }
            None => unreachable!("checked above: the task's genomes are motions"),
        };
        let description = self.task.describe();
        let shown: Vec<String> = description
            .objectives
            .iter()
            .zip(&m.objectives)
            .map(|(o, v)| format!("{} {v:.3}", o.name))
            .collect();
        let title = format!(
            "front member {index} of {} ({})",
            self.dir.display(),
            shown.join(", ")
        );
        tracing::info!("{title}: planning and simulating");
        if let TaskSpec::Dance(d) = &self.task
            && let Some(g) = &d.group
        {
            // A group dance's member: the whole group dancing it.
            let g = g.with_motion(&motion);
            let data = group_data(&g, &d.group_robots(&g), d.limits, &title)
                .map_err(ApiError::Internal)?;
            if let Ok(mut c) = self.cache.lock() {
                c.insert(key, data.clone());
            }
            return Ok(data);
        }
        let Some((report, scene)) = self.task.evaluate_motion(&motion, true) else {
            unreachable!("a task whose genomes are motions plays them")
        };
        let data = motion_data(
            &motion,
            &self.task_name,
            &description,
            &scene,
            &report,
            &title,
        );
        if let Ok(mut c) = self.cache.lock() {
            c.insert(key, data.clone());
        }
        Ok(data)
    }
}
