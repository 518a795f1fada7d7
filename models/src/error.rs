//! Errors of the model: loading and validating a URDF ([`ModelError`]) and
//! solving the leg IK ([`IkError`]). Every load error names the file (or the
//! built-in model) it is about.

use thiserror::Error;

/// Why a URDF could not be turned into a [`crate::Robot`].
#[derive(Debug, Error)]
pub enum ModelError {
    #[error("{file}: cannot read the URDF: {error}")]
    Read { file: String, error: std::io::Error },
    #[error("{file}{}: not a valid URDF: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        file: String,
        /// Line of the error when the XML parser reports one.
        line: Option<usize>,
        message: String,
    },
    #[error("{file}: missing joint `{joint}` (expected at index {index})")]
    MissingJoint {
        file: String,
        joint: String,
        index: usize,
    },
    #[error(
        "{file}: unexpected joint `{joint}` (a HOAP-1 model has exactly the 20 joints r_hip_yaw ... l_elbow)"
    )]
    UnexpectedJoint { file: String, joint: String },
    #[error("{file}: joint `{joint}` appears more than once")]
    DuplicateJoint { file: String, joint: String },
    #[error(
        "{file}: joint {index} is `{found}`, expected `{expected}` (joints must be in the HOAP-1 order)"
    )]
    JointOrder {
        file: String,
        index: usize,
        expected: String,
        found: String,
    },
    #[error("{file}: joint `{joint}` is {kind}, expected revolute")]
    NotRevolute {
        file: String,
        joint: String,
        kind: String,
    },
    #[error("{file}: joint `{joint}`: {reason}")]
    BadJoint {
        file: String,
        joint: String,
        reason: String,
    },
    #[error("{file}: link `{link}`: {reason}")]
    BadLink {
        file: String,
        link: String,
        reason: String,
    },
    #[error("{file}: {reason}")]
    Structure { file: String, reason: String },
    #[error(
        "{file}: the {side} leg does not have the shape Kajita's analytic IK needs: joint `{joint}`: {reason}"
    )]
    LegGeometry {
        file: String,
        side: crate::Side,
        joint: String,
        reason: String,
    },
}

impl ModelError {
    /// The file (or built-in source name) the error is about.
    pub fn file(&self) -> &str {
        match self {
            ModelError::Read { file, .. }
            | ModelError::Parse { file, .. }
            | ModelError::MissingJoint { file, .. }
            | ModelError::UnexpectedJoint { file, .. }
            | ModelError::DuplicateJoint { file, .. }
            | ModelError::JointOrder { file, .. }
            | ModelError::NotRevolute { file, .. }
            | ModelError::BadJoint { file, .. }
            | ModelError::BadLink { file, .. }
            | ModelError::Structure { file, .. }
            | ModelError::LegGeometry { file, .. } => file,
        }
    }
}

/// Why the leg IK has no acceptable solution.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum IkError {
    /// The hip-to-ankle distance is outside what the leg can span: longer
    /// than thigh + shank (`reach` is then that sum), or shorter than
    /// |thigh - shank| (`reach` is then that difference).
    #[error(
        "{side} leg: target out of reach: hip-ankle distance {distance:.6} m, reach {reach:.6} m"
    )]
    Unreachable {
        side: crate::Side,
        distance: f64,
        reach: f64,
    },
    /// The unique solution needs a joint beyond its limits.
    #[error(
        "joint `{joint}` would need {value:.6} rad, outside its limits [{lower:.6}, {upper:.6}]"
    )]
    JointLimit {
        joint: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// The waist or sole pose contains NaN or an infinity.
    #[error("{side} leg: the target pose is not finite")]
    NonFinite { side: crate::Side },
}
