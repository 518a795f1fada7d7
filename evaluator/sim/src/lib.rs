//! The rapier3d simulation of HOAP-1: multibody robot with position servos
//! (`robot`, `servo`), floor, ball and box (`scene`), sensors (`sensors`), fall
//! detection (`fall`), and stepping a joint trajectory (`simulation`).
//! `convert` is the nalgebra/glam boundary.

pub mod convert;
pub mod episode;
pub mod fall;
pub mod robot;
pub mod scene;
pub mod sensors;
pub mod servo;
pub mod simulation;

pub use episode::{Simulated, hoap1, simulate};
pub use fall::{FallCause, FallParams};
pub use robot::{BodyError, BodyModel};
pub use scene::SceneParams;
pub use servo::ServoParams;
pub use simulation::{SimOutcome, SimSettings, Simulation};
