//! Which task a run optimises and its options, as a run configuration names
//! them (`task = "kick"`, `[kick] motion = ...`), and building the
//! [`TaskSpec`] they describe. Every task is listed here once
//! ([`TaskKind::ALL`]), and every table of a configuration that belongs to
//! the tasks once ([`TaskTables`]: read, checked and written here), so the
//! coordinator's command line and configuration know the tasks without
//! naming them.

use std::path::{Path, PathBuf};

use hoap_sim::{BallProfile, RobotDistribution, ServoProfile};
use serde::{Deserialize, Serialize};

use crate::dance::DanceTask;
use crate::dtlz::{self, DtlzTask};
use crate::kick::{self, KickTask};
use crate::robust::Aggregate;
use crate::sit::SitTask;
use crate::zdt::{self, Zdt, ZdtTask};
use crate::{TaskError, TaskSpec};

/// Which problem a run optimises (by default the kick).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskKind {
    #[default]
    Kick,
    Sit,
    Dance,
    Zdt1,
    Zdt2,
    Zdt3,
    Zdt4,
    Zdt6,
    Dtlz2,
}

impl TaskKind {
    /// Every task, in the order the command line lists them.
    pub const ALL: [TaskKind; 9] = [
        TaskKind::Kick,
        TaskKind::Sit,
        TaskKind::Dance,
        TaskKind::Zdt1,
        TaskKind::Zdt2,
        TaskKind::Zdt3,
        TaskKind::Zdt4,
        TaskKind::Zdt6,
        TaskKind::Dtlz2,
    ];

    /// Its name in configurations and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::Kick => "kick",
            TaskKind::Sit => "sit",
            TaskKind::Dance => "dance",
            TaskKind::Zdt1 => "zdt1",
            TaskKind::Zdt2 => "zdt2",
            TaskKind::Zdt3 => "zdt3",
            TaskKind::Zdt4 => "zdt4",
            TaskKind::Zdt6 => "zdt6",
            TaskKind::Dtlz2 => "dtlz2",
        }
    }

    /// The task called `name`.
    ///
    /// ```
    /// use hoap_tasks::TaskKind;
    /// assert_eq!(TaskKind::from_name("sit"), Some(TaskKind::Sit));
    /// assert_eq!(TaskKind::from_name("walk"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<TaskKind> {
        TaskKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// `[kick]`: options of the kick task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KickOptions {
    /// Base motion (4 keyframes) the genome is ranged around and seeded from;
    /// absent: the built-in models/motions/kick.toml.
    pub motion: Option<PathBuf>,
    /// Chest-speed limit V_limit [m/s]: MOGA maximises V_limit - V_max, and
    /// it bounds the hypervolume.
    pub v_limit_mps: f64,
    /// The joint servos: `hoap1` (the real robot's limits, the default) or
    /// `paper` (no torque or speed limit, as the paper's simulation).
    pub servo: ServoProfile,
    /// The ball and the floor it rolls on: `toy` (the default) or `golf`.
    pub ball: BallProfile,
}

impl Default for KickOptions {
    fn default() -> Self {
        KickOptions {
            motion: None,
            v_limit_mps: kick::V_LIMIT_MPS,
            servo: ServoProfile::default(),
            ball: BallProfile::default(),
        }
    }
}

/// `[sit]`: options of the sitting task.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SitOptions {
    /// Standing-to-squat motion the genome is seeded from; absent: the
    /// built-in models/motions/sit.toml.
    pub motion: Option<PathBuf>,
    /// The joint servos: `hoap1` (the default) or `paper`.
    pub servo: ServoProfile,
}

/// `[dance]`: options of the dance task.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DanceOptions {
    /// The dance whose middle keyframes' arms and waist are evolved (at least
    /// 3 keyframes; 10 genes per middle keyframe); absent: the built-in
    /// models/motions/dance.toml.
    pub motion: Option<PathBuf>,
    /// A group file whose robots all play one motion file: the group dances
    /// it, and that motion is the base (instead of `motion`).
    pub group: Option<PathBuf>,
    /// The joint servos: `hoap1` (the default) or `paper`.
    pub servo: ServoProfile,
    /// The genes also set how high each middle single-support keyframe lifts
    /// its swing foot (the base's height × 0.2 to 1.8); default false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub lift_genes: bool,
}

impl DanceOptions {
    /// Whether every option is its default (then config.toml leaves the
    /// table out, as it did before the table existed: a run's hash holds).
    fn is_default(&self) -> bool {
        *self == DanceOptions::default()
    }
}

/// `[limits]`: the joint speed and torque a plan may ask for, shared by the
/// tasks whose motions a robot plays (kick, sit, dance).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsOptions {
    /// `hoap1` (the default): the URDF's limits (5 rad/s and 9 N·m on every
    /// joint, the HOAP-2 Webots model's); `none`: no limit, as the paper's
    /// planner (its §5.2).
    pub joints: JointLimitsProfile,
    /// The share of each limit a plan may use, (0, 1] (a servo can still
    /// catch up). Default 0.9.
    pub share: f64,
}

/// Which joint limits a plan keeps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointLimitsProfile {
    /// No limit (the paper's planner).
    None,
    /// HOAP-1's limits, from the URDF (the default).
    #[default]
    Hoap1,
}

impl JointLimitsProfile {
    /// Every profile, in the order the command line lists them.
    pub const ALL: [JointLimitsProfile; 2] = [JointLimitsProfile::Hoap1, JointLimitsProfile::None];

    /// Its name in `[limits] joints` and on the command line (`--limits`).
    pub fn name(self) -> &'static str {
        match self {
            JointLimitsProfile::None => "none",
            JointLimitsProfile::Hoap1 => "hoap1",
        }
    }

    /// The profile called `name`.
    ///
    /// ```
    /// use hoap_tasks::JointLimitsProfile;
    /// assert_eq!(JointLimitsProfile::from_name("none"), Some(JointLimitsProfile::None));
    /// assert_eq!(JointLimitsProfile::from_name("hoap2"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<JointLimitsProfile> {
        JointLimitsProfile::ALL
            .into_iter()
            .find(|p| p.name() == name)
    }
}

impl Default for LimitsOptions {
    fn default() -> Self {
        LimitsOptions {
            joints: JointLimitsProfile::Hoap1,
            share: hoap_pipeline::JointLimits::HOAP1.share,
        }
    }
}

impl LimitsOptions {
    /// `joints = "none"`, `share = 0.9`: the paper's unlimited planner, and
    /// what a configuration without `[limits]` meant before `hoap1` became
    /// the default (a run directory's config.toml of that time says nothing
    /// of limits: see [`TaskTables::LIMITS_TABLE`]).
    pub const UNLIMITED: LimitsOptions = LimitsOptions {
        joints: JointLimitsProfile::None,
        share: hoap_pipeline::JointLimits::HOAP1.share,
    };

    /// The pipeline's limits these options ask for.
    pub fn joint_limits(&self) -> Option<hoap_pipeline::JointLimits> {
        match self.joints {
            JointLimitsProfile::None => None,
            JointLimitsProfile::Hoap1 => Some(hoap_pipeline::JointLimits { share: self.share }),
        }
    }
}

/// Most robots a genome is scored on in a run: what one evaluation carries
/// back over the process pool's wire (`hoap_protocol::MAX_ROBOTS`).
pub const MAX_TRAINING_ROBOTS: usize = 16;

/// Largest `[robots] scale`.
pub const MAX_ROBOTS_SCALE: f64 = 10.0;

/// `[robots]`: the robots a genome of a robot task (kick, dance) is scored
/// on. One robot, the default, is the nominal HOAP-1 and leaves every result
/// as it was; `count = K` (2 to [`MAX_TRAINING_ROBOTS`]) scores each genome
/// on K robots drawn from `ranges` (times `scale`) with `seed`, and combines
/// their objectives by `aggregate`.
///
/// ```
/// use hoap_tasks::{TaskKind, TaskSpec, TaskTables};
/// let text = "[robots]\ncount = 4\nseed = 3\naggregate = \"quantile\"\nquantile = 0.75\n";
/// let tables: TaskTables = toml::from_str(text).unwrap();
/// tables.validate(TaskKind::Kick).unwrap();
/// let TaskSpec::Kick(kick) = TaskSpec::build(TaskKind::Kick, &tables).unwrap() else { panic!() };
/// assert_eq!(kick.robustness.unwrap().robots.len(), 4);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotsOptions {
    /// K, the robots each genome is scored on; 1: the nominal robot alone.
    pub count: usize,
    /// The sample's seed; absent: the run's seed (0 outside a run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// How the robots' objectives combine: `worst` (the default), `mean`, or
    /// `quantile` (the value a share `quantile` of the robots reach).
    pub aggregate: AggregateKind,
    /// q of `aggregate = "quantile"`, in (0, 1]. Default 0.9.
    pub quantile: f64,
    /// Every range of `ranges` times this ([`RobotDistribution::scaled`]);
    /// 0 draws the nominal robot K times. Default 1.
    pub scale: f64,
    /// How far robots stray from the nominal one (`[robots.ranges]`); the
    /// defaults are [`RobotDistribution::default`]'s, every one an assumption.
    pub ranges: RobotDistribution,
}

/// The aggregate's name in `[robots] aggregate`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AggregateKind {
    #[default]
    Worst,
    Mean,
    Quantile,
}

impl Default for RobotsOptions {
    fn default() -> Self {
        RobotsOptions {
            count: 1,
            seed: None,
            aggregate: AggregateKind::Worst,
            quantile: 0.9,
            scale: 1.0,
            ranges: RobotDistribution::default(),
        }
    }
}

impl RobotsOptions {
    fn is_default(&self) -> bool {
        *self == RobotsOptions::default()
    }

    /// The aggregate these options name.
    pub fn aggregate(&self) -> Aggregate {
        match self.aggregate {
            AggregateKind::Worst => Aggregate::Worst,
            AggregateKind::Mean => Aggregate::Mean,
            AggregateKind::Quantile => Aggregate::Quantile(self.quantile),
        }
    }

    /// The distribution robots are drawn from: `ranges` times `scale`.
    pub fn distribution(&self) -> RobotDistribution {
        self.ranges.scaled(self.scale)
    }

    /// Whether the genomes are scored on a sample (K > 1).
    pub fn sampled(&self) -> bool {
        self.count > 1
    }

    /// The sample's seed: `seed`, or 0.
    pub fn seed_or_default(&self) -> u64 {
        self.seed.unwrap_or(0)
    }

    /// Checks the values; an error names the field (`robots.ranges.push_n`).
    fn validate(&self, task: TaskKind) -> Result<(), OptionError> {
        let bad = |field: &str, message: String| {
            Err(OptionError {
                field: field.to_string(),
                message,
            })
        };
        if !(1..=MAX_TRAINING_ROBOTS).contains(&self.count) {
            return bad(
                "robots.count",
                format!(
                    "{} is not in 1..={MAX_TRAINING_ROBOTS} (the robots one evaluation carries)",
                    self.count
                ),
            );
        }
        if self.sampled() && !matches!(task, TaskKind::Kick | TaskKind::Dance) {
            return bad(
                "robots.count",
                format!(
                    "the {} task is scored on the nominal robot only; count must be 1",
                    task.name()
                ),
            );
        }
        if !(self.quantile > 0.0 && self.quantile <= 1.0) {
            return bad(
                "robots.quantile",
                format!("{} is not in (0, 1]", self.quantile),
            );
        }
        if !(self.scale.is_finite() && (0.0..=MAX_ROBOTS_SCALE).contains(&self.scale)) {
            return bad(
                "robots.scale",
                format!("{} is not in [0, {MAX_ROBOTS_SCALE}]", self.scale),
            );
        }
        if let Err((field, message)) = self.ranges.validate() {
            return bad(&format!("robots.ranges.{field}"), message);
        }
        if let Err((field, message)) = self.distribution().validate() {
            return bad(
                &format!("robots.ranges.{field}"),
                format!("times scale {}: {message}", self.scale),
            );
        }
        Ok(())
    }
}

/// Most decision variables of a ZDT or DTLZ problem (the literature uses 30
/// for ZDT1-3, 10 for ZDT4 and ZDT6, 12 for DTLZ2; the process pool's wire
/// carries at most `hoap_protocol::MAX_GENES`).
pub const MAX_ZDT_GENES: usize = 10_000;

/// Largest chest-speed limit `[kick] v_limit_mps` [m/s].
pub const MAX_V_LIMIT_MPS: f64 = 100.0;

/// `[zdt]`: options of the ZDT and DTLZ benchmarks.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZdtOptions {
    /// Decision variables; absent: the literature's count for the problem
    /// (30 for ZDT1-3, 10 for ZDT4 and ZDT6, 12 for DTLZ2).
    pub genes: Option<usize>,
}

/// Every table of a run configuration that belongs to the tasks: each task's
/// own options (`[kick]`, `[sit]`, `[zdt]`) and, as they come, the tables
/// several tasks share. A run configuration holds them whole without looking
/// inside: it hands the top-level tables named in [`TaskTables::NAMES`] to
/// this type's `Deserialize` (with their places in the file, so an error
/// names its line, column and field), asks [`TaskTables::validate`] and
/// [`TaskTables::paths_mut`], and writes them back with `Serialize`.
///
/// ```
/// use hoap_tasks::{TaskKind, TaskSpec, TaskTables};
/// let tables: TaskTables = toml::from_str("[zdt]\ngenes = 12\n").unwrap();
/// tables.validate(TaskKind::Zdt1).unwrap();
/// let task = TaskSpec::build(TaskKind::Zdt1, &tables).unwrap();
/// assert_eq!(task.gene_count(), 12);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskTables {
    /// `[kick]`.
    pub kick: KickOptions,
    /// `[sit]`.
    pub sit: SitOptions,
    /// `[zdt]` (ZDT and DTLZ).
    pub zdt: ZdtOptions,
    /// `[dance]`; written only when set.
    #[serde(skip_serializing_if = "DanceOptions::is_default")]
    pub dance: DanceOptions,
    /// `[limits]`, shared by the robot tasks; always written (a table left
    /// out meant `none` before `hoap1` became the default, and means `hoap1`
    /// now: see [`TaskTables::LIMITS_TABLE`]).
    pub limits: LimitsOptions,
    /// `[robots]`, shared by the robot tasks; written only when set.
    #[serde(skip_serializing_if = "RobotsOptions::is_default")]
    pub robots: RobotsOptions,
}

/// An option out of its range: the dotted field (`zdt.genes`) and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct OptionError {
    pub field: String,
    pub message: String,
}

impl TaskTables {
    /// The top-level tables of a run configuration that are the tasks' (the
    /// fields of [`TaskTables`], in order).
    pub const NAMES: &'static [&'static str] = &["kick", "sit", "zdt", "dance", "limits", "robots"];

    /// The name of the `[limits]` table. A configuration without it gets
    /// the default, `hoap1`; but hoap-evo wrote run directories' config.toml
    /// without it while the default was `none`, so a run directory's
    /// config.toml that lacks it was run unlimited, and is read so
    /// ([`LimitsOptions::UNLIMITED`]). Every config.toml written now has it.
    pub const LIMITS_TABLE: &'static str = "limits";

    /// Checks the options' values for a run of `task`; an error names the
    /// field (`zdt.genes`).
    pub fn validate(&self, task: TaskKind) -> Result<(), OptionError> {
        let bad = |field: &str, message: &str| {
            Err(OptionError {
                field: field.to_string(),
                message: message.to_string(),
            })
        };
        if let Some(genes) = self.zdt.genes {
            if genes < 2 {
                return bad("zdt.genes", "must be at least 2");
            }
            if genes > MAX_ZDT_GENES {
                return bad("zdt.genes", "must be at most 10000 (MAX_ZDT_GENES)");
            }
            if task == TaskKind::Dtlz2 && genes < 3 {
                return bad(
                    "zdt.genes",
                    "DTLZ2 with 3 objectives needs at least 3 genes",
                );
            }
        }
        if !(self.kick.v_limit_mps > 0.0 && self.kick.v_limit_mps <= MAX_V_LIMIT_MPS) {
            return bad("kick.v_limit_mps", "must lie in (0, 100] m/s");
        }
        if !(self.limits.share > 0.0 && self.limits.share <= 1.0) {
            return bad("limits.share", "must lie in (0, 1]");
        }
        if self.dance.group.is_some() {
            if self.dance.motion.is_some() {
                return bad(
                    "dance.group",
                    "a group dances its own motion file; leave out dance.motion",
                );
            }
            if self.robots.sampled() {
                return bad(
                    "dance.group",
                    "a group's robots are its own (its file's [differ]); leave out [robots]",
                );
            }
        }
        self.robots.validate(task)
    }

    /// Every file path of the tables, by its dotted field name, for the
    /// configuration to make absolute.
    pub fn paths_mut(&mut self) -> Vec<(&'static str, &mut Option<PathBuf>)> {
        vec![
            ("kick.motion", &mut self.kick.motion),
            ("sit.motion", &mut self.sit.motion),
            ("dance.motion", &mut self.dance.motion),
            ("dance.group", &mut self.dance.group),
        ]
    }
}

impl TaskSpec {
    /// The task `kind` with the options of `options`: ZDT from its gene
    /// count; kick, sit and dance from their base motion (the built-in one
    /// unless the options name a file; a relative path is relative to the
    /// working directory, but a run configuration makes its paths absolute
    /// first) and servos.
    pub fn build(kind: TaskKind, options: &TaskTables) -> Result<TaskSpec, TaskError> {
        let zdt = |problem| {
            TaskSpec::Zdt(ZdtTask {
                problem,
                genes: options.zdt.genes.unwrap_or(zdt::default_genes(problem)),
            })
        };
        Ok(match kind {
            TaskKind::Zdt1 => zdt(Zdt::Zdt1),
            TaskKind::Zdt2 => zdt(Zdt::Zdt2),
            TaskKind::Zdt3 => zdt(Zdt::Zdt3),
            TaskKind::Zdt4 => zdt(Zdt::Zdt4),
            TaskKind::Zdt6 => zdt(Zdt::Zdt6),
            TaskKind::Dtlz2 => {
                let genes = options.zdt.genes.unwrap_or(dtlz::DEFAULT_GENES);
                if genes < 3 {
                    return Err(TaskError::Settings(format!(
                        "zdt.genes = {genes}: DTLZ2 with 3 objectives needs at least 3 genes"
                    )));
                }
                TaskSpec::Dtlz(DtlzTask { genes })
            }
            TaskKind::Kick => {
                let task = match &options.kick.motion {
                    None => KickTask::builtin(),
                    Some(path) => KickTask::from_motion_file(path)?,
                };
                let task = task
                    .with_v_limit(options.kick.v_limit_mps)
                    .with_models(options.kick.servo, options.kick.ball)
                    .with_limits(options.limits.joint_limits());
                TaskSpec::Kick(task).with_robots(&options.robots)
            }
            TaskKind::Sit => TaskSpec::Sit(
                match &options.sit.motion {
                    None => SitTask::builtin(),
                    Some(path) => SitTask::from_motion_file(path)?,
                }
                .with_servo(options.sit.servo)
                .with_limits(options.limits.joint_limits()),
            ),
            TaskKind::Dance => TaskSpec::Dance(
                match (&options.dance.motion, &options.dance.group) {
                    (None, None) => DanceTask::builtin(),
                    (Some(path), None) => dance_on(path)?,
                    (None, Some(path)) => DanceTask::on_group(
                        crate::group::Group::load(path)?,
                        &path.display().to_string(),
                    )?,
                    (Some(_), Some(_)) => {
                        return Err(TaskError::Settings(
                            "dance.group: a group dances its own motion file; leave out dance.motion"
                                .into(),
                        ));
                    }
                }
                .with_servo(options.dance.servo)
                .with_limits(options.limits.joint_limits())
                .with_lift_genes(options.dance.lift_genes),
            )
            .with_robots(&options.robots),
        })
    }
}

impl TaskSpec {
    /// A robot task scored on the robots of `robots` (unchanged when it
    /// names the nominal robot alone, and for every other task).
    fn with_robots(self, robots: &RobotsOptions) -> TaskSpec {
        if !robots.sampled() {
            return self;
        }
        let sample = self.robot_sample(
            &robots.distribution(),
            robots.seed_or_default(),
            robots.count,
            robots.aggregate(),
        );
        sample
            .and_then(|sample| self.on_robots(sample))
            .unwrap_or(self)
    }
}

/// The dance task on the motion file at `path`: a feasible motion of at least
/// 3 keyframes, whose middle ones the genes vary.
fn dance_on(path: &Path) -> Result<DanceTask, TaskError> {
    DanceTask::on(
        hoap_pipeline::Motion::load(path)?,
        &path.display().to_string(),
    )
}
