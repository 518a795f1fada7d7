//! Sole geometry: the sole rectangle under each foot, the sole frame (on the
//! sole plane right under the ankle axes), its corners, and the standing pose
//! that puts both soles flat on the ground.

use nalgebra::{Isometry3, Point3, Translation3, Vector3};

use crate::{JOINT_COUNT, JointVector, LinkPoses, Robot, Side};

/// The sole rectangle, in the sole frame (x forward, y left, on the sole
/// plane under the ankle axes). For HOAP-1: 0.094 x 0.062, centred 0.011 m
/// forward of the ankle axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleRect {
    /// Forward offset of the rectangle's centre from the ankle axis (m).
    pub center_offset_x: f64,
    /// Half of the length along x (m).
    pub half_length: f64,
    /// Half of the width along y (m).
    pub half_width: f64,
}

impl SoleRect {
    /// The corners in the world, counter-clockwise seen from above when the
    /// sole faces down (front-right, front-left, rear-left, rear-right).
    pub fn corners(&self, sole_pose: &Isometry3<f64>) -> [Point3<f64>; 4] {
        let (x0, hl, hw) = (self.center_offset_x, self.half_length, self.half_width);
        [(x0 + hl, -hw), (x0 + hl, hw), (x0 - hl, hw), (x0 - hl, -hw)]
            .map(|(x, y)| sole_pose * Point3::new(x, y, 0.0))
    }

    /// Whether a point given in the sole frame lies on the rectangle
    /// (ignoring its z).
    pub fn contains_local(&self, p: &Point3<f64>) -> bool {
        (p.x - self.center_offset_x).abs() <= self.half_length && p.y.abs() <= self.half_width
    }
}

/// A whole-body configuration: waist pose and joint angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPose {
    pub waist: Isometry3<f64>,
    pub q: JointVector,
}

impl Robot {
    /// Pose of a sole frame: the point on the sole plane right under the
    /// ankle axes, with the foot's orientation.
    pub fn sole_pose(&self, side: Side, poses: &LinkPoses) -> Isometry3<f64> {
        poses[self.foot_link(side)] * self.foot_to_sole()
    }

    /// The sole frame in the foot (ankle) frame: `ankle_height` straight down.
    pub fn foot_to_sole(&self) -> Translation3<f64> {
        Translation3::new(0.0, 0.0, -self.ankle_height)
    }

    /// The four sole corners of a foot whose sole frame is at `sole_pose`,
    /// counter-clockwise seen from above (see [`SoleRect::corners`]).
    pub fn sole_corners(&self, _side: Side, sole_pose: &Isometry3<f64>) -> [Point3<f64>; 4] {
        self.sole.corners(sole_pose)
    }

    /// Upright standing: all joints 0 and the waist straight above the origin
    /// at the height that puts both soles on z = 0 (0.237 m for HOAP-1).
    pub fn standing_pose(&self) -> BodyPose {
        let q = [0.0; JOINT_COUNT];
        let poses = self.forward_kinematics(&Isometry3::identity(), &q);
        let depth: f64 = Side::BOTH
            .iter()
            .map(|&s| -self.sole_pose(s, &poses).translation.z)
            .sum::<f64>()
            / 2.0;
        BodyPose {
            waist: Isometry3::translation(0.0, 0.0, depth),
            q,
        }
    }

    /// The standing waist height above the soles (m).
    pub fn standing_waist_height(&self) -> f64 {
        self.standing_pose().waist.translation.z
    }

    /// Direction of a sole's normal in the world (the foot frame's z).
    pub fn sole_normal(&self, side: Side, poses: &LinkPoses) -> Vector3<f64> {
        poses[self.foot_link(side)].rotation * Vector3::z()
    }
}
