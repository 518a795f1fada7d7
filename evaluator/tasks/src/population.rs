//! A motion tested on a population of robots: how many stand, the quantiles
//! of each objective, and the worst robot with its parameters.
//!
//! The population is a [`Robustness`] (robots drawn from a distribution with a
//! seed); it can be played in parts ([`Robustness::split`], one plan per
//! part), since each robot plays in a world of its own: the per-robot values
//! are the same however the population is split. [`PopulationSummary::of`]
//! reduces the per-robot values ([`crate::TaskDescription::robot_values`]:
//! each robot's objectives, then whether it fell).

use serde::Serialize;

use crate::describe::{Sense, TaskDescription};
use crate::robust::Robustness;
use hoap_sim::{RobotInstance, RobotParameters};

/// The quantiles a summary reports (0 and 1 are the least and the greatest).
pub const QUANTILES: [f64; 7] = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0];

/// One objective over the population.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectiveSpread {
    pub name: String,
    /// At [`QUANTILES`], over every robot (a fallen one with the value it
    /// measured).
    pub all: Vec<f64>,
    /// At [`QUANTILES`], over the robots that stood (empty if none did).
    pub standing: Vec<f64>,
}

/// What a population of robots made of one motion.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PopulationSummary {
    pub robots: usize,
    pub standing: usize,
    /// `standing / robots`.
    pub standing_share: f64,
    /// The quantiles reported, in the order of every `ObjectiveSpread`.
    pub quantiles: Vec<f64>,
    pub objectives: Vec<ObjectiveSpread>,
    /// The worst robot: the first that fell, else the one with the worst
    /// first objective.
    pub worst: usize,
    /// Its parameters against the nominal robot.
    pub worst_parameters: RobotParameters,
}

impl Robustness {
    /// The population in at most `parts` runs of consecutive robots (each at
    /// least one robot), in order; played part by part and concatenated,
    /// they give the whole population's per-robot values.
    pub fn split(&self, parts: usize) -> Vec<Robustness> {
        let n = self.robots.len();
        let parts = parts.clamp(1, n.max(1));
        let size = n.div_ceil(parts);
        self.robots
            .chunks(size.max(1))
            .map(|c| Robustness {
                robots: c.to_vec(),
                aggregate: self.aggregate,
            })
            .collect()
    }
}

/// The value at quantile `q` of `sorted` (ascending; nearest rank, so every
/// value reported is one a robot measured).
fn at_quantile(sorted: &[f64], q: f64) -> f64 {
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

fn spread(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    if v.is_empty() {
        return Vec::new();
    }
    v.sort_by(f64::total_cmp);
    QUANTILES.iter().map(|&q| at_quantile(&v, q)).collect()
}

impl PopulationSummary {
    /// The summary of `per_robot` (one row of `description.robot_values` per
    /// robot of `population`, in its order) around `nominal`; `None` if the
    /// rows do not match the population.
    pub fn of(
        description: &TaskDescription,
        population: &Robustness,
        nominal: &RobotInstance,
        per_robot: &[Vec<f64>],
    ) -> Option<PopulationSummary> {
        let n = population.robots.len();
        let objectives = description.objectives.len();
        if n == 0 || per_robot.len() != n || per_robot.iter().any(|r| r.len() != objectives + 1) {
            return None;
        }
        let fell = |k: usize| per_robot[k][objectives] != 0.0;
        let standing = (0..n).filter(|&k| !fell(k)).count();
        let spreads = description
            .objectives
            .iter()
            .enumerate()
            .map(|(i, o)| ObjectiveSpread {
                name: o.name.clone(),
                all: spread(per_robot.iter().map(|r| r[i])),
                standing: spread((0..n).filter(|&k| !fell(k)).map(|k| per_robot[k][i])),
            })
            .collect();
        let first = &description.objectives[0];
        let worse = |a: f64, b: f64| match first.sense {
            Sense::Maximise => a < b,
            Sense::Minimise => a > b,
        };
        let worst = (0..n).find(|&k| fell(k)).unwrap_or_else(|| {
            (1..n).fold(0, |w, k| {
                if worse(per_robot[k][0], per_robot[w][0]) {
                    k
                } else {
                    w
                }
            })
        });
        Some(PopulationSummary {
            robots: n,
            standing,
            standing_share: standing as f64 / n as f64,
            quantiles: QUANTILES.to_vec(),
            objectives: spreads,
            worst,
            worst_parameters: population.robots[worst].parameters(nominal),
        })
    }
}
