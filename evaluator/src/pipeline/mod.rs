//! The pose-to-motion pipeline of the paper (sections 3.2 to 3.5): poses
//! (`pose`), motion files (`motion`), footholds and support polygons
//! (`support`), interpolation (`spline`, solved by `thomas`), the multibody
//! ZMP (`zmp`), Nishiwaki's waist correction (`balance`), the sampled output
//! (`trajectory`), feasibility reasons (`feasibility`) and CSV export (`export`).

pub mod feasibility;
pub mod motion;
pub mod pose;
pub mod spline;
pub mod support;
pub mod thomas;
pub mod trajectory;

/// One angle per joint (URDF order), as in `hoap_models`.
pub type JointVector = [f64; 20];

pub use feasibility::Infeasible;
pub use motion::{Keyframe, Motion, MotionError};
pub use pose::{GENE_COUNT, Pose, SupportType};
pub use trajectory::{Frame, Support, Trajectory};

/// Knobs of the conversion. `Default` gives the values the project uses.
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
}

impl Default for PipelineSettings {
    fn default() -> Self {
        PipelineSettings {
            dt: 0.002,
            zmp_tolerance_m: 0.0005,
            max_iterations: 30,
            gravity: 9.81,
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
}

/// A converted motion: its trajectory and how the conversion went.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub trajectory: Trajectory,
    pub report: PlanReport,
}
