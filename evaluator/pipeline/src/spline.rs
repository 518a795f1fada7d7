//! Cubic interpolating splines through keyframe knots.
//!
//! [`CubicSpline::natural`] is the paper's natural cubic spline (zero second
//! derivative at both ends). [`CubicSpline::clamped`] fixes the first
//! derivative at both ends instead; the pipeline uses it with zero slopes
//! because every motion starts and ends at rest (a natural spline would start
//! the arms with a velocity step at t = 0, an acceleration spike the robot
//! cannot follow). Both solve their tridiagonal moment system with the Thomas
//! algorithm ([`super::thomas`]).

use super::thomas;

/// A piecewise cubic through `(t[i], y[i])`, stored as knot values and the
/// second derivatives `m[i]` at the knots. Outside `[t[0], t[n-1]]` it holds
/// the end value (the motion is at rest before and after).
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    pub t: Vec<f64>,
    pub y: Vec<f64>,
    pub m: Vec<f64>,
}

impl CubicSpline {
    /// The natural cubic spline: `S'' = 0` at both ends. Knot times must be
    /// strictly increasing (checked by the caller; see `Motion::validate`).
    pub fn natural(t: &[f64], y: &[f64]) -> Self {
        Self::build(t, y, None)
    }

    /// The clamped cubic spline: `S'(t0) = d0`, `S'(tn) = dn`.
    pub fn clamped(t: &[f64], y: &[f64], d0: f64, dn: f64) -> Self {
        Self::build(t, y, Some((d0, dn)))
    }

    fn build(t: &[f64], y: &[f64], slopes: Option<(f64, f64)>) -> Self {
        assert_eq!(t.len(), y.len(), "spline: as many times as values");
        assert!(!t.is_empty(), "spline: at least one knot");
        let n = t.len();
        let mut m = vec![0.0; n];
        if n >= 2 {
            let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            let mut lower = vec![0.0; n];
            let mut diag = vec![1.0; n];
            let mut upper = vec![0.0; n];
            let mut rhs = vec![0.0; n];
            for i in 1..n - 1 {
                lower[i] = h[i - 1];
                diag[i] = 2.0 * (h[i - 1] + h[i]);
                upper[i] = h[i];
                rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
            }
            if let Some((d0, dn)) = slopes {
                diag[0] = 2.0 * h[0];
                upper[0] = h[0];
                rhs[0] = 6.0 * ((y[1] - y[0]) / h[0] - d0);
                lower[n - 1] = h[n - 2];
                diag[n - 1] = 2.0 * h[n - 2];
                rhs[n - 1] = 6.0 * (dn - (y[n - 1] - y[n - 2]) / h[n - 2]);
            }
            thomas::solve_in_place(&lower, &diag, &mut upper, &mut rhs);
            m = rhs;
        }
        CubicSpline {
            t: t.to_vec(),
            y: y.to_vec(),
            m,
        }
    }

    fn segment(&self, time: f64) -> usize {
        let n = self.t.len();
        match self.t.partition_point(|&k| k <= time) {
            0 => 0,
            i if i >= n => n - 2,
            i => i - 1,
        }
    }

    /// Value, first and second derivative at `time`.
    pub fn eval3(&self, time: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        if n == 1 || time <= self.t[0] {
            return (self.y[0], 0.0, 0.0);
        }
        if time >= self.t[n - 1] {
            return (self.y[n - 1], 0.0, 0.0);
        }
        let i = self.segment(time);
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - time) / h;
        let b = (time - self.t[i]) / h;
        let (m0, m1, y0, y1) = (self.m[i], self.m[i + 1], self.y[i], self.y[i + 1]);
        let value = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let slope =
            (y1 - y0) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0 + (3.0 * b * b - 1.0) * h * m1 / 6.0;
        let curvature = a * m0 + b * m1;
        (value, slope, curvature)
    }

    /// Value at `time`.
    pub fn eval(&self, time: f64) -> f64 {
        self.eval3(time).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [f64; 5] = [0.0, 0.7, 1.5, 2.0, 3.2];
    const Y: [f64; 5] = [0.3, -0.4, 1.1, 0.9, -0.2];

    #[test]
    fn natural_spline_interpolates_knots_with_zero_end_curvature() {
        let s = CubicSpline::natural(&T, &Y);
        for (t, y) in T.iter().zip(&Y) {
            assert!((s.eval(*t) - y).abs() < 1e-12);
        }
        // Second derivative from inside the first and last segments.
        assert!(s.eval3(T[0] + 1e-9).2.abs() < 1e-6);
        assert!(s.eval3(T[4] - 1e-9).2.abs() < 1e-6);
        assert_eq!(s.m[0], 0.0);
        assert_eq!(s.m[4], 0.0);
        // C2 continuity at an interior knot.
        let (_, d_left, c_left) = s.eval3(T[2] - 1e-9);
        let (_, d_right, c_right) = s.eval3(T[2] + 1e-9);
        assert!((d_left - d_right).abs() < 1e-6);
        assert!((c_left - c_right).abs() < 1e-5);
    }

    #[test]
    fn natural_spline_reproduces_a_straight_line() {
        let y: Vec<f64> = T.iter().map(|t| 2.0 * t - 1.0).collect();
        let s = CubicSpline::natural(&T, &y);
        for k in 0..=64 {
            let t = 3.2 * k as f64 / 64.0;
            assert!((s.eval(t) - (2.0 * t - 1.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn clamped_spline_has_its_end_slopes() {
        let s = CubicSpline::clamped(&T, &Y, 0.0, 0.0);
        for (t, y) in T.iter().zip(&Y) {
            assert!((s.eval(*t) - y).abs() < 1e-12);
        }
        assert!(s.eval3(T[0] + 1e-9).1.abs() < 1e-6);
        assert!(s.eval3(T[4] - 1e-9).1.abs() < 1e-6);
        // Finite-difference check of the slope inside.
        let (_, d, _) = s.eval3(1.1);
        let fd = (s.eval(1.1 + 1e-6) - s.eval(1.1 - 1e-6)) / 2e-6;
        assert!((d - fd).abs() < 1e-6);
    }

    #[test]
    fn two_knot_clamped_spline_is_the_smooth_cubic() {
        let s = CubicSpline::clamped(&[0.0, 2.0], &[0.0, 1.0], 0.0, 0.0);
        // 3 tau^2 - 2 tau^3 at tau = 0.25
        let tau: f64 = 0.25;
        assert!((s.eval(0.5) - (3.0 * tau * tau - 2.0 * tau.powi(3))).abs() < 1e-12);
    }
}
