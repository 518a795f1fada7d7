//! The outcome of evaluating one genome against one task: status, objectives,
//! metrics, per-robot values and cost. Plain data: it crosses process boundaries (see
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
    /// A joint's planned speed is over its limit (with the joint, the time,
    /// the speed and the limit in [`LethalDetail`]).
    JointSpeed = 9,
    /// A joint's planned torque, by inverse dynamics, is over its limit
    /// (with the joint, the time, the torque and the limit).
    JointTorque = 10,
    /// Two robots of a group would touch (with the two robots, the time and
    /// the depth of the overlap of their planned bodies in [`LethalDetail`]).
    RobotsCollide = 11,
}

impl LethalReason {
    /// Every reason, in code order.
    pub const ALL: [LethalReason; 11] = [
        LethalReason::IkUnreachable,
        LethalReason::JointLimit,
        LethalReason::FeetInterpenetrate,
        LethalReason::ZmpOutsideSupport,
        LethalReason::KeyframeTimes,
        LethalReason::BadGenome,
        LethalReason::ZmpNotConverged,
        LethalReason::StartNotStanding,
        LethalReason::JointSpeed,
        LethalReason::JointTorque,
        LethalReason::RobotsCollide,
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

/// What a lethal genome violated, where and when, by how much: the data a
/// [`LethalReason`] may carry (a joint's speed over its limit at 1.64 s...).
/// Fields a reason has no use for are `None`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LethalDetail {
    /// The joint concerned, as its index in the robot's joint order.
    pub joint: Option<u32>,
    /// When, in the motion [s].
    pub at_s: Option<f64>,
    /// The value that broke the limit (in the limit's unit).
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
    /// The two robots concerned, by their index in the group. (Always
    /// serialised: checkpoints use bincode, which cannot skip a field.)
    pub robots: Option<[u32; 2]>,
}

/// Everything an evaluation returns. All but `cpu_s` are a pure function of
/// (task, genes); `cpu_s` is a measured cost and is never part of a run's
/// results. What the numbers mean is the task's to say: its description
/// names the objectives, the metrics and the per-robot values, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub status: Status,
    /// With a `Lethal` status: what was violated, when it says.
    pub lethal: Option<LethalDetail>,
    /// Raw objective values in the task's order (see `TaskSpec::objectives`).
    pub objectives: Vec<f64>,
    /// The task's metrics, in the order its description names them; empty
    /// for an evaluation that ended before measuring (lethal, failed).
    pub metrics: Vec<f64>,
    /// Per robot of the scene, the task's per-robot values in the order its
    /// description names them; empty where the task reports none.
    pub robots: Vec<Vec<f64>>,
    pub sim_steps: u64,
    pub cpu_s: f64,
}

impl Evaluation {
    /// A feasible evaluation of `objectives` alone: no metrics, no robots,
    /// no simulation (the benchmark problems).
    pub fn ok(objectives: Vec<f64>) -> Self {
        Evaluation {
            objectives,
            ..Evaluation::rejected(Status::Ok, 0)
        }
    }

    /// An evaluation that ended before simulating, with every objective at its worst-but-finite value 0.
    pub fn rejected(status: Status, objective_count: usize) -> Self {
        Evaluation {
            status,
            lethal: None,
            objectives: vec![0.0; objective_count],
            metrics: Vec::new(),
            robots: Vec::new(),
            sim_steps: 0,
            cpu_s: 0.0,
        }
    }

    /// Whether two evaluations give the same result bit for bit: status and
    /// its detail, objectives, metrics, per-robot values and simulation steps (`cpu_s` is a cost, not a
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
        let detail_bits = |d: &Option<LethalDetail>| {
            d.map(|d| {
                (
                    d.joint,
                    d.at_s.map(f64::to_bits),
                    d.value.to_bits(),
                    d.limit.to_bits(),
                )
            })
        };
        self.status == other.status
            && detail_bits(&self.lethal) == detail_bits(&other.lethal)
            && bits(&self.objectives) == bits(&other.objectives)
            && bits(&self.metrics) == bits(&other.metrics)
            && self.robots.len() == other.robots.len()
            && self
                .robots
                .iter()
                .zip(&other.robots)
                .all(|(a, b)| bits(a) == bits(b))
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

    /// Checkpoints and the task file are bincode, which has no field names:
    /// every field must be written for the evaluation to read back.
    #[test]
    fn a_lethal_detail_survives_bincode() {
        let config = bincode::config::standard();
        for robots in [None, Some([0, 2])] {
            let e = Evaluation {
                lethal: Some(LethalDetail {
                    joint: Some(2),
                    at_s: Some(1.64),
                    value: 20.6,
                    limit: 4.5,
                    robots,
                }),
                ..Evaluation::rejected(Status::Lethal(LethalReason::JointSpeed), 2)
            };
            let bytes = bincode::serde::encode_to_vec(&e, config).unwrap();
            let (back, _): (Evaluation, _) =
                bincode::serde::decode_from_slice(&bytes, config).unwrap();
            assert_eq!(back, e);
        }
    }
}
