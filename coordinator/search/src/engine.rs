//! The generation loop of a search: K islands of one [`Algorithm`] (GA, MOGA
//! or NSGA-II), each breeding, evaluated by a [`Backend`] and surviving at
//! its own pace (`live`: no barrier between islands), migration at fixed
//! generations, the archive. Deterministic: the result depends only on the
//! config, the problem and the seed (a ChaCha8 stream per island), never on
//! the order in which evaluations finish. Does no I/O; observers report on
//! [`GenerationReport`]s and checkpoint [`SavedSearch`]es. The run sees a
//! search as a [`Search`] (made by [`start`] or [`resume`]), whatever its
//! algorithm; [`Evolution`] is the engine generic over the algorithm.
//!
//! Generation 0 is the initial population; each later generation breeds,
//! evaluates and survives once, so a run of `generations` G evaluates
//! K x N x (G + 1) genomes (GA: fewer, elites are not re-evaluated).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::algorithm::{Algorithm, Ga, Moga, Nsga2};
use super::archive::Archive;
use super::ga::GaConfig;
use super::island::{MigrationConfig, in_degree};
use super::live::{Context, Islands, Snapshot, island_rng};
use super::moga::MogaConfig;
use super::operators::{CrossoverConfig, MutationConfig};
use super::problem::{Individual, Problem, ViolationClass};
use super::stop::Stop;
use crate::backend::{Backend, BackendError};
use hoap_indicators::hypervolume_of_costs;

/// Which algorithm every island runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AlgorithmKind {
    Ga,
    Moga,
    Nsga2,
}

impl AlgorithmKind {
    pub fn name(self) -> &'static str {
        match self {
            AlgorithmKind::Ga => "ga",
            AlgorithmKind::Moga => "moga",
            AlgorithmKind::Nsga2 => "nsga2",
        }
    }
}

/// `[init]` in the run config: the initial population.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitConfig {
    /// When the task has a seed genome (its base motion), each island's first
    /// individual is the seed and the others are the seed plus N(0, sigma^2)
    /// per gene (clamped). Without a seed genome genes are uniform in [0, 1].
    pub seeded_sigma: f64,
}

impl Default for InitConfig {
    fn default() -> Self {
        InitConfig { seeded_sigma: 0.05 }
    }
}

/// Everything the search core needs to know.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchConfig {
    pub algorithm: AlgorithmKind,
    pub islands: usize,
    /// Individuals per island.
    pub population: usize,
    pub generations: usize,
    pub seed: u64,
    pub crossover: CrossoverConfig,
    pub mutation: MutationConfig,
    pub migration: MigrationConfig,
    pub ga: GaConfig,
    pub moga: MogaConfig,
    pub init: InitConfig,
    /// Most members the front archive keeps.
    pub archive_capacity: usize,
}

/// Why a search cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    #[error("{field}: {message}")]
    Config {
        field: &'static str,
        message: String,
    },
}

fn config_error(field: &'static str, message: impl Into<String>) -> SearchError {
    SearchError::Config {
        field,
        message: message.into(),
    }
}

impl SearchConfig {
    /// Checks the values against each other and the problem; errors name the field.
    pub fn validate(&self, problem: &Problem) -> Result<(), SearchError> {
        if self.islands < 1 {
            return Err(config_error("islands", "must be at least 1"));
        }
        if self.population < 2 {
            return Err(config_error(
                "population",
                format!("must be at least 2 (got {})", self.population),
            ));
        }
        if self.algorithm == AlgorithmKind::Ga && !problem.has_scalar_fitness() {
            return Err(config_error(
                "algorithm",
                format!(
                    "ga needs a scalar fitness and task {} has none; use moga or nsga2",
                    problem.task
                ),
            ));
        }
        if self.algorithm != AlgorithmKind::Ga && problem.objective_count() < 2 {
            return Err(config_error(
                "algorithm",
                format!("{} needs at least two objectives", self.algorithm.name()),
            ));
        }
        if self.algorithm == AlgorithmKind::Ga && self.ga.elites >= self.population {
            return Err(config_error(
                "ga.elites",
                "must be smaller than the population",
            ));
        }
        if self.ga.tournament < 1 {
            return Err(config_error("ga.tournament", "must be at least 1"));
        }
        let p = self.crossover.probability;
        if !(0.0..=1.0).contains(&p) {
            return Err(config_error(
                "crossover.probability",
                format!("must lie in [0, 1] (got {p})"),
            ));
        }
        if !(self.crossover.blx_alpha >= 0.0 && self.crossover.blx_alpha.is_finite()) {
            return Err(config_error(
                "crossover.blx_alpha",
                "must be finite and non-negative",
            ));
        }
        if !(self.crossover.sbx_eta >= 0.0 && self.crossover.sbx_eta.is_finite()) {
            return Err(config_error(
                "crossover.sbx_eta",
                "must be finite and non-negative",
            ));
        }
        if let Some(p) = self.mutation.probability
            && !(0.0..=1.0).contains(&p)
        {
            return Err(config_error(
                "mutation.probability",
                format!("must lie in [0, 1] (got {p})"),
            ));
        }
        if !(self.mutation.polynomial_eta >= 0.0 && self.mutation.polynomial_eta.is_finite()) {
            return Err(config_error(
                "mutation.polynomial_eta",
                "must be finite and non-negative",
            ));
        }
        if !(self.mutation.gaussian_sigma > 0.0 && self.mutation.gaussian_sigma.is_finite()) {
            return Err(config_error("mutation.gaussian_sigma", "must be positive"));
        }
        if let Some(s) = self.moga.sigma_share
            && !(s > 0.0 && s.is_finite())
        {
            return Err(config_error("moga.sigma_share", "must be positive"));
        }
        if !(self.init.seeded_sigma >= 0.0 && self.init.seeded_sigma.is_finite()) {
            return Err(config_error(
                "init.seeded_sigma",
                "must be finite and non-negative",
            ));
        }
        if self.archive_capacity < 2 {
            return Err(config_error("archive_capacity", "must be at least 2"));
        }
        let incoming = self.migration.migrants * in_degree(self.migration.topology, self.islands);
        if self.islands > 1 && self.migration.interval > 0 && incoming >= self.population {
            return Err(config_error(
                "migration.migrants",
                format!(
                    "{} immigrants per island per migration would replace the whole population of {}",
                    incoming, self.population
                ),
            ));
        }
        Ok(())
    }
}

/// The state of a ChaCha8 stream, enough to continue it exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RngState {
    pub seed: [u8; 32],
    pub stream: u64,
    pub word_pos: u128,
}

impl RngState {
    pub fn of(rng: &ChaCha8Rng) -> Self {
        RngState {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos(),
        }
    }

    pub fn restore(&self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(self.word_pos);
        rng
    }
}

/// Everything that evolves during a search under algorithm state `S`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchState<S> {
    /// Generations completed (0: the initial population is evaluated). None: not started.
    pub generation: Option<usize>,
    /// Genomes evaluated so far.
    pub evaluations: u64,
    pub islands: Vec<Vec<Individual>>,
    /// The algorithm's state of each island (see [`Algorithm::State`]).
    pub island_states: Vec<S>,
    pub archive: Archive,
    /// Each island's stream.
    pub rngs: Vec<RngState>,
}

/// A search saved between generations, whatever its algorithm: what a
/// checkpoint holds. Everything but the algorithm's own state is plain data
/// (readable without knowing the algorithm); `island_states` is the bincode
/// encoding of the islands' [`Algorithm::State`]s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedSearch {
    pub algorithm: AlgorithmKind,
    /// Generations completed (see [`SearchState::generation`]).
    pub generation: Option<usize>,
    pub evaluations: u64,
    pub islands: Vec<Vec<Individual>>,
    pub archive: Archive,
    /// Each island's stream.
    pub rngs: Vec<RngState>,
    pub island_states: Vec<u8>,
}

/// One island after a generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IslandSummary {
    pub island: usize,
    /// Genomes of this island evaluated in this generation.
    pub evaluations: usize,
    /// Over the island's population after survival and migration:
    pub best_fitness: Option<f64>,
    /// The best value of each of the task's headlines (`Problem::headlines`)
    /// over the feasible members.
    pub headlines: Vec<Option<f64>>,
    pub hypervolume: Option<f64>,
    pub feasible: usize,
    /// Over this generation's evaluations:
    pub lethal: usize,
    pub fallen: usize,
    pub errors: usize,
}

/// What one generation did.
#[derive(Clone, Debug, PartialEq)]
pub struct GenerationReport {
    pub generation: usize,
    /// Total genomes evaluated so far.
    pub evaluations: u64,
    /// Genomes evaluated in this generation (one batch).
    pub batch: usize,
    pub islands: Vec<IslandSummary>,
    /// This generation's evaluated individuals, with their island.
    pub evaluated: Vec<(usize, Individual)>,
    pub archive_size: usize,
    pub archive_hypervolume: Option<f64>,
    pub migrated: bool,
}

/// A search in progress, as the run drives it, whatever its algorithm.
pub trait Search {
    /// Runs until every island has completed the next generation (the
    /// initial population first); islands that get there early go on
    /// breeding, their offspring evaluated meanwhile. On a backend error
    /// nothing changes: the state stays that of the last generation.
    fn step(&mut self, backend: &mut dyn Backend) -> Result<GenerationReport, BackendError>;
    /// Generations completed; None before the initial population.
    fn generation(&self) -> Option<usize>;
    fn is_finished(&self) -> bool;
    /// Genomes evaluated so far.
    fn evaluations(&self) -> u64;
    /// Every island's population.
    fn islands(&self) -> &[Vec<Individual>];
    fn archive(&self) -> &Archive;
    /// The state to checkpoint (consistent between generations).
    fn save(&self) -> SavedSearch;
}

/// A fresh search of `config.algorithm`. `seed_genome` (the task's base
/// motion) seeds the initial population.
pub fn start(
    config: SearchConfig,
    problem: Problem,
    seed_genome: Option<Vec<f64>>,
) -> Result<Box<dyn Search>, SearchError> {
    let c = &config;
    Ok(match config.algorithm {
        AlgorithmKind::Ga => Box::new(Evolution::new(Ga::of(c), config, problem, seed_genome)?),
        AlgorithmKind::Moga => Box::new(Evolution::new(Moga::of(c), config, problem, seed_genome)?),
        AlgorithmKind::Nsga2 => {
            Box::new(Evolution::new(Nsga2::of(c), config, problem, seed_genome)?)
        }
    })
}

/// A search continued from a saved one.
pub fn resume(
    config: SearchConfig,
    problem: Problem,
    saved: &SavedSearch,
) -> Result<Box<dyn Search>, SearchError> {
    if saved.algorithm != config.algorithm {
        return Err(config_error(
            "algorithm",
            format!(
                "the saved search ran {}, the configuration asks for {}",
                saved.algorithm.name(),
                config.algorithm.name()
            ),
        ));
    }
    let c = &config;
    Ok(match config.algorithm {
        AlgorithmKind::Ga => Box::new(Evolution::resume(Ga::of(c), config, problem, saved)?),
        AlgorithmKind::Moga => Box::new(Evolution::resume(Moga::of(c), config, problem, saved)?),
        AlgorithmKind::Nsga2 => Box::new(Evolution::resume(Nsga2::of(c), config, problem, saved)?),
    })
}

/// The engine: K islands of one [`Algorithm`].
pub struct Evolution<A: Algorithm> {
    algorithm: A,
    config: SearchConfig,
    problem: Problem,
    seed_genome: Option<Vec<f64>>,
    /// The last generation every island has completed.
    state: SearchState<A::State>,
    /// The islands as they run, ahead of `state`; rebuilt from it after an error.
    live: Option<Islands<A::State>>,
}

impl<A: Algorithm> Evolution<A> {
    /// A fresh search.
    pub fn new(
        algorithm: A,
        config: SearchConfig,
        problem: Problem,
        seed_genome: Option<Vec<f64>>,
    ) -> Result<Self, SearchError> {
        config.validate(&problem)?;
        if let Some(g) = &seed_genome
            && g.len() != problem.gene_count
        {
            return Err(config_error(
                "task",
                format!(
                    "seed genome has {} genes, task {}",
                    g.len(),
                    problem.gene_count
                ),
            ));
        }
        let state = SearchState {
            generation: None,
            evaluations: 0,
            islands: Vec::new(),
            island_states: Vec::new(),
            archive: Archive::new(config.archive_capacity),
            rngs: (0..config.islands)
                .map(|i| RngState::of(&island_rng(config.seed, i)))
                .collect(),
        };
        Ok(Evolution {
            algorithm,
            config,
            problem,
            seed_genome,
            state,
            live: None,
        })
    }

    /// A search continued from a saved one.
    pub fn resume(
        algorithm: A,
        config: SearchConfig,
        problem: Problem,
        saved: &SavedSearch,
    ) -> Result<Self, SearchError> {
        config.validate(&problem)?;
        let (island_states, _): (Vec<A::State>, usize) =
            bincode::serde::decode_from_slice(&saved.island_states, bincode::config::standard())
                .map_err(|e| {
                    let message = format!("the algorithm's saved state does not decode: {e}");
                    config_error("checkpoint", message)
                })?;
        if island_states.len() != saved.islands.len() {
            let message = format!(
                "{} islands but {} algorithm states",
                saved.islands.len(),
                island_states.len()
            );
            return Err(config_error("checkpoint", message));
        }
        if saved.rngs.len() != config.islands
            || (saved.generation.is_some() && saved.islands.len() != config.islands)
        {
            let message = format!(
                "{} islands and {} streams saved, the configuration has {} islands",
                saved.islands.len(),
                saved.rngs.len(),
                config.islands
            );
            return Err(config_error("checkpoint", message));
        }
        let state = SearchState {
            generation: saved.generation,
            evaluations: saved.evaluations,
            islands: saved.islands.clone(),
            island_states,
            archive: saved.archive.clone(),
            rngs: saved.rngs.clone(),
        };
        Ok(Evolution {
            algorithm,
            config,
            problem,
            seed_genome: None,
            state,
            live: None,
        })
    }

    fn context(&self) -> Context<'_, A> {
        Context {
            algorithm: &self.algorithm,
            config: &self.config,
            problem: &self.problem,
            seed_genome: self.seed_genome.as_deref(),
        }
    }

    /// Runs `live` until every island has completed `generation`; their snapshots.
    fn run_to(
        &self,
        live: &mut Islands<A::State>,
        generation: usize,
        backend: &mut dyn Backend,
    ) -> Result<Vec<Snapshot<A::State>>, BackendError> {
        let cx = self.context();
        loop {
            live.submit_ready(&cx, backend)?;
            if let Some(snapshots) = live.take_generation(generation) {
                return Ok(snapshots);
            }
            let arrived = backend.next_results()?;
            if arrived.is_empty() {
                return Err(BackendError::Failed(format!(
                    "the backend has no result for {} outstanding evaluations",
                    live.outstanding()
                )));
            }
            let asked = || backend.stop_requested();
            for (ticket, evaluation) in arrived {
                live.place(&cx, ticket, evaluation, Stop::new(&asked))?;
            }
        }
    }

    /// Makes `snapshots` (every island after `generation`) the search's state; the report.
    fn absorb(
        &mut self,
        generation: usize,
        snapshots: Vec<Snapshot<A::State>>,
    ) -> GenerationReport {
        let mut evaluated = Vec::new();
        let (mut islands, mut states, mut rngs) = (Vec::new(), Vec::new(), Vec::new());
        for (island, s) in snapshots.into_iter().enumerate() {
            evaluated.extend(s.evaluated.into_iter().map(|ind| (island, ind)));
            islands.push(s.population);
            states.push(s.state);
            rngs.push(s.rng);
        }
        self.state.islands = islands;
        self.state.island_states = states;
        self.state.rngs = rngs;
        self.state
            .archive
            .insert_all(evaluated.iter().map(|(_, i)| i));
        self.state.evaluations += evaluated.len() as u64;
        self.state.generation = Some(generation);
        let migrated = self.context().migrates(generation);
        self.report(generation, evaluated, migrated)
    }

    fn report(
        &self,
        generation: usize,
        evaluated: Vec<(usize, Individual)>,
        migrated: bool,
    ) -> GenerationReport {
        let islands = self
            .state
            .islands
            .iter()
            .enumerate()
            .map(|(i, pop)| {
                summarise(
                    &self.problem,
                    i,
                    pop,
                    evaluated.iter().filter(|(o, _)| *o == i).map(|(_, x)| x),
                )
            })
            .collect();
        let archive = &self.state.archive;
        GenerationReport {
            generation,
            evaluations: self.state.evaluations,
            batch: evaluated.len(),
            islands,
            evaluated,
            archive_size: archive.members.len(),
            archive_hypervolume: self
                .problem
                .has_hypervolume
                .then(|| front_hypervolume(&archive.members)),
            migrated,
        }
    }
}

impl<A: Algorithm> Search for Evolution<A> {
    fn step(&mut self, backend: &mut dyn Backend) -> Result<GenerationReport, BackendError> {
        let generation = self.state.generation.map_or(0, |g| g + 1);
        let mut live = self
            .live
            .take()
            .unwrap_or_else(|| Islands::from_state(&self.state, self.config.generations));
        // On an error `live` is dropped: the next step starts again from `state`.
        let snapshots = self.run_to(&mut live, generation, backend)?;
        self.live = Some(live);
        Ok(self.absorb(generation, snapshots))
    }

    fn generation(&self) -> Option<usize> {
        self.state.generation
    }

    fn is_finished(&self) -> bool {
        self.state
            .generation
            .is_some_and(|g| g >= self.config.generations)
    }

    fn evaluations(&self) -> u64 {
        self.state.evaluations
    }

    fn islands(&self) -> &[Vec<Individual>] {
        &self.state.islands
    }

    fn archive(&self) -> &Archive {
        &self.state.archive
    }

    fn save(&self) -> SavedSearch {
        let s = &self.state;
        let config = bincode::config::standard();
        SavedSearch {
            algorithm: self.config.algorithm,
            generation: s.generation,
            evaluations: s.evaluations,
            islands: s.islands.clone(),
            archive: s.archive.clone(),
            rngs: s.rngs.clone(),
            island_states: bincode::serde::encode_to_vec(&s.island_states, config)
                .expect("an algorithm's state is always encodable"),
        }
    }
}

/// Hypervolume (cost frame, reference at the origin) of the feasible members of `pop`.
pub fn front_hypervolume(pop: &[Individual]) -> f64 {
    hypervolume_of_costs(
        pop.iter()
            .filter(|i| i.is_feasible())
            .map(|i| i.costs.as_slice()),
    )
}

fn summarise<'a>(
    problem: &Problem,
    island: usize,
    pop: &[Individual],
    new: impl Iterator<Item = &'a Individual>,
) -> IslandSummary {
    let feasible: Vec<&Individual> = pop.iter().filter(|i| i.is_feasible()).collect();
    let headlines = problem
        .headlines
        .iter()
        .map(|h| {
            feasible
                .iter()
                .map(|i| h.quantity.of(&i.evaluation))
                .reduce(|a, b| h.better.pick(a, b))
        })
        .collect();
    let (mut evaluations, mut lethal, mut fallen, mut errors) = (0, 0, 0, 0);
    for i in new {
        evaluations += 1;
        match i.violation.class {
            ViolationClass::None => {}
            ViolationClass::Fell => fallen += 1,
            ViolationClass::Lethal => lethal += 1,
            ViolationClass::Error => errors += 1,
        }
    }
    IslandSummary {
        island,
        evaluations,
        best_fitness: if problem.has_scalar_fitness() {
            pop.iter().map(|i| i.fitness).reduce(f64::max)
        } else {
            None
        },
        headlines,
        hypervolume: problem.has_hypervolume.then(|| front_hypervolume(pop)),
        feasible: feasible.len(),
        lethal,
        fallen,
        errors,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn rng_state_continues_the_stream_exactly() {
        let mut rng = ChaCha8Rng::seed_from_u64(77);
        for _ in 0..1001 {
            let _: f64 = rng.random();
        }
        let mut restored = RngState::of(&rng).restore();
        let a: Vec<u64> = (0..100).map(|_| rng.random()).collect();
        let b: Vec<u64> = (0..100).map(|_| restored.random()).collect();
        assert_eq!(a, b);
    }
}
