//! Exact two-objective hypervolume in the minimisation frame: the area
//! dominated by a point set and bounded by a reference point. Points that do
//! not strictly dominate the reference point (on or beyond it in any
//! objective) contribute nothing.

/// Hypervolume of `points` (each `[f1, f2]`, minimised) with respect to `reference`.
pub(crate) fn hypervolume_2d(points: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let mut inside: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .filter(|p| p[0] < reference[0] && p[1] < reference[1])
        .collect();
    inside.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    // Sweep by increasing f1; keep the staircase of strictly decreasing f2.
    let mut area = 0.0;
    let mut best_f2 = reference[1];
    let mut stairs: Vec<[f64; 2]> = Vec::with_capacity(inside.len());
    for p in inside {
        if p[1] < best_f2 {
            stairs.push(p);
            best_f2 = p[1];
        }
    }
    for (i, p) in stairs.iter().enumerate() {
        let next_f1 = stairs.get(i + 1).map_or(reference[0], |q| q[0]);
        area += (next_f1 - p[0]) * (reference[1] - p[1]);
    }
    area
}

/// Hypervolume of cost vectors (the cost frame of `problem.rs`, reference at the origin).
/// Only the first two objectives count; fewer than two objectives give 0.
pub(crate) fn hypervolume_of_costs<'a>(costs: impl IntoIterator<Item = &'a [f64]>) -> f64 {
    let pts: Vec<[f64; 2]> = costs
        .into_iter()
        .filter(|c| c.len() >= 2)
        .map(|c| [c[0], c[1]])
        .collect();
    hypervolume_2d(&pts, [0.0, 0.0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staircase_by_hand() {
        let pts = [[0.2, 0.8], [0.5, 0.5], [0.8, 0.2]];
        // columns: [0.2,0.5)x0.2 + [0.5,0.8)x0.5 + [0.8,1)x0.8
        let hv = hypervolume_2d(&pts, [1.0, 1.0]);
        assert!((hv - (0.3 * 0.2 + 0.3 * 0.5 + 0.2 * 0.8)).abs() < 1e-12);
    }

    #[test]
    fn dominated_duplicate_and_outside_points_add_nothing() {
        let base = hypervolume_2d(&[[0.5, 0.5]], [1.0, 1.0]);
        assert!((base - 0.25).abs() < 1e-12);
        let more = [
            [0.5, 0.5],
            [0.6, 0.6],
            [0.5, 0.5],
            [1.2, -3.0],
            [-1.0, 1.0],
            [0.9, 1.5],
        ];
        assert!((hypervolume_2d(&more, [1.0, 1.0]) - 0.25).abs() < 1e-12);
        assert_eq!(hypervolume_2d(&[], [1.0, 1.0]), 0.0);
    }

    #[test]
    fn negative_objectives_inside_count_fully() {
        // ZDT3-like: f2 below zero extends the area below the unit square.
        let hv = hypervolume_2d(&[[0.0, -0.5]], [1.0, 1.0]);
        assert!((hv - 1.5).abs() < 1e-12);
    }

    #[test]
    fn zdt1_true_front_approaches_two_thirds() {
        let n = 10_000;
        let pts: Vec<[f64; 2]> = (0..=n)
            .map(|i| {
                let f1 = i as f64 / n as f64;
                [f1, 1.0 - f1.sqrt()]
            })
            .collect();
        let hv = hypervolume_2d(&pts, [1.0, 1.0]);
        assert!((hv - 2.0 / 3.0).abs() < 1e-3, "{hv}");
    }
}
