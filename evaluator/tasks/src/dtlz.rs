//! DTLZ2 (Deb, Thiele, Laumanns and Zitzler 2005) with three objectives, all
//! minimised: a benchmark whose Pareto front is the unit sphere's positive
//! octant. With genes x (in [0, 1]) and g = sum over x3..xn of (x_i - 0.5)^2,
//! f1 = (1 + g) cos(x1 pi/2) cos(x2 pi/2), f2 = (1 + g) cos(x1 pi/2) sin(x2 pi/2),
//! f3 = (1 + g) sin(x1 pi/2). The literature's n is 12 (k = 10 distance
//! variables). Hypervolume reference (1.1, 1.1, 1.1), so that the front's
//! edges count; the true front's hypervolume is 1.1^3 - pi/6.

use std::f64::consts::FRAC_PI_2;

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
    Objective {
        name: "f3",
        sense: Sense::Minimise,
    },
];

/// The hypervolume reference of every objective.
pub const DTLZ2_REFERENCE: f64 = 1.1;

/// The literature's decision variables (3 objectives, k = 10).
pub(crate) const DEFAULT_GENES: usize = 12;

/// DTLZ2 with three objectives and `genes` decision variables (at least 3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DtlzTask {
    pub genes: usize,
}

impl DtlzTask {
    pub fn name(&self) -> &'static str {
        "dtlz2"
    }

    pub fn gene_count(&self) -> usize {
        self.genes
    }

    /// Three objectives minimised, hypervolume reference (1.1, 1.1, 1.1), no fitness.
    pub fn describe(&self) -> TaskDescription {
        TaskDescription {
            name: self.name().into(),
            gene_count: self.genes,
            gene_names: (1..=self.genes).map(|i| format!("x{i}")).collect(),
            objectives: TaskDescription::objectives(OBJECTIVES, &[DTLZ2_REFERENCE; 3]),
            has_hypervolume: true,
            fitness: None,
            headlines: Vec::new(),
            metrics: Vec::new(),
            robot_values: Vec::new(),
            robot_count: 0,
        }
    }

    /// The objectives of the genes `x` (at least 3 entries in [0, 1]).
    pub fn objectives(&self, x: &[f64]) -> [f64; 3] {
        let g: f64 = x[2..].iter().map(|v| (v - 0.5) * (v - 0.5)).sum();
        let (a, b) = (x[0] * FRAC_PI_2, x[1] * FRAC_PI_2);
        let r = 1.0 + g;
        [r * a.cos() * b.cos(), r * a.cos() * b.sin(), r * a.sin()]
    }

    /// Points of the true Pareto front: the Das–Dennis lattice of
    /// `divisions` divisions on the simplex (C(divisions + 2, 2) points),
    /// each scaled onto the unit sphere (as pymoo's `DTLZ2.pareto_front`).
    pub fn true_front(&self, divisions: usize) -> Vec<Vec<f64>> {
        let h = divisions.max(1);
        let mut out = Vec::with_capacity((h + 1) * (h + 2) / 2);
        for i in 0..=h {
            for j in 0..=h - i {
                let w = [i as f64, j as f64, (h - i - j) as f64];
                let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
                out.push(w.iter().map(|v| v / norm).collect());
            }
        }
        out
    }

    pub fn evaluate(&self, genes: &[f64]) -> Evaluation {
        let valid = genes.len() >= 3 && genome_ok(genes, self.genes);
        if !valid {
            return Evaluation::rejected(Status::Lethal(LethalReason::BadGenome), 3);
        }
        Evaluation::ok(self.objectives(genes).to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn optimal_genes_lie_on_the_unit_sphere() {
        let task = DtlzTask { genes: 12 };
        let mut x = vec![0.5; 12];
        for (a, b) in [(0.0, 0.0), (0.3, 0.7), (1.0, 0.2), (0.5, 1.0)] {
            x[0] = a;
            x[1] = b;
            let f = task.objectives(&x);
            let r = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            assert!((r - 1.0).abs() < 1e-15, "{f:?}");
            assert!(f.iter().all(|&v| v >= -1e-16));
        }
        // Off the front the radius is 1 + g.
        x[5] = 1.0;
        let f = task.objectives(&x);
        let r = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert!((r - 1.25).abs() < 1e-15);
    }

    #[test]
    fn true_front_is_the_lattice_on_the_sphere() {
        let front = DtlzTask { genes: 12 }.true_front(12);
        assert_eq!(front.len(), 91); // C(14, 2)
        for p in &front {
            let r: f64 = p.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((r - 1.0).abs() < 1e-15);
        }
        assert!(front.contains(&vec![0.0, 0.0, 1.0]));
        assert!(front.contains(&vec![1.0, 0.0, 0.0]));
    }

    #[test]
    fn bad_genome_is_lethal() {
        let task = DtlzTask { genes: 12 };
        assert!(!task.evaluate(&[0.5; 11]).status.is_feasible());
        assert!(!task.evaluate(&[1.5; 12]).status.is_feasible());
        let e = task.evaluate(&[0.5; 12]);
        assert_eq!(e.objectives.len(), 3);
    }
}
