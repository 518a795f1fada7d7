//! Tasks: what an evaluator is asked to score. A [`TaskSpec`] reaches every
//! evaluator once per run (bincode-encoded); every request carries its
//! [`TaskSpec::hash`], so an evaluator never scores genes against a task it
//! does not hold. [`TaskSpec::evaluate`] is a pure function of (task, genes).

mod config;
mod cpu;
mod dance;
mod describe;
mod dtlz;
mod error;
mod genome;
mod genome_file;
pub mod group;
mod kick;
mod null;
mod population;
mod robust;
mod simulate;
mod sit;
pub mod stability;
mod zdt;

pub use config::{
    AggregateKind, DanceOptions, JointLimitsProfile, KickOptions, LimitsOptions, MAX_ROBOTS_SCALE,
    MAX_TRAINING_ROBOTS, MAX_V_LIMIT_MPS, MAX_ZDT_GENES, OptionError, RobotsOptions, SitOptions,
    TaskKind, TaskTables, ZdtOptions,
};
pub use cpu::thread_cpu_seconds;
pub use dance::DanceTask;
pub use describe::{
    Better, Fitness, Headline, MetricSpec, ObjectiveSpec, Quantity, Sense, TaskDescription,
};
pub use dtlz::{DTLZ2_REFERENCE, DtlzTask};
pub use error::TaskError;
pub use genome_file::{GenomeFile, SitGenesFile};
pub use hoap_evaluation::{ErrorKind, Evaluation, LethalDetail, LethalReason, Status};
pub use hoap_sim::{BallProfile, RobotDistribution, RobotParameters, RobotSample, ServoProfile};
pub use kick::{KickTask, MotionReport};
pub use null::NullTask;
pub use population::{ObjectiveSpread, PopulationSummary, QUANTILES};
pub use robust::{Aggregate, Robustness};
pub use simulate::{plan_motion, simulation_inputs};
pub use sit::{Interpolation, SitGenome, SitTask};
pub use zdt::{Zdt, ZdtTask};

use serde::{Deserialize, Serialize};

/// One objective of a task, in the order of `Evaluation::objectives`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Objective {
    pub name: &'static str,
    pub sense: Sense,
}

/// Everything an evaluator needs to know about the task of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TaskSpec {
    /// No work at all: measures the dispatch path.
    Null(null::NullTask),
    /// A benchmark problem of Zitzler, Deb and Thiele.
    Zdt(zdt::ZdtTask),
    /// Kick a ball: maximise its travel distance, minimise the chest link's peak speed.
    Kick(kick::KickTask),
    /// Sit on a box behind the robot.
    Sit(sit::SitTask),
    /// Dance in place: vary the arms and waist of a dance's keyframes.
    Dance(dance::DanceTask),
    /// DTLZ2 with three objectives (Deb, Thiele, Laumanns and Zitzler).
    Dtlz(dtlz::DtlzTask),
}

impl TaskSpec {
    /// The task's short name as used on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            TaskSpec::Null(_) => "null",
            TaskSpec::Zdt(t) => t.name(),
            TaskSpec::Dtlz(t) => t.name(),
            TaskSpec::Kick(_) => "kick",
            TaskSpec::Sit(_) => "sit",
            TaskSpec::Dance(_) => "dance",
        }
    }

    /// Number of genes of a genome; every gene lies in [0, 1].
    pub fn gene_count(&self) -> usize {
        match self {
            TaskSpec::Null(t) => t.gene_count(),
            TaskSpec::Zdt(t) => t.gene_count(),
            TaskSpec::Dtlz(t) => t.gene_count(),
            TaskSpec::Kick(t) => t.gene_count(),
            TaskSpec::Sit(t) => t.gene_count(),
            TaskSpec::Dance(t) => t.gene_count(),
        }
    }

    /// The objectives, in the order of `Evaluation::objectives`.
    pub fn objectives(&self) -> &'static [Objective] {
        match self {
            TaskSpec::Null(_) => null::OBJECTIVES,
            TaskSpec::Zdt(_) => zdt::OBJECTIVES,
            TaskSpec::Dtlz(_) => dtlz::OBJECTIVES,
            TaskSpec::Kick(_) => kick::OBJECTIVES,
            TaskSpec::Sit(_) => sit::OBJECTIVES,
            TaskSpec::Dance(_) => dance::OBJECTIVES,
        }
    }

    /// A genome that reproduces the task's base motion, if it has one: the
    /// search seeds its initial population from it.
    pub fn seed_genome(&self) -> Option<Vec<f64>> {
        match self {
            TaskSpec::Kick(t) => t.seed_genome(),
            TaskSpec::Sit(t) => t.seed_genome(),
            TaskSpec::Dance(t) => t.seed_genome(),
            TaskSpec::Null(_) | TaskSpec::Zdt(_) | TaskSpec::Dtlz(_) => None,
        }
    }

    /// Scores one genome. Pure: the same (task, genes) give bit-identical
    /// status, objectives, metrics and steps in any process. Never panics on
    /// bad genes: they become `Status::Lethal(BadGenome)`.
    pub fn evaluate(&self, genes: &[f64]) -> Evaluation {
        match self {
            TaskSpec::Null(t) => t.evaluate(genes),
            TaskSpec::Zdt(t) => t.evaluate(genes),
            TaskSpec::Dtlz(t) => t.evaluate(genes),
            TaskSpec::Kick(t) => t.evaluate(genes),
            TaskSpec::Sit(t) => t.evaluate(genes),
            TaskSpec::Dance(t) => t.evaluate(genes),
        }
    }

    /// How the task presents itself to a search (see [`TaskDescription`]).
    pub fn describe(&self) -> TaskDescription {
        match self {
            TaskSpec::Null(t) => t.describe(),
            TaskSpec::Zdt(t) => t.describe(),
            TaskSpec::Dtlz(t) => t.describe(),
            TaskSpec::Kick(t) => t.describe(),
            TaskSpec::Sit(t) => t.describe(),
            TaskSpec::Dance(t) => t.describe(),
        }
    }

    /// The keyframe motion a genome stands for, for the tasks whose genomes
    /// are motion files (`best.motion.toml`); `None` for the others.
    pub fn motion_of(&self, genes: &[f64]) -> Option<Result<hoap_pipeline::Motion, LethalReason>> {
        match self {
            TaskSpec::Kick(t) => Some(t.decode_motion(genes)),
            TaskSpec::Dance(t) => Some(t.decode_motion(genes)),
            // A sit genome is a joint-space spline, not a keyframe pose motion.
            TaskSpec::Sit(_) | TaskSpec::Zdt(_) | TaskSpec::Dtlz(_) | TaskSpec::Null(_) => None,
        }
    }

    /// Points of the true Pareto front (raw objective values), for the
    /// benchmark problems that have one (ZDT: 1,000 points; DTLZ2: the
    /// Das–Dennis lattice of 44 divisions, 1,035 points); `None` otherwise.
    pub fn true_front(&self) -> Option<Vec<Vec<f64>>> {
        match self {
            TaskSpec::Zdt(t) => Some(t.true_front(1000)),
            TaskSpec::Dtlz(t) => Some(t.true_front(44)),
            TaskSpec::Null(_) | TaskSpec::Kick(_) | TaskSpec::Sit(_) | TaskSpec::Dance(_) => None,
        }
    }

    /// Whether the task's genomes decode to keyframe-pose motions
    /// ([`TaskSpec::motion_of`] answers `Some`).
    pub fn genomes_are_motions(&self) -> bool {
        matches!(self, TaskSpec::Kick(_) | TaskSpec::Dance(_))
    }

    /// Plays a keyframe-pose motion as the task scores it, with the scene it
    /// is played in: the kick's and the dance's genomes are such motions, and
    /// the sit scores one in its scene; `None` for tasks without a robot.
    pub fn evaluate_motion(
        &self,
        motion: &hoap_pipeline::Motion,
        record: bool,
    ) -> Option<(MotionReport, hoap_sim::SceneParams)> {
        match self {
            TaskSpec::Kick(t) => Some((t.evaluate_motion(motion, record), t.settings.scene)),
            TaskSpec::Dance(t) => Some((t.evaluate_motion(motion, record), t.settings.scene)),
            TaskSpec::Sit(t) => Some((t.evaluate_motion(motion, record), t.settings.scene)),
            TaskSpec::Zdt(_) | TaskSpec::Dtlz(_) | TaskSpec::Null(_) => None,
        }
    }

    /// The robot task scored on the robots of `robustness` instead of its
    /// own (the kick and the dance); `None` for the other tasks.
    pub fn on_robots(&self, robustness: Robustness) -> Option<TaskSpec> {
        match self {
            TaskSpec::Kick(t) => Some(TaskSpec::Kick(KickTask {
                robustness: Some(robustness),
                ..t.clone()
            })),
            TaskSpec::Dance(t) => Some(TaskSpec::Dance(DanceTask {
                robustness: Some(robustness),
                ..t.clone()
            })),
            TaskSpec::Sit(_) | TaskSpec::Zdt(_) | TaskSpec::Dtlz(_) | TaskSpec::Null(_) => None,
        }
    }

    /// The `k` robots drawn with `seed` from `distribution` that `[robots]`
    /// would score this robot task's genomes on (their pushes timed within
    /// the task's base motion), combined by `aggregate`; `None` for the
    /// tasks scored on the nominal robot only.
    pub fn robot_sample(
        &self,
        distribution: &RobotDistribution,
        seed: u64,
        k: usize,
        aggregate: Aggregate,
    ) -> Option<Robustness> {
        match self {
            TaskSpec::Kick(t) => Some(t.robot_sample(distribution, seed, k, aggregate)),
            TaskSpec::Dance(t) => Some(t.robot_sample(distribution, seed, k, aggregate)),
            TaskSpec::Sit(_) | TaskSpec::Zdt(_) | TaskSpec::Dtlz(_) | TaskSpec::Null(_) => None,
        }
    }

    /// The robot a robot task's scene starts from (robots are drawn around
    /// it); `None` for the tasks without one.
    pub fn nominal_robot(&self) -> Option<&hoap_sim::RobotInstance> {
        match self {
            TaskSpec::Kick(t) => Some(t.settings.robot()),
            TaskSpec::Dance(t) => Some(t.settings.robot()),
            TaskSpec::Sit(t) => Some(t.settings.robot()),
            TaskSpec::Zdt(_) | TaskSpec::Dtlz(_) | TaskSpec::Null(_) => None,
        }
    }

    /// The task encoded for the wire (bincode 2, standard configuration).
    pub fn encode(&self) -> Vec<u8> {
        bincode::serde::encode_to_vec(self, bincode::config::standard())
            .expect("a TaskSpec is always encodable")
    }

    /// Decodes a task sent by [`TaskSpec::encode`].
    pub fn decode(bytes: &[u8]) -> Result<Self, bincode::error::DecodeError> {
        let (task, _) = bincode::serde::decode_from_slice(bytes, bincode::config::standard())?;
        Ok(task)
    }

    /// A stable 64-bit hash of the encoded task (FNV-1a), carried by every request.
    pub fn hash(&self) -> u64 {
        fnv1a(&self.encode())
    }
}

/// FNV-1a over bytes: small, stable across builds and platforms.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}
