//! The dance task: a dance in place (`models/motions/dance.toml`: weight
//! shifts onto each foot, arm swings, upper-body tilts) whose middle
//! keyframes' arms and waist attitude are evolved. Ten genes per middle
//! keyframe: the 8 arm joints (base value ± [`ARM_SPAN_RAD`]) and the waist's
//! roll and pitch (± [`WAIST_SPAN_RAD`]); gene 0.5 is the base motion. The
//! support sequence, footsteps, times and waist heights stay the dance's.
//!
//! Objectives: the arms' travel (the summed absolute change of the 8 arm
//! joints over the planned trajectory [rad], maximised: a livelier dance) and
//! the chest link's peak speed (minimised, reference `kick::V_LIMIT_MPS`: a
//! smooth one). A fall is infeasible. No scalar fitness: a task for MOGA and
//! NSGA-II.

use serde::{Deserialize, Serialize};

use super::kick::{Measured, MotionReport, evaluate_motion_with, motion_metrics, robot_values};
use super::robust::{Aggregate, Robustness};
use super::simulate::genome_ok;
use super::{Better, Headline, Objective, Quantity, Sense, TaskDescription};
use crate::cpu::thread_cpu_seconds;
use crate::kick::V_LIMIT_MPS;
use hoap_evaluation::{Evaluation, LethalReason, Status};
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
        }
    }

    pub fn gene_count(&self) -> usize {
        self.base.keyframes.len().saturating_sub(2) * GENES_PER_KEYFRAME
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
            metrics: motion_metrics(),
            robot_values: robot_values(self.robustness.as_ref(), OBJECTIVES),
            robot_count: self.robustness.as_ref().map_or(0, |r| r.robots.len()),
        }
    }

    /// The genes' names: `k1.r_shoulder_pitch` ... `k1.waist_pitch`, per middle keyframe.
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

    /// Simulates and scores a dance on the plain floor.
    pub fn evaluate_motion(&self, motion: &Motion, record: bool) -> MotionReport {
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
