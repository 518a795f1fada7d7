//! The rapier3d simulation of HOAP-1: robots as values (`instance`: each with
//! its own body, servos, zero offsets, soles and place), each a multibody
//! with servos (`robot`, `servo`) in one world with the floor, ball and box
//! (`scene`), sensors (`sensors`), fall detection (`fall`), and stepping
//! every robot's joint trajectory (`simulation`, `episode`).
//! `convert` is the nalgebra/glam boundary.

mod convert;
mod distribution;
mod episode;
mod fall;
mod grip;
mod instance;
mod robot;
mod scene;
mod sensors;
mod servo;
mod simulation;

pub use distribution::{RobotDistribution, RobotParameters, RobotSample};
pub use episode::{RobotMotion, Simulated, simulate};
pub use fall::{FallCause, FallParams};
pub use instance::{
    MAX_BACKLASH_RAD, MAX_LATENCY_STEPS, NOMINAL_SOLE_FRICTION, Placement, Push, RobotInstance,
};
pub use robot::{BodyError, BodyModel};
pub use scene::{
    BallParams, BallProfile, BoxParams, FloorParams, MassMatrix, Props, SceneParams, StepParams,
};
pub use servo::{ServoCommand, ServoControl, ServoParams, ServoProfile};
pub use simulation::{
    BALL_MOVING_MPS, BallContact, BallEnd, RobotOutcome, RobotTouch, RollParams, SEATED_HOLD_S,
    SEATED_MAX_SPEED_MPS, SEATED_MAX_TILT_RAD, SEATED_MIN_WEIGHT_SHARE, SceneRobot, SimOutcome,
    SimSettings, Simulation, Start, TraceRow, roll_to_rest, run, seated,
};

/// Most robots one world holds (each has its own collision group).
pub const MAX_ROBOTS: usize = 16;
