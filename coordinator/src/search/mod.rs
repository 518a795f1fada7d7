//! The search core: problems, operators, GA, MOGA, NSGA-II and the island model. No I/O.

pub mod algorithm;
pub mod archive;
pub mod dominance;
pub mod engine;
pub mod ga;
pub mod hypervolume;
pub mod island;
pub mod moga;
pub mod nsga2;
pub mod operators;
pub mod problem;
pub mod selection;

pub use algorithm::Algorithm;
pub use engine::{
    AlgorithmKind, Evolution, GenerationReport, RngState, SavedSearch, Search, SearchConfig,
    SearchError, SearchState, resume, start,
};
pub use operators::{
    CrossoverConfig, CrossoverKind, MutationConfig, MutationKind, crossover, mutate,
};
pub use problem::{Individual, Problem};
