//! The comparison's statistics against scipy and statsmodels: this test
//! computes every statistic of `hoap_coordinator::compare` on fixed data
//! (small and large samples, with and without ties, Demšar's Table 6),
//! writes the data and its results as JSON, and runs
//! scripts/check_stats.sh, which installs scipy and statsmodels in a venv,
//! computes the same statistics there and fails on any difference above
//! 1e-9 (absolute, relative above 1). Needs python3 with venv and pip's
//! access to PyPI; it fails (never skips) without them.

use std::process::Command;

mod common;

use common::Stream;
use hoap_coordinator::compare::{
    chi_square_sf, f_sf, friedman, holm, holm_against_control, nemenyi_q, normal_sf, rank_sum,
};
use serde_json::{Value, json};

/// Two-sample cases: exact (small, no ties), asymptotic (large, or ties).
fn rank_sum_cases(s: &mut Stream) -> Vec<(Vec<f64>, Vec<f64>)> {
    vec![
        (
            vec![19.0, 22.0, 16.0, 29.0, 24.0],
            vec![20.0, 11.0, 17.0, 12.0],
        ),
        (s.sample(3, 0.0, 1.0, None), s.sample(3, 0.5, 1.0, None)),
        (s.sample(8, 0.0, 1.0, None), s.sample(12, 0.3, 1.0, None)),
        (s.sample(7, 0.0, 1.0, None), s.sample(25, 0.1, 1.0, None)),
        (s.sample(9, 0.0, 1.0, None), s.sample(9, 0.4, 1.0, None)),
        (s.sample(25, 0.0, 1.0, None), s.sample(25, 0.2, 1.0, None)),
        (
            s.sample(25, 0.0, 1.0, Some(1)),
            s.sample(25, 0.1, 1.0, Some(1)),
        ),
        (
            s.sample(5, 0.0, 1.0, Some(1)),
            s.sample(6, 0.0, 1.0, Some(1)),
        ),
        (s.sample(30, 0.0, 1.0, None), s.sample(20, 3.0, 1.0, None)),
        (vec![1.0, 1.0, 2.0], vec![1.0, 2.0, 2.0, 2.0]),
    ]
}

/// Friedman tables (rows: problems), whether larger is better, the control.
fn friedman_cases(s: &mut Stream) -> Vec<(Vec<Vec<f64>>, bool, usize)> {
    let demsar: Vec<Vec<f64>> = [
        [0.763, 0.768, 0.771, 0.798],
        [0.599, 0.591, 0.590, 0.569],
        [0.954, 0.971, 0.968, 0.967],
        [0.628, 0.661, 0.654, 0.657],
        [0.882, 0.888, 0.886, 0.898],
        [0.936, 0.931, 0.916, 0.931],
        [0.661, 0.668, 0.609, 0.685],
        [0.583, 0.583, 0.563, 0.625],
        [0.775, 0.838, 0.866, 0.875],
        [1.000, 1.000, 1.000, 1.000],
        [0.940, 0.962, 0.965, 0.962],
        [0.619, 0.666, 0.614, 0.669],
        [0.972, 0.981, 0.9751, 0.975],
        [0.957, 0.978, 0.946, 0.970],
    ]
    .iter()
    .map(|r| r.to_vec())
    .collect();
    let table = |s: &mut Stream, n, k, decimals| -> Vec<Vec<f64>> {
        (0..n)
            .map(|_| {
                (0..k)
                    .map(|j| {
                        let v = s.next() + 0.15 * j as f64;
                        match decimals {
                            Some(d) => (v * 10f64.powi(d)).round() / 10f64.powi(d),
                            None => v,
                        }
                    })
                    .collect()
            })
            .collect()
    };
    vec![
        (demsar, true, 0),
        (table(s, 6, 3, None), true, 2),
        (table(s, 6, 4, Some(1)), false, 0),
        (table(s, 30, 5, None), false, 1),
        (table(s, 12, 10, Some(1)), true, 3),
    ]
}

fn cases_and_results() -> (Value, Value) {
    let mut s = Stream(0x9E37_79B9_7F4A_7C15);
    let mut cases = serde_json::Map::new();
    let mut results = serde_json::Map::new();

    let pairs = rank_sum_cases(&mut s);
    cases.insert(
        "rank_sum".into(),
        pairs.iter().map(|(x, y)| json!({"x": x, "y": y})).collect(),
    );
    results.insert(
        "rank_sum".into(),
        pairs
            .iter()
            .map(|(x, y)| {
                let t = rank_sum(x, y).unwrap();
                json!({"w": t.w, "u": t.u, "p": t.p, "exact": t.method
                    == hoap_coordinator::compare::Method::Exact,
                    "z": t.z, "p_normal": t.p_normal, "a": t.a})
            })
            .collect(),
    );

    let p_sets: Vec<Vec<f64>> = vec![
        vec![0.016, 0.019, 0.607],
        vec![0.01, 0.04, 0.03, 0.005, 0.2, 0.04],
        s.sample(10, 0.0, 0.1, None),
        vec![0.3, 0.6, 0.9, 0.45],
    ];
    cases.insert("holm".into(), json!(p_sets));
    results.insert(
        "holm".into(),
        p_sets.iter().map(|p| json!(holm(p))).collect(),
    );

    let tables = friedman_cases(&mut s);
    cases.insert(
        "friedman".into(),
        tables
            .iter()
            .map(|(t, larger, control)| {
                json!({"table": t, "larger_is_better": larger, "control": control})
            })
            .collect(),
    );
    results.insert(
        "friedman".into(),
        tables
            .iter()
            .map(|(t, larger, control)| {
                let f = friedman(t, *larger).unwrap();
                let post = holm_against_control(&f.average_ranks, f.n, *control);
                json!({
                    "average_ranks": f.average_ranks,
                    "chi2": f.chi2, "p_chi2": f.p_chi2,
                    "chi2_tie_corrected": f.chi2_tie_corrected,
                    "p_chi2_tie_corrected": f.p_chi2_tie_corrected,
                    "iman_davenport": f.iman_davenport, "p_iman_davenport": f.p_iman_davenport,
                    "post_hoc": post.iter().map(|t| json!({
                        "algorithm": t.algorithm, "z": t.z, "p": t.p, "p_holm": t.p_holm
                    })).collect::<Vec<_>>(),
                })
            })
            .collect(),
    );

    let chi: Vec<[f64; 2]> = vec![
        [0.5, 1.0],
        [3.0, 2.0],
        [9.28, 3.0],
        [7.815, 3.0],
        [40.0, 4.0],
        [120.0, 9.0],
        [0.01, 5.0],
        [15.5, 29.0],
    ];
    let fs: Vec<[f64; 3]> = vec![
        [3.69, 3.0, 39.0],
        [2.85, 3.0, 39.0],
        [0.2, 2.0, 10.0],
        [12.0, 4.0, 116.0],
        [1.5, 9.0, 99.0],
        [45.0, 1.0, 5.0],
        [0.9, 2.0, 2.0],
    ];
    let zs: Vec<f64> = vec![0.0, 0.5, 1.959963984540054, 2.416, 4.0, 8.5, -1.2];
    cases.insert("chi_square_sf".into(), json!(chi));
    cases.insert("f_sf".into(), json!(fs));
    cases.insert("normal_sf".into(), json!(zs));
    results.insert(
        "chi_square_sf".into(),
        chi.iter()
            .map(|c| json!(chi_square_sf(c[0], c[1])))
            .collect(),
    );
    results.insert(
        "f_sf".into(),
        fs.iter().map(|c| json!(f_sf(c[0], c[1], c[2]))).collect(),
    );
    results.insert(
        "normal_sf".into(),
        zs.iter().map(|&z| json!(normal_sf(z))).collect(),
    );

    let qs: Vec<(usize, f64)> = (2..=10).flat_map(|k| [(k, 0.05), (k, 0.10)]).collect();
    cases.insert("nemenyi_q".into(), json!(qs));
    results.insert(
        "nemenyi_q".into(),
        qs.iter()
            .map(|&(k, a)| json!(nemenyi_q(k, a).unwrap()))
            .collect(),
    );
    (Value::Object(cases), Value::Object(results))
}

#[test]
fn statistics_match_scipy_and_statsmodels() {
    let python = std::env::var("HOAP_PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = Command::new(&python)
        .args(["-c", "import venv, ensurepip"])
        .output();
    assert!(
        probe.as_ref().is_ok_and(|o| o.status.success()),
        "this test needs {python} with the venv and ensurepip modules (Debian: apt-get \
         install python3-venv) and network access to PyPI, to install scipy and statsmodels \
         in a venv; set HOAP_PYTHON to another interpreter: {probe:?}"
    );
    let dir = std::env::temp_dir().join(format!("hoap-evo-stats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (cases, results) = cases_and_results();
    let stdout = common::check_with_script(
        "check_stats.sh",
        &dir,
        &cases,
        &results,
        &[("HOAP_PYTHON", &python)],
    );
    // The script names every statistic it checked.
    for name in [
        "rank_sum",
        "holm",
        "friedman",
        "chi_square_sf",
        "f_sf",
        "normal_sf",
        "nemenyi_q",
    ] {
        assert!(
            stdout.contains(&format!("ok {name}")),
            "{name} not checked:\n{stdout}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
