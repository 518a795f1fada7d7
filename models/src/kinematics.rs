//! Forward kinematics (the world pose of every link frame) and the centre of
//! mass of each link and of the whole body.

use std::ops::Index;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

use crate::{JointVector, Robot};

/// World poses of all link frames, indexed like [`Robot::links`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkPoses {
    pub poses: Vec<Isometry3<f64>>,
}

impl LinkPoses {
    /// An empty buffer for [`Robot::forward_kinematics_into`].
    pub fn new() -> LinkPoses {
        LinkPoses::default()
    }

    pub fn len(&self) -> usize {
        self.poses.len()
    }

    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    pub fn iter(&self) -> std::slice::Iter<'_, Isometry3<f64>> {
        self.poses.iter()
    }
}

impl Index<usize> for LinkPoses {
    type Output = Isometry3<f64>;
    fn index(&self, link: usize) -> &Isometry3<f64> {
        &self.poses[link]
    }
}

impl Robot {
    /// World pose of every link frame for a waist (root) pose and joint
    /// angles. Angles are used as given (limits are not checked here).
    pub fn forward_kinematics(&self, waist: &Isometry3<f64>, q: &JointVector) -> LinkPoses {
        let mut out = LinkPoses::new();
        self.forward_kinematics_into(waist, q, &mut out);
        out
    }

    /// [`Robot::forward_kinematics`] into a reusable buffer (no allocation
    /// once the buffer has grown to the link count).
    pub fn forward_kinematics_into(
        &self,
        waist: &Isometry3<f64>,
        q: &JointVector,
        out: &mut LinkPoses,
    ) {
        out.poses.clear();
        out.poses.push(*waist);
        // Link j + 1 is the child of joint j, and every parent comes first.
        for (joint, &angle) in self.joints.iter().zip(q) {
            let parent = out.poses[joint.parent_link];
            let turn = UnitQuaternion::from_axis_angle(&joint.axis, angle);
            out.poses.push(parent * joint.origin * turn);
        }
    }

    /// World position of every link's centre of mass.
    pub fn link_com_world(&self, poses: &LinkPoses) -> Vec<Point3<f64>> {
        let mut out = Vec::with_capacity(self.links.len());
        self.link_com_world_into(poses, &mut out);
        out
    }

    /// [`Robot::link_com_world`] into a reusable buffer.
    pub fn link_com_world_into(&self, poses: &LinkPoses, out: &mut Vec<Point3<f64>>) {
        out.clear();
        out.extend(
            self.links
                .iter()
                .zip(poses.iter())
                .map(|(link, pose)| pose * Point3::from(link.com)),
        );
    }

    /// Whole-body centre of mass in the world frame.
    pub fn center_of_mass(&self, poses: &LinkPoses) -> Point3<f64> {
        let mut weighted = Vector3::zeros();
        let mut mass = 0.0;
        for (link, pose) in self.links.iter().zip(poses.iter()) {
            weighted += (pose * Point3::from(link.com)).coords * link.mass;
            mass += link.mass;
        }
        Point3::from(weighted / mass)
    }
}
