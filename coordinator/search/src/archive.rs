//! The archive: the non-dominated set (under constraint domination) of every
//! individual evaluated in a run, over all islands and generations. It is the
//! run's front. Individuals with the same costs and violation as a member are
//! not added twice. Above its capacity it keeps the least crowded members
//! (NSGA-II crowding distance, boundary points always kept).

use serde::{Deserialize, Serialize};

use super::dominance::{constraint_dominates, crowded_order};
use super::problem::Individual;
use super::stop::Stop;

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Archive {
    pub members: Vec<Individual>,
    pub capacity: usize,
}

impl Archive {
    pub fn new(capacity: usize) -> Self {
        Archive {
            members: Vec::new(),
            capacity,
        }
    }

    /// Offers individuals in order; returns how many entered.
    pub fn insert_all<'a>(
        &mut self,
        candidates: impl IntoIterator<Item = &'a Individual>,
    ) -> usize {
        let mut entered = 0;
        for c in candidates {
            if self.insert(c) {
                entered += 1;
            }
        }
        if self.members.len() > self.capacity {
            self.truncate();
        }
        entered
    }

    fn insert(&mut self, c: &Individual) -> bool {
        let redundant = self.members.iter().any(|m| {
            constraint_dominates(m, c) || (m.costs == c.costs && m.violation == c.violation)
        });
        if redundant {
            return false;
        }
        self.members.retain(|m| !constraint_dominates(c, m));
        self.members.push(c.clone());
        true
    }

    fn truncate(&mut self) {
        let keep = crowded_order(&self.members, Stop::never()).expect("never stopped");
        let mut keep: Vec<usize> = keep.into_iter().take(self.capacity).collect();
        keep.sort_unstable();
        let mut slots: Vec<Option<Individual>> = self.members.drain(..).map(Some).collect();
        self.members = keep
            .into_iter()
            .map(|i| slots[i].take().expect("once"))
            .collect();
    }

    /// Members sorted by cost (first objective, then second, ...): the front in a stable order.
    pub fn sorted(&self) -> Vec<Individual> {
        let mut m = self.members.clone();
        m.sort_by(|a, b| {
            a.violation.compare(&b.violation).then_with(|| {
                a.costs
                    .iter()
                    .zip(&b.costs)
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
        });
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dominance::tests::{ind, infeasible};
    use hoap_tasks::Status;

    #[test]
    fn keeps_only_non_dominated_and_prefers_feasible() {
        let mut a = Archive::new(10);
        a.insert_all(&[
            infeasible(Status::Fell { at_s: 1.0 }),
            infeasible(Status::Fell { at_s: 2.0 }),
        ]);
        assert_eq!(a.members.len(), 1);
        a.insert_all(&[
            ind(&[1.0, 2.0]),
            ind(&[2.0, 1.0]),
            ind(&[2.0, 2.0]),
            ind(&[1.0, 2.0]),
        ]);
        let costs: Vec<_> = a.sorted().iter().map(|i| i.costs.clone()).collect();
        assert_eq!(costs, vec![vec![1.0, 2.0], vec![2.0, 1.0]]);
        a.insert_all(&[ind(&[0.5, 0.5])]);
        assert_eq!(a.members.len(), 1);
    }

    #[test]
    fn truncation_keeps_the_extremes() {
        let mut a = Archive::new(3);
        let pts: Vec<Individual> = (0..10).map(|i| ind(&[i as f64, 9.0 - i as f64])).collect();
        a.insert_all(&pts);
        let costs: Vec<_> = a.sorted().iter().map(|i| i.costs[0]).collect();
        assert_eq!(costs.len(), 3);
        assert_eq!(costs[0], 0.0);
        assert_eq!(costs[2], 9.0);
    }
}
