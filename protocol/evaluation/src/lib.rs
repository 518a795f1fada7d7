//! The outcome of evaluating one genome against one task: status, objectives,
//! metrics and cost. Plain data: it crosses process boundaries (see
//! `hoap-protocol`) and lands in run files.

use serde::{Deserialize, Serialize};

/// Why a genome was rejected before (or instead of) simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u32)]
pub enum LethalReason {
    /// A leg target pose is out of reach of the inverse kinematics.
    IkUnreachable = 1,
    /// A joint angle leaves its URDF limit.
    JointLimit = 2,
    /// The feet (or legs) interpenetrate.
    FeetInterpenetrate = 3,
    /// After convergence the computed ZMP leaves the support polygon.
    ZmpOutsideSupport = 4,
    /// Keyframe times are not strictly increasing.
    KeyframeTimes = 5,
    /// The genome itself is malformed (wrong length, non-finite gene, out of [0, 1]).
    BadGenome = 6,
    /// The ZMP correction did not converge to its tolerance.
    ZmpNotConverged = 7,
    /// The motion does not start standing on both feet.
    StartNotStanding = 8,
}

impl LethalReason {
    /// Every reason, in code order.
    pub const ALL: [LethalReason; 8] = [
        LethalReason::IkUnreachable,
        LethalReason::JointLimit,
        LethalReason::FeetInterpenetrate,
        LethalReason::ZmpOutsideSupport,
        LethalReason::KeyframeTimes,
        LethalReason::BadGenome,
        LethalReason::ZmpNotConverged,
        LethalReason::StartNotStanding,
    ];

    /// The reason whose `#[repr(u32)]` code is `code`.
    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|r| *r as u32 == code)
    }
}

/// What went wrong inside an evaluation that is nobody's fault but the evaluator's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u32)]
pub enum ErrorKind {
    /// A non-finite number appeared in the simulation state.
    NonFinite = 1,
    /// The simulation state exploded (speeds or positions past sanity bounds).
    Exploded = 2,
    /// The evaluator could not run the job at all (lost, crashed repeatedly, refused).
    Failed = 3,
}

impl ErrorKind {
    /// Every kind, in code order.
    pub const ALL: [ErrorKind; 3] = [ErrorKind::NonFinite, ErrorKind::Exploded, ErrorKind::Failed];

    /// The kind whose `#[repr(u32)]` code is `code`.
    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|k| *k as u32 == code)
    }
}

/// The verdict of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Status {
    /// Simulated to the end without falling.
    Ok,
    /// Infeasible before simulation.
    Lethal(LethalReason),
    /// Fell during simulation at `at_s` seconds; a fall is final.
    Fell { at_s: f64 },
    /// The evaluation itself failed.
    Error(ErrorKind),
}

impl Status {
    /// Feasible means simulated without falling: only such individuals have
    /// meaningful objectives.
    pub fn is_feasible(&self) -> bool {
        matches!(self, Status::Ok)
    }
}

/// Named measurements of one evaluation. Fields that a task does not measure
/// are 0.0. All values are finite.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// The paper's scalar fitness (eq. 3 for kick, eq. 2 for sit); 0 for a fall or a lethal genome.
    pub fitness: f64,
    /// Ball travel distance from its start to where it comes to rest [m].
    pub ball_distance_m: f64,
    /// Maximum speed of the chest link [m/s].
    pub chest_vmax_mps: f64,
    /// Maximum lean of the chest link from vertical [rad].
    pub max_tilt_rad: f64,
    /// Smallest signed margin of the measured ZMP inside the support polygon [m].
    pub min_zmp_margin_m: f64,
    /// Distance from the waist link to the box surface at the end (sit) [m].
    pub waist_box_distance_m: f64,
    /// Largest |desired - computed| ZMP of the pipeline after convergence [m].
    pub max_zmp_error_m: f64,
    /// Duration of the motion [s].
    pub duration_s: f64,
}

impl Metrics {
    /// Number of metrics.
    pub const COUNT: usize = 8;

    /// The metrics' names, in the order of [`Metrics::values`].
    pub const NAMES: [&'static str; Metrics::COUNT] = [
        "fitness",
        "ball_distance_m",
        "chest_vmax_mps",
        "max_tilt_rad",
        "min_zmp_margin_m",
        "waist_box_distance_m",
        "max_zmp_error_m",
        "duration_s",
    ];

    /// The metrics as a fixed-order array (the order of [`Metrics::NAMES`]).
    pub fn values(&self) -> [f64; Metrics::COUNT] {
        // Exhaustive destructuring: a new field fails to compile here.
        let Metrics {
            fitness,
            ball_distance_m,
            chest_vmax_mps,
            max_tilt_rad,
            min_zmp_margin_m,
            waist_box_distance_m,
            max_zmp_error_m,
            duration_s,
        } = *self;
        [
            fitness,
            ball_distance_m,
            chest_vmax_mps,
            max_tilt_rad,
            min_zmp_margin_m,
            waist_box_distance_m,
            max_zmp_error_m,
            duration_s,
        ]
    }

    /// The inverse of [`Metrics::values`].
    pub fn from_values(v: [f64; Metrics::COUNT]) -> Metrics {
        let [
            fitness,
            ball_distance_m,
            chest_vmax_mps,
            max_tilt_rad,
            min_zmp_margin_m,
            waist_box_distance_m,
            max_zmp_error_m,
            duration_s,
        ] = v;
        Metrics {
            fitness,
            ball_distance_m,
            chest_vmax_mps,
            max_tilt_rad,
            min_zmp_margin_m,
            waist_box_distance_m,
            max_zmp_error_m,
            duration_s,
        }
    }
}

/// Everything an evaluation returns. `status`, `objectives` and `metrics` are a
/// pure function of (task, genes); `sim_steps` too; `cpu_s` is a measured cost
/// and is never part of a run's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub status: Status,
    /// Raw objective values in the task's order (see `TaskSpec::objectives`).
    pub objectives: Vec<f64>,
    pub metrics: Metrics,
    pub sim_steps: u64,
    pub cpu_s: f64,
}

impl Evaluation {
    /// An evaluation that ended before simulating, with every objective at its worst-but-finite value 0.
    pub fn rejected(status: Status, objective_count: usize) -> Self {
        Evaluation {
            status,
            objectives: vec![0.0; objective_count],
            metrics: Metrics::default(),
            sim_steps: 0,
            cpu_s: 0.0,
        }
    }

    /// Whether two evaluations give the same result bit for bit: status,
    /// objectives, metrics and simulation steps (`cpu_s` is a cost, not a
    /// result). The determinism tests compare backends, evaluator counts and
    /// faults with it.
    ///
    /// ```
    /// use hoap_evaluation::{Evaluation, Status};
    /// let a = Evaluation::rejected(Status::Ok, 2);
    /// let mut b = a.clone();
    /// b.cpu_s = 1.0;
    /// assert!(a.same_result(&b));
    /// b.objectives[1] = -0.0;
    /// assert!(!a.same_result(&b));
    /// ```
    pub fn same_result(&self, other: &Evaluation) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        self.status == other.status
            && bits(&self.objectives) == bits(&other.objectives)
            && bits(&self.metrics.values()) == bits(&other.metrics.values())
            && self.sim_steps == other.sim_steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for (i, r) in LethalReason::ALL.into_iter().enumerate() {
            assert_eq!(r as u32, i as u32 + 1, "codes are dense from 1");
            assert_eq!(LethalReason::from_code(r as u32), Some(r));
        }
        for k in ErrorKind::ALL {
            assert_eq!(ErrorKind::from_code(k as u32), Some(k));
        }
        assert_eq!(LethalReason::from_code(0), None);
        assert_eq!(ErrorKind::from_code(99), None);
    }

    #[test]
    fn metrics_values_round_trip() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
        let m = Metrics::from_values(v);
        assert_eq!(m.values(), v);
        assert_eq!(m.ball_distance_m, 2.0);
        assert_eq!(Metrics::NAMES[1], "ball_distance_m");
    }
}
