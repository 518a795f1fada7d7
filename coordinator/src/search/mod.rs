//! The search core: problems, operators, GA, MOGA, NSGA-II and the island model. No I/O.

pub(crate) mod algorithm;
pub(crate) mod archive;
pub(crate) mod dominance;
pub(crate) mod engine;
pub(crate) mod ga;
pub(crate) mod hypervolume;
pub(crate) mod island;
pub(crate) mod live;
pub(crate) mod moga;
pub(crate) mod nsga2;
pub(crate) mod operators;
pub(crate) mod problem;
pub(crate) mod selection;

pub use algorithm::Algorithm;
pub use engine::InitConfig;
pub(crate) use engine::RngState;
pub use engine::{
    AlgorithmKind, Evolution, GenerationReport, SavedSearch, Search, SearchConfig, SearchError,
    SearchState, front_hypervolume, resume, start,
};
pub use ga::GaConfig;
pub use island::MigrationConfig;
pub use moga::MogaConfig;
pub use operators::{CrossoverConfig, CrossoverKind, MutationConfig, MutationKind};
pub(crate) use operators::{crossover, mutate};
pub use problem::{Individual, Problem};
