//! An algorithm as the engine drives it on each island: breed offspring
//! genomes from the population, choose the survivors among parents and
//! evaluated offspring, order a population from best to worst (for migration).
//! Like argmin's `Solver`, an algorithm owns a serialisable state per island
//! ([`Algorithm::State`]), which the engine keeps next to the island's
//! population and checkpoints with it: CMA-ES would keep its mean, step size
//! and covariance there. The GA, MOGA and NSGA-II keep nothing beyond their
//! population (`()`).
//!
//! Every algorithm here is deterministic given the engine's random stream.

use std::fmt::Debug;

use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::dominance::crowded_order;
use super::engine::SearchConfig;
use super::ga::{self, GaConfig};
use super::moga::{self, MogaConfig};
use super::nsga2;
use super::operators::{CrossoverConfig, MutationConfig};
use super::problem::Individual;
use super::stop::{Interrupted, Stop};

/// A population-based algorithm run on one island.
pub trait Algorithm {
    /// What the algorithm keeps of an island besides its population.
    type State: Clone + Debug + PartialEq + Serialize + DeserializeOwned;

    /// The state of an island whose initial population has just been evaluated.
    fn start(&self, population: &[Individual]) -> Self::State;

    /// Offspring genomes of a population; `Err(Interrupted)` if `stop`
    /// asks for it part way (its ranking, sharing or sorting).
    fn breed(
        &self,
        population: &[Individual],
        state: &Self::State,
        rng: &mut ChaCha8Rng,
        stop: Stop<'_>,
    ) -> Result<Vec<Vec<f64>>, Interrupted>;

    /// The next population from the parents and their evaluated offspring;
    /// `Err(Interrupted)` if `stop` asks for it part way.
    fn survive(
        &self,
        parents: Vec<Individual>,
        offspring: Vec<Individual>,
        state: &mut Self::State,
        stop: Stop<'_>,
    ) -> Result<Vec<Individual>, Interrupted>;

    /// A population's indices from best to worst, as the algorithm sees them.
    fn order(&self, population: &[Individual]) -> Vec<usize>;
}

/// The paper's real-valued GA on the scalar fitness (see `ga`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Ga {
    pub ga: GaConfig,
    pub crossover: CrossoverConfig,
    pub mutation: MutationConfig,
}

/// Fonseca and Fleming's MOGA (see `moga`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Moga {
    pub moga: MogaConfig,
    pub crossover: CrossoverConfig,
    pub mutation: MutationConfig,
}

/// Deb's NSGA-II (see `nsga2`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Nsga2 {
    pub crossover: CrossoverConfig,
    pub mutation: MutationConfig,
}

impl Ga {
    pub(crate) fn of(c: &SearchConfig) -> Self {
        Ga {
            ga: c.ga.clone(),
            crossover: c.crossover.clone(),
            mutation: c.mutation.clone(),
        }
    }
}

impl Moga {
    pub(crate) fn of(c: &SearchConfig) -> Self {
        Moga {
            moga: c.moga.clone(),
            crossover: c.crossover.clone(),
            mutation: c.mutation.clone(),
        }
    }
}

impl Nsga2 {
    pub(crate) fn of(c: &SearchConfig) -> Self {
        Nsga2 {
            crossover: c.crossover.clone(),
            mutation: c.mutation.clone(),
        }
    }
}

impl Algorithm for Ga {
    type State = ();

    fn start(&self, _: &[Individual]) {}

    fn breed(
        &self,
        pop: &[Individual],
        _: &(),
        rng: &mut ChaCha8Rng,
        _: Stop<'_>,
    ) -> Result<Vec<Vec<f64>>, Interrupted> {
        Ok(ga::breed(
            &self.ga,
            &self.crossover,
            &self.mutation,
            pop,
            rng,
        ))
    }

    fn survive(
        &self,
        parents: Vec<Individual>,
        offspring: Vec<Individual>,
        _: &mut (),
        _: Stop<'_>,
    ) -> Result<Vec<Individual>, Interrupted> {
        Ok(ga::survive(&self.ga, parents, offspring))
    }

    fn order(&self, pop: &[Individual]) -> Vec<usize> {
        ga::order(pop)
    }
}

impl Algorithm for Moga {
    type State = ();

    fn start(&self, _: &[Individual]) {}

    fn breed(
        &self,
        pop: &[Individual],
        _: &(),
        rng: &mut ChaCha8Rng,
        stop: Stop<'_>,
    ) -> Result<Vec<Vec<f64>>, Interrupted> {
        moga::breed(&self.moga, &self.crossover, &self.mutation, pop, rng, stop)
    }

    fn survive(
        &self,
        parents: Vec<Individual>,
        offspring: Vec<Individual>,
        _: &mut (),
        _: Stop<'_>,
    ) -> Result<Vec<Individual>, Interrupted> {
        Ok(moga::survive(parents, offspring))
    }

    fn order(&self, pop: &[Individual]) -> Vec<usize> {
        crowded_order(pop, Stop::never()).expect("never stopped")
    }
}

impl Algorithm for Nsga2 {
    type State = ();

    fn start(&self, _: &[Individual]) {}

    fn breed(
        &self,
        pop: &[Individual],
        _: &(),
        rng: &mut ChaCha8Rng,
        stop: Stop<'_>,
    ) -> Result<Vec<Vec<f64>>, Interrupted> {
        nsga2::breed(&self.crossover, &self.mutation, pop, rng, stop)
    }

    fn survive(
        &self,
        parents: Vec<Individual>,
        offspring: Vec<Individual>,
        _: &mut (),
        stop: Stop<'_>,
    ) -> Result<Vec<Individual>, Interrupted> {
        nsga2::survive(parents, offspring, stop)
    }

    fn order(&self, pop: &[Individual]) -> Vec<usize> {
        crowded_order(pop, Stop::never()).expect("never stopped")
    }
}
