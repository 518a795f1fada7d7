//! The kick task (the paper's §4.2): a ball lies in front of the right foot;
//! a genome (see `genome`, 41 genes) becomes a 7-keyframe motion, the pipeline
//! turns it into a balanced joint trajectory (infeasible -> lethal, with its
//! reason), and the simulation scores it: r, the ball's travel from its start
//! to where it comes to rest (rolled on alone after the motion, see
//! `hoap_sim::roll_to_rest`), to maximise, and Vmax, the chest link's
//! largest speed, to minimise. A fall is infeasible (`Status::Fell`).
//! Fitness (eq. 3): exp(-Vmax) + 1 - exp(-r), 0 for a fall.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::genome::{self, KickGenome};
use super::robust::{Aggregate, RobotResult, Robustness, combine};
use super::simulate;
use super::{
    Better, Fitness, Headline, MetricSpec, Objective, Quantity, Sense, TaskDescription, TaskError,
};
use crate::cpu::thread_cpu_seconds;
use hoap_evaluation::{ErrorKind, Evaluation, LethalReason, Status};
use hoap_pipeline::{JointVector, Motion, Trajectory};
use hoap_sim::Simulated;
use hoap_sim::{BallProfile, Props, SceneParams, ServoProfile};
use hoap_sim::{SimSettings, TraceRow};

pub(crate) const OBJECTIVES: &[Objective] = &[
    Objective {
        name: "ball_distance_m",
        sense: Sense::Maximise,
    },
    Objective {
        name: "chest_vmax_mps",
        sense: Sense::Minimise,
    },
];

/// The chest speed at which the robot falls, the paper's V_limit [m/s].
///
/// Determined empirically with `examples/v_limit.rs`. No kick of the genome
/// space fell in the simulation (98 random genomes around the seed, the
/// base kick sped up to 0.3x its tempo, with extreme waist leans: all stood
/// or were lethal; the chest speeds of those that stood reached 0.37 m/s),
/// so the limit was measured by pushing: the robot standing in the kick's
/// first pose was set moving as a whole at speed v and held its pose for
/// 2 s. It stands at 0.30 m/s and falls from 0.35 m/s forward and backward
/// (0.5 m/s sideways): V_limit = 0.35 m/s.
pub(crate) const V_LIMIT_MPS: f64 = 0.35;

/// The built-in base motion.
const KICK_TOML: &str = include_str!("../../../models/motions/kick.toml");

/// Everything an evaluator needs to score kicks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KickTask {
    /// Where the base motion came from.
    pub source: String,
    pub genome: KickGenome,
    /// Scene (with the ball), servos, fall detector.
    pub settings: SimSettings,
    /// The chest-speed limit V_limit [m/s]: the reference of the second
    /// objective (MOGA maximises V_limit - V_max) and of the hypervolume.
    pub v_limit_mps: f64,
    /// Robots that differ, each genome scored on all of them; `None`: the
    /// scene's nominal robot alone.
    pub robustness: Option<Robustness>,
    /// The joint speed and torque a plan may ask for (`[limits]`); `None`:
    /// unlimited, as the paper's planner.
    pub limits: Option<hoap_pipeline::JointLimits>,
}

/// An evaluated motion with what the command line reports besides the evaluation.
#[derive(Clone, Debug)]
pub struct MotionReport {
    pub evaluation: Evaluation,
    /// The pipeline's trajectory (absent if the motion was infeasible).
    pub trajectory: Option<Trajectory>,
    /// The recorded simulation, if asked for.
    pub trace: Vec<TraceRow>,
    /// The trajectory's worst planned joint speed and torque (absent if the
    /// motion was infeasible).
    pub planned: Option<hoap_pipeline::dynamics::PlannedPeaks>,
}

impl KickTask {
    /// The task on the built-in `kick.toml`.
    pub fn builtin() -> KickTask {
        let motion = Motion::from_toml_str(KICK_TOML, "built-in kick.toml")
            .expect("the built-in kick.toml parses");
        Self::from_motion(&motion, "built-in kick.toml")
            .expect("the built-in kick.toml is a valid kick base")
    }

    /// The task on a base motion file (4 keyframes).
    pub fn from_motion_file(path: &Path) -> Result<KickTask, TaskError> {
        let motion = Motion::load(path)?;
        Self::from_motion(&motion, &path.display().to_string())
    }

    /// The task on a base motion (4 keyframes).
    pub fn from_motion(motion: &Motion, source: &str) -> Result<KickTask, TaskError> {
        let traj = simulate::plan_motion(motion).map_err(|e| TaskError::infeasible(source, e))?;
        let genome =
            KickGenome::new(hoap_models::Robot::hoap1_ref(), motion, &traj).map_err(|message| {
                TaskError::BadBase {
                    source_name: source.into(),
                    message,
                }
            })?;
        Ok(KickTask {
            source: source.into(),
            genome,
            settings: SimSettings::new(SceneParams::kick()),
            v_limit_mps: V_LIMIT_MPS,
            robustness: None,
            limits: None,
        })
    }

    pub fn gene_count(&self) -> usize {
        genome::GENE_COUNT
    }

    pub fn seed_genome(&self) -> Option<Vec<f64>> {
        Some(self.genome.seed())
    }

    /// The motion a genome stands for (for `best.motion.toml`).
    pub fn decode_motion(&self, genes: &[f64]) -> Result<Motion, LethalReason> {
        self.genome.decode(genes)
    }

    /// The task with another chest-speed limit.
    pub fn with_v_limit(self, v_limit_mps: f64) -> KickTask {
        KickTask {
            v_limit_mps,
            ..self
        }
    }

    /// The task with other servos and another ball (the scene's ball, with
    /// its rolling resistance).
    pub fn with_models(mut self, servo: ServoProfile, ball: BallProfile) -> KickTask {
        self.settings = self.settings.with_servo(servo.params());
        self.settings.scene.props = Props::Ball(ball.params());
        self
    }

    /// The task with its plans held to `limits` (`None`: unlimited).
    pub fn with_limits(self, limits: Option<hoap_pipeline::JointLimits>) -> KickTask {
        KickTask { limits, ..self }
    }

    /// The task scored on `k` robots drawn with `seed` from `distribution`
    /// around its scene's robot (its servos as they are now: set them
    /// first), combined by `aggregate`; their pushes fall within the base
    /// motion's duration.
    pub fn with_robustness(
        mut self,
        distribution: &hoap_sim::RobotDistribution,
        seed: u64,
        k: usize,
        aggregate: Aggregate,
    ) -> KickTask {
        self.robustness = Some(self.robot_sample(distribution, seed, k, aggregate));
        self
    }

    /// The `k` robots [`Self::with_robustness`] scores on.
    pub fn robot_sample(
        &self,
        distribution: &hoap_sim::RobotDistribution,
        seed: u64,
        k: usize,
        aggregate: Aggregate,
    ) -> Robustness {
        let motion_s = self
            .genome
            .decode(&self.genome.seed())
            .map_or(0.0, |m| m.duration());
        Robustness::sample(
            distribution,
            self.settings.robot(),
            seed,
            k,
            motion_s,
            aggregate,
        )
    }

    /// r maximised, V_max minimised against V_limit; eq. 3; best r and least V_max.
    pub fn describe(&self) -> TaskDescription {
        TaskDescription {
            name: "kick".into(),
            gene_count: self.gene_count(),
            gene_names: genome::gene_names(),
            objectives: TaskDescription::objectives(OBJECTIVES, &[0.0, self.v_limit_mps]),
            has_hypervolume: true,
            fitness: Some(Fitness {
                formula: "eq. 3: exp(-V_max) + 1 - exp(-r), 0 for a fall".into(),
                metric: 0,
            }),
            headlines: vec![
                Headline::of(
                    "best",
                    "ball_distance_m",
                    Quantity::Objective(0),
                    "ball distance r [m]",
                    Better::Larger,
                ),
                Headline::of(
                    "least",
                    "chest_vmax_mps",
                    Quantity::Objective(1),
                    "chest V_max [m/s]",
                    Better::Smaller,
                ),
            ],
            metrics: kick_metrics(),
            robot_values: robot_values(self.robustness.as_ref(), OBJECTIVES),
            robot_count: self.robustness.as_ref().map_or(0, |r| r.robots.len()),
        }
    }

    /// Scores one genome.
    pub fn evaluate(&self, genes: &[f64]) -> Evaluation {
        let cpu0 = thread_cpu_seconds();
        let motion = match self.genome.decode(genes) {
            Ok(m) => m,
            Err(reason) => return Evaluation::rejected(Status::Lethal(reason), OBJECTIVES.len()),
        };
        let mut e = self.evaluate_motion(&motion, false).evaluation;
        e.cpu_s = thread_cpu_seconds() - cpu0;
        e
    }

    /// Simulates and scores a motion in the kick scene.
    pub fn evaluate_motion(&self, motion: &Motion, record: bool) -> MotionReport {
        evaluate_motion_with(
            &self.settings,
            self.limits,
            self.robustness.as_ref(),
            motion,
            record,
            OBJECTIVES,
            score_kick,
        )
    }
}

/// Converts, simulates and scores a motion with `score`: on the scene's
/// robot, or, with `robustness`, on each of its robots in a world of its
/// own, combined by its aggregate (the trace, if recorded, is the first
/// robot's).
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate_motion_with(
    settings: &SimSettings,
    limits: Option<hoap_pipeline::JointLimits>,
    robustness: Option<&Robustness>,
    motion: &Motion,
    record: bool,
    objectives: &[Objective],
    score: fn(&Measured) -> (Vec<f64>, Vec<f64>),
) -> MotionReport {
    let objective_count = objectives.len();
    let cpu0 = thread_cpu_seconds();
    let (traj, plan_report) = match simulate::plan_motion_full(motion, limits) {
        Ok(p) => (p.trajectory, p.report),
        Err(e) => {
            return MotionReport {
                evaluation: Evaluation {
                    lethal: e.data,
                    ..Evaluation::rejected(Status::Lethal(e.reason), objective_count)
                },
                trajectory: None,
                trace: Vec::new(),
                planned: None,
            };
        }
    };
    // Checked, and so computed, by the plan when it has limits.
    let planned = plan_report.peaks.unwrap_or_else(|| {
        hoap_pipeline::dynamics::planned_peaks(hoap_models::Robot::hoap1_ref(), &traj)
    });
    let inputs = simulate::simulation_inputs(&traj);
    let play =
        |s: &SimSettings, record| play(s, &traj, &inputs, &plan_report, planned, record, score);
    let failed = |traj| MotionReport {
        evaluation: Evaluation::rejected(Status::Error(ErrorKind::Failed), objective_count),
        trajectory: Some(traj),
        trace: Vec::new(),
        planned: Some(planned),
    };
    let Some(rb) = robustness else {
        let Some(mut one) = play(settings, record) else {
            return failed(traj);
        };
        let evaluation = simulate::finish(
            one.result.status,
            std::mem::take(&mut one.result.objectives),
            std::mem::take(&mut one.result.metrics),
            one.steps,
            thread_cpu_seconds() - cpu0,
        );
        return MotionReport {
            evaluation,
            trajectory: Some(traj),
            trace: one.trace,
            planned: Some(planned),
        };
    };
    // On the robots of `rb`, the plan made once.
    let mut results = Vec::with_capacity(rb.robots.len());
    let mut steps = 0;
    let mut trace = Vec::new();
    for k in 0..rb.robots.len() {
        let Some(one) = play(&rb.settings_of(settings, k), record && k == 0) else {
            return failed(traj);
        };
        steps += one.steps;
        if k == 0 {
            trace = one.trace;
        }
        results.push(one.result);
    }
    let (status, combined, metrics, per_robot) = combine(&results, objectives, rb.aggregate);
    let mut evaluation = simulate::finish(
        status,
        combined,
        metrics,
        steps,
        thread_cpu_seconds() - cpu0,
    );
    if !matches!(evaluation.status, Status::Error(_)) {
        evaluation.robots = per_robot;
    }
    MotionReport {
        evaluation,
        trajectory: Some(traj),
        trace,
        planned: Some(planned),
    }
}

/// One robot's play of a planned trajectory, scored by `score`.
struct Played {
    result: RobotResult,
    /// The robot's steps and the ball's roll.
    steps: u64,
    trace: Vec<TraceRow>,
}

/// Plays `traj` (whose simulation inputs are `inputs`) in `settings`'
/// world and scores it; `None` if the scene cannot be built.
fn play(
    settings: &SimSettings,
    traj: &Trajectory,
    (root, q0, frames): &(nalgebra::Isometry3<f64>, JointVector, Vec<JointVector>),
    plan_report: &hoap_pipeline::PlanReport,
    planned: hoap_pipeline::dynamics::PlannedPeaks,
    record: bool,
    score: fn(&Measured) -> (Vec<f64>, Vec<f64>),
) -> Option<Played> {
    let mut sim = simulate::simulate_one(settings, root, q0, frames, record).ok()?;
    let status = simulate::run_status(&sim.outcome);
    let measured = Measured {
        status,
        sim: &sim,
        trajectory: traj,
        max_zmp_error_m: plan_report.max_zmp_error_m,
        planned,
        toe_speed_planned_mps: sim.outcome.ball_contact.map_or(0.0, |c| {
            simulate::planned_toe_speed(&settings.robot().body, traj, c.step)
        }),
    };
    let (objectives, metrics) = score(&measured);
    Some(Played {
        result: RobotResult {
            status,
            objectives,
            metrics,
        },
        steps: sim.outcome.steps + sim.roll_steps,
        trace: std::mem::take(&mut sim.outcome.robots[0].trace),
    })
}

/// What a played motion measured, for a task's `score` to pick from.
pub(crate) struct Measured<'a> {
    pub status: Status,
    pub sim: &'a Simulated,
    pub trajectory: &'a Trajectory,
    /// Largest |desired - computed| ZMP of the pipeline after convergence [m].
    pub max_zmp_error_m: f64,
    /// The planned speed of the right toe just before it met the ball [m/s].
    pub toe_speed_planned_mps: f64,
    /// The plan's worst joint speed and torque.
    pub planned: hoap_pipeline::dynamics::PlannedPeaks,
}

impl Measured<'_> {
    /// The metrics every motion task reports, in [`motion_metrics`]' order.
    pub(crate) fn motion_values(&self) -> Vec<f64> {
        let o = self.sim.outcome.first();
        vec![
            o.max_tilt_rad,
            o.min_zmp_margin_m,
            self.max_zmp_error_m,
            self.trajectory.duration(),
            o.max_tracking_error_rad,
            self.planned.speed.value.abs(),
            self.planned.torque.value.abs(),
        ]
    }
}

/// The per-robot values of a task scored on several robots: each robot's
/// objectives, then whether it fell; none for the nominal robot alone.
pub(crate) fn robot_values(rb: Option<&Robustness>, objectives: &[Objective]) -> Vec<MetricSpec> {
    if rb.is_none() {
        return Vec::new();
    }
    let mut v: Vec<MetricSpec> = objectives
        .iter()
        .map(|o| MetricSpec::new(o.name, "", None, "this robot's objective"))
        .collect();
    v.push(MetricSpec::new(
        "fell",
        "",
        None,
        "1 if this robot fell, else 0",
    ));
    v
}

/// The metrics every motion task reports (see [`Measured::motion_values`]).
pub(crate) fn motion_metrics() -> Vec<MetricSpec> {
    vec![
        MetricSpec::new(
            "max_tilt_rad",
            "rad",
            Some(Better::Smaller),
            "largest lean of the chest link from vertical",
        ),
        MetricSpec::new(
            "min_zmp_margin_m",
            "m",
            Some(Better::Larger),
            "smallest signed margin of the measured ZMP inside the support polygon",
        ),
        MetricSpec::new(
            "max_zmp_error_m",
            "m",
            Some(Better::Smaller),
            "largest |desired - computed| ZMP of the pipeline after convergence",
        ),
        MetricSpec::new("duration_s", "s", None, "duration of the motion"),
        MetricSpec::new(
            "max_tracking_error_rad",
            "rad",
            Some(Better::Smaller),
            "largest |measured - planned| joint angle over the simulation",
        ),
        MetricSpec::new(
            "planned_max_joint_speed_rad_s",
            "rad/s",
            Some(Better::Smaller),
            "planned speed of the joint closest to (or furthest over) its speed limit",
        ),
        MetricSpec::new(
            "planned_max_joint_torque_nm",
            "N·m",
            Some(Better::Smaller),
            "planned torque, by inverse dynamics, of the joint closest to (or furthest over) its torque limit",
        ),
    ]
}

/// The motion metric called `name` (one of [`motion_metrics`]).
pub(crate) fn motion_metric(name: &str) -> MetricSpec {
    motion_metrics()
        .into_iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("{name} is not a motion metric"))
}

/// The kick's metrics: the fitness, the motion's, and the toe's speeds at the ball.
fn kick_metrics() -> Vec<MetricSpec> {
    let mut m = vec![MetricSpec::new(
        "fitness",
        "",
        Some(Better::Larger),
        "eq. 3: exp(-V_max) + 1 - exp(-r), 0 for a fall",
    )];
    m.extend(motion_metrics());
    m.push(MetricSpec::new(
        "toe_speed_planned_mps",
        "m/s",
        None,
        "planned speed of the right toe just before it met the ball",
    ));
    m.push(MetricSpec::new(
        "toe_speed_simulated_mps",
        "m/s",
        None,
        "simulated speed of the right toe just before it met the ball",
    ));
    m
}

/// The kick's objectives (r, Vmax) and metrics ([`kick_metrics`]; eq. 3's
/// fitness, 0 for a fall).
pub(crate) fn score_kick(m: &Measured) -> (Vec<f64>, Vec<f64>) {
    let r = m.sim.ball_distance_m;
    let v = m.sim.outcome.first().chest_vmax_mps;
    let fitness = if m.status == Status::Ok {
        (-v).exp() + 1.0 - (-r).exp()
    } else {
        0.0
    };
    let mut metrics = vec![fitness];
    metrics.extend(m.motion_values());
    metrics.push(m.toe_speed_planned_mps);
    metrics.push(m.sim.outcome.ball_contact.map_or(0.0, |c| c.toe_speed_mps));
    (vec![r, v], metrics)
}
