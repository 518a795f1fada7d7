//! The HOAP-1 humanoid: its URDF description, forward kinematics, whole-body
//! centre of mass, sole geometry and Kajita's analytic 6-DOF leg inverse
//! kinematics.
//!
//! The model is loaded from a URDF (the built-in `hoap1/hoap1.urdf`, or any
//! file with the same 20 revolute joints in the same order) into plain data
//! ([`Robot`], [`Link`], [`Joint`]). Link `0` is the root (the waist); link
//! `j + 1` is the child of joint `j`, so joint and link indices line up.

mod error;
mod foot;
mod ik;
mod kinematics;
mod mirror;
mod robot;
mod side;
mod urdf;

pub use error::{IkError, ModelError};
pub use foot::{BodyPose, SoleRect};
pub use ik::{LIMIT_TOLERANCE, REACH_TOLERANCE, leg_angles, set_leg};
pub use kinematics::LinkPoses;
pub use mirror::{MirrorMap, boxes_overlap, mirror_pose};
pub use robot::{BoxShape, Joint, LegGeometry, Link, Robot};
pub use side::{JOINT_NAMES, Side, arm_joints, leg_joints};

/// Number of actuated joints of HOAP-1.
pub const JOINT_COUNT: usize = 20;

/// Largest URDF file read [bytes].
pub const MAX_URDF_BYTES: u64 = 4 << 20;
/// Deepest element nesting of a URDF (HOAP-1's is 5): the XML reader
/// underneath recurses per level, so deeper input is refused before it runs.
pub const MAX_URDF_DEPTH: usize = 32;
/// Largest magnitude of a URDF length, position or angle [m, rad].
pub const MAX_URDF_LENGTH: f64 = 100.0;
/// Largest mass [kg], inertia entry [kg m^2], effort [N m] or velocity [rad/s] of a URDF.
pub const MAX_URDF_QUANTITY: f64 = 1e6;

/// One angle per joint, in the order of [`JOINT_NAMES`] (radians).
pub type JointVector = [f64; JOINT_COUNT];

/// The built-in HOAP-1 URDF text (`models/hoap1/hoap1.urdf`).
pub const HOAP1_URDF: &str = include_str!("../hoap1/hoap1.urdf");

/// How [`Robot::hoap1`] names its source in errors and summaries.
pub const HOAP1_SOURCE: &str = "built-in hoap1.urdf";
