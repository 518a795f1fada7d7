//! Kajita's analytic 6-DOF leg inverse kinematics: from a waist pose and a
//! sole pose to hip yaw, hip roll, hip pitch, knee, ankle pitch and ankle
//! roll. The model is checked at load time to have the leg shape this closed
//! form needs (see [`crate::LegGeometry`]).
//!
//! Derivation (our own, after Kajita et al., "Introduction to Humanoid
//! Robotics", and `IK_leg.m`): the ankle target is the sole point raised by
//! the ankle height along the sole's z. Seen from the ankle in the foot frame,
//! the hip is at `r`; the knee follows from |r| by the law of cosines
//! (knee >= 0), the ankle roll from the direction of `r` in the foot's y-z
//! plane (taken in (-pi/2, pi/2]), the ankle pitch from its x-z direction,
//! and the hip angles from the remaining rotation Rz(yaw) Rx(roll) Ry(pitch)
//! (hip roll in (-pi/2, pi/2)). Within the joint limits that solution is the
//! only one, so inverse and forward kinematics agree exactly.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

use crate::{IkError, JointVector, Robot, Side};

/// How far (m) a target may lie beyond the leg's reach and still be solved
/// (as the fully stretched or folded leg); absorbs rounding in FK outputs.
pub const REACH_TOLERANCE: f64 = 1e-9;

/// How far (rad) a solution may lie beyond a joint limit and still be
/// accepted (then clamped onto the limit); absorbs rounding.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

impl Robot {
    /// Leg joint angles (hip yaw, hip roll, hip pitch, knee, ankle pitch,
    /// ankle roll) that put the sole frame of `side` at `sole` with the waist
    /// at `waist`, all within the joint limits.
    pub fn leg_ik(
        &self,
        side: Side,
        waist: &Isometry3<f64>,
        sole: &Isometry3<f64>,
    ) -> Result<[f64; 6], IkError> {
        let angles = self.leg_ik_unchecked(side, waist, sole)?;
        self.check_leg_limits(side, angles)
    }

    /// [`Robot::leg_ik`] without the joint limit check: the closed-form
    /// solution as it is (still an error for unreachable or non-finite
    /// targets, never NaN).
    pub fn leg_ik_unchecked(
        &self,
        side: Side,
        waist: &Isometry3<f64>,
        sole: &Isometry3<f64>,
    ) -> Result<[f64; 6], IkError> {
        if !is_finite(waist) || !is_finite(sole) {
            return Err(IkError::NonFinite { side });
        }
        let leg = self.leg(side);
        let (a, b) = (leg.thigh, leg.shank);
        let hip = waist * Point3::from(leg.hip_offset);
        let ankle = sole * Point3::new(0.0, 0.0, self.ankle_height);
        // The hip seen from the ankle, in the foot frame.
        let r = sole.rotation.inverse_transform_vector(&(hip - ankle));
        let distance = r.norm();
        let (far, near) = (a + b, (a - b).abs());
        if distance > far + REACH_TOLERANCE {
            return Err(IkError::Unreachable {
                side,
                distance,
                reach: far,
            });
        }
        if distance < near - REACH_TOLERANCE {
            return Err(IkError::Unreachable {
                side,
                distance,
                reach: near,
            });
        }
        let cos_knee = ((distance * distance - a * a - b * b) / (2.0 * a * b)).clamp(-1.0, 1.0);
        let knee = cos_knee.acos();

        let mut ankle_roll = r.y.atan2(r.z);
        if ankle_roll > FRAC_PI_2 {
            ankle_roll -= PI;
        } else if ankle_roll < -FRAC_PI_2 {
            ankle_roll += PI;
        }
        let (sr, cr) = ankle_roll.sin_cos();
        // The hip in the ankle-pitch frame is (r.x, 0, up).
        let up = r.y * sr + r.z * cr;
        let (sk, ck) = knee.sin_cos();
        let ankle_pitch = wrap((-a * sk).atan2(a * ck + b) - r.x.atan2(up));

        // What is left for the hip: Rz(yaw) Rx(roll) Ry(pitch).
        let rest = waist.rotation.inverse()
            * sole.rotation
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -ankle_roll)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -(knee + ankle_pitch));
        let m = rest.to_rotation_matrix();
        let m = m.matrix();
        let hip_yaw = (-m[(0, 1)]).atan2(m[(1, 1)]);
        let (sy, cy) = hip_yaw.sin_cos();
        let hip_roll = m[(2, 1)].atan2(-m[(0, 1)] * sy + m[(1, 1)] * cy);
        let hip_pitch = (-m[(2, 0)]).atan2(m[(2, 2)]);
        Ok([hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll])
    }

    /// Checks six leg angles against the side's joint limits; angles within
    /// [`LIMIT_TOLERANCE`] of a limit are clamped onto it.
    pub fn check_leg_limits(&self, side: Side, angles: [f64; 6]) -> Result<[f64; 6], IkError> {
        let mut out = angles;
        for (value, &j) in out.iter_mut().zip(&side.leg_joints()) {
            let joint = &self.joints[j];
            if *value < joint.lower - LIMIT_TOLERANCE || *value > joint.upper + LIMIT_TOLERANCE {
                return Err(IkError::JointLimit {
                    joint: joint.name.clone(),
                    value: *value,
                    lower: joint.lower,
                    upper: joint.upper,
                });
            }
            *value = value.clamp(joint.lower, joint.upper);
        }
        Ok(out)
    }

    /// Solves both legs for one waist pose and writes the angles into `q`
    /// (arm angles untouched). `soles` is indexed by [`Side::index`]. On error
    /// `q` is left unchanged.
    pub fn solve_legs(
        &self,
        waist: &Isometry3<f64>,
        soles: &[Isometry3<f64>; 2],
        q: &mut JointVector,
    ) -> Result<(), IkError> {
        let right = self.leg_ik(Side::Right, waist, &soles[0])?;
        let left = self.leg_ik(Side::Left, waist, &soles[1])?;
        set_leg(q, Side::Right, &right);
        set_leg(q, Side::Left, &left);
        Ok(())
    }
}

/// Writes six leg angles (IK order) into a joint vector.
pub fn set_leg(q: &mut JointVector, side: Side, angles: &[f64; 6]) {
    for (&j, &a) in side.leg_joints().iter().zip(angles) {
        q[j] = a;
    }
}

/// Reads a leg's six angles (IK order) from a joint vector.
pub fn leg_angles(q: &JointVector, side: Side) -> [f64; 6] {
    side.leg_joints().map(|j| q[j])
}

fn is_finite(pose: &Isometry3<f64>) -> bool {
    pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite())
}

/// An angle wrapped into (-pi, pi].
fn wrap(angle: f64) -> f64 {
    if angle > PI {
        angle - 2.0 * PI
    } else if angle <= -PI {
        angle + 2.0 * PI
    } else {
        angle
    }
}
