//! The Thomas algorithm: solving a tridiagonal linear system in O(n).
//!
//! Used by the natural cubic spline ([`super::spline`]) and by Nishiwaki's
//! waist correction ([`super::balance`]), whose matrices are strictly
//! diagonally dominant, so no pivoting is needed. The solver works in place on
//! caller-owned scratch buffers so that the balance loop does not allocate.

/// Solves `lower[i] x[i-1] + diag[i] x[i] + upper[i] x[i+1] = rhs[i]` for
/// `i in 0..n` (`lower[0]` and `upper[n-1]` are ignored). On return `rhs`
/// holds the solution and `upper` is overwritten (it holds the modified
/// super-diagonal). All slices must have the same length `n >= 1`.
///
/// The caller guarantees the system is solvable without pivoting (strict
/// diagonal dominance is sufficient); a zero pivot yields non-finite values.
pub(crate) fn solve_in_place(lower: &[f64], diag: &[f64], upper: &mut [f64], rhs: &mut [f64]) {
    let n = rhs.len();
    debug_assert!(lower.len() == n && diag.len() == n && upper.len() == n);
    if n == 0 {
        return;
    }
    // Forward sweep: upper[i] <- c'_i, rhs[i] <- d'_i.
    let mut pivot = diag[0];
    upper[0] /= pivot;
    rhs[0] /= pivot;
    for i in 1..n {
        pivot = diag[i] - lower[i] * upper[i - 1];
        if i + 1 < n {
            upper[i] /= pivot;
        }
        rhs[i] = (rhs[i] - lower[i] * rhs[i - 1]) / pivot;
    }
    // Back substitution.
    for i in (0..n - 1).rev() {
        rhs[i] -= upper[i] * rhs[i + 1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// [`solve_in_place`] on copies of its inputs.
    fn solve(lower: &[f64], diag: &[f64], upper: &[f64], rhs: &[f64]) -> Vec<f64> {
        let mut upper = upper.to_vec();
        let mut x = rhs.to_vec();
        solve_in_place(lower, diag, &mut upper, &mut x);
        x
    }

    /// Dense Gaussian elimination with partial pivoting, for reference.
    fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
        let n = b.len();
        for col in 0..n {
            let p = (col..n)
                .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
                .unwrap();
            a.swap(col, p);
            b.swap(col, p);
            for row in col + 1..n {
                let f = a[row][col] / a[col][col];
                let pivot_row = a[col].clone();
                for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= f * p;
                }
                b[row] -= f * b[col];
            }
        }
        let mut x = vec![0.0; n];
        for row in (0..n).rev() {
            let s: f64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
            x[row] = (b[row] - s) / a[row][row];
        }
        x
    }

    #[test]
    fn thomas_agrees_with_dense_gaussian_elimination() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in [1usize, 2, 3, 10, 57] {
            let lower: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let upper: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let diag: Vec<f64> = (0..n)
                .map(|i| lower[i].abs() + upper[i].abs() + rng.random_range(0.1..2.0))
                .collect();
            let rhs: Vec<f64> = (0..n).map(|_| rng.random_range(-5.0..5.0)).collect();
            let mut dense = vec![vec![0.0; n]; n];
            for i in 0..n {
                dense[i][i] = diag[i];
                if i > 0 {
                    dense[i][i - 1] = lower[i];
                }
                if i + 1 < n {
                    dense[i][i + 1] = upper[i];
                }
            }
            let x = solve(&lower, &diag, &upper, &rhs);
            let y = dense_solve(dense, rhs);
            for (a, b) in x.iter().zip(&y) {
                assert!((a - b).abs() < 1e-10, "n={n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn thomas_solves_the_cart_table_system() {
        // The balance's own matrix: a = -h/(g dt^2), b = 1 + 2h/(g dt^2).
        let n = 400;
        let c = 0.2 / (9.81 * 0.002 * 0.002);
        let lower = vec![-c; n];
        let upper = vec![-c; n];
        let mut diag = vec![1.0 + 2.0 * c; n];
        diag[0] -= c;
        diag[n - 1] -= c;
        let rhs: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.05).sin() * 1e-3).collect();
        let x = solve(&lower, &diag, &upper, &rhs);
        for i in 0..n {
            let mut r = diag[i] * x[i];
            if i > 0 {
                r += lower[i] * x[i - 1];
            }
            if i + 1 < n {
                r += upper[i] * x[i + 1];
            }
            assert!((r - rhs[i]).abs() < 1e-9);
        }
    }
}
