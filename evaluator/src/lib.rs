//! The evaluator process: the iceoryx2 loop of the `hoap-evaluator` binary
//! (`worker`), which joins a run, reads its task file and answers each job
//! with `TaskSpec::evaluate` from `hoap-tasks`. What an evaluation does lives
//! in `hoap-pipeline`, `hoap-sim` and `hoap-tasks`; what crosses the wire in
//! `hoap-protocol`.

mod worker;

pub use worker::{Exit, FaultKind, Faults, WorkerArgs, WorkerError, run};
