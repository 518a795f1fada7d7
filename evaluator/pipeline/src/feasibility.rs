//! Feasibility of a motion, decided before any simulation: the typed reasons a
//! motion cannot be turned into a balanced trajectory, mapped onto the shared
//! [`LethalReason`] that an evaluation reports.

use hoap_evaluation::{LethalDetail, LethalReason};

/// Why a motion is infeasible, when, and the details for a human.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("infeasible at {time_s:.3} s ({reason:?}): {detail}")]
pub struct Infeasible {
    pub reason: LethalReason,
    pub time_s: f64,
    pub detail: String,
    /// The reason's data, for the reasons that carry some (a joint over
    /// its speed limit: the joint, the time, the speed, the limit).
    pub data: Option<LethalDetail>,
}

impl Infeasible {
    pub fn new(reason: LethalReason, time_s: f64, detail: impl Into<String>) -> Self {
        Infeasible {
            reason,
            time_s,
            detail: detail.into(),
            data: None,
        }
    }
}

/// The joint speed and torque a plan may ask for: a share of every joint's
/// URDF limits (`velocity`, `effort`), so that a servo can still catch up.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointLimits {
    /// The share of each limit a plan may use (0, 1].
    pub share: f64,
}

impl JointLimits {
    /// 90 % of HOAP-1's limits (the URDF's 5 rad/s and 9 N·m).
    pub const HOAP1: JointLimits = JointLimits { share: 0.9 };
}

/// [`JointLimits`] checked on a plan's peaks (see `dynamics::planned_peaks`):
/// speeds first, then torques.
pub fn check_peaks(
    peaks: &super::dynamics::PlannedPeaks,
    limits: JointLimits,
) -> Result<(), Infeasible> {
    for (reason, peak, limit, unit) in [
        (
            LethalReason::JointSpeed,
            peaks.speed,
            peaks.speed_limit,
            "rad/s",
        ),
        (
            LethalReason::JointTorque,
            peaks.torque,
            peaks.torque_limit,
            "N·m",
        ),
    ] {
        let allowed = limit * limits.share;
        if peak.value.abs() > allowed {
            let name = JOINT_NAMES.get(peak.joint).copied().unwrap_or("?");
            return Err(Infeasible {
                reason,
                time_s: peak.at_s,
                detail: format!(
                    "{name} at {:.2} {unit}, over {:.2} {unit} ({} % of its {limit} {unit})",
                    peak.value.abs(),
                    allowed,
                    limits.share * 100.0
                ),
                data: Some(LethalDetail {
                    joint: Some(peak.joint as u32),
                    at_s: Some(peak.at_s),
                    value: peak.value.abs(),
                    limit: allowed,
                    robots: None,
                }),
            });
        }
    }
    Ok(())
}

use hoap_models::{JOINT_NAMES, Robot};

use super::balance::Balanced;
use super::schedule::{FrameRef, feet_collide, lowest_corner};
use super::support::support_polygon;

/// Allowed penetration of a swinging sole corner below the floor (rounding) [m].
const FLOOR_TOLERANCE_M: f64 = 1e-6;

/// Feet interpenetrating in any frame: the two soles' floor rectangles
/// overlapping while one of them is low (`schedule::feet_collide`, a
/// conservative clearance rule: legs themselves are not checked), or a
/// swinging sole below the floor.
pub(crate) fn check_feet(robot: &Robot, refs: &[FrameRef]) -> Result<(), Infeasible> {
    for r in refs {
        if feet_collide(robot, &r.soles[0], &r.soles[1]) {
            return Err(Infeasible::new(
                LethalReason::FeetInterpenetrate,
                r.time_s,
                "the feet overlap",
            ));
        }
        for (i, sole) in r.soles.iter().enumerate() {
            if !r.down[i] && lowest_corner(robot, sole) < -FLOOR_TOLERANCE_M {
                return Err(Infeasible::new(
                    LethalReason::FeetInterpenetrate,
                    r.time_s,
                    "a swinging foot goes below the floor",
                ));
            }
        }
    }
    Ok(())
}

/// Every joint of every frame inside its URDF limits.
pub(crate) fn check_joint_limits(
    robot: &Robot,
    refs: &[FrameRef],
    b: &Balanced,
) -> Result<(), Infeasible> {
    for (r, q) in refs.iter().zip(&b.q) {
        for (j, (joint, &v)) in robot.joints.iter().zip(q).enumerate() {
            if !(v >= joint.lower - 1e-9 && v <= joint.upper + 1e-9) {
                return Err(Infeasible::new(
                    LethalReason::JointLimit,
                    r.time_s,
                    format!(
                        "{} = {v:.4} rad outside [{:.4}, {:.4}]",
                        JOINT_NAMES[j], joint.lower, joint.upper
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The computed ZMP inside the support polygon in every frame; returns the
/// smallest signed margin.
pub(crate) fn check_zmp_support(
    robot: &Robot,
    refs: &[FrameRef],
    b: &Balanced,
) -> Result<f64, Infeasible> {
    let mut min_margin = f64::INFINITY;
    let mut cached: Option<(super::support::Support, super::support::Polygon)> = None;
    for (r, s) in refs.iter().zip(&b.samples) {
        let support = r.support();
        let polygon = match &cached {
            Some((last, polygon)) if *last == support => polygon,
            _ => {
                &cached
                    .insert((support, support_polygon(&support, &robot.sole)))
                    .1
            }
        };
        let margin = polygon.margin(s.zmp);
        if margin < 0.0 {
            return Err(Infeasible::new(
                LethalReason::ZmpOutsideSupport,
                r.time_s,
                format!(
                    "ZMP ({:.4}, {:.4}) is {:.2} mm outside the support polygon",
                    s.zmp[0],
                    s.zmp[1],
                    -margin * 1e3
                ),
            ));
        }
        min_margin = min_margin.min(margin);
    }
    Ok(min_margin)
}
