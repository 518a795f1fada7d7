//! The statistics of a comparison: quantiles (numpy's default, linear
//! interpolation), the two-sided Mann–Whitney U test (as scipy's
//! `mannwhitneyu(x, y, method="auto")`: the exact null distribution when a
//! sample has at most 8 values and there are no ties, otherwise the normal
//! approximation with tie and continuity correction) and the Vargha–Delaney
//! A effect size.

use serde::Serialize;

/// The `q` quantile (0..=1) of `values` by linear interpolation between
/// order statistics (numpy's default); NaN for no values.
///
/// ```
/// use hoap_coordinator::compare::quantile;
/// assert_eq!(quantile(&[3.0, 1.0, 2.0, 4.0], 0.5), 2.5);
/// assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.25), 2.0);
/// assert!(quantile(&[], 0.5).is_nan());
/// ```
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.to_vec();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    if v[lo] == v[hi] {
        // Also for two equal infinities, whose difference is NaN.
        return v[lo];
    }
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// Median, quartiles and range of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    pub n: usize,
    pub median: f64,
    /// First quartile.
    pub q1: f64,
    /// Third quartile.
    pub q3: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    /// The spread of `values` (NaN fields for none).
    pub fn of(values: &[f64]) -> Spread {
        Spread {
            n: values.len(),
            median: quantile(values, 0.5),
            q1: quantile(values, 0.25),
            q3: quantile(values, 0.75),
            min: quantile(values, 0.0),
            max: quantile(values, 1.0),
        }
    }

    /// The interquartile range.
    pub fn iqr(&self) -> f64 {
        self.q3 - self.q1
    }
}

/// How a p-value was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The exact distribution of U under the null hypothesis.
    Exact,
    /// The normal approximation, with tie and continuity correction.
    Asymptotic,
}

/// A two-sided Mann–Whitney U test of `x` against `y`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UTest {
    /// U of the first sample: the number of pairs (x_i, y_j) with x_i > y_j,
    /// ties counting one half (scipy's `statistic`).
    pub u: f64,
    /// Two-sided p-value.
    pub p: f64,
    pub method: Method,
    /// Vargha–Delaney A: the probability that a value of `x` exceeds one of
    /// `y` (ties one half); 0.5 is no effect.
    pub a: f64,
}

/// The two-sided Mann–Whitney U test of `x` against `y`, with the
/// Vargha–Delaney effect size; `None` if either sample is empty or holds a
/// NaN.
///
/// ```
/// use hoap_coordinator::compare::mann_whitney;
/// // scipy.stats.mannwhitneyu([1, 2, 3], [4, 5, 6]): U = 0, p = 0.1.
/// let t = mann_whitney(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
/// assert_eq!(t.u, 0.0);
/// assert!((t.p - 0.1).abs() < 1e-12);
/// assert_eq!(t.a, 0.0);
/// ```
pub fn mann_whitney(x: &[f64], y: &[f64]) -> Option<UTest> {
    if x.is_empty() || y.is_empty() || x.iter().chain(y).any(|v| v.is_nan()) {
        return None;
    }
    let (n1, n2) = (x.len(), y.len());
    let (ranks, tie_sizes) = ranks(x.iter().chain(y).copied().collect());
    let r1: f64 = ranks[..n1].iter().sum();
    let u1 = r1 - (n1 * (n1 + 1)) as f64 / 2.0;
    let u2 = (n1 * n2) as f64 - u1;
    let ties = tie_sizes.iter().any(|&t| t > 1);
    let (p, method) = if n1.min(n2) <= 8 && !ties {
        (exact_p(u1.max(u2), n1, n2), Method::Exact)
    } else {
        (
            asymptotic_p(u1.max(u2), n1, n2, &tie_sizes),
            Method::Asymptotic,
        )
    };
    Some(UTest {
        u: u1,
        p: p.min(1.0),
        method,
        a: u1 / (n1 * n2) as f64,
    })
}

/// Average ranks (1-based) of `values` in their order, and the size of
/// every group of equal values.
pub(super) fn ranks(values: Vec<f64>) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut sizes = Vec::new();
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        let rank = (start + end + 1) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        sizes.push(end - start);
        start = end;
    }
    (ranks, sizes)
}

/// Two-sided exact p-value: twice P(U >= u) for u = max(U1, U2).
fn exact_p(u: f64, n1: usize, n2: usize) -> f64 {
    let counts = u_counts(n1, n2);
    let total: f64 = counts.iter().sum();
    let at_least: f64 = counts.iter().skip(u.ceil() as usize).sum();
    2.0 * at_least / total
}

/// The number of arrangements of n1 + n2 distinct values giving each U
/// (0..=n1 n2), by the recurrence f(u; m, n) = f(u - n; m - 1, n) + f(u; m, n - 1).
fn u_counts(n1: usize, n2: usize) -> Vec<f64> {
    // table[n] holds f(.; m, n) for the current m.
    let max = n1 * n2;
    let mut table: Vec<Vec<f64>> = (0..=n2)
        .map(|_| {
            let mut f = vec![0.0; max + 1];
            f[0] = 1.0;
            f
        })
        .collect();
    for _ in 0..n1 {
        let mut next: Vec<Vec<f64>> = Vec::with_capacity(n2 + 1);
        let mut zero = vec![0.0; max + 1];
        zero[0] = 1.0;
        next.push(zero);
        for n in 1..=n2 {
            let f: Vec<f64> = (0..=max)
                .map(|u| {
                    let with_largest_from_m = if u >= n { table[n][u - n] } else { 0.0 };
                    with_largest_from_m + next[n - 1][u]
                })
                .collect();
            next.push(f);
        }
        table = next;
    }
    table.swap_remove(n2)
}

/// Two-sided p-value of the normal approximation for u = max(U1, U2).
fn asymptotic_p(u: f64, n1: usize, n2: usize, tie_sizes: &[usize]) -> f64 {
    let (a, b) = (n1 as f64, n2 as f64);
    let n = a + b;
    let mean = a * b / 2.0;
    let tie_term: f64 = tie_sizes
        .iter()
        .map(|&t| {
            let t = t as f64;
            t * t * t - t
        })
        .sum::<f64>()
        / (n * (n - 1.0));
    let sd = (a * b / 12.0 * ((n + 1.0) - tie_term)).sqrt();
    if sd == 0.0 {
        return 1.0;
    }
    let z = (u - mean - 0.5) / sd;
    libm::erfc(z / std::f64::consts::SQRT_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    // The values of the first two tests are scipy's, typed in from scipy
    // 1.13's documentation of `mannwhitneyu` (the diabetes ages of its [4]).
    #[test]
    fn scipy_documentation_example_exact() {
        let males = [19.0, 22.0, 16.0, 29.0, 24.0];
        let females = [20.0, 11.0, 17.0, 12.0];
        let t = mann_whitney(&males, &females).unwrap();
        assert_eq!(t.u, 17.0);
        assert_eq!(t.method, Method::Exact);
        assert!((t.p - 0.1111111111111111).abs() < 1e-15, "{}", t.p);
        assert!((t.a - 17.0 / 20.0).abs() < 1e-15);
        // The statistic is the first sample's: swapping gives U2 and the same p.
        let back = mann_whitney(&females, &males).unwrap();
        assert_eq!(back.u, 3.0);
        assert!((back.p - t.p).abs() < 1e-15);
    }

    #[test]
    fn asymptotic_matches_the_normal_approximation_with_continuity() {
        // method="asymptotic" on the same sample: p = 0.11134688653314041.
        let males = [19.0, 22.0, 16.0, 29.0, 24.0];
        let females = [20.0, 11.0, 17.0, 12.0];
        let (ranks, sizes) = super::ranks(males.iter().chain(&females).copied().collect());
        assert_eq!(ranks.iter().sum::<f64>(), 45.0);
        let p = asymptotic_p(17.0, 5, 4, &sizes);
        assert!((p - 0.11134688653314041).abs() < 1e-12, "{p}");
    }

    #[test]
    fn ties_switch_to_the_tie_corrected_approximation() {
        // Ties, so (as scipy's method="auto") the asymptotic p with the tie
        // correction, computed here by hand.
        let x = [1.0, 2.0, 2.0, 3.0];
        let y = [2.0, 3.0, 4.0, 5.0];
        let t = mann_whitney(&x, &y).unwrap();
        assert_eq!(t.method, Method::Asymptotic);
        // Pairs with x > y, ties one half: 0 + 0.5 + 0.5 + 1.5.
        assert_eq!(t.u, 2.5);
        // By hand: U2 = 13.5, mean 8, tie groups {2: 3, 3: 2} give
        // sum(t^3 - t) = 30, sd = sqrt(16/12 (9 - 30/56)) = 3.3594...,
        // z = (13.5 - 8 - 0.5)/sd = 1.488..., p = erfc(z / sqrt 2).
        let sd = (16.0f64 / 12.0 * (9.0 - 30.0 / 56.0)).sqrt();
        let z: f64 = 5.0 / sd;
        let expected = libm::erfc(z / std::f64::consts::SQRT_2);
        assert!((t.p - expected).abs() < 1e-15);
        assert!(t.p > 0.13 && t.p < 0.14, "{}", t.p);
        assert!((t.a - 2.5 / 16.0).abs() < 1e-15);
    }

    #[test]
    fn exact_distribution_sums_to_the_arrangements() {
        let counts = u_counts(5, 4);
        assert_eq!(counts.iter().sum::<f64>(), 126.0); // C(9, 4)
        assert_eq!(&counts[..4], &[1.0, 1.0, 2.0, 3.0]);
        let sym: Vec<f64> = counts.iter().rev().copied().collect();
        assert_eq!(counts, sym);
        // Three against three, completely separated: the smallest p, 2/20.
        assert!((exact_p(9.0, 3, 3) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn identical_samples_have_no_effect() {
        let t = mann_whitney(&[1.0, 1.0, 1.0], &[1.0, 1.0, 1.0]).unwrap();
        assert_eq!(t.a, 0.5);
        assert_eq!(t.p, 1.0);
        assert!(mann_whitney(&[], &[1.0]).is_none());
        assert!(mann_whitney(&[f64::NAN], &[1.0]).is_none());
    }

    #[test]
    fn spread_of_a_sample() {
        let s = Spread::of(&[5.0, 1.0, 4.0, 2.0, 3.0]);
        assert_eq!(
            (s.median, s.q1, s.q3, s.min, s.max),
            (3.0, 2.0, 4.0, 1.0, 5.0)
        );
        assert_eq!(s.iqr(), 2.0);
    }
}
