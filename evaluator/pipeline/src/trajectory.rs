//! The pipeline's output: a whole-body trajectory sampled every `dt` (2 ms,
//! HOAP-1's control period), with the desired and computed ZMP, the centre of
//! mass and the feet on the floor in every frame.

use nalgebra::Isometry3;

use super::JointVector;
pub use super::support::Support;

/// One control frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub time_s: f64,
    /// All 20 joint angles (URDF order, radians).
    pub q: JointVector,
    /// World pose of the root (waist) link.
    pub waist: Isometry3<f64>,
    /// Desired ZMP on the floor (x, y).
    pub zmp_desired: [f64; 2],
    /// Multibody ZMP of this trajectory, computed from the kinematic model (x, y).
    pub zmp_computed: [f64; 2],
    /// Whole-body centre of mass (world).
    pub com: [f64; 3],
    /// Which feet are on the floor, with their sole poses.
    pub support: Support,
}

/// Frames at a fixed period, the first at time 0, the last at the motion's duration.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    pub dt: f64,
    pub frames: Vec<Frame>,
}

impl Trajectory {
    /// Time of the last frame.
    pub fn duration(&self) -> f64 {
        self.frames.last().map_or(0.0, |f| f.time_s)
    }
}
