//! The paper's Table 3: how often random three-keyframe motions (upright, a
//! random middle pose, upright; at 0, 1.5 and 3 s) stand in the simulation.
//!
//! Two ways of making the middle pose:
//! - `3dcg` (the paper's §2.2): random joint angles, uniform within every
//!   joint's limits; the waist is not controlled (the 3D-CG designer fixed it in
//!   space and ignored gravity); joints interpolated by cubic spline from the
//!   upright joint angles and back, no balance.
//! - `zmp`: random pose genes (Table 1) through the ZMP pipeline; a motion the
//!   pipeline rejects (lethal) counts as a failure, as in the paper, where the
//!   failures were "ZMP errors and interferences during the interpolation".
//!
//! Randomness is the caller's: a trial is a pure function of its genes.
//!
//! Measured (`hoap-evo stability --trials 1000 --seed 1`, 360 s on 2 shared
//! cores): 3dcg 10 / 1000 stood (1.0 %; the paper 9 / 1000); zmp 945 / 1000
//! (94.5 %; the paper 974 / 1002): both feet 333 / 333 (100 %), right foot
//! 309 / 334 (92.5 %), left foot 303 / 333 (91.0 %). Every zmp failure was a
//! motion the pipeline rejected (lethal); none of the simulated ones fell.

use serde::{Deserialize, Serialize};

use crate::simulate;
use crate::simulate::simulation_inputs;
use hoap_evaluation::LethalReason;
use hoap_pipeline::CubicSpline;
use hoap_pipeline::{JointVector, SupportType, THREE_KEYFRAME_TIMES};
use hoap_sim::SceneParams;
use hoap_sim::SimSettings;

/// How a trial ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum TrialOutcome {
    /// Simulated to the end without falling.
    Stood,
    /// Fell at this time [s].
    Fell(f64),
    /// Rejected by the pipeline before simulation.
    Lethal(LethalReason),
    /// The simulation failed (non-finite or exploded state).
    Error,
}

impl TrialOutcome {
    pub fn success(&self) -> bool {
        matches!(self, TrialOutcome::Stood)
    }
}

/// The settings of every trial: the robot alone on the floor, 0.5 s hold.
pub fn trial_settings() -> SimSettings {
    SimSettings::new(SceneParams::plain())
}

/// The upright pose's first trajectory frame (waist pose and joints).
pub fn upright_frame() -> Result<(nalgebra::Isometry3<f64>, JointVector), hoap_pipeline::Infeasible>
{
    let motion = hoap_pipeline::three_keyframe_motion(hoap_pipeline::Pose::upright());
    let traj = simulate::plan_motion(&motion)?;
    Ok((traj.frames[0].waist, traj.frames[0].q))
}

/// A `3dcg` trial: `u` (20 numbers in [0, 1]) picks the middle joint angles
/// within the limits. The result depends on `u` only.
pub fn cg3d_trial(
    u: &[f64; 20],
    upright: &(nalgebra::Isometry3<f64>, JointVector),
) -> TrialOutcome {
    let robot = hoap_models::Robot::hoap1_ref();
    let (waist, q0) = upright;
    let middle: JointVector = std::array::from_fn(|j| {
        let joint = &robot.joints[j];
        joint.lower + u[j].clamp(0.0, 1.0) * (joint.upper - joint.lower)
    });
    let settings = trial_settings();
    let dt = settings.scene.step.dt;
    let times = THREE_KEYFRAME_TIMES;
    let splines: Vec<CubicSpline> = (0..20)
        .map(|j| CubicSpline::clamped(&times, &[q0[j], middle[j], q0[j]], 0.0, 0.0))
        .collect();
    let n = (times[2] / dt).round() as usize;
    let frames: Vec<JointVector> = (1..=n)
        .map(|k| std::array::from_fn(|j| splines[j].eval(k as f64 * dt)))
        .collect();
    outcome_of(simulate::simulate_one(&settings, waist, q0, &frames, false))
}

/// A `zmp` trial: `genes` (one pose's genes) give the middle pose; returns its
/// support type and the outcome.
pub fn zmp_trial(genes: &[f64]) -> (SupportType, TrialOutcome) {
    let motion = hoap_pipeline::random_three_keyframe_motion(genes);
    let support = motion.keyframes[1].pose.support;
    // Table 3 is the paper's: its planner had no joint speed or torque
    // limit, and neither has this one (`[limits] joints = "none"`), so that
    // the table's counts stand.
    let traj = match simulate::plan_motion_full(&motion, None) {
        Ok(p) => p.trajectory,
        Err(e) => return (support, TrialOutcome::Lethal(e.reason)),
    };
    let (root, q0, frames) = simulation_inputs(&traj);
    (
        support,
        outcome_of(simulate::simulate_one(
            &trial_settings(),
            &root,
            &q0,
            &frames,
            false,
        )),
    )
}

fn outcome_of(sim: Result<hoap_sim::Simulated, hoap_sim::BodyError>) -> TrialOutcome {
    match sim {
        Ok(s) if s.outcome.error.is_some() => TrialOutcome::Error,
        Ok(s) => match s.outcome.first().fell {
            Some((t, _)) => TrialOutcome::Fell(t),
            None => TrialOutcome::Stood,
        },
        Err(_) => TrialOutcome::Error,
    }
}

/// One row of Table 3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub method: String,
    pub trials: usize,
    pub successes: usize,
    pub failures: usize,
    /// Of the failures: fell in the simulation.
    pub fell: usize,
    /// Of the failures: rejected by the pipeline.
    pub lethal: usize,
    /// Of the failures: simulation errors.
    pub errors: usize,
    /// successes / trials, in percent.
    pub rate_percent: f64,
}

impl Row {
    /// Counts outcomes into a row.
    pub fn count(method: &str, outcomes: &[TrialOutcome]) -> Row {
        let successes = outcomes.iter().filter(|o| o.success()).count();
        let fell = outcomes
            .iter()
            .filter(|o| matches!(o, TrialOutcome::Fell(_)))
            .count();
        let lethal = outcomes
            .iter()
            .filter(|o| matches!(o, TrialOutcome::Lethal(_)))
            .count();
        let errors = outcomes
            .iter()
            .filter(|o| matches!(o, TrialOutcome::Error))
            .count();
        let trials = outcomes.len();
        Row {
            method: method.into(),
            trials,
            successes,
            failures: trials - successes,
            fell,
            lethal,
            errors,
            rate_percent: if trials == 0 {
                0.0
            } else {
                100.0 * successes as f64 / trials as f64
            },
        }
    }
}

/// Table 3 from the trials' outcomes: 3dcg, zmp total, zmp by support type.
pub fn table(cg3d: &[TrialOutcome], zmp: &[(SupportType, TrialOutcome)]) -> Vec<Row> {
    let all: Vec<TrialOutcome> = zmp.iter().map(|z| z.1).collect();
    let of = |s: SupportType| -> Vec<TrialOutcome> {
        zmp.iter().filter(|z| z.0 == s).map(|z| z.1).collect()
    };
    vec![
        Row::count("3dcg", cg3d),
        Row::count("zmp: total", &all),
        Row::count("zmp: both feet", &of(SupportType::Both)),
        Row::count("zmp: right foot", &of(SupportType::Right)),
        Row::count("zmp: left foot", &of(SupportType::Left)),
    ]
}
