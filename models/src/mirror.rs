//! Left-right mirror images of poses, and the overlap of two collision boxes.
//!
//! The mirror is the reflection `y -> -y` of the robot's own frame (its
//! sagittal plane). Mirrored, a rotation about axis `a` by `θ` becomes the
//! rotation about the reflected axis `M a` by `-θ`; so joint `j`'s mirror
//! is its partner on the other side (`r_` and `l_` swapped) carrying the
//! angle `s_j · q_j`, where `s_j = -(b · M a)` for the partner's axis `b`:
//! `+1` for pitch joints, `-1` for roll and yaw joints on a robot whose two
//! sides have the same axes. [`Robot::mirror_map`] reads both from the URDF,
//! so a model whose axes are flipped on one side mirrors correctly too.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::{JOINT_COUNT, JointVector, Robot};

/// The reflection of the robot's frame in its sagittal (x-z) plane.
fn reflection() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0))
}

/// Where each joint's angle goes in the mirror image, and with what sign.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MirrorMap {
    /// Joint `j`'s partner on the other side of the body.
    pub partner: [usize; JOINT_COUNT],
    /// The sign joint `j`'s angle takes on its partner (`+1` or `-1`).
    pub sign: [f64; JOINT_COUNT],
}

impl MirrorMap {
    /// The mirror image of joint angles `q`.
    pub fn joints(&self, q: &JointVector) -> JointVector {
        let mut out = [0.0; JOINT_COUNT];
        for (j, &v) in q.iter().enumerate() {
            out[self.partner[j]] = self.sign[j] * v;
        }
        out
    }
}

/// The mirror image of a pose (in the frame it is given in): its position
/// reflected in y, its rotation conjugated by the reflection.
///
/// ```
/// use hoap_models::mirror_pose;
/// use nalgebra::{Isometry3, Vector3};
/// let p = Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.4, 0.0, 0.0));
/// let m = mirror_pose(&p);
/// assert!((m.translation.vector - Vector3::new(0.1, -0.2, 0.3)).norm() < 1e-12);
/// // a roll turns the other way
/// assert!((m.rotation.euler_angles().0 + 0.4).abs() < 1e-12);
/// // and mirroring twice gives the pose back
/// assert!((mirror_pose(&m).to_homogeneous() - p.to_homogeneous()).norm() < 1e-12);
/// ```
pub fn mirror_pose(pose: &Isometry3<f64>) -> Isometry3<f64> {
    let m = reflection();
    let r = m * pose.rotation.to_rotation_matrix().matrix() * m;
    let rotation = UnitQuaternion::from_matrix(&r);
    let t = m * pose.translation.vector;
    Isometry3::from_parts(Translation3::from(t), rotation)
}

impl Robot {
    /// The mirror map of this model: partners by name (`r_` against `l_`),
    /// signs from the joints' axes. `None` if a joint has no partner or the
    /// partner's axis is not the mirror image of its own (up to sign).
    pub fn mirror_map(&self) -> Option<MirrorMap> {
        let m = reflection();
        let mut partner = [0; JOINT_COUNT];
        let mut sign = [0.0; JOINT_COUNT];
        for (j, joint) in self.joints.iter().enumerate() {
            let other = if let Some(rest) = joint.name.strip_prefix("r_") {
                format!("l_{rest}")
            } else if let Some(rest) = joint.name.strip_prefix("l_") {
                format!("r_{rest}")
            } else {
                return None;
            };
            let p = self.joints.iter().position(|k| k.name == other)?;
            let dot = self.joints[p].axis.dot(&(m * joint.axis.into_inner()));
            if (dot.abs() - 1.0).abs() > 1e-9 {
                return None;
            }
            partner[j] = p;
            sign[j] = -dot.signum();
        }
        Some(MirrorMap { partner, sign })
    }
}

/// Whether two boxes (centre poses, half extents) overlap, by the separating
/// axis test over their 15 candidate axes; with the depth of the overlap
/// along the axis that separates them least [m] (a lower bound of the
/// distance either must move to part them).
pub fn boxes_overlap(
    a: &Isometry3<f64>,
    a_half: &Vector3<f64>,
    b: &Isometry3<f64>,
    b_half: &Vector3<f64>,
) -> Option<f64> {
    let ra = a.rotation.to_rotation_matrix();
    let rb = b.rotation.to_rotation_matrix();
    let axes_a: [Vector3<f64>; 3] = [ra * Vector3::x(), ra * Vector3::y(), ra * Vector3::z()];
    let axes_b: [Vector3<f64>; 3] = [rb * Vector3::x(), rb * Vector3::y(), rb * Vector3::z()];
    let d = b.translation.vector - a.translation.vector;
    let radius = |axes: &[Vector3<f64>; 3], half: &Vector3<f64>, n: &Vector3<f64>| {
        (0..3).map(|i| half[i] * axes[i].dot(n).abs()).sum::<f64>()
    };
    let mut least = f64::INFINITY;
    let mut test = |n: Vector3<f64>| -> bool {
        let len = n.norm();
        if len < 1e-9 {
            return true; // parallel edges: the face axes decide
        }
        let n = n / len;
        let overlap = radius(&axes_a, a_half, &n) + radius(&axes_b, b_half, &n) - d.dot(&n).abs();
        least = least.min(overlap);
        overlap > 0.0
    };
    for i in 0..3 {
        if !test(axes_a[i]) || !test(axes_b[i]) {
            return None;
        }
    }
    for ea in &axes_a {
        for eb in &axes_b {
            if !test(ea.cross(eb)) {
                return None;
            }
        }
    }
    Some(least)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    #[test]
    fn hoap1_mirrors_pitch_as_itself_and_roll_and_yaw_turned() {
        let robot = Robot::hoap1();
        let map = robot.mirror_map().expect("HOAP-1 is symmetric");
        for (j, name) in crate::JOINT_NAMES.iter().enumerate() {
            let p = map.partner[j];
            assert_ne!(p, j);
            assert_eq!(map.partner[p], j);
            assert_eq!(&crate::JOINT_NAMES[p][2..], &name[2..]);
            // Pitch joints, knees and elbows turn about y; rolls about x and
            // yaws about z, on both sides alike.
            let expected = if name.contains("roll") || name.contains("yaw") {
                -1.0
            } else {
                1.0
            };
            assert_eq!(map.sign[j], expected, "{name}");
        }
    }

    #[test]
    fn a_mirrored_pose_puts_every_link_at_its_partners_mirror_image() {
        let robot = Robot::hoap1();
        let map = robot.mirror_map().unwrap();
        let mut q = [0.0; JOINT_COUNT];
        for (j, v) in q.iter_mut().enumerate() {
            *v = 0.05 * (j as f64 + 1.0) * if j % 2 == 0 { 1.0 } else { -1.0 };
        }
        let waist = Isometry3::new(Vector3::new(0.02, 0.03, 0.2), Vector3::new(0.05, -0.1, 0.2));
        let poses = robot.forward_kinematics(&waist, &q);
        let mirrored = robot.forward_kinematics(&mirror_pose(&waist), &map.joints(&q));
        for j in 0..JOINT_COUNT {
            let link = robot.joints[j].child_link;
            let partner = robot.joints[map.partner[j]].child_link;
            let expected = mirror_pose(&poses[link]).translation.vector;
            let got = mirrored[partner].translation.vector;
            assert!(
                (expected - got).norm() < 1e-9,
                "{}: {expected:?} against {got:?}",
                robot.joints[j].name
            );
        }
    }

    #[test]
    fn boxes_overlap_when_they_meet_and_not_when_apart() {
        let half = Vector3::new(0.05, 0.05, 0.05);
        let a = Isometry3::identity();
        let near = Isometry3::translation(0.09, 0.0, 0.0);
        let far = Isometry3::translation(0.11, 0.0, 0.0);
        let depth = boxes_overlap(&a, &half, &near, &half).expect("overlap");
        assert!((depth - 0.01).abs() < 1e-12, "{depth}");
        assert_eq!(boxes_overlap(&a, &half, &far, &half), None);
        // Turned 45° about z, the corner reaches 0.0707 m: 0.12 apart they
        // part, 0.11 apart they meet.
        let turned =
            |x| Isometry3::new(Vector3::new(x, 0.0, 0.0), Vector3::new(0.0, 0.0, FRAC_PI_4));
        assert!(boxes_overlap(&a, &half, &turned(0.11), &half).is_some());
        assert_eq!(boxes_overlap(&a, &half, &turned(0.125), &half), None);
        // Edge against edge: ridges crossing at right angles, 0.0707 m above
        // and below the centres; only the cross product of the two edges
        // (world z, no face's normal) separates them at 0.15.
        let tilted = Isometry3::new(Vector3::zeros(), Vector3::new(FRAC_PI_4, 0.0, 0.0));
        let other = Isometry3::new(
            Vector3::new(0.0, 0.0, 0.15),
            Vector3::new(0.0, FRAC_PI_4, 0.0),
        );
        assert_eq!(boxes_overlap(&tilted, &half, &other, &half), None);
        let closer = Isometry3::new(
            Vector3::new(0.0, 0.0, 0.13),
            Vector3::new(0.0, FRAC_PI_4, 0.0),
        );
        assert!(boxes_overlap(&tilted, &half, &closer, &half).is_some());
    }
}
