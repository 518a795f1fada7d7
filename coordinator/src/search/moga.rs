//! Fonseca and Fleming's MOGA (1993), as the paper's section 5.1 uses it:
//! Pareto ranking (rank = 1 + the number of individuals that dominate one,
//! under constraint domination), fitness assigned linearly by sorted rank
//! (N for the best down to 1) and averaged within each rank, niche sharing in
//! the normalised objective space within each rank (triangular sharing
//! function, alpha = 1, the niche count includes oneself), rescaled so that
//! each rank keeps its total fitness; then roulette-wheel or stochastic
//! universal selection, the configured crossover and mutation, and
//! generational replacement.
//!
//! Sharing applies to feasible individuals only: infeasible ones have no
//! meaningful objectives and keep their averaged rank fitness. The objective
//! space is normalised by each objective's range over the feasible
//! individuals; an objective with zero range adds no distance.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::dominance::constraint_dominates;
use super::operators::{CrossoverConfig, MutationConfig, breed_pairs};
use super::problem::Individual;
use super::selection::{roulette, shuffle, stochastic_universal};

/// How MOGA picks parents from the shared fitness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MogaSelection {
    Roulette,
    /// Stochastic universal sampling.
    Sus,
}

/// `[moga]` in the run config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MogaConfig {
    pub selection: MogaSelection,
    /// Niche radius in the normalised objective space; absent means 2 / (N - 1)
    /// (two objectives, N the island's population).
    pub sigma_share: Option<f64>,
}

impl Default for MogaConfig {
    fn default() -> Self {
        MogaConfig {
            selection: MogaSelection::Roulette,
            sigma_share: None,
        }
    }
}

impl MogaConfig {
    pub fn sigma_for(&self, population: usize) -> f64 {
        self.sigma_share
            .unwrap_or(2.0 / (population.max(2) - 1) as f64)
    }
}

/// Fonseca-Fleming ranks: 1 + the number of individuals that dominate each.
pub(crate) fn ranks(pop: &[Individual]) -> Vec<usize> {
    (0..pop.len())
        .map(|i| {
            1 + (0..pop.len())
                .filter(|&j| j != i && constraint_dominates(&pop[j], &pop[i]))
                .count()
        })
        .collect()
}

/// The MOGA fitness of every individual (higher is better, all positive).
pub(crate) fn fitness(pop: &[Individual], sigma_share: f64) -> Vec<f64> {
    let n = pop.len();
    let rank = ranks(pop);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| rank[a].cmp(&rank[b]).then(a.cmp(&b)));

    // Linear assignment by sorted position, N for the first down to 1, then
    // the average over each block of equal rank.
    let mut fit = vec![0.0; n];
    let mut start = 0;
    while start < n {
        let r = rank[order[start]];
        let end = start + order[start..].iter().take_while(|&&i| rank[i] == r).count();
        let group = &order[start..end];
        let mean = (start..end).map(|p| (n - p) as f64).sum::<f64>() / group.len() as f64;
        let shared = share(pop, group, mean, sigma_share, &normaliser(pop));
        for (&i, f) in group.iter().zip(shared) {
            fit[i] = f;
        }
        start = end;
    }
    fit
}

/// Per-objective (min, range) over the feasible individuals.
fn normaliser(pop: &[Individual]) -> Vec<(f64, f64)> {
    let feasible: Vec<&Individual> = pop.iter().filter(|i| i.is_feasible()).collect();
    let m = pop.first().map_or(0, |i| i.costs.len());
    (0..m)
        .map(|k| {
            let lo = feasible
                .iter()
                .map(|i| i.costs[k])
                .fold(f64::INFINITY, f64::min);
            let hi = feasible
                .iter()
                .map(|i| i.costs[k])
                .fold(f64::NEG_INFINITY, f64::max);
            if feasible.is_empty() {
                (0.0, 0.0)
            } else {
                (lo, hi - lo)
            }
        })
        .collect()
}

/// Shared fitness of one rank's members, each starting at `mean`, rescaled to keep the rank's total.
fn share(
    pop: &[Individual],
    group: &[usize],
    mean: f64,
    sigma: f64,
    norm: &[(f64, f64)],
) -> Vec<f64> {
    if group.iter().any(|&i| !pop[i].is_feasible()) || sigma <= 0.0 {
        return vec![mean; group.len()];
    }
    let distance = |a: &Individual, b: &Individual| -> f64 {
        norm.iter()
            .enumerate()
            .filter(|(_, (_, range))| *range > 0.0)
            .map(|(k, (_, range))| ((a.costs[k] - b.costs[k]) / range).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let shared: Vec<f64> = group
        .iter()
        .map(|&i| {
            let niche: f64 = group
                .iter()
                .map(|&j| {
                    let d = distance(&pop[i], &pop[j]);
                    if d < sigma { 1.0 - d / sigma } else { 0.0 }
                })
                .sum();
            mean / niche
        })
        .collect();
    let total_before = mean * group.len() as f64;
    let total_after: f64 = shared.iter().sum();
    shared
        .iter()
        .map(|s| s * total_before / total_after)
        .collect()
}

/// Offspring genomes: as many as the population, parents by roulette or SUS.
pub(crate) fn breed(
    config: &MogaConfig,
    cx: &CrossoverConfig,
    mutation: &MutationConfig,
    pop: &[Individual],
    rng: &mut ChaCha8Rng,
) -> Vec<Vec<f64>> {
    let n = pop.len();
    let fit = fitness(pop, config.sigma_for(n));
    let count = n + n % 2;
    let mut parents = match config.selection {
        MogaSelection::Roulette => roulette(&fit, count, rng),
        MogaSelection::Sus => stochastic_universal(&fit, count, rng),
    };
    shuffle(&mut parents, rng);
    // `count` is even: the pairs are the shuffled parents two by two.
    let mut pairs = parents.chunks_exact(2).map(|p| (p[0], p[1]));
    breed_pairs(n, cx, mutation, pop, rng, |_| {
        pairs.next().expect("count / 2 pairs make n children")
    })
}

/// Generational replacement: the offspring are the next population.
pub(crate) fn survive(_parents: Vec<Individual>, offspring: Vec<Individual>) -> Vec<Individual> {
    offspring
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::dominance::tests::{ind, infeasible};
    use hoap_tasks::Status;

    #[test]
    fn ranks_count_dominators() {
        let pop = vec![
            ind(&[0.0, 1.0]),
            ind(&[1.0, 0.0]),
            ind(&[1.0, 1.0]),
            ind(&[2.0, 2.0]),
        ];
        assert_eq!(ranks(&pop), vec![1, 1, 3, 4]);
    }

    #[test]
    fn fitness_averages_within_ranks_and_rescales_sharing() {
        // A, B, C non-dominated (A and B close), D dominated by all three.
        let pop = vec![
            ind(&[0.0, 1.0]),
            ind(&[0.1, 0.9]),
            ind(&[1.0, 0.0]),
            ind(&[1.0, 1.0]),
        ];
        let sigma = 2.0 / 3.0; // 2 / (N - 1), N = 4
        let f = fitness(&pop, sigma);
        // Rank 1 holds positions 0..3: fitness 4, 3, 2, averaged 3 each; D gets 1.
        // Normalised ranges are 1 in both objectives: d(A,B) = sqrt(0.02), the
        // other pairs are beyond sigma. Niche counts: A, B: m = 1 + sh, C: 1.
        let sh = 1.0 - 0.02f64.sqrt() / sigma;
        let m = 1.0 + sh;
        let scale = 9.0 / (3.0 / m * 2.0 + 3.0);
        let expected_ab = 3.0 / m * scale;
        let expected_c = 3.0 * scale;
        assert!((f[0] - expected_ab).abs() < 1e-12, "{f:?}");
        assert!((f[1] - expected_ab).abs() < 1e-12);
        assert!((f[2] - expected_c).abs() < 1e-12);
        assert!((f[3] - 1.0).abs() < 1e-12);
        // The rank's total is kept.
        assert!((f[0] + f[1] + f[2] - 9.0).abs() < 1e-12);
    }

    #[test]
    fn infeasible_individuals_rank_last_and_are_not_shared() {
        let pop = vec![
            infeasible(Status::Fell { at_s: 1.0 }),
            ind(&[0.0, 0.0]),
            infeasible(Status::Fell { at_s: 2.0 }),
            infeasible(Status::Fell { at_s: 2.0 }),
        ];
        assert_eq!(ranks(&pop), vec![4, 1, 2, 2]);
        let f = fitness(&pop, 1.0);
        assert_eq!(f, vec![1.0, 4.0, 2.5, 2.5]);
    }
}
