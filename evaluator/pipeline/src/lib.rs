//! The pose-to-motion pipeline of the paper (sections 3.2 to 3.5): poses
//! (`pose`), motion files (`motion`), keyframe footholds and the phase scheme
//! between keyframes (`schedule`), support polygons (`support`),
//! interpolation (`spline`, solved by `thomas`), the multibody ZMP (`zmp`),
//! Nishiwaki's waist correction (`balance`), the sampled output
//! (`trajectory`), feasibility reasons (`feasibility`), joint velocities and accelerations
//! (`derivative`) and the export for controllers (`export`).
//!
//! [`plan`] runs it: keyframe states (landings, swing targets, desired ZMP)
//! -> a reference per 2 ms frame (feet, waist height and attitude, arms,
//! desired ZMP) -> feet checks -> the balance (waist x, y; legs by IK every
//! frame) -> joint limit and support polygon checks -> [`Plan`]. Everything
//! that makes a motion infeasible is an [`Infeasible`] with a
//! [`hoap_evaluation::LethalReason`], found before any simulation.

mod balance;
pub mod derivative;
pub mod dynamics;
pub mod export;
mod feasibility;
mod motion;
mod pose;
mod schedule;
mod spline;
mod support;
mod thomas;
pub mod toml_place;
mod trajectory;
mod zmp;

pub use hoap_models::JointVector;
use hoap_models::Robot;

pub use balance::Balancer;
pub use feasibility::{Infeasible, JointLimits, check_peaks};
pub use hoap_evaluation::LethalReason;
pub use motion::{
    Keyframe, MAX_KEYFRAMES, MAX_MOTION_BYTES, MAX_MOTION_DURATION_S, MAX_PLAN_DURATION_S,
    MIN_KEYFRAME_GAP_S, Motion, MotionError, THREE_KEYFRAME_TIMES, random_three_keyframe_motion,
    read_at_most, three_keyframe_motion,
};
pub use pose::{
    Arms, GENE_COUNT, Landing, ParamRange, Pose, RANGES, SupportType, Swing, WAIST_WIDTH_M, Waist,
};
pub use spline::CubicSpline;
pub use support::{Polygon, support_polygon};
pub use trajectory::{Frame, Support, Trajectory};

/// Knobs of the conversion. `Default` gives the values the project uses
/// (without joint speed and torque limits: see `limits`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineSettings {
    /// Frame period [s] (HOAP-1's control period).
    pub dt: f64,
    /// Convergence tolerance of the ZMP correction: max |desired - computed| [m].
    pub zmp_tolerance_m: f64,
    /// Iterations of the ZMP correction before giving up (`ZmpNotConverged`).
    pub max_iterations: usize,
    /// Gravity [m/s^2].
    pub gravity: f64,
    /// The joint speed and torque a plan may ask for; `None`: no limit, as
    /// the paper's planner (its §5.2).
    pub limits: Option<JointLimits>,
}

impl Default for PipelineSettings {
    fn default() -> Self {
        PipelineSettings {
            dt: 0.002,
            zmp_tolerance_m: 0.0005,
            max_iterations: 30,
            gravity: 9.81,
            limits: None,
        }
    }
}

/// What the balance did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanReport {
    /// Iterations of Nishiwaki's correction until the tolerance was met.
    pub iterations: usize,
    /// Largest |desired - computed| ZMP over all frames after convergence [m].
    pub max_zmp_error_m: f64,
    /// Smallest signed margin of the computed ZMP inside the support polygon [m].
    pub min_support_margin_m: f64,
    /// Distance of the centre of mass's ground projection from the desired
    /// ZMP in the first and last frame (the larger): where a robot at rest
    /// before and after the motion really has its ZMP (see `balance`) [m].
    pub rest_zmp_offset_m: f64,
    /// The plan's worst joint speed and torque, when `PipelineSettings::limits`
    /// had them checked (`dynamics::planned_peaks`); `None` otherwise.
    pub peaks: Option<dynamics::PlannedPeaks>,
}

/// A converted motion: its trajectory and how the conversion went.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub trajectory: Trajectory,
    pub report: PlanReport,
}

/// Converts a motion into a balanced trajectory, or says why it is infeasible.
pub fn plan(
    robot: &Robot,
    motion: &Motion,
    settings: &PipelineSettings,
) -> Result<Plan, Infeasible> {
    plan_with(&mut Balancer::default(), robot, motion, settings)
}

/// [`plan`] with reusable buffers (for evaluating many motions).
pub fn plan_with(
    balancer: &mut Balancer,
    robot: &Robot,
    motion: &Motion,
    settings: &PipelineSettings,
) -> Result<Plan, Infeasible> {
    let keys = schedule::key_states(robot, motion)?;
    let arms = schedule::arm_splines(motion);
    let refs = schedule::frame_refs(&keys, &arms, settings.dt);
    feasibility::check_feet(robot, &refs)?;
    let balanced = balancer.balance(robot, &refs, settings)?;
    feasibility::check_joint_limits(robot, &refs, &balanced)?;
    let min_margin = feasibility::check_zmp_support(robot, &refs, &balanced)?;
    let frames = refs
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let s = &balanced.samples[i];
            Frame {
                time_s: r.time_s,
                q: balanced.q[i],
                waist: balanced.waist[i],
                zmp_desired: r.zmp_desired,
                zmp_computed: s.zmp,
                com: s.com,
                support: r.support(),
            }
        })
        .collect();
    let trajectory = Trajectory {
        dt: settings.dt,
        frames,
    };
    let peaks = match settings.limits {
        Some(limits) => {
            let peaks = dynamics::planned_peaks(robot, &trajectory);
            feasibility::check_peaks(&peaks, limits)?;
            Some(peaks)
        }
        None => None,
    };
    Ok(Plan {
        trajectory,
        report: PlanReport {
            iterations: balanced.iterations,
            max_zmp_error_m: balanced.max_error_m,
            min_support_margin_m: min_margin,
            rest_zmp_offset_m: [&refs[0], &refs[refs.len() - 1]]
                .iter()
                .zip([&balanced.samples[0], &balanced.samples[refs.len() - 1]])
                .map(|(r, s)| (s.com[0] - r.zmp_desired[0]).hypot(s.com[1] - r.zmp_desired[1]))
                .fold(0.0, f64::max),
            peaks,
        },
    })
}

#[cfg(test)]
mod tests;
