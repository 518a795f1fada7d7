//! The evaluator: turns genes into a motion, a motion into a ZMP-consistent
//! joint trajectory (`pipeline`), simulates it in rapier3d (`sim`), and scores
//! it against a task (`task`). The `hoap-evaluator` binary serves these
//! evaluations to a coordinator over iceoryx2 (`worker`).

pub mod cpu;
pub mod evaluation;
pub mod pipeline;
pub mod sim;
pub mod stability;
pub mod task;
pub mod toml_place;
pub mod worker;

pub use evaluation::{ErrorKind, Evaluation, LethalReason, Metrics, Status};
pub use task::TaskSpec;
