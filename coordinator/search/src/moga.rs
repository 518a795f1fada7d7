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
//!
//! At large populations: the ranks of two-objective feasible individuals
//! are counted in O(N log N) (a sweep by the first cost with a Fenwick tree
//! over the second), infeasible ones by sorting their violations; more
//! objectives compare only the individuals no worse in the first cost. A
//! niche count sums only its members within sigma_share, found in a grid of
//! cells of side sigma_share (up to three shared objectives), in the
//! members' order: the terms it skips are exactly 0, so the sums, and the
//! fitness, are bitwise those of the all-pairs loops (kept as the tests'
//! reference).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

#[cfg(test)]
use super::dominance::constraint_dominates;
use super::dominance::dominates;
use super::operators::{CrossoverConfig, MutationConfig, breed_pairs};
use super::problem::Individual;
use super::selection::{roulette, shuffle, stochastic_universal};
use super::stop::{Interrupted, Stop};

/// Units of the O(N log N) sweeps between two questions to [`Stop`].
const STOP_EVERY: usize = 4096;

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
pub(crate) fn ranks(pop: &[Individual], stop: Stop<'_>) -> Result<Vec<usize>, Interrupted> {
    let mut dominators = vec![0usize; pop.len()];
    let feasible: Vec<usize> = (0..pop.len()).filter(|&i| pop[i].is_feasible()).collect();
    let infeasible: Vec<usize> = (0..pop.len()).filter(|&i| !pop[i].is_feasible()).collect();
    // A feasible individual dominates every infeasible one; of two
    // infeasible ones the smaller violation dominates.
    let mut by_violation = infeasible.clone();
    by_violation.sort_by(|&a, &b| pop[a].violation.compare(&pop[b].violation));
    let mut start = 0;
    while start < by_violation.len() {
        let first = &pop[by_violation[start]].violation;
        let end = start
            + by_violation[start..]
                .iter()
                .take_while(|&&i| pop[i].violation.compare(first) == std::cmp::Ordering::Equal)
                .count();
        for &i in &by_violation[start..end] {
            dominators[i] = feasible.len() + start;
        }
        start = end;
    }
    let objectives = feasible.first().map_or(0, |&i| pop[i].costs.len());
    stop.check()?;
    if objectives == 2 {
        count_dominators_2d(pop, &feasible, &mut dominators, stop)?;
    } else {
        count_dominators_sorted(pop, &feasible, &mut dominators, stop)?;
    }
    Ok(dominators.into_iter().map(|d| 1 + d).collect())
}

/// Fonseca-Fleming ranks by comparing every pair (the definition; the
/// reference of the tests).
#[cfg(test)]
pub(crate) fn ranks_all_pairs(pop: &[Individual]) -> Vec<usize> {
    (0..pop.len())
        .map(|i| {
            1 + (0..pop.len())
                .filter(|&j| j != i && constraint_dominates(&pop[j], &pop[i]))
                .count()
        })
        .collect()
}

/// A cost with -0 made +0, so that sorting agrees with `<=`.
fn key(v: f64) -> f64 {
    v + 0.0
}

/// Two objectives: the dominators of each feasible individual are those no
/// worse in both costs minus its exact copies (itself included).
fn count_dominators_2d(
    pop: &[Individual],
    feasible: &[usize],
    dominators: &mut [usize],
    stop: Stop<'_>,
) -> Result<(), Interrupted> {
    let mut order = feasible.to_vec();
    let xy = |i: usize| (key(pop[i].costs[0]), key(pop[i].costs[1]));
    order.sort_by(|&a, &b| {
        let (pa, pb) = (xy(a), xy(b));
        pa.0.total_cmp(&pb.0).then(pa.1.total_cmp(&pb.1))
    });
    let mut ys: Vec<f64> = order.iter().map(|&i| xy(i).1).collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let slot = |y: f64| ys.partition_point(|&v| v < y); // 0-based index of y
    let mut tree = vec![0usize; ys.len() + 1];
    let mut start = 0;
    let mut groups = 0;
    while start < order.len() {
        stop.every(groups, STOP_EVERY)?;
        groups += 1;
        let x = xy(order[start]).0;
        let end = start + order[start..].iter().take_while(|&&i| xy(i).0 == x).count();
        for &i in &order[start..end] {
            let mut k = slot(xy(i).1) + 1;
            while k < tree.len() {
                tree[k] += 1;
                k += k & k.wrapping_neg();
            }
        }
        // Within the x group, sorted by y: runs of equal y are exact copies.
        let mut run = start;
        while run < end {
            let y = xy(order[run]).1;
            let run_end = run
                + order[run..end]
                    .iter()
                    .take_while(|&&i| xy(i).1 == y)
                    .count();
            let mut k = slot(y) + 1;
            let mut no_worse = 0;
            while k > 0 {
                no_worse += tree[k];
                k -= k & k.wrapping_neg();
            }
            for &i in &order[run..run_end] {
                dominators[i] = no_worse - (run_end - run);
            }
            run = run_end;
        }
        start = end;
    }
    Ok(())
}

/// Any number of objectives: each feasible individual against those no
/// worse in the first cost (sorted by it), by Pareto dominance.
fn count_dominators_sorted(
    pop: &[Individual],
    feasible: &[usize],
    dominators: &mut [usize],
    stop: Stop<'_>,
) -> Result<(), Interrupted> {
    let mut order = feasible.to_vec();
    order.sort_by(|&a, &b| key(pop[a].costs[0]).total_cmp(&key(pop[b].costs[0])));
    let first = |i: usize| key(pop[i].costs.first().copied().unwrap_or(0.0));
    for (p, &i) in order.iter().enumerate() {
        stop.check()?;
        // Everything after the last individual with the same first cost is worse in it.
        let limit = p + order[p..]
            .iter()
            .take_while(|&&j| first(j) == first(i))
            .count();
        dominators[i] = order[..limit]
            .iter()
            .filter(|&&j| j != i && dominates(&pop[j].costs, &pop[i].costs))
            .count();
    }
    Ok(())
}

/// The MOGA fitness of every individual (higher is better, all positive).
pub(crate) fn fitness(
    pop: &[Individual],
    sigma_share: f64,
    stop: Stop<'_>,
) -> Result<Vec<f64>, Interrupted> {
    let n = pop.len();
    let rank = ranks(pop, stop)?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| rank[a].cmp(&rank[b]).then(a.cmp(&b)));

    // Linear assignment by sorted position, N for the first down to 1, then
    // the average over each block of equal rank.
    let mut fit = vec![0.0; n];
    let norm = normaliser(pop);
    let mut start = 0;
    while start < n {
        let r = rank[order[start]];
        let end = start + order[start..].iter().take_while(|&&i| rank[i] == r).count();
        let group = &order[start..end];
        let mean = (start..end).map(|p| (n - p) as f64).sum::<f64>() / group.len() as f64;
        let shared = share(pop, group, mean, sigma_share, &norm, stop)?;
        for (&i, f) in group.iter().zip(shared) {
            fit[i] = f;
        }
        start = end;
    }
    Ok(fit)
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

/// The normalised distance of two individuals (objectives of zero range add nothing).
fn distance(norm: &[(f64, f64)], a: &Individual, b: &Individual) -> f64 {
    norm.iter()
        .enumerate()
        .filter(|(_, (_, range))| *range > 0.0)
        .map(|(k, (_, range))| ((a.costs[k] - b.costs[k]) / range).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The triangular sharing function.
fn sharing(d: f64, sigma: f64) -> f64 {
    if d < sigma { 1.0 - d / sigma } else { 0.0 }
}

/// Most shared objectives the grid handles (3^m neighbour cells each).
const GRID_MAX_OBJECTIVES: usize = 3;

/// Niche counts of `group`'s members: the sum over the members (in their
/// order) of the sharing function, over the grid's neighbours only when
/// that is possible, else over every member. Asks `stop` before each
/// member's sum.
fn niche_counts(
    pop: &[Individual],
    group: &[usize],
    sigma: f64,
    norm: &[(f64, f64)],
    stop: Stop<'_>,
) -> Result<Vec<f64>, Interrupted> {
    let shared_dims: Vec<usize> = (0..norm.len()).filter(|&k| norm[k].1 > 0.0).collect();
    if shared_dims.is_empty() || shared_dims.len() > GRID_MAX_OBJECTIVES || group.len() < 64 {
        return niche_counts_all_pairs(pop, group, sigma, norm, stop);
    }
    // Cells a little wider than sigma: members two cells apart differ by
    // more than sigma in that objective, well beyond rounding.
    let side = sigma * (1.0 + 1e-6);
    let cell_of = |i: usize| -> Vec<i64> {
        shared_dims
            .iter()
            .map(|&k| ((pop[i].costs[k] - norm[k].0) / norm[k].1 / side).floor() as i64)
            .collect()
    };
    let cells: Vec<Vec<i64>> = group.iter().map(|&i| cell_of(i)).collect();
    let mut grid: std::collections::HashMap<&[i64], Vec<usize>> = std::collections::HashMap::new();
    for (p, cell) in cells.iter().enumerate() {
        grid.entry(cell.as_slice()).or_default().push(p);
    }
    let offsets: Vec<Vec<i64>> = (0..3usize.pow(shared_dims.len() as u32))
        .map(|mut code| {
            (0..shared_dims.len())
                .map(|_| {
                    let o = (code % 3) as i64 - 1;
                    code /= 3;
                    o
                })
                .collect()
        })
        .collect();
    let mut near: Vec<usize> = Vec::new();
    let mut neighbour = vec![0i64; shared_dims.len()];
    (0..group.len())
        .map(|p| {
            stop.check()?;
            near.clear();
            for offset in &offsets {
                for (n, (c, o)) in neighbour.iter_mut().zip(cells[p].iter().zip(offset)) {
                    *n = c + o;
                }
                if let Some(members) = grid.get(neighbour.as_slice()) {
                    near.extend_from_slice(members);
                }
            }
            // In the members' order, as the all-pairs sum adds them.
            near.sort_unstable();
            let i = group[p];
            Ok(near
                .iter()
                .map(|&q| sharing(distance(norm, &pop[i], &pop[group[q]]), sigma))
                .filter(|&s| s != 0.0)
                .fold(-0.0, |a, b| a + b))
        })
        .collect()
}

/// Niche counts by every pair of members (small groups, many objectives).
fn niche_counts_all_pairs(
    pop: &[Individual],
    group: &[usize],
    sigma: f64,
    norm: &[(f64, f64)],
    stop: Stop<'_>,
) -> Result<Vec<f64>, Interrupted> {
    group
        .iter()
        .map(|&i| {
            stop.check()?;
            Ok(group
                .iter()
                .map(|&j| sharing(distance(norm, &pop[i], &pop[j]), sigma))
                .sum())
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
    stop: Stop<'_>,
) -> Result<Vec<f64>, Interrupted> {
    if group.iter().any(|&i| !pop[i].is_feasible()) || sigma <= 0.0 {
        return Ok(vec![mean; group.len()]);
    }
    let shared: Vec<f64> = niche_counts(pop, group, sigma, norm, stop)?
        .into_iter()
        .map(|niche| mean / niche)
        .collect();
    let total_before = mean * group.len() as f64;
    let total_after: f64 = shared.iter().sum();
    Ok(shared
        .iter()
        .map(|s| s * total_before / total_after)
        .collect())
}

/// Offspring genomes: as many as the population, parents by roulette or SUS.
pub(crate) fn breed(
    config: &MogaConfig,
    cx: &CrossoverConfig,
    mutation: &MutationConfig,
    pop: &[Individual],
    rng: &mut ChaCha8Rng,
    stop: Stop<'_>,
) -> Result<Vec<Vec<f64>>, Interrupted> {
    let n = pop.len();
    let fit = fitness(pop, config.sigma_for(n), stop)?;
    let count = n + n % 2;
    let mut parents = match config.selection {
        MogaSelection::Roulette => roulette(&fit, count, rng),
        MogaSelection::Sus => stochastic_universal(&fit, count, rng),
    };
    shuffle(&mut parents, rng);
    // `count` is even: the pairs are the shuffled parents two by two.
    let mut pairs = parents.chunks_exact(2).map(|p| (p[0], p[1]));
    Ok(breed_pairs(n, cx, mutation, pop, rng, |_| {
        pairs.next().expect("count / 2 pairs make n children")
    }))
}

/// Generational replacement: the offspring are the next population.
pub(crate) fn survive(_parents: Vec<Individual>, offspring: Vec<Individual>) -> Vec<Individual> {
    offspring
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dominance::tests::{ind, infeasible};
    use hoap_tasks::Status;

    #[test]
    fn ranks_count_dominators() {
        let pop = vec![
            ind(&[0.0, 1.0]),
            ind(&[1.0, 0.0]),
            ind(&[1.0, 1.0]),
            ind(&[2.0, 2.0]),
        ];
        assert_eq!(ranks(&pop, Stop::never()).unwrap(), vec![1, 1, 3, 4]);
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
        let f = fitness(&pop, sigma, Stop::never()).unwrap();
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
        assert_eq!(ranks(&pop, Stop::never()).unwrap(), vec![4, 1, 2, 2]);
        let f = fitness(&pop, 1.0, Stop::never()).unwrap();
        assert_eq!(f, vec![1.0, 4.0, 2.5, 2.5]);
    }

    /// A population of `n` with `m` costs on a coarse grid (ties, copies,
    /// -0 and +0) and some infeasible members.
    fn population(n: usize, m: usize, seed: u64) -> Vec<Individual> {
        let mut state = seed;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let r = next();
                if r < 0.05 {
                    infeasible(Status::Fell {
                        at_s: (next() * 4.0).floor(),
                    })
                } else {
                    let costs: Vec<f64> = (0..m)
                        .map(|_| {
                            let v = (next() * 40.0).floor() / 40.0 - 0.5;
                            if v == 0.0 && next() < 0.5 { -0.0 } else { v }
                        })
                        .collect();
                    ind(&costs)
                }
            })
            .collect()
    }

    #[test]
    fn fast_ranks_equal_all_pairs_ranks() {
        for (case, (n, m)) in [(50, 2), (700, 2), (400, 3), (300, 1), (200, 4)]
            .into_iter()
            .enumerate()
        {
            let pop = population(n, m, 0x5eed + case as u64);
            assert_eq!(
                ranks(&pop, Stop::never()).unwrap(),
                ranks_all_pairs(&pop),
                "n {n}, m {m}"
            );
        }
        assert!(ranks(&[], Stop::never()).unwrap().is_empty());
    }

    #[test]
    fn grid_niche_counts_are_bitwise_the_all_pairs_sums() {
        for (case, (n, m, sigma)) in [
            (500, 2, 0.05),
            (800, 2, 2.0 / 799.0),
            (600, 3, 0.1),
            (300, 2, 3.0),
        ]
        .into_iter()
        .enumerate()
        {
            let pop: Vec<Individual> = population(n, m, 0xabc + case as u64)
                .into_iter()
                .filter(|i| i.is_feasible())
                .collect();
            let group: Vec<usize> = (0..pop.len()).collect();
            let norm = normaliser(&pop);
            let fast = niche_counts(&pop, &group, sigma, &norm, Stop::never()).unwrap();
            let slow = niche_counts_all_pairs(&pop, &group, sigma, &norm, Stop::never()).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fast), bits(&slow), "case {case}");
        }
    }

    #[test]
    fn a_stop_request_ends_ranking_and_sharing_part_way() {
        use std::cell::Cell;
        for m in [2, 3] {
            let pop = population(3000, m, 0x5709 + m as u64);
            // Asked often enough: at least once per 4096 individuals in two
            // objectives, once per individual in more.
            let asked = Cell::new(0usize);
            let count = || {
                asked.set(asked.get() + 1);
                false
            };
            let quiet = fitness(&pop, 0.01, Stop::new(&count)).unwrap();
            assert!(
                asked.get() >= if m == 2 { 2 } else { 3000 },
                "m {m}: asked {}",
                asked.get()
            );
            // Being asked changes nothing.
            let never = fitness(&pop, 0.01, Stop::never()).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&quiet), bits(&never));
            // A request after k questions ends the work at the next one.
            for k in [0, 1, asked.get() / 2, asked.get() - 1] {
                let left = Cell::new(k);
                let after_k = || {
                    let l = left.get();
                    left.set(l.saturating_sub(1));
                    l == 0
                };
                assert_eq!(
                    fitness(&pop, 0.01, Stop::new(&after_k)),
                    Err(Interrupted),
                    "m {m}, k {k}"
                );
            }
            let group: Vec<usize> = (0..pop.len()).filter(|&i| pop[i].is_feasible()).collect();
            let norm = normaliser(&pop);
            let yes = || true;
            assert_eq!(
                niche_counts(&pop, &group, 0.01, &norm, Stop::new(&yes)),
                Err(Interrupted)
            );
            assert_eq!(ranks(&pop, Stop::new(&yes)), Err(Interrupted));
        }
    }
}
