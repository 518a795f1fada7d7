//! What crosses from the server to the page: plain, JSON-serialisable data.
//! The coordinator converts the project's types (trajectories, simulation
//! traces, run files) into these; this crate knows nothing else of hoap-evo.
//!
//! Conventions: SI units and radians; the world frame is z up, x forward, y
//! left; a pose is `[x, y, z, qx, qy, qz, qw]` (position, unit quaternion);
//! per-frame series are arrays indexed by frame (`time[i]` is frame i's time).
//! Numbers that do not exist (a centre of pressure with no foot force, a
//! missing column) are `null`, never NaN.

use serde::{Deserialize, Serialize};

/// The robot model: the URDF text the page draws, and the joint order of
/// every `q` vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub name: String,
    pub urdf: String,
    /// Joint names in the order of every `q` array.
    pub joint_names: Vec<String>,
    /// The root link, whose pose is `root`.
    pub root_link: String,
}

/// What the page shows: one motion, or a run (with its front's motions on demand).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViewKind {
    Motion,
    Run,
}

/// `GET /api/view`: what the page is about.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViewInfo {
    pub kind: ViewKind,
    pub title: String,
    /// The TARGET as given on the command line.
    pub target: String,
}

/// A ball in the scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Centre at the start [m].
    pub centre: [f64; 3],
    pub radius_m: f64,
}

/// A box standing on the floor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxProp {
    pub centre: [f64; 3],
    pub half_extents_m: [f64; 3],
}

/// The task's props besides the floor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub ball: Option<Ball>,
    #[serde(rename = "box")]
    pub box_prop: Option<BoxProp>,
}

/// The support polygon over a span of frames `[from, to)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SupportSpan {
    pub from: usize,
    pub to: usize,
    /// Counter-clockwise vertices on the floor (x, y).
    pub polygon: Vec<[f64; 2]>,
}

/// The pipeline's kinematic trajectory, frame by frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Planned {
    /// Frame period [s] (2 ms).
    pub dt: f64,
    pub time: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub root: Vec<[f64; 7]>,
    pub zmp_desired: Vec<[f64; 2]>,
    pub zmp_computed: Vec<[f64; 2]>,
    pub com: Vec<[f64; 3]>,
    pub support: Vec<SupportSpan>,
    /// Per frame, the joint whose planned speed comes closest to its limit:
    /// its index, and its |speed| as a share of the limit (1 = at the limit).
    pub speed_joint: Vec<usize>,
    pub speed_share: Vec<f64>,
    /// The same for the planned torque, by inverse dynamics.
    pub torque_joint: Vec<usize>,
    pub torque_share: Vec<f64>,
    /// Every joint's speed limit [rad/s] and torque limit [N·m], joint order.
    pub speed_limit: Vec<f64>,
    pub torque_limit: Vec<f64>,
}

/// The simulated robot (rapier), step by step.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Simulated {
    /// Step length [s].
    pub dt: f64,
    /// Time at the end of each step.
    pub time: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub root: Vec<[f64; 7]>,
    /// Centre of pressure of the foot-floor forces (null: no force).
    pub cop: Vec<Option<[f64; 2]>>,
    /// Signed distance of the centre of pressure inside the support polygon [m].
    pub zmp_margin_m: Vec<Option<f64>>,
    pub chest_speed_mps: Vec<f64>,
    pub tilt_rad: Vec<f64>,
    pub com: Vec<[f64; 3]>,
    /// Ball centre (kick scene).
    pub ball: Vec<Option<[f64; 3]>>,
    /// How the simulation ended: "ok", "fell at 1.234 s", ...
    pub status: String,
}

/// A named number of a motion's summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metric {
    pub name: String,
    pub value: Option<f64>,
    pub unit: String,
}

/// `GET /api/motion` (and `/api/run/member/{i}`): one motion, planned and simulated.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MotionData {
    pub title: String,
    /// "kick", "sit" or "none": the scene and the numbers that matter.
    pub task: String,
    /// The motion file's text, if the motion is a keyframe motion.
    pub source_toml: Option<String>,
    /// Keyframe times [s].
    pub keyframes: Vec<f64>,
    pub scene: Scene,
    pub planned: Option<Planned>,
    /// Why the pipeline refused the motion, if it did.
    pub infeasible: Option<String>,
    pub simulated: Option<Simulated>,
    pub metrics: Vec<Metric>,
    /// Another robot's play of the same plan, drawn beside the simulated one
    /// (`view MOTION --robots N`: the worst of N robots that differ).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beside: Option<Beside>,
    /// Every robot of a group (`view GROUP.toml`), each in the world at its
    /// place; `planned` and `simulated` are then robot 0's, the one selected
    /// first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub group: Vec<GroupRobot>,
}

/// One robot of a group, drawn with the others.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupRobot {
    /// What it is ("robot 1: dance.toml, mirrored, from 0.8 s").
    pub label: String,
    /// Its plan, in the world (its place applied).
    pub planned: Planned,
    pub simulated: Simulated,
}

/// A second robot's simulation of a motion, shown beside the first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Beside {
    /// What it is ("worst of 200 robots (seed 0): #17").
    pub label: String,
    /// Where it is drawn, relative to its own world [m] (x, y).
    pub offset_m: [f64; 2],
    /// Its parameters, as `evaluate --robots` reports them.
    pub parameters: String,
    pub simulated: Simulated,
}

/// One line of generations.csv: one island in one generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRow {
    pub generation: usize,
    pub island: usize,
    pub evaluations: usize,
    pub best_fitness: Option<f64>,
    /// The island's value of each of the run's headlines ([`RunData::headlines`]).
    pub headlines: Vec<Option<f64>>,
    pub hypervolume: Option<f64>,
    pub feasible: usize,
    pub lethal: usize,
    pub fallen: usize,
    pub errors: usize,
}

/// One member of the (current or final) Pareto front.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrontMember {
    pub index: usize,
    pub objectives: Vec<f64>,
    pub status: String,
    pub fitness: Option<f64>,
}

/// One quantity a run reports per island and generation (the task's headline).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeadlineInfo {
    /// Its column in generations.csv (`best_ball_distance_m`).
    pub column: String,
    /// How the page labels it (`ball distance r [m]`).
    pub label: String,
    /// Larger values are better (else smaller).
    pub larger_is_better: bool,
}

/// `GET /api/run`: a run's progress, re-read from its directory on every request.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunData {
    pub title: String,
    pub task: String,
    pub algorithm: String,
    /// The objectives' labels (a headline's label where one reads the objective, else its name).
    pub objectives: Vec<String>,
    /// What the run reports per island and generation, plotted best-so-far.
    pub headlines: Vec<HeadlineInfo>,
    /// The task has a scalar fitness (plotted best-so-far).
    pub has_fitness: bool,
    /// The task's objectives define a hypervolume (plotted).
    pub has_hypervolume: bool,
    /// front.json exists: the run is over.
    pub finished: bool,
    /// Generations the run is configured for (after the initial one).
    pub planned_generations: usize,
    pub generations: Vec<GenerationRow>,
    /// Hypervolume of the whole archive per generation (index = generation).
    pub archive_hypervolume: Vec<Option<f64>>,
    pub front: Vec<FrontMember>,
    /// The front's members decode to motions (`/api/run/member/{i}` works).
    pub members_have_motions: bool,
    /// Labels of the front plot's axes: the first two objectives' labels.
    pub front_axes: [String; 2],
}

/// Everything a self-contained page needs (`--html`): the same answers the
/// API gives, gathered.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bundle {
    pub view: ViewInfo,
    pub model: Model,
    pub motion: Option<MotionData>,
    pub run: Option<RunData>,
    /// Motions of the run's front members, by index.
    pub members: Vec<(usize, MotionData)>,
}
