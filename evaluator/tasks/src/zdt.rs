//! ZDT1, ZDT2, ZDT3, ZDT4 and ZDT6 (Zitzler, Deb and Thiele 2000):
//! two-objective benchmark problems with known Pareto fronts, for validating
//! the search, comparing algorithms and measuring the evaluation pool's own
//! overhead. Both objectives are minimised. Genes lie in [0, 1]; ZDT4's
//! x2..xn lie in [-5, 5] and are x = 10 gene - 5 (an affine map, so SBX and
//! polynomial mutation act on them as on the published bounds).

use serde::{Deserialize, Serialize};

use super::simulate::genome_ok;
use super::{Objective, Sense, TaskDescription};
use hoap_evaluation::{Evaluation, LethalReason, Status};

pub(crate) const OBJECTIVES: &[Objective] = &[
    Objective {
        name: "f1",
        sense: Sense::Minimise,
    },
    Objective {
        name: "f2",
        sense: Sense::Minimise,
    },
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Zdt {
    Zdt1,
    Zdt2,
    Zdt3,
    Zdt4,
    Zdt6,
}

/// The literature's decision variables: 30 for ZDT1-3, 10 for ZDT4 and ZDT6.
pub(crate) fn default_genes(problem: Zdt) -> usize {
    match problem {
        Zdt::Zdt1 | Zdt::Zdt2 | Zdt::Zdt3 => 30,
        Zdt::Zdt4 | Zdt::Zdt6 => 10,
    }
}

/// ZDT3's Pareto-optimal f1 intervals (the non-dominated parts of its
/// curve; the bounds as pymoo's `ZDT3.pareto_front` gives them).
const ZDT3_REGIONS: [[f64; 2]; 5] = [
    [0.0, 0.083_001_534_9],
    [0.182_228_780, 0.257_762_363_4],
    [0.409_313_674_8, 0.453_882_104_1],
    [0.618_396_794_4, 0.652_511_703_8],
    [0.823_331_798_3, 0.851_832_865_4],
];

/// ZDT6's least Pareto-optimal f1: 1 - exp(-4 x) sin^6(6 pi x) at its minimum
/// over x in [0, 1] (x = 0.0816...).
const ZDT6_F1_MIN: f64 = 0.280_775_319_1;

/// A ZDT problem with `genes` decision variables in [0, 1] (30 in the literature).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZdtTask {
    pub problem: Zdt,
    pub genes: usize,
}

impl ZdtTask {
    pub fn name(&self) -> &'static str {
        match self.problem {
            Zdt::Zdt1 => "zdt1",
            Zdt::Zdt2 => "zdt2",
            Zdt::Zdt3 => "zdt3",
            Zdt::Zdt4 => "zdt4",
            Zdt::Zdt6 => "zdt6",
        }
    }

    pub fn gene_count(&self) -> usize {
        self.genes
    }

    /// Both objectives minimised, hypervolume reference (1, 1), no fitness.
    pub fn describe(&self) -> TaskDescription {
        TaskDescription {
            name: self.name().into(),
            gene_count: self.genes,
            gene_names: (1..=self.genes).map(|i| format!("x{i}")).collect(),
            objectives: TaskDescription::objectives(OBJECTIVES, &[1.0, 1.0]),
            has_hypervolume: true,
            fitness: None,
            headlines: Vec::new(),
            metrics: Vec::new(),
            robot_values: Vec::new(),
            robot_count: 0,
        }
    }

    /// The two objectives (f1, f2) of the genes `x`, which must have at
    /// least two entries in [0, 1].
    pub fn objectives(&self, x: &[f64]) -> [f64; 2] {
        use std::f64::consts::PI;
        let n = x.len();
        let rest = (n - 1) as f64;
        let (f1, g) = match self.problem {
            Zdt::Zdt1 | Zdt::Zdt2 | Zdt::Zdt3 => {
                (x[0], 1.0 + 9.0 / rest * x[1..].iter().sum::<f64>())
            }
            Zdt::Zdt4 => {
                let sum: f64 = x[1..]
                    .iter()
                    .map(|&gene| {
                        let v = 10.0 * gene - 5.0;
                        v * v - 10.0 * (4.0 * PI * v).cos()
                    })
                    .sum();
                (x[0], 1.0 + 10.0 * rest + sum)
            }
            Zdt::Zdt6 => {
                let f1 = 1.0 - (-4.0 * x[0]).exp() * (6.0 * PI * x[0]).sin().powi(6);
                let mean = x[1..].iter().sum::<f64>() / rest;
                (f1, 1.0 + 9.0 * mean.powf(0.25))
            }
        };
        let ratio = f1 / g;
        let f2 = match self.problem {
            Zdt::Zdt1 | Zdt::Zdt4 => g * (1.0 - ratio.sqrt()),
            Zdt::Zdt2 | Zdt::Zdt6 => g * (1.0 - ratio * ratio),
            Zdt::Zdt3 => g * (1.0 - ratio.sqrt() - ratio * (10.0 * PI * f1).sin()),
        };
        [f1, f2]
    }

    /// `points` points of the true Pareto front (f1, f2), evenly spaced in
    /// f1 over its Pareto-optimal range (ZDT3: over its five intervals, in
    /// proportion to their lengths), for IGD+.
    pub fn true_front(&self, points: usize) -> Vec<Vec<f64>> {
        let points = points.max(2);
        let curve = |f1: f64| -> Vec<f64> {
            let f2 = match self.problem {
                Zdt::Zdt1 | Zdt::Zdt4 => 1.0 - f1.sqrt(),
                Zdt::Zdt2 | Zdt::Zdt6 => 1.0 - f1 * f1,
                Zdt::Zdt3 => 1.0 - f1.sqrt() - f1 * (10.0 * std::f64::consts::PI * f1).sin(),
            };
            vec![f1, f2]
        };
        let spaced = |lo: f64, hi: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| lo + (hi - lo) * i as f64 / (n - 1).max(1) as f64)
                .collect()
        };
        match self.problem {
            Zdt::Zdt1 | Zdt::Zdt2 | Zdt::Zdt4 => spaced(0.0, 1.0, points),
            Zdt::Zdt6 => spaced(ZDT6_F1_MIN, 1.0, points),
            Zdt::Zdt3 => {
                let total: f64 = ZDT3_REGIONS.iter().map(|r| r[1] - r[0]).sum();
                ZDT3_REGIONS
                    .iter()
                    .flat_map(|r| {
                        let n = ((points as f64) * (r[1] - r[0]) / total).round() as usize;
                        spaced(r[0], r[1], n.max(2))
                    })
                    .collect()
            }
        }
        .into_iter()
        .map(curve)
        .collect()
    }

    pub fn evaluate(&self, genes: &[f64]) -> Evaluation {
        let valid = genes.len() >= 2 && genome_ok(genes, self.genes);
        if !valid {
            return Evaluation::rejected(Status::Lethal(LethalReason::BadGenome), 2);
        }
        Evaluation::ok(self.objectives(genes).to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zdt1_on_its_front() {
        let task = ZdtTask {
            problem: Zdt::Zdt1,
            genes: 30,
        };
        let mut x = vec![0.0; 30];
        x[0] = 0.25;
        let [f1, f2] = task.objectives(&x);
        assert_eq!(f1, 0.25);
        assert!((f2 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn bad_genome_is_lethal_not_a_panic() {
        let task = ZdtTask {
            problem: Zdt::Zdt2,
            genes: 30,
        };
        let e = task.evaluate(&[0.5; 3]);
        assert_eq!(e.status, Status::Lethal(LethalReason::BadGenome));
        let mut x = vec![0.5; 30];
        x[3] = f64::NAN;
        assert!(!task.evaluate(&x).status.is_feasible());
    }

    #[test]
    fn zdt4_and_zdt6_on_their_fronts() {
        // ZDT4's optimum has x2..xn = 0, that is genes 0.5: g = 1, as ZDT1.
        let zdt4 = ZdtTask {
            problem: Zdt::Zdt4,
            genes: 10,
        };
        let mut x = vec![0.5; 10];
        x[0] = 0.36;
        let [f1, f2] = zdt4.objectives(&x);
        assert_eq!(f1, 0.36);
        assert!((f2 - 0.4).abs() < 1e-12, "{f2}");
        // Away from it the Rastrigin term raises g: x2 = 1 (gene 0.6) adds 1 - 10 cos(4 pi) + 10.
        x[1] = 0.6;
        let [_, f2] = zdt4.objectives(&x);
        let g = 2.0;
        assert!((f2 - g * (1.0 - (0.36f64 / g).sqrt())).abs() < 1e-9, "{f2}");
        // ZDT6: x2..xn = 0 gives g = 1, f2 = 1 - f1^2.
        let zdt6 = ZdtTask {
            problem: Zdt::Zdt6,
            genes: 10,
        };
        let mut x = vec![0.0; 10];
        x[0] = 0.3;
        let [f1, f2] = zdt6.objectives(&x);
        let expected = 1.0 - (-1.2f64).exp() * (1.8 * std::f64::consts::PI).sin().powi(6);
        assert!((f1 - expected).abs() < 1e-15);
        assert!((f2 - (1.0 - f1 * f1)).abs() < 1e-12);
    }

    #[test]
    fn zdt6_f1_minimum_is_its_front_start() {
        let zdt6 = ZdtTask {
            problem: Zdt::Zdt6,
            genes: 10,
        };
        // A coarse grid over [0, 1] finds the minimum near x = 0.0815; a fine
        // one there pins it (the constant is pymoo's, 3e-10 above the minimum).
        let f1 = |x: f64| zdt6.objectives(&[x, 0.0])[0];
        let coarse = (0..=10_000)
            .map(|i| i as f64 / 10_000.0)
            .min_by(|a, b| f1(*a).total_cmp(&f1(*b)))
            .unwrap();
        assert!((coarse - 0.0815).abs() < 2e-4, "{coarse}");
        let least = (0..=100_000)
            .map(|i| f1(coarse - 1e-4 + 2e-4 * i as f64 / 100_000.0))
            .fold(f64::INFINITY, f64::min);
        assert!((least - ZDT6_F1_MIN).abs() < 1e-9, "{least}");
    }

    #[test]
    fn true_fronts_are_on_the_curves_and_no_point_beats_another() {
        for problem in [Zdt::Zdt1, Zdt::Zdt2, Zdt::Zdt3, Zdt::Zdt4, Zdt::Zdt6] {
            let task = ZdtTask { problem, genes: 10 };
            let front = task.true_front(500);
            assert!(front.len() >= 490, "{problem:?}: {}", front.len());
            // Each point is attained by a genome: f1 given, the rest optimal.
            for p in front.iter().step_by(37) {
                if problem == Zdt::Zdt6 {
                    continue; // f1 is not x1 there
                }
                let mut x = vec![if problem == Zdt::Zdt4 { 0.5 } else { 0.0 }; 10];
                x[0] = p[0];
                let f = task.objectives(&x);
                assert!((f[1] - p[1]).abs() < 1e-12, "{problem:?} {p:?}");
            }
            // No point is better in both objectives. (At ZDT3's joins the end
            // of an interval and the start of the next have the same f2, to
            // the 10 digits of the bounds: those are equal, not dominated.)
            let tol = 1e-9;
            for a in &front {
                for b in &front {
                    let dominates = a[0] < b[0] - tol && a[1] < b[1] - tol;
                    assert!(!dominates, "{problem:?}: {a:?} dominates {b:?}");
                }
            }
        }
    }
}
