//! The dance task: a dance in place (`models/motions/dance.toml`: weight
//! shifts onto each foot, arm swings, upper-body tilts) whose middle
//! keyframes' arms and waist attitude are evolved. Ten genes per middle
//! keyframe: the 8 arm joints (base value ± [`ARM_SPAN_RAD`]) and the waist's
//! roll and pitch (± [`WAIST_SPAN_RAD`]); gene 0.5 is the base motion. The
//! support sequence, footsteps, times and waist heights stay the dance's.
//! With `[dance] lift_genes = true` one more gene per middle single-support
//! keyframe, after all the others, sets how high its swing foot lifts: the
//! base height times [`LIFT_SCALE`] (0.2 to 1.8; gene 0.5: the base).
//!
//! Objectives: the arms' travel (the summed absolute change of the 8 arm
//! joints over the planned trajectory [rad], maximised: a livelier dance) and
//! the chest link's peak speed (minimised, reference `kick::V_LIMIT_MPS`: a
//! smooth one). A fall is infeasible. No scalar fitness: a task for MOGA and
//! NSGA-II.
//!
//! **A group dance** (`[dance] group`, a group file whose robots all play
//! one motion file): the genes vary that shared dance, and every robot of
//! the group plays it as its group file says (mirrored, later), all in one
//! world, on the group's robots (`[differ]`: robots that differ). The arms'
//! travel is the plan's (every robot's alike); the chest's speed is the
//! fastest robot's; a fall of any robot makes the genome `Fell`, robots
//! that would touch make it lethal (`RobotsCollide`). The motion metrics are
//! the worst robot's, then how many stand and the sync error; each robot's
//! chest speed and fall are its per-robot values.

use serde::{Deserialize, Serialize};

use super::kick::{Measured, MotionReport, evaluate_motion_with, motion_metrics, robot_values};
use super::robust::{Aggregate, Robustness};
use super::simulate::genome_ok;
use super::{Better, Headline, MetricSpec, Objective, Quantity, Sense, TaskDescription};
use crate::TaskError;
use crate::cpu::thread_cpu_seconds;
use crate::kick::V_LIMIT_MPS;
use hoap_evaluation::{ErrorKind, Evaluation, LethalReason, Status};
use hoap_pipeline::{Motion, Trajectory};
use hoap_sim::SceneParams;
use hoap_sim::SimSettings;

pub(crate) const OBJECTIVES: &[Objective] = &[
    Objective {
        name: "arm_travel_rad",
        sense: Sense::Maximise,
    },
    Objective {
        name: "chest_vmax_mps",
        sense: Sense::Minimise,
    },
];

/// How far a gene moves an arm joint from the dance's value [rad].
pub(crate) const ARM_SPAN_RAD: f64 = 0.6;
/// How far a gene moves the waist's roll or pitch from the dance's value [rad].
pub(crate) const WAIST_SPAN_RAD: f64 = 0.1;
/// Genes per middle keyframe.
const GENES_PER_KEYFRAME: usize = 10;
/// A lift gene's range: the swing foot's height is the base's times
/// `LIFT_SCALE.0 + gene * (LIFT_SCALE.1 - LIFT_SCALE.0)`.
pub(crate) const LIFT_SCALE: (f64, f64) = (0.2, 1.8);
/// The arm joints in URDF order (right arm 6-9, left arm 16-19).
const ARM_JOINTS: [usize; 8] = [6, 7, 8, 9, 16, 17, 18, 19];

/// The built-in dance.
const DANCE_TOML: &str = include_str!("../../../models/motions/dance.toml");

/// Everything an evaluator needs to score dances.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DanceTask {
    /// The dance whose middle keyframes are varied.
    pub base: Motion,
    /// Plain floor, servos, fall detector.
    pub settings: SimSettings,
    /// The joint speed and torque a plan may ask for (`[limits]`).
    pub limits: Option<hoap_pipeline::JointLimits>,
    /// The robots a genome is scored on (`[robots]`); `None`: the nominal one.
    pub robustness: Option<Robustness>,
    /// Danced by a group (`[dance] group`); `None`: by the scene's robot.
    pub group: Option<crate::group::Group>,
    /// The genes also set each middle single-support keyframe's foot lift
    /// (`[dance] lift_genes`).
    pub lift_genes: bool,
}

impl DanceTask {
    /// The task on the built-in `dance.toml`.
    pub fn builtin() -> DanceTask {
        DanceTask {
            base: Motion::from_toml_str(DANCE_TOML, "built-in dance.toml")
                .expect("the built-in dance.toml parses"),
            settings: SimSettings::new(SceneParams::plain()),
            limits: None,
            robustness: None,
            group: None,
            lift_genes: false,
        }
    }

    /// The dance of `group`, whose robots all play one motion file: that
    /// motion is the base (at least 3 keyframes, feasible for the group).
    pub fn on_group(group: crate::group::Group, source: &str) -> Result<DanceTask, TaskError> {
        let base = group.members[0].motion.clone();
        if let Some(m) = group.members.iter().find(|m| m.motion != base) {
            return Err(TaskError::BadBase {
                source_name: source.to_string(),
                message: format!(
                    "a group dance needs every robot to play one motion file: {} differs from {}",
                    m.motion_file, group.members[0].motion_file
                ),
            });
        }
        let task = DanceTask::on(base, source)?;
        group.plan(None).map_err(|e| TaskError::Infeasible {
            source_name: source.to_string(),
            reason: e.reason,
            time_s: e.time_s,
            detail: e.detail,
        })?;
        Ok(DanceTask {
            group: Some(group),
            ..task
        })
    }

    /// The dance task on `base`: a feasible motion of at least 3 keyframes,
    /// whose middle ones the genes vary.
    pub(crate) fn on(base: Motion, source: &str) -> Result<DanceTask, TaskError> {
        if base.keyframes.len() < 3 {
            return Err(TaskError::BadBase {
                source_name: source.to_string(),
                message: format!(
                    "a dance needs at least 3 keyframes (its middle ones are evolved), got {}",
                    base.keyframes.len()
                ),
            });
        }
        crate::simulate::plan_motion(&base).map_err(|e| TaskError::infeasible(source, e))?;
        Ok(DanceTask {
            base,
            ..DanceTask::builtin()
        })
    }

    pub fn gene_count(&self) -> usize {
        self.base.keyframes.len().saturating_sub(2) * GENES_PER_KEYFRAME + self.lifts().len()
    }

    /// The middle keyframes whose swing foot a lift gene sets (none without `lift_genes`).
    fn lifts(&self) -> Vec<usize> {
        if !self.lift_genes {
            return Vec::new();
        }
        let last = self.base.keyframes.len().saturating_sub(1);
        (1..last)
            .filter(|&k| self.base.keyframes[k].pose.support != hoap_pipeline::SupportType::Both)
            .collect()
    }

    /// The task whose genes also set the foot lifts (or not).
    pub fn with_lift_genes(self, lift_genes: bool) -> DanceTask {
        DanceTask { lift_genes, ..self }
    }

    /// The task with other servos.
    pub fn with_servo(mut self, servo: hoap_sim::ServoProfile) -> DanceTask {
        self.settings = self.settings.with_servo(servo.params());
        self
    }

    /// The task with its plans held to `limits` (`None`: unlimited).
    pub fn with_limits(self, limits: Option<hoap_pipeline::JointLimits>) -> DanceTask {
        DanceTask { limits, ..self }
    }

    /// The `k` robots drawn with `seed` from `distribution` around the
    /// scene's robot (set the servos first), combined by `aggregate`, that
    /// `[robots]` scores its genomes on; their pushes fall within the base
    /// dance.
    pub fn robot_sample(
        &self,
        distribution: &hoap_sim::RobotDistribution,
        seed: u64,
        k: usize,
        aggregate: Aggregate,
    ) -> Robustness {
        Robustness::sample(
            distribution,
            self.settings.robot(),
            seed,
            k,
            self.base.duration(),
            aggregate,
        )
    }

    /// The base dance itself.
    pub fn seed_genome(&self) -> Option<Vec<f64>> {
        Some(vec![0.5; self.gene_count()])
    }

    /// Arm travel maximised, V_max minimised; no fitness.
    pub fn describe(&self) -> TaskDescription {
        TaskDescription {
            name: "dance".into(),
            gene_count: self.gene_count(),
            gene_names: self.gene_names(),
            objectives: TaskDescription::objectives(OBJECTIVES, &[0.0, V_LIMIT_MPS]),
            has_hypervolume: true,
            fitness: None,
            headlines: vec![
                Headline {
                    column: "best_arm_travel_rad".into(),
                    key: "arm_travel_rad".into(),
                    label: "arm travel [rad]".into(),
                    quantity: Quantity::Objective(0),
                    better: Better::Larger,
                },
                Headline::of(
                    "least",
                    "chest_vmax_mps",
                    Quantity::Objective(1),
                    "chest V_max [m/s]",
                    Better::Smaller,
                ),
            ],
            metrics: match self.group {
                None => motion_metrics(),
                Some(_) => group_metrics(),
            },
            robot_values: match &self.group {
                None => robot_values(self.robustness.as_ref(), OBJECTIVES),
                Some(_) => vec![
                    MetricSpec::new("chest_vmax_mps", "m/s", None, "this robot's chest V_max"),
                    MetricSpec::new("fell", "", None, "1 if this robot fell, else 0"),
                ],
            },
            robot_count: match &self.group {
                None => self.robustness.as_ref().map_or(0, |r| r.robots.len()),
                Some(g) => g.members.len(),
            },
        }
    }

    /// The genes' names: `k1.r_shoulder_pitch` ... `k1.waist_pitch`, per
    /// middle keyframe, then `kK.lift` for each lift gene.
    fn gene_names(&self) -> Vec<String> {
        let middle = self.base.keyframes.len().saturating_sub(2);
        (1..=middle)
            .flat_map(|k| {
                ARM_JOINTS
                    .iter()
                    .map(|&j| hoap_models::JOINT_NAMES[j])
                    .chain(["waist_roll", "waist_pitch"])
                    .map(move |g| format!("k{k}.{g}"))
            })
            .chain(self.lifts().into_iter().map(|k| format!("k{k}.lift")))
            .collect()
    }

    /// The dance a genome stands for.
    pub fn decode_motion(&self, genes: &[f64]) -> Result<Motion, LethalReason> {
        if !genome_ok(genes, self.gene_count()) {
            return Err(LethalReason::BadGenome);
        }
        let mut motion = self.base.clone();
        let last = motion.keyframes.len() - 1;
        for (k, g) in motion.keyframes[1..last]
            .iter_mut()
            .zip(genes.chunks_exact(GENES_PER_KEYFRAME))
        {
            let shift = |gene: f64, span: f64| (2.0 * gene - 1.0) * span;
            let mut arms = k.pose.arms.to_array();
            for (a, &gene) in arms.iter_mut().zip(&g[..8]) {
                *a += shift(gene, ARM_SPAN_RAD);
            }
            k.pose.arms = hoap_pipeline::Arms::from_array(arms);
            k.pose.waist.roll_rad += shift(g[8], WAIST_SPAN_RAD);
            k.pose.waist.pitch_rad += shift(g[9], WAIST_SPAN_RAD);
        }
        let lift_genes = &genes[(last - 1) * GENES_PER_KEYFRAME..];
        for (k, &gene) in self.lifts().iter().zip(lift_genes) {
            motion.keyframes[*k].pose.swing.h_m *=
                LIFT_SCALE.0 + gene * (LIFT_SCALE.1 - LIFT_SCALE.0);
        }
        Ok(motion)
    }

    /// Scores one genome.
    pub fn evaluate(&self, genes: &[f64]) -> Evaluation {
        let cpu0 = thread_cpu_seconds();
        let motion = match self.decode_motion(genes) {
            Ok(m) => m,
            Err(reason) => return Evaluation::rejected(Status::Lethal(reason), OBJECTIVES.len()),
        };
        let mut e = self.evaluate_motion(&motion, false).evaluation;
        e.cpu_s = thread_cpu_seconds() - cpu0;
        e
    }

    /// Simulates and scores a dance on the plain floor (by the group, if
    /// the task has one: the trace is then robot 0's).
    pub fn evaluate_motion(&self, motion: &Motion, record: bool) -> MotionReport {
        if let Some(group) = &self.group {
            return self.evaluate_group(group, motion);
        }
        evaluate_motion_with(
            &self.settings,
            self.limits,
            self.robustness.as_ref(),
            motion,
            record,
            OBJECTIVES,
            score_dance,
        )
    }
}

impl DanceTask {
    /// The group's robots: the scene's robot, or drawn around it.
    pub fn group_robots(&self, group: &crate::group::Group) -> Vec<hoap_sim::RobotInstance> {
        group.instances(self.settings.robot())
    }

    /// Scores `motion` danced by every robot of `group`.
    fn evaluate_group(&self, group: &crate::group::Group, motion: &Motion) -> MotionReport {
        let cpu0 = thread_cpu_seconds();
        let n = OBJECTIVES.len();
        let group = group.with_motion(motion);
        let plan = match group.plan(self.limits) {
            Ok(p) => p,
            Err(e) => {
                return MotionReport {
                    evaluation: Evaluation {
                        lethal: e.data,
                        ..Evaluation::rejected(Status::Lethal(e.reason), n)
                    },
                    trajectory: None,
                    trace: Vec::new(),
                    planned: None,
                };
            }
        };
        let robots = self.group_robots(&group);
        let mut run = match crate::group::play(&group.settings(&robots), &plan) {
            Ok(run) => run,
            Err(_) => {
                return MotionReport {
                    evaluation: Evaluation::rejected(Status::Error(ErrorKind::Failed), n),
                    trajectory: plan.trajectories.first().cloned(),
                    trace: Vec::new(),
                    planned: plan.peaks.first().copied(),
                };
            }
        };
        let status = run.status;
        let worst = |f: fn(&crate::group::MemberResult) -> f64| {
            run.robots.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
        };
        let travel = if status == Status::Ok {
            arm_travel_rad(&plan.trajectories[0])
        } else {
            0.0
        };
        let objectives = vec![travel, worst(|r| r.chest_vmax_mps)];
        let metrics = vec![
            worst(|r| r.max_tilt_rad),
            run.robots
                .iter()
                .map(|r| r.min_zmp_margin_m)
                .fold(f64::INFINITY, f64::min),
            plan.max_zmp_error_m.iter().copied().fold(0.0, f64::max),
            plan.trajectories
                .iter()
                .map(Trajectory::duration)
                .fold(0.0, f64::max),
            worst(|r| r.max_tracking_error_rad),
            worst(|r| r.planned_max_joint_speed_rad_s),
            worst(|r| r.planned_max_joint_torque_nm),
            run.standing as f64,
            run.sync_error_s.unwrap_or(0.0),
        ];
        let mut evaluation = crate::simulate::finish(status, objectives, metrics, run.steps, 0.0);
        if !matches!(evaluation.status, Status::Error(_)) {
            evaluation.robots = run
                .robots
                .iter()
                .map(|r| vec![r.chest_vmax_mps, f64::from(u8::from(r.fell_at_s.is_some()))])
                .collect();
        }
        evaluation.cpu_s = thread_cpu_seconds() - cpu0;
        MotionReport {
            evaluation,
            trajectory: plan.trajectories.first().cloned(),
            trace: std::mem::take(&mut run.traces[0]),
            planned: plan.peaks.first().copied(),
        }
    }
}

/// A group dance's metrics: the motion metrics (the worst robot's), how
/// many robots stand and the sync error.
fn group_metrics() -> Vec<MetricSpec> {
    let mut m = motion_metrics();
    m.push(MetricSpec::new(
        "standing",
        "",
        Some(Better::Larger),
        "robots of the group that did not fall",
    ));
    m.push(MetricSpec::new(
        "sync_error_s",
        "s",
        Some(Better::Smaller),
        "largest spread of the standing robots' lags at one keyframe",
    ));
    m
}

/// The dance's objectives (the arms' travel, V_max) and the motion metrics.
/// A dance that did not stand keeps the ball-less scene's distance, 0, as its
/// first objective (it is infeasible: the search never reads it).
fn score_dance(m: &Measured) -> (Vec<f64>, Vec<f64>) {
    let travel = if m.status == Status::Ok {
        arm_travel_rad(m.trajectory)
    } else {
        m.sim.ball_distance_m
    };
    (
        vec![travel, m.sim.outcome.first().chest_vmax_mps],
        m.motion_values(),
    )
}

/// The summed absolute change of the arm joints over a trajectory [rad].
pub(crate) fn arm_travel_rad(traj: &Trajectory) -> f64 {
    traj.frames
        .windows(2)
        .map(|w| {
            ARM_JOINTS
                .iter()
                .map(|&j| (w[1].q[j] - w[0].q[j]).abs())
                .sum::<f64>()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seed_genome_is_the_base_dance_and_it_stands() {
        let task = DanceTask::builtin();
        assert_eq!(task.gene_count(), 30);
        let seed = task.seed_genome().unwrap();
        assert_eq!(task.decode_motion(&seed).unwrap(), task.base);
        let e = task.evaluate(&seed);
        assert_eq!(e.status, Status::Ok, "{e:?}");
        // The base dance swings its arms by several radians in all and keeps
        // the chest slower than the kick's fall limit.
        assert!(e.objectives[0] > 2.0, "arm travel {}", e.objectives[0]);
        assert!(
            e.objectives[1] > 0.0 && e.objectives[1] < V_LIMIT_MPS,
            "{e:?}"
        );
    }

    #[test]
    fn genes_move_the_arms_and_bad_genomes_are_lethal() {
        let task = DanceTask::builtin();
        let mut genes = vec![0.5; task.gene_count()];
        genes[0] = 1.0;
        let m = task.decode_motion(&genes).unwrap();
        let moved = m.keyframes[1].pose.arms.to_array()[0];
        let base = task.base.keyframes[1].pose.arms.to_array()[0];
        assert!((moved - base - ARM_SPAN_RAD).abs() < 1e-12);
        assert_eq!(
            task.decode_motion(&genes[1..]),
            Err(LethalReason::BadGenome)
        );
        genes[3] = f64::NAN;
        assert_eq!(
            task.evaluate(&genes).status,
            Status::Lethal(LethalReason::BadGenome)
        );
    }
}
