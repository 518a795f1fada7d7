//! Pareto dominance in the cost frame (every objective minimised, see
//! `problem.rs`), constraint domination, Deb's fast non-dominated sort and the
//! crowding distance.
//!
//! Constraint domination (Deb 2002): a feasible individual dominates every
//! infeasible one; of two infeasible ones the one with the smaller
//! [`Violation`](super::problem::Violation) dominates (a later fall beats an
//! earlier one, any fall beats a lethal gene, a lethal gene beats a failed
//! evaluation); two feasible ones compare by Pareto dominance.

use std::cmp::Ordering;

use super::problem::Individual;
use super::stop::{Interrupted, Stop};

/// Whether cost vector `a` Pareto-dominates `b`: no worse in every objective and better in one.
pub(crate) fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            better = true;
        }
    }
    better
}

/// Whether `a` constraint-dominates `b`.
pub(crate) fn constraint_dominates(a: &Individual, b: &Individual) -> bool {
    match (a.is_feasible(), b.is_feasible()) {
        (true, true) => dominates(&a.costs, &b.costs),
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.violation.compare(&b.violation) == Ordering::Less,
    }
}

/// Deb's fast non-dominated sort under constraint domination: the fronts, best
/// first, each a list of indices in increasing order. Asks `stop` before
/// each individual's comparisons.
pub(crate) fn non_dominated_fronts(
    pop: &[Individual],
    stop: Stop<'_>,
) -> Result<Vec<Vec<usize>>, Interrupted> {
    let n = pop.len();
    let mut dominated_by_me: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut domination_count = vec![0usize; n];
    for i in 0..n {
        stop.check()?;
        for j in (i + 1)..n {
            if constraint_dominates(&pop[i], &pop[j]) {
                dominated_by_me[i].push(j);
                domination_count[j] += 1;
            } else if constraint_dominates(&pop[j], &pop[i]) {
                dominated_by_me[j].push(i);
                domination_count[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| domination_count[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominated_by_me[i] {
                domination_count[j] -= 1;
                if domination_count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    Ok(fronts)
}

/// Crowding distance of the members `front` (indices into `pop`), in the
/// order of `front`: boundary points get infinity, the rest the sum over
/// objectives of the normalised gap between their neighbours.
pub(crate) fn crowding_distance(pop: &[Individual], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    let mut distance = vec![0.0; n];
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = pop[front[0]].costs.len();
    let mut order: Vec<usize> = (0..n).collect();
    for k in 0..m {
        order.sort_by(|&a, &b| {
            pop[front[a]].costs[k]
                .total_cmp(&pop[front[b]].costs[k])
                .then(a.cmp(&b))
        });
        let lo = pop[front[order[0]]].costs[k];
        let hi = pop[front[order[n - 1]]].costs[k];
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        let range = hi - lo;
        if range <= 0.0 {
            continue;
        }
        for w in 1..n - 1 {
            let gap = pop[front[order[w + 1]]].costs[k] - pop[front[order[w - 1]]].costs[k];
            distance[order[w]] += gap / range;
        }
    }
    distance
}

/// Rank and crowding distance of every individual of `pop`.
pub(crate) fn rank_and_crowding(
    pop: &[Individual],
    stop: Stop<'_>,
) -> Result<(Vec<usize>, Vec<f64>), Interrupted> {
    let mut rank = vec![0; pop.len()];
    let mut crowd = vec![0.0; pop.len()];
    for (r, front) in non_dominated_fronts(pop, stop)?.iter().enumerate() {
        let d = crowding_distance(pop, front);
        for (&i, di) in front.iter().zip(d) {
            rank[i] = r;
            crowd[i] = di;
        }
    }
    Ok((rank, crowd))
}

/// Indices of `pop` from best to worst by (front, crowding distance
/// descending, index): the order NSGA-II survives by.
pub(crate) fn crowded_order(pop: &[Individual], stop: Stop<'_>) -> Result<Vec<usize>, Interrupted> {
    let (rank, crowd) = rank_and_crowding(pop, stop)?;
    let mut order: Vec<usize> = (0..pop.len()).collect();
    order.sort_by(|&a, &b| {
        rank[a]
            .cmp(&rank[b])
            .then(crowd[b].total_cmp(&crowd[a]))
            .then(a.cmp(&b))
    });
    Ok(order)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::problem::{Violation, ViolationClass};
    use hoap_tasks::{Evaluation, Status};

    pub(crate) fn ind(costs: &[f64]) -> Individual {
        Individual {
            genes: vec![],
            evaluation: Evaluation::ok(costs.to_vec()),
            costs: costs.to_vec(),
            violation: Violation {
                class: ViolationClass::None,
                amount: 0.0,
            },
            fitness: 0.0,
        }
    }

    pub(crate) fn infeasible(status: Status) -> Individual {
        let mut i = ind(&[0.0, 0.0]);
        i.evaluation.status = status;
        i.violation = Violation::of(&status);
        i
    }

    #[test]
    fn pareto_dominance() {
        assert!(dominates(&[1.0, 1.0], &[1.0, 2.0]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert!(!dominates(&[0.0, 3.0], &[1.0, 2.0]));
    }

    #[test]
    fn constraint_domination_orders_feasible_fell_lethal() {
        let ok = ind(&[10.0, 10.0]);
        let late = infeasible(Status::Fell { at_s: 2.0 });
        let early = infeasible(Status::Fell { at_s: 0.5 });
        let lethal = infeasible(Status::Lethal(hoap_tasks::LethalReason::IkUnreachable));
        assert!(constraint_dominates(&ok, &late));
        assert!(constraint_dominates(&late, &early));
        assert!(constraint_dominates(&early, &lethal));
        assert!(!constraint_dominates(&lethal, &lethal.clone()));
        assert!(!constraint_dominates(&late, &ok));
    }

    #[test]
    fn fronts_by_hand() {
        let pop = vec![
            ind(&[1.0, 4.0]),                       // 0: front 0
            ind(&[2.0, 2.0]),                       // 1: front 0
            ind(&[3.0, 3.0]),                       // 2: dominated by 1 -> front 1
            ind(&[4.0, 1.0]),                       // 3: front 0
            ind(&[4.0, 4.0]),                       // 4: dominated by 1, 2 -> front 2
            infeasible(Status::Fell { at_s: 1.0 }), // 5: front 3
        ];
        let fronts = non_dominated_fronts(&pop, Stop::never()).unwrap();
        assert_eq!(fronts, vec![vec![0, 1, 3], vec![2], vec![4], vec![5]]);
    }

    #[test]
    fn crowding_by_hand() {
        let pop = vec![
            ind(&[0.0, 4.0]),
            ind(&[1.0, 2.0]),
            ind(&[3.0, 1.0]),
            ind(&[4.0, 0.0]),
        ];
        let d = crowding_distance(&pop, &[0, 1, 2, 3]);
        assert!(d[0].is_infinite() && d[3].is_infinite());
        // point 1: (3-0)/4 + (4-1)/4 = 1.5; point 2: (4-1)/4 + (2-0)/4 = 1.25
        assert!((d[1] - 1.5).abs() < 1e-12);
        assert!((d[2] - 1.25).abs() < 1e-12);
        assert_eq!(
            crowded_order(&pop, Stop::never()).unwrap(),
            vec![0, 3, 1, 2]
        );
    }
}
