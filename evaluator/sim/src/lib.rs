//! The rapier3d simulation of HOAP-1: multibody robot with position servos
//! (`robot`, `servo`), floor, ball and box (`scene`), sensors (`sensors`), fall
//! detection (`fall`), and stepping a joint trajectory (`simulation`).
//! `convert` is the nalgebra/glam boundary.

mod convert;
mod episode;
mod fall;
mod robot;
mod scene;
mod sensors;
mod servo;
mod simulation;

pub use episode::{Simulated, hoap1, simulate};
pub use fall::{FallCause, FallParams};
pub use robot::{BodyError, BodyModel};
pub use scene::{
    BallParams, BallProfile, BoxParams, FloorParams, MassMatrix, Props, SceneParams, StepParams,
};
pub use servo::{ServoCommand, ServoControl, ServoParams, ServoProfile};
pub use simulation::{
    BALL_MOVING_MPS, BallContact, BallEnd, RollParams, SEATED_HOLD_S, SEATED_MAX_SPEED_MPS,
    SEATED_MAX_TILT_RAD, SEATED_MIN_WEIGHT_SHARE, SimOutcome, SimSettings, Simulation, TraceRow,
    roll_to_rest, run, seated,
};
