//! The sit task (the paper's §4.1): from standing, sit on a box behind the
//! robot. The genome is the paper's 8 genes: hip, knee and ankle pitch angles
//! (both legs alike) of an intermediate and a final pose, and the times of
//! those two poses. The joint keyframes (start, intermediate, final) are
//! interpolated by cubic splines (the paper's natural spline, but with zero
//! end slopes, as the pipeline does: the motion starts and ends at rest
//! instead of with a velocity step); every other joint keeps its starting
//! angle. No balance: the search itself has to find a motion that lands on the
//! box. Objectives, all minimised, of the paper's eq. 2: the chest's largest
//! lean θmax, its largest speed Vmax, and r, the distance from the waist link
//! to the box at the end; fitness = exp(-sin θmax) + exp(-Vmax) + 2 exp(-r),
//! 0 for a fall.
//!
//! The base motion (`models/motions/sit.toml`, standing to a deep squat) gives
//! the starting posture (its first frame) and the seed's intermediate pose
//! (its frame at half time); the seed's final pose is the paper's
//! ([`PAPER_FINAL_POSE`], hip and knee at 90°), and the final-pose genes stay
//! within [`FINAL_POSE_SPAN_RAD`] of it. The box (`hoap_sim::BoxParams`)
//! stands where the waist of that pose rests on it. A sitting robot is
//! measured by `hoap_sim::SimOutcome::seated_s`; `SitTask::simulate` also
//! plays a genome with linear interpolation (the paper's Fig. 16 baseline).

use std::path::Path;

use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

use super::kick::motion_metric;
use super::simulate::{self, gene_to, genome_ok, to_gene};
use super::{
    Better, Fitness, Headline, MetricSpec, Objective, Quantity, Sense, TaskDescription, TaskError,
};
use crate::cpu::thread_cpu_seconds;
use hoap_evaluation::{Evaluation, LethalReason, Status};
use hoap_pipeline::CubicSpline;
use hoap_pipeline::{JointVector, Motion};
use hoap_sim::SceneParams;
use hoap_sim::SimSettings;

pub(crate) const OBJECTIVES: &[Objective] = &[
    Objective {
        name: "max_tilt_rad",
        sense: Sense::Minimise,
    },
    Objective {
        name: "chest_vmax_mps",
        sense: Sense::Minimise,
    },
    Objective {
        name: "waist_box_distance_m",
        sense: Sense::Minimise,
    },
];

/// Genes of the sit task.
pub(crate) const GENE_COUNT: usize = 8;

/// Joint indices (URDF order) of the right and left hip pitch, knee, ankle pitch.
const RIGHT: [usize; 3] = [2, 3, 4];
const LEFT: [usize; 3] = [12, 13, 14];

/// The genes' names, in gene order.
const GENE_NAMES: [&str; GENE_COUNT] = [
    "middle.hip_pitch",
    "middle.knee",
    "middle.ankle_pitch",
    "final.hip_pitch",
    "final.knee",
    "final.ankle_pitch",
    "middle.time",
    "final.after_middle",
];

/// Gene ranges of the intermediate pose: hip pitch (negative = thigh
/// forward), knee (positive = bent), ankle pitch [rad], inside HOAP-1's
/// limits: the search is free to find how the weight moves back.
pub(crate) const ANGLE_RANGES: [(f64, f64); 3] = [(-1.8, 0.0), (0.0, 2.0), (-0.6, 0.6)];

/// The paper's final pose (its Fig. 14, designed by IEC): hip and knee pitch
/// at 90°, ankle at 0, so with the feet flat the waist stands upright over
/// horizontal thighs, and its pelvis rests on the box (`hoap_sim::BoxParams`).
pub(crate) const PAPER_FINAL_POSE: [f64; 3] = [
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    0.0,
];

/// How far the search may move each angle of the final pose from the
/// paper's [rad] (15°). The GA refines the IEC pose, as in the paper; it does
/// not replace it: over the full joint ranges it found deep forward-leaning
/// squats that balance on the feet with the waist a few mm above the box,
/// which eq. 2 scores as well as sitting (2 exp(-r) is 1.99 at r = 3 mm) and
/// whose chest never jolts. Within 15° the robot's centre of mass is behind
/// its heels for almost every final pose (4 cm at the paper's), so it can
/// only end still by sitting; the few that balance lean forward 0.35 rad or
/// more with the waist 2 cm or more above the box.
pub(crate) const FINAL_POSE_SPAN_RAD: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// Gene ranges of the final pose: the paper's ± [`FINAL_POSE_SPAN_RAD`].
pub(crate) const FINAL_RANGES: [(f64, f64); 3] = [
    (
        -std::f64::consts::FRAC_PI_2 - FINAL_POSE_SPAN_RAD,
        -std::f64::consts::FRAC_PI_2 + FINAL_POSE_SPAN_RAD,
    ),
    (
        std::f64::consts::FRAC_PI_2 - FINAL_POSE_SPAN_RAD,
        std::f64::consts::FRAC_PI_2 + FINAL_POSE_SPAN_RAD,
    ),
    (-FINAL_POSE_SPAN_RAD, FINAL_POSE_SPAN_RAD),
];

/// Intermediate time, and final minus intermediate time [s].
pub(crate) const TIME_RANGE: (f64, f64) = (0.5, 3.0);

/// How long the final pose is held after the motion [s]: the robot must be
/// seated for [`hoap_sim::SEATED_HOLD_S`] (1 s) at the end, and r is measured
/// at the end, so a robot still tipping back onto the box or off it after
/// the motion (contacts settle within about 0.1 s) is caught.
pub(crate) const HOLD_S: f64 = 1.5;

/// The built-in base motion.
const SIT_TOML: &str = include_str!("../../../models/motions/sit.toml");

/// Everything an evaluator needs to score sitting motions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SitTask {
    /// Where the base motion came from.
    pub source: String,
    /// The starting posture: joints and waist pose (the base motion's first frame).
    pub q_start: JointVector,
    pub waist_start: Isometry3<f64>,
    /// The genome of the base motion.
    pub seed: Vec<f64>,
    /// Scene (with the box), servos, fall detector.
    pub settings: SimSettings,
    /// The joint speed and torque a genome's trajectory may ask for
    /// (`[limits]`).
    pub limits: Option<hoap_pipeline::JointLimits>,
}

/// A decoded sit genome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SitGenome {
    /// Hip pitch, knee, ankle pitch of the intermediate pose [rad].
    pub middle: [f64; 3],
    /// Same for the final pose.
    pub last: [f64; 3],
    /// Times of the intermediate and final poses [s].
    pub t_middle: f64,
    pub t_last: f64,
}

impl SitTask {
    /// The task on the built-in `sit.toml`.
    pub fn builtin() -> SitTask {
        Self::from_motion_str(SIT_TOML, "built-in sit.toml")
            .expect("the built-in sit.toml is a valid sit base")
    }

    /// The task on a base motion file.
    pub fn from_motion_file(path: &Path) -> Result<SitTask, TaskError> {
        let motion = Motion::load(path)?;
        Self::from_motion(&motion, &path.display().to_string())
    }

    fn from_motion_str(text: &str, source: &str) -> Result<SitTask, TaskError> {
        let motion = Motion::from_toml_str(text, source)?;
        Self::from_motion(&motion, source)
    }

    /// The task on a base motion.
    pub fn from_motion(motion: &Motion, source: &str) -> Result<SitTask, TaskError> {
        let traj = simulate::plan_motion(motion).map_err(|e| TaskError::infeasible(source, e))?;
        let (Some(first), Some(last)) = (traj.frames.first(), traj.frames.last()) else {
            return Err(TaskError::BadBase {
                source_name: source.into(),
                message: "empty trajectory".into(),
            });
        };
        let mid = &traj.frames[traj.frames.len() / 2];
        let legs = |q: &JointVector| -> [f64; 3] {
            std::array::from_fn(|i| 0.5 * (q[RIGHT[i]] + q[LEFT[i]]))
        };
        let t_last = last.time_s.clamp(2.0 * TIME_RANGE.0, 2.0 * TIME_RANGE.1);
        let g = SitGenome {
            middle: legs(&mid.q),
            last: PAPER_FINAL_POSE,
            t_middle: t_last / 2.0,
            t_last,
        };
        let mut settings = SimSettings::new(SceneParams::sit());
        settings.hold_s = HOLD_S;
        Ok(SitTask {
            source: source.into(),
            q_start: first.q,
            waist_start: first.waist,
            seed: encode(&g),
            settings,
            limits: None,
        })
    }

    pub fn gene_count(&self) -> usize {
        GENE_COUNT
    }

    /// θmax, V_max and r, all minimised; eq. 2; the least waist-to-box distance.
    pub fn describe(&self) -> TaskDescription {
        TaskDescription {
            name: "sit".into(),
            gene_count: GENE_COUNT,
            gene_names: GENE_NAMES.iter().map(|n| n.to_string()).collect(),
            objectives: TaskDescription::objectives(OBJECTIVES, &[0.0; 3]),
            has_hypervolume: false,
            fitness: Some(Fitness {
                formula: "eq. 2: exp(-sin θmax) + exp(-V_max) + 2 exp(-r), 0 for a fall".into(),
                metric: 0,
            }),
            headlines: vec![Headline::of(
                "least",
                "waist_box_distance_m",
                Quantity::Objective(2),
                "waist to box r [m]",
                Better::Smaller,
            )],
            metrics: vec![
                MetricSpec::new(
                    "fitness",
                    "",
                    Some(Better::Larger),
                    "eq. 2: exp(-sin θmax) + exp(-V_max) + 2 exp(-r), 0 for a fall",
                ),
                motion_metric("min_zmp_margin_m"),
                motion_metric("duration_s"),
                motion_metric("max_tracking_error_rad"),
                motion_metric("planned_max_joint_speed_rad_s"),
                motion_metric("planned_max_joint_torque_nm"),
            ],
            robot_values: Vec::new(),
            robot_count: 0,
        }
    }

    pub fn seed_genome(&self) -> Option<Vec<f64>> {
        Some(self.seed.clone())
    }

    /// Decodes genes (which must be valid) into the two poses and times.
    pub fn decode(&self, genes: &[f64]) -> SitGenome {
        let t_middle = gene_to(genes[6], TIME_RANGE);
        SitGenome {
            middle: std::array::from_fn(|i| gene_to(genes[i], ANGLE_RANGES[i])),
            last: std::array::from_fn(|i| gene_to(genes[3 + i], FINAL_RANGES[i])),
            t_middle,
            t_last: t_middle + gene_to(genes[7], TIME_RANGE),
        }
    }

    /// The joint trajectory of a decoded genome, one frame per step after
    /// time 0, the keyframes joined by cubic splines (the task's motion).
    pub fn frames(&self, g: &SitGenome) -> Vec<JointVector> {
        self.frames_with(g, Interpolation::Spline)
    }

    /// The joint trajectory of a decoded genome with the keyframes joined by
    /// `interpolation`, one frame per step after time 0.
    pub fn frames_with(&self, g: &SitGenome, interpolation: Interpolation) -> Vec<JointVector> {
        let dt = self.settings.scene.step.dt;
        let times = [0.0, g.t_middle, g.t_last];
        let keys: [[f64; 3]; 3] = std::array::from_fn(|i| {
            let start = 0.5 * (self.q_start[RIGHT[i]] + self.q_start[LEFT[i]]);
            [start, g.middle[i], g.last[i]]
        });
        let splines: Vec<CubicSpline> = keys
            .iter()
            .map(|k| CubicSpline::clamped(&times, k, 0.0, 0.0))
            .collect();
        let n = (g.t_last / dt).round() as usize;
        (1..=n)
            .map(|k| {
                let t = k as f64 * dt;
                let mut q = self.q_start;
                for i in 0..3 {
                    let a = match interpolation {
                        Interpolation::Spline => splines[i].eval(t),
                        Interpolation::Linear => linear(&times, &keys[i], t),
                    };
                    q[RIGHT[i]] = a;
                    q[LEFT[i]] = a;
                }
                q
            })
            .collect()
    }

    /// Simulates a genome (which must pass [`SitTask::genes_ok`]) with its
    /// keyframes joined by `interpolation`; `record` keeps every step.
    pub fn simulate(
        &self,
        genes: &[f64],
        interpolation: Interpolation,
        record: bool,
    ) -> Result<hoap_sim::Simulated, hoap_sim::BodyError> {
        let frames = self.frames_with(&self.decode(genes), interpolation);
        simulate::simulate_one(
            &self.settings,
            &self.waist_start,
            &self.q_start,
            &frames,
            record,
        )
    }

    /// The planned motion of `frames` as a whole-body trajectory for the
    /// inverse dynamics (`hoap_pipeline::dynamics`): both feet stay where
    /// they start on the floor, so each frame's waist pose follows from the
    /// left foot's; the first frame is the start.
    pub fn planned_trajectory(&self, frames: &[JointVector]) -> hoap_pipeline::Trajectory {
        use hoap_models::Side;
        let robot = hoap_models::Robot::hoap1_ref();
        let foot = robot.foot_link(Side::Left);
        let start = robot.forward_kinematics(&self.waist_start, &self.q_start);
        let foot_world = start[foot];
        let dt = self.settings.scene.step.dt;
        let frame = |k: usize, q: &JointVector| {
            let in_waist = robot.forward_kinematics(&Isometry3::identity(), q)[foot];
            let waist = foot_world * in_waist.inverse();
            let poses = robot.forward_kinematics(&waist, q);
            let com = robot.center_of_mass(&poses);
            hoap_pipeline::Frame {
                time_s: k as f64 * dt,
                q: *q,
                waist,
                zmp_desired: [com.x, com.y],
                zmp_computed: [com.x, com.y],
                com: [com.x, com.y, com.z],
                support: hoap_pipeline::Support {
                    left: Some(robot.sole_pose(Side::Left, &poses)),
                    right: Some(robot.sole_pose(Side::Right, &poses)),
                },
            }
        };
        let frames = std::iter::once(&self.q_start)
            .chain(frames)
            .enumerate()
            .map(|(k, q)| frame(k, q))
            .collect();
        hoap_pipeline::Trajectory { dt, frames }
    }

    /// Whether `genes` is a sit genome: 8 finite genes in [0, 1].
    pub fn genes_ok(genes: &[f64]) -> bool {
        genome_ok(genes, GENE_COUNT)
    }

    /// The genes of a decoded genome (values outside the ranges are clamped).
    pub fn encode(g: &SitGenome) -> Vec<f64> {
        encode(g)
    }

    /// The task with its genomes' joint trajectories held to `limits`
    /// (`None`: unlimited).
    pub fn with_limits(self, limits: Option<hoap_pipeline::JointLimits>) -> SitTask {
        SitTask { limits, ..self }
    }

    /// The task with other servos.
    pub fn with_servo(mut self, servo: hoap_sim::ServoProfile) -> SitTask {
        self.settings = self.settings.with_servo(servo.params());
        self
    }

    /// Scores one genome.
    pub fn evaluate(&self, genes: &[f64]) -> Evaluation {
        let cpu0 = thread_cpu_seconds();
        if !genome_ok(genes, GENE_COUNT) {
            return Evaluation::rejected(Status::Lethal(LethalReason::BadGenome), OBJECTIVES.len());
        }
        let g = self.decode(genes);
        let planned = hoap_pipeline::dynamics::planned_peaks(
            hoap_models::Robot::hoap1_ref(),
            &self.planned_trajectory(&self.frames(&g)),
        );
        if let Some(Err(e)) = self.limits.map(|l| hoap_pipeline::check_peaks(&planned, l)) {
            return Evaluation {
                lethal: e.data,
                ..Evaluation::rejected(Status::Lethal(e.reason), OBJECTIVES.len())
            };
        }
        let sim = match self.simulate(genes, Interpolation::Spline, false) {
            Ok(s) => s,
            Err(_) => {
                return Evaluation::rejected(
                    Status::Error(crate::ErrorKind::Failed),
                    OBJECTIVES.len(),
                );
            }
        };
        let status = simulate::run_status(&sim.outcome);
        let steps = sim.outcome.steps;
        let o = sim.outcome.first();
        let r = sim.waist_box_distance_m;
        let fitness = if status == Status::Ok {
            (-o.max_tilt_rad.sin()).exp() + (-o.chest_vmax_mps).exp() + 2.0 * (-r).exp()
        } else {
            0.0
        };
        let metrics = vec![
            fitness,
            o.min_zmp_margin_m,
            g.t_last,
            o.max_tracking_error_rad,
            planned.speed.value.abs(),
            planned.torque.value.abs(),
        ];
        let objectives = vec![o.max_tilt_rad, o.chest_vmax_mps, r];
        simulate::finish(
            status,
            objectives,
            metrics,
            steps,
            thread_cpu_seconds() - cpu0,
        )
    }
}

/// How the three joint keyframes (start, intermediate, final) are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Cubic splines with zero end slopes: the task's motion.
    Spline,
    /// Straight lines in joint space: the baseline of the paper's Fig. 16
    /// (as Sony's SDR-4X interpolates poses).
    Linear,
}

/// The piecewise-linear interpolation of `values` at `times` (increasing),
/// evaluated at `t` (held flat outside).
fn linear(times: &[f64; 3], values: &[f64; 3], t: f64) -> f64 {
    if t <= times[0] {
        return values[0];
    }
    for k in 1..3 {
        if t <= times[k] {
            let span = times[k] - times[k - 1];
            let u = if span > 0.0 {
                (t - times[k - 1]) / span
            } else {
                1.0
            };
            return values[k - 1] + u * (values[k] - values[k - 1]);
        }
    }
    values[2]
}

/// Genes of a decoded genome (values outside the ranges are clamped).
pub(crate) fn encode(g: &SitGenome) -> Vec<f64> {
    let mut genes: Vec<f64> = (0..3)
        .map(|i| to_gene(g.middle[i], ANGLE_RANGES[i]))
        .collect();
    genes.extend((0..3).map(|i| to_gene(g.last[i], FINAL_RANGES[i])));
    genes.push(to_gene(g.t_middle, TIME_RANGE));
    genes.push(to_gene(g.t_last - g.t_middle, TIME_RANGE));
    genes
}

/// The sit objectives (θmax, Vmax, r) and metrics of a pose-keyframe
/// motion, as [`SitTask::describe`] names them (eq. 2's fitness, 0 for a fall).
fn score_sit(m: &super::kick::Measured) -> (Vec<f64>, Vec<f64>) {
    let o = m.sim.outcome.first();
    let r = m.sim.waist_box_distance_m;
    let fitness = if m.status == Status::Ok {
        (-o.max_tilt_rad.sin()).exp() + (-o.chest_vmax_mps).exp() + 2.0 * (-r).exp()
    } else {
        0.0
    };
    (
        vec![o.max_tilt_rad, o.chest_vmax_mps, r],
        vec![
            fitness,
            o.min_zmp_margin_m,
            m.trajectory.duration(),
            o.max_tracking_error_rad,
            m.planned.speed.value.abs(),
            m.planned.torque.value.abs(),
        ],
    )
}

impl SitTask {
    /// Simulates and scores a pose-keyframe motion in the sit scene.
    pub fn evaluate_motion(&self, motion: &Motion, record: bool) -> super::kick::MotionReport {
        super::kick::evaluate_motion_with(
            &self.settings,
            self.limits,
            None,
            motion,
            record,
            OBJECTIVES,
            score_sit,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seed_ends_in_the_papers_final_pose() {
        let task = SitTask::builtin();
        let g = task.decode(&task.seed);
        for (got, want) in g.last.iter().zip(PAPER_FINAL_POSE) {
            assert!((got - want).abs() < 1e-12, "{:?}", g.last);
        }
        assert!(g.t_middle < g.t_last);
        // Decoding the encoded genome gives it back.
        let again = task.decode(&SitTask::encode(&g));
        assert!((again.t_last - g.t_last).abs() < 1e-12);
        for i in 0..3 {
            assert!((again.middle[i] - g.middle[i]).abs() < 1e-12);
            assert!((again.last[i] - g.last[i]).abs() < 1e-12);
        }
        // The final-pose genes reach only the paper's pose ± 15°.
        let far = task.decode(&[1.0; GENE_COUNT]);
        assert!((far.last[1] - (PAPER_FINAL_POSE[1] + FINAL_POSE_SPAN_RAD)).abs() < 1e-12);
    }

    #[test]
    fn linear_interpolation_joins_the_keyframes_by_straight_lines() {
        let times = [0.0, 1.0, 3.0];
        let values = [0.0, 1.0, -1.0];
        assert_eq!(linear(&times, &values, -1.0), 0.0);
        assert!((linear(&times, &values, 0.5) - 0.5).abs() < 1e-12);
        assert!((linear(&times, &values, 1.0) - 1.0).abs() < 1e-12);
        assert!((linear(&times, &values, 2.0) - 0.0).abs() < 1e-12);
        assert_eq!(linear(&times, &values, 4.0), -1.0);
        // Both trajectories pass through the keyframes at their times.
        let task = SitTask::builtin();
        let g = task.decode(&task.seed);
        let dt = task.settings.scene.step.dt;
        let k = (g.t_middle / dt).round() as usize;
        for interpolation in [Interpolation::Spline, Interpolation::Linear] {
            let frames = task.frames_with(&g, interpolation);
            assert_eq!(frames.len(), (g.t_last / dt).round() as usize);
            let at = |q: &JointVector| [q[RIGHT[0]], q[RIGHT[1]], q[RIGHT[2]]];
            for i in 0..3 {
                assert!(
                    (at(&frames[k - 1])[i] - g.middle[i]).abs() < 1e-6,
                    "{interpolation:?}"
                );
                assert!((at(frames.last().unwrap())[i] - g.last[i]).abs() < 1e-9);
                assert_eq!(frames[k - 1][RIGHT[i]], frames[k - 1][LEFT[i]]);
            }
        }
    }
}
