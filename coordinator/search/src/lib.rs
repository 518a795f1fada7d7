//! The search core: problems, operators, GA, MOGA, NSGA-II and the island
//! model, and the [`Backend`] it asks for evaluations. No I/O, and no task:
//! a task reaches it as a `hoap_tasks::TaskDescription` (a [`Problem`]) and
//! as the evaluations a backend returns. A crate of its own so that Cargo
//! keeps what it may use: hoap-tasks' descriptions and evaluations, never the
//! runs, the backends' transports or the comparison of runs.

pub(crate) mod algorithm;
pub(crate) mod archive;
mod backend;
pub(crate) mod dominance;
pub(crate) mod engine;
pub(crate) mod ga;
pub(crate) mod island;
pub(crate) mod live;
pub(crate) mod moga;
pub(crate) mod nsga2;
pub(crate) mod operators;
pub(crate) mod problem;
pub(crate) mod selection;
pub(crate) mod stop;

pub use algorithm::Algorithm;
pub use engine::InitConfig;
pub use engine::RngState;
pub use engine::{
    AlgorithmKind, Evolution, GenerationReport, SavedSearch, Search, SearchConfig, SearchError,
    SearchState, front_hypervolume, resume, start,
};
pub use ga::GaConfig;
pub use island::MigrationConfig;
pub use moga::MogaConfig;
pub use operators::{CrossoverConfig, CrossoverKind, MutationConfig, MutationKind};
pub use operators::{crossover, mutate};
pub use problem::{Individual, Problem, ProblemError};

pub use archive::Archive;
pub use backend::{Backend, BackendError, BackendStats, Finished, HostUsage, collect_batch};
pub use ga::better;
pub use stop::{Interrupted, Stop};
