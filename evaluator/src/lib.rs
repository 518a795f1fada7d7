//! The evaluator process: the iceoryx2 loop of the `hoap-evaluator` binary
//! (`worker`), which joins a run, reads its task file and answers each job;
//! and the remote evaluator (`remote`), which joins a run on another host
//! over zenoh, fetches its task spec and answers jobs the same way
//! with `TaskSpec::evaluate` from `hoap-tasks`. What an evaluation does lives
//! in `hoap-pipeline`, `hoap-sim` and `hoap-tasks`; what crosses the wire in
//! `hoap-protocol`.

mod remote;
mod worker;

pub use remote::{COORDINATOR_GRACE, RemoteArgs, RemoteExit, serve};
pub use worker::{Exit, FaultKind, Faults, WorkerArgs, WorkerError, run};
