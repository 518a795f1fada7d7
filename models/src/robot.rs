//! The kinematic model as plain data: [`Robot`], its [`Link`]s and [`Joint`]s,
//! and the per-leg dimensions the analytic IK uses ([`LegGeometry`]).

use std::path::Path;
use std::sync::OnceLock;

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

use crate::{HOAP1_SOURCE, HOAP1_URDF, JointVector, ModelError, Side, SoleRect};

/// A collision box: its centre pose in the link frame and its half extents.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxShape {
    pub origin: Isometry3<f64>,
    pub half_extents: Vector3<f64>,
}

/// A rigid link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub name: String,
    /// kg.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in link-frame axes (kg m²).
    pub inertia: Matrix3<f64>,
    pub collision: Vec<BoxShape>,
    /// The joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
}

/// A revolute joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    /// Index into [`Robot::links`].
    pub parent_link: usize,
    /// Index into [`Robot::links`]; always the joint's index + 1.
    pub child_link: usize,
    /// Pose of the joint (and child link) frame in the parent link frame at
    /// angle 0.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// rad.
    pub lower: f64,
    /// rad.
    pub upper: f64,
    /// N m (a simulator setting for HOAP-1, see the URDF).
    pub effort: f64,
    /// rad/s.
    pub velocity: f64,
}

/// The dimensions of one leg, checked at load time to have the shape of
/// Kajita's analytic IK (hip yaw-roll-pitch axes meeting in one point, knee
/// and ankle pitch parallel to the hip pitch, ankle pitch-roll meeting in one
/// point, thigh and shank straight down in the zero pose).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegGeometry {
    /// The hip point (where the three hip axes meet) in the waist frame.
    pub hip_offset: Vector3<f64>,
    /// Hip pitch axis to knee axis (m).
    pub thigh: f64,
    /// Knee axis to ankle axes (m).
    pub shank: f64,
}

/// The humanoid: links (link 0 is the root, link `j + 1` the child of joint
/// `j`), joints in the fixed HOAP-1 order, sole geometry and leg dimensions.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The URDF's robot name.
    pub name: String,
    /// Where the model came from (a file path, or [`HOAP1_SOURCE`]).
    pub source: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// The sole rectangle in the foot frame (same for both feet).
    pub sole: SoleRect,
    /// Ankle axes to the sole plane (m).
    pub ankle_height: f64,
    /// Leg dimensions, indexed by [`Side::index`].
    pub legs: [LegGeometry; 2],
}

impl Robot {
    /// The built-in HOAP-1 model (a copy of [`Robot::hoap1_ref`]). Its URDF is
    /// compiled in and tested, so this cannot fail in practice; it panics only
    /// if that file were broken.
    pub fn hoap1() -> Robot {
        Robot::hoap1_ref().clone()
    }

    /// The built-in HOAP-1 model, parsed once per process.
    pub fn hoap1_ref() -> &'static Robot {
        static HOAP1: OnceLock<Robot> = OnceLock::new();
        HOAP1.get_or_init(|| match Robot::from_urdf_str(HOAP1_URDF, HOAP1_SOURCE) {
            Ok(robot) => robot,
            Err(e) => panic!("the built-in HOAP-1 URDF is invalid: {e}"),
        })
    }

    /// Loads and validates a URDF file.
    pub fn from_urdf_file(path: &Path) -> Result<Robot, ModelError> {
        use std::io::Read;
        let file = path.display().to_string();
        let read = |error| ModelError::Read {
            file: file.clone(),
            error,
        };
        let mut text = String::new();
        std::fs::File::open(path)
            .map_err(read)?
            .take(crate::MAX_URDF_BYTES + 1)
            .read_to_string(&mut text)
            .map_err(read)?;
        if text.len() as u64 > crate::MAX_URDF_BYTES {
            return Err(ModelError::Parse {
                file,
                line: None,
                message: format!("larger than {} bytes", crate::MAX_URDF_BYTES),
            });
        }
        Robot::from_urdf_str(&text, &file)
    }

    /// Loads and validates URDF text; `source` names it in errors.
    pub fn from_urdf_str(text: &str, source: &str) -> Result<Robot, ModelError> {
        crate::urdf::load(text, source)
    }

    /// Sum of all link masses (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// Index of the link with this name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The root link's index (always 0).
    pub fn root_link(&self) -> usize {
        0
    }

    /// The foot link of a side: the child of its ankle roll joint. Its frame
    /// sits on the ankle axes.
    pub fn foot_link(&self, side: Side) -> usize {
        self.joints[side.leg_joints()[5]].child_link
    }

    /// The leg dimensions of a side.
    pub fn leg(&self, side: Side) -> &LegGeometry {
        &self.legs[side.index()]
    }

    /// Ankle axes to the sole plane (m); 0.040 for HOAP-1.
    pub fn ankle_height(&self) -> f64 {
        self.ankle_height
    }

    /// Lower joint limits, in joint order.
    pub fn lower_limits(&self) -> JointVector {
        std::array::from_fn(|i| self.joints[i].lower)
    }

    /// Upper joint limits, in joint order.
    pub fn upper_limits(&self) -> JointVector {
        std::array::from_fn(|i| self.joints[i].upper)
    }

    /// Whether every angle is within its joint's limits.
    pub fn within_limits(&self, q: &JointVector) -> bool {
        q.iter()
            .zip(&self.joints)
            .all(|(&a, j)| a >= j.lower && a <= j.upper)
    }
}
