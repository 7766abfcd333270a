//! `aris_experiment::stats` against the `rliable` package on the same arrays
//! (`fixtures/rliable.json`, written by `scripts/rliable_fixture.py`): point estimates equal
//! to rounding, bootstrap bounds within Monte-Carlo error (the two draw different resamples).

use aris_experiment::stats::{self, Interval};
use serde_json::Value;

fn fixture() -> Value {
    let text = include_str!("fixtures/rliable.json");
    serde_json::from_str(text).expect("the fixture is JSON")
}

fn strata(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect()
}

fn views(s: &[Vec<f64>]) -> Vec<&[f64]> {
    s.iter().map(Vec::as_slice).collect()
}

fn check(name: &str, ours: Interval, theirs: &Value) {
    let get = |k: &str| theirs[k].as_f64().unwrap();
    let (est, low, high) = (get("estimate"), get("low"), get("high"));
    assert!(
        (ours.estimate - est).abs() <= 1e-9 * est.abs().max(1.0),
        "{name}: {ours:?} vs {theirs}"
    );
    // Monte-Carlo error of a percentile of 50 000 resamples: well under 3% of the width.
    let tol = 0.03 * (high - low);
    eprintln!(
        "{name}: ours {:.4} [{:.4}, {:.4}], rliable {est:.4} [{low:.4}, {high:.4}]",
        ours.estimate, ours.low, ours.high
    );
    assert!((ours.low - low).abs() <= tol, "{name} low: {ours:?} vs {theirs}");
    assert!((ours.high - high).abs() <= tol, "{name} high: {ours:?} vs {theirs}");
}

#[test]
fn point_estimates_and_intervals_match_rliable() {
    let f = fixture();
    let (x, y) = (strata(&f["x"]), strata(&f["y"]));
    let (xv, yv) = (views(&x), views(&y));
    let cases = &f["cases"];
    check(
        "mean_one_point",
        stats::bootstrap_mean_interval(&x[0], 1),
        &cases["mean_one_point"],
    );
    check(
        "iqm_sweep",
        stats::bootstrap(&[&xv], |g| stats::iqm(g[0]), stats::BOOTSTRAP_REPS, 0.95, 2),
        &cases["iqm_sweep"],
    );
    check(
        "difference_one_point",
        stats::bootstrap_difference_interval(&x[0], &y[0], 3),
        &cases["difference_one_point"],
    );
    check(
        "improvement_sweep",
        stats::improvement_interval(&xv, &yv, 4),
        &cases["improvement_sweep"],
    );
}

#[test]
fn references_seed_counts_and_differences_of_differences_match_rliable() {
    let f = fixture();
    let x = strata(&f["x"]);
    let reference = strata(&f["reference"]);
    let ten = strata(&f["ten"]);
    let abcd = strata(&f["abcd"]);
    let cases = &f["cases"];
    // A reference's one value resamples to itself: the interval is the learned side's.
    check(
        "difference_to_reference",
        stats::bootstrap_difference_interval(&x[0], &reference[0], 5),
        &cases["difference_to_reference"],
    );
    check(
        "mean_three_seeds",
        stats::bootstrap_mean_interval(&x[0][..3], 6),
        &cases["mean_three_seeds"],
    );
    check(
        "mean_ten_seeds",
        stats::bootstrap_mean_interval(&ten[0], 7),
        &cases["mean_ten_seeds"],
    );
    let m = stats::mean;
    check(
        "difference_of_differences",
        stats::bootstrap(
            &[&[&abcd[0]], &[&abcd[1]], &[&abcd[2]], &[&abcd[3]]],
            |g| (m(g[0][0]) - m(g[1][0])) - (m(g[2][0]) - m(g[3][0])),
            stats::BOOTSTRAP_REPS,
            0.95,
            8,
        ),
        &cases["difference_of_differences"],
    );
}

#[test]
fn the_reports_t_intervals_and_tests_match_scipy() {
    let f = fixture();
    let (x, y) = (strata(&f["x"]), strata(&f["y"]));
    let s = &f["scipy"];
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-7 * b.abs().max(1.0), "{what}: {a} vs {b}");
    for (df, q) in s["t_quantiles"].as_object().unwrap() {
        close(stats::t_quantile(0.975, df.parse().unwrap()), q.as_f64().unwrap(), df);
    }
    // Welch's t exactly, and the report's interval (its hull with the bootstrap-t) around it.
    let welch = &s["welch_one_point"];
    let w = stats::welch(&[(&x[0], 1.0), (&y[0], -1.0)], 0.0);
    close(w.effect.estimate, welch["estimate"].as_f64().unwrap(), "welch estimate");
    close(w.effect.low, welch["low"].as_f64().unwrap(), "welch low");
    close(w.effect.high, welch["high"].as_f64().unwrap(), "welch high");
    close(w.p, welch["p"].as_f64().unwrap(), "welch p");
    let hull = stats::difference(&x[0], &y[0], 0.0);
    assert!(
        hull.effect.low <= w.effect.low && hull.effect.high >= w.effect.high && hull.p >= w.p,
        "{hull:?}"
    );
    let xs: Vec<f64> = f["sweep_x"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let ys: Vec<f64> = x.iter().flatten().copied().collect();
    let slope = stats::slope(&xs, &ys, 0.0);
    let sl = &s["slope_sweep"];
    close(slope.effect.estimate, sl["estimate"].as_f64().unwrap(), "slope");
    close(slope.effect.low, sl["low"].as_f64().unwrap(), "slope low");
    close(slope.effect.high, sl["high"].as_f64().unwrap(), "slope high");
    close(slope.p, sl["p"].as_f64().unwrap(), "slope p");
    let (tau, p) = stats::kendall(&xs, &ys);
    close(tau, s["kendall_sweep"]["tau"].as_f64().unwrap(), "tau");
    // erfc's fit: 1.2e-7 relative.
    assert!(
        (p - s["kendall_sweep"]["p"].as_f64().unwrap()).abs() <= 1e-6,
        "kendall p {p}"
    );
}
