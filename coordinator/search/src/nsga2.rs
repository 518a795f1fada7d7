//! Deb's NSGA-II (2002): binary tournament on (front, crowding distance),
//! the configured crossover and mutation, and elitist (mu + lambda) survival
//! by fast non-dominated sorting and crowding distance, all under constraint
//! domination (see `dominance.rs`).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::dominance::{crowded_order, rank_and_crowding};
use super::operators::{CrossoverConfig, MutationConfig, breed_pairs};
use super::problem::Individual;
use super::stop::{Interrupted, Stop};

/// Offspring genomes: as many as the population.
pub(crate) fn breed(
    cx: &CrossoverConfig,
    mutation: &MutationConfig,
    pop: &[Individual],
    rng: &mut ChaCha8Rng,
    stop: Stop<'_>,
) -> Result<Vec<Vec<f64>>, Interrupted> {
    let n = pop.len();
    let (rank, crowd) = rank_and_crowding(pop, stop)?;
    let pick = |rng: &mut ChaCha8Rng| {
        let a = rng.random_range(0..n);
        let b = rng.random_range(0..n);
        if rank[a] != rank[b] {
            if rank[a] < rank[b] { a } else { b }
        } else if crowd[a] != crowd[b] {
            if crowd[a] > crowd[b] { a } else { b }
        } else if rng.random::<bool>() {
            a
        } else {
            b
        }
    };
    Ok(breed_pairs(n, cx, mutation, pop, rng, |rng| {
        (pick(rng), pick(rng))
    }))
}

/// (mu + lambda) survival: the best `parents.len()` of parents and offspring together.
pub(crate) fn survive(
    parents: Vec<Individual>,
    offspring: Vec<Individual>,
    stop: Stop<'_>,
) -> Result<Vec<Individual>, Interrupted> {
    let mu = parents.len();
    let mut all = parents;
    all.extend(offspring);
    let order = crowded_order(&all, stop)?;
    let mut slots: Vec<Option<Individual>> = all.into_iter().map(Some).collect();
    Ok(order
        .into_iter()
        .take(mu)
        .map(|i| slots[i].take().expect("each index once"))
        .collect())
}
